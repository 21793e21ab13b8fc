//! The quality benchmark, run time against image error: `cargo bench --bench quality`.
//!
//! For the default scene, two scenes with thin features and hard shadows (`thin.ron`,
//! `spotlight.ron`) and one of fine texture (`textures.ron`: a checkerboard running to the
//! horizon at a grazing angle, its squares shrinking from a few pixels to far below one, and a
//! mirror sphere that shows it again), at 1000×1000 (`WHITTED_QUALITY_SIZE=200
//! WHITTED_QUALITY_ROUNDS=1` for a quick run):
//! - a converged truth that favours no sample pattern and no texture lookup: the mean of two
//!   independent 16×16 renders (256 samples per pixel), one jittered and one Sobol', both with
//!   point sampled textures, with seeds no measured render uses; their mutual RMSE bounds the
//!   reference's own error and is printed (for two independent unbiased estimates the mean's
//!   error is about half of it). Both are cached under `target/quality/cache/`, keyed by the
//!   scene text, the size and this executable's own bytes (any change to the renderer rebuilds
//!   the benchmark and so the reference);
//! - uniform N = 1, 2, 3, 4, 6, 8 with each sample pattern (`mode` is `uniform` for the
//!   report's grid, else the pattern's name), adaptive sampling on the grid at several
//!   thresholds and finest grids (`adaptive`), and a few adaptive points with the random
//!   patterns (`adaptive-jittered`, `adaptive-sobol`), all with point sampled textures;
//! - the filtered series, the grid with textures box-filtered over each sample's ray
//!   differential footprint (`--texture-filter box`): `uniform-filtered` at the same N and
//!   `adaptive-filtered` at thresholds 0.005, 0.01, 0.02, 0.05 × finest grids 2, 4, 8, each
//!   with a point sampled twin among the rows above;
//! - every configuration timed as the median of 3 rounds (`WHITTED_QUALITY_ROUNDS`; one render
//!   of every configuration per round, so that a slow spell of the machine falls on all of them
//!   alike) and compared with the reference;
//! - for each uniform point from N = 2 up, whether an adaptive point beats it in both time and
//!   RMSE, and if not, the best adaptive point within its time;
//! - how much of uniform N×N's error lies in pixels with pattern detail finer than the pixel,
//!   and the floor that puts on the samples of any grid-like sampler at uniform 4×4's RMSE;
//! - each pattern against the grid at 16 samples per pixel, the fastest configuration that
//!   reaches uniform 4×4's RMSE and worst pixel, and how far each pattern falls behind the grid
//!   at equal samples, against the reference's error;
//! - the texture filtering targets (issue 29), a short table each with the measured numbers
//!   and PASS or MISS:
//!   - filtered uniform 2×2 against point uniform 4×4: RMSE, worst pixel and 99.9th percentile
//!     no worse, time at most 30% of its;
//!   - the best filtered adaptive point (the fastest whose RMSE and 99.9th percentile are no
//!     worse than point uniform 8×8's, else the one of least RMSE) against point uniform 8×8:
//!     RMSE and 99.9th percentile no worse, time at most 10% of its on the texture scene and
//!     15% elsewhere (a target set for the default scene; `thin` and `spotlight` are held to
//!     it too);
//!   - filtered against point uniform at each N: RMSE no worse by more than the reference's
//!     error bound (its halves' mutual RMSE); this is the check for `thin` and `spotlight`,
//!     whose filtering should change little, and is made on every scene;
//!   - the filter's bias: one filtered uniform 16×16 render (not in the rounds or the tables
//!     above) against the truth, RMSE at most twice the truth's error bound (twice its halves'
//!     mutual RMSE);
//!   - the filter's cost: filtered time over point time at each configuration measured both
//!     ways (the medians over the rounds; no target).
//!
//! It prints a summary, and writes under `target/quality/` for each scene `<scene>.md` (every
//! table: all configurations, the patterns by N, each pattern's RMSE against the grid's, the
//! comparisons above and the texture filtering targets), `<scene>.csv` and `<scene>.svg` (error
//! against time on log–log axes, one line per mode, the filtered modes dashed with hollow
//! markers in their point sampled twins' colours, the Pareto front marked; SVG, so that the
//! viewer draws the text and no font ships with the benchmark). The last line names the
//! directory.

mod common;

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use whitted::math::Real;
use whitted::metrics::{compare, median, split_error, Digest, ErrorSplit, ImageError};
use whitted::render::{Image, RenderSettings, RenderStats, Renderer};
use whitted::sample::Pattern;
use whitted::scene::{parse_in, Scene};
use whitted::texture::TextureFilter;

const SCENES: [(&str, &str); 4] = [
    ("default", include_str!("../assets/scenes/default.ron")),
    ("thin", include_str!("../assets/scenes/thin.ron")),
    ("spotlight", include_str!("../assets/scenes/spotlight.ron")),
    ("textures", include_str!("../assets/scenes/textures.ron")),
];

const UNIFORM: [u32; 6] = [1, 2, 3, 4, 6, 8];
const ADAPTIVE_THRESHOLDS: [Real; 5] = [0.005, 0.01, 0.02, 0.05, 0.2];
const ADAPTIVE_FINEST: [u32; 6] = [2, 3, 4, 5, 8, 10];
/// Adaptive points with the random patterns: enough to see whether they move the front.
const PATTERN_ADAPTIVE_THRESHOLDS: [Real; 3] = [0.005, 0.02, 0.05];
const PATTERN_ADAPTIVE_FINEST: [u32; 2] = [4, 8];
/// The adaptive points with box-filtered textures (`adaptive-filtered`), all among the point
/// sampled ones, so that each has a point sampled twin; the uniform ones are [`UNIFORM`].
const FILTERED_ADAPTIVE_THRESHOLDS: [Real; 4] = [0.005, 0.01, 0.02, 0.05];
const FILTERED_ADAPTIVE_FINEST: [u32; 3] = [2, 4, 8];
/// N of the one filtered render that measures the filter's bias against the truth.
const BIAS_N: u32 = 16;
/// N of the reference's two renders, and their patterns and seeds: the measured renders use
/// seed 0, so none shares the reference's random numbers.
const REFERENCE_N: u32 = 16;
const REFERENCE_RENDERS: [(Pattern, u32); 2] = [(Pattern::Jittered, 1), (Pattern::Sobol, 2)];

