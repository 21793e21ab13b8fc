//! The scale benchmark: `cargo bench --bench scale`.
//!
//! How load, set-up and trace time and peak memory grow with the number of objects, against
//! POV-Ray 3.7 on the same scene when `povray` is installed:
//!
//! - random spheres (10² to 10⁵, a fixed seed): non-overlapping, one per cell of a lattice
//!   filling a box in front of the camera, two point lights, 500×500, 1 sample per pixel,
//!   2 threads (POV-Ray: `-A +WT2`);
//! - a torus-knot mesh of 10⁴ to 10⁶ triangles with vertex normals, two point lights,
//!   1000×1000 with 2×2 samples, 2 threads (POV-Ray: `mesh2`, `+AM1 +A0.0 +R2 +WT2`, its
//!   regular 2×2 grid);
//!
//! Each scene is written once as RON (and as POV-Ray's SDL) under `target/scale/`. Every
//! measurement is a fresh process, so that its peak memory is its own: this benchmark runs
//! itself as a child with `WHITTED_SCALE_CHILD=<scene.ron>`, which loads the file, plans it
//! (set-up), renders it, renders it again at 8×8 from a fresh plan, and prints its figures.
//! whitted and POV-Ray alternate in each round; the medians of `WHITTED_SCALE_ROUNDS` rounds
//! (default 3) are printed as a table, and `target/scale/scale.svg` charts them on log–log
//! axes. `WHITTED_SCALE_MAX=10000` stops at a smaller N for a quick look.

mod common;
#[path = "common/knot.rs"]
mod knot;

use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use whitted::metrics::median;
use whitted::render::{RenderSettings, Renderer};

/// Threads of the timed render.
const THREADS: usize = 2;

/// One measured run of whitted, from the child process.
#[derive(Clone, Copy, Debug, Default)]
struct Whitted {
    load: f64,
    setup: f64,
    trace: f64,
    /// Load, plan and render of an 8×8 image: what every window frame would wait for if
    /// set-up were per frame.
    tiny: f64,
    rss_mib: f64,
}

impl Whitted {
    /// Load, set-up and trace: all the render waited for.
    fn total(&self) -> f64 {
        self.load + self.setup + self.trace
    }
}

/// One measured run of POV-Ray.
#[derive(Clone, Copy, Debug, Default)]
struct Pov {
    parse: f64,
    bounding: f64,
    trace: f64,
    rss_mib: f64,
}

impl Pov {
    /// Parse, bounding and trace: all the render waited for.
    fn total(&self) -> f64 {
        self.parse + self.bounding + self.trace
    }
}

/// A small deterministic generator (xorshift64*), so that every run renders the same scenes.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A sphere: centre, radius, colour.
type Ball = ([f64; 3], f64, [f64; 3]);

/// `count` spheres, one per cell of a lattice over the box x, y ∈ [−30, 30], z ∈ [−160, −100]
/// (cells picked at random when `count` is not a cube), each with a random radius of 0.15 to
/// 0.35 cells and jittered inside its cell, so that no two overlap.
fn spheres(count: usize, seed: u64) -> Vec<Ball> {
    let mut rng = Rng(seed);
    let side = (count as f64).cbrt().ceil() as usize;
    let mut cells: Vec<usize> = (0..side * side * side).collect();
    // A partial Fisher–Yates shuffle: the first `count` cells are a random choice.
    for k in 0..count {
        let j = k + (rng.next() * (cells.len() - k) as f64) as usize;
        let last = cells.len() - 1;
        cells.swap(k, j.min(last));
    }
    let cell = 60.0 / side as f64;
    cells[..count]
        .iter()
        .map(|&c| {
            let (i, j, l) = (c % side, (c / side) % side, c / (side * side));
            let radius = cell * (0.15 + 0.2 * rng.next());
            let room = 0.5 * cell - radius;
            let mut at =
                |k: usize, lo: f64| lo + (k as f64 + 0.5) * cell + room * (2.0 * rng.next() - 1.0);
            let centre = [at(i, -30.0), at(j, -30.0), -at(l, 100.0)];
            let colour = [rng.next(), rng.next(), rng.next()];
            (centre, radius, colour)
        })
        .collect()
}

