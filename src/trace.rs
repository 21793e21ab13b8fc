//! The recursive Whitted `trace` (the report's `main.c`): Phong lighting from every light with
//! shadows tinted by transparent objects (3.3, 3.4, 3.5), mirror reflection, transparency and
//! Snell refraction through solids (3.2), and linear fog with the vignette (3.8).
//!
//! The algorithm asks the scene only two questions, through [`Visibility`]: what a ray hits
//! first, and how much of a light reaches a point. How those are answered fast
//! ([`crate::accel`]) and where primary rays come from ([`crate::sample`]) are not its concern.
//! Primary rays are traced in batches ([`Tracer::trace_primaries`]); [`Tracer::trace`] is a
//! batch of one.

mod primary;

pub use primary::{Detail, FirstHit, PrimarySample, ShadowBits, ShadowHint, Spacing, PIXEL_BATCH};

use crate::light::LightSample;
use crate::math::{reflect, refract, spawn_ray, Color, Differentials, Ray, Real, Vec3};
use crate::scene::{FogView, Hit, Scene};
use crate::shape::Surface;
use crate::stats::RayCounts;
use crate::texture::Footprint;
use crate::visibility::{Candidates, InsideHit, ShadowRay, Visibility};

/// `r_dot_v` to the power `shininess`, the Phong highlight. Shininess is nearly always a whole
/// number, and then squaring (six products for 50) is several times cheaper than `powf`'s
/// logarithm and exponential; the two agree to a few ulps.
#[inline]
fn highlight(r_dot_v: Real, shininess: Real) -> Real {
    if shininess == shininess.trunc() && (0.0..=1024.0).contains(&shininess) {
        let (mut base, mut n, mut power) = (r_dot_v, shininess as u32, 1.0);
        while n > 0 {
            if n & 1 == 1 {
                power *= base;
            }
            base *= base;
            n >>= 1;
        }
        power
    } else {
        r_dot_v.powf(shininess)
    }
}

/// Most bounces a ray may make by total internal reflection inside one object before it is
/// given up as trapped (its light is then lost, never amplified).
const MAX_INTERNAL_BOUNCES: u32 = 8;

/// Most reflected and refracted rays one primary sample may spawn (its ray tree below the
/// primary ray; shadow rays are not counted, they are at most one per light at each node). The
/// weight cut-off ([`Cutoff::matters`]) prunes a tree whose branches each carry less than their
/// parent, but not where a material's shares add to more than 1 (reflectivity 0.5,
/// refractivity 0.45 and transparency 0.5 make 1.45): then the tree grows as 3^depth, and 20
/// nested glass spheres in a mirror box at `max_depth` 64 cast 1.7·10⁹ rays for 20×20 pixels.
/// Past the budget, the sample's remaining branches are cut (they bring nothing back), in the
/// order the tree is traced, so that the image is the same for any thread count; the samples
/// cut are counted ([`RayCounts::samples_over_budget`]) and the run warns once.
pub const RAY_TREE_BUDGET: u32 = 1 << 13;

/// Half an 8-bit step: a contribution below it cannot change a pixel by a full step.
const NEGLIGIBLE: Real = 0.5 / 255.0;

/// Decides whether a secondary ray is worth casting, from a bound on the colour any ray of the
/// scene can bring back.
#[derive(Clone, Copy, Debug)]
pub struct Cutoff {
    /// An upper bound on the colour any ray can bring back, per unit of weight.
    max_radiance: Real,
}

impl Cutoff {
    /// The cut-off for `scene`: local shading is at most ambient + Σ lights · (diffuse +
    /// specular) per unit of colour (patterns stay within [0, 1]); the background and fog
    /// colours bound the misses.
    pub fn new(scene: &Scene) -> Self {
        let light_sum: Real = scene.lights.iter().map(|l| l.color().max_element()).sum();
        let local = scene
            .objects
            .iter()
            .map(|o| {
                let m = &o.material;
                let color = m.color.max_element().max(1.0);
                m.ambient * scene.ambient.max_element() * color
                    + light_sum * (m.diffuse * color + m.specular)
            })
            .fold(0.0, Real::max);
        let misses = scene.background.max_element().max(
            scene
                .fog
                .as_ref()
                .map_or(0.0, |fog| fog.color.max_element()),
        );
        Self {
            max_radiance: local.max(misses),
        }
    }

