//! The interactive window and `--fps-test`: synthetic mouse and key input (through XTEST, under
//! a private Xvfb) moves the camera and changes the image, the image refines back to exactly the
//! headless render, N, P, H and Space (the scene's camera path) do what they say, the window
//! keeps answering during a refinement (held there by the test) and closes promptly; `--fps-test`
//! prints its one line and renders the same frames on every run.
//!
//! The window tests need `Xvfb` and `xdotool`; without them `build.rs` marks them ignored (see
//! `tests/x11/mod.rs`).

mod common;
mod x11;

use std::process::Command;
use std::time::{Duration, Instant};
use whitted::render::{Image, RenderSettings, Renderer};
use whitted::scene::default_scene;
use whitted::texture::TextureFilter;
use x11::{screenshot, send_close_request, start_xvfb, wait_screenshot, wait_title};
use x11rb::protocol::xproto::Window;
use x11rb::rust_connection::RustConnection;

/// The headless image of the default scene, as `whitted N --size WxH --output` writes it.
fn headless(samples: u32, width: u32, height: u32) -> Image {
    let scene = default_scene();
    headless_of(&scene, &scene.camera, samples, width, height)
}

/// The headless image of `scene` seen through `camera`, N×N `samples`, `width`×`height`.
fn headless_of(
    scene: &whitted::scene::Scene,
    camera: &whitted::camera::Camera,
    samples: u32,
    width: u32,
    height: u32,
) -> Image {
    let settings = RenderSettings {
        width,
        height,
        n: samples,
        threads: 0,
        ..RenderSettings::default()
    };
    Renderer::with_camera(scene, camera, settings)
        .unwrap()
        .render(|_| {})
        .unwrap()
        .0
}

/// Presses Escape and checks that the window exits with status 0 and without a panic.
fn escape_exits_cleanly(x: &x11::Xvfb, window: Window, run: x11::Running) -> x11::Exit {
    x.key(window, "Escape");
    let exit = run.wait_exit();
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
    assert!(!exit.stderr.contains("panicked"), "{}", exit.stderr);
    exit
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
    // fps-test: F frames, median M ms, p95 P ms, R fps, S M rays/s
    let words: Vec<&str> = lines[0].split_whitespace().collect();
    assert_eq!(
        [
            words[0], words[2], words[3], words[5], words[6], words[8], words[10], words[12],
            words[13]
        ],
        [
            "fps-test:",
            "frames,",
            "median",
            "ms,",
            "p95",
            "ms,",
            "fps,",
            "M",
            "rays/s"
        ],
        "{out}"
    );
    let number = |i: usize| -> f64 { words[i].parse().unwrap() };
    let [frames, median, p95, fps, mrays] = [1, 4, 7, 9, 11].map(number);
    assert_eq!(frames, 12.0);
    assert!(
        median > 0.0 && p95 > 0.0 && fps > 0.0 && mrays > 0.0,
        "{out}"
    );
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
    // --preview-scale picks another; 1 is full resolution, as many rays a frame as pixels at
    // least.
    let (_, half) = fps_test(&["2", "--size", "120x90", "--preview-scale", "2"]);
    assert!(half.contains("previews at 1/2 scale (60x45)"), "{half}");
    let (_, full) = fps_test(&["2", "--size", "1000x1000", "--preview-scale", "1"]);
    assert!(full.contains("previews at 1/1 scale (1000x1000)"), "{full}");
    let rays: f64 = full
        .split(" rays/frame")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no rays/frame in {full:?}"));
    assert!(rays >= 1e6, "{full}");
    assert_ne!(
        digest(&full),
        digest(&big),
        "full resolution renders other frames"
    );
}

