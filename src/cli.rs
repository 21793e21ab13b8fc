//! The command line: argument parsing, the rules between flags, and the run that ties scene,
//! renderer, progress and output together. `main.rs` only calls [`run`].
//!
//! clap parses each value and checks its range. Which flags go together is `RULES`, one
//! entry a rule, checked by [`validate`] rather than by clap's `conflicts_with` and `requires`:
//! a refusal names every flag the mode would ignore and says why in one line, where clap stops
//! at the first conflict and answers with a usage block.

use crate::assemble::{assemble_files, AssembleError};
use crate::camera::Camera;
use crate::fps_test::fps_test;
use crate::math::Real;
use crate::output::{self, ImageFormat, OutputError, IMAGE_EXTENSIONS};
use crate::progress::Progress;
use crate::record::{Record, SceneDigest};
use crate::region::Region;
use crate::render::{Lanes, Order, RenderError, RenderSettings, RenderStats, Renderer, Stage};
use crate::sample::Pattern;
use crate::scene::{default_scene, load_file, parse, Scene, SceneError, DEFAULT_SCENE_RON};
use crate::stats::RayCounts;
use crate::texture::TextureFilter;
use crate::window::{self, WindowError};
use clap::Parser;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// N used when none, or an unusable one, is given (the report's default).
pub const DEFAULT_N: u32 = 2;
/// The adaptive threshold when `--adaptive` is given without one: on the quality benchmark's
/// default scene (docs/adaptive-sampling.md has the figures) it keeps the worst pixel as close
/// to uniform sampling's as a lower threshold would, for fewer samples.
pub const DEFAULT_ADAPTIVE_THRESHOLD: &str = "0.02";

/// Largest N accepted: 16×16 = 256 samples per pixel.
pub const MAX_N: u32 = 16;

/// What the exit status says, in `--help` and (word for word) the README.
pub const EXIT_STATUS: &str = "Exit status: 0 done, 1 the run failed (say, an output file could \
    not be written), 2 a bad argument, a bad scene file, or no display for the window.";

/// The end of `--help`: the window's controls and the exit status.
fn help_tail() -> String {
    format!("{}\n\n{EXIT_STATUS}", crate::window::key_help())
}

/// whitted: a Whitted-style raytracer.
#[derive(Debug, Parser)]
#[command(name = "whitted", version, about, after_long_help = help_tail(),
          args_conflicts_with_subcommands = true)]
pub struct Args {
    /// Supersampling: N×N samples per pixel, 1 to 16; not a number, 0 or above 16: a warning,
    /// then 2×2; with --adaptive, the finest grid (give N first: `whitted 4 --adaptive`)
    /// [default: 2]
    #[arg(value_name = "N", allow_negative_numbers = true)]
    pub n: Option<String>,

    /// Render headless into this image file and exit, PNG or PPM as its extension (.png, .ppm)
    /// says (without it, a window shows the render)
    #[arg(long, short, value_name = "FILE.png")]
    pub output: Option<PathBuf>,

    /// Image size in pixels, each side 1 to 16384 [default: 1000x1000]
    #[arg(long, value_name = "WxH", allow_hyphen_values = true, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,

