//! The hand-written hierarchy against a well-kept crate: `cargo bench --bench bvh`.
//!
//! [`whitted::accel::Bvh`] (binary, binned SAH, f64 boxes) against `obvhs` 0.4 (PLOC build with
//! reinsertion, converted to a compressed 8-wide BVH, f32 boxes, SIMD node tests), on the two
//! kinds of hierarchy a scene has: the scene's, over 10⁵ spheres (the scale benchmark's), and a
//! mesh's, over the 10⁶ triangles of its torus knot. Both are built from the same boxes and
//! searched for the nearest hit of the same 1000×1000 primary rays on one thread, with the same
//! f64 primitive test in the callback, so what differs is the hierarchy alone. obvhs's boxes
//! are rounded outwards to f32 and its rays are f32: the table counts the rays whose nearest hit
//! differs from the f64 hierarchy's.

#[path = "common/knot.rs"]
mod knot;

use obvhs::BvhBuildParams;
use obvhs::{aabb::Aabb as FAabb, cwbvh::builder::build_cwbvh, ray::Ray as FRay, ray::RayHit};
use std::time::{Duration, Instant};
use whitted::accel::Bvh;
use whitted::math::{Aabb, Ray, Real, Vec3};

/// A primitive with an f64 nearest-hit test.
trait Primitive: Sync {
    fn bounds(&self) -> Aabb;
    fn hit(&self, ray: &Ray, t_max: Real) -> Option<Real>;
}

struct Ball(Vec3, Real);

impl Primitive for Ball {
    fn bounds(&self) -> Aabb {
        Aabb::from_points([self.0 - Vec3::splat(self.1), self.0 + Vec3::splat(self.1)])
    }
    fn hit(&self, ray: &Ray, t_max: Real) -> Option<Real> {
        let oc = ray.origin - self.0;
        let b = oc.dot(ray.dir);
        let c = oc.length_squared() - self.1 * self.1;
        let disc = b * b - c;
        if disc < 0.0 {
            return None;
        }
        let t = -b - disc.sqrt();
        (t > 0.0 && t < t_max).then_some(t)
    }
}

struct Tri([Vec3; 3]);

impl Primitive for Tri {
    fn bounds(&self) -> Aabb {
        Aabb::from_points(self.0)
    }
    /// Möller and Trumbore (1997): enough to give both hierarchies the same work per leaf.
    fn hit(&self, ray: &Ray, t_max: Real) -> Option<Real> {
        let [a, b, c] = self.0;
        let (e1, e2) = (b - a, c - a);
        let p = ray.dir.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            return None;
        }
        let inv = 1.0 / det;
        let s = ray.origin - a;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = ray.dir.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = e2.dot(q) * inv;
        (t > 0.0 && t < t_max).then_some(t)
    }
}

/// The camera's 1000×1000 primary rays, eye at the origin looking down −z, 60° field of view.
fn rays() -> Vec<Ray> {
    let n = 1000;
    let half = (30.0 as Real).to_radians().tan();
    (0..n * n)
        .map(|k| {
            let (x, y) = ((k % n) as Real + 0.5, (k / n) as Real + 0.5);
            let d = Vec3::new(
                (2.0 * x / n as Real - 1.0) * half,
                (1.0 - 2.0 * y / n as Real) * half,
                -1.0,
            );
            Ray::new(Vec3::ZERO, d.normalize())
        })
        .collect()
}

fn outward(b: &Aabb) -> FAabb {
    let down = |v: Real| (v as f32).next_down();
    let up = |v: Real| (v as f32).next_up();
    FAabb::new(
        glam::Vec3A::new(down(b.min.x), down(b.min.y), down(b.min.z)),
        glam::Vec3A::new(up(b.max.x), up(b.max.y), up(b.max.z)),
    )
}

struct Figures {
    build: f64,
    trace: f64,
    hits: usize,
    nearest: Vec<Option<(u32, Real)>>,
}

impl Figures {
    fn new(build: f64, trace: f64, nearest: Vec<Option<(u32, Real)>>) -> Self {
        Self {
            build,
            trace,
            hits: nearest.iter().flatten().count(),
            nearest,
        }
    }
}

fn ours<P: Primitive>(prims: &[P], boxes: &[Aabb], rays: &[Ray]) -> Figures {
    let start = Instant::now();
    let bvh = Bvh::new(boxes);
    let build = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let nearest: Vec<Option<(u32, Real)>> = rays
        .iter()
        .map(|ray| {
            let mut best = None;
            bvh.traverse(ray, Real::INFINITY, |i, t_max| {
                match prims[i].hit(ray, t_max) {
                    Some(t) => {
                        best = Some((i as u32, t));
                        Some(t)
                    }
                    None => Some(t_max),
                }
            });
            best
        })
        .collect();
    Figures::new(build, start.elapsed().as_secs_f64(), nearest)
}

