//! The render farm through GNU parallel (`scripts/farm-parallel.sh`, docs/render-farm.md): an
//! image rendered as 3×3 tiles and assembled, and frames of a camera path rendered as separate
//! jobs, are byte for byte the files one process writes; a tile job killed mid-render leaves no
//! file under its name, and the rerun completes the image; a rerun with every tile present
//! skips them all; bad arguments are refused in one line.
//!
//! Needs GNU `parallel` (`.ci/run` installs it). Without it `build.rs` marks these tests
//! ignored, and `cargo test` lists them so with the reason, except under `CI=true`, where a
//! missing `parallel` is a failure. `WHITTED_NO_PARALLEL=1 cargo test --test farm` shows the
//! skip on a machine that has it.

mod common;

use std::io::{BufRead, BufReader};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/farm-parallel.sh");
const ORBIT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/scenes/default-orbit.ron"
);

/// The image the tile tests render: small, so that nine jobs and a whole render stay quick.
const SIZE: &str = "64x48";

/// Fails, saying what to install, unless GNU parallel runs. A test only gets here if `build.rs`
/// found `parallel`, or under `CI=true`.
fn need_parallel() {
    let hidden = std::env::var("WHITTED_NO_PARALLEL").is_ok_and(|v| v == "1");
    let version = Command::new("parallel").arg("--version").output();
    let gnu = version.is_ok_and(|o| String::from_utf8_lossy(&o.stdout).starts_with("GNU parallel"));
    assert!(
        gnu && !hidden,
        "the farm tests need GNU parallel: apt-get install parallel (without it, and without \
         CI=true, build.rs marks these tests ignored; `touch build.rs` after installing)"
    );
}

fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("farm-{name}"))
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Runs `scripts/farm-parallel.sh ARGS` in `dir` on the binary under test.
fn farm(dir: &Path, args: &[&str]) -> Output {
    Command::new("bash")
        .arg(SCRIPT)
        .args(args)
        .current_dir(dir)
        .env("WHITTED", env!("CARGO_BIN_EXE_whitted"))
        .stdin(Stdio::null())
        .output()
        .expect("run farm-parallel.sh")
}

/// Runs the binary under test in `dir`.
fn whitted(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_whitted"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run whitted")
}

fn assert_ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        text(&o.stdout),
        text(&o.stderr)
    );
}

/// Asserts that two files hold the same bytes; when they do not, says whether the pixels differ
/// too or only what else the PNG records.
fn assert_same_file(a: &Path, b: &Path) {
    let (bytes_a, bytes_b) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    if bytes_a == bytes_b {
        return;
    }
    let (img_a, img_b) = (common::read_png(a), common::read_png(b));
    panic!(
        "{} and {} differ ({} and {} bytes); {}",
        a.display(),
        b.display(),
        bytes_a.len(),
        bytes_b.len(),
        if img_a == img_b {
            "the pixels are the same: what the PNGs record differs".to_string()
        } else {
            format!(
                "the pixels differ: {:?}",
                whitted::metrics::compare(&img_a, &img_b)
            )
        }
    );
}

/// The tiles the script writes for a `cols`×`rows` grid into `tiles`, row by row.
fn tile_files(tiles: &Path, cols: u32, rows: u32) -> Vec<PathBuf> {
    (0..rows)
        .flat_map(|r| (0..cols).map(move |c| tiles.join(format!("tile-{r}-{c}.png"))))
        .collect()
}

/// Renders `args` at [`SIZE`] once in one process and once as 3×3 tiles with 4 jobs, and
/// returns the scratch directory with `single.png`, `whole.png` and `whole.tiles/`.
fn single_and_tiled(name: &str, args: &[&str]) -> PathBuf {
    let dir = scratch(name);
    let mut single = args.to_vec();
    single.extend(["--size", SIZE, "-o", "single.png"]);
    assert_ok(&whitted(&dir, &single), "the single render");
    assert_ok(&tiled(&dir, args), "the tiled render");
    dir
}

/// Runs the script on `args` at [`SIZE`] as 3×3 tiles with 4 jobs, into `dir/whole.png`.
fn tiled(dir: &Path, args: &[&str]) -> Output {
    let mut tiled = vec!["--jobs", "4", "tiles", "--grid", "3x3", "--"];
    tiled.extend(args);
    tiled.extend(["--size", SIZE, "-o", "whole.png"]);
    farm(dir, &tiled)
}