/// One configuration: N, the pattern, the threshold if adaptive, and the texture filter.
#[derive(Clone, Copy, Debug)]
struct Config {
    n: u32,
    pattern: Pattern,
    adaptive: Option<Real>,
    filter: TextureFilter,
}

impl Config {
    /// Point sampled textures, as the report has them.
    fn point(n: u32, pattern: Pattern, adaptive: Option<Real>) -> Self {
        Self {
            n,
            pattern,
            adaptive,
            filter: TextureFilter::None,
        }
    }

    /// The `mode` column: `uniform` and `adaptive` for the report's grid, the pattern's name
    /// otherwise (`rotated`, `adaptive-sobol`, ...), and `uniform-filtered` and
    /// `adaptive-filtered` for the grid with box-filtered textures (the only pattern measured
    /// filtered).
    fn mode(&self) -> &'static str {
        match (self.pattern, self.adaptive.is_some(), self.filter.filters()) {
            (Pattern::Grid, false, false) => "uniform",
            (Pattern::Grid, true, false) => "adaptive",
            (Pattern::Grid, false, true) => "uniform-filtered",
            (Pattern::Grid, true, true) => "adaptive-filtered",
            (Pattern::Rotated, false, false) => "rotated",
            (Pattern::Rotated, true, false) => "adaptive-rotated",
            (Pattern::Jittered, false, false) => "jittered",
            (Pattern::Jittered, true, false) => "adaptive-jittered",
            (Pattern::Sobol, false, false) => "sobol",
            (Pattern::Sobol, true, false) => "adaptive-sobol",
            (_, _, true) => unreachable!("only the grid is measured with filtered textures"),
        }
    }
}

fn rounds() -> usize {
    std::env::var("WHITTED_QUALITY_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|&r| r >= 1)
        .unwrap_or(3)
}

#[derive(Clone, Debug)]
struct Row {
    scene: String,
    mode: &'static str,
    /// The threshold for adaptive rows, empty for uniform ones.
    param: String,
    n: u32,
    /// The texture filter (also in `mode`).
    filter: TextureFilter,
    seconds: f64,
    samples_per_pixel: f64,
    rays_per_pixel: f64,
    error: ImageError,
}

fn side() -> u32 {
    common::side_from_env("WHITTED_QUALITY_SIZE")
}

fn out_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/quality");
    std::fs::create_dir_all(dir.join("cache")).expect("create target/quality/cache");
    dir
}

fn settings(n: u32, pattern: Pattern, texture_filter: TextureFilter) -> RenderSettings {
    RenderSettings {
        width: side(),
        height: side(),
        n,
        threads: 0,
        pattern,
        texture_filter,
        ..RenderSettings::default()
    }
}

fn render(scene: &Scene, config: Config, seed: u32) -> (Image, RenderStats) {
    let mut renderer = Renderer::new(scene, settings(config.n, config.pattern, config.filter))
        .expect("settings")
        .seed(seed);
    if let Some(t) = config.adaptive {
        renderer = renderer.adaptive(t);
    }
    renderer.render(|_| {}).expect("render")
}

fn read_png(path: &Path) -> Option<Image> {
    let img = image::open(path).ok()?.to_rgb8();
    Some(Image {
        width: img.width(),
        height: img.height(),
        pixels: img.into_raw(),
    })
}

/// The converged truth: the mean of two independent renders ([`REFERENCE_RENDERS`]), and
/// their mutual error.
fn reference(name: &str, text: &str, scene: &Scene) -> (Image, ImageError) {
    let exe = std::env::current_exe()
        .ok()
        .and_then(|p| std::fs::read(p).ok())
        .unwrap_or_default();
    let key = Digest::new()
        .bytes(text.as_bytes())
        .words(&[side(), REFERENCE_N])
        .bytes(&exe)
        .value();
    let halves = REFERENCE_RENDERS.map(|(pattern, seed)| {
        let path = out_dir().join(format!(
            "cache/{name}-{}-{key:016x}-{}-{seed}.png",
            side(),
            pattern.name()
        ));
        if let Some(image) = read_png(&path) {
            println!("  reference: cached {}", path.display());
            return image;
        }
        let start = std::time::Instant::now();
        // Point sampled, so that the truth favours neither texture lookup.
        let config = Config::point(REFERENCE_N, pattern, None);
        let (image, _) = render(scene, config, seed);
        whitted::output::write_png(&path, &image).expect("write reference");
        println!(
            "  reference: {0} {1}x{1}, seed {seed}, rendered in {2:.1} s, cached as {3}",
            pattern.name(),
            REFERENCE_N,
            start.elapsed().as_secs_f64(),
            path.display()
        );
        image
    });
    let [a, b] = &halves;
    let mutual = compare(a, b).expect("same size");
    let mean = Image {
        width: a.width,
        height: a.height,
        pixels: a
            .pixels
            .iter()
            .zip(&b.pixels)
            .map(|(&p, &q)| {
                // Halves round to even, so that the mean has no bias up or down.
                let sum = p as u16 + q as u16;
                let half = sum / 2;
                (half + (sum & 1 & half)) as u8
            })
            .collect(),
    };
    println!(
        "  reference: mean of the two; their mutual RMSE {:.6} (worst pixel {:.4}, 99.9th percentile {:.4}) bounds its own error, about half that ({:.6}) if they are independent and unbiased",
        mutual.rmse, mutual.max_err, mutual.p999_err, mutual.rmse / 2.0
    );
    (mean, mutual)
}

