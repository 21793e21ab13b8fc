//! The speed benchmark: `cargo bench --bench speed`.
//!
//! 1. Whole frames: the default scene at 1000×1000 with 2×2 samples on 1 and 2 threads, in
//!    M rays/s, with the 1→2 thread speed-up and the process's peak memory;
//! 2. POV-Ray, if `povray` is installed: `assets/povray/default.pov` with `+AM1 +A0.0 +R2` on
//!    2 threads, and the ratio of its trace time to whitted's 2-thread time. Both in 5 rounds
//!    of one run of each, ratios taken per round, medians reported.
//! 3. Feature costs: the default scene with fog, spotlight, refraction, transparency and
//!    reflection removed in turn, with time and counters.
//! 4. Criterion micro-benchmarks: the time of 1024 ray tests against each shape, and of a
//!    batch of the default scene's primary rays traced in full, with the throughput in
//!    Melem/s (millions of rays per second: 1000 / Melem/s is ns per ray).
//!
//! `WHITTED_SPEED_SIZE=300` renders smaller frames for a quick look.

mod common;

use criterion::{Criterion, Throughput};
use std::hint::black_box;
use std::process::Command;
use std::time::{Duration, Instant};
use whitted::accel::Plan;
use whitted::light::Light;
use whitted::math::{Ray, Real, Vec3};
use whitted::render::{RenderSettings, Renderer};
use whitted::scene::{default_scene, Scene};
use whitted::shape::{Cone, Cuboid, JuliaPlane, Plane, Shape, Sphere};
use whitted::trace::Tracer;

fn side() -> u32 {
    common::side_from_env("WHITTED_SPEED_SIZE")
}

use whitted::metrics::median;

/// A renderer of `scene` at the benchmark's size, 2×2 samples, on `threads` threads.
fn frame_renderer(scene: &Scene, threads: usize) -> Renderer<'_> {
    let n = side();
    let settings = RenderSettings {
        width: n,
        height: n,
        n: 2,
        threads,
        ..RenderSettings::default()
    };
    Renderer::new(scene, settings).expect("settings")
}

fn peak_memory_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// Rounds of the whole-frame comparison.
const ROUNDS: usize = 5;

