//! Numerical stability under stress (docs/accuracy.md lists the invariants and their bounds).
//!
//! Seeded and deterministic: proptest runners with a fixed ChaCha seed and no failure files.
//! Every shape meets ≥ 100,000 rays per run, over radii 1e-3..1e4 and origins 1e-3..1e5 units
//! away, aimed, tangent, from inside and from the surface itself.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::cell::Cell;
use whitted::accel::Plan;
use whitted::light::Light;
use whitted::material::Material;
use whitted::math::{spawn_ray, Color, Ray, Real, Similarity, Vec3};
use whitted::render::{render_image, RenderSettings};
use whitted::scene::{default_scene, Object, Scene};
use whitted::shape::{Cone, Cuboid, JuliaPlane, Plane, Shape, Sphere};
use whitted::trace::Tracer;

const EPS: Real = Real::EPSILON;

/// Surface error bounds per shape (in `NAMES` order), in units of machine epsilon times the scale
/// of the query (the largest of the origin's and the shape's coordinates, the shape's size and
/// the hit distance). The cone's is larger: near its apex the two nappes of the quadric meet and
/// the roots are ill-conditioned. `--nocapture` prints the worst cases measured.
const SURFACE_BOUND_ULPS: [Real; 5] = [16.0, 1024.0, 16.0, 16.0, 16.0];