const LIGHTS: [([f64; 3], f64); 2] = [([-30.0, 40.0, -20.0], 0.7), ([40.0, 30.0, -60.0], 0.5)];

/// The camera and lights every scene of the benchmark shares, up to its objects.
fn ron_header() -> String {
    let mut s = String::from(
        "(camera: (eye: (0, 0, 0), look_at: (0, 0, -40), up: (0, 1, 0), fov_y_deg: 60),\n lights: [",
    );
    for (p, c) in LIGHTS {
        let _ = write!(
            s,
            "Point(position: ({}, {}, {}), color: ({c}, {c}, {c})), ",
            p[0], p[1], p[2]
        );
    }
    s
}

/// [`ron_header`] in POV-Ray's frame (see [`sphere_pov`]).
fn pov_header() -> String {
    let mut s = String::from(
        "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n\
         camera { perspective location <0, 0, 0> look_at <0, 0, 40> angle 60 right x up y }\n",
    );
    for (p, c) in LIGHTS {
        let _ = writeln!(
            s,
            "light_source {{ <{}, {}, {}> color rgb {c} }}",
            p[0], p[1], -p[2]
        );
    }
    s
}

fn sphere_ron(balls: &[Ball]) -> String {
    let mut s = ron_header();
    s.push_str("],\n objects: [\n");
    for (c, r, k) in balls {
        let _ = writeln!(
            s,
            "(shape: Sphere(center: ({:.4}, {:.4}, {:.4}), radius: {r:.4}), material: (color: ({:.3}, {:.3}, {:.3}))),",
            c[0], c[1], c[2], k[0], k[1], k[2]
        );
    }
    s.push_str("])\n");
    s
}

/// The same scene in POV-Ray's left-handed frame: z is negated, which keeps x to the right
/// and y up, so the image is the same, not mirrored.
fn sphere_pov(balls: &[Ball]) -> String {
    let mut s = pov_header();
    s.push_str("#default { finish { ambient 0.2 diffuse 0.8 phong 0.5 phong_size 50 } }\n");
    for (c, r, k) in balls {
        let _ = writeln!(
            s,
            "sphere {{ <{:.4}, {:.4}, {:.4}>, {r:.4} pigment {{ rgb <{:.3}, {:.3}, {:.3}> }} }}",
            c[0], c[1], -c[2], k[0], k[1], k[2]
        );
    }
    s
}

fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmHWM:"))?.to_owned();
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

/// The child: load, plan, render at `side`×`side` with `samples`×`samples` per pixel, then an
/// 8×8 render from scratch; prints the figures.
fn child(path: &Path, side: u32, samples: u32) {
    let settings = RenderSettings {
        width: side,
        height: side,
        n: samples,
        threads: THREADS,
        ..RenderSettings::default()
    };
    let start = Instant::now();
    let scene = whitted::scene::load_file(path).expect("the generated scene loads");
    let load = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let renderer = Renderer::new(&scene, settings).expect("settings");
    let setup = start.elapsed().as_secs_f64();
    let (_, stats) = renderer.render(|_| {}).expect("render");
    let trace = stats.seconds;
    drop(renderer);
    let start = Instant::now();
    let tiny = RenderSettings {
        width: 8,
        height: 8,
        ..settings
    };
    Renderer::new(&scene, tiny)
        .expect("settings")
        .render(|_| {})
        .expect("render");
    let tiny = start.elapsed().as_secs_f64();
    println!("figures {load} {setup} {trace} {tiny} {}", peak_rss_mib());
}

fn run_whitted(work: &Workload) -> Result<Whitted, String> {
    let me = std::env::current_exe().map_err(|e| e.to_string())?;
    let out = Command::new(me)
        .env("WHITTED_SCALE_CHILD", &work.ron)
        .env("WHITTED_SCALE_SIDE", work.side.to_string())
        .env("WHITTED_SCALE_SAMPLES", work.samples.to_string())
        .output()
        .map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&out.stdout);
    let figures: Vec<f64> = text
        .lines()
        .find_map(|l| l.strip_prefix("figures "))
        .ok_or_else(|| {
            format!(
                "no figures from the child: {}",
                String::from_utf8_lossy(&out.stderr)
            )
        })?
        .split_whitespace()
        .filter_map(|v| v.parse().ok())
        .collect();
    match figures[..] {
        [load, setup, trace, tiny, rss_mib] => Ok(Whitted {
            load,
            setup,
            trace,
            tiny,
            rss_mib,
        }),
        _ => Err(format!("bad figures: {text}")),
    }
}

