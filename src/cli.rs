//! The command line: argument parsing, validation of what clap cannot check, and the run that
//! ties scene, renderer, progress and output together. `main.rs` only calls [`run`].

use crate::fps_test::fps_test;
use crate::math::Real;
use crate::output::{self, ImageFormat, OutputError, IMAGE_EXTENSIONS};
use crate::progress::Progress;
use crate::render::{Order, RenderError, RenderSettings, RenderStats, Renderer, Stage};
use crate::sample::Pattern;
use crate::scene::{default_scene, load_file, parse, Scene, SceneError, DEFAULT_SCENE_RON};
use crate::stats::RayCounts;
use crate::window::{self, WindowError};
use clap::Parser;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// N used when none, or an unusable one, is given (the report's default).
pub const DEFAULT_SAMPLES: u32 = 2;
/// The adaptive threshold when `--adaptive` is given without one: on the quality benchmark's
/// default scene (docs/adaptive-sampling.md), at finest 4×4, the worst pixel stays uniform
/// 4×4's own up to 0.05 and jumps at 0.2, and lower thresholds buy 0.6% of RMSE for 12% more
/// samples.
pub const DEFAULT_ADAPTIVE_THRESHOLD: &str = "0.02";

/// Largest N accepted: 16×16 = 256 samples per pixel.
pub const MAX_SAMPLES: u32 = 16;

/// whitted: a Whitted-style raytracer.
#[derive(Debug, Parser)]
#[command(name = "whitted", version, about)]
pub struct Args {
    /// Supersampling: N×N samples per pixel, 1 to 16 [default: 2]
    #[arg(value_name = "N", allow_negative_numbers = true)]
    pub samples: Option<String>,

    /// Render headless into this image file and exit, PNG or PPM as its extension (.png, .ppm)
    /// says (without it, a window shows the render)
    #[arg(long, short, value_name = "FILE.png")]
    pub output: Option<PathBuf>,

    /// Image size in pixels, each side 1 to 16384 [default: 1000x1000]
    #[arg(long, value_name = "WxH", allow_hyphen_values = true, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,

    /// Sample adaptively: TAU is the colour contrast (0 to 1) above which a pixel is refined up
    /// to the N×N grid; edges between objects and shadow boundaries are refined too
    #[arg(long, value_name = "TAU", num_args = 0..=1, require_equals = false,
          allow_negative_numbers = true,
          default_missing_value = DEFAULT_ADAPTIVE_THRESHOLD, value_parser = parse_threshold)]
    pub adaptive: Option<Real>,

    /// With --output: also write a grey map of the primary samples each pixel took to this image
    /// file (white = the most any pixel took), to see where adaptive sampling spent them
    #[arg(long, value_name = "FILE.png")]
    pub sample_map: Option<PathBuf>,

    /// Worker threads, 1 to 1024 [default: one per core]
    #[arg(long, value_name = "K", allow_negative_numbers = true,
          value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub threads: Option<u16>,

    /// Write render statistics (time, ray counts) as JSON to this file
    #[arg(long, value_name = "FILE")]
    pub stats_json: Option<PathBuf>,

    /// Render this scene file instead of the built-in default, or read it from standard input
    /// if FILE is - (format: docs/scene-format.md)
    #[arg(long, value_name = "FILE.ron")]
    pub scene: Option<PathBuf>,

    /// The order the image is rendered and shown in: row by row (top to bottom), or column by
    /// column (left to right), as the report's program showed it; the pixels are the same
    /// [default: rows]
    #[arg(long, value_enum, value_name = "ORDER")]
    pub order: Option<OrderArg>,

    /// Where the N×N samples of a pixel lie: the report's regular grid, a rotated grid, one
    /// random point per subpixel, or scrambled Sobol' points; with --adaptive, the samples of
    /// the finest cells [default: grid]
    #[arg(long, value_enum, value_name = "PATTERN")]
    pub pattern: Option<PatternArg>,

    /// Print the default scene's RON on stdout (a starting point for your own) and exit
    #[arg(long)]
    pub print_default_scene: bool,

    /// Benchmark interactivity: render FRAMES preview frames of a scripted orbit headless and
    /// print their median and 95th-percentile times
    #[arg(long, value_name = "FRAMES", allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub fps_test: Option<u32>,

    /// With --fps-test: render its previews at 1/S resolution, 1 to 8; 1 is full resolution
    /// [default: the window's first preview scale, 1/4 at 1000x1000]
    #[arg(long, value_name = "S", allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=8))]
    pub preview_scale: Option<u32>,

    /// In the window, do not re-render when the --scene file is saved
    #[arg(long)]
    pub no_watch: bool,
}