/// Renders every configuration in [`rounds`] rounds of one render each, so that a slow spell
/// of a shared machine falls on all of them alike, and compares each with the reference; the
/// time is the median over the rounds.
fn measure(
    name: &str,
    scene: &Scene,
    reference: &Image,
    configs: &[Config],
    mut inspect: impl FnMut(&Row, &Image),
) -> Vec<Row> {
    let mut rows = Vec::new();
    let mut times = vec![Vec::new(); configs.len()];
    for round in 0..rounds() {
        for (k, &config) in configs.iter().enumerate() {
            let (image, stats) = render(scene, config, 0);
            times[k].push(stats.seconds);
            if round > 0 {
                continue; // the images are the same in every round
            }
            let pixels = (image.width * image.height) as f64;
            rows.push(Row {
                scene: name.to_owned(),
                mode: config.mode(),
                param: config.adaptive.map(|t| format!("{t}")).unwrap_or_default(),
                n: config.n,
                filter: config.filter,
                seconds: 0.0,
                samples_per_pixel: stats.rays.primary as f64 / pixels,
                rays_per_pixel: stats.rays.total() as f64 / pixels,
                error: compare(&image, reference).expect("same size"),
            });
            if let Some(row) = rows.last() {
                inspect(row, &image);
            }
        }
    }
    for (row, times) in rows.iter_mut().zip(times) {
        row.seconds = median(&times);
    }
    rows
}

/// Where uniform N×N's error lies: in the pixels whose pattern has detail finer than the pixel
/// ([`Renderer::pattern_limited_pixels`]), a mean of corners cannot stand for the pixel, so no
/// adaptive sampler can save samples there. If their squared error falls as 1/samples (the
/// printed (SE inside)·N² stays level if so) and every other pixel were exact at one shared
/// corner each, reaching uniform 4×4's RMSE still takes 16·(their share of its squared error)
/// samples in each of them: a floor on any sampler's samples per pixel at that RMSE.
fn error_floor(share: f64, splits: &[(u32, ErrorSplit)]) -> Vec<String> {
    let mut lines = vec![format!(
        "pattern-limited pixels (detail finer than the pixel): {:.1}% of the image",
        100.0 * share
    )];
    for (n, split) in splits {
        lines.push(format!(
            "uniform {n}x{n}: {:.1}% of its squared error is in them; (SE inside)*N^2 = {:.0}",
            100.0 * split.share_inside(),
            split.inside * (n * n) as f64
        ));
    }
    if let Some((_, four)) = splits.iter().find(|(n, _)| *n == 4) {
        let per_pixel = 16.0 * four.share_inside();
        let spp = share * per_pixel + (1.0 - share);
        lines.push(format!(
            "floor at uniform 4x4's RMSE: {per_pixel:.1} samples in each of them, {spp:.2} samples per pixel in all ({:.0}% of uniform 4x4's 16)",
            100.0 * spp / 16.0
        ));
    }
    lines
}

/// The uniform row of `mode` at `n`, if it was measured.
fn uniform_row<'a>(rows: &'a [Row], mode: &str, n: u32) -> Option<&'a Row> {
    rows.iter().find(|r| r.mode == mode && r.n == n)
}

/// How the sample patterns and samplers compare on one scene: each pattern against the grid at
/// 16 samples per pixel, the fastest configuration at uniform 4×4's RMSE and worst pixel, and
/// the most any pattern's RMSE exceeds the grid's at equal N, beside the reference's own error
/// (of which `mutual`, the RMSE between the reference's two halves, is a bound).
fn comparisons(rows: &[Row], mutual: &ImageError) -> Vec<String> {
    let Some(grid) = uniform_row(rows, "uniform", 4) else {
        return Vec::new();
    };
    let mut lines = patterns_at_16(rows, grid);
    lines.extend(fastest_at_uniform_4x4(rows, grid));
    lines.extend(worst_pattern_excess(rows, mutual));
    lines
}

/// Each pattern's uniform 4×4 against the grid's (`grid`).
fn patterns_at_16(rows: &[Row], grid: &Row) -> Vec<String> {
    let g = &grid.error;
    let mut lines = vec![format!(
        "at 4x4 = 16 samples per pixel: grid RMSE {:.6}, worst pixel {:.4}, 99.9th percentile {:.4}",
        g.rmse, g.max_err, g.p999_err
    )];
    for mode in ["rotated", "jittered", "sobol"] {
        let Some(r) = uniform_row(rows, mode, 4) else {
            continue;
        };
        let e = &r.error;
        lines.push(format!(
            "  {mode}: RMSE {:.6} ({:.3} of the grid's), worst pixel {:.4}, 99.9th percentile {:.4}",
            e.rmse,
            e.rmse / g.rmse,
            e.max_err,
            e.p999_err
        ));
    }
    lines
}

/// The fastest configuration at uniform 4×4's RMSE and worst pixel or better, and the fastest
/// at its RMSE alone, as shares of uniform 4×4's time (`grid`).
fn fastest_at_uniform_4x4(rows: &[Row], grid: &Row) -> Vec<String> {
    let g = &grid.error;
    let describe = |r: &Row| {
        let param = if r.param.is_empty() {
            String::new()
        } else {
            format!(" at {}", r.param)
        };
        format!(
            "{0} {1}x{1}{param}: {2:.3} s ({3:.0}% of uniform 4x4's {4:.3} s), {5:.2} samples/px, RMSE {6:.6}, worst pixel {7:.4}",
            r.mode,
            r.n,
            r.seconds,
            100.0 * r.seconds / grid.seconds,
            grid.seconds,
            r.samples_per_pixel,
            r.error.rmse,
            r.error.max_err
        )
    };
    let fastest = |good: &dyn Fn(&Row) -> bool| {
        rows.iter()
            .filter(|r| !std::ptr::eq(*r, grid) && good(r))
            .min_by(|a, b| a.seconds.total_cmp(&b.seconds))
            .map_or_else(|| "none".to_owned(), describe)
    };
    vec![
        format!(
            "fastest at uniform 4x4's RMSE and worst pixel or better: {}",
            fastest(&|r| r.error.rmse <= g.rmse && r.error.max_err <= g.max_err)
        ),
        format!(
            "fastest at its RMSE alone: {}",
            fastest(&|r| r.error.rmse <= g.rmse)
        ),
    ]
}