fn theirs<P: Primitive>(prims: &[P], boxes: &[Aabb], rays: &[Ray]) -> Figures {
    let fboxes: Vec<FAabb> = boxes.iter().map(outward).collect();
    let start = Instant::now();
    let bvh = build_cwbvh(
        &fboxes,
        BvhBuildParams::medium_build(),
        &mut Duration::default(),
    );
    let build = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let nearest: Vec<Option<(u32, Real)>> = rays
        .iter()
        .map(|ray| {
            let o = ray.origin.as_vec3().to_array();
            let d = ray.dir.as_vec3().to_array();
            let fray = FRay::new_inf(glam::Vec3A::from_array(o), glam::Vec3A::from_array(d));
            let mut best: Option<(u32, Real)> = None;
            let mut hit = RayHit::none();
            bvh.ray_traverse(fray, &mut hit, |_, id| {
                let i = bvh.primitive_indices[id] as usize;
                let t_max = best.map_or(Real::INFINITY, |b| b.1);
                match prims[i].hit(ray, t_max) {
                    Some(t) => {
                        best = Some((i as u32, t));
                        // Rounded up, so that the f32 walk never prunes a box the f64 hit
                        // has not ruled out.
                        (t as f32).next_up()
                    }
                    None => f32::INFINITY,
                }
            });
            best
        })
        .collect();
    Figures::new(build, start.elapsed().as_secs_f64(), nearest)
}

fn compare<P: Primitive>(label: &str, prims: &[P], rounds: usize) {
    let boxes: Vec<Aabb> = prims.iter().map(|p| p.bounds().padded()).collect();
    let rays = rays();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        a.push(ours(prims, &boxes, &rays));
        b.push(theirs(prims, &boxes, &rays));
    }
    let med = |v: &[Figures], f: fn(&Figures) -> f64| {
        whitted::metrics::median(&v.iter().map(f).collect::<Vec<_>>())
    };
    let differ = a[0]
        .nearest
        .iter()
        .zip(&b[0].nearest)
        .filter(|(x, y)| x.map(|h| h.0) != y.map(|h| h.0))
        .count();
    let mrays = |v: &[Figures]| rays.len() as f64 / med(v, |f| f.trace) / 1e6;
    println!(
        "| {label} | {} | {:.3} | {:.3} | {:.2} | {:.2} | {:.2} | {} / {} | {differ} |",
        prims.len(),
        med(&a, |f| f.build),
        med(&b, |f| f.build),
        mrays(&a),
        mrays(&b),
        med(&a, |f| f.trace) / med(&b, |f| f.trace),
        a[0].hits,
        b[0].hits,
    );
}

fn main() {
    let rounds = 3;
    println!("== hierarchy: whitted's Bvh against obvhs 0.4 (CWBVH, medium build); 1000x1000 primary rays, 1 thread, median of {rounds} alternating rounds");
    println!("| primitives | N | build, ours (s) | build, obvhs (s) | M rays/s, ours | M rays/s, obvhs | trace time, ours / obvhs | rays that hit, ours / obvhs | rays whose nearest differs |");
    println!("|---|---|---|---|---|---|---|---|---|");
    // The scale benchmark's kind of sphere crowd: a jittered lattice in a box before the eye.
    let side = 47;
    let cell = 60.0 / side as Real;
    let mut state = 0x5ca1e_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as Real / (1u64 << 53) as Real
    };
    let balls: Vec<Ball> = (0..side * side * side)
        .map(|k| {
            let (i, j, l) = (k % side, (k / side) % side, k / (side * side));
            let r = cell * (0.15 + 0.2 * next());
            let room = 0.5 * cell - r;
            let mut at =
                |k: usize, lo: Real| lo + (k as Real + 0.5) * cell + room * (2.0 * next() - 1.0);
            Ball(Vec3::new(at(i, -30.0), at(j, -30.0), -at(l, 100.0)), r)
        })
        .collect();
    compare("spheres", &balls, rounds);
    let tube = knot::torus_knot(2, 3, 0.45, 5_000, 100);
    let place = |p: [f64; 3]| {
        Vec3::new(
            10.0 * p[0] as Real,
            -10.0 * p[2] as Real,
            10.0 * p[1] as Real - 60.0,
        )
    };
    let tris: Vec<Tri> = tube
        .triangles
        .iter()
        .map(|t| Tri(t.map(|i| place(tube.positions[i as usize]))))
        .collect();
    compare("triangles (torus knot)", &tris, rounds);
}
