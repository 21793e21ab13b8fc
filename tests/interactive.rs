//! The interactive window and `--fps-test`: synthetic mouse and key input (through XTEST, under
//! a private Xvfb) moves the camera and changes the image, the image refines back to exactly the
//! headless render, N, P and H do what they say, the window keeps answering during a long
//! refinement and closes promptly; `--fps-test` prints its one line and renders the same
//! frames on every run.
//!
//! The window tests need `Xvfb` and `xdotool`; without them `build.rs` marks them ignored (see
//! `tests/x11/mod.rs`).

mod common;
mod x11;

use std::process::Command;
use std::time::{Duration, Instant};
use whitted::render::{render_image, Image, RenderSettings, Renderer};
use whitted::scene::default_scene;
use x11::{screenshot, send_close_request, start_xvfb, wait_screenshot, wait_title};
use x11rb::protocol::xproto::Window;
use x11rb::rust_connection::RustConnection;

/// The headless image of the default scene, as `whitted N --size WxH --output` writes it.
fn headless(samples: u32, width: u32, height: u32) -> Image {
    let settings = RenderSettings {
        width,
        height,
        samples,
        threads: 0,
        ..RenderSettings::default()
    };
    render_image(&default_scene(), settings).unwrap()
}

/// Share of pixels that differ between two images of the same size.
fn differing(a: &Image, b: &Image) -> f64 {
    whitted::metrics::compare(a, b).unwrap().frac_differing
}

fn done(title: &str) -> bool {
    title.contains("| done")
}

/// Waits for a screenshot that `changed` accepts, under a "done" title, and that stays for
/// 300 ms. Right after an input the title can still say "done" from the previous render while
/// a preview is already on screen, so only the image that stays is the refined one.
fn wait_settled(
    conn: &RustConnection,
    window: Window,
    what: &str,
    changed: impl Fn(&Image) -> bool,
) -> Image {
    let deadline = Instant::now() + x11::HUNG;
    loop {
        let s = wait_screenshot(conn, window, what, |s| {
            changed(s) && done(&x11::title(conn, window))
        });
        std::thread::sleep(Duration::from_millis(300));
        if screenshot(conn, window) == s && done(&x11::title(conn, window)) {
            return s;
        }
        assert!(Instant::now() < deadline, "{what}: the image never settled");
    }
}

/// Runs `whitted --fps-test ...`; returns stdout and stderr.
fn fps_test(args: &[&str]) -> (String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_whitted"))
        .arg("--fps-test")
        .args(args)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    );
    assert!(o.status.success(), "{args:?}: {stderr}");
    (stdout, stderr)
}

fn digest(stderr: &str) -> String {
    stderr
        .split("frames digest ")
        .nth(1)
        .unwrap_or_else(|| panic!("no digest in {stderr:?}"))
        .trim()
        .to_string()
}

#[test]
fn fps_test_prints_one_line_and_renders_the_same_frames_every_run() {
    let (out, err) = fps_test(&["12", "--size", "120x90", "--threads", "2"]);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 1, "{out}");
    // fps-test: F frames, median M ms, p95 P ms, R fps
    let words: Vec<&str> = lines[0].split_whitespace().collect();
    assert_eq!(
        [words[0], words[2], words[3], words[5], words[6], words[8], words[10]],
        ["fps-test:", "frames,", "median", "ms,", "p95", "ms,", "fps"],
        "{out}"
    );
    let number = |i: usize| -> f64 { words[i].parse().unwrap() };
    let [frames, median, p95, fps] = [1, 4, 7, 9].map(number);
    assert_eq!(frames, 12.0);
    assert!(median > 0.0 && p95 > 0.0 && fps > 0.0, "{out}");
    assert!(
        err.contains("120x90 previews at 1/1 scale (120x90)"),
        "{err}"
    );

    // Same frames on every run and for any thread count; another orbit gives others.
    let (_, again) = fps_test(&["12", "--size", "120x90", "--threads", "1"]);
    assert_eq!(digest(&err), digest(&again));
    let (_, other) = fps_test(&["13", "--size", "120x90"]);
    assert_ne!(digest(&err), digest(&other));
    // A size with a reduced preview says so.
    let (_, big) = fps_test(&["1", "--size", "1000x1000"]);
    assert!(big.contains("previews at 1/4 scale (250x250)"), "{big}");
}