/// The most a pattern's uniform RMSE exceeds the grid's at the same N, beside the reference's
/// own error: about half of `mutual`, at most `mutual`.
fn worst_pattern_excess(rows: &[Row], mutual: &ImageError) -> Option<String> {
    let (excess, r) = rows
        .iter()
        .filter(|r| r.param.is_empty() && r.mode != "uniform" && !r.filter.filters())
        .filter_map(|r| {
            Some((
                r.error.rmse - uniform_row(rows, "uniform", r.n)?.error.rmse,
                r,
            ))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))?;
    Some(format!(
        "most a pattern's RMSE exceeds the grid's at equal N: {excess:+.6} ({0} {1}x{1}); the reference's own error is about {2:.6}, at most {3:.6}",
        r.mode,
        r.n,
        mutual.rmse / 2.0,
        mutual.rmse,
    ))
}

/// The share of uniform 8×8's time the best filtered adaptive point may take: 10% on the
/// texture scene, 15% elsewhere (the target is set for the default scene; on `thin` and
/// `spotlight` it is shown against the same 15%).
fn adaptive_time_target(scene: &str) -> f64 {
    if scene == "textures" {
        0.10
    } else {
        0.15
    }
}

fn verdict(ok: bool) -> &'static str {
    if ok {
        "PASS"
    } else {
        "MISS"
    }
}

/// A row's configuration as the target tables name it: `uniform-filtered 2x2`,
/// `adaptive-filtered 4x4 at 0.01`.
fn label(r: &Row) -> String {
    if r.param.is_empty() {
        format!("{0} {1}x{1}", r.mode, r.n)
    } else {
        format!("{0} {1}x{1} at {2}", r.mode, r.n, r.param)
    }
}

/// One target table: a heading, the Markdown table, and how many of its checks passed.
struct Target {
    heading: String,
    table: String,
    passed: usize,
    checks: usize,
}

impl Target {
    fn new(heading: String, header: &str) -> Self {
        let columns = header.matches('|').count() - 1;
        Self {
            heading,
            table: format!("{header}\n|{}\n", "---|".repeat(columns)),
            passed: 0,
            checks: 0,
        }
    }

    /// A row of cells; `ok`, if given, is counted and ends the row as PASS or MISS.
    fn row(&mut self, cells: &[String], ok: Option<bool>) {
        let _ = write!(self.table, "| {} |", cells.join(" | "));
        if let Some(ok) = ok {
            self.checks += 1;
            self.passed += usize::from(ok);
            let _ = write!(self.table, " {} |", verdict(ok));
        }
        self.table.push('\n');
    }
}

/// A measure of two rows, `a` to meet `b`'s (`a ≤ share·b`) as a target row's cells.
fn measure_row(name: &str, a: f64, b: f64, share: f64, digits: usize) -> ([String; 4], bool) {
    let target = if share == 1.0 {
        "≤".to_owned()
    } else {
        format!("≤ {:.0}% ({:.0}%)", 100.0 * share, 100.0 * a / b)
    };
    (
        [
            name.to_owned(),
            format!("{a:.digits$}"),
            format!("{b:.digits$}"),
            target,
        ],
        a <= share * b,
    )
}

/// Filtered uniform 2×2 against point uniform 4×4: RMSE, worst pixel and 99.9th percentile
/// no worse, in at most 30% of the time.
fn target_uniform_2x2(rows: &[Row]) -> Option<Target> {
    let f = uniform_row(rows, "uniform-filtered", 2)?;
    let p = uniform_row(rows, "uniform", 4)?;
    let mut t = Target::new(
        "filtered uniform 2x2 against point uniform 4x4".to_owned(),
        "| measure | uniform-filtered 2x2 | uniform 4x4 | target | result |",
    );
    for (name, a, b, share, digits) in [
        ("RMSE", f.error.rmse, p.error.rmse, 1.0, 6),
        ("worst pixel", f.error.max_err, p.error.max_err, 1.0, 4),
        (
            "99.9th percentile",
            f.error.p999_err,
            p.error.p999_err,
            1.0,
            4,
        ),
        ("time (s)", f.seconds, p.seconds, 0.30, 4),
    ] {
        let (cells, ok) = measure_row(name, a, b, share, digits);
        t.row(&cells, Some(ok));
    }
    Some(t)
}