#[test]
#[cfg_attr(no_parallel, ignore = "needs GNU parallel (see build.rs)")]
fn tiles_through_parallel_assemble_to_the_single_render_byte_for_byte() {
    need_parallel();
    for (name, args) in [
        ("tiles-grid", &["2"][..]),
        (
            "tiles-adaptive-sobol",
            &["2", "--adaptive", "--pattern", "sobol"][..],
        ),
    ] {
        let dir = single_and_tiled(name, args);
        assert_same_file(&dir.join("whole.png"), &dir.join("single.png"));
        // Each tile holds only its window: ceil(64·c/3) to ceil(64·(c+1)/3) across, and so
        // on down, so the middle one is 43 − 22 = 21 wide and 32 − 16 = 16 high.
        let middle = common::read_png(&dir.join("whole.tiles/tile-1-1.png"));
        assert_eq!((middle.width, middle.height), (21, 16), "{name}");
    }
}

#[test]
#[cfg_attr(no_parallel, ignore = "needs GNU parallel (see build.rs)")]
fn frames_through_parallel_are_the_frames_rendered_one_by_one() {
    need_parallel();
    let dir = scratch("frames");
    let base = ["1", "--scene", ORBIT, "--size", "32x24"];
    let o = farm(
        &dir,
        &[
            &["--jobs", "4", "frames", "0..7", "--"][..],
            &base,
            &["-o", "out-%04d.png"],
        ]
        .concat(),
    );
    assert_ok(&o, "the frames through parallel");
    let mut frames = Vec::new();
    for k in 0..8 {
        let one = format!("one-{k}.png");
        let k = k.to_string();
        let args = [&base[..], &["--frame", &k, "-o", &one]].concat();
        assert_ok(&whitted(&dir, &args), "a frame on its own");
        let farmed = dir.join(format!("out-{k:0>4}.png"));
        assert_same_file(&farmed, &dir.join(&one));
        frames.push(common::read_png(&farmed));
    }
    assert!(
        frames.windows(2).all(|w| w[0] != w[1]),
        "the camera moves from frame to frame (else the frames would not test --frame)"
    );
}

/// The arguments of the script's job for the middle tile of a 3×3 grid, with `args` for the
/// render, as `farm-parallel.sh` gives them.
fn middle_tile_job(args: &[&str], tile: &Path) -> Vec<String> {
    let mut job: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    job.extend(["--threads", "1", "--skip-existing", "--crop-window"].map(String::from));
    job.push("1/3,2/3,1/3,2/3".into());
    job.push("-o".into());
    job.push(tile.to_str().unwrap().into());
    job
}

#[test]
#[cfg_attr(no_parallel, ignore = "needs GNU parallel (see build.rs)")]
fn a_tile_job_killed_mid_render_leaves_no_tile_and_the_rerun_completes_the_image() {
    need_parallel();
    let args = ["2", "--adaptive"];
    let dir = single_and_tiled("killed", &args);
    let tiles = dir.join("whole.tiles");
    let middle = tiles.join("tile-1-1.png");
    std::fs::remove_file(&middle).unwrap();
    std::fs::remove_file(dir.join("whole.png")).unwrap();

    // The middle tile's job again, of a render long enough to be caught in the middle: it is
    // killed once it says it is a quarter done.
    let long = middle_tile_job(&["8", "--size", "1200x900"], &middle);
    let mut child = Command::new(env!("CARGO_BIN_EXE_whitted"))
        .args(&long)
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut said = Vec::new();
    for line in BufReader::new(child.stderr.take().unwrap()).lines() {
        let line = line.unwrap();
        let started = line.starts_with("rendering:");
        said.push(line);
        if started {
            break;
        }
    }
    child.kill().unwrap(); // SIGKILL: nothing of whitted's own runs after it
    let status = child.wait().unwrap();
    assert_eq!(
        status.signal(),
        Some(libc::SIGKILL),
        "the job was killed in the middle of its render, not finished: {status:?}, {said:?}"
    );
    assert!(!middle.exists(), "a killed job left {}", middle.display());

    let mut assemble = vec!["assemble".to_string(), "-o".into(), "whole.png".into()];
    assemble.extend(
        tile_files(&tiles, 3, 3)
            .iter()
            .map(|p| p.display().to_string()),
    );
    let assemble: Vec<&str> = assemble.iter().map(String::as_str).collect();
    let refused = whitted(&dir, &assemble);
    assert_eq!(refused.status.code(), Some(2), "{}", text(&refused.stderr));
    let stderr = text(&refused.stderr);
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    assert!(
        stderr.contains("tile-1-1.png"),
        "names the missing tile: {stderr}"
    );
    assert!(!dir.join("whole.png").exists());

    let rerun = tiled(&dir, &args);
    assert_ok(&rerun, "the rerun");
    let stdout = text(&rerun.stdout);
    assert!(
        stdout.contains("9 jobs, 8 skipped (already rendered), 1 run"),
        "only the killed tile is rendered again: {stdout}"
    );
    assert_same_file(&dir.join("whole.png"), &dir.join("single.png"));
}

