//! Driving the real window under a private X server (Xvfb) for the interactive tests: start the
//! server and the binary, find the window, send keys and mouse input through XTEST (xdotool),
//! read back its pixels and title, and ask it to close.
//!
//! Synthetic events (`xdotool key --window`, XSendEvent) are ignored by winit, so every input is
//! sent to the focused window the way a real keyboard and mouse would send it.
//!
//! The tests need `Xvfb` and `xdotool`. `build.rs` looks for them on `PATH`; without them every
//! window test is built `#[ignore]` (`cfg(no_xvfb)`) and `cargo test` lists it as ignored, with
//! the reason. Under `CI=true` they are never ignored, so a missing tool fails them.
//! `WHITTED_NO_XVFB=1` makes both `build.rs` and [`start_xvfb`] act as if the tools were missing:
//! `WHITTED_NO_XVFB=1 cargo test --test window` shows the skip, and with `CI=true` added, the
//! failure.
//!
//! A test that needs the window in the middle of a render starts the binary with a [`Hold`]
//! (`WHITTED_TEST_HOLD`, see `src/window/director.rs`): its refinements then stop after a line
//! per worker until the test releases them or the window cancels them, so the state the test
//! looks for is certain, whatever the machine's speed.

#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use whitted::render::Image;
use x11rb::connection::Connection;
use x11rb::protocol::xproto::{
    AtomEnum, ClientMessageEvent, ConnectionExt, EventMask, ImageFormat, Window,
    CLIENT_MESSAGE_EVENT,
};
use x11rb::rust_connection::RustConnection;

/// How long a wait may last before the test is declared hung. It only stops a test that would
/// otherwise wait forever; nothing is measured against it.
pub const HUNG: Duration = Duration::from_secs(60);

/// A private X server, killed on drop.
pub struct Xvfb {
    child: Child,
    /// `:N`, for `DISPLAY`.
    pub display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        // SIGTERM first, so the server removes its socket and lock file; SIGKILL if it does
        // not go.
        let _ = Command::new("kill")
            .arg(self.child.id().to_string())
            .stderr(Stdio::null())
            .status();
        let deadline = Instant::now() + Duration::from_secs(1);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Starts Xvfb on a free display number it picks itself (`-displayfd`), or fails saying which
/// tool is missing. A test only gets here if `build.rs` found the tools, or under `CI=true`.
///
/// `-noreset`: by default an X server resets when its last client disconnects, and the reset
/// drops every connection still in its setup. Until the binary's window is up, each `xdotool`
/// run and each connection of ours is such a last client; a binary connecting at that moment
/// could not open the display ("cannot connect to DISPLAY").
pub fn start_xvfb() -> Xvfb {
    let hidden = std::env::var("WHITTED_NO_XVFB").is_ok_and(|v| v == "1");
    let missing: Vec<_> = ["Xvfb", "xdotool"]
        .into_iter()
        .filter(|t| hidden || !have(t))
        .collect();
    assert!(
        missing.is_empty(),
        "window tests need {}: apt-get install xvfb xdotool (without them, and without \
         CI=true, build.rs marks these tests ignored; `touch build.rs` after installing)",
        missing.join(", ")
    );
    // Depth 24: softbuffer refuses 16 and 8 bits.
    let mut child = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-noreset",
            "-screen",
            "0",
            "1280x1024x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start Xvfb");
    // Written once the server listens.
    let mut number = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut number)
        .expect("read the display number from Xvfb");
    let number: u32 = number
        .trim()
        .parse()
        .unwrap_or_else(|_| panic!("Xvfb gave no display number: {number:?}"));
    Xvfb {
        child,
        display: format!(":{number}"),
    }
}

impl Xvfb {
    /// A connection of our own, for screenshots, titles and close requests.
    pub fn connect(&self) -> RustConnection {
        x11rb::connect(Some(&self.display))
            .expect("connect to Xvfb")
            .0
    }

    /// Runs `xdotool` with `args` on this display and checks that it succeeded.
    pub fn xdotool(&self, args: &[&str]) {
        let status = Command::new("xdotool")
            .args(args)
            .env("DISPLAY", &self.display)
            .stderr(Stdio::null()) // "XGetInputFocus returned the focused window of 1": harmless
            .status()
            .expect("run xdotool");
        assert!(status.success(), "xdotool {args:?} failed");
    }

    /// Types `key` into the window (focused first: no window manager does it here).
    pub fn key(&self, window: Window, key: &str) {
        self.xdotool(&["windowfocus", &window.to_string(), "key", key]);
    }