#[test]
fn fps_test_refuses_bad_frame_counts() {
    for bad in ["0", "-3", "many", ""] {
        let o = Command::new(env!("CARGO_BIN_EXE_whitted"))
            .args(["--fps-test", bad])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "--fps-test {bad:?}");
        assert!(o.stdout.is_empty());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn dragging_orbits_and_r_refines_back_to_exactly_the_headless_image() {
    let x = start_xvfb();
    let expected = headless(2, 200, 150);
    let mut run = x11::Running::start(&x, &["2", "--size", "200x150"], None);
    let window = run.window(&x);
    run.wait_for_line("rendered");
    let conn = x.connect();
    wait_screenshot(&conn, window, "first frame", |s| *s == expected);

    // Orbit: the image changes, and refines (1x1, then 2x2) until the title says done.
    x.drag(window, 1, None, (60, 75), (100, 80), 8);
    let moved = wait_settled(&conn, window, "orbit", |s| differing(s, &expected) > 0.2);
    let (title, _) = wait_title(&conn, window, done);
    assert!(
        title.starts_with("whitted: N=2 | done, last frame "),
        "{title}"
    );
    // The refined image is stable: nothing is left to render.
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(screenshot(&conn, window), moved);

    // R: back to the scene's camera, exactly, so the refined image is the headless one again.
    x.key(window, "r");
    wait_screenshot(&conn, window, "reset", |s| *s == expected);

    x.key(window, "Escape");
    let exit = run.wait_exit();
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
    assert!(!exit.stderr.contains("panicked"), "{}", exit.stderr);
    // The summary is for the start-up render only.
    let rest = exit.unread;
    assert!(!rest.iter().any(|l| l.starts_with("rendered")), "{rest:?}");
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn digits_wheel_keys_pan_help_and_snapshot() {
    let x = start_xvfb();
    let dir = common::artifact_dir().join(format!("interactive-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut run = x11::Running::start(&x, &["1", "--size", "160x120"], Some(&dir));
    let window = run.window(&x);
    run.wait_for_line("rendered");
    let conn = x.connect();
    let first = headless(1, 160, 120);
    wait_screenshot(&conn, window, "first frame", |s| *s == first);

    // 3: N=3, re-rendered: exactly the headless 3x3 image.
    x.key(window, "3");
    let three = headless(3, 160, 120);
    wait_screenshot(&conn, window, "N=3", |s| *s == three);
    let (title, _) = wait_title(&conn, window, done);
    assert!(title.starts_with("whitted: N=3 | done"), "{title}");

    // Each input moves the camera: the image changes and refines again.
    let mut before = three;
    let inputs: [(&str, &dyn Fn()); 6] = [
        ("wheel", &|| x.click(window, 4, (80, 60))),
        ("W", &|| x.key(window, "w")),
        ("Left", &|| x.key(window, "Left")),
        ("right-drag pan", &|| {
            x.drag(window, 3, None, (80, 60), (110, 70), 5)
        }),
        ("shift-drag pan", &|| {
            x.drag(window, 1, Some("shift"), (80, 60), (50, 40), 5)
        }),
        ("Page Up", &|| x.key(window, "Page_Up")),
    ];
    for (what, input) in inputs {
        input();
        before = wait_settled(&conn, window, what, |s| *s != before);
    }

    // H: the key list on stdout.
    x.key(window, "h");
    run.wait_for_line("whitted controls:");

    // P: the image on screen as a PNG in the working directory, and where it went.
    x.key(window, "p");
    let saved = run.wait_for_line("saved ");
    let path = saved
        .trim_start_matches("saved ")
        .split(" (")
        .next()
        .unwrap()
        .to_string();
    let path = std::path::PathBuf::from(path);
    assert_eq!(path.parent(), Some(dir.canonicalize().unwrap().as_path()));
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        name.starts_with("whitted-") && name.ends_with(".png"),
        "{name}"
    );
    assert_eq!(common::read_png(&path), before);

    x.key(window, "q");
    let exit = run.wait_exit();
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
    assert!(!exit.stderr.contains("panicked"), "{}", exit.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn adaptive_frames_are_the_headless_adaptive_images() {
    let x = start_xvfb();
    let adaptive = |samples: u32| {
        let settings = RenderSettings {
            width: 160,
            height: 120,
            samples,
            threads: 0,
            ..RenderSettings::default()
        };
        let scene = default_scene();
        let renderer = Renderer::new(&scene, settings).unwrap().adaptive(0.05);
        renderer.render(|_| {}).unwrap().0
    };
    let mut run = x11::Running::start(&x, &["4", "--size", "160x120", "--adaptive", "0.05"], None);
    let window = run.window(&x);
    let summary = run.wait_for_line("rendered");
    assert!(summary.contains("adaptive 0.05"), "{summary}");
    let conn = x.connect();
    let four = adaptive(4);
    assert_ne!(
        four,
        headless(4, 160, 120),
        "adaptive differs from uniform 4x4"
    );
    wait_screenshot(&conn, window, "first frame", |s| *s == four);
    // After motion and back, and at another N, the refined image is still the adaptive one.
    x.drag(window, 1, None, (80, 60), (100, 60), 4);
    x.key(window, "r");
    x.key(window, "6");
    let six = adaptive(6);
    wait_screenshot(&conn, window, "N=6", |s| *s == six);
    x.key(window, "Escape");
    let exit = run.wait_exit();
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn the_window_answers_keys_and_closes_during_a_long_refinement() {
    let x = start_xvfb();
    // 16x16 at 1000x1000 takes about a minute on two cores.
    let mut run = x11::Running::start(&x, &["16", "--size", "1000x1000"], None);
    let window = run.window(&x);
    let conn = x.connect();
    wait_title(&conn, window, |t| t.contains("rendering 16x16"));
    std::thread::sleep(Duration::from_millis(300));

    // A key during the render is answered while it runs. The time starts once xdotool has sent
    // the key, so that starting xdotool is not counted.
    x.key(window, "8");
    let (_, took) = wait_title(&conn, window, |t| t.contains("N=8"));
    eprintln!("N=8 shown in the title {took:?} after the key");

    // A drag: previews, then a refinement at 1x1 and at 8x8 (some seconds at 1000x1000).
    x.drag(window, 1, None, (500, 500), (530, 510), 4);
    wait_title(&conn, window, |t| t.contains("refining 8x8"));
    std::thread::sleep(Duration::from_millis(300));
    let (title, _) = wait_title(&conn, window, |t| t.contains("refining 8x8"));
    assert!(!title.contains("100%"), "still refining: {title}");

    send_close_request(&conn, window);
    let exit = run.wait_exit();
    eprintln!("closed in {:?} during a refinement", exit.took);
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
    assert!(!exit.stderr.contains("panicked"), "{}", exit.stderr);
}
