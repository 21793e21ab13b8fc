//! The first bounce of primary rays in 8 × f32 lanes, for
//! [`crate::trace::Tracer::trace_primaries`] (`--lanes`, on by default).
//!
//! Camera rays → nearest hit (the run's screen-tile candidates) → normal and surface, lanes
//! grouped by object (checker; the Julia set's escape times in f64, from the hit found again in
//! f64) → ambient + Phong per light with its shadow ray (tinted by transparent objects; a packet
//! skips the objects none of its rays can meet) → fog with the vignette. Secondary rays are the
//! scalar path's, from the hit found again in f64. Geometry is camera-relative: the eye is
//! subtracted in f64 once a frame, then everything is f32, so a scene far from the origin is
//! the same f32 problem as one near it.
//!
//! Each lane also says whether f32 could have decided otherwise than f64: whether its ray, or
//! one of its shadow rays, passes within a band of an outline, an edge, a contact or a tie
//! ([`Bands`]), or its point lies near a texture cell's edge, a box's edge, a light's horizon or
//! a spotlight's cone. Those samples are traced again in f64, so an image differs from the f64
//! path's only by f32's rounding of the shading of the rest (docs/accuracy.md, "Lanes").
//!
//! A scene has lanes when every object lowers to a [`LaneShape`]
//! ([`crate::shape::Shape::lane_shape`]; [`LaneScene::lower`] says what else it needs); else the
//! scalar path traces everything. [`LaneScene::new`] takes shapes given by hand
//! ([`default_scene_shapes`]), for `examples/lanes.rs`, which measures the kernel alone.

// Lane loops index several per-lane arrays (and lane masks) by the same lane number.
#![allow(clippy::needless_range_loop)]

pub mod f8;

use crate::light::Light;
use crate::math::{Aabb, Real, Vec3};
use crate::scene::Scene;
use f8::{F8, M8, V8};

