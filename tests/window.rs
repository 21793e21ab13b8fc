//! The real window under a private X server (Xvfb): the screenshot equals the headless PNG, Esc,
//! Q and the window manager's close request exit with status 0, also in the middle of a render
//! (held there by the test, see [`Hold`]).
//!
//! Needs `Xvfb` and `xdotool` (`.ci/run` installs them). Without them `build.rs` marks these
//! tests ignored, and `cargo test` lists them so with the reason, except under `CI=true`, where a
//! missing tool is a failure. `WHITTED_NO_XVFB=1 cargo test --test window` shows the skip on a
//! machine that has the tools (see `tests/x11/mod.rs`).

mod common;
mod x11;

use std::process::Command;
use std::time::{Duration, Instant};
use x11::{screenshot, send_close_request, start_xvfb, wait_screenshot, Hold, Running, Xvfb};
use x11rb::protocol::xproto::Window;
use x11rb::rust_connection::RustConnection;

/// The binary's headless render of `args`, written to `path` and read back.
fn headless_png(args: &[&str], path: &std::path::Path) -> whitted::render::Image {
    let o = Command::new(env!("CARGO_BIN_EXE_whitted"))
        .args(args)
        .arg("--output")
        .arg(path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    common::read_png(path)
}

/// The colour of rows not rendered yet (`UNFINISHED` in `src/window/present.rs`).
const GREY: [u8; 3] = [0x60, 0x60, 0x60];
/// The fill beyond the image (`BEYOND_IMAGE` in `src/window/present.rs`).
const FILL: [u8; 3] = [0x20, 0x20, 0x20];

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn window_shows_exactly_the_headless_image_and_escape_exits_0() {
    let x = start_xvfb();
    let dir = common::artifact_dir();
    let headless = dir.join("window-headless.png");
    let expected = headless_png(&["1", "--size", "300x300"], &headless);

    let mut run = Running::start(&x, &["1", "--size", "300x300"], None);
    let summary = run.wait_for_line("rendered");
    assert!(summary.starts_with("rendered 300x300 at 1x1"), "{summary}");
    let window = run.window(&x);
    let conn = x.connect();
    // The summary follows the last present, which the server may not have drawn yet.
    let deadline = Instant::now() + x11::HUNG;
    let shot = loop {
        let shot = screenshot(&conn, window);
        if shot == expected || Instant::now() > deadline {
            break shot;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert_eq!(
        (shot.width, shot.height),
        (300, 300),
        "window inner size is the image size"
    );
    if shot != expected {
        let path = dir.join("window-screenshot.png");
        whitted::output::write_png(&path, &shot).unwrap();
        let e = whitted::metrics::compare(&shot, &expected).unwrap();
        panic!(
            "window differs from the headless PNG: {e:?}; screenshot at {}",
            path.display()
        );
    }
    x.key(window, "Escape");
    let exit = run.wait_exit();
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
    assert!(!exit.stderr.contains("panicked"), "{}", exit.stderr);
}

/// Starts a render held after its first lines ([`Hold`]), waits until they are on screen, lets
/// `interrupt` act on the window, and checks that the process then exits with status 0, the
/// render unfinished (the time it took is printed, not asserted: a latency is a benchmark
/// figure).
fn interrupted_mid_render(what: &str, interrupt: impl FnOnce(&Xvfb, &RustConnection, Window)) {
    let x = start_xvfb();
    let hold = Hold::new();
    // Two workers: at most two rows are done while held.
    let mut run = Running::start_held(&x, &["4", "--size", "400x300", "--threads", "2"], &hold);
    let window = run.window(&x);
    // The connection stays open until the process has exited, so that nothing it sent is lost.
    let conn = x.connect();
    let row = |shot: &whitted::render::Image, y: u32| {
        let w = shot.width as usize * 3;
        shot.pixels[y as usize * w..(y as usize + 1) * w].to_vec()
    };
    // Mid-render: the first row is on screen, the last still shows the neutral grey (before the
    // first present the window is not grey either).
    wait_screenshot(&conn, window, "the first row, not the last", |s| {
        row(s, 0).chunks_exact(3).any(|p| p != GREY)
            && row(s, 299).chunks_exact(3).all(|p| p == GREY)
    });
    interrupt(&x, &conn, window);
    let exit = run.wait_exit();
    eprintln!("{what}: exited {:?} after the request", exit.took);
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
    assert!(!exit.stderr.contains("panicked"), "{}", exit.stderr);
    // The progress lines never reached 100%: the request stopped the held render.
    assert!(!exit.stderr.contains("rendering: 100%"), "{}", exit.stderr);
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn q_mid_render_stops_the_render_and_exits_with_status_0() {
    interrupted_mid_render("Q", |x, _, window| x.key(window, "q"));
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn close_request_mid_render_stops_the_render_and_exits_with_status_0() {
    interrupted_mid_render("close request", |_, conn, window| {
        send_close_request(conn, window)
    });
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn resizing_during_a_render_neither_crashes_nor_rerenders() {
    let x = start_xvfb();
    // Held, so that the resizes come while the render runs.
    let hold = Hold::new();
    let mut run = Running::start_held(&x, &["2", "--size", "400x300"], &hold);
    let window = run.window(&x);
    let conn = x.connect();
    wait_screenshot(&conn, window, "the first row", |s| {
        s.pixels[..400 * 3].chunks_exact(3).any(|p| p != GREY)
    });
    for size in [["600", "500"], ["100", "80"], ["401", "301"]] {
        x.xdotool(&[
            "windowsize",
            "--sync",
            &window.to_string(),
            size[0],
            size[1],
        ]);
    }
    hold.release();
    let summary = run.wait_for_line("rendered");
    assert!(summary.starts_with("rendered 400x300"), "{summary}");

    // Larger than the image: the image unscaled at the top-left, the rest filled.
    x.xdotool(&["windowsize", "--sync", &window.to_string(), "500", "350"]);
    let headless = common::artifact_dir().join("window-resize-headless.png");
    let expected = headless_png(&["2", "--size", "400x300"], &headless);
    wait_screenshot(&conn, window, "the image at top-left", |shot| {
        shot.width == 500 && shot.height == 350 && {
            let px = |x: u32, y: u32| {
                let i = ((y * shot.width + x) * 3) as usize;
                [shot.pixels[i], shot.pixels[i + 1], shot.pixels[i + 2]]
            };
            let image_ok = (0..300).all(|y| {
                (0..400).all(|x| {
                    let i = ((y * 400 + x) * 3) as usize;
                    px(x, y)
                        == [
                            expected.pixels[i],
                            expected.pixels[i + 1],
                            expected.pixels[i + 2],
                        ]
                })
            });
            let fill_ok =
                (0..350).all(|y| (0..500).all(|x| x < 400 && y < 300 || px(x, y) == FILL));
            image_ok && fill_ok
        }
    });

    x.key(window, "Escape");
    let exit = run.wait_exit();
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
    // One render: the progress reached 100% exactly once.
    assert_eq!(exit.stderr.matches("100%").count(), 1, "{}", exit.stderr);
}

/// `--order rows` and `--order columns`: mid-render (held after the first lines), the window
/// shows the first line done and the last still grey, rows top to bottom or columns left to
/// right; finished, both show the headless image.
fn streams_in_order(order: &str) {
    let x = start_xvfb();
    let conn = x.connect();
    let (w, h) = (400usize, 300usize);
    {
        let hold = Hold::new();
        // Two workers: at most two lines are done while held.
        let args = ["4", "--size", "400x300", "--threads", "2", "--order", order];
        let mut run = Running::start_held(&x, &args, &hold);
        let window = run.window(&x);
        let px = |s: &whitted::render::Image, x: usize, y: usize| {
            let i = (y * s.width as usize + x) * 3;
            [s.pixels[i], s.pixels[i + 1], s.pixels[i + 2]]
        };
        let row_done = |s: &whitted::render::Image, y: usize| (0..w).all(|x| px(s, x, y) != GREY);
        let row_grey = |s: &whitted::render::Image, y: usize| (0..w).all(|x| px(s, x, y) == GREY);
        let column_done =
            |s: &whitted::render::Image, x: usize| (0..h).all(|y| px(s, x, y) != GREY);
        let column_grey =
            |s: &whitted::render::Image, x: usize| (0..h).all(|y| px(s, x, y) == GREY);
        let shot = wait_screenshot(&conn, window, "the first line, not the last", |s| {
            (s.width as usize, s.height as usize) == (w, h)
                && match order {
                    "rows" => row_done(s, 0) && row_grey(s, h - 1),
                    _ => column_done(s, 0) && column_grey(s, w - 1),
                }
        });
        // The other way round does not hold: a row order fills the last column's top first,
        // a column order the last row's left end.
        match order {
            "rows" => assert!(!column_grey(&shot, w - 1) && !column_done(&shot, w - 1)),
            _ => assert!(!row_grey(&shot, h - 1) && !row_done(&shot, h - 1)),
        }
        x.key(window, "Escape");
        let exit = run.wait_exit();
        assert_eq!(exit.code, Some(0), "{}", exit.stderr);
    }

    let headless = common::artifact_dir().join(format!("window-order-{order}.png"));
    let expected = headless_png(&["2", "--size", "300x200"], &headless);
    let mut run = Running::start(&x, &["2", "--size", "300x200", "--order", order], None);
    let summary = run.wait_for_line("rendered");
    assert!(summary.starts_with("rendered 300x200 at 2x2"), "{summary}");
    let window = run.window(&x);
    wait_screenshot(&conn, window, "the headless image", |s| *s == expected);
    x.key(window, "Escape");
    let exit = run.wait_exit();
    assert_eq!(exit.code, Some(0), "{}", exit.stderr);
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn order_rows_streams_top_to_bottom() {
    streams_in_order("rows");
}

#[test]
#[cfg_attr(no_xvfb, ignore = "needs Xvfb and xdotool (see build.rs)")]
fn order_columns_streams_left_to_right_with_the_same_pixels() {
    streams_in_order("columns");
}
