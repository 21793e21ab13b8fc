//! PROTOTYPE, issue 32's kill criterion: the first bounce of the default scene's primary rays
//! in 8 × f32 lanes (`whitted::lanes`) against the scalar f64 path on the same rays.
//!
//! ```sh
//! cargo run --release --example lanes -- ab ROUNDS [W H]     # interleaved: scalar first bounce vs lanes
//! cargo run --release --example lanes -- share ROUNDS [W H]  # interleaved: scalar whole trace vs its first bounce
//! cargo run --release --example lanes -- one scalar|lanes|full [W H]   # once, for callgrind
//! cargo run --release --example lanes -- accuracy [W H]      # lanes' pixels against the scalar first bounce's
//! cargo run --release --example lanes -- fine ROUNDS W H [SLICES]       # as ab, each round in SLICES (64) interleaved pieces
//! cargo run --release --example lanes -- fineshare ROUNDS W H [SLICES]  # as share, the same way
//! cargo run --release --example lanes -- finehand ROUNDS W H [SLICES]   # as fine, the lanes paying the hand-off of their hits too
//! cargo run --release --example lanes -- finesse ROUNDS W H [SLICES]    # as fine, the lanes built for the baseline (SSE)
//! cargo run --release --example lanes -- one handoff [W H]   # the hand-off alone (after an untimed lanes run), for callgrind
//! ```
//!
//! The rays are those of a 2×2 grid render, batched as `Uniform` batches them: runs of at most
//! 16 pixels of a row whose screen tiles list the same objects. The scalar first bounce is
//! `Tracer::trace_primaries` over a copy of the scene with `max_depth` 0 (no secondary rays);
//! "full" is the same over the scene as it is (depth 5). All on one thread.

use std::hint::black_box;
use std::time::Instant;
use whitted::accel::Plan;
use whitted::lanes::{default_scene_shapes, first_bounce, LaneSample, LaneScene, Run};
use whitted::math::{Color, Ray, Real, Vec3};
use whitted::sample::{Eye, Pattern, PixelPattern};
use whitted::scene::{default_scene, Scene};
use whitted::trace::{Detail, Tracer};
use whitted::visibility::Candidates;

struct Work {
    rays: Vec<Ray>,
    dirs: Vec<Vec3>,
    runs: Vec<Run>,
    size: (u32, u32),
}

fn work(scene: &Scene, plan: &Plan, (w, h): (u32, u32)) -> Work {
    let n = 2u32;
    let eye = Eye::for_samples(scene, plan, &scene.camera, (w, h), w as u64 * h as u64 * 4);
    let tiles = eye.tiles();
    let (mut rays, mut runs) = (Vec::new(), Vec::new());
    for y in 0..h {
        let mut x = 0;
        while x < w {
            let cands = tiles.pixel_candidates(x, y);
            let start = rays.len();
            let mut count = 0;
            while x < w && count < 16 && {
                let c = tiles.pixel_candidates(x, y);
                std::ptr::eq(c, cands) || c == cands
            } {
                let place = PixelPattern::new(Pattern::Grid, n, 0, (x, y));
                for k in 0..n * n {
                    let (ox, oy) = place.offset(k);
                    rays.push(eye.ray(x as Real + ox, y as Real + oy));
                }
                x += 1;
                count += 1;
            }
            runs.push(Run {
                start,
                len: rays.len() - start,
                candidates: cands.to_vec(),
            });
        }
    }
    let e = scene.camera.eye;
    assert!(
        rays.iter().all(|r| r.origin == e),
        "every primary ray leaves the eye"
    );
    let dirs = rays.iter().map(|r| r.dir).collect();
    Work {
        rays,
        dirs,
        runs,
        size: (w, h),
    }
}

#[inline(never)]
fn run_scalar(scene: &Scene, plan: &Plan, work: &Work, out: &mut [Color]) {
    scalar_runs(scene, plan, work, &work.runs, out)
}