/// POV-Ray on the workload's scene at its size and samples, its peak memory read by
/// `/usr/bin/time` when that is installed.
fn run_povray(work: &Workload) -> Result<Pov, String> {
    let scene = &work.pov;
    let side = work.side;
    let dir = scene.parent().unwrap_or(Path::new("."));
    let rss_file = dir.join("povray-rss");
    let timed = Path::new("/usr/bin/time").exists();
    let mut command = if timed {
        let mut c = Command::new("/usr/bin/time");
        c.arg("-f").arg("%M").arg("-o").arg(&rss_file).arg("povray");
        c
    } else {
        Command::new("povray")
    };
    let out = command
        .arg(format!("+I{}", scene.display()))
        .arg(format!("+O{}", dir.join("povray.png").display()))
        .args([&format!("+W{side}"), &format!("+H{side}"), "+WT2", "-D"])
        .args(match work.samples {
            1 => vec!["-A".to_string()],
            n => vec!["+AM1".into(), "+A0.0".into(), format!("+R{n}")],
        })
        .output()
        .map_err(|_| "not installed: skipped (apt-get install povray)".to_string())?;
    let log = String::from_utf8_lossy(&out.stderr);
    let phase = |p: &str| {
        common::pov_seconds(&log, p).ok_or_else(|| {
            format!(
                "no {p} time in POV-Ray's log; it ends:\n{}",
                log.lines().rev().take(5).collect::<Vec<_>>().join("\n")
            )
        })
    };
    let rss_mib = std::fs::read_to_string(&rss_file)
        .ok()
        .and_then(|s| s.lines().last()?.trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kib| kib / 1024.0);
    Ok(Pov {
        parse: phase("Parse")?,
        bounding: phase("Bounding")?,
        trace: phase("Trace")?,
        rss_mib,
    })
}

/// A scene of the benchmark, written out for both renderers, and how it is rendered.
struct Workload {
    label: &'static str,
    n: usize,
    ron: PathBuf,
    pov: PathBuf,
    side: u32,
    samples: u32,
}

fn workloads(dir: &Path, max: usize) -> Vec<Workload> {
    let mut list = Vec::new();
    for n in [100, 1_000, 10_000, 100_000]
        .into_iter()
        .filter(|&n| n <= max)
    {
        let balls = spheres(n, 0x5ca1e + n as u64);
        let ron = dir.join(format!("spheres-{n}.ron"));
        let pov = dir.join(format!("spheres-{n}.pov"));
        std::fs::write(&ron, sphere_ron(&balls)).expect("write the scene");
        std::fs::write(&pov, sphere_pov(&balls)).expect("write the scene");
        list.push(Workload {
            label: "spheres",
            n,
            ron,
            pov,
            side: 500,
            samples: 1,
        });
    }
    for (rings, sides) in [(100, 50), (1_000, 50), (5_000, 100)] {
        let n = 2 * rings * sides;
        if n as usize > max {
            continue;
        }
        let tube = knot::torus_knot(2, 3, 0.45, rings, sides);
        let obj = dir.join(format!("knot-{n}.obj"));
        std::fs::write(&obj, tube.to_obj("the scale benchmark's knot")).expect("write the mesh");
        let ron = dir.join(format!("knot-{n}.ron"));
        let pov = dir.join(format!("knot-{n}.pov"));
        std::fs::write(&ron, knot_ron(&format!("knot-{n}.obj"))).expect("write the scene");
        std::fs::write(&pov, knot_pov(&tube)).expect("write the scene");
        list.push(Workload {
            label: "mesh",
            n: n as usize,
            ron,
            pov,
            side: 1000,
            samples: 2,
        });
    }
    list
}

/// Where the knot sits: scaled by 10 and moved 60 in front of the camera.
const KNOT_SCALE: f64 = 10.0;
const KNOT_AT: [f64; 3] = [0.0, 0.0, -60.0];
const KNOT_COLOUR: [f64; 3] = [0.85, 0.45, 0.25];

