//! The real binary: argument handling, output files, exit statuses and the summary line.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn whitted(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_whitted"))
        .args(args)
        .output()
        .expect("run whitted")
}

/// `whitted ARGS --size 40x30 --output OUT --stats-json JSON`.
fn whitted_40x30(args: &[&str], out: &Path, json: &Path) -> Output {
    let mut all = args.to_vec();
    all.extend(["--size", "40x30", "--output", out.to_str().unwrap()]);
    all.extend(["--stats-json", json.to_str().unwrap()]);
    whitted(&all)
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = common::artifact_dir().join(format!("cli-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn stats(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn invalid_n_warns_naming_it_and_renders_with_2() {
    let dir = scratch("invalid-n");
    for bad in ["abc", "0", "17", "-3"] {
        let (out, json) = (dir.join("out.png"), dir.join("stats.json"));
        let o = whitted_40x30(&[bad], &out, &json);
        let stderr = text(&o.stderr);
        assert!(o.status.success(), "{bad}: {stderr}");
        assert!(
            stderr.contains("warning") && stderr.contains(bad),
            "{bad}: {stderr}"
        );
        let s = stats(&json);
        assert_eq!(s["supersampling"], 2, "{bad}");
        assert_eq!(s["samples_per_pixel"].as_f64(), Some(4.0), "{bad}");
        assert_eq!(
            (s["width"].as_u64(), s["height"].as_u64()),
            (Some(40), Some(30))
        );
        assert_eq!(s["primary"], 40 * 30 * 4);
        let img = common::read_png(&out);
        assert_eq!((img.width, img.height), (40, 30));
    }
}

#[test]
fn missing_n_warns_and_valid_n_does_not() {
    let dir = scratch("missing-n");
    let out = dir.join("a.png");
    let o = whitted(&["--size", "20x20", "--output", out.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(text(&o.stderr).contains("using 2x2"), "{}", text(&o.stderr));
    let o = whitted(&["3", "--size", "20x20", "--output", out.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(!text(&o.stderr).contains("warning"), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(
        stdout.starts_with("rendered 20x20 at 3x3 = 9 samples/px"),
        "{stdout}"
    );
    assert!(stdout.contains("M rays/s"), "{stdout}");
}

#[test]
fn unwritable_output_fails_cleanly_and_writes_nothing() {
    let dir = scratch("unwritable");
    let missing_dir = dir.join("no-such-dir").join("out.png");
    for target in [missing_dir.as_path(), dir.as_path()] {
        let o = whitted(&["1", "--size", "16x16", "--output", target.to_str().unwrap()]);
        let stderr = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        let error_lines: Vec<_> = stderr.lines().filter(|l| l.contains("error")).collect();
        assert_eq!(error_lines.len(), 1, "{stderr}");
        assert!(error_lines[0].contains("cannot write"), "{stderr}");
        assert!(text(&o.stdout).is_empty(), "no summary for a failed run");
    }
    // Nothing half-written: the scratch directory is still empty.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn bad_size_and_threads_are_usage_errors() {
    for args in [
        ["--size", "100"],
        ["--size", "0x5"],
        ["--threads", "0"],
        ["--threads", "x"],
    ] {
        let o = whitted(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!text(&o.stderr).contains("panicked"));
    }
}

#[test]
fn one_and_two_threads_write_identical_files() {
    let dir = scratch("threads");
    let mut files = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("t{threads}.png"));
        let json = dir.join(format!("t{threads}.json"));
        let o = whitted(&[
            "2",
            "--size",
            "120x90",
            "--threads",
            threads,
            "--output",
            out.to_str().unwrap(),
            "--stats-json",
            json.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert_eq!(stats(&json)["threads"], threads.parse::<u64>().unwrap());
        files.push(std::fs::read(&out).unwrap());
    }
    assert!(
        files[0] == files[1],
        "PNG bytes differ between 1 and 2 threads"
    );
}

#[test]
fn no_display_is_one_clear_line_and_exit_status_2() {
    let o = Command::new(env!("CARGO_BIN_EXE_whitted"))
        .args(["1", "--size", "20x20"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = text(&o.stderr);
    let errors: Vec<_> = stderr.lines().filter(|l| l.contains("error")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(
        errors[0].contains("no display") && errors[0].contains("--output"),
        "{stderr}"
    );
    assert!(
        !stderr.contains(".cargo") && !stderr.contains("panicked"),
        "{stderr}"
    );

    // A display that is set but unreachable gets our words too, not winit's source paths.
    let o = Command::new(env!("CARGO_BIN_EXE_whitted"))
        .args(["1", "--size", "20x20"])
        .env("DISPLAY", ":4321")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = text(&o.stderr);
    assert!(
        stderr.contains("cannot connect to DISPLAY=:4321"),
        "{stderr}"
    );
    assert!(
        !stderr.contains(".cargo") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn adaptive_flag_renders_and_reports_its_sampling() {
    let dir = scratch("adaptive");
    let (out, json) = (dir.join("a.png"), dir.join("a.json"));
    let o = whitted_40x30(&["4", "--adaptive", "0.05"], &out, &json);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(
        stdout.starts_with("rendered 40x30 at adaptive 0.05, finest 4x4 = "),
        "{stdout}"
    );
    let s = stats(&json);
    assert_eq!(s["adaptive_threshold"].as_f64(), Some(0.05));
    let spp = s["samples_per_pixel"].as_f64().unwrap();
    assert!(spp > 1.0 && spp < 25.0, "{spp}");
    // Without a value, the default threshold.
    let o = whitted(&[
        "2",
        "--size",
        "20x20",
        "--output",
        out.to_str().unwrap(),
        "--adaptive",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("at adaptive 0.02, finest 2x2"),
        "{}",
        text(&o.stdout)
    );
    for bad in ["0", "1.5", "x"] {
        let o = whitted(&["--adaptive", bad, "--output", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "--adaptive {bad}");
    }
}

#[test]
fn sample_map_is_written_beside_the_image_and_needs_output() {
    let dir = scratch("sample-map");
    let (out, map) = (dir.join("a.png"), dir.join("map.png"));
    let o = whitted(&[
        "4",
        "--adaptive",
        "--size",
        "40x30",
        "--output",
        out.to_str().unwrap(),
        "--sample-map",
        map.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("sample map: "),
        "{}",
        text(&o.stderr)
    );
    let grey = image::open(&map).unwrap().to_rgb8();
    assert_eq!(grey.dimensions(), (40, 30));
    assert!(grey.pixels().all(|p| p[0] == p[1] && p[1] == p[2]), "grey");
    assert!(
        grey.pixels().any(|p| p[0] == 255),
        "white where the most samples went"
    );
    // A window shows no map: the flag needs --output.
    let o = whitted(&["--sample-map", map.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--output"), "{}", text(&o.stderr));
}
