//! Live reload: the scene file is watched while the window is open, and every save is loaded
//! again on a thread of its own and handed to the event loop, which re-renders it (preview
//! first) or, for a file that fails to load, keeps the last good image and shows the error.
//!
//! The directory is watched, not the file: editors that save by writing a new file and
//! renaming it over the old one (vim, VS Code) replace the file's inode, and a watch on the file
//! itself would see only the first save.

use super::error::WindowError;
use super::event::{Event, Reload};
use crate::scene::load_file;
use notify::{EventKind, RecursiveMode, Watcher};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use winit::event_loop::EventLoopProxy;

/// How long a save must have been quiet before the file is read: an editor's save is several
/// events (truncate, write, rename, attributes), and reading between them would load half a
/// file. Short against the 100 ms a user notices.
const QUIET: Duration = Duration::from_millis(15);

/// Live reload as the window keeps it: the file to watch, its watch once started, why the last
/// save did not load, and the reloaded scene on its way to the screen.
pub(super) struct LiveReload {
    path: Option<PathBuf>,
    watch: Option<SceneWatch>,
    /// Why the last save of the scene file did not load, until a save loads.
    error: Option<String>,
    /// A reloaded scene on its way to the screen: when its save was seen, and the camera count
    /// ([`Schedule::camera`](super::schedule::Schedule::camera)) its first frame reaches.
    pending: Option<(Instant, u64)>,
}

impl LiveReload {
    /// Reloads `path` on save once started; `None` reloads nothing.
    pub fn new(path: Option<PathBuf>) -> Self {
        Self {
            path,
            watch: None,
            error: None,
            pending: None,
        }
    }

    /// Starts watching the file, if there is one and the watch is not running yet.
    pub fn start(&mut self, proxy: &EventLoopProxy<Event>) -> Result<(), WindowError> {
        if let (None, Some(path)) = (&self.watch, &self.path) {
            self.watch = Some(watch(path, proxy.clone())?);
        }
        Ok(())
    }

    /// Stops the watch and its thread.
    pub fn stop(&mut self) {
        drop(self.watch.take());
    }

    /// A save loaded, seen at `changed`; its first frame is that of camera count `camera`.
    pub fn loaded(&mut self, changed: Instant, camera: u64) {
        self.error = None;
        self.pending = Some((changed, camera));
    }

    /// A save did not load, for `message`: said on stderr, and kept for the title.
    pub fn failed(&mut self, message: String) {
        eprintln!("whitted: {message}");
        self.error = Some(message);
    }

    /// Why the last save did not load, until a save loads.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The screen now shows camera count `shown`: if that is a reloaded scene's first frame,
    /// says on stderr how long after the save it got there.
    pub fn presented(&mut self, shown: u64) {
        let Some((changed, camera)) = self.pending else {
            return;
        };
        if shown >= camera {
            self.pending = None;
            let path = self.path.as_deref().unwrap_or(Path::new("?"));
            eprintln!(
                "reloaded {}: on screen {:.0} ms after the save",
                path.display(),
                changed.elapsed().as_secs_f64() * 1000.0
            );
        }
    }
}

/// The watch on a scene file; dropping it stops the watch and its thread.
struct SceneWatch {
    /// Dropped first: it hangs up the channel, which ends the thread.
    watcher: Option<notify::RecommendedWatcher>,
    thread: Option<JoinHandle<()>>,
}

impl Drop for SceneWatch {
    fn drop(&mut self) {
        drop(self.watcher.take());
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Watches `path` and sends [`Event::Reloaded`] through `proxy` after each save.
fn watch(path: &Path, proxy: EventLoopProxy<Event>) -> Result<SceneWatch, WindowError> {
    let cannot = |e: &dyn std::fmt::Display| {
        WindowError::System(format!("cannot watch {} for changes: {e}", path.display()))
    };
    let name: OsString = path
        .file_name()
        .ok_or_else(|| cannot(&"no file name"))?
        .into();
    // The directory as given (relative paths stay relative to the working directory, which
    // the program does not change).
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let (tx, rx) = mpsc::channel::<notify::Result<notify::Event>>();
    let mut watcher = notify::recommended_watcher(tx).map_err(|e| cannot(&e))?;
    watcher
        .watch(&dir, RecursiveMode::NonRecursive)
        .map_err(|e| cannot(&e))?;
    let path = path.to_path_buf();
    let thread = std::thread::Builder::new()
        .name("whitted-watch".into())
        .spawn(move || reload_on_save(&path, &name, rx, proxy))
        .map_err(|e| cannot(&e))?;
    Ok(SceneWatch {
        watcher: Some(watcher),
        thread: Some(thread),
    })
}

/// Whether `event` may have changed the file called `name`: its contents written, or a file
/// created or renamed to that name.
fn touches(event: &notify::Event, name: &OsString) -> bool {
    let changes = matches!(
        event.kind,
        EventKind::Create(_) | EventKind::Modify(_) | EventKind::Any
    );
    changes && event.paths.iter().any(|p| p.file_name() == Some(name))
}

/// The watch thread: waits for a change to the file, lets the save go quiet, loads the file
/// and sends it on, until the watch or the event loop is gone.
fn reload_on_save(
    path: &Path,
    name: &OsString,
    events: mpsc::Receiver<notify::Result<notify::Event>>,
    proxy: EventLoopProxy<Event>,
) {
    loop {
        // Wait for a change to our file.
        let changed = loop {
            match events.recv() {
                Ok(Ok(event)) if touches(&event, name) => break Instant::now(),
                Ok(_) => {}
                Err(_) => return, // the watcher is gone
            }
        };
        // Then for the save to be over.
        loop {
            match events.recv_timeout(QUIET) {
                Ok(_) => {}
                Err(mpsc::RecvTimeoutError::Timeout) => break,
                Err(mpsc::RecvTimeoutError::Disconnected) => return,
            }
        }
        if !path.exists() {
            continue; // removed, or between a rename's two halves: the next event loads it
        }
        let result = load_file(path).map(Arc::new);
        if proxy
            .send_event(Event::Reloaded(Reload { result, changed }))
            .is_err()
        {
            return; // the window is closed
        }
    }
}