    /// Whether a ray whose colour will be scaled by `weight`, with `levels` of recursion below
    /// it, could still change the pixel. Each level adds at most `max_radiance` per unit weight
    /// (reflection and transmission shares are at most the weight they are given).
    #[inline]
    pub fn matters(&self, weight: Real, levels: u32) -> bool {
        weight * self.max_radiance * (levels + 1) as Real >= NEGLIGIBLE
    }
}

/// What a primary sample knows of its shadow rays before casting them, and what it keeps of
/// them: the hook through which adaptive sampling reuses the shadow answers of a square's
/// corners and records a corner's own ([`crate::sample`]). Secondary rays use [`Unrecorded`].
trait ShadowLog {
    /// The filter of light `light` at the point, if it is known without casting its ray.
    fn known(&self, light: usize) -> Option<Color>;
    /// Light `light` faces the point and `filter` of it gets through.
    fn record(&mut self, light: usize, filter: Color);
}

/// Shadow rays cast and nothing kept: the secondary rays'.
#[derive(Clone, Copy, Debug, Default)]
struct Unrecorded;

impl ShadowLog for Unrecorded {
    #[inline(always)]
    fn known(&self, _light: usize) -> Option<Color> {
        None
    }
    #[inline(always)]
    fn record(&mut self, _light: usize, _filter: Color) {}
}

/// Traces rays through one scene, asking `V` what they meet, and counts them.
pub struct Tracer<'a, V: ?Sized> {
    scene: &'a Scene,
    visibility: &'a V,
    cutoff: Cutoff,
    /// The scene's fog as its camera sees it.
    fog: Option<FogView>,
    /// The solids the ray being traced runs inside: set around the recursion into a solid and
    /// restored after it, so that a path's value stays small.
    media: Media,
    /// The primary samples of the batch being traced.
    scratch: primary::Scratch<'a>,
    /// Reflected and refracted rays the sample being traced has spawned so far
    /// ([`RAY_TREE_BUDGET`]); one past the budget once the sample has been counted as cut.
    spawned: u32,
    /// The first bounce in f32 lanes, for the scenes and cameras that have one
    /// ([`Self::with_lanes`]).
    lanes: Option<&'a crate::lanes::LaneScene>,
    /// Rays cast so far by this tracer.
    pub counts: RayCounts,
}

impl<'a, V: Visibility + ?Sized> Tracer<'a, V> {
    /// A tracer over `scene` whose rays `visibility` answers, with zeroed counters.
    pub fn new(scene: &'a Scene, visibility: &'a V) -> Self {
        Self {
            scene,
            visibility,
            cutoff: Cutoff::new(scene),
            fog: scene.fog.as_ref().map(|fog| fog.seen_by(&scene.camera)),
            media: Media::NONE,
            scratch: primary::Scratch::default(),
            spawned: 0,
            lanes: None,
            counts: RayCounts::default(),
        }
    }

    /// The tracer with the first bounce of its primary rays in f32 lanes where `lanes` (the
    /// same scene, seen from the camera whose rays it traces) can give it: samples whose
    /// colour is all they need, textures point-sampled, no shadow hint. What the lanes doubt,
    /// and hits that send secondary rays, the scalar path traces as before.
    pub fn with_lanes(self, lanes: Option<&'a crate::lanes::LaneScene>) -> Self {
        Self { lanes, ..self }
    }