/// The kernel's stages: inlined into the AVX2 entry point, or with the `lanes-profile` feature
/// kept apart (each compiled for AVX2 too), so that callgrind can say what each costs.
macro_rules! stage {
    ($(#[$m:meta])* fn $($rest:tt)*) => {
        #[cfg_attr(feature = "lanes-profile", inline(never), target_feature(enable = "avx2,fma"))]
        #[cfg_attr(not(feature = "lanes-profile"), inline(always))]
        $(#[$m])* fn $($rest)*
    };
}

/// A shape of the default scene, in world coordinates (f64), as the scene file gives it.
#[derive(Clone, Debug)]
pub enum LaneShape {
    Sphere {
        center: Vec3,
        radius: Real,
    },
    /// A rectangle (parallelogram) a, b, c, d; optional checker (size, two colours).
    Quad {
        corners: [Vec3; 4],
        checker: Option<(Real, [Vec3; 2])>,
    },
    /// The report's Julia set on a rectangle: c = 0.32 + 0.5i, r = 1.3, 100 iterations.
    Julia {
        corners: [Vec3; 4],
    },
    /// Upright cone (axis +y).
    Cone {
        base: Vec3,
        radius: Real,
        height: Real,
    },
    /// A box with centre, half extents and its own axes, the second the world's y (a box
    /// turned about y).
    Box {
        center: Vec3,
        half: Vec3,
        axes: [Vec3; 3],
    },
}

/// The shapes of `assets/scenes/default.ron`, in its order.
pub fn default_scene_shapes() -> Vec<LaneShape> {
    let v = |x: Real, y: Real, z: Real| Vec3::new(x, y, z);
    vec![
        LaneShape::Quad {
            corners: [
                v(-60., -15., -40.),
                v(60., -15., -40.),
                v(60., -15., -300.),
                v(-60., -15., -300.),
            ],
            checker: Some((5.0, [Vec3::splat(0.75), Vec3::splat(0.35)])),
        },
        LaneShape::Julia {
            corners: [
                v(-80., -15., -250.),
                v(80., -15., -250.),
                v(80., 70., -250.),
                v(-80., 70., -250.),
            ],
        },
        LaneShape::Sphere {
            center: v(-6., 2., -130.),
            radius: 12.,
        },
        LaneShape::Sphere {
            center: v(8., -9., -85.),
            radius: 4.,
        },
        LaneShape::Sphere {
            center: v(16., -10., -105.),
            radius: 5.,
        },
        LaneShape::Sphere {
            center: v(-17., -11., -95.),
            radius: 4.,
        },
        LaneShape::Cone {
            base: v(10., -15., -125.),
            radius: 5.,
            height: 12.,
        },
        LaneShape::Box {
            center: v(-6., -12., -88.),
            half: Vec3::splat(3.),
            axes: [Vec3::X, Vec3::Y, Vec3::Z],
        },
    ]
}

fn bounds_of(shape: &LaneShape) -> Aabb {
    match shape {
        LaneShape::Sphere { center, radius } => Aabb {
            min: *center - Vec3::splat(*radius),
            max: *center + Vec3::splat(*radius),
        },
        LaneShape::Quad { corners, .. } | LaneShape::Julia { corners } => {
            Aabb::from_points(*corners)
        }
        LaneShape::Cone {
            base,
            radius,
            height,
        } => Aabb::from_points([
            *base - Vec3::new(*radius, 0.0, *radius),
            *base + Vec3::new(*radius, 0.0, *radius),
            *base + Vec3::Y * *height,
        ]),
        LaneShape::Box { center, half, axes } => {
            // The extent along each world axis: the half extents along the box's axes.
            let reach = axes[0].abs() * half.x + axes[1].abs() * half.y + axes[2].abs() * half.z;
            Aabb {
                min: *center - reach,
                max: *center + reach,
            }
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Sphere {
        c: [f32; 3],
        r: f32,
        r2: f32,
    },
    Quad {
        a: [f32; 3],
        n: [f32; 3],
        s: [f32; 3],
        t: [f32; 3],
        /// |s| and |t|: a distance along the plane in units of s and t.
        len: [f32; 2],
        checker: Option<([f32; 2], [[f32; 3]; 2])>,
    },
    Julia {
        a: [f32; 3],
        n: [f32; 3],
        s: [f32; 3],
        t: [f32; 3],
        len: [f32; 2],
    },
    Cone {
        base: [f32; 3],
        alpha: f32,
        height: f32,
        slope: f32,
    },
    /// Centre, half extents and the box's x and z axes (turned about y).
    Box {
        c: [f32; 3],
        half: [f32; 3],
        u: [f32; 3],
        w: [f32; 3],
    },
}

#[derive(Clone, Copy, Debug)]
struct LaneObject {
    kind: Kind,
    color: [f32; 3],
    ambient: f32,
    diffuse: f32,
    specular: f32,
    /// Whole-number shininess (pow by squaring); the default scene's are 50 and 100.
    shininess: u32,
    transmits: bool,
    shadow_filter: [f32; 3],
    /// The object's size (its bounds' largest side): the spawn offset's scale.
    size: f32,
    /// Whether a shadow ray from its own surface cannot meet it again (convex or flat).
    self_safe: bool,
    /// Whether a hit on it sends secondary rays (reflects or transmits, and the scene's depth
    /// allows one): the lanes give only its direct light.
    secondary: bool,
    /// What a packet of shadow rays can be passed by without testing it.
    bounds: Bounds,
}

/// An object's bounding sphere (camera-relative, its radius padded for f32's rounding), and
/// for a flat one its plane (a point and the unit normal).
#[derive(Clone, Copy, Debug)]
struct Bounds {
    center: [f32; 3],
    radius: f32,
    plane: Option<([f32; 3], [f32; 3])>,
}

/// [`Bounds`] of up to eight objects, one a lane (a lane past the last never passes).
#[derive(Clone, Copy, Debug, Default)]
struct Bounds8 {
    center: V8,
    radius: F8,
    flat: M8,
    a: V8,
    n: V8,
}

impl Bounds8 {
    fn of<'b>(group: impl Iterator<Item = &'b Bounds>) -> Self {
        let mut b = Bounds8 {
            radius: F8::splat(f32::INFINITY),
            ..Default::default()
        };
        for (l, o) in group.enumerate() {
            (b.center.x.0[l], b.center.y.0[l], b.center.z.0[l]) =
                (o.center[0], o.center[1], o.center[2]);
            b.radius.0[l] = o.radius;
            if let Some((a, n)) = o.plane {
                b.flat.0[l] = -1;
                (b.a.x.0[l], b.a.y.0[l], b.a.z.0[l]) = (a[0], a[1], a[2]);
                (b.n.x.0[l], b.n.y.0[l], b.n.z.0[l]) = (n[0], n[1], n[2]);
            }
        }
        b
    }
}

/// The ball of a packet's shadow-ray origins: their centroid and the farthest from it.
struct Ball {
    center: [f32; 3],
    radius: f32,
}

impl Ball {
    /// The ball of the lanes `open` of `origin`.
    #[inline(always)]
    fn of(origin: V8, open: M8) -> Self {
        let (mut c, mut k) = ([0f32; 3], 0f32);
        for l in 0..8 {
            if open.0[l] != 0 {
                c[0] += origin.x.0[l];
                c[1] += origin.y.0[l];
                c[2] += origin.z.0[l];
                k += 1.0;
            }
        }
        let c = c.map(|v| v / k.max(1.0));
        let mut r2 = 0f32;
        for l in 0..8 {
            if open.0[l] != 0 {
                let d = [
                    origin.x.0[l] - c[0],
                    origin.y.0[l] - c[1],
                    origin.z.0[l] - c[2],
                ];
                r2 = r2.max(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            }
        }
        Self {
            center: c,
            radius: r2.sqrt(),
        }
    }

    /// Bit i set: every segment from a point of the ball to `light` passes object i's bounds
    /// by more than `band` (the test of `passes`, eight objects at a time).
    #[inline(always)]
    fn passed(&self, groups: &[Bounds8], light: [f32; 3], band: f32) -> u32 {
        let mut bits = 0u32;
        let (c, l) = (V8::splat(self.center), V8::splat(light));
        let (r, band) = (F8::splat(self.radius), F8::splat(band));
        for (g, b) in groups.iter().enumerate() {
            let (side_o, side_l) = ((c - b.a).dot(b.n), (l - b.a).dot(b.n));
            let one_side = b.flat
                & (side_o * side_l).gt(F8::ZERO)
                & side_o.abs().gt(r + band)
                & side_l.abs().gt(band);
            let v = l - c;
            let w = b.center - c;
            let s = (w.dot(v) / v.dot(v).max(F8::splat(f32::MIN_POSITIVE)))
                .max(F8::ZERO)
                .min(F8::ONE);
            let off = w - v.scale(s);
            let reach = b.radius + r + band;
            let pass = one_side | off.dot(off).gt(reach * reach);
            for k in 0..8 {
                bits |= u32::from(pass.0[k] != 0) << (8 * g + k).min(31);
            }
        }
        bits
    }

    /// Whether every segment from a point of the ball to `light` passes `bounds` by more than
    /// `band`.
    #[cfg(test)]
    fn passes(&self, bounds: &Bounds, light: [f32; 3], band: f32) -> bool {
        let sub = |a: [f32; 3], b: [f32; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        if let Some((a, n)) = bounds.plane {
            // The ball and the light strictly on one side of the plane.
            let (side_o, side_l) = (dot(sub(self.center, a), n), dot(sub(light, a), n));
            if side_o * side_l > 0.0 && side_o.abs() > self.radius + band && side_l.abs() > band {
                return true;
            }
        }
        // The segment from the ball's centre to the light, and the sphere's distance from it.
        let v = sub(light, self.center);
        let w = sub(bounds.center, self.center);
        let s = (dot(w, v) / dot(v, v).max(f32::MIN_POSITIVE)).clamp(0.0, 1.0);
        let off = sub(w, [v[0] * s, v[1] * s, v[2] * s]);
        let reach = bounds.radius + self.radius + band;
        dot(off, off) > reach * reach
    }
}

#[derive(Clone, Copy, Debug)]
struct LaneLight {
    position: [f32; 3],
    color: [f32; 3],
    /// Direction and cosine of the cutoff, for a spotlight.
    spot: Option<([f32; 3], f32)>,
}

/// The distances within which the lanes doubt their own answers (the shape tests), and the
/// offset of their shadow rays' origins, all from the scene's scale seen from the eye: the
/// farthest corner of any object's bounds or light. f32's rounding error in a camera-relative
/// point or direction is a few units of 2⁻²⁴ of that scale; the primary band is 128 times
/// that. Shadow rays leave from a point offset by 2⁻¹⁷ of its reach (as the f64 path's
/// [`crate::math::spawn_offset`] does at 1e-12: the least that keeps a cone's shadow rays off
/// their own surface, 32 times the point's error), and their band is four times that offset,
/// since the f64 ray leaves from a point up to that far away.
#[derive(Clone, Copy, Debug)]
pub struct Bands {
    pub primary: f32,
    pub shadow: f32,
    /// Relative to a hit's reach.
    pub offset: f32,
}

impl Bands {
    fn at(scale: f32) -> Self {
        Self {
            primary: scale * (1.0 / 131_072.0),
            shadow: scale * (1.0 / 32_768.0),
            offset: 1.0 / 131_072.0,
        }
    }
}

/// The scene seen from its eye, in f32 camera-relative coordinates.
#[derive(Clone, Debug)]
pub struct LaneScene {
    eye: Vec3,
    bands: Bands,
    /// Colour the Julia set in f64 (as [`LaneScene::lower`] does): else in f32, which
    /// flips escape counts near the set (the prototype's measure).
    pub exact_julia: bool,
    /// Run the portable build of the kernel even where the CPU has AVX2 (for comparing the
    /// two: they must give the same image).
    pub portable: bool,
    objects: Vec<LaneObject>,
    lights: Vec<LaneLight>,
    ambient: [f32; 3],
    miss: [f32; 3],
    /// Colour, end, vignette² − 1, the camera's right.
    fog: Option<([f32; 3], f32, f32, [f32; 3])>,
    julia_palette: Vec<[f32; 3]>,
    /// With [`LaneScene::exact_textures`]: the scene whose shapes give the checker's and the
    /// Julia set's colours in f64, at the hit re-derived in f64 from the lanes' f32 one.
    exact: Option<std::sync::Arc<Scene>>,
    /// With exact textures: the checker too (else only the Julia set).
    pub exact_checker: bool,
    /// Each object's Julia set in f64 (for exact textures), built from its lane shape.
    julia64: Vec<Option<crate::shape::JuliaPlane>>,
    /// The objects' bounds eight at a time, for [`Ball::passed`].
    bounds8: Vec<Bounds8>,
}

fn f3(v: Vec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// Julia colours: as `src/shape/julia.rs` makes them.
fn palette(t: Real) -> [f32; 3] {
    use crate::math::consts::TAU;
    let (c, d) = ([1.0, 1.0, 0.5], [0.80, 0.90, 0.30]);
    std::array::from_fn(|i| (0.5 + 0.5 * (TAU * (c[i] * t + d[i])).cos()) as f32)
}

impl LaneScene {
    /// The lane form of `scene` as a camera at `eye` sees it, if every object has a lane
    /// shape ([`crate::shape::Shape::lane_shape`]), no image texture and a whole shininess,
    /// there are at most 32 of them and 32 lights, the scale is one f32 can square and no
    /// object is below 2⁻²⁰ of it, and the f64 Julia sets built from the lane shapes colour
    /// as the scene's own: else none, and the scalar path traces everything. Cheap (a pass
    /// over the objects and lights): made again for each frame's eye.
    pub fn lower(scene: &Scene, eye: Vec3) -> Option<Self> {
        if scene.objects.len() > 32 || scene.lights.len() > 32 {
            return None;
        }
        let shapes = scene
            .objects
            .iter()
            .map(|o| o.shape.lane_shape().filter(|_| !o.is_textured()))
            .collect::<Option<Vec<_>>>()?;
        let mut lanes = Self::seen_from(scene, &shapes, eye).ok()?;
        // f32 holds squares of the scale (to 3e38) and its bands, and an object smaller than
        // 2⁻²⁰ of it would be all doubt: such scenes stay in f64.
        let scale = lanes.bands.primary as Real * 131_072.0;
        let small = scene.objects.iter().any(|o| o.size() < scale / 1_048_576.0);
        if !(1e-10..=1e15).contains(&scale) || small || !lanes.julia_sets_agree(scene) {
            return None;
        }
        lanes.exact_julia = true;
        Some(lanes)
    }

    /// Whether the f64 Julia sets built from the lane shapes colour as `scene`'s own, at 64
    /// points spread over each one's bounds.
    fn julia_sets_agree(&self, scene: &Scene) -> bool {
        scene
            .objects
            .iter()
            .zip(&self.julia64)
            .all(|(object, julia)| {
                let Some(julia) = julia else { return true };
                let b = object.shape.bounds();
                (0..64).all(|k| {
                    let f = |i: u32| (((k * 7 + i * 13) % 61) as Real + 0.5) / 61.0;
                    let p = b.min + (b.max - b.min) * Vec3::new(f(0), f(1), f(2));
                    let base = object.material.color;
                    crate::shape::Shape::surface(julia, p, base) == object.shape.surface(p, base)
                })
            })
    }

    /// Whether a hit on object `index` sends secondary rays, which the lanes do not trace.
    #[inline]
    pub fn sends_secondary(&self, index: usize) -> bool {
        self.objects[index].secondary
    }

    /// The lane form of `scene`, whose objects' shapes are `shapes` (checked by their bounds).
    pub fn new(scene: &Scene, shapes: &[LaneShape]) -> Result<Self, String> {
        Self::seen_from(scene, shapes, scene.camera.eye)
    }

    /// [`Self::new`] for a camera at `eye`.
    fn seen_from(scene: &Scene, shapes: &[LaneShape], eye: Vec3) -> Result<Self, String> {
        let mut lanes = Self::unbounded(scene, shapes, eye)?;
        lanes.bounds8 = lanes
            .objects
            .chunks(8)
            .map(|group| Bounds8::of(group.iter().map(|o| &o.bounds)))
            .collect();
        Ok(lanes)
    }

    /// [`Self::seen_from`] but for the objects' bounds in lanes.
    fn unbounded(scene: &Scene, shapes: &[LaneShape], eye: Vec3) -> Result<Self, String> {
        if shapes.len() != scene.objects.len() {
            return Err(format!(
                "{} shapes for {} objects",
                shapes.len(),
                scene.objects.len()
            ));
        }
        let rel = |p: Vec3| f3(p - eye);
        let mut objects = Vec::new();
        for (i, (shape, object)) in shapes.iter().zip(&scene.objects).enumerate() {
            let (want, got) = (object.shape.bounds(), bounds_of(shape));
            let tolerance = 1e-9 * want.min.abs().max(want.max.abs()).max_element().max(1.0);
            if (want.min - got.min).abs().max_element() > tolerance
                || (want.max - got.max).abs().max_element() > tolerance
            {
                return Err(format!(
                    "object {i}: bounds {want:?}, the lane shape's {got:?}"
                ));
            }
            let quad = |c: &[Vec3; 4]| {
                let (ab, ad) = (c[1] - c[0], c[3] - c[0]);
                let s = ab / ab.length_squared();
                let t = ad / ad.length_squared();
                (
                    rel(c[0]),
                    f3(ab.cross(ad).normalize()),
                    f3(s),
                    f3(t),
                    ab.length(),
                    ad.length(),
                )
            };
            let (kind, self_safe) = match shape {
                LaneShape::Sphere { center, radius } => (
                    Kind::Sphere {
                        c: rel(*center),
                        r: *radius as f32,
                        r2: (radius * radius) as f32,
                    },
                    true,
                ),
                LaneShape::Quad { corners, checker } => {
                    let (a, n, s, t, sl, tl) = quad(corners);
                    // u = s / |s_axis| / size, and |s_axis| = 1/|ab|: u = s·|ab| / size.
                    let checker = checker.map(|(size, colors)| {
                        ([(sl / size) as f32, (tl / size) as f32], colors.map(f3))
                    });
                    (
                        Kind::Quad {
                            a,
                            n,
                            s,
                            t,
                            len: [(1.0 / sl) as f32, (1.0 / tl) as f32],
                            checker,
                        },
                        true,
                    )
                }
                LaneShape::Julia { corners } => {
                    let (a, n, s, t, sl, tl) = quad(corners);
                    let len = [(1.0 / sl) as f32, (1.0 / tl) as f32];
                    (Kind::Julia { a, n, s, t, len }, true)
                }
                LaneShape::Cone {
                    base,
                    radius,
                    height,
                } => (
                    Kind::Cone {
                        base: rel(*base),
                        alpha: ((radius / height) * (radius / height)) as f32,
                        height: *height as f32,
                        slope: (radius / height) as f32,
                    },
                    false,
                ),
                LaneShape::Box { center, half, axes } => (
                    Kind::Box {
                        c: rel(*center),
                        half: f3(*half),
                        u: f3(axes[0]),
                        w: f3(axes[2]),
                    },
                    true,
                ),
            };
            let m = &object.material;
            if m.shininess != m.shininess.trunc() || m.shininess < 0.0 {
                return Err(format!(
                    "object {i}: shininess {} is not a whole number",
                    m.shininess
                ));
            }
            objects.push(LaneObject {
                kind,
                color: f3(m.color),
                ambient: m.ambient as f32,
                diffuse: m.diffuse as f32,
                specular: m.specular as f32,
                shininess: m.shininess as u32,
                transmits: m.transmits(),
                shadow_filter: f3(m.shadow_filter()),
                size: object.size() as f32,
                self_safe,
                secondary: scene.max_depth > 0 && (m.reflectivity > 0.0 || m.transmits()),
                bounds: {
                    let b = object.shape.bounds();
                    let center = 0.5 * (b.min + b.max);
                    let plane = match kind {
                        Kind::Quad { a, n, .. } | Kind::Julia { a, n, .. } => Some((a, n)),
                        _ => None,
                    };
                    Bounds {
                        center: rel(center),
                        // Padded by 2⁻¹⁶: far beyond f32's rounding of the centre and radius.
                        radius: (0.5 * (b.max - b.min).length() * (1.0 + 1.0 / 65_536.0)) as f32,
                        plane,
                    }
                },
            });
        }
        let lights = scene
            .lights
            .iter()
            .map(|l| match l {
                Light::Point { position, color } => LaneLight {
                    position: rel(*position),
                    color: f3(*color),
                    spot: None,
                },
                Light::Spot {
                    position,
                    direction,
                    cos_cutoff,
                    color,
                } => LaneLight {
                    position: rel(*position),
                    color: f3(*color),
                    spot: Some((f3(*direction), *cos_cutoff as f32)),
                },
            })
            .collect();
        let fog = scene.fog.as_ref().map(|fog| {
            let right = scene.camera.axes()[0];
            (
                f3(fog.color),
                fog.end as f32,
                (fog.vignette * fog.vignette - 1.0) as f32,
                f3(right),
            )
        });
        let miss = scene.fog.as_ref().map_or(scene.background, |f| f.color);
        let julia64 = shapes
            .iter()
            .map(|shape| match shape {
                LaneShape::Julia {
                    corners: [a, b, c, d],
                } => Some(crate::shape::JuliaPlane::new(crate::shape::Plane::new(
                    *a, *b, *c, *d,
                ))),
                _ => None,
            })
            .collect();
        let max_it = 100u32;
        let julia_palette = (0..=max_it)
            .map(|n| {
                if n == max_it {
                    [0.02, 0.01, 0.05]
                } else {
                    palette((n as Real / max_it as Real).sqrt())
                }
            })
            .collect();
        // Every distance the lanes meet is within the farthest corner of an object's bounds or
        // a light (a point on a shadow ray lies between the two).
        let corner = |b: Aabb| (b.min - eye).abs().max((b.max - eye).abs()).max_element();
        let scale = scene
            .objects
            .iter()
            .map(|o| corner(o.shape.bounds()).max(o.size()))
            .chain(
                scene
                    .lights
                    .iter()
                    .map(|l| (l.position() - eye).abs().max_element()),
            )
            .fold(0.0, Real::max)
            * 3f64.sqrt();
        Ok(Self {
            eye,
            bands: Bands::at(scale as f32),
            exact_julia: false,
            portable: false,
            objects,
            lights,
            ambient: f3(scene.ambient),
            miss: f3(miss),
            fog,
            julia_palette,
            exact: None,
            exact_checker: true,
            julia64,
            bounds8: Vec::new(),
        })
    }

    /// Textured surfaces (checker, Julia set) coloured in f64 as the scalar path colours them:
    /// each lane's hit re-derived by `scene`'s shape from the f32 distance, then the shape's
    /// own `surfaces`. Texture cells then never flip with f32's rounding.
    /// `scene` is the one the lane scene was made from (loaded again: a scene is not `Clone`).
    pub fn exact_textures(mut self, scene: Scene) -> Self {
        assert_eq!(
            scene.objects.len(),
            self.objects.len(),
            "the lane scene's own scene"
        );
        assert!(
            self.julia_sets_agree(&scene),
            "the f64 Julia sets of the lanes colour as the scene's"
        );
        self.exact = Some(std::sync::Arc::new(scene));
        self
    }

    /// The eye the rays must leave from.
    pub fn eye(&self) -> Vec3 {
        self.eye
    }
}

/// A run of rays whose screen tiles list the same objects.
#[derive(Clone, Debug)]
pub struct Run {
    pub start: usize,
    pub len: usize,
    pub candidates: Vec<u32>,
}

/// What the lanes give for one sample: its first-bounce colour and its hit record (the object
/// hit, −1 for a miss, and the distance along the ray), from which the scalar path can take
/// over the secondary rays (re-deriving the hit in f64).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LaneSample {
    pub color: [f32; 3],
    pub t: f32,
    pub object: i32,
    /// Whether f32 decided as f64 would: no outline, edge, horizon or shadow edge within the
    /// lanes' bands ([`Bands`]). A sample in doubt must be traced again by the scalar path.
    pub sure: bool,
    /// The shadow rays it cast, one per light that faces the point.
    pub shadow_rays: u8,
}

/// Whether this CPU runs the AVX2 build of the kernel.
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// The first-bounce samples of rays from the eye along `dirs` that can hit only `candidates`,
/// into `out`: the renderer's entry ([`crate::trace::Tracer::trace_primaries`]). The AVX2 build
/// where the CPU has it, unless the scene asks for the portable one.
#[inline]
pub fn first_bounce_among(
    scene: &LaneScene,
    candidates: &[u32],
    dirs: &[Vec3],
    out: &mut [LaneSample],
) {
    #[cfg(target_arch = "x86_64")]
    if !scene.portable && has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA, checked just above.
        unsafe { packets_avx2(scene, candidates, dirs, out) };
        return;
    }
    #[cfg(feature = "lanes-profile")]
    panic!("the lanes-profile build needs AVX2 and FMA");
    #[cfg(not(feature = "lanes-profile"))]
    packets(scene, candidates, dirs, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn packets_avx2(
    scene: &LaneScene,
    candidates: &[u32],
    dirs: &[Vec3],
    out: &mut [LaneSample],
) {
    packets(scene, candidates, dirs, out)
}

/// The first-bounce samples of every ray of `runs` (directions `dirs`, f64, from the eye) into
/// `out` (by ray index), run by run through [`first_bounce_among`]: the measure of
/// `examples/lanes.rs`.
pub fn first_bounce(scene: &LaneScene, runs: &[Run], dirs: &[Vec3], out: &mut [LaneSample]) {
    for run in runs {
        let range = run.start..run.start + run.len;
        first_bounce_among(
            scene,
            &run.candidates,
            &dirs[range.clone()],
            &mut out[range],
        );
    }
}

/// [`first_bounce`] built for the baseline (x86-64-v2: each 8-lane operation as two SSE ones),
/// for comparison.
#[cfg(not(feature = "lanes-profile"))]
pub fn first_bounce_baseline(
    scene: &LaneScene,
    runs: &[Run],
    dirs: &[Vec3],
    out: &mut [LaneSample],
) {
    for run in runs {
        let range = run.start..run.start + run.len;
        packets(
            scene,
            &run.candidates,
            &dirs[range.clone()],
            &mut out[range],
        );
    }
}

stage! {
/// The first-bounce samples of rays along `dirs` that can hit only `candidates`, eight at a
/// time.
fn packets(scene: &LaneScene, candidates: &[u32], dirs: &[Vec3], out: &mut [LaneSample]) {
    let mut k = 0;
    while k < dirs.len() {
        let n = (dirs.len() - k).min(8);
        let mut d = V8::default();
        for l in 0..8 {
            // A partial packet repeats its last ray; its extra lanes are dropped.
            let v = dirs[k + l.min(n - 1)];
            (d.x.0[l], d.y.0[l], d.z.0[l]) = (v.x as f32, v.y as f32, v.z as f32);
        }
        let ([r, g, b], t, id, doubt, cast) = packet(scene, candidates, d, &dirs[k..k + n]);
        for l in 0..n {
            out[k + l] = LaneSample {
                color: [r.0[l], g.0[l], b.0[l]],
                t: t.0[l],
                object: id.0[l] as i32,
                sure: doubt.0[l] == 0,
                shadow_rays: cast[l],
            };
        }
        k += n;
    }
}
}

/// Nearest hit of rays from `o` along `d` with `shape`, in (t_min, t_max): t, or +inf; and
/// the lanes in doubt, whose answer could change if the ray or the shape moved by `band` (a
/// distance): the ray passes within `band` of the shape's outline, or a root lies within
/// `band` of either end of the range. The f32 answer of a lane not in doubt is the f64 one,
/// as long as `band` bounds f32's error and the origin's offset (see [`Bands`]).
///
/// Helpers are functions, not closures, which LLVM left uninlined in the AVX2 kernel (a call
/// per helper per shape: 7% of a frame's instructions).
#[inline(always)]
fn intersect(kind: &Kind, o: V8, d: V8, t_min: F8, t_max: F8, band: F8) -> (F8, M8) {
    let range = Span { t_min, t_max, band };
    let inf = F8::splat(f32::INFINITY);
    match *kind {
        Kind::Sphere { c, r, r2 } => {
            let f = o.minus(c);
            let b = f.dot(d);
            let perp = f - d.scale(b);
            let disc = F8::splat(r2) - perp.dot(perp);
            let cc = f.dot(f) - r2;
            let miss = disc.lt(F8::ZERO) | (cc.gt(F8::ZERO) & b.gt(F8::ZERO));
            let q = -b - disc.sqrt().copysign(b);
            let (t0, t1) = (cc / q, q);
            let (lo, hi) = (t0.min(t1), t0.max(t1));
            // r² − |perp|² ≈ 2r (r − |perp|): within the band of the outline.
            let outline = disc.abs().lt(band * (2.0 * r) + band * band)
                & range.in_reach(-b - band, -b + band);
            let doubt = outline | range.at_end(lo, !miss) | range.at_end(hi, !miss);
            (range.pick(lo, hi, !miss, !miss), doubt)
        }
        Kind::Quad {
            a, n, s, t, len, ..
        }
        | Kind::Julia { a, n, s, t, len } => {
            let denom = d.dot3(n);
            let towards = o.from_to(a).dot3(n);
            let tt = towards / denom;
            let p = o.along(tt, d).minus(a);
            let (ps, pt) = (p.dot3(s), p.dot3(t));
            let inside = ps.ge(F8::ZERO) & ps.le(F8::ONE) & pt.ge(F8::ZERO) & pt.le(F8::ONE);
            let ok = inside & (towards * denom).ge(F8::ZERO) & denom.abs().gt(F8::splat(1e-20));
            // The band in s and t; a grazing ray's hit moves along the plane by band / |cos|.
            let slant = F8::ONE / denom.abs().max(F8::splat(1.0 / 1024.0));
            let (bs, bt) = (band * slant * len[0], band * slant * len[1]);
            let around = ps.gt(-bs) & ps.lt(F8::ONE + bs) & pt.gt(-bt) & pt.lt(F8::ONE + bt);
            let grazing = denom.abs().lt(F8::splat(1.0 / 1024.0));
            let edge = around
                & (near_unit_ends(ps, bs) | near_unit_ends(pt, bt) | grazing)
                & range.in_reach(tt, tt);
            (
                range.pick(tt, inf, ok, M8::NONE),
                edge | range.at_end(tt, around),
            )
        }
        Kind::Cone {
            base,
            alpha,
            height,
            slope,
        } => {
            // The ray's point nearest the cone's middle as the origin of the quadratic.
            let middle = [base[0], base[1] + 0.5 * height, base[2]];
            let t_near = o.from_to(middle).dot(d);
            let p = o.along(t_near, d).minus(base);
            let h = F8::splat(height) - p.y;
            let xz2 = d.x * d.x + d.z * d.z;
            let xz = d.x * p.x + d.z * p.z;
            let p2 = p.x * p.x + p.z * p.z;
            let alpha = F8::splat(alpha);
            let qa = xz2 - d.y * d.y * alpha;
            // The quadratic's b, c and discriminant for the cone with its apex `lift` higher
            // along the axis, the same slope.
            let (qb, qc, disc) = cone_quadratic(qa, xz, p2, d.y, h, alpha);
            let ok = disc.ge(F8::ZERO);
            let q = (qb + disc.sqrt().copysign(qb)) * -0.5;
            let (r0, r1) = (q / qa, qc / q);
            let (lo, hi) = (r0.min(r1) + t_near, r0.max(r1) + t_near);
            let (y_lo, y_hi) = (o.y + lo * d.y - base[1], o.y + hi * d.y - base[1]);
            let top = F8::splat(height);
            let (lo_ok, hi_ok) = (
                ok & y_lo.ge(F8::ZERO) & y_lo.le(top),
                ok & y_hi.ge(F8::ZERO) & y_hi.le(top),
            );
            // The outline: the cone grown and shrunk by the band (its surface moved out and in
            // by the band, its apex by band / sin of the half-angle) disagree. Rims: a root
            // within the band of the base's or the apex's height.
            let lift = band * ((1.0 + slope * slope).sqrt() / slope);
            let (.., disc_w) = cone_quadratic(qa, xz, p2, d.y, h + lift, alpha);
            let (.., disc_n) = cone_quadratic(qa, xz, p2, d.y, h - lift, alpha);
            let outline = (disc_w.ge(F8::ZERO) ^ disc_n.ge(F8::ZERO))
                & range.in_reach(t_near - F8::splat(height), t_near + F8::splat(height));
            let rims = ok
                & ((near_ends(y_lo, top, band) & range.in_reach(lo, lo))
                    | (near_ends(y_hi, top, band) & range.in_reach(hi, hi)));
            let doubt = outline | rims | range.at_end(lo, lo_ok) | range.at_end(hi, hi_ok);
            (range.pick(lo, hi, lo_ok, hi_ok), doubt)
        }
        Kind::Box { c, half, u, w } => {
            // In the box's own frame (turned about y): the slabs are ±half.
            let q = o.minus(c);
            let (ol, dl) = (
                V8 {
                    x: q.dot3(u),
                    y: q.y,
                    z: q.dot3(w),
                },
                V8 {
                    x: d.dot3(u),
                    y: d.y,
                    z: d.dot3(w),
                },
            );
            let inv = V8 {
                x: F8::ONE / dl.x,
                y: F8::ONE / dl.y,
                z: F8::ONE / dl.z,
            };
            let h = V8::splat(half);
            let (lo, hi) = (-h - ol, h - ol);
            let (near, far) = slabs(lo, hi, inv);
            let ok = near.le(far);
            // The box grown and shrunk by the band: where they disagree, the ray passes near
            // an edge.
            let (near_g, far_g) = slabs(lo.plus(-band), hi.plus(band), inv);
            let (near_s, far_s) = slabs(lo.plus(band), hi.plus(-band), inv);
            let hit_g = near_g.le(far_g) & range.in_reach(near_g, far_g);
            let hit_s = near_s.le(far_s) & range.in_reach(near_s, far_s);
            let doubt = hit_g.and_not(hit_s) | range.at_end(near, ok) | range.at_end(far, ok);
            (range.pick(near, far, ok, ok), doubt)
        }
    }
}

/// Whether the box coordinates `a` and `b` (|q| over the half extents) are the two largest
/// of three (`c` the third) and within `edge` of each other: an edge, where the face is unsure.
#[inline(always)]
fn face_tie(a: F8, b: F8, c: F8, edge: F8) -> M8 {
    (a - b).abs().lt(edge) & a.max(b).ge(c)
}

/// Whether `u` lies within `b` of 0 or 1.
#[inline(always)]
fn near_unit_ends(u: F8, b: F8) -> M8 {
    u.abs().lt(b) | (u - F8::ONE).abs().lt(b)
}

/// Whether `y` lies within `band` of 0 or `top`.
#[inline(always)]
fn near_ends(y: F8, top: F8, band: F8) -> M8 {
    y.abs().lt(band) | (y - top).abs().lt(band)
}

/// The cone's quadratic in t (about the point where the ray passes the cone's middle) for
/// the apex `h` above that point: b, c and the discriminant, given a.
#[inline(always)]
fn cone_quadratic(qa: F8, xz: F8, p2: F8, dy: F8, h: F8, alpha: F8) -> (F8, F8, F8) {
    let qb = (xz + dy * h * alpha) * 2.0;
    let qc = p2 - h * h * alpha;
    (qb, qc, qb * qb - qa * qc * 4.0)
}

/// The entry and exit distances of slabs from `lo` to `hi` (offsets from the ray's origin)
/// for a ray whose direction's inverse is `inv`: Kay and Kajiya's slab test.
#[inline(always)]
fn slabs(lo: V8, hi: V8, inv: V8) -> (F8, F8) {
    let ta = lo * inv;
    let tb = hi * inv;
    let near = ta.x.min(tb.x).max(ta.y.min(tb.y).max(ta.z.min(tb.z)));
    let far = ta.x.max(tb.x).min(ta.y.max(tb.y).min(ta.z.max(tb.z)));
    (near, far)
}

/// A ray's range (t_min, t_max) and the band of doubt around it.
#[derive(Clone, Copy)]
struct Span {
    t_min: F8,
    t_max: F8,
    band: F8,
}

impl Span {
    /// The nearer of two roots in range (if its mask is set), or +inf.
    #[inline(always)]
    fn pick(self, t0: F8, t1: F8, ok0: M8, ok1: M8) -> F8 {
        let in0 = ok0 & t0.gt(self.t_min) & t0.lt(self.t_max);
        let in1 = ok1 & t1.gt(self.t_min) & t1.lt(self.t_max);
        t0.or_else(in0, t1.or_else(in1, F8::splat(f32::INFINITY)))
    }

    /// A root near an end of the range: a tie with the nearest hit so far, or a contact.
    #[inline(always)]
    fn at_end(self, t: F8, ok: M8) -> M8 {
        ok & ((t - self.t_min).abs().lt(self.band) | (t - self.t_max).abs().lt(self.band))
    }

    /// Whether roots between `lo` and `hi` could fall in range: only then does an outline the
    /// ray passes near matter.
    #[inline(always)]
    fn in_reach(self, lo: F8, hi: F8) -> M8 {
        hi.gt(self.t_min - self.band) & lo.lt(self.t_max + self.band)
    }
}

/// The escape counts of the report's Julia set from (x, y), lanes `alive` only.
#[inline(always)]
fn escape_counts(mut x: F8, mut y: F8, alive: M8) -> F8 {
    let (cr, ci, r2) = (0.32f32, 0.5f32, 1.3f32 * 1.3);
    let mut alive = alive;
    let mut count = F8::ZERO;
    for _ in 0..100 {
        let m2 = x * x + y * y;
        // NaN stays alive, as the scalar loop has it.
        alive = alive & !m2.gt(F8::splat(r2));
        count = count + F8::ONE.and(alive);
        if !alive.any() {
            break;
        }
        (x, y) = (x * x - y * y + cr, x * y * 2.0 + ci);
    }
    count
}

/// x^n for a whole n the same for the lanes that use it.
#[inline(always)]
fn power(mut base: F8, mut n: u32) -> F8 {
    let mut p = F8::ONE;
    while n > 0 {
        if n & 1 == 1 {
            p = p * base;
        }
        base = base * base;
        n >>= 1;
    }
    p
}

stage! {
/// The nearest hits of 8 rays from the eye along `d` among `candidates`: t (+inf for a miss)
/// and the object's index (−1).
/// Also the lanes in doubt ([`intersect`]; a tie between two objects is one too).
fn nearest(scene: &LaneScene, candidates: &[u32], d: V8) -> (F8, F8, M8) {
    let o = V8::default();
    let mut t = F8::splat(f32::INFINITY);
    let mut id = F8::splat(-1.0);
    let mut doubt = M8::NONE;
    let band = F8::splat(scene.bands.primary);
    for &c in candidates {
        let obj = &scene.objects[c as usize];
        let (tc, unsure) = intersect(&obj.kind, o, d, F8::ZERO, t, band);
        doubt = doubt | unsure;
        let nearer = tc.lt(t);
        t = tc.or_else(nearer, t);
        id = F8::splat(c as f32).or_else(nearer, id);
    }
    (t, id, doubt)
}
}

stage! {
/// The Julia colours at plane coordinates (s, t), lanes `m` only.
fn julia_colors(scene: &LaneScene, ps: F8, pt: F8, m: M8) -> V8 {
    let r = 1.3f32;
    let x = (ps * 2.0 - 1.0) * r;
    let y = (pt * 2.0 - 1.0) * r;
    let counts = escape_counts(x, y, m).to_i32();
    let mut color = V8::default();
    for l in 0..8 {
        let k = (counts[l].clamp(0, 100)) as usize;
        let cc = scene.julia_palette[k];
        (color.x.0[l], color.y.0[l], color.z.0[l]) = (cc[0], cc[1], cc[2]);
    }
    color
}
}

stage! {
/// The transmittance of the shadow rays from `origin` along `l` (distance `t_max`) for the
/// lanes `open`: the lanes still open, their filter, and the lanes in doubt (not surely
/// blocked, and near an occluder's outline: [`intersect`] with the shadow band).
///
/// Objects that cannot meet any of the packet's shadow rays are skipped first, per packet: the
/// rays run from origins within a ball (the open lanes' centroid and radius) to one light, so
/// they lie within that ball swept to the light; an object whose bounding sphere stays
/// outside it by the band, or a flat one with the ball and the light on one side, is passed
/// by every ray. Most shadow rays of a packet then meet one or two objects' tests, not all.
/// `ball` holds the origins of the lanes `open` (of all the packet's hits: one for every light).
fn shadow(scene: &LaneScene, (origin, ball): (V8, &Ball), l: V8, (t_max, light): (F8, [f32; 3]), mut open: M8, ids: [i32; 8], present: u32) -> (M8, [F8; 3], M8) {
    let (mut fr, mut fg, mut fb) = (F8::ONE, F8::ONE, F8::ONE);
    let band = F8::splat(scene.bands.shadow);
    let (mut doubt, mut surely_blocked) = (M8::NONE, M8::NONE);
    let passed = ball.passed(&scene.bounds8, light, scene.bands.shadow);
    for (i, obj) in scene.objects.iter().enumerate() {
        if passed & (1 << i) != 0 {
            continue;
        }
        let mut test = open;
        if obj.self_safe && present & (1 << i.min(31)) != 0 {
            test = test.and_not(M8::of_i32(ids, i as i32));
        }
        if !test.any() {
            continue;
        }
        let (th, unsure) = intersect(&obj.kind, origin, l, F8::ZERO, t_max, band);
        doubt = doubt | (test & unsure);
        let blocked = test & th.lt(F8::splat(f32::INFINITY));
        if !blocked.any() {
            continue;
        }
        if obj.transmits {
            let f = obj.shadow_filter;
            fr = (fr * f[0]).or_else(blocked, fr);
            fg = (fg * f[1]).or_else(blocked, fg);
            fb = (fb * f[2]).or_else(blocked, fb);
        } else {
            surely_blocked = surely_blocked | blocked.and_not(unsure);
            open = open.and_not(blocked);
            if !open.any() {
                break;
            }
        }
    }
    (open, [fr, fg, fb], doubt.and_not(surely_blocked))
}
}

/// The Julia set's colours at the hits of lanes `m` (directions `d64` from `eye`, f32
/// distances `t`), in f64 as the scalar path finds them: each hit found again in f64 near
/// the f32 distance, its escape count from [`crate::shape::JuliaPlane::escape_times`], inlined
/// here so that its orbits run in this kernel's registers.
#[inline(always)]
fn exact_julia(
    julia: &crate::shape::JuliaPlane,
    eye: Vec3,
    d64: &[Vec3],
    t: F8,
    m: M8,
) -> (V8, M8) {
    use crate::shape::Shape;
    let first = (0..8).find(|&l| m.0[l] != 0).unwrap_or(0);
    // Lanes whose hit f64 did not find again near the f32 distance.
    let mut lost = M8::NONE;
    let starts: [(Real, Real); 8] = std::array::from_fn(|l| {
        let lane = l;
        let l = if m.0[l] != 0 { l } else { first };
        let ray = crate::math::Ray {
            origin: eye,
            dir: d64[l.min(d64.len() - 1)],
        };
        let t32 = t.0[l] as Real;
        let window = (t32 * (1.0 - 1e-4))..(t32 * (1.0 + 1e-4) + 1e-4);
        let found = julia.intersect(&ray, window);
        if found.is_none() && m.0[lane] != 0 {
            lost.0[lane] = -1;
        }
        julia.start(ray.at(found.unwrap_or(t32)))
    });
    let counts = julia.escape_times(starts);
    let mut color = V8::default();
    for l in 0..8 {
        let c = f3(julia.cell(counts[l]).color);
        (color.x.0[l], color.y.0[l], color.z.0[l]) = (c[0], c[1], c[2]);
    }
    (color, lost)
}

/// The colours of object `index` at the hits of lanes `m` (directions `d64` from the eye, f32
/// distances `t`), from the f64 scene of [`LaneScene::exact_textures`]: each hit found again
/// by the shape in f64 near the f32 distance (the f32 one if not found), then the shape's
/// `surfaces` side by side, as the scalar path calls them. Its hits are found as
/// [`exact_julia`]'s are; a helper shared by both cost the Julia kernel 6–8% more instructions
/// (callgrind, `LANES_EXACT=julia … one lanes 1000 1000`), so each keeps its own.
#[inline(never)]
fn exact_colors(scene: &LaneScene, index: usize, d64: &[Vec3], t: F8, m: M8) -> V8 {
    let exact = scene.exact.as_ref().expect("exact textures");
    let object = &exact.objects[index];
    let first = (0..8).find(|&l| m.0[l] != 0).unwrap_or(0);
    let points: [Vec3; 8] = std::array::from_fn(|l| {
        // Lanes not on this object repeat the first lane's point: no orbit of their own.
        let l = if m.0[l] != 0 { l } else { first };
        let ray = crate::math::Ray {
            origin: exact.camera.eye,
            dir: d64[l.min(d64.len() - 1)],
        };
        let t32 = t.0[l] as Real;
        // f32's relative error is 6e-8: the f64 root lies well within 1e-4 of it.
        let window = (t32 * (1.0 - 1e-4))..(t32 * (1.0 + 1e-4) + 1e-4);
        ray.at(object.shape.intersect(&ray, window).unwrap_or(t32))
    });
    let mut found = [crate::shape::Surface::default(); 8];
    object
        .shape
        .surfaces(&points, object.material.color, &mut found);
    let mut color = V8::default();
    for l in 0..8 {
        let c = f3(found[l].color);
        (color.x.0[l], color.y.0[l], color.z.0[l]) = (c[0], c[1], c[2]);
    }
    color
}

stage! {
/// The first-bounce colour of 8 rays from the eye along `d` that can hit only `candidates`.
/// Also the lanes in doubt: near an outline, an edge of a texture cell, a shadow's edge, a
/// light's horizon or a spotlight's cone, where f32 could decide otherwise than f64.
/// And how many shadow rays each lane cast.
fn packet(scene: &LaneScene, candidates: &[u32], d: V8, d64: &[Vec3]) -> ([F8; 3], F8, F8, M8, [u8; 8]) {
    let o = V8::default();
    let inf = F8::splat(f32::INFINITY);
    let (t, id, mut doubt) = nearest(scene, candidates, d);
    let hit = t.lt(inf);
    let miss = scene.miss;
    let t_hit = t;
    if !hit.any() {
        return (miss.map(F8::splat), t, id, doubt, [0; 8]);
    }
    // The width of the bands around the edges of texture cells and faces, and around
    // horizons, in their own units: far wider than f32's error there.
    let edge = F8::splat(1.0 / 1024.0);
    let t = t.and(hit);
    let p = o.along(t, d);
    let ids = id.to_i32();

    // Normal, surface colour and material, object by object.
    let mut n = V8::default();
    let mut base = V8::default();
    let (mut ambient, mut diffuse, mut specular) = (F8::ZERO, F8::ZERO, F8::ZERO);
    let mut shin = [0u32; 8];
    let mut reach_size = F8::ZERO;
    let mut present: u32 = 0;
    for &c in candidates {
        let m = M8::of_i32(ids, c as i32);
        if !m.any() {
            continue;
        }
        present |= 1 << c.min(31);
        let obj = &scene.objects[c as usize];
        let (nc, color) = match obj.kind {
            Kind::Sphere { c: center, r, .. } => {
                let inv = F8::splat(1.0 / r);
                (p.minus(center).scale(inv), V8::splat(obj.color))
            }
            Kind::Quad { n: nn, checker: Some(_), .. } if scene.exact.is_some() && scene.exact_checker => {
                (V8::splat(nn), exact_colors(scene, c as usize, d64, t, m))
            }
            Kind::Julia { n: nn, .. } if scene.exact.is_some() || scene.exact_julia => {
                let julia = scene.julia64[c as usize].as_ref().expect("a Julia set");
                let (colors, lost) = exact_julia(julia, scene.eye, d64, t, m);
                doubt = doubt | lost;
                (V8::splat(nn), colors)
            }
            Kind::Quad { a, n: nn, s, t: ta, checker, .. } => {
                let color = match checker {
                    None => V8::splat(obj.color),
                    Some((scale, colors)) => {
                        let q = p.minus(a);
                        let (uf, vf) = (q.dot3(s) * scale[0], q.dot3(ta) * scale[1]);
                        let (u, v) = (uf.floor(), vf.floor());
                        let near_cell_edge = |x: F8, floor: F8| {
                            let frac = x - floor;
                            frac.lt(edge) | frac.gt(F8::ONE - edge)
                        };
                        doubt = doubt | (m & (near_cell_edge(uf, u) | near_cell_edge(vf, v)));
                        let sum = u + v;
                        let odd = (sum - (sum * 0.5).floor() * 2.0).gt(F8::splat(0.5));
                        V8::splat(colors[1]).or_else(odd, V8::splat(colors[0]))
                    }
                };
                (V8::splat(nn), color)
            }
            Kind::Julia { a, n: nn, s, t: ta, .. } => {
                let q = p.minus(a);
                (V8::splat(nn), julia_colors(scene, q.dot3(s), q.dot3(ta), m))
            }
            Kind::Cone { base: b, slope, .. } => {
                let q = p.minus(b);
                let r = (q.x * q.x + q.z * q.z).sqrt();
                let v = V8 { x: q.x, y: r * slope, z: q.z };
                let len = v.dot(v).sqrt();
                let nn = v.scale(F8::ONE / len);
                let apex = r.eq(F8::ZERO);
                doubt = doubt | (m & r.lt(F8::splat(scene.bands.primary)));
                (V8::splat([0.0, 1.0, 0.0]).or_else(apex, nn), V8::splat(obj.color))
            }
            Kind::Box { c: centre, half, u, w } => {
                let q = p.minus(centre);
                let (qx, qy, qz) = (q.dot3(u) * (1.0 / half[0]), q.y * (1.0 / half[1]), q.dot3(w) * (1.0 / half[2]));
                let (ax, ay, az) = (qx.abs(), qy.abs(), qz.abs());
                let on_x = ax.ge(ay) & ax.ge(az);
                let on_y = !on_x & ay.ge(az);
                let on_z = !on_x & !on_y;
                // Near an edge or corner the face, and so the normal, could be another.
                let ties = face_tie(ax, ay, az, edge) | face_tie(ax, az, ay, edge) | face_tie(ay, az, ax, edge);
                doubt = doubt | (m & ties);
                let (nx, ny, nz) = (
                    F8::ONE.copysign(qx).and(on_x),
                    F8::ONE.copysign(qy).and(on_y),
                    F8::ONE.copysign(qz).and(on_z),
                );
                // Back from the box's frame: x along u, z along w.
                let nn = V8 {
                    x: nx * u[0] + nz * w[0],
                    y: ny,
                    z: nx * u[2] + nz * w[2],
                };
                (nn, V8::splat(obj.color))
            }
        };
        n = nc.or_else(m, n);
        base = color.or_else(m, base);
        ambient = F8::splat(obj.ambient).or_else(m, ambient);
        diffuse = F8::splat(obj.diffuse).or_else(m, diffuse);
        specular = F8::splat(obj.specular).or_else(m, specular);
        reach_size = F8::splat(obj.size).or_else(m, reach_size);
        for l in 0..8 {
            if m.0[l] != 0 {
                shin[l] = obj.shininess;
            }
        }
    }
    // Light the side the ray sees.
    let d_dot_n = d.dot(n);
    doubt = doubt | (hit & d_dot_n.abs().lt(F8::splat(1.0 / 4096.0)));
    let flip = d_dot_n.gt(F8::ZERO);
    let n = V8 { x: (-n.x).or_else(flip, n.x), y: (-n.y).or_else(flip, n.y), z: (-n.z).or_else(flip, n.z) };

    let amb = scene.ambient;
    let mut cr = ambient * amb[0] * base.x;
    let mut cg = ambient * amb[1] * base.y;
    let mut cb = ambient * amb[2] * base.z;

    // Shadow rays leave from the lit side, offset by the lanes' relative spawn offset.
    let reach = t.max(reach_size).max(p.x.abs().max(p.y.abs()).max(p.z.abs()));
    let origin = p.along(reach * scene.bands.offset, n);
    let horizon = F8::splat(1.0 / 4096.0);
    let mut cast = F8::ZERO;
    let ball = Ball::of(origin, hit);
    let first_shin = shin[0];
    let one_shin = shin.iter().all(|&s| s == first_shin);
    for light in &scene.lights {
        let offset = p.from_to(light.position);
        let mut active = hit & n.dot(offset).gt(F8::ZERO);
        let dist = offset.dot(offset).sqrt();
        // A light on the surface's horizon: whether it lights the point could go either way.
        doubt = doubt | (hit & n.dot(offset).abs().lt(dist * horizon));
        if let Some((dir, cos)) = light.spot {
            let along = -offset.dot3(dir);
            doubt = doubt | (hit & (along - dist * cos).abs().lt(dist * horizon));
            active = active & along.ge(dist * cos);
        }
        if !active.any() {
            continue;
        }
        let l = offset.scale(F8::ONE / dist);
        let n_dot_l = n.dot(l);
        active = active & n_dot_l.gt(F8::ZERO);
        if !active.any() {
            continue;
        }
        // The shadow ray against the objects it may meet ([`shadow`]), its receiver skipped
        // where it cannot shadow itself.
        let t_max = dist * (1.0 - 1e-4);
        cast = cast + F8::ONE.and(active);
        let (open, [fr, fg, fb], unsure) =
            shadow(scene, (origin, &ball), l, (t_max, light.position), active, ids, present);
        doubt = doubt | unsure;
        if !open.any() {
            continue;
        }
        // Phong.
        let dif = diffuse * n_dot_l;
        // r = reflect(−l, n); r·v with v = −d.
        let r = V8 {
            x: n.x * (n_dot_l * 2.0) - l.x,
            y: n.y * (n_dot_l * 2.0) - l.y,
            z: n.z * (n_dot_l * 2.0) - l.z,
        };
        let r_dot_v = -r.dot(d);
        let hl = if one_shin {
            power(r_dot_v, first_shin)
        } else {
            let mut h = F8::ZERO;
            for l in 0..8 {
                h.0[l] = power(F8::splat(r_dot_v.0[l]), shin[l]).0[0];
            }
            h
        };
        let spec = (specular * hl).and(r_dot_v.gt(F8::ZERO) & specular.gt(F8::ZERO));
        let lc = light.color;
        cr = cr + ((dif * base.x + spec) * fr * lc[0]).and(open);
        cg = cg + ((dif * base.y + spec) * fg * lc[1]).and(open);
        cb = cb + ((dif * base.z + spec) * fb * lc[2]).and(open);
    }
    if let Some((fog, end, stretch, right)) = scene.fog {
        let side = p.dot3(right);
        let len = (p.dot(p) + side * side * stretch).sqrt();
        let amount = (len * (1.0 / end)).max(F8::ZERO).min(F8::ONE);
        cr = cr + (F8::splat(fog[0]) - cr) * amount;
        cg = cg + (F8::splat(fog[1]) - cg) * amount;
        cb = cb + (F8::splat(fog[2]) - cb) * amount;
    }
    (
        [
            cr.or_else(hit, F8::splat(miss[0])),
            cg.or_else(hit, F8::splat(miss[1])),
            cb.or_else(hit, F8::splat(miss[2])),
        ],
        t_hit,
        id,
        doubt,
        cast.to_i32().map(|c| c as u8),
    )
}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Plan;
    use crate::math::Color;
    use crate::scene::default_scene;
    use crate::trace::{Detail, Tracer};
    use crate::visibility::Candidates;

    /// The scalar path's (`max_depth` 0) and the lanes' first bounce of the default scene,
    /// 64×64 at 2×2: each sample's colour and object (−1 for none), scalar then lanes.
    fn scalar_and_lanes(exact: bool) -> Vec<((Color, i32), LaneSample)> {
        let mut scene = default_scene();
        scene.max_depth = 0;
        let plan = Plan::new(&scene);
        let mut lanes = LaneScene::new(&scene, &default_scene_shapes()).unwrap();
        if exact {
            lanes = lanes.exact_textures(default_scene());
            lanes.exact_checker = false;
        }
        let projection = scene.camera.projection(64, 64);
        let rays: Vec<_> = (0..64 * 64 * 4)
            .map(|k| {
                let (p, s) = (k / 4, k % 4);
                let x = (p % 64) as Real + 0.25 + 0.5 * (s % 2) as Real;
                let y = (p / 64) as Real + 0.25 + 0.5 * (s / 2) as Real;
                projection.ray(x, y)
            })
            .collect();
        let all: Vec<u32> = (0..scene.objects.len() as u32).collect();
        let runs: Vec<Run> = (0..rays.len())
            .step_by(64)
            .map(|start| Run {
                start,
                len: 64.min(rays.len() - start),
                candidates: all.clone(),
            })
            .collect();
        let mut scalar = Vec::new();
        let mut tracer = Tracer::new(&scene, &plan);
        for run in &runs {
            let batch = rays[run.start..run.start + run.len].iter().copied();
            tracer.trace_primaries(
                batch,
                Candidates::Among(&all),
                None,
                (Detail::Colour, None),
                |s| scalar.push((s.color, s.first.object as i32 - 1)),
            );
        }
        let dirs: Vec<Vec3> = rays.iter().map(|r| r.dir).collect();
        let mut out = vec![LaneSample::default(); rays.len()];
        first_bounce(&lanes, &runs, &dirs, &mut out);
        scalar.into_iter().zip(out).collect()
    }

    fn as_color(lane: &LaneSample) -> Color {
        Color::new(
            lane.color[0] as Real,
            lane.color[1] as Real,
            lane.color[2] as Real,
        )
    }

    /// The packets' occluder test eight objects at a time says what the one-object test says,
    /// and never passes an object that one of the packet's shadow rays meets.
    #[test]
    fn packets_pass_only_objects_no_shadow_ray_meets() {
        let scene = default_scene();
        let lanes = LaneScene::lower(&scene, scene.camera.eye).unwrap();
        let band = lanes.bands.shadow;
        let mut hash = 12345u32;
        let mut next = || {
            hash = hash.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
            (hash >> 8) as f32 / (1u32 << 24) as f32
        };
        let (mut passed_some, mut met) = (0, 0);
        let eye = f3(scene.camera.eye);
        for _ in 0..2000 {
            // Origins on or above the floor among the objects, a light above them (eye-relative).
            let (x, z) = (40.0 * next() - 20.0, -80.0 - 60.0 * next());
            let spread = 4.0 * next();
            let origin = V8 {
                x: F8(std::array::from_fn(|_| x + spread * next() - eye[0])),
                y: F8(std::array::from_fn(|_| -15.0 + spread * next() - eye[1])),
                z: F8(std::array::from_fn(|_| z + spread * next() - eye[2])),
            };
            let light = [
                80.0 * next() - 40.0 - eye[0],
                60.0 * next() - eye[1],
                -60.0 - 80.0 * next() - eye[2],
            ];
            let ball = Ball::of(origin, M8::ALL);
            let bits = ball.passed(&lanes.bounds8, light, band);
            for (i, obj) in lanes.objects.iter().enumerate() {
                let pass = bits & (1 << i) != 0;
                assert_eq!(pass, ball.passes(&obj.bounds, light, band), "object {i}");
                passed_some += usize::from(pass);
                // A passed object meets none of the rays.
                let to = V8::splat(light) - origin;
                let dist = to.dot(to).sqrt();
                let dir = to.scale(F8::ONE / dist);
                let (t, _) = intersect(&obj.kind, origin, dir, F8::ZERO, dist, F8::ZERO);
                let hits = t.lt(F8::splat(f32::INFINITY)).any();
                met += usize::from(hits);
                assert!(!(pass && hits), "object {i} passed but met");
            }
        }
        assert!(
            passed_some > 1000 && met > 100,
            "{passed_some} passed, {met} met"
        );
    }

    /// The lanes against the scalar path: the same objects hit, colours close (f32 and the
    /// Julia set's chaos allow a few samples to differ).
    #[test]
    fn lanes_first_bounce_matches_the_scalar_path() {
        let samples = scalar_and_lanes(false);
        let (mut other_object, mut far, mut se) = (0, 0, 0.0);
        for ((color, object), lane) in &samples {
            other_object += usize::from(*object != lane.object);
            let e = (*color - as_color(lane)).abs().max_element();
            far += usize::from(e > 4.0 / 255.0);
            se += e * e;
        }
        let n = samples.len();
        assert!(
            other_object * 1000 <= n,
            "{other_object} of {n} samples hit another object"
        );
        assert!(
            far * 100 <= n,
            "{far} of {n} samples off by more than 4/255"
        );
        let psnr = 10.0 * (1.0 / (se / n as Real)).log10();
        assert!(psnr >= 35.0, "PSNR {psnr:.1} dB");
    }

    /// With the Julia set in f64 (`exact_textures`), the samples both paths see on the Julia
    /// wall have the scalar path's escape counts: what still differs beyond f32 shading (far
    /// less than a step of the palette) is where a shadow edge moved. In f32 counts flip too.
    #[test]
    fn exact_julia_counts_are_the_scalar_paths() {
        const WALL: i32 = 1;
        let off = |exact: bool| {
            let samples = scalar_and_lanes(exact);
            let on_wall: Vec<_> = samples
                .iter()
                .filter(|((_, o), lane)| *o == WALL && lane.object == WALL)
                .collect();
            let differ = on_wall
                .iter()
                .filter(|((c, _), lane)| (*c - as_color(lane)).abs().max_element() > 1e-4)
                .count();
            (on_wall.len(), differ)
        };
        let (seen, differ) = off(true);
        let (_, differ_f32) = off(false);
        eprintln!(
            "{seen} samples on the wall: {differ} differ with exact counts, {differ_f32} in f32"
        );
        assert!(seen > 1000, "{seen} samples on the wall");
        assert!(differ * 1000 <= seen, "{differ} of {seen} differ");
        assert!(
            differ_f32 > 4 * differ.max(1),
            "in f32 counts flip: {differ_f32} differ"
        );
    }
}