#[inline(never)]
fn scalar_runs(scene: &Scene, plan: &Plan, work: &Work, runs: &[Run], out: &mut [Color]) {
    let mut tracer = Tracer::new(scene, plan);
    for run in runs {
        let rays = &work.rays[run.start..run.start + run.len];
        let mut k = run.start;
        tracer.trace_primaries(
            rays.iter().copied(),
            Candidates::Among(&run.candidates),
            None,
            (Detail::Colour, None),
            |s| {
                out[k] = s.color;
                k += 1;
            },
        );
    }
    black_box(&tracer.counts);
}

#[inline(never)]
fn run_lanes(scene: &LaneScene, work: &Work, out: &mut [LaneSample]) {
    first_bounce(scene, &work.runs, &work.dirs, out);
}

/// The hand-off the lanes would owe the scalar secondary rays: for each sample of `runs` whose
/// first hit reflects or transmits, its hit found again in f64 (the object's intersection
/// along the f64 ray near the lanes' t, then `Scene::hit`), as `shade` would need it.
#[inline(never)]
fn run_hand_off(scene: &Scene, work: &Work, samples: &[LaneSample]) -> usize {
    hand_off(scene, work, &work.runs, samples)
}

#[inline(never)]
fn hand_off(scene: &Scene, work: &Work, runs: &[Run], samples: &[LaneSample]) -> usize {
    let mut found = 0;
    for run in runs {
        for (k, s) in samples.iter().enumerate().skip(run.start).take(run.len) {
            if s.object < 0 {
                continue;
            }
            let object = &scene.objects[s.object as usize];
            let m = &object.material;
            if !(m.reflectivity > 0.0 || m.transmits()) {
                continue;
            }
            let ray = &work.rays[k];
            let t = s.t as Real;
            // The f64 root within the f32 one's error.
            let window = (t * (1.0 - 1e-4))..(t * (1.0 + 1e-4) + 1e-4);
            let t = object.shape.intersect(ray, window).unwrap_or(t);
            black_box(scene.hit(ray, t, s.object as usize));
            found += 1;
        }
    }
    found
}

/// Rounds of A against B, each round the frame in `slices` pieces of runs, each piece timed A
/// then B or B then A (alternating), so that the machine's drift of a few seconds hits both
/// alike: per round, the ratio of B's rate to A's (A's time over B's), wall and CPU.
fn fine(
    rounds: u32,
    slices: usize,
    work: &Work,
    mut a: impl FnMut(&[Run]),
    mut b: impl FnMut(&[Run]),
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let per = work.runs.len().div_ceil(slices);
    let (mut wall, mut cpu, mut ta, mut tb) = (vec![], vec![], vec![], vec![]);
    for r in 0..rounds {
        let (mut sa, mut sb) = ((0.0, 0.0), (0.0, 0.0));
        for (i, chunk) in work.runs.chunks(per).enumerate() {
            let add = |s: &mut (f64, f64), t: (f64, f64)| {
                s.0 += t.0;
                s.1 += t.1;
            };
            if (i + r as usize).is_multiple_of(2) {
                add(&mut sa, timed(|| a(chunk)));
                add(&mut sb, timed(|| b(chunk)));
            } else {
                add(&mut sb, timed(|| b(chunk)));
                add(&mut sa, timed(|| a(chunk)));
            }
        }
        println!(
            "round {r}: A {:.3} s, B {:.3} s: B's rate {:.3}× A's (cpu {:.3}×)",
            sa.0,
            sb.0,
            sa.0 / sb.0,
            sa.1 / sb.1
        );
        wall.push(sa.0 / sb.0);
        cpu.push(sa.1 / sb.1);
        ta.push(sa.0);
        tb.push(sb.0);
    }
    (wall, cpu, ta, tb)
}