impl Args {
    /// The image size: `--size`, or the report's 1000×1000.
    pub fn size(&self) -> (u32, u32) {
        self.size.unwrap_or(DEFAULT_SIZE)
    }

    /// The flags given that a run of `--fps-test` or `--print-default-scene` has no use for,
    /// as the user would write them.
    fn given(&self) -> Vec<(&'static str, bool)> {
        vec![
            ("N", self.samples.is_some()),
            ("--output", self.output.is_some()),
            ("--size", self.size.is_some()),
            ("--adaptive", self.adaptive.is_some()),
            ("--sample-map", self.sample_map.is_some()),
            ("--threads", self.threads.is_some()),
            ("--stats-json", self.stats_json.is_some()),
            ("--scene", self.scene.is_some()),
            ("--fps-test", self.fps_test.is_some()),
            ("--order", self.order.is_some()),
            ("--preview-scale", self.preview_scale.is_some()),
            ("--no-watch", self.no_watch),
            ("--pattern", self.pattern.is_some()),
        ]
    }
}

/// The values of `--order`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OrderArg {
    /// Row by row, top to bottom.
    Rows,
    /// Column by column, left to right.
    Columns,
}

/// The values of `--pattern` ([`Pattern`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PatternArg {
    /// The report's regular grid: the centre of each subpixel.
    Grid,
    /// The grid turned by atan(1/N) and wrapped into the pixel (RGSS at N = 2).
    Rotated,
    /// Stratified: one random point in each subpixel.
    Jittered,
    /// Owen-scrambled Sobol' points.
    Sobol,
}

impl From<PatternArg> for Pattern {
    fn from(pattern: PatternArg) -> Self {
        match pattern {
            PatternArg::Grid => Pattern::Grid,
            PatternArg::Rotated => Pattern::Rotated,
            PatternArg::Jittered => Pattern::Jittered,
            PatternArg::Sobol => Pattern::Sobol,
        }
    }
}

impl From<OrderArg> for Order {
    fn from(order: OrderArg) -> Self {
        match order {
            OrderArg::Rows => Order::Rows,
            OrderArg::Columns => Order::Columns,
        }
    }
}

/// The image size without `--size`: the report's.
pub const DEFAULT_SIZE: (u32, u32) = (1000, 1000);

/// Largest side accepted by `--size`.
const MAX_SIDE: u32 = 16384;

fn parse_threshold(s: &str) -> Result<Real, String> {
    match s.trim().parse::<Real>() {
        Ok(t) if t > 0.0 && t <= 1.0 => Ok(t),
        _ => Err(format!(
            "'{s}' is not a contrast threshold between 0 (exclusive) and 1"
        )),
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT, e.g. 1000x1000"))?;
    let side = |v: &str| match v.trim().parse::<u32>() {
        Ok(n) if (1..=MAX_SIDE).contains(&n) => Ok(n),
        _ => Err(format!(
            "'{s}': each side must be a whole number from 1 to {MAX_SIDE}"
        )),
    };
    Ok((side(w)?, side(h)?))
}

/// The supersampling N for the positional argument, and a warning when an invalid one had to
/// fall back to the default (report 3.6: no argument or an invalid one gives 2×2; only the
/// invalid one is worth a word).
pub fn samples_from_arg(arg: Option<&str>) -> (u32, Option<String>) {
    let fallback = |why: String| {
        let warning =
            format!("warning: {why}; using {DEFAULT_SAMPLES}x{DEFAULT_SAMPLES} supersampling");
        (DEFAULT_SAMPLES, Some(warning))
    };
    match arg {
        None => (DEFAULT_SAMPLES, None),
        Some(s) => match s.trim().parse::<i64>() {
            Ok(n) if (1..=MAX_SAMPLES as i64).contains(&n) => (n as u32, None),
            Ok(n) => fallback(format!(
                "supersampling N must be 1 to {MAX_SAMPLES}, got {n}"
            )),
            Err(_) => fallback(format!("supersampling N must be a number, got '{s}'")),
        },
    }
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The window could not be shown.
    #[error(transparent)]
    Window(#[from] WindowError),
    /// The scene file was refused.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// Flags that cannot go together, or an output the program cannot write: said before
    /// anything is read or rendered.
    #[error("{0}")]
    Usage(String),
}

impl CliError {
    /// The process exit status for this error: 2 for bad input the user fixes (a scene file, no
    /// display to open a window on), 1 for failures of the run itself.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Window(WindowError::NoDisplay(_)) | Self::Scene(_) | Self::Usage(_) => 2,
            _ => 1,
        }
    }
}