fn knot_ron(obj: &str) -> String {
    let mut s = ron_header();
    let [x, y, z] = KNOT_AT;
    let [r, g, b] = KNOT_COLOUR;
    let _ = write!(
        s,
        "],\n objects: [(shape: Mesh(path: \"{obj}\", transform: (scale: {KNOT_SCALE}, rotate: ((1, 0, 0), 90), translate: ({x}, {y}, {z}))), material: (color: ({r}, {g}, {b})))])\n"
    );
    s
}

/// The knot as a `mesh2`, turned and moved as in [`knot_ron`] and then mirrored in z into
/// POV-Ray's left-handed frame.
fn knot_pov(tube: &knot::Tube) -> String {
    let mut s = pov_header();
    let vectors = |name: &str, v: &[[f64; 3]]| {
        let mut s = format!("  {name} {{ {},\n", v.len());
        for p in v {
            let _ = writeln!(s, "    <{:.6}, {:.6}, {:.6}>,", p[0], p[1], p[2]);
        }
        s.push_str("  }\n");
        s
    };
    s.push_str("mesh2 {\n");
    s.push_str(&vectors("vertex_vectors", &tube.positions));
    s.push_str(&vectors("normal_vectors", &tube.normals));
    let _ = writeln!(s, "  face_indices {{ {},", tube.triangles.len());
    for t in &tube.triangles {
        let _ = writeln!(s, "    <{}, {}, {}>,", t[0], t[1], t[2]);
    }
    let [x, y, z] = KNOT_AT;
    let [r, g, b] = KNOT_COLOUR;
    let _ = writeln!(
        s,
        "  }}\n  pigment {{ rgb <{r}, {g}, {b}> }}\n  finish {{ ambient 0.2 diffuse 0.8 phong 0.5 phong_size 50 }}\n  scale {KNOT_SCALE} rotate <90, 0, 0> translate <{x}, {y}, {z}> scale <1, 1, -1>\n}}"
    );
    s
}

fn medians<T: Copy>(runs: &[T], field: impl Fn(&T) -> f64) -> f64 {
    median(&runs.iter().map(field).collect::<Vec<_>>())
}

/// One row of the table: the medians of the rounds.
struct Row {
    label: &'static str,
    /// Size and samples, as the table says them.
    image: String,
    n: usize,
    whitted: Whitted,
    pov: Option<Pov>,
}

fn table(rows: &[Row], rounds: usize) {
    println!(
        "== scale: {THREADS} threads; median of {rounds} rounds, whitted and POV-Ray alternating"
    );
    println!("| scene | image | N | load (s) | set-up (s) | trace (s) | 8x8 render (s) | peak RSS (MiB) | POV-Ray parse + bounding (s) | POV-Ray trace (s) | POV-Ray peak RSS (MiB) | total, whitted / POV-Ray | trace, whitted / POV-Ray |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let w = &r.whitted;
        let (pov, ratios) = match &r.pov {
            Some(p) => (
                format!(
                    "{:.3} | {:.3} | {:.0}",
                    p.parse + p.bounding,
                    p.trace,
                    p.rss_mib
                ),
                format!("{:.2} | {:.2}", w.total() / p.total(), w.trace / p.trace),
            ),
            None => ("- | - | -".into(), "- | -".into()),
        };
        println!(
            "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.0} | {pov} | {ratios} |",
            r.label, r.image, r.n, w.load, w.setup, w.trace, w.tiny, w.rss_mib
        );
    }
}

/// What a line of the chart plots for a row (`None` where POV-Ray did not run).
type Figure = fn(&Row) -> Option<f64>;

/// A line of the chart: its legend, colour and points.
type Series = (String, RGBColor, Vec<(f64, f64)>);

