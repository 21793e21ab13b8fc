//! The real binary: argument handling, output files, exit statuses and the summary line.

mod common;

use common::{names, whitted, whitted_40x30};

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("cli-{name}"))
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
fn missing_n_is_2x2_without_a_word_and_valid_n_does_not_warn() {
    let dir = scratch("missing-n");
    let (out, json) = (dir.join("a.png"), dir.join("a.json"));
    let o = whitted(&[
        "--size",
        "20x20",
        "--output",
        out.to_str().unwrap(),
        "--stats-json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let stderr = text(&o.stderr);
    assert!(!stderr.contains("warning"), "{stderr}");
    assert!(
        stderr.lines().all(|l| l.starts_with("rendering: ")),
        "{stderr}"
    );
    assert_eq!(stats(&json)["supersampling"], 2);
    assert!(
        text(&o.stdout).starts_with("rendered 20x20 at 2x2 = 4 samples/px"),
        "{}",
        text(&o.stdout)
    );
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
    let a_directory = dir.join("taken.png");
    std::fs::create_dir(&a_directory).unwrap();
    for target in [missing_dir.as_path(), a_directory.as_path()] {
        let o = whitted(&["1", "--size", "16x16", "--output", target.to_str().unwrap()]);
        let stderr = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        let error_lines: Vec<_> = stderr.lines().filter(|l| l.contains("error")).collect();
        assert_eq!(error_lines.len(), 1, "{stderr}");
        assert!(error_lines[0].contains("cannot write"), "{stderr}");
        assert!(text(&o.stdout).is_empty(), "no summary for a failed run");
    }
    // Nothing half-written: the scratch directory holds only the directory, still empty.
    assert_eq!(names(&dir), ["taken.png"]);
    assert_eq!(std::fs::read_dir(&a_directory).unwrap().count(), 0);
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
    refused(
        &["--sample-map", map.to_str().unwrap()],
        2,
        "--sample-map needs --output (the window shows no sample map)",
    );
}

/// Runs `whitted ARGS` and checks that it fails with status `code`, prints nothing on stdout
/// and exactly `whitted: error: LINE` on stderr.
fn refused(args: &[&str], code: i32, line: &str) {
    refused_in(None, args, code, line);
}

/// [`refused`], run in `dir` if given.
fn refused_in(dir: Option<&Path>, args: &[&str], code: i32, line: &str) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_whitted"));
    command.args(args);
    if let Some(dir) = dir {
        command.current_dir(dir);
    }
    let o = command.output().expect("run whitted");
    assert_eq!(
        text(&o.stderr),
        format!("whitted: error: {line}\n"),
        "{args:?}"
    );
    assert_eq!(o.status.code(), Some(code), "{args:?}");
    assert_eq!(text(&o.stdout), "", "{args:?}");
}

#[test]
fn two_outputs_naming_one_file_are_refused_before_anything_is_written() {
    let dir = scratch("same-file");
    let cwd = Some(dir.as_path());
    refused_in(
        cwd,
        &["-o", "same.png", "--sample-map", "same.png"],
        2,
        "--output and --sample-map both name 'same.png'; give each its own file",
    );
    refused_in(
        cwd,
        &["-o", "x.png", "--stats-json", "x.png"],
        2,
        "--output and --stats-json both name 'x.png'; give each its own file",
    );
    // Spelt differently, still one file.
    std::fs::create_dir(dir.join("sub")).unwrap();
    refused_in(
        cwd,
        &["-o", "sub/../x.png", "--stats-json", "./x.png"],
        2,
        "--output and --stats-json both name 'sub/../x.png'; give each its own file",
    );
    let absolute = dir.join("m.png");
    refused_in(
        cwd,
        &[
            "-o",
            "a.png",
            "--sample-map",
            absolute.to_str().unwrap(),
            "--stats-json",
            "m.png",
        ],
        2,
        &format!(
            "--sample-map and --stats-json both name '{}'; give each its own file",
            absolute.display()
        ),
    );
    // The statistics must not overwrite the scene they describe.
    std::fs::write(dir.join("s.ron"), "(objects: [])").unwrap();
    refused_in(
        cwd,
        &["--scene", "s.ron", "--stats-json", "s.ron", "-o", "a.png"],
        2,
        "--scene and --stats-json both name 's.ron'; give each its own file",
    );
    assert_eq!(names(&dir), ["s.ron", "sub"]);
}

#[test]
fn options_the_mode_ignores_are_refused() {
    let dir = scratch("ignored");
    let cwd = Some(dir.as_path());
    refused_in(
        cwd,
        &["--fps-test", "3", "-o", "x.png"],
        2,
        "--fps-test cannot be used with --output (the benchmark renders previews at 1 sample per pixel and writes no file)",
    );
    refused_in(
        cwd,
        &["4", "--fps-test", "3", "--adaptive", "--stats-json", "s.json"],
        2,
        "--fps-test cannot be used with N, --adaptive, --stats-json (the benchmark renders previews at 1 sample per pixel and writes no file)",
    );
    refused_in(
        cwd,
        &["--print-default-scene", "-o", "foo.png"],
        2,
        "--print-default-scene cannot be used with --output (it prints the scene and renders nothing)",
    );
    refused_in(
        cwd,
        &["--print-default-scene", "--size", "10x10", "--threads", "2"],
        2,
        "--print-default-scene cannot be used with --size, --threads (it prints the scene and renders nothing)",
    );
    assert!(names(&dir).is_empty(), "{:?}", names(&dir));
    // What the modes do use still goes with them.
    let o = whitted(&["--print-default-scene"]);
    assert!(o.status.success());
    assert!(text(&o.stdout).contains("objects"));
}

#[test]
fn the_image_format_follows_the_extension_or_the_run_is_refused() {
    let dir = scratch("formats");
    let cwd = Some(dir.as_path());
    refused_in(
        cwd,
        &["-o", "x.jpg"],
        2,
        "--output 'x.jpg': '.jpg' is not an image format whitted writes; use .png, .ppm",
    );
    refused_in(
        cwd,
        &["-o", "x"],
        2,
        "--output 'x': no image extension; use .png, .ppm",
    );
    refused_in(
        cwd,
        &["-o", "x.png", "--sample-map", "map.gif"],
        2,
        "--sample-map 'map.gif': '.gif' is not an image format whitted writes; use .png, .ppm",
    );
    assert!(names(&dir).is_empty(), "{:?}", names(&dir));
    let (png, ppm, map) = (dir.join("x.png"), dir.join("x.PPM"), dir.join("map.ppm"));
    for (out, extra) in [(&png, None), (&ppm, Some(&map))] {
        let mut args = vec![
            "2",
            "--size",
            "24x16",
            "--adaptive",
            "-o",
            out.to_str().unwrap(),
        ];
        if let Some(map) = extra {
            args.extend(["--sample-map", map.to_str().unwrap()]);
        }
        let o = whitted(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    let bytes = std::fs::read(&ppm).unwrap();
    assert!(bytes.starts_with(b"P6\n24 16 255\n"), "a binary PPM");
    assert_eq!(bytes.len(), 13 + 24 * 16 * 3);
    assert_eq!(
        common::read_png(&png).pixels,
        bytes[13..],
        "PPM and PNG hold the same pixels"
    );
    assert!(std::fs::read(&map).unwrap().starts_with(b"P6\n24 16 255\n"));
}

#[test]
fn an_os_error_is_said_once() {
    let dir = scratch("os-errors");
    refused(
        &["1", "--size", "8x8", "-o", "/nonexistent/dir/x.png"],
        1,
        "cannot write '/nonexistent/dir/x.png': No such file or directory (os error 2)",
    );
    refused(
        &[
            "1",
            "--size",
            "8x8",
            "-o",
            "x.png",
            "--stats-json",
            "/nonexistent/dir/s.json",
        ],
        1,
        "cannot write '/nonexistent/dir/s.json': No such file or directory (os error 2)",
    );
    let as_file = dir.join("a-dir.png");
    std::fs::create_dir(&as_file).unwrap();
    refused(
        &["1", "--size", "8x8", "-o", as_file.to_str().unwrap()],
        1,
        &format!("cannot write '{}': is a directory", as_file.display()),
    );
    refused(
        &["--scene", "/nonexistent/scene.ron", "-o", "x.png"],
        2,
        "cannot read scene '/nonexistent/scene.ron': No such file or directory (os error 2)",
    );
    let binary = dir.join("binary.ron");
    std::fs::write(&binary, [0x89, b'P', b'N', b'G', 0xff, 0xfe, 0, 1]).unwrap();
    refused(
        &["--scene", binary.to_str().unwrap(), "-o", "x.png"],
        2,
        &format!(
            "cannot read scene '{}': stream did not contain valid UTF-8",
            binary.display()
        ),
    );
    refused(
        &["--scene", dir.to_str().unwrap(), "-o", "x.png"],
        2,
        &format!(
            "cannot read scene '{}': Is a directory (os error 21)",
            dir.display()
        ),
    );
}

/// clap's own message for a bad value: the line naming it, then the pointer to --help.
fn clap_refuses(args: &[&str], first_line: &str) {
    let o = whitted(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}");
    assert_eq!(
        text(&o.stderr),
        format!("error: {first_line}\n\nFor more information, try '--help'.\n"),
        "{args:?}"
    );
}

#[test]
fn negative_values_get_the_range_check_not_a_tip() {
    clap_refuses(
        &["--size", "-5x5"],
        "invalid value '-5x5' for '--size <WxH>': '-5x5': each side must be a whole number from 1 to 16384",
    );
    clap_refuses(
        &["--size", "5x-5"],
        "invalid value '5x-5' for '--size <WxH>': '5x-5': each side must be a whole number from 1 to 16384",
    );
    clap_refuses(
        &["--adaptive", "-1", "-o", "x.png"],
        "invalid value '-1' for '--adaptive [<TAU>]': '-1' is not a contrast threshold between 0 (exclusive) and 1",
    );
    clap_refuses(
        &["--threads", "-1"],
        "invalid value '-1' for '--threads <K>': -1 is not in 1..=1024",
    );
    clap_refuses(
        &["--fps-test", "-3"],
        "invalid value '-3' for '--fps-test <FRAMES>': -3 is not in 1..=100000",
    );
}

#[test]
fn a_scene_on_standard_input_renders_like_the_file() {
    use std::io::Write;
    use std::process::Stdio;
    let dir = scratch("stdin");
    let minimal = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/minimal.ron");
    let from_file = dir.join("file.png");
    let o = whitted(&[
        "1",
        "--size",
        "32x24",
        "--scene",
        minimal.to_str().unwrap(),
        "-o",
        from_file.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let run_stdin = |scene: &[u8], out: &Path| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_whitted"))
            .args([
                "1",
                "--size",
                "32x24",
                "--scene",
                "-",
                "-o",
                out.to_str().unwrap(),
            ])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        child.stdin.take().unwrap().write_all(scene).unwrap();
        child.wait_with_output().unwrap()
    };
    let from_stdin = dir.join("stdin.png");
    let o = run_stdin(&std::fs::read(&minimal).unwrap(), &from_stdin);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        std::fs::read(&from_file).unwrap(),
        std::fs::read(&from_stdin).unwrap()
    );
    let o = run_stdin(
        b"(objects: [(shape: Sphere(center: (0, 0, -9), radius: 1))])",
        &dir.join("bad.png"),
    );
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        text(&o.stderr),
        "whitted: error: <stdin>:1:57: objects[0]: Unexpected missing field named `material`\n"
    );
    assert!(!dir.join("bad.png").exists());
}

#[test]
fn order_columns_writes_the_same_file_as_rows() {
    let dir = scratch("order");
    let mut files = Vec::new();
    for (order, adaptive) in [
        ("rows", false),
        ("columns", false),
        ("rows", true),
        ("columns", true),
    ] {
        let out = dir.join(format!("{order}-{adaptive}.png"));
        let mut args = vec![
            "4",
            "--size",
            "50x30",
            "--order",
            order,
            "-o",
            out.to_str().unwrap(),
        ];
        if adaptive {
            args.push("--adaptive");
        }
        let o = whitted(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let total = if order == "rows" {
            "30/30 rows"
        } else {
            "50/50 columns"
        };
        assert!(
            text(&o.stderr).ends_with(&format!("rendering: 100% ({total})\n")),
            "{}",
            text(&o.stderr)
        );
        files.push(std::fs::read(&out).unwrap());
    }
    assert!(files[0] == files[1], "uniform: columns differ from rows");
    assert!(files[2] == files[3], "adaptive: columns differ from rows");
    let o = whitted(&["--order", "diagonal"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).starts_with("error: invalid value 'diagonal' for '--order <ORDER>'"),
        "{}",
        text(&o.stderr)
    );
    refused(
        &["--fps-test", "2", "--order", "columns"],
        2,
        "--fps-test cannot be used with --order (the benchmark renders previews at 1 sample per pixel and writes no file)",
    );
}

#[test]
fn pattern_grid_is_the_default_bit_for_bit_and_a_bad_pattern_is_refused() {
    let dir = scratch("pattern");
    let mut files = Vec::new();
    for (name, extra) in [
        ("none", &[][..]),
        ("grid", &["--pattern", "grid"][..]),
        ("adaptive-none", &["--adaptive"][..]),
        ("adaptive-grid", &["--adaptive", "--pattern", "grid"][..]),
        ("sobol", &["--pattern", "sobol"][..]),
    ] {
        let (out, json) = (
            dir.join(format!("{name}.png")),
            dir.join(format!("{name}.json")),
        );
        let mut args = vec!["3"];
        args.extend(extra);
        let o = whitted_40x30(&args, &out, &json);
        assert!(o.status.success(), "{name}: {}", text(&o.stderr));
        let pattern = if name == "sobol" { "sobol" } else { "grid" };
        assert_eq!(stats(&json)["pattern"], pattern, "{name}");
        let sampling = match name {
            "sobol" => "3x3 sobol = 9 samples/px",
            "none" | "grid" => "3x3 = 9 samples/px",
            _ => "adaptive 0.02, finest 3x3 = ",
        };
        assert!(
            text(&o.stdout).starts_with(&format!("rendered 40x30 at {sampling}")),
            "{name}: {}",
            text(&o.stdout)
        );
        files.push(std::fs::read(&out).unwrap());
    }
    assert!(files[0] == files[1], "--pattern grid differs from no flag");
    assert!(
        files[2] == files[3],
        "adaptive: --pattern grid differs from no flag"
    );
    assert!(files[0] != files[4], "--pattern sobol is the grid");
    let o = whitted(&["--pattern", "halton"]);
    assert_eq!(o.status.code(), Some(2));
    let stderr = text(&o.stderr);
    assert!(
        stderr.starts_with("error: invalid value 'halton' for '--pattern <PATTERN>'")
            && stderr.contains("[possible values: grid, rotated, jittered, sobol]")
            && stderr.ends_with("For more information, try '--help'.\n"),
        "{stderr}"
    );
    refused(
        &["--fps-test", "2", "--pattern", "sobol"],
        2,
        "--fps-test cannot be used with --pattern (the benchmark renders previews at 1 sample per pixel and writes no file)",
    );
}

#[test]
fn a_flag_that_needs_another_or_only_goes_with_the_window_is_refused_in_one_line() {
    refused(
        &["--preview-scale", "2"],
        2,
        "--preview-scale needs --fps-test (the window picks its preview scale by itself)",
    );
    refused(
        &["--no-watch", "-o", "x.png"],
        2,
        "--no-watch cannot be used with --output (only the window watches the scene file)",
    );
    // The first rule broken is the one said, naming every flag it refuses.
    refused(
        &["--print-default-scene", "--preview-scale", "2", "--no-watch"],
        2,
        "--print-default-scene cannot be used with --preview-scale, --no-watch (it prints the scene and renders nothing)",
    );
}

/// The numbers in `text` (ranges, defaults, sizes): words that start with a digit, `×` read
/// as `x`.
fn numbers(text: &str) -> Vec<String> {
    text.replace('×', "x")
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '/'))
        .map(|w| w.trim_end_matches('.'))
        .filter(|w| w.starts_with(|c: char| c.is_ascii_digit()))
        .map(String::from)
        .collect()
}

/// The rows of the README table under `heading`, as their cells.
fn readme_table(readme: &str, heading: &str) -> Vec<Vec<String>> {
    let section = readme
        .split("\n## ")
        .chain(readme.split("\n### "))
        .find(|s| s.starts_with(heading))
        .unwrap_or_else(|| panic!("no README section {heading}"));
    section
        .lines()
        .filter(|l| l.starts_with('|') && !l.starts_with("|---") && !l.starts_with("| argument"))
        .filter(|l| !l.starts_with("| input"))
        .map(|l| {
            l.trim_matches('|')
                .split(" | ")
                .map(|c| c.trim().replace('`', ""))
                .collect()
        })
        .collect()
}

/// `--help` and the README say the same: every flag has a README row that gives the ranges,
/// defaults and values the help gives; the window's controls are the README's in the same order
/// (and `--help` lists them); the exit statuses are the README's word for word.
#[test]
fn the_readme_and_help_agree() {
    use clap::CommandFactory;
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let flags = readme_table(&readme, "Command line");
    let command = whitted::cli::Args::command();
    let mut checked = 0;
    for arg in command.get_arguments() {
        let name = match arg.get_long() {
            Some(long) => format!("--{long}"),
            None => arg.get_id().as_str().to_uppercase(),
        };
        let row = flags
            .iter()
            .find(|cells| cells[0].split([',', ' ']).any(|w| w == name))
            .unwrap_or_else(|| panic!("the README's command line table has no row for {name}"));
        let row_text = row.join(" ").replace('×', "x");
        let row_numbers = numbers(&row_text);
        let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
        for n in numbers(&help) {
            assert!(
                row_numbers.contains(&n),
                "{name}: the help says {n} ({help:?}), the README's row does not: {row_text}"
            );
        }
        let switch = matches!(arg.get_action(), clap::ArgAction::SetTrue);
        for value in arg.get_possible_values().iter().filter(|_| !switch) {
            assert!(
                row_text.contains(value.get_name()),
                "{name}: the README's row does not name the value {}",
                value.get_name()
            );
        }
        checked += 1;
    }
    assert!(checked >= 15, "{checked} arguments");

    let window = readme_table(&readme, "The window");
    let inputs: Vec<&str> = window.iter().map(|cells| cells[0].as_str()).collect();
    let controls: Vec<&str> = whitted::window::CONTROLS.iter().map(|c| c.0).collect();
    assert_eq!(
        inputs, controls,
        "the README's window table and the controls"
    );

    let help = text(&whitted(&["--help"]).stdout);
    for (input, does) in whitted::window::CONTROLS {
        assert!(
            help.lines().any(|l| l.contains(input) && l.contains(does)),
            "--help lacks {input}"
        );
    }
    let words = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let exit = words(whitted::cli::EXIT_STATUS);
    assert!(words(&help).contains(&exit), "--help lacks: {exit}");
    assert!(words(&readme).contains(&exit), "the README lacks: {exit}");
}

/// `examples/torus-knot.rs` built as `cargo build --example` would, but with rustc alone: it
/// needs nothing of the library, and `cargo test --test cli` builds no examples.
fn torus_knot_example(dir: &Path) -> PathBuf {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/torus-knot.rs");
    let binary = dir.join("torus-knot");
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let o = Command::new(rustc)
        .args(["--edition", "2021", "-o"])
        .arg(&binary)
        .arg(&source)
        .output()
        .expect("run rustc");
    assert!(o.status.success(), "{}", text(&o.stderr));
    binary
}

/// Issue 30, items 6 and 11: the OBJ writer says on stderr what it writes, and refuses a terminal,
/// where a newcomer running it without a redirect would get a screen of OBJ text.
#[test]
fn the_torus_knot_example_announces_itself_and_refuses_a_terminal() {
    let dir = scratch("torus-knot");
    let knot = torus_knot_example(&dir);
    let o = Command::new(&knot).args(["3", "3"]).output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        text(&o.stderr),
        "torus-knot: writing a (2, 3) torus knot, 3 rings of 3 sides (18 triangles), as OBJ on standard output\n"
    );
    let obj = text(&o.stdout);
    assert!(
        obj.starts_with("# A (2, 3) torus knot, 3 rings of 3: 18 triangles"),
        "{obj}"
    );
    assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), 18);
    // The default is the shipped mesh, byte for byte.
    let o = Command::new(&knot).output().unwrap();
    let shipped =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/torus-knot.obj"));
    assert!(
        o.stdout == shipped.unwrap(),
        "the default differs from assets/meshes/torus-knot.obj"
    );

    // On a terminal (script(1) gives it one): nothing written but the hint, status 2.
    let script = Command::new("script")
        .args(["-qec", &format!("{} 3 3", knot.display()), "/dev/null"])
        .output();
    let Ok(o) = script else {
        eprintln!("skipped the terminal case: no script(1) to run it on a terminal");
        return;
    };
    let shown = text(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{shown}");
    assert!(shown.contains("standard output, which is a terminal here: redirect it, `cargo run --example torus-knot -- 3 3 > knot.obj`"), "{shown}");
    assert!(!shown.lines().any(|l| l.starts_with("v ")), "{shown}");
}
