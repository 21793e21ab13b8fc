//! Shared test helpers: golden-image comparison with a stated tolerance ([`whitted::metrics`]
//! measures the difference), the artifact directory and fresh scratch directories in it, PNG
//! reading, the example scenes, and running the binary.

#![allow(dead_code)]

pub mod bounded;

use std::path::PathBuf;
use whitted::render::Image;

/// Where tests write images for a person to look at.
pub fn artifact_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    let dir = target.join("snapshots");
    std::fs::create_dir_all(&dir).expect("create target/snapshots");
    dir
}

/// A fresh, empty directory `name` under [`artifact_dir`], for one test's files.
pub fn scratch(name: &str) -> PathBuf {
    let dir = artifact_dir().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names of the entries of `dir`, sorted.
pub fn names(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Runs the whitted binary on `args` and waits for it.
pub fn whitted(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_whitted"))
        .args(args)
        .output()
        .expect("run whitted")
}

/// `whitted ARGS --size 40x30 --output OUT --stats-json JSON`.
pub fn whitted_40x30(
    args: &[&str],
    out: &std::path::Path,
    json: &std::path::Path,
) -> std::process::Output {
    let mut all = args.to_vec();
    all.extend(["--size", "40x30", "--output", out.to_str().unwrap()]);
    all.extend(["--stats-json", json.to_str().unwrap()]);
    whitted(&all)
}

/// Reads a PNG as an RGB8 image.
pub fn read_png(path: &std::path::Path) -> Image {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
        .to_rgb8();
    Image {
        width: img.width(),
        height: img.height(),
        pixels: img.into_raw(),
    }
}

/// Compares `actual` with the golden `tests/snapshots/<name>.png`: fails if the PSNR is under
/// `min_psnr_db` or any channel differs by more than `max_channel` 8-bit steps. On failure the
/// actual image and an amplified difference image go to `target/snapshots/`, and the message
/// gives the figures. With `WHITTED_UPDATE_SNAPSHOTS=1` the golden is rewritten instead.
pub fn check_snapshot(name: &str, actual: &Image, min_psnr_db: f64, max_channel: u8) {
    let golden = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/snapshots")
        .join(format!("{name}.png"));
    if std::env::var("WHITTED_UPDATE_SNAPSHOTS").as_deref() == Ok("1") {
        whitted::output::write_png(&golden, actual).expect("write golden");
        eprintln!("updated {}", golden.display());
        return;
    }
    assert!(
        golden.exists(),
        "no golden {}: run with WHITTED_UPDATE_SNAPSHOTS=1 to create it",
        golden.display()
    );
    let expected = read_png(&golden);
    let e = whitted::metrics::compare(actual, &expected).unwrap_or_else(|e| panic!("{name}: {e}"));
    let max_steps = (e.max_err * 255.0).round() as u8;
    if e.psnr_db >= min_psnr_db && max_steps <= max_channel {
        return;
    }
    let dir = artifact_dir();
    let actual_path = dir.join(format!("{name}.actual.png"));
    let diff_path = dir.join(format!("{name}.diff.png"));
    whitted::output::write_png(&actual_path, actual).expect("write actual");
    let diff = Image {
        width: actual.width,
        height: actual.height,
        pixels: actual
            .pixels
            .iter()
            .zip(&expected.pixels)
            .map(|(a, b)| a.abs_diff(*b).saturating_mul(16))
            .collect(),
    };
    whitted::output::write_png(&diff_path, &diff).expect("write diff");
    panic!(
        "snapshot {name} differs: PSNR {:.2} dB (min {min_psnr_db}), max channel difference \
         {max_steps} (max {max_channel}), {:.3}% of pixels differ; actual: {}, diff (x16): {}",
        e.psnr_db,
        100.0 * e.frac_differing,
        actual_path.display(),
        diff_path.display()
    );
}

/// Every example scene under `assets/scenes`, with its path, in name order.
pub fn example_scenes() -> Vec<(String, whitted::scene::Scene)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut scenes: Vec<(String, whitted::scene::Scene)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| {
            (
                p.display().to_string(),
                whitted::scene::load_file(&p).unwrap(),
            )
        })
        .collect();
    scenes.sort_by(|a, b| a.0.cmp(&b.0));
    scenes
}