/// The best filtered adaptive point against point uniform 8×8: the fastest whose RMSE and
/// 99.9th percentile are no worse, or, if none is, the one with the least RMSE; in at most
/// [`adaptive_time_target`] of the time.
fn target_adaptive(scene: &str, rows: &[Row]) -> Option<Target> {
    let p = uniform_row(rows, "uniform", 8)?;
    let candidates = || rows.iter().filter(|r| r.mode == "adaptive-filtered");
    let good = |r: &&Row| r.error.rmse <= p.error.rmse && r.error.p999_err <= p.error.p999_err;
    let (best, note) = match candidates()
        .filter(good)
        .min_by(|a, b| a.seconds.total_cmp(&b.seconds))
    {
        Some(r) => (r, "the fastest at its RMSE and 99.9th percentile"),
        None => (
            candidates().min_by(|a, b| a.error.rmse.total_cmp(&b.error.rmse))?,
            "none reaches its RMSE and 99.9th percentile: the least RMSE",
        ),
    };
    let mut t = Target::new(
        format!(
            "best filtered adaptive point against point uniform 8x8: {} ({note})",
            label(best)
        ),
        "| measure | adaptive-filtered | uniform 8x8 | target | result |",
    );
    for (name, a, b, share, digits) in [
        ("RMSE", best.error.rmse, p.error.rmse, 1.0, 6),
        (
            "99.9th percentile",
            best.error.p999_err,
            p.error.p999_err,
            1.0,
            4,
        ),
        (
            "time (s)",
            best.seconds,
            p.seconds,
            adaptive_time_target(scene),
            4,
        ),
    ] {
        let (cells, ok) = measure_row(name, a, b, share, digits);
        t.row(&cells, Some(ok));
    }
    let e = &best.error;
    t.row(
        &[
            "worst pixel (not a target)".to_owned(),
            format!("{:.4}", e.max_err),
            format!("{:.4}", p.error.max_err),
            String::new(),
            String::new(),
        ],
        None,
    );
    Some(t)
}

/// Filtered uniform N×N against point uniform N×N at each N: no worse by more than the
/// reference's own error, whose bound is `mutual`'s RMSE.
fn target_no_worse(rows: &[Row], mutual: &ImageError) -> Target {
    let mut t = Target::new(
        format!(
            "filtered against point at equal N: RMSE no worse by more than the reference's error bound ({:.6}, the mutual RMSE of its halves)",
            mutual.rmse
        ),
        "| N×N | point RMSE | filtered RMSE | filtered − point | result |",
    );
    for n in UNIFORM {
        let (Some(p), Some(f)) = (
            uniform_row(rows, "uniform", n),
            uniform_row(rows, "uniform-filtered", n),
        ) else {
            continue;
        };
        let excess = f.error.rmse - p.error.rmse;
        t.row(
            &[
                format!("{n}×{n}"),
                format!("{:.6}", p.error.rmse),
                format!("{:.6}", f.error.rmse),
                format!("{excess:+.6}"),
            ],
            Some(excess <= mutual.rmse),
        );
    }
    t
}

/// The filter's bias: filtered uniform [`BIAS_N`]×[`BIAS_N`] (`bias`, its error against the
/// truth and its time) against twice the truth's error bound, `mutual`'s RMSE.
fn target_bias(bias: &(ImageError, f64), mutual: &ImageError) -> Target {
    let (e, seconds) = bias;
    let mut t = Target::new(
        format!(
            "bias: filtered uniform {BIAS_N}x{BIAS_N} ({seconds:.2} s, rendered once) against the truth"
        ),
        &format!("| measure | filtered {BIAS_N}x{BIAS_N} | bound | target | result |"),
    );
    let bound = 2.0 * mutual.rmse;
    t.row(
        &[
            "RMSE".to_owned(),
            format!("{:.6}", e.rmse),
            format!("{bound:.6}"),
            format!(
                "≤ 2 × the truth's error bound (the mutual RMSE of its halves, {:.6})",
                mutual.rmse
            ),
        ],
        Some(e.rmse <= bound),
    );
    t.row(
        &[
            "worst pixel, 99.9th percentile (not targets)".to_owned(),
            format!("{:.4}, {:.4}", e.max_err, e.p999_err),
            format!("{:.4}, {:.4}", mutual.max_err, mutual.p999_err),
            "the halves' own".to_owned(),
            String::new(),
        ],
        None,
    );
    t
}

/// What filtering costs: at the same configuration, filtered time over point time (each a
/// median over the rounds), uniform at each N and adaptive at each filtered point.
fn filter_cost(rows: &[Row]) -> Target {
    let mut t = Target::new(
        "cost: filtered time / point time at the same configuration".to_owned(),
        "| configuration (point mode) | point (s) | filtered (s) | filtered / point |",
    );
    for f in rows.iter().filter(|r| r.filter.filters()) {
        let point_mode = if f.param.is_empty() {
            "uniform"
        } else {
            "adaptive"
        };
        let Some(p) = rows
            .iter()
            .find(|r| r.mode == point_mode && r.n == f.n && r.param == f.param)
        else {
            continue;
        };
        t.row(
            &[
                label(p),
                format!("{:.4}", p.seconds),
                format!("{:.4}", f.seconds),
                format!("{:.3}", f.seconds / p.seconds),
            ],
            None,
        );
    }
    t
}

/// Every texture filtering target of one scene.
fn targets(
    scene: &str,
    rows: &[Row],
    mutual: &ImageError,
    bias: &(ImageError, f64),
) -> Vec<Target> {
    let mut v: Vec<Target> = [target_uniform_2x2(rows), target_adaptive(scene, rows)]
        .into_iter()
        .flatten()
        .collect();
    v.push(target_no_worse(rows, mutual));
    v.push(target_bias(bias, mutual));
    v.push(filter_cost(rows));
    v
}

/// The targets as Markdown: a subsection each.
fn targets_markdown(targets: &[Target]) -> String {
    let mut s = String::new();
    for t in targets {
        let _ = write!(s, "\n### {}\n\n{}", t.heading, t.table);
    }
    s
}

/// Rows no other row beats in both time and RMSE.
fn pareto(rows: &[Row]) -> Vec<bool> {
    rows.iter()
        .map(|r| {
            !rows.iter().any(|o| {
                o.seconds <= r.seconds
                    && o.error.rmse <= r.error.rmse
                    && (o.seconds < r.seconds || o.error.rmse < r.error.rmse)
            })
        })
        .collect()
}