#[test]
fn preview_scale_needs_fps_test_and_a_scale_from_1_to_8() {
    for args in [
        &["--preview-scale", "2"][..],
        &["--fps-test", "2", "--preview-scale", "0"],
        &["--fps-test", "2", "--preview-scale", "9"],
        &["--fps-test", "2", "--preview-scale", "x"],
        &["--fps-test", "2", "--no-watch"],
        &["--no-watch", "-o", "x.png"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_whitted"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        // The first line says what is wrong (clap adds a hint after its own).
        let first = err.lines().next().unwrap_or_default();
        assert!(
            first.contains("--preview-scale") || first.contains("--no-watch"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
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

    let exit = escape_exits_cleanly(&x, window, run);
    // The summary is for the start-up render only.
    let rest = exit.unread;
    assert!(!rest.iter().any(|l| l.starts_with("rendered")), "{rest:?}");
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn with_filtered_textures_previews_and_refinement_end_at_the_headless_filtered_image() {
    let x = start_xvfb();
    let scene = default_scene();
    let settings = RenderSettings {
        width: 200,
        height: 150,
        n: 2,
        threads: 0,
        texture_filter: TextureFilter::Box,
        ..RenderSettings::default()
    };
    let render = |settings| {
        Renderer::with_camera(&scene, &scene.camera, settings)
            .unwrap()
            .render(|_| {})
            .unwrap()
            .0
    };
    let expected = render(settings);
    let point = render(RenderSettings {
        texture_filter: TextureFilter::None,
        ..settings
    });
    // Not vacuous: filtering changes the default scene's checker and Julia set.
    assert!(differing(&expected, &point) > 0.01);
    let args = ["2", "--size", "200x150", "--texture-filter", "box"];
    let mut run = x11::Running::start(&x, &args, None);
    let window = run.window(&x);
    run.wait_for_line("rendered");
    let conn = x.connect();
    wait_screenshot(&conn, window, "first frame", |s| *s == expected);
    // Orbit (filtered previews, then refinement), then back: exactly the headless image.
    x.drag(window, 1, None, (60, 75), (100, 80), 8);
    wait_settled(&conn, window, "orbit", |s| differing(s, &expected) > 0.2);
    wait_title(&conn, window, done);
    x.key(window, "r");
    wait_screenshot(&conn, window, "reset", |s| *s == expected);
    escape_exits_cleanly(&x, window, run);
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
            n: samples,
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
    // Every N×N refinement is held after its first lines: it runs until cancelled.
    let hold = x11::Hold::new();
    let args = ["16", "--size", "400x300", "--threads", "2"];
    let mut run = x11::Running::start_held(&x, &args, &hold);
    let window = run.window(&x);
    let conn = x.connect();
    wait_title(&conn, window, |t| t.contains("rendering 16x16"));

    // A key during the render is answered while it runs. The time starts once xdotool has sent
    // the key, so that starting xdotool is not counted.
    x.key(window, "8");
    let (_, took) = wait_title(&conn, window, |t| t.contains("N=8"));
    eprintln!("N=8 shown in the title {took:?} after the key");

    // A drag: previews, then a refinement at 1x1 (never held) and at 8x8, held. The last row
    // leaves the grey only once a frame of the moved camera is on screen.
    x.drag(window, 1, None, (200, 150), (230, 160), 4);
    let last_row_drawn = |s: &Image| {
        let w = s.width as usize * 3;
        let last = s.height as usize - 1;
        s.pixels[last * w..(last + 1) * w]
            .chunks_exact(3)
            .any(|p| p != [0x60, 0x60, 0x60])
    };
    wait_screenshot(&conn, window, "a frame of the moved camera", last_row_drawn);
    let (title, _) = wait_title(&conn, window, |t| t.contains("refining 8x8"));
    assert!(!title.contains("100%"), "still refining: {title}");

    send_close_request(&conn, window);
    let exit = run.wait_exit();
    eprintln!("closed in {:?} during a refinement", exit.took);
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
    assert!(!exit.stderr.contains("panicked"), "{}", exit.stderr);
}

/// The frame number in a "... at frame K ..." or "... from frame K ..." line.
fn frame_in(line: &str) -> u32 {
    let after = line
        .split("frame ")
        .nth(1)
        .unwrap_or_else(|| panic!("no frame in {line:?}"));
    let digits: String = after.chars().take_while(char::is_ascii_digit).collect();
    digits
        .parse()
        .unwrap_or_else(|_| panic!("no frame in {line:?}"))
}

/// The orbit of `default-orbit.ron`.
const ORBIT: &str =
    "animation: Orbit(frames: 120, center: (0, 0, -108), axis: (0, 1, 0), turns: 1.0),";

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn space_plays_the_camera_path_stops_on_a_frame_that_refines_and_reloads_play_on() {
    let x = start_xvfb();
    let shipped =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/default-orbit.ron");
    let text = std::fs::read_to_string(shipped).unwrap();
    assert!(text.contains(ORBIT));
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("scene.ron");
    std::fs::write(&file, &text).unwrap();
    let scene = whitted::scene::load_file(&file).unwrap();
    let path = scene.animation.clone().expect("an orbit");
    let (w, h) = (160, 120);
    let first = headless_of(&scene, &scene.camera, 1, w, h);
    let args = ["1", "--size", "160x120", "--scene", file.to_str().unwrap()];
    let mut run = x11::Running::start(&x, &args, None);
    let window = run.window(&x);
    run.wait_for_line("rendered");
    let conn = x.connect();
    wait_screenshot(&conn, window, "first frame", |s| *s == first);

    // Space: the orbit plays from frame 0, and the picture turns with it.
    x.key(window, "space");
    let playing = run.wait_for_line("playing the camera path");
    assert_eq!(frame_in(&playing), 0, "{playing}");
    wait_screenshot(&conn, window, "a later frame", |s| {
        differing(s, &first) > 0.2
    });

    // Space again: stopped, and that frame refines to exactly its headless image.
    x.key(window, "space");
    let stopped = run.wait_for_line("stopped the camera path");
    let frame = frame_in(&stopped);
    assert!(frame > 0, "{stopped}");
    let camera = path.camera(&scene.camera, frame);
    let refined = headless_of(&scene, &camera, 1, w, h);
    wait_screenshot(&conn, window, "the frame it stopped at", |s| *s == refined);
    wait_title(&conn, window, done);

    // Space plays on from there; a drag stops it.
    x.key(window, "space");
    let playing = run.wait_for_line("playing the camera path");
    assert_eq!(frame_in(&playing), frame, "{playing}");
    x.drag(window, 1, None, (60, 60), (90, 65), 4);
    let stopped = run.wait_for_line("stopped the camera path");
    assert!(stopped.ends_with(": the camera moved"), "{stopped}");

    // A save while it plays: it plays on along the new path, here 60 frames that stand still
    // at the scene's camera.
    x.key(window, "space");
    run.wait_for_line("playing the camera path");
    let still = ORBIT
        .replace("frames: 120", "frames: 60")
        .replace("turns: 1.0", "turns: 0.0");
    save_by_rename(&file, &text.replace(ORBIT, &still));
    let reloaded = run.wait_for_line("playing the reloaded camera path");
    assert!(reloaded.contains("(frames 0 to 59, "), "{reloaded}");
    assert!(frame_in(&reloaded) < 60, "{reloaded}");
    // Its previews are at whatever scale the machine's speed allows, so the picture is checked
    // once stopped: any frame of the new path refines to the scene camera's image.
    x.key(window, "space");
    let stopped = run.wait_for_line("stopped the camera path");
    assert!(
        frame_in(&stopped) < 60,
        "still playing, the new path: {stopped}"
    );
    wait_screenshot(&conn, window, "the new path's camera, refined", |s| {
        *s == first
    });
    wait_title(&conn, window, done);
    assert_eq!(screenshot(&conn, window), first);

    // A save without a path while it plays stops it.
    x.key(window, "space");
    run.wait_for_line("playing the camera path");
    save_by_rename(&file, &text.replace(ORBIT, ""));
    let stopped = run.wait_for_line("stopped the camera path");
    assert!(
        stopped.ends_with(": the reloaded scene has no `animation`"),
        "{stopped}"
    );
    escape_exits_cleanly(&x, window, run);
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn space_on_a_scene_without_a_camera_path_says_so_and_changes_nothing() {
    let x = start_xvfb();
    let expected = headless(1, 160, 120);
    let mut run = x11::Running::start(&x, &["1", "--size", "160x120"], None);
    let window = run.window(&x);
    run.wait_for_line("rendered");
    let conn = x.connect();
    wait_screenshot(&conn, window, "first frame", |s| *s == expected);
    x.key(window, "space");
    let line = run.wait_for_line("the scene has no `animation`");
    assert!(line.contains("docs/scene-format.md"), "{line}");
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(screenshot(&conn, window), expected);
    assert!(done(&x11::title(&conn, window)));
    escape_exits_cleanly(&x, window, run);
}

/// The objects of the default scene that `camera` sees at `width`×`height`: those that at
/// least 0.1% of the pixel-centre rays meet first.
fn objects_in_view(camera: &whitted::camera::Camera, width: u32, height: u32) -> usize {
    use whitted::visibility::{Linear, Visibility};
    let scene = default_scene();
    let projection = camera.projection(width, height);
    let mut pixels = vec![0u32; scene.objects.len()];
    let mut counts = whitted::stats::RayCounts::default();
    for y in 0..height {
        for x in 0..width {
            let ray = projection.ray(x as f64 + 0.5, y as f64 + 0.5);
            if let Some(hit) = Linear.nearest_hit(&scene, &ray, &mut counts) {
                pixels[hit.index] += 1;
            }
        }
    }
    let least = (width * height) / 1000;
    pixels.iter().filter(|&&n| n > least.max(1)).count()
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn a_first_drag_turns_about_the_point_under_the_cursor_and_keeps_the_scene_in_view() {
    use whitted::visibility::{Linear, Visibility};
    use whitted::window::controls::ORBIT_PER_PIXEL;
    use whitted::window::orbit::{orbit, orbit_about};
    let (w, h) = (300u32, 300u32);
    let (from, to) = ((100, 150), (290, 150)); // 190 pixels right
    let scene = default_scene();
    let home = scene.camera.clone();
    let ray = home.projection(w, h).ray(100.5, 150.5);
    let mut counts = whitted::stats::RayCounts::default();
    let pivot = Linear
        .nearest_hit(&scene, &ray, &mut counts)
        .expect("an object is under the cursor")
        .point;
    let yaw = -((to.0 - from.0) as f64) * ORBIT_PER_PIXEL;
    let expected_camera = orbit_about(&home, pivot, yaw, 0.0);
    let (kept, before) = (
        objects_in_view(&expected_camera, w, h),
        objects_in_view(&home, w, h),
    );
    let about_look_at = objects_in_view(&orbit(&home, yaw, 0.0), w, h);
    eprintln!(
        "objects in view: {before} at start-up, {kept} after the drag about the point under the cursor, {about_look_at} about the look-at point"
    );
    assert!(
        2 * kept >= scene.objects.len(),
        "{kept} of {}",
        scene.objects.len()
    );
    // The look-at point (in front of every object) loses the scene: the test can tell.
    assert!(2 * about_look_at < scene.objects.len(), "{about_look_at}");

    let x = start_xvfb();
    let size = format!("{w}x{h}");
    let mut run = x11::Running::start(&x, &["1", "--size", &size], None);
    let window = run.window(&x);
    run.wait_for_line("rendered");
    let conn = x.connect();
    let start = headless(1, w, h);
    wait_screenshot(&conn, window, "first frame", |s| *s == start);
    x.drag(window, 1, None, from, to, 10);
    // The window composes the drag's steps, the library turns once: equal but for rounding.
    let expected = headless_of(&scene, &expected_camera, 1, w, h);
    let moved = wait_settled(&conn, window, "orbit", |s| differing(s, &start) > 0.2);
    let error = whitted::metrics::compare(&moved, &expected).unwrap();
    if error.frac_differing >= 0.01 {
        let dir = common::artifact_dir();
        whitted::output::write_png(&dir.join("pivot-window.png"), &moved).unwrap();
        whitted::output::write_png(&dir.join("pivot-expected.png"), &expected).unwrap();
        eprintln!("pivot: window and expected images in {}", dir.display());
    }
    assert!(
        error.frac_differing < 0.01,
        "the window did not turn about the point under the cursor: {error:?}"
    );
    // R: back exactly, the pivot too.
    x.key(window, "r");
    wait_screenshot(&conn, window, "reset", |s| *s == start);
    x.key(window, "Escape");
    let exit = run.wait_exit();
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
}

/// The default scene's file with the blue mirror in `color` (a RON triple) and the field of
/// view `fov` (degrees, as RON).
fn scene_text(color: &str, fov: &str) -> String {
    whitted::scene::DEFAULT_SCENE_RON
        .replace(
            "color: (0.1, 0.2, 0.8), reflectivity",
            &format!("color: {color}, reflectivity"),
        )
        .replace(
            "fov_y_deg: 28.072486935852957",
            &format!("fov_y_deg: {fov}"),
        )
}

/// Saves `text` as `path` the way vim and VS Code do: a new file beside it, renamed over it.
fn save_by_rename(path: &std::path::Path, text: &str) {
    let temporary = path.with_extension("ron.swp");
    std::fs::write(&temporary, text).unwrap();
    std::fs::rename(&temporary, path).unwrap();
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn saving_the_scene_file_re_renders_it_and_a_bad_save_keeps_the_image() {
    // The default scene at its default size: the size the 100 ms target is for.
    let (w, h) = (1000u32, 1000u32);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.ron");
    let colours = [
        "(0.8, 0.2, 0.1)",
        "(0.1, 0.8, 0.2)",
        "(0.9, 0.9, 0.1)",
        "(0.5, 0.1, 0.9)",
    ];
    let fov = "28.072486935852957";
    let render = |text: &str| {
        let scene = whitted::scene::parse(text, "scene.ron").unwrap();
        headless_of(&scene, &scene.camera, 1, w, h)
    };
    std::fs::write(&path, scene_text("(0.1, 0.2, 0.8)", fov)).unwrap();
    let x = start_xvfb();
    let size = format!("{w}x{h}");
    let scene_arg = path.to_str().unwrap();
    let mut run = x11::Running::start(&x, &["1", "--size", &size, "--scene", scene_arg], None);
    let window = run.window(&x);
    run.wait_for_line("rendered");
    let conn = x.connect();
    let first = render(&scene_text("(0.1, 0.2, 0.8)", fov));
    wait_screenshot(&conn, window, "first frame", |s| *s == first);

    // Good saves, each shown exactly once refined; the latencies are read from stderr at exit.
    let mut last = first;
    for colour in colours {
        let text = scene_text(colour, fov);
        save_by_rename(&path, &text);
        let expected = render(&text);
        assert_ne!(expected, last, "{colour} changes the image");
        wait_screenshot(&conn, window, colour, |s| *s == expected);
        last = expected;
    }

    // A bad save, written in place: the image stays, the title says where the error is.
    std::fs::write(&path, scene_text("(0.1, 0.2, oops)", fov)).unwrap();
    let (title, _) = wait_title(&conn, window, |t| t.contains("scene.ron:"));
    assert!(title.contains(':'), "{title}");
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(screenshot(&conn, window), last, "the last good image stays");

    // A good save again, with another camera: the view goes to it.
    let wide = scene_text("(0.1, 0.2, 0.8)", "40");
    save_by_rename(&path, &wide);
    let expected = render(&wide);
    wait_screenshot(&conn, window, "the new camera", |s| *s == expected);
    let (title, _) = wait_title(&conn, window, done);
    assert!(!title.contains("scene.ron:"), "the error is gone: {title}");
    assert!(
        title.starts_with("whitted: scene.ron | N="),
        "the title names the file: {title}"
    );

    // A drag, then a save that keeps the camera: the moved view stays; R goes home exactly.
    x.drag(window, 1, None, (100, 75), (130, 75), 4);
    wait_settled(&conn, window, "orbit", |s| differing(s, &expected) > 0.1);
    let red = scene_text("(0.8, 0.2, 0.1)", "40");
    save_by_rename(&path, &red);
    let red_home = render(&red);
    reload_keeps_the_moved_camera(&x, &conn, window, &expected, &red_home);

    let exit = escape_exits_cleanly(&x, window, run);
    // One line for the bad save, with the file and where in it.
    let errors: Vec<&str> = exit
        .stderr
        .lines()
        .filter(|l| l.starts_with("whitted:") && l.contains("scene.ron:"))
        .collect();
    assert_eq!(errors.len(), 1, "{}", exit.stderr);
    let latencies = reload_latencies(&exit.stderr);
    assert!(latencies.len() >= colours.len() + 2, "{}", exit.stderr);
    let median = latencies[latencies.len() / 2];
    // A latency is a benchmark figure: printed, not asserted. A reload that never comes fails
    // the waits above.
    eprintln!("reload to first frame on screen: median {median:.0} ms of {latencies:?}");
}

/// After a save that kept the camera, the window shows neither the view before the drag
/// (`before`) nor the new scene from its own camera (`home`), and R goes `home` exactly.
fn reload_keeps_the_moved_camera(
    x: &x11::Xvfb,
    conn: &RustConnection,
    window: Window,
    before: &Image,
    home: &Image,
) {
    let moved = wait_settled(conn, window, "reloaded, moved", |s| {
        differing(s, before) > 0.1 && s != home
    });
    assert_ne!(&moved, home, "the moved camera was kept");
    x.key(window, "r");
    wait_screenshot(conn, window, "reset", |s| s == home);
}

/// The milliseconds from save to screen of every "reloaded ...: on screen N ms after the save"
/// line in `stderr`, sorted.
fn reload_latencies(stderr: &str) -> Vec<f64> {
    let mut latencies: Vec<f64> = stderr
        .lines()
        .filter_map(|l| {
            l.split("on screen ")
                .nth(1)?
                .split(" ms")
                .next()?
                .parse()
                .ok()
        })
        .collect();
    latencies.sort_by(f64::total_cmp);
    latencies
}

/// An OBJ pyramid: a square base of half-width `half` at y = -2, its apex at height `height`.
fn pyramid(half: f64, height: f64) -> String {
    let h = half;
    format!(
        "v {} -2 {}\nv {h} -2 {}\nv {h} -2 {h}\nv {} -2 {h}\nv 0 {height} 0\n\
         f 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\nf 1 4 3 2\n",
        -h, -h, -h, -h
    )
}

/// A scene with one mesh, `mesh` (relative to the scene file), in `color`, under a light.
fn mesh_scene(mesh: &str, color: &str) -> String {
    format!(
        "(
            camera: (eye: (0, 1, 12), look_at: (0, 0, 0), up: (0, 1, 0), fov_y_deg: 40),
            lights: [Point(position: (5, 10, 10), color: (1, 1, 1))],
            objects: [(shape: Mesh(path: \"{mesh}\"), material: (color: {color}))],
        )"
    )
}

/// Polls screenshots until one is `expected`, at most `bound` after `start`; returns how long
/// after `start` it was seen.
fn shown_within(
    conn: &RustConnection,
    window: Window,
    what: &str,
    (start, bound): (Instant, Duration),
    expected: &Image,
) -> Duration {
    while screenshot(conn, window) != *expected {
        assert!(
            start.elapsed() < bound,
            "{what}: not on screen within {bound:?}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    start.elapsed()
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn a_busy_neighbour_does_not_delay_a_reload_and_saving_the_mesh_re_renders_it() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let (w, h) = (200u32, 150u32);
    let root = tempfile::tempdir().unwrap();
    let (scenes, meshes) = (root.path().join("scenes"), root.path().join("meshes"));
    std::fs::create_dir_all(&scenes).unwrap();
    std::fs::create_dir_all(&meshes).unwrap();
    let path = scenes.join("scene.ron");
    let (shape, other) = (meshes.join("shape.obj"), meshes.join("other.obj"));
    std::fs::write(&shape, pyramid(2.0, 2.0)).unwrap();
    std::fs::write(&other, pyramid(3.0, 0.5)).unwrap();
    std::fs::write(&path, mesh_scene("../meshes/shape.obj", "(0.8, 0.2, 0.1)")).unwrap();
    let render = || {
        let scene = whitted::scene::load_file(&path).unwrap();
        headless_of(&scene, &scene.camera, 1, w, h)
    };
    let x = start_xvfb();
    let size = format!("{w}x{h}");
    let scene_arg = path.to_str().unwrap();
    let mut run = x11::Running::start(&x, &["1", "--size", &size, "--scene", scene_arg], None);
    let window = run.window(&x);
    run.wait_for_line("rendered");
    let conn = x.connect();
    let mut last = render();
    wait_screenshot(&conn, window, "first frame", |s| *s == last);

    // A log beside the scene and one beside the meshes, each written every 5 ms throughout:
    // a quiet wait that any event restarted would never end.
    let busy = Arc::new(AtomicBool::new(true));
    let neighbour = {
        let busy = busy.clone();
        let logs = [scenes.join("render.log"), meshes.join("export.log")];
        std::thread::spawn(move || {
            let mut writes = 0u64;
            while busy.load(Ordering::Relaxed) {
                for log in &logs {
                    std::fs::write(log, format!("line {writes}\n")).unwrap();
                }
                writes += 1;
                std::thread::sleep(Duration::from_millis(5));
            }
            writes
        })
    };
    // Generous: a reload at this size is on screen in tens of milliseconds.
    let bound = Duration::from_secs(5);
    let mut took = Vec::new();
    let mut saved = |what: &str, save: &dyn Fn(), last: &mut Image| {
        // Timed from before the save: the headless render below takes a while.
        let start = Instant::now();
        save();
        let expected = render();
        assert_ne!(expected, *last, "{what} changes the image");
        took.push(shown_within(&conn, window, what, (start, bound), &expected));
        *last = expected;
    };
    // The scene saved by rename, as vim does.
    let green = mesh_scene("../meshes/shape.obj", "(0.1, 0.8, 0.2)");
    saved(
        "a save beside a busy log",
        &|| save_by_rename(&path, &green),
        &mut last,
    );
    // The mesh saved in place, and then by rename.
    saved(
        "the mesh saved",
        &|| std::fs::write(&shape, pyramid(2.0, 3.5)).unwrap(),
        &mut last,
    );
    saved(
        "the mesh saved by rename",
        &|| {
            std::fs::write(meshes.join("shape.obj.tmp"), pyramid(1.0, 3.5)).unwrap();
            std::fs::rename(meshes.join("shape.obj.tmp"), &shape).unwrap();
        },
        &mut last,
    );
    // The scene names another mesh: that one is watched from now on, the first no longer.
    let other_scene = mesh_scene("../meshes/other.obj", "(0.1, 0.8, 0.2)");
    saved(
        "another mesh named",
        &|| save_by_rename(&path, &other_scene),
        &mut last,
    );
    saved(
        "the other mesh saved",
        &|| std::fs::write(&other, pyramid(3.0, 1.5)).unwrap(),
        &mut last,
    );
    std::fs::write(&shape, pyramid(2.5, 2.5)).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(
        screenshot(&conn, window),
        last,
        "a mesh no longer named does not reload"
    );

    busy.store(false, Ordering::Relaxed);
    let writes = neighbour.join().unwrap();
    let exit = escape_exits_cleanly(&x, window, run);
    let latencies = reload_latencies(&exit.stderr);
    assert_eq!(
        latencies.len(),
        took.len(),
        "one reload per save: {}",
        exit.stderr
    );
    eprintln!(
        "beside logs written every 5 ms ({writes} writes each): saves on screen after {took:?}; \
         save to screen as the window measured it: {latencies:?} ms"
    );
}