#[test]
#[cfg_attr(no_parallel, ignore = "needs GNU parallel (see build.rs)")]
fn a_rerun_with_every_tile_present_skips_them_all_and_leaves_them_untouched() {
    need_parallel();
    let args = ["2", "--pattern", "sobol"];
    let dir = single_and_tiled("rerun", &args);
    let tiles = tile_files(&dir.join("whole.tiles"), 3, 3);
    // An output written again is a new file renamed over the old: a new inode and mtime.
    let written = |p: &PathBuf| {
        let m = std::fs::metadata(p).unwrap();
        (
            std::os::unix::fs::MetadataExt::ino(&m),
            m.modified().unwrap(),
        )
    };
    let before: Vec<_> = tiles.iter().map(written).collect();
    let rerun = tiled(&dir, &args);
    assert_ok(&rerun, "the rerun");
    let stdout = text(&rerun.stdout);
    assert!(
        stdout.contains("9 jobs, 9 skipped (already rendered), 0 run"),
        "every tile is skipped: {stdout}"
    );
    let after: Vec<_> = tiles.iter().map(written).collect();
    assert_eq!(before, after, "no tile was written again");
    assert_same_file(&dir.join("whole.png"), &dir.join("single.png"));

    // The same tiles for another render are not this one's: they are all rendered again.
    let other = tiled(&dir, &["3", "--pattern", "sobol"]);
    assert_ok(&other, "a render with another N");
    assert!(
        text(&other.stdout).contains("9 jobs, 0 skipped (already rendered), 9 run"),
        "{}",
        text(&other.stdout)
    );
}

/// Bad arguments are refused before any job starts (and before GNU parallel is looked for):
/// status 2, a first line that names the problem, then the usage.
#[test]
fn bad_arguments_get_one_line_and_status_2() {
    let dir = scratch("bad-arguments");
    for (args, says) in [
        (
            &["tiles", "--grid", "3", "--", "-o", "w.png"][..],
            "--grid must be CxR",
        ),
        (&["tiles", "--grid", "3x3", "--", "2"][..], "need -o FILE"),
        (
            &["frames", "0..7", "--", "-o", "out.png"][..],
            "needs one frame number",
        ),
        (
            &["frames", "7..0", "--", "-o", "o-%d.png"][..],
            "runs backwards",
        ),
        (
            &[
                "tiles", "--grid", "2x2", "--", "--region", "0,1,0,1", "-o", "w.png",
            ][..],
            "--region",
        ),
        (
            &[
                "tiles",
                "--grid",
                "2x2",
                "--",
                "--stats-json",
                "s.json",
                "-o",
                "w.png",
            ][..],
            "--stats-json",
        ),
        (
            &["sideways", "--", "-o", "w.png"][..],
            "unexpected argument 'sideways'",
        ),
    ] {
        let o = farm(&dir, args);
        let stderr = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        let first = stderr.lines().next().unwrap_or_default();
        assert!(
            first.starts_with("farm-parallel: ") && first.contains(says),
            "{args:?}: {first}"
        );
        assert!(
            stderr.contains("usage: farm-parallel.sh"),
            "{args:?}: {stderr}"
        );
    }
    assert!(common::names(&dir).is_empty(), "nothing was written");
}