/// For each uniform point from N = 2 up: the fastest adaptive point at least as good in both
/// time and RMSE, or, if none is, the adaptive point with the least RMSE within its time.
fn dominance(rows: &[Row]) -> Vec<String> {
    let adaptive: Vec<&Row> = rows.iter().filter(|r| r.mode == "adaptive").collect();
    rows.iter()
        .filter(|u| u.mode == "uniform" && u.n >= 2)
        .map(|u| {
            let versus = |a: &Row| {
                format!(
                    "adaptive {0}x{0} at {1}: {2:.3} s ({3:.0}% of its time), RMSE {4:.6} ({5:+.2}%)",
                    a.n,
                    a.param,
                    a.seconds,
                    100.0 * a.seconds / u.seconds,
                    a.error.rmse,
                    100.0 * (a.error.rmse / u.error.rmse - 1.0)
                )
            };
            let uniform = format!(
                "uniform {0}x{0} ({1:.3} s, RMSE {2:.6})",
                u.n, u.seconds, u.error.rmse
            );
            let in_time = || adaptive.iter().filter(|a| a.seconds <= u.seconds);
            let dominating = in_time()
                .filter(|a| a.error.rmse <= u.error.rmse)
                .min_by(|a, b| a.seconds.total_cmp(&b.seconds));
            let best = in_time().min_by(|a, b| a.error.rmse.total_cmp(&b.error.rmse));
            match (dominating, best) {
                (Some(a), _) => format!("{uniform}: dominated by {}", versus(a)),
                (None, Some(a)) => {
                    format!("{uniform}: not dominated; best within its time: {}", versus(a))
                }
                (None, None) => format!("{uniform}: not dominated; no adaptive point is as fast"),
            }
        })
        .collect()
}

impl Row {
    /// The row's measures after its mode, as both tables print them.
    fn measures(&self) -> [String; 10] {
        let e = &self.error;
        [
            self.param.clone(),
            self.n.to_string(),
            format!("{:.4}", self.seconds),
            format!("{:.3}", self.samples_per_pixel),
            format!("{:.3}", self.rays_per_pixel),
            format!("{:.6}", e.rmse),
            format!("{:.3}", e.psnr_db),
            format!("{:.5}", e.max_err),
            format!("{:.5}", e.p999_err),
            format!("{:.6}", e.frac_over_4),
        ]
    }
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scene,mode,param,n,seconds,samples_per_pixel,rays_per_pixel,rmse,psnr_db,max_err,p999_err,frac_over_4\n",
    );
    for r in rows {
        let _ = writeln!(s, "{},{},{}", r.scene, r.mode, r.measures().join(","));
    }
    s
}

fn chart(name: &str, rows: &[Row], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let front = pareto(rows);
    let root = SVGBackend::new(path, (900, 760)).into_drawing_area();
    root.fill(&WHITE)?;
    let (t_min, t_max) = rows.iter().fold((f64::MAX, 0.0f64), |(a, b), r| {
        (a.min(r.seconds), b.max(r.seconds))
    });
    let (e_min, e_max) = rows.iter().fold((f64::MAX, 0.0f64), |(a, b), r| {
        (a.min(r.error.rmse), b.max(r.error.rmse))
    });
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{name}: RMSE against the converged truth vs. render time ({0}x{0})",
                side()
            ),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (t_min * 0.8..t_max * 1.25).log_scale(),
            (e_min.max(1e-5) * 0.8..e_max * 1.25).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_label_formatter(&|t| log_axis_label(*t))
        .x_desc(format!("wall time (s), median of {} rounds", rounds()))
        .y_desc("RMSE")
        .label_style(("sans-serif", 14))
        .draw()?;
    // Each series: its label, its rows, its colour, and whether it is filtered (dashed, with
    // hollow markers, in its point sampled twin's colour).
    let series: Vec<(String, Vec<&Row>, RGBColor, bool)> = {
        let by_mode = |mode: &str| rows.iter().filter(|r| r.mode == mode).collect::<Vec<_>>();
        // The grid's rows are the "uniform" mode, each other pattern's its own.
        let uniform = [
            ("grid", "uniform", RGBColor(40, 90, 200)),
            ("rotated", "rotated", RGBColor(110, 150, 230)),
            ("jittered", "jittered", RGBColor(200, 40, 60)),
            ("sobol", "sobol", RGBColor(0, 0, 0)),
        ];
        let mut v: Vec<_> = uniform
            .into_iter()
            .map(|(name, mode, color)| {
                (format!("uniform NxN, {name}"), by_mode(mode), color, false)
            })
            .collect();
        let shades = [
            (
                "adaptive-jittered",
                [RGBColor(240, 130, 150), RGBColor(150, 20, 40)],
            ),
            (
                "adaptive-sobol",
                [RGBColor(150, 150, 150), RGBColor(70, 70, 70)],
            ),
        ];
        for (mode, colors) in shades {
            for (&finest, color) in PATTERN_ADAPTIVE_FINEST.iter().zip(colors) {
                v.push((
                    format!("{mode}, finest {finest}x{finest}"),
                    rows.iter()
                        .filter(|r| r.mode == mode && r.n == finest)
                        .collect(),
                    color,
                    false,
                ));
            }
        }
        let adaptive_color = |finest: u32| {
            let k = ADAPTIVE_FINEST
                .iter()
                .position(|&f| f == finest)
                .unwrap_or(0);
            [
                RGBColor(150, 60, 170),
                RGBColor(200, 160, 20),
                RGBColor(220, 90, 30),
                RGBColor(120, 120, 120),
                RGBColor(30, 160, 70),
                RGBColor(20, 170, 190),
            ][k % 6]
        };
        let adaptive = |mode: &'static str, finest: u32| {
            rows.iter()
                .filter(|r| r.mode == mode && r.n == finest)
                .collect::<Vec<_>>()
        };
        for finest in ADAPTIVE_FINEST {
            v.push((
                format!("adaptive, finest {finest}x{finest}"),
                adaptive("adaptive", finest),
                adaptive_color(finest),
                false,
            ));
        }
        v.push((
            "uniform NxN, grid, filtered".to_owned(),
            by_mode("uniform-filtered"),
            uniform[0].2,
            true,
        ));
        for finest in FILTERED_ADAPTIVE_FINEST {
            v.push((
                format!("adaptive-filtered, finest {finest}x{finest}"),
                adaptive("adaptive-filtered", finest),
                adaptive_color(finest),
                true,
            ));
        }
        v
    };
    for (label, points, color, filtered) in series {
        let mut points = points;
        points.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
        let line: Vec<(f64, f64)> = points
            .iter()
            .map(|r| (r.seconds, r.error.rmse.max(1e-5)))
            .collect();
        let style = color.stroke_width(2);
        if filtered {
            chart
                .draw_series(DashedLineSeries::new(line.clone(), 8, 5, style))?
                .label(label)
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 20, y)], 5, 3, style)
                });
            chart.draw_series(line.iter().map(|&p| Circle::new(p, 4, style)))?;
        } else {
            chart
                .draw_series(LineSeries::new(line.clone(), style))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            chart.draw_series(line.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
        }
    }
    let front_points: Vec<(f64, f64)> = rows
        .iter()
        .zip(&front)
        .filter(|(_, &f)| f)
        .map(|(r, _)| (r.seconds, r.error.rmse.max(1e-5)))
        .collect();
    chart
        .draw_series(
            front_points
                .iter()
                .map(|&p| Circle::new(p, 9, BLACK.stroke_width(2))),
        )?
        .label("Pareto front")
        .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    root.present()?;
    Ok(())
}