    /// Sample adaptively: TAU (above 0, at most 1) is the colour contrast above which a pixel is
    /// refined up to the N×N grid; edges between objects and shadow boundaries are refined too
    /// [default when TAU is omitted: 0.02]
    #[arg(long, value_name = "TAU", num_args = 0..=1, require_equals = false,
          allow_negative_numbers = true,
          default_missing_value = DEFAULT_ADAPTIVE_THRESHOLD, value_parser = parse_threshold)]
    pub adaptive: Option<Real>,

    /// With --output: also write a grey map of the primary samples each pixel took to this image
    /// file, .png or .ppm (white = the most any pixel took), to see where adaptive sampling spent
    /// them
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
    pub order: Option<Order>,

    /// Where the N×N samples of a pixel lie: the report's regular grid, a rotated grid, one
    /// random point per subpixel, or scrambled Sobol' points; with --adaptive, the samples of
    /// the finest cells [default: grid]
    #[arg(long, value_enum, value_name = "PATTERN")]
    pub pattern: Option<Pattern>,

    /// How textures (checkers, Julia sets, images) are sampled: none takes each sample's colour
    /// at its point, as the report does; box averages it over the patch of surface the sample
    /// stands for (ray differentials), which removes texture aliasing at few samples
    /// [default: none]
    #[arg(long, value_enum, value_name = "FILTER")]
    pub texture_filter: Option<TextureFilter>,

    /// How the first bounce of primary rays is traced: auto runs it in eight f32 lanes where
    /// the scene allows (AVX2 where the CPU has it) and traces again in f64 every sample the
    /// lanes are unsure of; portable the same without AVX2; off traces every ray in f64
    /// [default: auto]
    #[arg(long, value_enum, value_name = "HOW")]
    pub lanes: Option<Lanes>,

    /// Print the default scene's RON on stdout (a starting point for your own) and exit
    #[arg(long)]
    pub print_default_scene: bool,

    /// Benchmark interactivity: render FRAMES (1 to 100000) preview frames of a scripted orbit
    /// headless and print their median and 95th-percentile times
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

    /// With --output: render only pixels X0..X1 × Y0..Y1 (half-open, 0 ≤ X0 < X1 ≤ width) of
    /// the image; the PNG holds the region and records where it sits, for `whitted assemble`
    #[arg(long, value_name = "X0,X1,Y0,Y1")]
    pub region: Option<String>,

    /// With --output: render only this window of the image, as fractions of its width and
    /// height (decimals or a/b, e.g. 1/3,2/3,0,1), mapped to pixels with a ceiling so that
    /// adjacent windows tile the image exactly
    #[arg(long, value_name = "X0,X1,Y0,Y1")]
    pub crop_window: Option<String>,

    /// With --output: if the output file exists and records this very render (scene, size,
    /// region, N, settings), leave it and render nothing: a rerun of a farm job redoes only what
    /// did not finish
    #[arg(long)]
    pub skip_existing: bool,

    /// With --output: render frames A to B (both included, counted from 0) of the scene's
    /// camera path (`animation` in the scene file), each to --output with its number in place
    /// of %d or %0Nd (e.g. out-%04d.png)
    #[arg(long, value_name = "A..B", value_parser = parse_frames)]
    pub frames: Option<(u32, u32)>,

    /// With --output: render frame K (counted from 0) of the scene's camera path; --output may
    /// hold its number as --frames' does
    #[arg(long, value_name = "K")]
    pub frame: Option<u32>,

    /// Put the tiles of one render together: `whitted assemble -o whole.png TILE.png...`
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Check that the tiles (PNGs rendered with --region or --crop-window) are of one render and
    /// cover its image exactly once, and write the whole image atomically: byte for byte the
    /// PNG a render of the whole image writes
    Assemble {
        /// The whole image to write, .png or .ppm
        #[arg(long, short, value_name = "FILE.png")]
        output: PathBuf,
        /// The tiles
        #[arg(value_name = "TILE.png", required = true)]
        tiles: Vec<PathBuf>,
    },
}

impl Args {
    /// The image size: `--size`, or the report's 1000×1000.
    pub fn size(&self) -> (u32, u32) {
        self.size.unwrap_or(DEFAULT_SIZE)
    }

    /// The worker threads to ask for: `--threads`, or 0, which lets the renderer take one per
    /// core.
    fn threads(&self) -> usize {
        self.threads.map_or(0, usize::from)
    }
}

/// The image size without `--size`: the report's.
pub const DEFAULT_SIZE: (u32, u32) = (1000, 1000);

/// Largest side accepted by `--size`.
const MAX_SIDE: u32 = 16384;

fn parse_threshold(s: &str) -> Result<Real, String> {
    match s.trim().parse::<Real>() {
        Ok(t) if t > 0.0 && t <= 1.0 => Ok(t),
        // `whitted --adaptive 4` means N = 4 more often than a threshold of 4.
        Ok(t) if t.fract() == 0.0 && (2.0..=MAX_N as Real).contains(&t) => Err(format!(
            "'{s}' is not a contrast threshold between 0 (exclusive) and 1; for a finest grid \
             of {t}×{t}, give N first: `whitted {t} --adaptive`"
        )),
        _ => Err(format!(
            "'{s}' is not a contrast threshold between 0 (exclusive) and 1"
        )),
    }
}