fn cpu_now() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid timespec to fill.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn timed(f: impl FnOnce()) -> (f64, f64) {
    let (w, c) = (Instant::now(), cpu_now());
    f();
    (w.elapsed().as_secs_f64(), cpu_now() - c)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The summaries of a [`fine`] run: B's rate over A's (wall and CPU), and each one's rate.
fn report_fine(
    (wall, cpu, ta, tb): (&mut [f64], &mut [f64], &[f64], &[f64]),
    mrays: impl Fn(f64) -> f64,
) {
    summary("B's rate over A's, wall", wall);
    summary("B's rate over A's, cpu", cpu);
    let mut ra: Vec<f64> = ta.iter().map(|&t| mrays(t)).collect();
    let mut rb: Vec<f64> = tb.iter().map(|&t| mrays(t)).collect();
    summary("A Mrays/s", &mut ra);
    summary("B Mrays/s", &mut rb);
}

fn summary(name: &str, v: &mut [f64]) {
    let m = median(v);
    println!(
        "{name}: median {m:.3} (range {:.3}–{:.3}, {} rounds)",
        v[0],
        v[v.len() - 1],
        v.len()
    );
}

/// Pixels: each the mean of its 4 samples clamped to [0, 1], to 8 bits.
fn pixels(colors: impl Fn(usize) -> [f64; 3], count: usize) -> Vec<[u8; 3]> {
    (0..count / 4)
        .map(|p| {
            let mut s = [0.0; 3];
            for k in 0..4 {
                let c = colors(4 * p + k);
                for i in 0..3 {
                    s[i] += c[i].clamp(0.0, 1.0);
                }
            }
            s.map(|v| (v / 4.0 * 255.0).round() as u8)
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mode = args.first().map(String::as_str).unwrap_or("ab");
    let num = |i: usize, d: u32| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let base = if mode == "one" || mode == "accuracy" {
        if mode == "one" {
            2
        } else {
            1
        }
    } else {
        2
    };
    let rounds = if ["ab", "share", "fine", "fineshare", "finehand", "finesse"].contains(&mode) {
        num(1, 15)
    } else {
        1
    };
    let size = (num(base, 1000), num(base + 1, 1000));

    let full = default_scene();
    let mut first = default_scene();
    first.max_depth = 0;
    let plan = Plan::new(&full);
    let plan0 = Plan::new(&first);
    let lane_scene = LaneScene::new(&first, &default_scene_shapes()).expect("the default scene");
    // LANES_EXACT=1: the checker's and the Julia set's colours in f64 (LaneScene::exact_textures).
    // LANES_EXACT=julia: the Julia set's only.
    let exact = std::env::var("LANES_EXACT").unwrap_or_default();
    let lane_scene = match exact.as_str() {
        "1" | "julia" => {
            eprintln!("textures in f64 (LANES_EXACT={exact})");
            let mut s = lane_scene.exact_textures(default_scene());
            s.exact_checker = exact == "1";
            s
        }
        _ => lane_scene,
    };
    let work = work(&first, &plan0, size);
    let count = work.rays.len();
    eprintln!(
        "{}×{} 2×2: {} rays in {} runs",
        work.size.0,
        work.size.1,
        count,
        work.runs.len()
    );
    let mut scalar_out = vec![Color::ZERO; count];
    let mut lanes_out = vec![LaneSample::default(); count];
    let mrays = |s: f64| count as f64 / s / 1e6;

    match mode {
        "ab" => {
            let (mut ratio, mut ratio_cpu, mut sr, mut lr) = (vec![], vec![], vec![], vec![]);
            for r in 0..rounds {
                let mut go = |which: u32| match which {
                    0 => timed(|| run_scalar(&first, &plan0, &work, &mut scalar_out)),
                    _ => timed(|| run_lanes(&lane_scene, &work, &mut lanes_out)),
                };
                let (s, l) = if r % 2 == 0 {
                    let s = go(0);
                    (s, go(1))
                } else {
                    let l = go(1);
                    (go(0), l)
                };
                println!(
                    "round {r}: scalar {:.3} s ({:.2} Mrays/s), lanes {:.3} s ({:.2} Mrays/s): {:.2}× wall, {:.2}× cpu",
                    s.0, mrays(s.0), l.0, mrays(l.0), s.0 / l.0, s.1 / l.1
                );
                ratio.push(s.0 / l.0);
                ratio_cpu.push(s.1 / l.1);
                sr.push(mrays(s.0));
                lr.push(mrays(l.0));
            }
            summary("lanes' rate over scalar's, wall", &mut ratio);
            summary("lanes' rate over scalar's, cpu", &mut ratio_cpu);
            summary("scalar first bounce Mrays/s", &mut sr);
            summary("lanes first bounce Mrays/s", &mut lr);
        }
        "finesse" => {
            let slices = num(4, 64) as usize;
            println!("A: scalar first bounce, B: lanes built for the baseline (SSE, no AVX2); {slices} slices a round");
            let (mut wall, mut cpu, ta, tb) = fine(
                rounds,
                slices,
                &work,
                |runs| scalar_runs(&first, &plan0, &work, runs, &mut scalar_out),
                |runs| {
                    whitted::lanes::first_bounce_baseline(
                        &lane_scene,
                        runs,
                        &work.dirs,
                        &mut lanes_out,
                    )
                },
            );
            report_fine((&mut wall, &mut cpu, &ta, &tb), mrays);
        }
        "finehand" => {
            let slices = num(4, 64) as usize;
            println!("A: scalar first bounce, B: lanes and the hand-off of their hits to secondary rays; {slices} slices a round");
            let (mut wall, mut cpu, ta, tb) = fine(
                rounds,
                slices,
                &work,
                |runs| scalar_runs(&first, &plan0, &work, runs, &mut scalar_out),
                |runs| {
                    first_bounce(&lane_scene, runs, &work.dirs, &mut lanes_out);
                    black_box(hand_off(&first, &work, runs, &lanes_out));
                },
            );
            report_fine((&mut wall, &mut cpu, &ta, &tb), mrays);
        }
        "fine" | "fineshare" => {
            let slices = num(4, 64) as usize;
            let mut full_out = vec![Color::ZERO; count];
            let (mut wall, mut cpu, ta, tb) = if mode == "fine" {
                println!("A: scalar first bounce, B: lanes; {slices} slices a round");
                fine(
                    rounds,
                    slices,
                    &work,
                    |runs| scalar_runs(&first, &plan0, &work, runs, &mut scalar_out),
                    |runs| first_bounce(&lane_scene, runs, &work.dirs, &mut lanes_out),
                )
            } else {
                println!("A: scalar whole trace (depth 5), B: scalar first bounce (depth 0); {slices} slices a round");
                fine(
                    rounds,
                    slices,
                    &work,
                    |runs| scalar_runs(&full, &plan, &work, runs, &mut full_out),
                    |runs| scalar_runs(&first, &plan0, &work, runs, &mut scalar_out),
                )
            };
            report_fine((&mut wall, &mut cpu, &ta, &tb), mrays);
        }
        "share" => {
            let mut full_out = vec![Color::ZERO; count];
            let (mut share, mut share_cpu) = (vec![], vec![]);
            for r in 0..rounds {
                let f = timed(|| run_scalar(&full, &plan, &work, &mut full_out));
                let s = timed(|| run_scalar(&first, &plan0, &work, &mut scalar_out));
                println!(
                    "round {r}: full {:.3} s, first bounce {:.3} s: {:.3}",
                    f.0,
                    s.0,
                    s.0 / f.0
                );
                share.push(s.0 / f.0);
                share_cpu.push(s.1 / f.1);
            }
            summary("first bounce over the whole trace, wall", &mut share);
            summary("first bounce over the whole trace, cpu", &mut share_cpu);
        }
        "one" => {
            let which = args.get(1).map(String::as_str).unwrap_or("lanes");
            let (wall, _) = match which {
                "scalar" => timed(|| run_scalar(&first, &plan0, &work, &mut scalar_out)),
                "full" => timed(|| run_scalar(&full, &plan, &work, &mut scalar_out)),
                "handoff" => {
                    run_lanes(&lane_scene, &work, &mut lanes_out);
                    timed(|| {
                        black_box(run_hand_off(&first, &work, &lanes_out));
                    })
                }
                _ => timed(|| run_lanes(&lane_scene, &work, &mut lanes_out)),
            };
            let sum: f64 = scalar_out.iter().map(|c| c.x + c.y + c.z).sum::<Real>()
                + lanes_out
                    .iter()
                    .map(|c| (c.color[0] + c.color[1] + c.color[2]) as f64)
                    .sum::<f64>();
            println!(
                "{which}: {wall:.3} s, {:.2} Mrays/s (checksum {sum:.3})",
                mrays(wall)
            );
        }
        "accuracy" => {
            run_scalar(&first, &plan0, &work, &mut scalar_out);
            run_lanes(&lane_scene, &work, &mut lanes_out);
            // Per sample, unclamped colours.
            let mut worst = 0f64;
            for (s, l) in scalar_out.iter().zip(&lanes_out) {
                for i in 0..3 {
                    worst = worst.max((s.to_array()[i] - l.color[i] as f64).abs());
                }
            }
            let a = pixels(|k| scalar_out[k].to_array(), count);
            let b = pixels(|k| lanes_out[k].color.map(|v| v as f64), count);
            let (mut max, mut se, mut over1, mut over4) = (0i32, 0f64, 0usize, 0usize);
            let mut hist = [0usize; 6];
            for (pa, pb) in a.iter().zip(&b) {
                let mut pm = 0;
                for i in 0..3 {
                    let e = (pa[i] as i32 - pb[i] as i32).abs();
                    pm = pm.max(e);
                    se += (e * e) as f64;
                }
                max = max.max(pm);
                over1 += (pm > 1) as usize;
                over4 += (pm > 4) as usize;
                hist[match pm {
                    0 => 0,
                    1 => 1,
                    2..=3 => 2,
                    4..=15 => 3,
                    16..=63 => 4,
                    _ => 5,
                }] += 1;
            }
            // What the pixels off by more than 4 steps hit, by their first sample's ray.
            let mut by_object = vec![0usize; first.objects.len() + 1];
            let mut counts = whitted::stats::RayCounts::default();
            for (p, (pa, pb)) in a.iter().zip(&b).enumerate() {
                let e = (0..3)
                    .map(|i| (pa[i] as i32 - pb[i] as i32).abs())
                    .max()
                    .unwrap();
                if e > 4 {
                    let hit = whitted::visibility::Visibility::nearest_hit(
                        &plan0,
                        &first,
                        &work.rays[4 * p],
                        &mut counts,
                    );
                    by_object[hit.map_or(0, |h| h.index + 1)] += 1;
                }
            }
            println!("pixels off by more than 4 steps, by the object their first sample hits (miss, then objects 0..): {by_object:?}");
            let secondary = work
                .rays
                .iter()
                .filter(|r| {
                    whitted::visibility::Visibility::nearest_hit(&plan0, &first, r, &mut counts)
                        .is_some_and(|h| {
                            let m = &h.object.material;
                            m.reflectivity > 0.0 || m.transmits()
                        })
                })
                .count();
            println!(
                "samples whose first hit spawns secondary rays: {secondary} of {count} ({:.1}%)",
                100.0 * secondary as f64 / count as f64
            );
            let mse = se / (a.len() * 3) as f64;
            let psnr = 10.0 * (255.0f64 * 255.0 / mse).log10();
            println!("{} pixels: max abs error {max} 8-bit steps, PSNR {psnr:.2} dB, {over1} pixels off by more than 1 step, {over4} by more than 4", a.len());
            println!("pixels by worst channel error: 0: {}, 1: {}, 2–3: {}, 4–15: {}, 16–63: {}, 64+: {}", hist[0], hist[1], hist[2], hist[3], hist[4], hist[5]);
            println!("worst sample error (unclamped, linear): {worst:.4}");
            // The images, for a look.
            let out = std::env::var("LANES_PPM").ok();
            if let Some(stem) = out {
                for (name, img) in [("scalar", &a), ("lanes", &b)] {
                    let mut bytes = format!("P6\n{} {}\n255\n", size.0, size.1).into_bytes();
                    for p in img.iter() {
                        bytes.extend_from_slice(p);
                    }
                    std::fs::write(format!("{stem}-{name}.ppm"), bytes).unwrap();
                }
                let mut bytes = format!("P6\n{} {}\n255\n", size.0, size.1).into_bytes();
                for (pa, pb) in a.iter().zip(&b) {
                    let e = (0..3)
                        .map(|i| (pa[i] as i32 - pb[i] as i32).unsigned_abs())
                        .max()
                        .unwrap();
                    bytes.extend_from_slice(&[(e * 16).min(255) as u8; 3]);
                }
                std::fs::write(format!("{stem}-diff.ppm"), bytes).unwrap();
            }
        }
        _ => panic!("mode: ab, share, one or accuracy"),
    }
}