/// Every configuration the benchmark measures on each scene.
fn configs() -> Vec<Config> {
    let mut configs = Vec::new();
    for pattern in Pattern::ALL {
        configs.extend(UNIFORM.iter().map(|&n| Config::point(n, pattern, None)));
    }
    for finest in ADAPTIVE_FINEST {
        configs.extend(
            ADAPTIVE_THRESHOLDS
                .iter()
                .map(|&t| Config::point(finest, Pattern::Grid, Some(t))),
        );
    }
    for pattern in [Pattern::Jittered, Pattern::Sobol] {
        for finest in PATTERN_ADAPTIVE_FINEST {
            configs.extend(
                PATTERN_ADAPTIVE_THRESHOLDS
                    .iter()
                    .map(|&t| Config::point(finest, pattern, Some(t))),
            );
        }
    }
    let filtered = |n, adaptive| Config {
        filter: TextureFilter::Box,
        ..Config::point(n, Pattern::Grid, adaptive)
    };
    configs.extend(UNIFORM.iter().map(|&n| filtered(n, None)));
    for finest in FILTERED_ADAPTIVE_FINEST {
        configs.extend(
            FILTERED_ADAPTIVE_THRESHOLDS
                .iter()
                .map(|&t| filtered(finest, Some(t))),
        );
    }
    configs
}

/// The uniform modes, one per pattern, in table order.
const UNIFORM_MODES: [&str; 4] = ["uniform", "rotated", "jittered", "sobol"];

/// The table of every configuration as Markdown, `*` marking the Pareto front.
fn rows_table(rows: &[Row], front: &[bool]) -> String {
    let mut s = String::from(
        "| mode | TAU | N | seconds | samples/px | rays/px | RMSE | PSNR (dB) | worst pixel | 99.9th pct | > 4/255 | front |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (r, f) in rows.iter().zip(front) {
        let mark = if *f { "*" } else { "" };
        let _ = writeln!(s, "| {} | {} | {mark} |", r.mode, r.measures().join(" | "));
    }
    s
}

/// Uniform N×N in each pattern: RMSE (worst pixel, 99.9th percentile), median time.
fn patterns_table(rows: &[Row]) -> String {
    let mut s =
        String::from("| N×N | grid | rotated | jittered | sobol |\n|---|---|---|---|---|\n");
    for n in UNIFORM {
        let _ = write!(s, "| {n}×{n} |");
        for mode in UNIFORM_MODES {
            match uniform_row(rows, mode, n) {
                Some(r) => {
                    let e = &r.error;
                    let _ = write!(
                        s,
                        " {:.6} ({:.4}, {:.4}), {:.2} s |",
                        e.rmse, e.max_err, e.p999_err, r.seconds
                    );
                }
                None => s.push_str(" |"),
            }
        }
        s.push('\n');
    }
    s
}

/// Each pattern's RMSE minus the grid's at equal N: ¹ above the estimate of the reference's own
/// error (half of `mutual`), ² above its bound (`mutual`).
fn excess_table(rows: &[Row], mutual: &ImageError) -> String {
    let mut s =
        String::from("| N×N | grid RMSE | rotated | jittered | sobol |\n|---|---|---|---|---|\n");
    for n in UNIFORM {
        let Some(grid) = uniform_row(rows, "uniform", n) else {
            continue;
        };
        let _ = write!(s, "| {n}×{n} | {:.6} |", grid.error.rmse);
        for mode in &UNIFORM_MODES[1..] {
            let Some(r) = uniform_row(rows, mode, n) else {
                s.push_str(" |");
                continue;
            };
            let excess = r.error.rmse - grid.error.rmse;
            let mark = if excess > mutual.rmse {
                "²"
            } else if excess > mutual.rmse / 2.0 {
                "¹"
            } else {
                ""
            };
            let _ = write!(s, " {excess:+.6}{mark} |");
        }
        s.push('\n');
    }
    s
}