    /// The scene traced.
    pub fn scene(&self) -> &'a Scene {
        self.scene
    }

    /// What answers this tracer's ray queries.
    pub fn visibility(&self) -> &'a V {
        self.visibility
    }

    /// The colour seen along the primary ray `ray` from the eye, fog included (the report's
    /// `trace(ray, 0)`): a batch of one primary sample ([`Self::trace_primaries`]).
    pub fn trace(&mut self, ray: &Ray) -> Color {
        let mut color = Color::ZERO;
        self.trace_primaries([*ray], Candidates::Any, None, (Detail::Colour, None), |s| {
            color = s.color
        });
        color
    }

    /// The colour along `ray`, the next segment of `path`, whose differentials are `diff` when
    /// textures are filtered.
    fn trace_path(&mut self, ray: &Ray, path: Path, diff: Option<&Differentials>) -> Color {
        let hit = match self.media.innermost() {
            Some(medium) => {
                let inside = self.visibility.nearest_hit_inside(
                    self.scene,
                    ray,
                    medium.index as usize,
                    &mut self.counts,
                );
                return self.continue_inside(ray, inside.hit, medium.index, path, diff);
            }
            None => self
                .visibility
                .nearest_hit(self.scene, ray, &mut self.counts),
        };
        self.follow(ray, hit.as_ref(), path, (None, None), diff, &mut Unrecorded)
    }

    /// The colour along `ray`, which runs inside the solid `solid` (the innermost of the media)
    /// and meets `hit` first.
    fn continue_inside(
        &mut self,
        ray: &Ray,
        hit: Option<Hit<'a>>,
        solid: u32,
        path: Path,
        diff: Option<&Differentials>,
    ) -> Color {
        match hit {
            Some(hit) => self.follow(ray, Some(&hit), path, (None, None), diff, &mut Unrecorded),
            // Rounding let the ray slip out of the solid: it carries on outside.
            None => self.within(self.media.left(solid), |t| t.trace_path(ray, path, diff)),
        }
    }

    /// The colour along `ray`, which meets `hit` first: the background or fog for a miss.
    /// `known` is what the primary batch found already: the hit's surface, if looked up, and
    /// the footprint of its differentials on it, if found; `diff` the ray's differentials, if
    /// textures are filtered.
    #[inline]
    fn follow(
        &mut self,
        ray: &Ray,
        hit: Option<&Hit<'a>>,
        path: Path,
        known: (Option<&Surface>, Option<&Footprint>),
        diff: Option<&Differentials>,
        log: &mut impl ShadowLog,
    ) -> Color {
        let (surface, footprint) = known;
        let scene = self.scene;
        let Some(hit) = hit else {
            // A miss is infinitely far: behind the fog, if there is one.
            return scene.fog.as_ref().map_or(scene.background, |fog| fog.color);
        };
        let path = match &self.fog {
            Some(fog) => path.along(fog.weighted_length(hit.point - ray.origin)),
            None => path,
        };
        // Differentials go on only where something needs them: a texture here, or the rays
        // this hit sends on (a hit without either ends its path's differentials).
        let m = &hit.object.material;
        let spread = diff
            .filter(|_| {
                (hit.object.varies() && surface.is_none())
                    || m.reflectivity > 0.0
                    || m.transmits()
                    || self.media.len > 0
            })
            .map(|d| match footprint {
                Some(f) => Spread {
                    incoming: *d,
                    dp: [f.dpdx, f.dpdy],
                },
                None => Spread::at(d, ray, hit),
            });
        if let Some(medium) = self.media.of(hit.index) {
            if ray.dir.dot(hit.normal) > 0.0 {
                // The far side of a solid the ray runs in: an interface, nothing of its own.
                return self.leave(ray, hit, medium.ior, path, spread.as_ref());
            }
        }
        let base = match surface {
            Some(surface) => surface.color,
            None => {
                let footprint = spread.as_ref().map(Spread::footprint);
                let object = hit.object;
                object
                    .surface_at(ray, hit.t, hit.point, footprint.as_ref())
                    .color
            }
        };
        self.shade(ray, hit, base, path, spread.as_ref(), log)
    }

    /// The colour at `hit`, whose surface colour is `base`: its own light, fogged by the path
    /// that reaches it, plus what it transmits and reflects.
    fn shade(
        &mut self,
        ray: &Ray,
        hit: &Hit<'a>,
        base: Color,
        path: Path,
        spread: Option<&Spread>,
        log: &mut impl ShadowLog,
    ) -> Color {
        // Light the side the ray sees: the inside of an open cone, the back of a quad.
        let n = hit.normal_facing(ray.dir);
        let mut color = self.direct_light(ray, hit, n, base, log);
        if let Some(fog) = &self.fog {
            color = color.lerp(fog.color, fog.amount_at(path.travelled));
        }
        self.secondary(ray, hit, base, color, path, spread)
    }

    /// The colour of a primary sample on `hit` (found in f64) whose own light, fogged, the
    /// f32 lanes gave as `local`: that plus what its secondary rays bring, as [`Self::shade`]
    /// adds them.
    pub(crate) fn beyond_first_bounce(&mut self, ray: &Ray, hit: &Hit<'a>, local: Color) -> Color {
        let path = match &self.fog {
            Some(fog) => Path::EYE.along(fog.weighted_length(hit.point - ray.origin)),
            None => Path::EYE,
        };
        let base = hit.object.surface_at(ray, hit.t, hit.point, None).color;
        self.secondary(ray, hit, base, local, path, None)
    }

    /// `color`, the light of `hit` itself (whose surface colour is `base`), with what the hit
    /// transmits and reflects.
    #[inline]
    fn secondary(
        &mut self,
        ray: &Ray,
        hit: &Hit<'a>,
        base: Color,
        mut color: Color,
        path: Path,
        spread: Option<&Spread>,
    ) -> Color {
        let m = &hit.object.material;
        let n = hit.normal_facing(ray.dir);
        if path.depth >= self.scene.max_depth {
            return color;
        }
        // Whether a secondary ray of this share of the colour can still change the pixel.
        let levels = self.scene.max_depth - path.depth - 1;
        let cutoff = self.cutoff;
        let worth = |share: Real, tint: Real| {
            share > 0.0 && cutoff.matters(path.share(share, tint), levels)
        };
        if m.transmits() {
            let tint = base.max_element();
            let mut through = Color::ZERO;
            for (share, ior) in [(m.transparency, 1.0), (m.refractivity, m.refractive_index)] {
                if worth(share, tint) {
                    if self.spawn() {
                        let next = path.bounce(share, tint);
                        through += share * self.transmit(ray, hit, ior, next, spread);
                    }
                } else if share > 0.0 {
                    self.counts.rays_cut += 1;
                }
            }
            color = m.local_weight() * color + base * through;
        }
        if worth(m.reflectivity, 1.0) {
            if !self.spawn() {
                return color;
            }
            self.counts.reflected += 1;
            let reflected = hit.spawn_ray(reflect(ray.dir, n));
            let next = path.bounce(m.reflectivity, 1.0);
            let diff = spread.map(|s| {
                let facing = if n == hit.normal { 1.0 } else { -1.0 };
                let dn = s.normal_change(ray, hit).map(|v| v * facing);
                s.incoming.reflected(ray.dir, n, s.dp, dn)
            });
            color += m.reflectivity * self.trace_path(&reflected, next, diff.as_ref());
        } else if m.reflectivity > 0.0 {
            self.counts.rays_cut += 1;
        }
        color
    }

    /// Ambient plus, for each light that reaches the point, Phong diffuse and specular scaled by
    /// the filter of whatever transparent objects the shadow ray crossed (report 3.3, 3.4).
    /// `n` is the unit normal on the side the ray sees. Shadow answers that `log` knows are
    /// taken from it instead of casting their rays.
    fn direct_light(
        &mut self,
        ray: &Ray,
        hit: &Hit<'_>,
        n: Vec3,
        base: Color,
        log: &mut impl ShadowLog,
    ) -> Color {
        let m = &hit.object.material;
        let mut color = m.ambient * self.scene.ambient * base;
        // Every shadow ray leaves on the lit side, the side `n` faces: one origin for all.
        let shadow_origin = hit.spawn_origin(n);
        for (i, light) in self.scene.lights.iter().enumerate() {
            // None also when the light is behind the surface: then there is nothing to shadow.
            let Some(sample) = light.sample_facing(hit.point, Some(n)) else {
                self.counts.shadow_rays_skipped += 1;
                continue;
            };
            let n_dot_l = n.dot(sample.to_light);
            if n_dot_l <= 0.0 {
                self.counts.shadow_rays_skipped += 1;
                continue; // the same test after rounding, for the last ulp
            }
            let filter = match log.known(i) {
                Some(filter) => {
                    self.counts.shadow_rays_reused += 1;
                    filter
                }
                None => self.shadow(i, hit, shadow_origin, &sample),
            };
            log.record(i, filter);
            if filter == Color::ZERO {
                continue;
            }
            let mut phong = m.diffuse * n_dot_l * base;
            if m.specular > 0.0 {
                let r_dot_v = reflect(-sample.to_light, n).dot(-ray.dir);
                if r_dot_v > 0.0 {
                    phong += Color::splat(m.specular * highlight(r_dot_v, m.shininess));
                }
            }
            color += sample.color * filter * phong;
        }
        color
    }

    /// The filter of light `light` at `hit`: the shadow ray from `origin` towards it.
    #[inline]
    fn shadow(&mut self, light: usize, hit: &Hit<'_>, origin: Vec3, sample: &LightSample) -> Color {
        self.counts.shadow += 1;
        let shadow = ShadowRay {
            light,
            ray: Ray {
                origin,
                dir: sample.to_light,
            },
            sample,
            receiver: hit,
        };
        self.visibility
            .transmittance(self.scene, &shadow, &mut self.counts)
    }

    /// The colour seen through the object hit, passing in with relative index `ior` (1 for plain
    /// transparency) and out again (report 3.2). A surface that encloses no volume (a quad, the
    /// open cone) is a thin sheet: light passes it unbent.
    ///
    /// Inside a solid the ray meets whatever it meets first, as any ray does: the solid's far
    /// side, where it leaves ([`Self::leave`]), or an object inside the solid or cutting into it,
    /// which is then lit and shaded as any hit, and whose rays leave the solid where they meet
    /// it from inside. The index ratio at every interface is the solid's against the outside,
    /// index 1 (docs/scene-format.md, "Transparent solids"): exact for anything inside one
    /// glass and for index-1 solids anywhere, not for one glass inside or through another of a
    /// different index.
    fn transmit(
        &mut self,
        ray: &Ray,
        hit: &Hit<'a>,
        ior: Real,
        path: Path,
        spread: Option<&Spread>,
    ) -> Color {
        self.counts.refracted += 1;
        if !hit.object.shape.encloses_volume() {
            let diff = spread.map(|s| s.incoming.passed(s.dp));
            return self.trace_path(&hit.spawn_ray(ray.dir), path, diff.as_ref());
        }
        if ray.dir.dot(hit.normal) >= 0.0 {
            // Already inside, on a path that did not come in through this surface (a camera
            // placed in the glass): this hit is the way out.
            return self.leave(ray, hit, ior, path, spread);
        }
        match refract(ray.dir, hit.normal, 1.0 / ior) {
            Some(dir) => {
                let inside = hit.spawn_ray(dir.normalize());
                let diff = spread.and_then(|s| {
                    let dn = s.normal_change(ray, hit);
                    s.incoming
                        .refracted(ray.dir, hit.normal, 1.0 / ior, s.dp, dn)
                });
                let first = self.visibility.nearest_hit_inside(
                    self.scene,
                    &inside,
                    hit.index,
                    &mut self.counts,
                );
                if !first.others_inside {
                    return self.cross_empty(hit, inside, first, ior, path, diff);
                }
                let media = self.media.entered(Medium::new(hit.index, ior));
                self.within(media, |t| {
                    t.continue_inside(&inside, first.hit, hit.index as u32, path, diff.as_ref())
                })
            }
            None => Color::ZERO, // ior < 1 beyond the critical angle
        }
    }

    /// What [`Self::transmit`] gives for a solid that nothing reaches into, from `inside`, the
    /// ray just refracted into it, which meets `first`: the same as the general recursion
    /// (which would meet only the solid's far side), in a loop that skips its bookkeeping.
    fn cross_empty(
        &mut self,
        solid: &Hit<'a>,
        inside: Ray,
        first: InsideHit<'a>,
        ior: Real,
        path: Path,
        diff: Option<Differentials>,
    ) -> Color {
        let (mut inside, mut path, mut next, mut diff) = (inside, path, Some(first), diff);
        for _ in 0..MAX_INTERNAL_BOUNCES {
            let found = match next.take() {
                Some(found) => found,
                None => self.visibility.nearest_hit_inside(
                    self.scene,
                    &inside,
                    solid.index,
                    &mut self.counts,
                ),
            };
            let Some(far) = found.hit else {
                // Rounding let the ray slip out through the entry point: it carries on.
                return self.trace_path(&inside, path, diff.as_ref());
            };
            if far.index != solid.index {
                // Not empty after all: the general way.
                let media = self.media.entered(Medium::new(solid.index, ior));
                return self.within(media, |t| {
                    t.follow(
                        &inside,
                        Some(&far),
                        path,
                        (None, None),
                        diff.as_ref(),
                        &mut Unrecorded,
                    )
                });
            }
            if let Some(fog) = &self.fog {
                // As `follow` measures it, so that both ways give the same bits.
                path = path.along(fog.weighted_length(far.point - inside.origin));
            }
            let spread = diff.as_ref().map(|d| Spread::at(d, &inside, &far));
            match out_of(&inside, &far, ior, spread.as_ref()) {
                (Exit::Out, out, out_diff) => {
                    return self.trace_path(&out, path, out_diff.as_ref())
                }
                (Exit::Back, back, back_diff) => {
                    if !self.spawn() {
                        return Color::ZERO;
                    }
                    self.counts.refracted += 1;
                    (inside, diff) = (back, back_diff);
                }
            }
        }
        Color::ZERO
    }

    /// The colour of `ray` meeting `hit` from inside its solid, whose index against the outside
    /// is `ior`: the refracted ray out, or, while Snell's law allows no exit, the ray reflected
    /// back inside (total internal reflection, at most [`MAX_INTERNAL_BOUNCES`] times).
    fn leave(
        &mut self,
        ray: &Ray,
        hit: &Hit<'a>,
        ior: Real,
        path: Path,
        spread: Option<&Spread>,
    ) -> Color {
        match out_of(ray, hit, ior, spread) {
            (Exit::Out, out, diff) => self.within(self.media.left(hit.index as u32), |t| {
                t.trace_path(&out, path, diff.as_ref())
            }),
            (Exit::Back, back, diff) => {
                if self.media.bounces + 1 >= MAX_INTERNAL_BOUNCES || !self.spawn() {
                    return Color::ZERO;
                }
                self.counts.refracted += 1;
                let media = self.media.reflected(Medium::new(hit.index, ior));
                self.within(media, |t| t.trace_path(&back, path, diff.as_ref()))
            }
        }
    }

    /// Whether the sample being traced may spawn one more reflected or refracted ray, which it
    /// then has ([`RAY_TREE_BUDGET`]); the first refusal counts the sample as cut.
    #[inline]
    fn spawn(&mut self) -> bool {
        if self.spawned < RAY_TREE_BUDGET {
            self.spawned += 1;
            return true;
        }
        if self.spawned == RAY_TREE_BUDGET {
            self.spawned += 1;
            self.counts.samples_over_budget += 1;
        }
        false
    }

    /// `f` run with the media set to `media`, the tracer's own restored after.
    #[inline]
    fn within(&mut self, media: Media, f: impl FnOnce(&mut Self) -> Color) -> Color {
        let saved = std::mem::replace(&mut self.media, media);
        let color = f(self);
        self.media = saved;
        color
    }
}