fn parse_frames(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("'{s}' is not a frame range A..B (both included, e.g. 0..119)");
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    // `A..=B` is read as `A..B`: both are inclusive here, as POV-Ray's +SF/+EF are.
    let b = b.strip_prefix('=').unwrap_or(b);
    let (a, b): (u32, u32) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if a > b {
        return Err(format!("'{s}': the first frame is after the last"));
    }
    Ok((a, b))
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

/// N for the positional argument, and a warning when an invalid one had to fall back to the
/// default (report 3.6: no argument or an invalid one gives 2×2; only the invalid one is worth
/// a word). The argument is parsed here rather than by clap because a bad N is a warning, not
/// a usage error.
pub fn n_from_arg(arg: Option<&str>) -> (u32, Option<String>) {
    let fallback = |why: String| {
        let warning = format!("warning: {why}; using {DEFAULT_N}x{DEFAULT_N} supersampling");
        (DEFAULT_N, Some(warning))
    };
    match arg {
        None => (DEFAULT_N, None),
        Some(s) => match s.trim().parse::<i64>() {
            Ok(n) if (1..=MAX_N as i64).contains(&n) => (n as u32, None),
            Ok(n) => fallback(format!("supersampling N must be 1 to {MAX_N}, got {n}")),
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
    /// Tiles could not be assembled.
    #[error(transparent)]
    Assemble(#[from] AssembleError),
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
            Self::Assemble(err) => err.exit_code(),
            _ => 1,
        }
    }
}

/// One rule between flags: what `flag`, when given, refuses, and why (the refusal's words in
/// parentheses).
struct Rule {
    flag: &'static str,
    refuses: Refuses,
    why: &'static str,
}

/// What a [`Rule`]'s flag refuses.
enum Refuses {
    /// Every other flag.
    AllOthers,
    /// These flags.
    Any(&'static [&'static str]),
    /// Its own use without this flag.
    Without(&'static str),
}

/// Which flags go together, checked in this order: the first rule broken is the one refused.
const RULES: &[Rule] = &[
    Rule {
        flag: "--print-default-scene",
        refuses: Refuses::AllOthers,
        why: "it prints the scene and renders nothing",
    },
    Rule {
        flag: "--fps-test",
        refuses: Refuses::Any(&[
            "N",
            "--output",
            "--adaptive",
            "--sample-map",
            "--stats-json",
            "--order",
            "--no-watch",
            "--pattern",
            "--texture-filter",
        ]),
        why: "the benchmark renders previews at 1 sample per pixel and writes no file",
    },
    Rule {
        flag: "--preview-scale",
        refuses: Refuses::Without("--fps-test"),
        why: "the window picks its preview scale by itself",
    },
    Rule {
        flag: "--no-watch",
        refuses: Refuses::Any(&["--output"]),
        why: "only the window watches the scene file",
    },
    Rule {
        flag: "--sample-map",
        refuses: Refuses::Without("--output"),
        why: "the window shows no sample map",
    },
    Rule {
        flag: "--frames",
        refuses: Refuses::Any(&["--frame", "--sample-map", "--stats-json"]),
        why: "it writes one image a frame; for one frame's sample map or stats use --frame",
    },
    Rule {
        flag: "--frames",
        refuses: Refuses::Without("--output"),
        why: "it writes numbered image files; the window plays the path with Space",
    },
    Rule {
        flag: "--frame",
        refuses: Refuses::Without("--output"),
        why: "it writes an image file; the window plays the path with Space",
    },
    Rule {
        flag: "--region",
        refuses: Refuses::Any(&["--crop-window"]),
        why: "both say which pixels to render; give one",
    },
    Rule {
        flag: "--region",
        refuses: Refuses::Without("--output"),
        why: "the window shows the whole image",
    },
    Rule {
        flag: "--crop-window",
        refuses: Refuses::Without("--output"),
        why: "the window shows the whole image",
    },
    Rule {
        flag: "--skip-existing",
        refuses: Refuses::Without("--output"),
        why: "it skips an output file that is already rendered",
    },
    Rule {
        flag: "--skip-existing",
        refuses: Refuses::Any(&["--sample-map", "--stats-json"]),
        why: "a skipped render has neither",
    },
];

/// Whether the arguments give a flag.
type IsGiven = fn(&Args) -> bool;

/// Every flag as the user writes it, and whether `args` gives it. A refusal lists the flags it
/// names in this order.
const FLAGS: &[(&str, IsGiven)] = &[
    ("N", |a| a.n.is_some()),
    ("--output", |a| a.output.is_some()),
    ("--size", |a| a.size.is_some()),
    ("--adaptive", |a| a.adaptive.is_some()),
    ("--sample-map", |a| a.sample_map.is_some()),
    ("--threads", |a| a.threads.is_some()),
    ("--stats-json", |a| a.stats_json.is_some()),
    ("--scene", |a| a.scene.is_some()),
    ("--fps-test", |a| a.fps_test.is_some()),
    ("--order", |a| a.order.is_some()),
    ("--preview-scale", |a| a.preview_scale.is_some()),
    ("--no-watch", |a| a.no_watch),
    ("--pattern", |a| a.pattern.is_some()),
    ("--texture-filter", |a| a.texture_filter.is_some()),
    ("--lanes", |a| a.lanes.is_some()),
    ("--print-default-scene", |a| a.print_default_scene),
    ("--region", |a| a.region.is_some()),
    ("--crop-window", |a| a.crop_window.is_some()),
    ("--skip-existing", |a| a.skip_existing),
    ("--frames", |a| a.frames.is_some()),
    ("--frame", |a| a.frame.is_some()),
];

/// Whether `args` gives `flag`, one of [`FLAGS`].
fn given(args: &Args, flag: &str) -> bool {
    FLAGS
        .iter()
        .any(|(name, is_given)| *name == flag && is_given(args))
}

impl Rule {
    /// The refusal of `args` under this rule, if they break it.
    fn refusal(&self, args: &Args) -> Option<String> {
        if !given(args, self.flag) {
            return None;
        }
        let (flag, why) = (self.flag, self.why);
        let clashing: Vec<&str> = match self.refuses {
            Refuses::Without(needed) => {
                return (!given(args, needed)).then(|| format!("{flag} needs {needed} ({why})"));
            }
            Refuses::AllOthers => given_among(args, |name| name != flag),
            Refuses::Any(refused) => given_among(args, |name| refused.contains(&name)),
        };
        (!clashing.is_empty())
            .then(|| format!("{flag} cannot be used with {} ({why})", clashing.join(", ")))
    }
}

/// The flags `args` gives that `pick` picks, in the order of [`FLAGS`].
fn given_among(args: &Args, pick: impl Fn(&str) -> bool) -> Vec<&'static str> {
    FLAGS
        .iter()
        .filter(|(name, is_given)| pick(name) && is_given(args))
        .map(|(name, _)| *name)
        .collect()
}

/// Refuses, in one sentence, what clap does not check: a broken rule between flags
/// (`RULES`), two files that are one, and an image extension that is not written (the file
/// would not be what its name says).
pub fn validate(args: &Args) -> Result<(), CliError> {
    if let Some(refusal) = RULES.iter().find_map(|rule| rule.refusal(args)) {
        return Err(CliError::Usage(refusal));
    }
    check_files_differ(args)?;
    check_image_formats(&[
        ("--output", &args.output),
        ("--sample-map", &args.sample_map),
    ])?;
    let partial = args.region.is_some()
        || args.crop_window.is_some()
        || args.skip_existing
        || args.frames.is_some()
        || args.frame.is_some();
    if let Some(path) = args.output.as_deref().filter(|_| partial) {
        if image_format(path) != ImageFormat::Png {
            return Err(CliError::Usage(format!(
                "--output '{}': a region, a frame or --skip-existing needs a .png output, which records the render it holds",
                path.display()
            )));
        }
    }
    Ok(())
}

/// Refuses two of the files the run reads or writes naming one.
fn check_files_differ(args: &Args) -> Result<(), CliError> {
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
                return Err(CliError::Usage(format!(
                    "{flag_a} and {flag_b} both name '{}'; give each its own file",
                    a.display()
                )));
            }
        }
    }
    Ok(())
}

