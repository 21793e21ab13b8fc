//! Precision measurements behind docs/accuracy.md. Run in both precisions and compare:
//!
//! ```sh
//! cargo bench --bench accuracy                   # f64, the default
//! cargo bench --bench accuracy --features f32    # f32
//! ```
//!
//! Prints: (1) how often a shadow ray re-hits its own surface with no offset, fixed offsets and
//! the scale-relative offset `spawn_ray` uses; (2) how far sphere hits land from the surface with
//! the textbook quadratic and with the stable one, for origins far away; (3) the default scene's
//! render time and its difference from the f64 render (if `target/accuracy/f64.png` exists).

use std::time::Instant;
use whitted::math::{spawn_offset, Ray, Real, Vec3};
use whitted::metrics::{median, percentile};
use whitted::render::{render_image, Image, RenderSettings};
use whitted::scene::default_scene;
use whitted::shape::{Shape, Sphere};
use whitted::stats::RayCounts;
use whitted::visibility::{Linear, Visibility};

const PRECISION: &str = if cfg!(feature = "f32") { "f32" } else { "f64" };

fn self_hits() {
    let scene = default_scene();
    let (w, h) = (500, 500);
    let projection = scene.camera.projection(w, h);
    let offsets: [(&str, Option<Real>); 4] = [
        ("none", Some(0.0)),
        ("fixed 1e-6", Some(1e-6)),
        ("fixed 1e-4", Some(1e-4)),
        ("relative (spawn_ray)", None),
    ];
    println!("shadow rays re-hitting their own surface, default scene, {w}x{h} primary hits ({PRECISION}):");
    for (label, offset) in offsets {
        let (mut rays, mut self_hits) = (0u64, 0u64);
        for y in 0..h {
            for x in 0..w {
                let ray = projection.ray(x as Real + 0.5, y as Real + 0.5);
                let Some(hit) = Linear.nearest_hit(&scene, &ray, &mut RayCounts::default()) else {
                    continue;
                };
                let n = hit.normal_facing(ray.dir);
                for light in &scene.lights {
                    let Some(sample) = light.sample(hit.point) else {
                        continue;
                    };
                    if n.dot(sample.to_light) <= 0.0 {
                        continue;
                    }
                    let shadow = match offset {
                        Some(eps) => Ray {
                            origin: hit.point + eps * n,
                            dir: sample.to_light,
                        },
                        None => hit.spawn_ray(sample.to_light),
                    };
                    rays += 1;
                    let t_max = sample.distance - spawn_offset(hit.point, 0.0);
                    if hit.object.shape.occludes(&shadow, t_max) {
                        self_hits += 1;
                    }
                }
            }
        }
        println!(
            "  {label:<22} {self_hits:>7} of {rays} ({:.3}%)",
            100.0 * self_hits as f64 / rays.max(1) as f64
        );
    }
}

/// The textbook ray/sphere test: b² − 4ac from the origin, with the cancellation the stable
/// form avoids.
fn naive_sphere(s: &Sphere, ray: &Ray) -> Option<Real> {
    let oc = ray.origin - s.center;
    let b = 2.0 * oc.dot(ray.dir);
    let c = oc.dot(oc) - s.radius * s.radius;
    let disc = b * b - 4.0 * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / 2.0;
    (t > 0.0).then_some(t)
}

fn sphere_errors() {
    println!(
        "sphere hit distance from the surface, in radii, origins 1000 radii away ({PRECISION}):"
    );
    let sphere = Sphere::new(Vec3::new(3.0, -2.0, 1.0), 1.0);
    let (mut naive, mut stable) = (Vec::new(), Vec::new());
    let (mut naive_missed, mut stable_missed, mut n) = (0, 0, 0);
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        // xorshift64*: a fixed, dependency-free sequence.
        seed ^= seed >> 12;
        seed ^= seed << 25;
        seed ^= seed >> 27;
        (seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..200_000 {
        let z = 2.0 * next() - 1.0;
        let phi = std::f64::consts::TAU * next();
        let s = (1.0 - z * z).sqrt();
        let from = Vec3::new((s * phi.cos()) as Real, (s * phi.sin()) as Real, z as Real);
        // Aim anywhere on the disc the sphere presents, up to its silhouette.
        let target = sphere.center
            + 0.999 * (next() as Real) * Vec3::new(from.y, -from.x, 0.0).normalize_or(Vec3::X);
        let ray = Ray::new(
            sphere.center + 1000.0 * from,
            target - (sphere.center + 1000.0 * from),
        );
        n += 1;
        // A cast to f64 is a no-op in the default build and a widening in the f32 one.
        #[allow(clippy::unnecessary_cast)]
        let error = |t: Real| ((ray.at(t) - sphere.center).length() - sphere.radius).abs() as f64;
        match naive_sphere(&sphere, &ray) {
            Some(t) => naive.push(error(t)),
            None => naive_missed += 1,
        }
        match sphere.intersect(&ray, 0.0..Real::INFINITY) {
            Some(t) => stable.push(error(t)),
            None => stable_missed += 1,
        }
    }
    for (label, errors, missed) in [
        ("textbook", &naive, naive_missed),
        ("stable", &stable, stable_missed),
    ] {
        println!(
            "  {label:<9} median {:.2e}  p99 {:.2e}  max {:.2e}  missed {missed} of {n} rays that should hit",
            median(errors),
            percentile(errors, 99),
            percentile(errors, 100)
        );
    }
}

fn render_time() {
    let settings = RenderSettings {
        width: 1000,
        height: 1000,
        n: 2,
        threads: 0,
        ..RenderSettings::default()
    };
    let scene = default_scene();
    let mut times = Vec::new();
    let mut image = None;
    for _ in 0..5 {
        let start = Instant::now();
        image = Some(render_image(&scene, settings).expect("render"));
        times.push(start.elapsed().as_secs_f64());
    }
    println!(
        "default scene 1000x1000, 2x2, all cores ({PRECISION}): median {:.3} s of 5",
        median(&times)
    );
    let image = image.expect("rendered");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/accuracy");
    std::fs::create_dir_all(&dir).expect("create target/accuracy");
    let path = dir.join(format!("{PRECISION}.png"));
    whitted::output::write_png(&path, &image).expect("write");
    let reference = dir.join("f64.png");
    if PRECISION != "f64" && reference.exists() {
        let img = ::image::open(&reference).expect("read f64.png").to_rgb8();
        let reference = Image {
            width: img.width(),
            height: img.height(),
            pixels: img.into_raw(),
        };
        let e = whitted::metrics::compare(&image, &reference).expect("same size");
        println!(
            "  against the f64 render: PSNR {:.2} dB, max error {:.3}, {:.3}% of pixels off by more than 4/255",
            e.psnr_db,
            e.max_err,
            100.0 * e.frac_over_4
        );
    }
}

fn main() {
    // `cargo bench` passes --bench; nothing to parse.
    self_hits();
    sphere_errors();
    render_time();
}