fn chart(rows: &[Row], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let ns = rows.iter().map(|r| r.n as f64);
    let (n_min, n_max) = ns.fold((f64::MAX, 0.0f64), |(a, b), n| (a.min(n), b.max(n)));
    // Per scene kind, a shade for each of the four lines below, in their order.
    let shades = [
        (
            "spheres",
            [
                (40, 90, 200),
                (120, 170, 240),
                (200, 40, 60),
                (240, 140, 150),
            ],
        ),
        (
            "mesh",
            [(20, 120, 60), (110, 200, 130), (150, 80, 0), (230, 170, 70)],
        ),
    ];
    let lines: [(&str, Figure); 4] = [
        ("whitted, {}: load + set-up + trace", |r| {
            Some(r.whitted.total())
        }),
        ("whitted, {}: trace", |r| Some(r.whitted.trace)),
        ("POV-Ray, {}: parse + bounding + trace", |r| {
            r.pov.map(|p| p.total())
        }),
        ("POV-Ray, {}: trace", |r| r.pov.map(|p| p.trace)),
    ];
    let mut series: Vec<Series> = Vec::new();
    for (label, colours) in shades {
        for ((name, figure), (red, green, blue)) in lines.iter().zip(colours) {
            let points = rows
                .iter()
                .filter(|r| r.label == label)
                .filter_map(|r| Some((r.n as f64, figure(r)?)))
                .collect();
            series.push((
                name.replace("{}", label),
                RGBColor(red, green, blue),
                points,
            ));
        }
    }
    let values = series.iter().flat_map(|s| s.2.iter().map(|p| p.1));
    let (t_min, t_max) = values.fold((f64::MAX, 0.0f64), |(a, b), t| (a.min(t), b.max(t)));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("time against N: spheres 500x500 1 sample, mesh triangles 1000x1000 2x2; {THREADS} threads"),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (n_min * 0.7..n_max * 1.4).log_scale(),
            (t_min.max(1e-4) * 0.7..t_max * 1.4).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc("spheres or triangles")
        .y_desc("seconds")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (name, colour, points) in series {
        if points.is_empty() {
            continue;
        }
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        chart.draw_series(
            points
                .into_iter()
                .map(|p| Circle::new(p, 3, colour.filled())),
        )?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn main() {
    if let Some(scene) = std::env::var_os("WHITTED_SCALE_CHILD") {
        let number = |var: &str| std::env::var(var).ok().and_then(|s| s.parse().ok());
        child(
            Path::new(&scene),
            number("WHITTED_SCALE_SIDE").unwrap_or(500),
            number("WHITTED_SCALE_SAMPLES").unwrap_or(1),
        );
        return;
    }
    // `cargo bench` passes `--bench`; a filter argument selects nothing here.
    let rounds = std::env::var("WHITTED_SCALE_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&r: &usize| r > 0)
        .unwrap_or(3);
    let max = std::env::var("WHITTED_SCALE_MAX")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(usize::MAX);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/scale");
    std::fs::create_dir_all(&dir).expect("create target/scale");
    let mut pov_ok = true;
    let mut rows = Vec::new();
    for work in workloads(&dir, max) {
        let (mut ours, mut theirs) = (Vec::new(), Vec::new());
        for _ in 0..rounds {
            match run_whitted(&work) {
                Ok(w) => ours.push(w),
                Err(why) => panic!("{} {}: {why}", work.label, work.n),
            }
            if pov_ok {
                match run_povray(&work) {
                    Ok(p) => theirs.push(p),
                    Err(why) => {
                        println!("  POV-Ray: {why}");
                        pov_ok = false;
                    }
                }
            }
        }
        let whitted = Whitted {
            load: medians(&ours, |w| w.load),
            setup: medians(&ours, |w| w.setup),
            trace: medians(&ours, |w| w.trace),
            tiny: medians(&ours, |w| w.tiny),
            rss_mib: medians(&ours, |w| w.rss_mib),
        };
        let pov = (theirs.len() == rounds).then(|| Pov {
            parse: medians(&theirs, |p| p.parse),
            bounding: medians(&theirs, |p| p.bounding),
            trace: medians(&theirs, |p| p.trace),
            rss_mib: medians(&theirs, |p| p.rss_mib),
        });
        eprintln!("  {} {}: done", work.label, work.n);
        rows.push(Row {
            label: work.label,
            image: format!("{0}x{0}, {1}x{1}", work.side, work.samples),
            n: work.n,
            whitted,
            pov,
        });
    }
    table(&rows, rounds);
    let svg = dir.join("scale.svg");
    match chart(&rows, &svg) {
        Ok(()) => println!("  wrote {}", svg.display()),
        Err(e) => println!("  chart not written: {e}"),
    }
}