/// Which way a ray goes on at the surface of the solid it runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Exit {
    /// Refracted out.
    Out,
    /// Reflected back inside: Snell's law allows no exit (total internal reflection).
    Back,
}

/// Where `ray` goes on at `hit`, the surface of a solid of index `ior` (against the outside) met
/// from inside: which way, the ray, and its differentials if `spread` has the incoming ones.
#[inline]
fn out_of(
    ray: &Ray,
    hit: &Hit<'_>,
    ior: Real,
    spread: Option<&Spread>,
) -> (Exit, Ray, Option<Differentials>) {
    let (p, n, reach) = (hit.point, hit.normal, hit.reach());
    let dn = || spread.map(|s| (s, s.normal_change(ray, hit)));
    // The outward normal faces away from the inner ray; Snell wants the facing one.
    match refract(ray.dir, -n, ior) {
        Some(dir) => (
            Exit::Out,
            spawn_ray(p, reach, n, dir.normalize()),
            dn().and_then(|(s, dn)| s.incoming.refracted(ray.dir, -n, ior, s.dp, dn.map(|v| -v))),
        ),
        None => (
            Exit::Back,
            spawn_ray(p, reach, n, reflect(ray.dir, n)),
            dn().map(|(s, dn)| s.incoming.reflected(ray.dir, n, s.dp, dn)),
        ),
    }
}