/// Whole frames on 1 and 2 threads and POV-Ray's two variants, in rounds of one run each, so
/// that a slow spell of a shared machine, which can last minutes, falls on every contender
/// alike. Speed-up and POV-Ray ratios are the medians of the per-round ratios.
fn whole_frames_and_povray() {
    let scene = default_scene();
    let n = side();
    let (one, two) = (frame_renderer(&scene, 1), frame_renderer(&scene, 2));
    let variants = [
        ("built-in julia pattern", "1"),
        ("exact Julia (function chain)", "0"),
    ];
    let mut pov_ok = true;
    let (mut t1, mut t2) = (Vec::new(), Vec::new());
    let mut pov: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut last = None;
    for _ in 0..ROUNDS {
        t1.push(one.render(|_| {}).expect("render").1.seconds);
        let (_, stats) = two.render(|_| {}).expect("render");
        t2.push(stats.seconds);
        last = Some(stats);
        if pov_ok {
            for (k, (_, julia)) in variants.iter().enumerate() {
                match pov_trace_time(n, julia) {
                    Ok(seconds) => pov[k].push(seconds),
                    Err(why) => {
                        println!("  POV-Ray: {why}");
                        pov_ok = false;
                        break;
                    }
                }
            }
        }
    }
    let rays = last.expect("at least one round").rays.total() as f64;
    println!("== whole frame: default scene, {n}x{n}, 2x2 samples (median of {ROUNDS} rounds)");
    for (threads, times) in [(1, &t1), (2, &t2)] {
        let seconds = median(times);
        println!(
            "  {threads} thread{}: {seconds:.3} s, {:.2} M rays, {:.2} M rays/s, {:.2} M rays/s per thread",
            if threads == 1 { "" } else { "s" },
            rays / 1e6,
            rays / seconds / 1e6,
            rays / seconds / 1e6 / threads as f64
        );
    }
    let per_round =
        |a: &[f64], b: &[f64]| median(&a.iter().zip(b).map(|(a, b)| a / b).collect::<Vec<_>>());
    println!(
        "  1 -> 2 threads speed-up: {:.2} (median of the rounds' ratios; rounds: {})",
        per_round(&t1, &t2),
        t1.iter()
            .zip(&t2)
            .map(|(a, b)| format!("{:.2}", a / b))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if let Some(mib) = peak_memory_mib() {
        println!("  peak memory of this process so far: {mib:.1} MiB");
    }
    if !pov_ok {
        return;
    }
    println!("== POV-Ray 3.7 on assets/povray/default.pov, {n}x{n}, +AM1 +A0.0 +R2 -J, 2 threads, in the same rounds");
    for ((label, _), times) in variants.iter().zip(&pov) {
        println!(
            "  {label}: trace time {:.3} s (median); whitted (2 threads) takes 1/{:.1} of it (median of the rounds' ratios; rounds: {})",
            median(times),
            per_round(times, &t2),
            times
                .iter()
                .zip(&t2)
                .map(|(p, w)| format!("1/{:.1}", p / w))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}

/// POV-Ray's trace time for the transcription at `n`×`n`, with its built-in julia pattern
/// (`julia` "1") or the exact function chain ("0"); an error if POV-Ray is not installed or
/// its time cannot be read.
fn pov_trace_time(n: u32, julia: &str) -> Result<f64, String> {
    let pov = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/povray/default.pov");
    let out = std::env::temp_dir().join("whitted-speed-povray.png");
    let run = Command::new("povray")
        .arg(format!("+I{pov}"))
        .arg(format!("+O{}", out.display()))
        .args([
            &format!("+W{n}"),
            &format!("+H{n}"),
            "+AM1",
            "+A0.0",
            "+R2",
            "-J",
            "+WT2",
            "-D",
        ])
        .args([
            "Display_Gamma=1",
            "File_Gamma=1",
            &format!("Declare=Julia_Builtin={julia}"),
        ])
        .output()
        .map_err(|_| "not installed: skipped (apt-get install povray)".to_string())?;
    let log = String::from_utf8_lossy(&run.stderr);
    common::pov_seconds(&log, "Trace").ok_or_else(|| {
        format!(
            "could not read the trace time; its output ends:\n{}",
            log.lines().rev().take(5).collect::<Vec<_>>().join("\n")
        )
    })
}

fn without(mut edit: impl FnMut(&mut Scene)) -> Scene {
    let mut scene = default_scene();
    edit(&mut scene);
    scene
}

/// Rounds of the feature-cost table.
const FEATURE_ROUNDS: usize = 7;

fn feature_costs() {
    let n = side();
    println!("== feature costs: default scene with one feature removed, {n}x{n}, 2x2, 2 threads (median of {FEATURE_ROUNDS} interleaved rounds)");
    println!("| scene | time (s) (against full) | rays | intersection tests | tests per ray | shadow rays skipped | rays cut |");
    println!("|---|---|---|---|---|---|---|");
    let variants: Vec<(&str, Scene)> = vec![
        ("full default scene", default_scene()),
        ("without fog", without(|s| s.fog = None)),
        (
            "without spotlight",
            without(|s| s.lights.retain(|l| !matches!(l, Light::Spot { .. }))),
        ),
        (
            "without refraction",
            without(|s| {
                s.objects
                    .iter_mut()
                    .for_each(|o| o.material.refractivity = 0.0)
            }),
        ),
        (
            "without transparency",
            without(|s| {
                s.objects
                    .iter_mut()
                    .for_each(|o| o.material.transparency = 0.0)
            }),
        ),
        (
            "without reflection",
            without(|s| {
                s.objects
                    .iter_mut()
                    .for_each(|o| o.material.reflectivity = 0.0)
            }),
        ),
    ];
    // Rounds of one render of each variant, so that a slow spell of a shared machine falls on
    // all of them alike; the median of each over the rounds.
    let renderers: Vec<Renderer> = variants
        .iter()
        .map(|(_, scene)| frame_renderer(scene, 2))
        .collect();
    let mut times = vec![Vec::new(); variants.len()];
    let mut stats = vec![None; variants.len()];
    for _ in 0..FEATURE_ROUNDS {
        for (k, renderer) in renderers.iter().enumerate() {
            let (_, s) = renderer.render(|_| {}).expect("render");
            times[k].push(s.seconds);
            stats[k] = Some(s);
        }
    }
    let full = median(&times[0]);
    for (((label, _), times), stats) in variants.iter().zip(times).zip(stats) {
        let seconds = median(&times);
        let r = stats.expect("at least one round").rays;
        println!(
            "| {label} | {seconds:.3} ({:.2}) | {:.2} M | {:.2} M | {:.2} | {:.2} M | {} |",
            seconds / full,
            r.total() as f64 / 1e6,
            r.intersection_tests as f64 / 1e6,
            r.intersection_tests as f64 / r.total() as f64,
            r.shadow_rays_skipped as f64 / 1e6,
            r.rays_cut
        );
    }
}

/// 1024 rays towards `target` from around it: roughly half hit.
fn rays_at(target: Vec3, spread: Real) -> Vec<Ray> {
    (0..1024)
        .map(|i| {
            let a = i as Real * 0.618_033_988_75;
            let b = i as Real * 0.414_213_562_37;
            let aim = target + spread * Vec3::new(a.fract() - 0.5, b.fract() - 0.5, 0.0) * 2.0;
            Ray::new(Vec3::new(0.0, 0.0, 0.0), aim)
        })
        .collect()
}

/// A 10×10 quad facing the origin at z = −50.
fn quad() -> Plane {
    Plane::new(
        Vec3::new(-5.0, -5.0, -50.0),
        Vec3::new(5.0, -5.0, -50.0),
        Vec3::new(5.0, 5.0, -50.0),
        Vec3::new(-5.0, 5.0, -50.0),
    )
}

fn micro(c: &mut Criterion) {
    let shapes: Vec<(&str, Box<dyn Shape>, Vec3, Real)> = vec![
        (
            "sphere",
            Box::new(Sphere::new(Vec3::new(0.0, 0.0, -50.0), 5.0)),
            Vec3::new(0.0, 0.0, -50.0),
            10.0,
        ),
        ("plane", Box::new(quad()), Vec3::new(0.0, 0.0, -50.0), 10.0),
        (
            "cone",
            Box::new(Cone::new(Vec3::new(0.0, -5.0, -50.0), 5.0, 10.0)),
            Vec3::new(0.0, 0.0, -50.0),
            10.0,
        ),
        (
            "cube",
            Box::new(Cuboid::new(
                Vec3::new(0.0, 0.0, -50.0),
                Vec3::splat(4.0),
                0.5,
            )),
            Vec3::new(0.0, 0.0, -50.0),
            10.0,
        ),
        (
            "julia",
            Box::new(JuliaPlane::new(quad())),
            Vec3::new(0.0, 0.0, -50.0),
            10.0,
        ),
    ];
    let mut group = c.benchmark_group("intersect");
    group.throughput(Throughput::Elements(1024));
    for (name, shape, target, spread) in &shapes {
        let rays = rays_at(*target, *spread);
        group.bench_function(*name, |b| {
            b.iter(|| {
                rays.iter()
                    .filter(|r| {
                        black_box(&**shape)
                            .intersect(r, 0.0..Real::INFINITY)
                            .is_some()
                    })
                    .count()
            })
        });
    }
    group.finish();

    let scene = default_scene();
    let plan = Plan::new(&scene);
    let projection = scene.camera.projection(32, 32);
    let rays: Vec<Ray> = (0..32 * 32)
        .map(|i| projection.ray((i % 32) as Real + 0.5, (i / 32) as Real + 0.5))
        .collect();
    let mut group = c.benchmark_group("shade");
    group.throughput(Throughput::Elements(rays.len() as u64));
    group.bench_function("default scene primary ray, full trace", |b| {
        let mut tracer = Tracer::new(&scene, &plan);
        b.iter(|| {
            rays.iter()
                .map(|r| tracer.trace(black_box(r)).x)
                .sum::<Real>()
        })
    });
    group.finish();
}

fn main() {
    whole_frames_and_povray();
    feature_costs();
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .configure_from_args();
    let start = Instant::now();
    micro(&mut c);
    c.final_summary();
    println!(
        "(micro-benchmarks took {:.1} s)",
        start.elapsed().as_secs_f64()
    );
}