/// Everything measured on one scene, as a Markdown page.
fn markdown(
    name: &str,
    rows: &[Row],
    mutual: &ImageError,
    findings: &[String],
    targets: &[Target],
) -> String {
    let mut s = format!(
        "# Quality: {name}, {0}x{0}\n\nRMSE against the converged truth (the mean of two independent {1}x{1} renders, whose mutual RMSE {2:.6}, worst pixel {3:.4}, 99.9th percentile {4:.4}, bounds its own error); times are medians of {5} rounds.\n\n## Every configuration\n\n",
        side(),
        REFERENCE_N,
        mutual.rmse,
        mutual.max_err,
        mutual.p999_err,
        rounds()
    );
    s.push_str(&rows_table(rows, &pareto(rows)));
    s.push_str("\n## Uniform N×N by pattern: RMSE (worst pixel, 99.9th percentile), time\n\n");
    s.push_str(&patterns_table(rows));
    let _ = write!(
        s,
        "\n## RMSE minus the grid's at equal N\n\n¹ above the estimate of the reference's own error ({:.6}), ² above its bound ({:.6}).\n\n",
        mutual.rmse / 2.0,
        mutual.rmse
    );
    s.push_str(&excess_table(rows, mutual));
    s.push_str("\n## Adaptive against uniform, where the error lies, the patterns compared\n\n");
    for line in findings {
        let _ = writeln!(s, "- {}", line.trim_start());
    }
    let (passed, checks) = tally(targets);
    let _ = writeln!(
        s,
        "\n## Texture filtering: targets ({passed} of {checks} PASS)\n\nFiltered is the grid with `--texture-filter box`; point is the grid with point sampled textures; the truth is point sampled."
    );
    s.push_str(&targets_markdown(targets));
    s
}

/// How many of the targets' checks passed, of how many.
fn tally(targets: &[Target]) -> (usize, usize) {
    targets
        .iter()
        .fold((0, 0), |(p, c), t| (p + t.passed, c + t.checks))
}

/// Prints every configuration of one scene, `*` marking the Pareto front.
fn print_rows(rows: &[Row]) {
    println!(
        "  {:<17} {:>6} {:>3} {:>8} {:>7} {:>7} {:>9} {:>7} {:>7} {:>7} {:>8} front",
        "mode", "param", "n", "seconds", "spp", "rays/px", "rmse", "psnr", "max", "p99.9", ">4/255"
    );
    for (r, f) in rows.iter().zip(pareto(rows)) {
        let e = &r.error;
        println!(
            "  {:<17} {:>6} {:>3} {:>8.3} {:>7.2} {:>7.2} {:>9.6} {:>7.2} {:>7.4} {:>7.4} {:>8.5} {}",
            r.mode, r.param, r.n, r.seconds, r.samples_per_pixel, r.rays_per_pixel, e.rmse, e.psnr_db,
            e.max_err, e.p999_err, e.frac_over_4, if f { "*" } else { "" }
        );
    }
}

/// Measures one scene, prints its rows and findings, and writes its Markdown, CSV and chart
/// into `dir`.
fn run_scene(dir: &Path, name: &str, text: &str) {
    // Textures are named relative to the scene files' directory.
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let scene = parse_in(text, name, &scenes).expect("example scenes are valid");
    println!("== {name}, {0}x{0}", side());
    let (reference, mutual) = reference(name, text, &scene);
    let mask = Renderer::new(&scene, settings(16, Pattern::Grid, TextureFilter::None))
        .expect("settings")
        .pattern_limited_pixels();
    let share = mask.iter().filter(|&&m| m).count() as f64 / mask.len().max(1) as f64;
    let mut splits = Vec::new();
    let rows = measure(name, &scene, &reference, &configs(), |row, image| {
        if row.mode == "uniform" && row.n >= 2 {
            splits.push((
                row.n,
                split_error(image, &reference, &mask).expect("same size"),
            ));
        }
    });
    print_rows(&rows);
    let mut findings = dominance(&rows);
    findings.extend(error_floor(share, &splits));
    findings.extend(comparisons(&rows, &mutual));
    for line in &findings {
        println!("  {line}");
    }
    let bias = {
        let config = Config {
            filter: TextureFilter::Box,
            ..Config::point(BIAS_N, Pattern::Grid, None)
        };
        let (image, stats) = render(&scene, config, 0);
        (
            compare(&image, &reference).expect("same size"),
            stats.seconds,
        )
    };
    let targets = targets(name, &rows, &mutual, &bias);
    let (passed, checks) = tally(&targets);
    println!("  texture filtering targets: {passed} of {checks} PASS");
    for t in &targets {
        println!("  {}", t.heading);
        for line in t.table.lines() {
            println!("    {line}");
        }
    }
    let md_path = dir.join(format!("{name}.md"));
    std::fs::write(
        &md_path,
        markdown(name, &rows, &mutual, &findings, &targets),
    )
    .expect("write markdown");
    let csv_path = dir.join(format!("{name}.csv"));
    std::fs::write(&csv_path, csv(&rows)).expect("write csv");
    let svg_path = dir.join(format!("{name}.svg"));
    if let Err(e) = chart(name, &rows, &svg_path) {
        println!("  chart failed: {e}");
    }
    println!(
        "  wrote {}, {} and {}",
        md_path.display(),
        csv_path.display(),
        svg_path.display()
    );
}

fn main() {
    let dir = out_dir();
    for (name, text) in SCENES {
        run_scene(&dir, name, text);
    }
    println!("full tables: {} (<scene>.md, .csv, .svg)", dir.display());
}

/// A log axis's label at `v`, or none: only 1, 2 and 5 times a power of ten are labelled (a
/// range across a power of ten gives plotters a key point at every tenth, whose labels ran
/// into each other), written with the digits they need (not 0.30000000000000004).
fn log_axis_label(v: f64) -> String {
    if v.is_nan() || v <= 0.0 {
        return String::new();
    }
    let exponent = v.log10().floor();
    let mantissa = v / 10f64.powf(exponent);
    let nearest = mantissa.round();
    if (mantissa - nearest).abs() > 1e-6 || ![1.0, 2.0, 5.0, 10.0].contains(&nearest) {
        return String::new();
    }
    let decimals = (-exponent).max(0.0) as usize;
    format!("{v:.decimals$}")
}