/// Refuses an image path whose extension names no format whitted writes.
fn check_image_formats(paths: &[(&str, &Option<PathBuf>)]) -> Result<(), CliError> {
    for &(flag, path) in paths {
        let Some(path) = path else { continue };
        if ImageFormat::for_path(path).is_none() {
            let why = match path.extension() {
                Some(ext) => format!(
                    "'.{}' is not an image format whitted writes",
                    ext.to_string_lossy()
                ),
                None => "no image extension".to_string(),
            };
            return Err(CliError::Usage(format!(
                "{flag} '{}': {why}; use {IMAGE_EXTENSIONS}",
                path.display()
            )));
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

/// Reads the scene `--scene` names (standard input for `-`), or the built-in one, and its
/// digest ([`SceneDigest`]: the bytes of the scene and of every file it loads).
fn scene_of(args: &Args) -> Result<(Scene, u64), SceneError> {
    let mut digest = SceneDigest::default();
    let scene = match args.scene.as_deref() {
        Some(path) if path == Path::new("-") => {
            let file = STDIN_NAME.to_string();
            let limit = crate::scene::input::max_input_bytes();
            let text = crate::scene::input::read_bounded(std::io::stdin().lock(), limit).map_err(
                |source| SceneError::Read {
                    file: file.clone(),
                    source,
                },
            )?;
            digest.add(text.as_bytes());
            parse(&text, &file)?
        }
        Some(path) => {
            let scene = load_file(path)?;
            // Read again rather than kept from the load: meshes are parsed as they are read.
            // A file saved in between gives a digest of the new bytes and a tile of the old,
            // which assembly then refuses against tiles of either.
            for source in &scene.sources {
                let bytes = std::fs::read(source).map_err(|e| SceneError::Read {
                    file: source.display().to_string(),
                    source: e,
                })?;
                digest.add(&bytes);
            }
            scene
        }
        None => {
            digest.add(DEFAULT_SCENE_RON.as_bytes());
            default_scene()
        }
    };
    Ok((scene, digest.value()))
}

/// The format of an image path [`validate`] has accepted.
fn image_format(path: &Path) -> ImageFormat {
    ImageFormat::for_path(path).unwrap_or(ImageFormat::Png)
}

/// Runs the program for parsed `args`.
pub fn run(args: &Args) -> Result<(), CliError> {
    if let Some(Command::Assemble { output, tiles }) = &args.command {
        check_image_formats(&[("--output", &Some(output.clone()))])?;
        let record = assemble_files(tiles, output)?;
        let (w, h) = record.size;
        eprintln!(
            "assembled {} tiles into {w}x{h} '{}'",
            tiles.len(),
            output.display()
        );
        return Ok(());
    }
    validate(args)?;
    if args.print_default_scene {
        print!("{DEFAULT_SCENE_RON}");
        return Ok(());
    }
    let region = region_of(args, args.size())?;
    // The scene first: a bad file is reported before anything else happens.
    let (scene, digest) = scene_of(args)?;
    if let Some(frames) = args.fps_test {
        return run_fps_test(args, scene, frames);
    }
    let (n, warning) = n_from_arg(args.n.as_deref());
    if let Some(warning) = warning {
        eprintln!("{warning}");
    }
    let (width, height) = args.size();
    let settings = RenderSettings {
        width,
        height,
        n,
        threads: args.threads(),
        pattern: args.pattern.unwrap_or_default(),
        texture_filter: args.texture_filter.unwrap_or_default(),
        lanes: args.lanes.unwrap_or_default(),
    };
    let frames = frames_of(args, &scene)?;
    // Fail on a bad path now, not after a long render.
    let first_output = match (&args.output, frames) {
        (Some(pattern), Some((first, _))) => Some(frame_path(pattern, first)?),
        (output, _) => output.clone(),
    };
    for path in [&first_output, &args.stats_json, &args.sample_map]
        .into_iter()
        .flatten()
    {
        output::check_writable(path)?;
    }
    if let (Some(pattern), Some(range)) = (&args.output, frames) {
        if args.frames.is_some() {
            return render_frames(args, &scene, settings, (region, digest), pattern, range);
        }
    }
    let max_depth = scene.max_depth;
    let stats = match &args.output {
        Some(path) => {
            let frame = args.frame;
            let record = Record::new(&settings, region, args.adaptive, frame, digest);
            let path = &match frame {
                Some(k) => frame_path(path, k)?,
                None => path.clone(),
            };
            let camera = camera_of(&scene, frame);
            match render_to_file(args, &scene, (settings, &camera), &record, path)? {
                Some(stats) => stats,
                None => return Ok(()),
            }
        }
        None => match show_window(args, scene, settings)? {
            Some(stats) => stats,
            None => return Ok(()),
        },
    };
    if let Some(warning) = budget_warning(&stats.rays, max_depth) {
        eprintln!("{warning}");
    }
    if let Some(path) = &args.stats_json {
        output::write_bytes(path, stats_json(&settings, &stats).as_bytes())?;
    }
    Ok(())
}

/// The one line that says how many samples reached the budget of their ray tree
/// ([`crate::trace::RAY_TREE_BUDGET`]), if any did.
fn budget_warning(rays: &RayCounts, max_depth: u32) -> Option<String> {
    let cut = rays.samples_over_budget;
    (cut > 0).then(|| {
        format!(
            "warning: {cut} sample{} reached the budget of {} reflected and refracted rays per \
             sample at max_depth {max_depth}; their deeper branches were cut (a lower max_depth, \
             or reflectivity + transparency + refractivity at most 1, keeps the tree within it)",
            if cut == 1 { "" } else { "s" },
            crate::trace::RAY_TREE_BUDGET,
        )
    })
}

/// Runs the `--fps-test` benchmark on `scene`: its figures on stderr, its report line on
/// stdout.
fn run_fps_test(args: &Args, scene: Scene, frames: u32) -> Result<(), CliError> {
    let (width, height) = args.size();
    let mut stage = Stage::new(Arc::new(scene), args.threads())?;
    let report = fps_test(
        &mut stage,
        width,
        height,
        frames,
        (args.preview_scale, args.lanes.unwrap_or_default()),
    )?;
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
    Ok(())
}

/// The region `--region` or `--crop-window` asks for, or the whole `size` image.
fn region_of(args: &Args, size: (u32, u32)) -> Result<Region, CliError> {
    let usage = |flag: &str, e: crate::region::RegionError| {
        CliError::Usage(format!("{flag} for a {}x{} image: {e}", size.0, size.1))
    };
    match (&args.region, &args.crop_window) {
        (Some(text), _) => Region::parse_pixels(text, size).map_err(|e| usage("--region", e)),
        (_, Some(text)) => Region::parse_crop(text, size).map_err(|e| usage("--crop-window", e)),
        _ => Ok(Region::whole(size)),
    }
}

/// Whether `path` holds, whole, the render `record` describes (for `--skip-existing`): it
/// records that render and its pixels decode. Outputs are written atomically, so a file under
/// the output's name is either a finished render or none at all; decoding it checks the rest.
fn already_rendered(path: &Path, record: &Record) -> bool {
    matches!(crate::assemble::read_tile(path), Ok(tile) if tile.record == *record)
}

/// Renders headless into `path` (a PNG records `record`), and the sample map if
/// `--sample-map` asks for one, with progress on stderr and the summary line on stdout. `None`
/// if `--skip-existing` found the render already there.
fn render_to_file(
    args: &Args,
    scene: &Scene,
    (settings, camera): (RenderSettings, &Camera),
    record: &Record,
    path: &Path,
) -> Result<Option<RenderStats>, CliError> {
    if args.skip_existing && already_rendered(path, record) {
        eprintln!(
            "skipped '{}': it exists and records this render",
            path.display()
        );
        return Ok(None);
    }
    let mut renderer = Renderer::with_camera(scene, camera, settings)?.region(record.region)?;
    if let Some(threshold) = args.adaptive {
        renderer = renderer.adaptive(threshold);
    }
    let order = args.order.unwrap_or_default();
    renderer = renderer.order(order);
    let progress = match args.frames {
        // Frames report their own progress, a frame at a time.
        Some(_) => Progress::hidden(),
        None => Progress::new(renderer.lines(), order.unit()),
    };
    let (image, map, stats) = match &args.sample_map {
        Some(_) => {
            let (image, map, stats) = renderer.render_with_sample_map(|_| progress.line_done())?;
            (image, Some(map), stats)
        }
        None => {
            let (image, stats) = renderer.render(|_| progress.line_done())?;
            (image, None, stats)
        }
    };
    progress.finish();
    match image_format(path) {
        ImageFormat::Png => output::write_recorded_png(path, &image, record)?,
        format => output::write_image(path, &image, format)?,
    }
    if let (Some(map_path), Some(map)) = (&args.sample_map, map) {
        output::write_image(map_path, &map.to_image(), image_format(map_path))?;
        eprintln!(
            "sample map: {} (black = 0, white = {} samples per pixel)",
            map_path.display(),
            map.max()
        );
    }
    let summary = summary_line(&settings, &stats);
    match record.frame {
        Some(k) => println!("frame {k}: {summary}"),
        None => println!("{summary}"),
    }
    Ok(Some(stats))
}

/// The frames `--frames` or `--frame` asks for (first and last, both included), checked
/// against the scene's camera path; `None` for a still.
fn frames_of(args: &Args, scene: &Scene) -> Result<Option<(u32, u32)>, CliError> {
    let (range, flag) = match (args.frames, args.frame) {
        (Some(range), _) => (range, "--frames"),
        (None, Some(k)) => ((k, k), "--frame"),
        (None, None) => return Ok(None),
    };
    let path = scene.animation.as_ref().ok_or_else(|| {
        CliError::Usage(format!(
            "{flag}: the scene has no camera path; give it an `animation` (an Orbit or Keys, \
             docs/scene-format.md#animation)"
        ))
    })?;
    let frames = path.frames();
    if range.1 >= frames {
        return Err(CliError::Usage(format!(
            "{flag}: the scene's camera path has {frames} frame{}, 0..{}; frame {} is past its end",
            if frames == 1 { "" } else { "s" },
            frames - 1,
            range.1
        )));
    }
    Ok(Some(range))
}

/// The camera of `frame` of the scene's path, or the scene's own.
fn camera_of(scene: &Scene, frame: Option<u32>) -> Camera {
    match (frame, &scene.animation) {
        (Some(k), Some(path)) => path.camera(&scene.camera, k),
        _ => scene.camera.clone(),
    }
}

/// The output file of frame `k`: `pattern` with `k` in place of its `%d` or `%0Nd` (`%%` is a
/// `%`), or `pattern` itself if it has neither. Only the file name may hold one, so that a
/// directory named `100%` is safe.
pub fn frame_path(pattern: &Path, k: u32) -> Result<PathBuf, CliError> {
    let usage = |why: &str| {
        CliError::Usage(format!(
            "--output '{}': {why}; a frame's number goes in as %d or %0Nd, e.g. out-%04d.png",
            pattern.display()
        ))
    };
    let Some(name) = pattern.file_name() else {
        return Err(usage("no file name"));
    };
    let name = name
        .to_str()
        .ok_or_else(|| usage("the file name is not UTF-8"))?;
    let (mut out, mut rest, mut numbers) = (String::new(), name, 0);
    while let Some(at) = rest.find('%') {
        out.push_str(&rest[..at]);
        let spec = &rest[at + 1..];
        if let Some(after) = spec.strip_prefix('%') {
            out.push('%');
            rest = after;
            continue;
        }
        let digits = spec.bytes().take_while(u8::is_ascii_digit).count();
        if spec.as_bytes().get(digits) != Some(&b'd') || (digits > 0 && !spec.starts_with('0')) {
            return Err(usage("a '%' must start %d, %0Nd or %%"));
        }
        let width: usize = spec[..digits].parse().unwrap_or(0);
        if width > 9 {
            return Err(usage("at most 9 digits"));
        }
        out.push_str(&format!("{k:0width$}"));
        numbers += 1;
        rest = &spec[digits + 1..];
    }
    out.push_str(rest);
    if numbers > 1 {
        return Err(usage("more than one frame number"));
    }
    Ok(pattern.with_file_name(out))
}

/// Renders frames `first..=last` of the scene's camera path, each to its file (`pattern`
/// numbered), with a frame-by-frame progress bar and, at the end, the time per frame.
fn render_frames(
    args: &Args,
    scene: &Scene,
    settings: RenderSettings,
    (region, digest): (Region, u64),
    pattern: &Path,
    (first, last): (u32, u32),
) -> Result<(), CliError> {
    if first != last && frame_path(pattern, 0)? == frame_path(pattern, 1)? {
        return Err(CliError::Usage(format!(
            "--frames {first}..{last}: --output '{}' would be the same file for every frame; \
             put the number in with %d or %0Nd, e.g. out-%04d.png",
            pattern.display()
        )));
    }
    let count = last - first + 1;
    let progress = Progress::frames(count);
    let start = std::time::Instant::now();
    let (mut rendered, mut skipped, mut cut) = (0u32, 0u32, 0u64);
    for k in first..=last {
        let record = Record::new(&settings, region, args.adaptive, Some(k), digest);
        let path = frame_path(pattern, k)?;
        let camera = camera_of(scene, Some(k));
        match render_to_file(args, scene, (settings, &camera), &record, &path)? {
            Some(stats) => {
                rendered += 1;
                cut += stats.rays.samples_over_budget;
            }
            None => skipped += 1,
        }
        progress.line_done();
    }
    progress.finish();
    let seconds = start.elapsed().as_secs_f64();
    let skips = match skipped {
        0 => String::new(),
        n => format!(", {n} skipped (already rendered)"),
    };
    let rate = match rendered {
        0 => String::new(),
        n => {
            let per_frame = seconds / n as f64;
            format!(
                ": {per_frame:.3} s a frame, {:.1} frames a minute",
                60.0 / per_frame
            )
        }
    };
    println!(
        "rendered {rendered} frame{} of {first}..{last}{skips} in {seconds:.2} s{rate}",
        if rendered == 1 { "" } else { "s" },
    );
    let rays = RayCounts {
        samples_over_budget: cut,
        ..RayCounts::default()
    };
    if let Some(warning) = budget_warning(&rays, scene.max_depth) {
        eprintln!("{warning}");
    }
    Ok(())
}

/// Shows the render in a window and prints the summary line once the first image is complete:
/// that image's statistics, or `None` if the window was closed before.
fn show_window(
    args: &Args,
    scene: Scene,
    settings: RenderSettings,
) -> Result<Option<RenderStats>, CliError> {
    let options = window::Options {
        adaptive: args.adaptive,
        order: args.order.unwrap_or_default(),
        // Standard input cannot be read again.
        watch: args
            .scene
            .clone()
            .filter(|p| !args.no_watch && p != Path::new("-")),
        scene_name: args.scene.as_deref().map(|p| match p.file_name() {
            _ if p == Path::new("-") => STDIN_NAME.to_string(),
            Some(name) => name.to_string_lossy().into_owned(),
            None => p.display().to_string(),
        }),
    };
    let shown = window::show(Arc::new(scene), settings, options, |stats| {
        println!("{}", summary_line(&settings, stats));
    })?;
    Ok(match shown {
        window::Outcome::Finished(stats) => Some(stats),
        window::Outcome::Closed => None,
    })
}

/// The one-line summary printed on stdout when the image is complete.
pub fn summary_line(settings: &RenderSettings, stats: &RenderStats) -> String {
    let rays = stats.rays.total() as f64;
    let n = settings.n;
    // The grid, the report's sampling, is what a line without a pattern's name means.
    let pattern = match settings.pattern {
        Pattern::Grid => String::new(),
        other => format!(" {}", other.name()),
    };
    let sampling = match &stats.adaptive {
        None => format!("{n}x{n}{pattern} = {} samples/px", n * n),
        Some(a) => {
            let pixels = (stats.region.pixels() as f64).max(1.0);
            format!(
                "adaptive {}, finest {n}x{n}{pattern} = {:.2} samples/px",
                a.threshold,
                stats.rays.primary as f64 / pixels
            )
        }
    };
    let sampling = match settings.texture_filter {
        TextureFilter::None => sampling,
        filter => format!("{sampling}, textures {}-filtered", filter.name()),
    };
    let (width, height) = (settings.width, settings.height);
    let what = if stats.region.is_whole((width, height)) {
        format!("{width}x{height}")
    } else {
        let (w, h) = stats.region.size();
        format!("region {} ({w}x{h}) of {width}x{height}", stats.region)
    };
    format!(
        "rendered {what} at {sampling} on {} thread{} in {:.3} s: {:.2} M rays, {:.2} M rays/s",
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
    texture_filter: &'static str,
    threads: usize,
    seconds: f64,
    /// Only for a region: `[x0, x1, y0, y1]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    region: Option<[u32; 4]>,
    #[serde(flatten)]
    rays: RayCounts,
    total_rays: u64,
}

fn stats_json(settings: &RenderSettings, stats: &RenderStats) -> String {
    let json = StatsJson {
        width: settings.width,
        height: settings.height,
        supersampling: settings.n,
        samples_per_pixel: stats.rays.primary as f64 / (stats.region.pixels() as f64).max(1.0),
        adaptive_threshold: stats.adaptive.map(|a| a.threshold),
        pattern: settings.pattern.name(),
        texture_filter: settings.texture_filter.name(),
        threads: stats.threads,
        seconds: stats.seconds,
        region: (!stats.region.is_whole((settings.width, settings.height))).then(|| {
            let r = stats.region;
            [r.x0, r.x1, r.y0, r.y1]
        }),
        rays: stats.rays,
        total_rays: stats.rays.total(),
    };
    // Through a `Value`, whose object map is sorted: the keys come out in alphabetical order,
    // so the file does not change when a field moves in the struct.
    let value = serde_json::to_value(json).expect("numbers and options always serialise");
    format!("{value:#}\n")
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{CommandFactory, ValueEnum};

    #[test]
    fn n_accepts_1_to_16_and_warns_otherwise() {
        assert_eq!(n_from_arg(Some("4")), (4, None));
        assert_eq!(n_from_arg(Some("16")), (16, None));
        assert_eq!(n_from_arg(None), (2, None), "no N is no mistake");
        for bad in [Some("0"), Some("17"), Some("-3"), Some("four"), Some("")] {
            let (n, warning) = n_from_arg(bad);
            assert_eq!(n, 2);
            let warning = warning.expect("an invalid N warns");
            let given = bad.unwrap();
            assert!(warning.contains(given), "{warning} should name {given}");
        }
    }

    #[test]
    fn a_frame_number_goes_where_the_pattern_says() {
        let path = |p: &str, k| frame_path(Path::new(p), k).map(|p| p.display().to_string());
        assert_eq!(path("out-%04d.png", 7).unwrap(), "out-0007.png");
        assert_eq!(path("dir/%d.png", 120).unwrap(), "dir/120.png");
        assert_eq!(path("a%%-%02d.png", 3).unwrap(), "a%-03.png");
        assert_eq!(
            path("100%/still.png", 3).unwrap(),
            "100%/still.png",
            "names only"
        );
        assert_eq!(path("still.png", 3).unwrap(), "still.png");
        assert_eq!(
            path("f%d.png", 123456).unwrap(),
            "f123456.png",
            "wider than asked"
        );
        for bad in ["f%x.png", "f%4d.png", "f%d-%d.png", "f%010d.png", "f%.png"] {
            assert!(path(bad, 1).is_err(), "{bad}");
        }
    }

    #[test]
    fn frame_ranges_include_both_ends() {
        assert_eq!(parse_frames("0..119"), Ok((0, 119)));
        assert_eq!(parse_frames("3..=3"), Ok((3, 3)));
        for bad in ["3", "3..", "..3", "5..2", "a..b", "-1..2"] {
            assert!(parse_frames(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn size_parses_and_rejects() {
        assert_eq!(parse_size("300x200"), Ok((300, 200)));
        assert!(parse_size("300").is_err());
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("axb").is_err());
    }

    /// How clap spells each argument in a message: its long flag, or the value name of N.
    fn clap_names() -> Vec<String> {
        Args::command()
            .get_arguments()
            .filter_map(|arg| match arg.get_long() {
                Some(long) => Some(format!("--{long}")),
                None if arg.is_positional() => Some(arg.get_value_names()?[0].to_string()),
                None => None,
            })
            .collect()
    }

    #[test]
    fn the_flags_of_the_rules_are_clap_s_arguments_each_once() {
        let mut ours: Vec<String> = FLAGS.iter().map(|(name, _)| name.to_string()).collect();
        let mut clap = clap_names();
        ours.sort();
        clap.sort();
        assert_eq!(ours, clap, "FLAGS lists every argument under clap's name");
        for rule in RULES {
            let mut named = vec![rule.flag];
            match rule.refuses {
                Refuses::AllOthers => {}
                Refuses::Any(flags) => named.extend(flags),
                Refuses::Without(flag) => named.push(flag),
            }
            for flag in named {
                assert!(FLAGS.iter().any(|(name, _)| *name == flag), "{flag}");
            }
        }
    }

    fn parse(args: &[&str]) -> Args {
        Args::try_parse_from(std::iter::once("whitted").chain(args.iter().copied()))
            .expect("clap accepts these")
    }

    fn refusal(args: &[&str]) -> Option<String> {
        RULES.iter().find_map(|rule| rule.refusal(&parse(args)))
    }

    #[test]
    fn a_rule_names_only_the_flags_given_and_in_the_order_of_flags() {
        assert_eq!(
            refusal(&["--fps-test", "2", "--size", "8x8", "--threads", "1"]),
            None
        );
        assert_eq!(
            refusal(&[
                "--pattern",
                "grid",
                "--order",
                "rows",
                "--fps-test",
                "2",
                "3"
            ]),
            Some(
                "--fps-test cannot be used with N, --order, --pattern (the benchmark renders \
                 previews at 1 sample per pixel and writes no file)"
                    .into()
            )
        );
        assert_eq!(
            refusal(&["--no-watch", "--print-default-scene", "--fps-test", "2"]),
            Some(
                "--print-default-scene cannot be used with --fps-test, --no-watch (it prints the \
                 scene and renders nothing)"
                    .into()
            ),
            "the first rule broken is the one refused"
        );
        assert_eq!(
            refusal(&["--preview-scale", "2"]),
            Some(
                "--preview-scale needs --fps-test (the window picks its preview scale by itself)"
                    .into()
            )
        );
        assert_eq!(
            refusal(&["--no-watch", "-o", "x.png"]),
            Some(
                "--no-watch cannot be used with --output (only the window watches the scene file)"
                    .into()
            )
        );
        assert_eq!(refusal(&["--no-watch", "--scene", "s.ron"]), None);
    }

    #[test]
    fn the_library_enums_are_the_values_clap_takes() {
        for pattern in Pattern::ALL {
            let value = pattern.to_possible_value().expect("no value is hidden");
            assert_eq!(value.get_name(), pattern.name(), "--stats-json names it so");
        }
        assert_eq!(
            parse(&[]).pattern.unwrap_or_default(),
            Pattern::Grid,
            "--help says grid"
        );
        assert_eq!(
            parse(&[]).order.unwrap_or_default(),
            Order::Rows,
            "--help says rows"
        );
        assert_eq!(parse(&["--order", "columns"]).order, Some(Order::Columns));
    }
}