/// The one-line summary printed on stdout when the image is complete.
pub fn summary_line(settings: &RenderSettings, stats: &RenderStats) -> String {
    let rays = stats.rays.total() as f64;
    let n = settings.samples;
    // The report's grid goes unnamed, as it always has.
    let pattern = match settings.pattern {
        Pattern::Grid => String::new(),
        other => format!(" {}", other.name()),
    };
    let sampling = match &stats.adaptive {
        None => format!("{n}x{n}{pattern} = {} samples/px", n * n),
        Some(a) => {
            let pixels = (settings.width as f64 * settings.height as f64).max(1.0);
            format!(
                "adaptive {}, finest {n}x{n}{pattern} = {:.2} samples/px",
                a.threshold,
                stats.rays.primary as f64 / pixels
            )
        }
    };
    format!(
        "rendered {}x{} at {sampling} on {} thread{} in {:.3} s: {:.2} M rays, {:.2} M rays/s",
        settings.width,
        settings.height,
        stats.threads,
        if stats.threads == 1 { "" } else { "s" },
        stats.seconds,
        rays / 1e6,
        rays / 1e6 / stats.seconds.max(1e-9),
    )
}

/// The `--stats-json` file: the settings of the render and what it counted.
#[derive(serde::Serialize)]
struct StatsJson {
    width: u32,
    height: u32,
    supersampling: u32,
    samples_per_pixel: f64,
    adaptive_threshold: Option<Real>,
    pattern: &'static str,
    threads: usize,
    seconds: f64,
    #[serde(flatten)]
    rays: RayCounts,
    total_rays: u64,
}

fn stats_json(settings: &RenderSettings, stats: &RenderStats) -> String {
    let json = StatsJson {
        width: settings.width,
        height: settings.height,
        supersampling: settings.samples,
        samples_per_pixel: stats.rays.primary as f64
            / (settings.width as f64 * settings.height as f64).max(1.0),
        adaptive_threshold: stats.adaptive.map(|a| a.threshold),
        pattern: settings.pattern.name(),
        threads: stats.threads,
        seconds: stats.seconds,
        rays: stats.rays,
        total_rays: stats.rays.total(),
    };
    // Through a `Value`, whose object map is sorted: the keys come out in alphabetical order, as
    // they always have, not in the struct's order.
    let value = serde_json::to_value(json).expect("numbers and options always serialise");
    format!("{value:#}\n")
}