/// A ray's differentials where it met a surface: the incoming ones and the hit point's own
/// derivatives, from which the footprint and the outgoing rays' differentials follow.
#[derive(Clone, Copy, Debug)]
struct Spread {
    /// The differentials of the ray that hit.
    incoming: Differentials,
    /// ∂p/∂x and ∂p/∂y of the hit point ([`Differentials::at_hit`]).
    dp: [Vec3; 2],
}

impl Spread {
    /// The spread where `ray`, with differentials `diff`, met `hit`.
    #[inline]
    fn at(diff: &Differentials, ray: &Ray, hit: &Hit<'_>) -> Self {
        let shape = &hit.object.shape;
        let plane = shape.geometric_normal(ray, hit.t, hit.point, hit.normal);
        Self {
            incoming: *diff,
            dp: diff.at_hit(ray.dir, hit.t, plane),
        }
    }

    /// The patch of surface the sample stands for.
    #[inline]
    fn footprint(&self) -> Footprint {
        Footprint {
            dpdx: self.dp[0],
            dpdy: self.dp[1],
        }
    }

    /// The derivatives of the outward normal at `hit`, which `ray` found.
    #[inline]
    fn normal_change(&self, ray: &Ray, hit: &Hit<'_>) -> [Vec3; 2] {
        let shape = &hit.object.shape;
        self.dp
            .map(|dp| shape.normal_change(ray, hit.t, hit.point, dp))
    }
}