    /// Drags with mouse `button` (1 left, 2 middle, 3 right) from `from` to `to` in `steps`
    /// moves, holding `modifier` (e.g. "shift") if given.
    pub fn drag(
        &self,
        window: Window,
        button: u32,
        modifier: Option<&str>,
        from: (i32, i32),
        to: (i32, i32),
        steps: i32,
    ) {
        let w = window.to_string();
        let (b, fx, fy) = (button.to_string(), from.0.to_string(), from.1.to_string());
        let mut args: Vec<String> = ["windowfocus", &w, "mousemove", "--window", &w, &fx, &fy]
            .map(String::from)
            .to_vec();
        if let Some(m) = modifier {
            args.extend(["keydown".into(), m.into()]);
        }
        args.extend(["mousedown".into(), b.clone()]);
        for i in 1..=steps {
            let x = from.0 + (to.0 - from.0) * i / steps;
            let y = from.1 + (to.1 - from.1) * i / steps;
            args.extend(
                ["mousemove", "--window", &w, &x.to_string(), &y.to_string()].map(String::from),
            );
        }
        args.extend(["mouseup".into(), b]);
        if let Some(m) = modifier {
            args.extend(["keyup".into(), m.into()]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        self.xdotool(&args);
    }

    /// Clicks mouse `button` over the window (4 is the wheel turned up, 5 down).
    pub fn click(&self, window: Window, button: u32, at: (i32, i32)) {
        let w = window.to_string();
        self.xdotool(&[
            "windowfocus",
            &w,
            "mousemove",
            "--window",
            &w,
            &at.0.to_string(),
            &at.1.to_string(),
            "click",
            &button.to_string(),
        ]);
    }
}

/// A test hold: while it is in place, every refinement at more than one sample per pixel of a
/// binary started with it ([`Running::start_held`]) stops once each worker has stored a line.
/// Removed by [`Self::release`] or on drop.
pub struct Hold {
    /// Holds the file; removed with it on drop.
    dir: tempfile::TempDir,
    file: PathBuf,
}

impl Hold {
    /// A hold in place.
    pub fn new() -> Self {
        let dir = tempfile::tempdir().expect("a temporary directory for the hold");
        let file = dir.path().join("hold");
        std::fs::write(&file, b"").expect("create the hold file");
        Self { dir, file }
    }

    /// Lets the held refinements go on, and the ones to come run through.
    pub fn release(&self) {
        std::fs::remove_file(&self.file).expect("remove the hold file");
    }
}

/// The binary running in a window, with its stdout lines arriving on a channel.
pub struct Running {
    child: Child,
    lines: mpsc::Receiver<String>,
    stderr: Option<std::thread::JoinHandle<String>>,
}

impl Running {
    /// Starts `whitted args` on `x`, in the working directory `dir` if given.
    pub fn start(x: &Xvfb, args: &[&str], dir: Option<&Path>) -> Self {
        let mut command = Self::command(x, args);
        if let Some(dir) = dir {
            command.current_dir(dir);
        }
        Self::spawn(command)
    }

    /// Starts `whitted args` on `x` under `hold`.
    pub fn start_held(x: &Xvfb, args: &[&str], hold: &Hold) -> Self {
        let mut command = Self::command(x, args);
        command.env("WHITTED_TEST_HOLD", &hold.file);
        Self::spawn(command)
    }

    fn command(x: &Xvfb, args: &[&str]) -> Command {
        let mut command = Command::new(env!("CARGO_BIN_EXE_whitted"));
        command
            .args(args)
            .env("DISPLAY", &x.display)
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("WHITTED_TEST_HOLD")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        command
    }

    fn spawn(mut command: Command) -> Self {
        let mut child = command.spawn().expect("run whitted");
        let stdout: ChildStdout = child.stdout.take().unwrap();
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
        let mut err = child.stderr.take().unwrap();
        let stderr = std::thread::spawn(move || {
            let mut s = String::new();
            let _ = err.read_to_string(&mut s);
            s
        });
        Self {
            child,
            lines,
            stderr: Some(stderr),
        }
    }

    /// The binary's window, waiting for it to be mapped; fails with the binary's stderr if it
    /// exits first (so that a failure to open the display says why instead of timing out).
    pub fn window(&mut self, x: &Xvfb) -> Window {
        let deadline = Instant::now() + HUNG;
        loop {
            if let Some(window) = search_window(x) {
                return window;
            }
            if let Ok(Some(status)) = self.child.try_wait() {
                let stderr = self.take_stderr();
                panic!("whitted exited ({status}) before its window appeared; stderr:\n{stderr}");
            }
            assert!(
                Instant::now() < deadline,
                "no whitted window appeared within {HUNG:?}"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The next stdout line starting with `prefix`, skipping others.
    pub fn wait_for_line(&self, prefix: &str) -> String {
        let deadline = Instant::now() + HUNG;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) if line.starts_with(prefix) => return line,
                Ok(_) => {}
                Err(_) => panic!("no '{prefix}' line on stdout within {HUNG:?}"),
            }
        }
    }

    /// Waits for the process to exit (it has been asked to).
    pub fn wait_exit(mut self) -> Exit {
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                let took = start.elapsed();
                return Exit {
                    code: status.code(),
                    took,
                    stderr: self.take_stderr(),
                    unread: self.lines.try_iter().collect(),
                };
            }
            if start.elapsed() > HUNG {
                let _ = self.child.kill();
                let _ = self.child.wait();
                panic!(
                    "whitted did not exit within {HUNG:?}; stderr:\n{}",
                    self.take_stderr()
                );
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    /// Everything the process wrote on stderr; call once it has exited.
    fn take_stderr(&mut self) -> String {
        self.stderr
            .take()
            .map(|h| h.join().unwrap_or_default())
            .unwrap_or_default()
    }
}

/// How the binary ended.
pub struct Exit {
    /// Its exit status (`None` if a signal ended it).
    pub code: Option<i32>,
    /// From the call to [`Running::wait_exit`] to the exit.
    pub took: Duration,
    /// Everything it wrote on stderr.
    pub stderr: String,
    /// The stdout lines not read yet.
    pub unread: Vec<String>,
}

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The id of a mapped window titled `whitted...`, if there is one now.
fn search_window(x: &Xvfb) -> Option<Window> {
    let out = Command::new("xdotool")
        .args(["search", "--onlyvisible", "--name", "^whitted"])
        .env("DISPLAY", &x.display)
        .output()
        .expect("run xdotool");
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines().next().and_then(|l| l.trim().parse().ok())
}

/// The window's pixels, read back from the X server.
pub fn screenshot(conn: &RustConnection, window: Window) -> Image {
    let geometry = conn.get_geometry(window).unwrap().reply().unwrap();
    let (w, h) = (geometry.width, geometry.height);
    let reply = conn
        .get_image(ImageFormat::Z_PIXMAP, window, 0, 0, w, h, !0)
        .unwrap()
        .reply()
        .unwrap();
    // Depth 24 is stored as 32 bits per pixel, B, G, R, unused (little-endian 0x00RRGGBB).
    assert_eq!(
        reply.data.len(),
        w as usize * h as usize * 4,
        "unexpected pixel format"
    );
    Image {
        width: w as u32,
        height: h as u32,
        pixels: reply
            .data
            .chunks_exact(4)
            .flat_map(|p| [p[2], p[1], p[0]])
            .collect(),
    }
}

/// The window's title (`_NET_WM_NAME`, which winit sets in UTF-8).
pub fn title(conn: &RustConnection, window: Window) -> String {
    let atom = |name: &[u8]| conn.intern_atom(false, name).unwrap().reply().unwrap().atom;
    let (name, utf8) = (atom(b"_NET_WM_NAME"), atom(b"UTF8_STRING"));
    let reply = conn
        .get_property(false, window, name, utf8, 0, 1024)
        .unwrap()
        .reply()
        .unwrap();
    if reply.value.is_empty() {
        // Fall back to the plain name.
        let reply = conn
            .get_property(false, window, AtomEnum::WM_NAME, AtomEnum::STRING, 0, 1024)
            .unwrap()
            .reply()
            .unwrap();
        return String::from_utf8_lossy(&reply.value).into_owned();
    }
    String::from_utf8_lossy(&reply.value).into_owned()
}

/// Polls the title until `done` holds; returns it and how long that took.
pub fn wait_title(
    conn: &RustConnection,
    window: Window,
    done: impl Fn(&str) -> bool,
) -> (String, Duration) {
    let start = Instant::now();
    loop {
        let t = title(conn, window);
        if done(&t) {
            return (t, start.elapsed());
        }
        if start.elapsed() > HUNG {
            panic!("hung: the title is still {t:?} after {HUNG:?}");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Polls screenshots until `done` holds for one; returns it.
pub fn wait_screenshot(
    conn: &RustConnection,
    window: Window,
    what: &str,
    done: impl Fn(&Image) -> bool,
) -> Image {
    let deadline = Instant::now() + HUNG;
    loop {
        let shot = screenshot(conn, window);
        if done(&shot) {
            return shot;
        }
        assert!(Instant::now() < deadline, "{what}: not within {HUNG:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Sends the window manager's close request, as the close button does.
pub fn send_close_request(conn: &RustConnection, window: Window) {
    let atom = |name: &[u8]| conn.intern_atom(false, name).unwrap().reply().unwrap().atom;
    let (protocols, delete) = (atom(b"WM_PROTOCOLS"), atom(b"WM_DELETE_WINDOW"));
    let event = ClientMessageEvent {
        response_type: CLIENT_MESSAGE_EVENT,
        format: 32,
        sequence: 0,
        window,
        type_: protocols,
        data: [delete, x11rb::CURRENT_TIME, 0, 0, 0].into(),
    };
    conn.send_event(false, window, EventMask::NO_EVENT, event)
        .unwrap();
    conn.flush().unwrap();
}