/// Refuses, in one sentence, what clap cannot see: flags the chosen mode would ignore, two
/// files that are one, and an image extension that is not written (the file would not be what
/// its name says).
pub fn validate(args: &Args) -> Result<(), CliError> {
    let usage = |message: String| Err(CliError::Usage(message));
    let given = args.given();
    let named = |ignored: &[&str]| -> Vec<&str> {
        given
            .iter()
            .filter(|(flag, on)| *on && ignored.contains(flag))
            .map(|(flag, _)| *flag)
            .collect()
    };
    if args.print_default_scene {
        let others = named(&[
            "N",
            "--output",
            "--size",
            "--adaptive",
            "--sample-map",
            "--threads",
            "--stats-json",
            "--scene",
            "--fps-test",
            "--order",
            "--preview-scale",
            "--no-watch",
            "--pattern",
        ]);
        if !others.is_empty() {
            return usage(format!(
                "--print-default-scene cannot be used with {} (it prints the scene and renders nothing)",
                others.join(", ")
            ));
        }
    }
    if args.fps_test.is_some() {
        let others = named(&[
            "N",
            "--output",
            "--adaptive",
            "--sample-map",
            "--stats-json",
            "--order",
            "--no-watch",
            "--pattern",
        ]);
        if !others.is_empty() {
            return usage(format!(
                "--fps-test cannot be used with {} (the benchmark renders previews at 1 sample per pixel and writes no file)",
                others.join(", ")
            ));
        }
    }
    if args.preview_scale.is_some() && args.fps_test.is_none() {
        return usage(
            "--preview-scale needs --fps-test (the window picks its preview scale by itself)"
                .into(),
        );
    }
    if args.no_watch && args.output.is_some() {
        return usage(
            "--no-watch cannot be used with --output (only the window watches the scene file)"
                .into(),
        );
    }
    if args.sample_map.is_some() && args.output.is_none() {
        return usage("--sample-map needs --output (the window shows no sample map)".into());
    }
    let files: Vec<(&str, &Path)> = [
        (
            "--scene",
            args.scene.as_deref().filter(|p| *p != Path::new("-")),
        ),
        ("--output", args.output.as_deref()),
        ("--sample-map", args.sample_map.as_deref()),
        ("--stats-json", args.stats_json.as_deref()),
    ]
    .into_iter()
    .filter_map(|(flag, path)| Some((flag, path?)))
    .collect();
    for (i, (flag_a, a)) in files.iter().enumerate() {
        for (flag_b, b) in &files[i + 1..] {
            if same_file(a, b) {
                return usage(format!(
                    "{flag_a} and {flag_b} both name '{}'; give each its own file",
                    a.display()
                ));
            }
        }
    }
    for (flag, path) in [
        ("--output", &args.output),
        ("--sample-map", &args.sample_map),
    ] {
        let Some(path) = path else { continue };
        if ImageFormat::for_path(path).is_none() {
            let why = match path.extension() {
                Some(ext) => format!(
                    "'.{}' is not an image format whitted writes",
                    ext.to_string_lossy()
                ),
                None => "no image extension".to_string(),
            };
            return usage(format!(
                "{flag} '{}': {why}; use {IMAGE_EXTENSIONS}",
                path.display()
            ));
        }
    }
    Ok(())
}

/// Whether `a` and `b` name one file, whether it exists yet or not: the same absolute path once
/// the directories that exist are resolved (symbolic links, `..`), or the same file on disk.
fn same_file(a: &Path, b: &Path) -> bool {
    fn resolved(p: &Path) -> Option<PathBuf> {
        if let Ok(p) = p.canonicalize() {
            return Some(p);
        }
        let abs = std::path::absolute(p).ok()?;
        let name = abs.file_name()?;
        let dir = abs.parent()?;
        Some(
            dir.canonicalize()
                .unwrap_or_else(|_| dir.to_owned())
                .join(name),
        )
    }
    match (resolved(a), resolved(b)) {
        (Some(a), Some(b)) => a == b,
        _ => a == b,
    }
}

/// What a scene read from standard input is called in messages.
const STDIN_NAME: &str = "<stdin>";

/// Reads the scene `--scene` names (standard input for `-`), or the built-in one.
fn scene_of(args: &Args) -> Result<Scene, SceneError> {
    match args.scene.as_deref() {
        Some(path) if path == Path::new("-") => {
            let file = STDIN_NAME.to_string();
            let mut text = String::new();
            std::io::Read::read_to_string(&mut std::io::stdin().lock(), &mut text).map_err(
                |source| SceneError::Read {
                    file: file.clone(),
                    source,
                },
            )?;
            parse(&text, &file)
        }
        Some(path) => load_file(path),
        None => Ok(default_scene()),
    }
}

/// The format of an image path [`validate`] has accepted.
fn image_format(path: &Path) -> ImageFormat {
    ImageFormat::for_path(path).unwrap_or(ImageFormat::Png)
}