/// A solid a ray runs inside and the index of its surface against the outside.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Medium {
    /// Its refractive index against the outside (1 for plain transparency).
    ior: Real,
    /// The solid's index in [`Scene::objects`].
    index: u32,
}

impl Medium {
    fn new(index: usize, ior: Real) -> Self {
        Self {
            ior,
            index: index as u32,
        }
    }
}

/// How many solids inside one another a ray keeps track of; entering one more forgets the
/// outermost, whose far side then counts as a surface met from inside (lit and shaded).
const MAX_MEDIA: usize = 4;

/// The solids a ray runs inside, having entered them through their surfaces, the innermost
/// last: a ray that meets one of them from inside is at its far side.
#[derive(Clone, Copy, Debug)]
struct Media {
    items: [Medium; MAX_MEDIA],
    len: usize,
    /// Total internal reflections since the ray last entered or left a solid.
    bounces: u32,
}

impl Media {
    /// Outside every solid.
    const NONE: Self = Self {
        items: [Medium { ior: 1.0, index: 0 }; MAX_MEDIA],
        len: 0,
        bounces: 0,
    };

    /// The solid entered last.
    #[inline]
    fn innermost(&self) -> Option<Medium> {
        self.len.checked_sub(1).map(|last| self.items[last])
    }

    /// The medium of object `index`, if the ray runs inside it.
    #[inline]
    fn of(&self, index: usize) -> Option<Medium> {
        self.items[..self.len]
            .iter()
            .find(|m| m.index as usize == index)
            .copied()
    }