fn runner(cases: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

/// A unit vector from two numbers in [0, 1).
fn unit(u: Real, v: Real) -> Vec3 {
    let z = 2.0 * u - 1.0;
    let phi = std::f64::consts::TAU as Real * v;
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

/// Any unit vector perpendicular to unit `n`, chosen by `a` in [0, 1).
fn tangent(n: Vec3, a: Real) -> Vec3 {
    let helper = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let t1 = n.cross(helper).normalize();
    let t2 = n.cross(t1);
    let phi = std::f64::consts::TAU as Real * a;
    phi.cos() * t1 + phi.sin() * t2
}

/// A shape under test with the analytic facts the checks need.
trait Probe {
    fn shape(&self) -> &dyn Shape;
    /// A point on the surface and its outward normal, from parameters in [0, 1).
    fn surface(&self, u: Real, v: Real) -> (Vec3, Vec3);
    /// Distance of `p` from the surface (or a bound on it).
    fn surface_error(&self, p: Vec3) -> Real;
    /// A point strictly inside, if the shape has an inside.
    fn interior(&self, u: Real, v: Real, w: Real) -> Option<Vec3>;
    /// Whether `n` at `p` points out of the shape.
    fn outward(&self, p: Vec3, n: Vec3) -> bool;
    /// Largest coordinate magnitude or size involved.
    fn scale(&self) -> Real;
    /// A copy of the shape, to put in a scene.
    fn boxed(&self) -> Box<dyn Shape>;
}

struct SphereProbe(Sphere);

impl Probe for SphereProbe {
    fn shape(&self) -> &dyn Shape {
        &self.0
    }
    fn surface(&self, u: Real, v: Real) -> (Vec3, Vec3) {
        let n = unit(u, v);
        (self.0.center + self.0.radius * n, n)
    }
    fn surface_error(&self, p: Vec3) -> Real {
        ((p - self.0.center).length() - self.0.radius).abs()
    }
    fn interior(&self, u: Real, v: Real, w: Real) -> Option<Vec3> {
        Some(self.0.center + 0.99 * w * self.0.radius * unit(u, v))
    }
    fn outward(&self, p: Vec3, n: Vec3) -> bool {
        n.dot(p - self.0.center) > 0.0
    }
    fn scale(&self) -> Real {
        self.0.center.abs().max_element() + self.0.radius
    }
    fn boxed(&self) -> Box<dyn Shape> {
        Box::new(self.0.clone())
    }
}

struct ConeProbe(Cone);

impl Probe for ConeProbe {
    fn shape(&self) -> &dyn Shape {
        &self.0
    }
    fn surface(&self, u: Real, v: Real) -> (Vec3, Vec3) {
        let c = &self.0;
        let y = u * c.height;
        let r = c.radius * (1.0 - u);
        let phi = std::f64::consts::TAU as Real * v;
        let p = c.base + Vec3::new(r * phi.cos(), y, r * phi.sin());
        let n = Vec3::new(phi.cos(), c.radius / c.height, phi.sin()).normalize();
        (p, n)
    }
    fn surface_error(&self, p: Vec3) -> Real {
        let c = &self.0;
        let q = p - c.base;
        let r = (q.x * q.x + q.z * q.z).sqrt();
        let expected = c.radius * (1.0 - q.y / c.height);
        // Radial error times cos θ is the distance to the side; outside the height range the
        // distance to the nearest rim or apex counts too.
        let cos = c.height / (c.height * c.height + c.radius * c.radius).sqrt();
        let side = (r - expected).abs() * cos;
        let beyond = (-q.y).max(q.y - c.height).max(0.0);
        side.max(beyond)
    }
    fn interior(&self, u: Real, v: Real, w: Real) -> Option<Vec3> {
        let (p, _) = self.surface(0.05 + 0.9 * u, v);
        let axis = Vec3::new(self.0.base.x, p.y, self.0.base.z);
        Some(axis + (0.05 + 0.9 * w) * (p - axis))
    }
    fn outward(&self, p: Vec3, n: Vec3) -> bool {
        let radial = Vec3::new(p.x - self.0.base.x, 0.0, p.z - self.0.base.z);
        radial.length() == 0.0 || n.dot(radial) > 0.0
    }
    fn scale(&self) -> Real {
        self.0.base.abs().max_element() + self.0.radius + self.0.height
    }
    fn boxed(&self) -> Box<dyn Shape> {
        Box::new(self.0.clone())
    }
}

struct CubeProbe {
    cube: Cuboid,
    center: Vec3,
    half: Vec3,
    angle: Real,
}

impl CubeProbe {
    fn new(center: Vec3, half: Vec3, angle: Real) -> Self {
        Self {
            cube: Cuboid::new(center, half, angle),
            center,
            half,
            angle,
        }
    }
    fn to_local(&self, v: Vec3) -> Vec3 {
        let (s, c) = self.angle.sin_cos();
        Vec3::new(c * v.x - s * v.z, v.y, s * v.x + c * v.z)
    }
    fn to_world(&self, v: Vec3) -> Vec3 {
        let (s, c) = self.angle.sin_cos();
        Vec3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
    }
}

impl Probe for CubeProbe {
    fn shape(&self) -> &dyn Shape {
        &self.cube
    }
    fn surface(&self, u: Real, v: Real) -> (Vec3, Vec3) {
        // Pick a face by u, a point on it by v and a second hash of u.
        let face = ((u * 6.0) as usize).min(5);
        let a = (u * 6.0).fract() * 2.0 - 1.0;
        let b = v * 2.0 - 1.0;
        let axis = face % 3;
        let sign = if face < 3 { 1.0 } else { -1.0 };
        let mut local = Vec3::ZERO;
        let mut n = Vec3::ZERO;
        local[axis] = sign * self.half[axis];
        n[axis] = sign;
        local[(axis + 1) % 3] = a * self.half[(axis + 1) % 3];
        local[(axis + 2) % 3] = b * self.half[(axis + 2) % 3];
        (self.center + self.to_world(local), self.to_world(n))
    }
    fn surface_error(&self, p: Vec3) -> Real {
        let q = self.to_local(p - self.center).abs() - self.half;
        // Signed distance of a box (Quilez): exact outside, max of the slabs inside.
        let outside = q.max(Vec3::ZERO).length();
        let inside = q.max_element().min(0.0);
        (outside + inside).abs()
    }
    fn interior(&self, u: Real, v: Real, w: Real) -> Option<Vec3> {
        let local = Vec3::new(2.0 * u - 1.0, 2.0 * v - 1.0, 2.0 * w - 1.0) * 0.99 * self.half;
        Some(self.center + self.to_world(local))
    }
    fn outward(&self, p: Vec3, n: Vec3) -> bool {
        n.dot(p - self.center) > 0.0
    }
    fn scale(&self) -> Real {
        self.center.abs().max_element() + self.half.length()
    }
    fn boxed(&self) -> Box<dyn Shape> {
        Box::new(self.cube.clone())
    }
}

struct QuadProbe<S: Clone> {
    shape: S,
    corner: Vec3,
    e1: Vec3,
    e2: Vec3,
}

impl<S: Shape + Clone + 'static> Probe for QuadProbe<S> {
    fn shape(&self) -> &dyn Shape {
        &self.shape
    }
    fn surface(&self, u: Real, v: Real) -> (Vec3, Vec3) {
        let n = self.e1.cross(self.e2).normalize();
        (self.corner + u * self.e1 + v * self.e2, n)
    }
    fn surface_error(&self, p: Vec3) -> Real {
        let n = self.e1.cross(self.e2).normalize();
        (p - self.corner).dot(n).abs()
    }
    fn interior(&self, _: Real, _: Real, _: Real) -> Option<Vec3> {
        None
    }
    fn outward(&self, _p: Vec3, n: Vec3) -> bool {
        // The quad's normal comes from its rounded corners, so it matches the exact one only
        // to the corners' relative precision.
        n.dot(self.e1.cross(self.e2).normalize()) > 1.0 - 1e-6
    }
    fn scale(&self) -> Real {
        self.corner.abs().max_element() + self.e1.length() + self.e2.length()
    }
    fn boxed(&self) -> Box<dyn Shape> {
        Box::new(self.shape.clone())
    }
}

/// Builds a probe of `kind` at log-scale `log_r` around a centre at log-distance `log_c`.
fn probe(kind: usize, log_r: Real, log_c: Real, u: Real, v: Real) -> Box<dyn Probe> {
    let r = (10.0 as Real).powf(log_r);
    let c = (10.0 as Real).powf(log_c) * unit(u, v);
    match kind {
        0 => Box::new(SphereProbe(Sphere::new(c, r))),
        1 => Box::new(ConeProbe(Cone::new(c, r, r * (0.5 + 2.0 * u)))),
        2 => Box::new(CubeProbe::new(
            c,
            r * Vec3::new(1.0, 0.5 + u, 0.3 + v),
            std::f64::consts::TAU as Real * u * v,
        )),
        3 | 4 => {
            let n = unit(v, u);
            let e1 = r * tangent(n, u);
            let e2 = r * (0.5 + v) * n.cross(e1).normalize();
            let corner = c - 0.5 * (e1 + e2);
            let plane = Plane::new(corner, corner + e1, corner + e1 + e2, corner + e2);
            if kind == 3 {
                Box::new(QuadProbe {
                    shape: plane,
                    corner,
                    e1,
                    e2,
                })
            } else {
                Box::new(QuadProbe {
                    shape: JuliaPlane::new(plane),
                    corner,
                    e1,
                    e2,
                })
            }
        }
        _ => unreachable!(),
    }
}

const NAMES: [&str; 5] = ["sphere", "cone", "cube", "plane", "julia"];

/// One stress case: which shape, its size and place, how the ray is made.
#[derive(Debug, Clone)]
struct Case {
    log_r: Real,
    log_c: Real,
    log_d: Real,
    mode: usize,
    u: [Real; 6],
}

fn cases() -> impl Strategy<Value = Case> {
    (
        -3.0..4.0 as Real,
        -3.0..5.0 as Real,
        -3.0..5.0 as Real,
        0..5usize,
        prop::array::uniform6(0.0..1.0 as Real),
    )
        .prop_map(|(log_r, log_c, log_d, mode, u)| Case {
            log_r,
            log_c,
            log_d,
            mode,
            u,
        })
}

const ALL: std::ops::Range<Real> = 0.0..Real::INFINITY;

/// Worst surface error seen, in units of EPS × scale.
#[derive(Default)]
struct Worst {
    surface_ulps: Cell<Real>,
    hits: Cell<u64>,
}

fn check_hit(
    p: &dyn Probe,
    ray: &Ray,
    t: Real,
    worst: &Worst,
    bound: Real,
) -> Result<(), TestCaseError> {
    prop_assert!(t.is_finite() && t >= 0.0, "bad t {t}");
    let point = ray.at(t);
    let scale = p.scale().max(ray.origin.abs().max_element()).max(t);
    let err = p.surface_error(point) / (EPS * scale);
    worst.surface_ulps.set(worst.surface_ulps.get().max(err));
    worst.hits.set(worst.hits.get() + 1);
    prop_assert!(
        err <= bound,
        "hit {point} is {err} ulps × scale off the surface"
    );
    let n = p.shape().normal(point);
    prop_assert!((n.length() - 1.0).abs() < 1e-6, "normal {n} is not unit");
    prop_assert!(p.outward(point, n), "normal {n} at {point} points inward");
    Ok(())
}

/// The largest side of a shape's bounds, which its spawn offset follows.
fn size_of(shape: &dyn Shape) -> Real {
    let b = shape.bounds();
    (b.max - b.min).max_element()
}

fn run_case(case: &Case, kind: usize, worst: &Worst) -> Result<(), TestCaseError> {
    let [u0, u1, u2, u3, u4, u5] = case.u;
    let p = probe(kind, case.log_r, case.log_c, u0, u1);
    let shape = p.shape();
    let size = size_of(shape);
    let (q, n) = p.surface(u2, u3);
    let distance = (10.0 as Real).powf(case.log_d);
    match case.mode {
        // From outside, aimed at a surface point (it may be hidden behind another part).
        0 => {
            let mut w = unit(u4, u5);
            if w.dot(n) < 0.0 {
                w = -w;
            }
            let ray = Ray::new(q + distance * w, -w);
            if let Some(t) = shape.intersect(&ray, ALL) {
                check_hit(p.as_ref(), &ray, t, worst, SURFACE_BOUND_ULPS[kind])?;
            }
        }
        // Tangent to the surface at a point, starting some way back along the tangent.
        1 => {
            let dir = tangent(n, u4);
            let ray = Ray::new(q - distance * dir, dir);
            if let Some(t) = shape.intersect(&ray, ALL) {
                check_hit(p.as_ref(), &ray, t, worst, SURFACE_BOUND_ULPS[kind])?;
            }
        }
        // From inside: a closed shape must be left through its surface.
        2 => {
            if let Some(o) = p.interior(u4, u5, u0) {
                let ray = Ray::new(o, unit(u5, u2));
                match shape.intersect(&ray, ALL) {
                    Some(t) => check_hit(p.as_ref(), &ray, t, worst, SURFACE_BOUND_ULPS[kind])?,
                    None => {
                        prop_assert!(kind == 1, "a ray from inside the {} escaped", NAMES[kind])
                    }
                }
            }
        }
        // From the surface, leaving outward: never re-hits a convex surface (pbrt's
        // TestReintersectConvex).
        3 => {
            let mut dir = unit(u4, u5);
            if dir.dot(n) < 0.0 {
                dir = -dir;
            }
            let ray = spawn_ray(q, size, n, dir);
            let again = shape.intersect(&ray, ALL);
            prop_assert!(
                again.is_none(),
                "re-hit at t = {:?} leaving {q} along {dir}",
                again
            );
            if kind >= 3 {
                // A quad is not re-hit from its back either.
                let back = spawn_ray(q, size, n, -dir);
                prop_assert!(
                    shape.intersect(&back, ALL).is_none(),
                    "quad re-hit from the back"
                );
            }
        }
        // From the surface, going in: the far side, not the entry point, for a sphere.
        _ => {
            let mut dir = unit(u4, u5);
            if dir.dot(n) > 0.0 {
                dir = -dir;
            }
            let ray = spawn_ray(q, size, n, dir);
            if let Some(t) = shape.intersect(&ray, ALL) {
                check_hit(p.as_ref(), &ray, t, worst, SURFACE_BOUND_ULPS[kind])?;
                if kind == 0 {
                    // The far side, a chord away, not the entry point again. (The chord is
                    // measured from the spawned origin, which the offset moved: compare loosely.)
                    let r = (10.0 as Real).powf(case.log_r);
                    let chord = 2.0 * r * (-dir.dot(n));
                    let offset = whitted::math::spawn_offset(q, size);
                    prop_assert!(
                        chord < 100.0 * offset || t > 0.5 * chord,
                        "sphere chord {t}, expected {chord}"
                    );
                }
            } else {
                prop_assert!(
                    kind != 0 && kind != 2,
                    "a ray into the {} found no far side",
                    NAMES[kind]
                );
            }
        }
    }
    Ok(())
}

#[test]
fn every_shape_keeps_hits_on_the_surface_under_100000_stress_rays() {
    for (kind, name) in NAMES.iter().enumerate() {
        let worst = Worst::default();
        let result = runner(100_000).run(&cases(), |case| run_case(&case, kind, &worst));
        println!(
            "stress {name}: 100000 rays, {} hits checked, worst surface error {:.2} ulps × scale (bound {})",
            worst.hits.get(),
            worst.surface_ulps.get(),
            SURFACE_BOUND_ULPS[kind]
        );
        if let Err(e) = result {
            panic!("{name}: {e}");
        }
        assert!(
            worst.hits.get() > 10_000,
            "{name}: too few hits to mean anything"
        );
    }
}

/// A material drawn from `u`: any mix of the features, always valid.
fn material(u: [Real; 6]) -> Material {
    Material {
        color: Color::new(u[0], u[1], u[2]),
        ambient: u[3],
        diffuse: u[4],
        specular: u[5],
        shininess: 1.0 + 200.0 * u[0],
        reflectivity: if u[1] > 0.5 { u[2] } else { 0.0 },
        transparency: if u[3] > 0.6 { 0.5 * u[4] } else { 0.0 },
        refractivity: if u[5] > 0.5 { 0.5 * u[0] } else { 0.0 },
        refractive_index: 0.5 + 2.0 * u[1],
    }
}

#[test]
fn no_colour_is_ever_nan_or_infinite() {
    for (kind, name) in NAMES.iter().enumerate() {
        let result = runner(10_000).run(&cases(), |case| {
            let [u0, u1, u2, u3, u4, u5] = case.u;
            let p = probe(kind, case.log_r, case.log_c, u0, u1);
            let (q, n) = p.surface(u2, u3);
            let r = (10.0 as Real).powf(case.log_r);
            // The shape in a scene with lights on both sides and fog, so that every branch of
            // trace can run.
            let scene = Scene {
                objects: vec![Object::boxed(p.boxed(), material(case.u))],
                lights: vec![
                    Light::point(q + 3.0 * r * n, Color::ONE),
                    Light::spot(q - 3.0 * r * n, n, 30.0, Color::splat(0.5)),
                ],
                fog: Some(whitted::scene::Fog {
                    color: Color::splat(0.1),
                    end: 10.0 * r,
                    vignette: 2.0,
                }),
                ..Scene::default()
            };
            let plan = Plan::new(&scene);
            let mut tracer = Tracer::new(&scene, &plan);
            let distance = (10.0 as Real).powf(case.log_d);
            let w = unit(u4, u5);
            for ray in [
                Ray::new(q + distance * w, -w),
                Ray::new(q - distance * w, w),
                spawn_ray(q, scene.objects[0].size(), n, w),
                Ray::new(q, w),
            ] {
                let c = tracer.trace(&ray);
                prop_assert!(c.is_finite(), "colour {c} for {ray:?} on the {name}");
            }
            Ok(())
        });
        if let Err(e) = result {
            panic!("{name}: {e}");
        }
    }
}

/// Nudges the eye by an irrational fraction of a unit (times `scale`). The course camera aims many
/// sample rays exactly at checker lines (wherever x/y on the view plane is rational the floor hit
/// is a multiple of 5), where the last bit of a coordinate picks the square: comparisons of two
/// renders must not hinge on those knife edges.
fn off_the_knife_edge(mut scene: Scene, scale: Real) -> Scene {
    let nudge = Vec3::new(2.0 as Real, 3.0, 5.0).map(Real::sqrt) * 1e-3 * scale;
    scene.camera.eye += nudge;
    scene.camera.look_at += nudge;
    scene
}

fn settings(size: u32) -> RenderSettings {
    RenderSettings {
        width: size,
        height: size,
        n: 1,
        threads: 0,
        ..RenderSettings::default()
    }
}

#[test]
fn an_index_1_sphere_without_absorption_is_invisible() {
    let clear = Material {
        color: Color::ONE,
        ambient: 0.0,
        diffuse: 0.0,
        specular: 0.0,
        refractivity: 1.0,
        refractive_index: 1.0,
        ..Material::default()
    };
    let without = off_the_knife_edge(default_scene(), 1.0);
    let mut with = off_the_knife_edge(default_scene(), 1.0);
    // In front of the red sphere and the cube, off the mirror's and the glass's line of sight.
    with.objects.push(Object::new(
        Sphere::new(Vec3::new(-13.0, -8.0, -70.0), 3.0),
        clear,
    ));
    let a = render_image(&without, settings(200)).unwrap();
    let b = render_image(&with, settings(200)).unwrap();
    let e = whitted::metrics::compare(&a, &b).unwrap();
    assert!(
        e.max_err <= 1.0 / 255.0,
        "the index-1 sphere shows: a channel differs by {:.0}/255",
        e.max_err * 255.0
    );
}

#[test]
fn total_internal_reflection_never_adds_energy() {
    // Glass with nothing of its own (no local colour, white tint) inside an ambient-lit
    // enclosure of colour b: whatever a ray does inside the glass, it can bring back at most b.
    let b = Color::new(0.9, 0.5, 0.25);
    let glass = Material {
        color: Color::ONE,
        ambient: 0.0,
        diffuse: 0.0,
        specular: 0.0,
        refractivity: 1.0,
        refractive_index: 1.5,
        ..Material::default()
    };
    let walls = Material {
        ambient: 1.0,
        diffuse: 0.0,
        specular: 0.0,
        ..Material::colored(b)
    };
    // Inner starting points within `reach` of the centre: from inside a unit sphere, rays meet
    // the surface at up to asin(reach), which must exceed the critical angle asin(1/1.5).
    for (glass_shape, reach) in [
        (
            Box::new(Cuboid::new(Vec3::ZERO, Vec3::new(1.0, 0.7, 0.4), 0.3)) as Box<dyn Shape>,
            0.3,
        ),
        (Box::new(Sphere::new(Vec3::ZERO, 1.0)), 0.9),
    ] {
        let scene = Scene {
            objects: vec![
                Object::new(Sphere::new(Vec3::ZERO, 50.0), walls.clone()),
                Object::boxed(glass_shape, glass.clone()),
            ],
            max_depth: 10,
            ..Scene::default()
        };
        // Rays from inside the glass, where TIR is common, counted on their own.
        let plan = Plan::new(&scene);
        let from_inside = std::cell::RefCell::new(Tracer::new(&scene, &plan));
        let from_outside = std::cell::RefCell::new(Tracer::new(&scene, &plan));
        const RAYS: u32 = 10_000;
        let result = runner(RAYS).run(&prop::array::uniform4(0.0..1.0 as Real), |u| {
            let inside = Ray::new(reach * unit(u[0], u[1]), unit(u[2], u[3]));
            let outside = Ray::new(
                5.0 * unit(u[0], u[1]),
                unit(u[2], u[3]) - 5.0 * unit(u[0], u[1]),
            );
            for (ray, tracer) in [(inside, &from_inside), (outside, &from_outside)] {
                let c = tracer.borrow_mut().trace(&ray);
                prop_assert!(
                    c.cmple(b + Color::splat(1e-9)).all(),
                    "{c} is brighter than the enclosure {b}"
                );
            }
            Ok(())
        });
        if let Err(e) = result {
            panic!("{e}");
        }
        // Each ray from inside counts one transmission plus one per internal reflection.
        let refracted = from_inside.borrow().counts.refracted;
        assert!(
            refracted > RAYS as u64 * 11 / 10,
            "too little total internal reflection: {refracted}"
        );
    }
}

/// The default scene moved or scaled renders like the original.
#[test]
fn default_scene_is_invariant_under_translation_and_scale() {
    let reference = render_image(&off_the_knife_edge(default_scene(), 1.0), settings(200)).unwrap();
    for (label, scale, offset) in [
        ("translated by (1e5, 0, 1e5)", 1.0, Vec3::new(1e5, 0.0, 1e5)),
        ("scaled by 1e-3", 1e-3, Vec3::ZERO),
        ("scaled by 1e3", 1e3, Vec3::ZERO),
    ] {
        let by = Similarity::translation(offset).after(&Similarity::scaling(scale));
        let scene = default_scene().transformed(&by);
        let scene = off_the_knife_edge(scene, scale);
        let image = render_image(&scene, settings(200)).unwrap();
        let e = whitted::metrics::compare(&image, &reference).unwrap();
        // Shadow acne shows as isolated dark speckles on lit surfaces: pixels far darker than
        // the reference.
        let speckles = image
            .pixels
            .chunks_exact(3)
            .zip(reference.pixels.chunks_exact(3))
            .filter(|(a, r)| {
                let (sa, sr): (u32, u32) = (
                    a.iter().map(|&c| c as u32).sum(),
                    r.iter().map(|&c| c as u32).sum(),
                );
                sa + 48 < sr
            })
            .count();
        println!(
            "invariance, {label}: PSNR {:.1} dB, max channel difference {:.0}, {:.2}% of pixels differ, {speckles} darker speckles",
            e.psnr_db, e.max_err * 255.0, 100.0 * e.frac_differing
        );
        assert!(e.psnr_db >= 40.0, "{label}: PSNR {:.1} dB", e.psnr_db);
        assert_eq!(speckles, 0, "{label}: shadow-acne speckles");
    }
}

#[test]
fn edges_apexes_and_rims_give_no_nan() {
    let cone = Cone::new(Vec3::new(1.0, -2.0, -10.0), 2.0, 5.0);
    let cube = Cuboid::new(Vec3::new(0.0, 0.0, -10.0), Vec3::new(1.0, 2.0, 3.0), 0.4);
    let julia = JuliaPlane::new(Plane::new(
        Vec3::new(-2.0, -2.0, -10.0),
        Vec3::new(2.0, -2.0, -10.0),
        Vec3::new(2.0, 2.0, -10.0),
        Vec3::new(-2.0, 2.0, -10.0),
    ));
    let apex = cone.base + Vec3::new(0.0, cone.height, 0.0);
    let rim: Vec<Vec3> = (0..16)
        .map(|i| {
            let a = i as Real * std::f64::consts::TAU as Real / 16.0;
            cone.base + cone.radius * Vec3::new(a.cos(), 0.0, a.sin())
        })
        .collect();
    let probe = CubeProbe::new(Vec3::new(0.0, 0.0, -10.0), Vec3::new(1.0, 2.0, 3.0), 0.4);
    let mut cube_points = Vec::new();
    for corner in 0..8 {
        let s = |bit: usize| if corner & (1 << bit) != 0 { 1.0 } else { -1.0 };
        let local = Vec3::new(s(0), s(1), s(2)) * probe.half;
        cube_points.push(probe.center + probe.to_world(local));
        // Edge midpoints next to this corner.
        for axis in 0..3 {
            let mut m = local;
            m[axis] = 0.0;
            cube_points.push(probe.center + probe.to_world(m));
        }
    }
    let julia_points: Vec<Vec3> = (0..=8)
        .flat_map(|i| {
            let s = -2.0 + 0.5 * i as Real;
            [
                Vec3::new(s, -2.0, -10.0),
                Vec3::new(s, 2.0, -10.0),
                Vec3::new(-2.0, s, -10.0),
                Vec3::new(2.0, s, -10.0),
            ]
        })
        .collect();
    let targets: Vec<(&dyn Shape, Vec<Vec3>)> = vec![
        (&cone, std::iter::once(apex).chain(rim).collect()),
        (&cube, cube_points),
        (&julia, julia_points),
    ];
    for (shape, points) in targets {
        for target in points {
            for i in 0..200 {
                let w = unit((i as Real * 0.618).fract(), (i as Real * 0.382).fract());
                for ray in [
                    Ray::new(target + 10.0 * w, -w),
                    Ray::new(target, w),
                    Ray::new(target - 1e-9 * w, w),
                ] {
                    if let Some(t) = shape.intersect(&ray, ALL) {
                        assert!(t.is_finite(), "t = {t}");
                        let p = ray.at(t);
                        let n = shape.normal(p);
                        assert!(
                            n.is_finite() && (n.length() - 1.0).abs() < 1e-6,
                            "normal {n} at {p}"
                        );
                        assert!(shape.surface(p, Color::ONE).color.is_finite());
                    }
                }
            }
        }
    }
}