/// Runs the program for parsed `args`.
pub fn run(args: &Args) -> Result<(), CliError> {
    validate(args)?;
    if args.print_default_scene {
        print!("{DEFAULT_SCENE_RON}");
        return Ok(());
    }
    // The scene first: a bad file is reported before anything else happens.
    let scene = scene_of(args)?;
    let (width, height) = args.size();
    if let Some(frames) = args.fps_test {
        let threads = args.threads.map_or(0, usize::from);
        let mut stage = Stage::new(Arc::new(scene), threads)?;
        let report = fps_test(&mut stage, width, height, frames, args.preview_scale)?;
        let (pw, ph) = report.preview;
        eprintln!(
            "fps-test: {width}x{height} previews at 1/{} scale ({pw}x{ph}), 1 sample/px, {} threads, {:.0} rays/frame, {:.2} M rays/s; frames digest {:016x}",
            report.scale,
            report.threads,
            report.rays_per_frame(),
            report.mrays_per_second(),
            report.digest
        );
        println!("{}", report.line());
        return Ok(());
    }
    let (samples, warning) = samples_from_arg(args.samples.as_deref());
    if let Some(warning) = warning {
        eprintln!("{warning}");
    }
    let settings = RenderSettings {
        width,
        height,
        samples,
        threads: args.threads.map_or(0, usize::from),
        pattern: args.pattern.map_or(Pattern::Grid, Pattern::from),
    };
    // Fail on a bad path now, not after a long render.
    if let Some(path) = &args.output {
        output::check_writable(path)?;
    }
    for path in [&args.stats_json, &args.sample_map].into_iter().flatten() {
        output::check_writable(path)?;
    }

    let stats = match &args.output {
        Some(path) => {
            let mut renderer = Renderer::new(&scene, settings)?;
            if let Some(threshold) = args.adaptive {
                renderer = renderer.adaptive(threshold);
            }
            let order = args.order.map_or(Order::Rows, Order::from);
            renderer = renderer.order(order);
            let progress = Progress::new(renderer.lines(), order.unit());
            let (image, map, stats) = match &args.sample_map {
                Some(_) => {
                    let (image, map, stats) =
                        renderer.render_with_sample_map(|_| progress.line_done())?;
                    (image, Some(map), stats)
                }
                None => {
                    let (image, stats) = renderer.render(|_| progress.line_done())?;
                    (image, None, stats)
                }
            };
            progress.finish();
            output::write_image(path, &image, image_format(path))?;
            if let (Some(map_path), Some(map)) = (&args.sample_map, map) {
                output::write_image(map_path, &map.to_image(), image_format(map_path))?;
                eprintln!(
                    "sample map: {} (black = 0, white = {} samples per pixel)",
                    map_path.display(),
                    map.max()
                );
            }
            println!("{}", summary_line(&settings, &stats));
            stats
        }
        None => {
            let options = window::Options {
                adaptive: args.adaptive,
                order: args.order.map_or(Order::Rows, Order::from),
                // Standard input cannot be read again.
                watch: args
                    .scene
                    .clone()
                    .filter(|p| !args.no_watch && p != Path::new("-")),
            };
            let shown = window::show(Arc::new(scene), settings, options, |stats| {
                println!("{}", summary_line(&settings, stats));
            })?;
            match shown {
                window::Outcome::Finished(stats) => stats,
                window::Outcome::Closed => return Ok(()),
            }
        }
    };
    if let Some(path) = &args.stats_json {
        output::write_bytes(path, stats_json(&settings, &stats).as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_accepts_1_to_16_and_warns_otherwise() {
        assert_eq!(samples_from_arg(Some("4")), (4, None));
        assert_eq!(samples_from_arg(Some("16")), (16, None));
        assert_eq!(samples_from_arg(None), (2, None), "no N is no mistake");
        for bad in [Some("0"), Some("17"), Some("-3"), Some("four"), Some("")] {
            let (n, warning) = samples_from_arg(bad);
            assert_eq!(n, 2);
            let warning = warning.expect("an invalid N warns");
            let given = bad.unwrap();
            assert!(warning.contains(given), "{warning} should name {given}");
        }
    }

    #[test]
    fn size_parses_and_rejects() {
        assert_eq!(parse_size("300x200"), Ok((300, 200)));
        assert!(parse_size("300").is_err());
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("axb").is_err());
    }
}