    /// These media with `medium` entered.
    fn entered(mut self, medium: Medium) -> Self {
        if self.len == MAX_MEDIA {
            self.items.rotate_left(1);
            self.len -= 1;
        }
        self.items[self.len] = medium;
        self.len += 1;
        self.bounces = 0;
        self
    }

    /// These media after a total internal reflection inside `medium`.
    fn reflected(self, medium: Medium) -> Self {
        let mut media = match self.of(medium.index as usize) {
            Some(_) => self,
            None => self.entered(medium),
        };
        media.bounces = self.bounces + 1;
        media
    }

    /// These media with object `index` left.
    fn left(mut self, index: u32) -> Self {
        if let Some(at) = self.items[..self.len].iter().position(|m| m.index == index) {
            self.items.copy_within(at + 1..self.len, at);
            self.len -= 1;
        }
        self.bounces = 0;
        self
    }
}

/// Where a ray's path from the eye stands: how deep in the recursion, how long as the fog counts
/// it, and with what weight its colour will count in the pixel.
#[derive(Clone, Copy, Debug)]
struct Path {
    /// 0 for a primary ray.
    depth: u32,
    /// Fog-weighted length so far ([`crate::scene::FogView::weighted_length`]).
    travelled: Real,
    /// The share of the pixel this path's colour makes up.
    weight: Real,
}

impl Path {
    /// A primary ray, leaving the eye.
    const EYE: Self = Self {
        depth: 0,
        travelled: 0.0,
        weight: 1.0,
    };

    /// The path after `length` more (fog-weighted).
    #[inline]
    fn along(self, length: Real) -> Self {
        Self {
            travelled: self.travelled + length,
            ..self
        }
    }

    /// The weight in the pixel of `share` of this path's colour, tinted by `tint`.
    #[inline]
    fn share(self, share: Real, tint: Real) -> Real {
        self.weight * share * tint
    }

    /// The path continued by a secondary ray that carries `share` of its colour, tinted by
    /// `tint`.
    #[inline]
    fn bounce(self, share: Real, tint: Real) -> Self {
        Self {
            depth: self.depth + 1,
            weight: self.share(share, tint),
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::Light;
    use crate::material::Material;
    use crate::scene::Object;
    use crate::shape::{Cuboid, Sphere};
    use crate::visibility::Linear;

    /// Glass spheres one inside another in a mirror box around the eye, whose shares add to
    /// 1.45: the weight cut-off prunes nothing, and the ray tree grows as 3^depth.
    fn nested_glass(spheres: usize, max_depth: u32) -> Scene {
        let glass = Material {
            color: Color::ONE,
            reflectivity: 0.5,
            refractivity: 0.45,
            transparency: 0.5,
            refractive_index: 1.5,
            ..Material::default()
        };
        let mirror = Material {
            reflectivity: 0.95,
            ..Material::default()
        };
        let mut scene = Scene {
            max_depth,
            lights: vec![Light::point(Vec3::new(-20.0, 20.0, -20.0), Color::ONE)],
            ..Scene::default()
        };
        for k in 0..spheres {
            let radius = 10.0 - 9.0 * k as Real / spheres as Real;
            let sphere = Sphere::new(Vec3::new(0.0, 0.0, -60.0), radius);
            scene.objects.push(Object::new(sphere, glass.clone()));
        }
        let room = Cuboid::new(Vec3::new(0.0, 0.0, -45.0), Vec3::new(30.0, 30.0, 55.0), 0.0);
        scene.objects.push(Object::new(room, mirror));
        scene
    }

    /// A primary ray of `scene` near the image's centre, traced alone: colour and counters.
    fn trace_one(scene: &Scene) -> (Color, RayCounts) {
        let mut tracer = Tracer::new(scene, &Linear);
        let ray = scene.camera.projection(20, 20).ray(10.3, 9.6);
        let color = tracer.trace(&ray);
        (color, tracer.counts)
    }

    #[test]
    fn a_ray_tree_past_the_budget_is_cut_at_the_same_ray_every_time() {
        let scene = nested_glass(6, 64);
        let (color, counts) = trace_one(&scene);
        // Every secondary ray the budget allows was cast, and not one more.
        assert_eq!(counts.reflected + counts.refracted, RAY_TREE_BUDGET as u64);
        assert_eq!(counts.samples_over_budget, 1);
        assert!(color.is_finite() && color.max_element() > 0.0, "{color:?}");
        // The same cut, colour and counters again, and for the next sample too: the budget is
        // per sample, not per tracer.
        let mut tracer = Tracer::new(&scene, &Linear);
        let ray = scene.camera.projection(20, 20).ray(10.3, 9.6);
        let (first, second) = (tracer.trace(&ray), tracer.trace(&ray));
        assert_eq!((first, second), (color, color));
        assert_eq!(tracer.counts.samples_over_budget, 2);
        assert_eq!(
            tracer.counts.reflected + tracer.counts.refracted,
            2 * RAY_TREE_BUDGET as u64
        );
    }

    #[test]
    fn a_ray_tree_within_the_budget_is_traced_whole() {
        // Shallow enough that the whole tree fits: the budget changes nothing.
        let scene = nested_glass(2, 5);
        let (_, counts) = trace_one(&scene);
        let spawned = counts.reflected + counts.refracted;
        assert!(
            spawned > 20 && spawned < RAY_TREE_BUDGET as u64,
            "{spawned}"
        );
        assert_eq!(counts.samples_over_budget, 0);
    }

    #[test]
    fn highlight_is_the_power_for_whole_and_fractional_exponents() {
        for &x in &[0.0, 1e-3, 0.37, 0.9, 0.999_999, 1.0] {
            for &n in &[0.0, 1.0, 2.0, 7.0, 50.0, 100.0, 1000.0, 2.5, 1e4] {
                let (got, want) = (highlight(x, n), x.powf(n));
                assert!(
                    (got - want).abs() <= 1e-13 * want.abs() + 1e-300,
                    "{x}^{n}: {got} against {want}"
                );
            }
        }
        assert_eq!(highlight(0.5, 3.0), 0.125);
    }
}
