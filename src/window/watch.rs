//! Live reload: the scene file and the files it loads (meshes, textures: [`Scene::sources`])
//! are watched while the window is open, and every save of one of them loads the scene again
//! on a thread of its own and hands it to the event loop, which re-renders it (preview first)
//! or, for a file that fails to load, keeps the last good image and shows the error.
//!
//! Directories are watched, not files: editors that save by writing a new file and renaming it
//! over the old one (vim, VS Code) replace the file's inode, and a watch on the file itself
//! would see only the first save. Each directory that holds a watched file is watched, not
//! recursively, and events are filtered to the watched files: a neighbour written every few
//! milliseconds (a log beside the scene) neither triggers a reload nor delays one. After each
//! reload the watched files are those the scene now reads.
//!
//! The thread is never waited for: the window closes at once even while a large mesh loads.
//! A load that ends after the window is gone is dropped.

use super::error::WindowError;
use super::event::{Event, Reload};
use crate::scene::{files_named, load_file, Scene};
use notify::{EventKind, RecursiveMode, Watcher};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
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

    /// Starts watching the file and those `scene` was read from, if there is a file and the
    /// watch is not running yet.
    pub fn start(
        &mut self,
        scene: &Scene,
        proxy: &EventLoopProxy<Event>,
    ) -> Result<(), WindowError> {
        if let (None, Some(path)) = (&self.watch, &self.path) {
            self.watch = Some(watch(path, &scene.sources, proxy.clone())?);
        }
        Ok(())
    }

    /// Stops the watch; its thread is not waited for (see [`SceneWatch`]).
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

/// What the watch thread receives: the watcher's events, or the word to stop.
enum Message {
    Changed(notify::Result<notify::Event>),
    Stop,
}

/// The watch on a scene's files. Dropping it stops the watch without waiting: the thread, if
/// it is loading a scene, drops it when the load ends and sends nothing more.
struct SceneWatch {
    stop: mpsc::Sender<Message>,
    stopped: Arc<AtomicBool>,
}

impl Drop for SceneWatch {
    fn drop(&mut self) {
        // The flag for a thread inside a load, the message for one waiting on the channel.
        self.stopped.store(true, Ordering::Relaxed);
        let _ = self.stop.send(Message::Stop);
    }
}

/// Watches the scene file `path` and the files it was read from, `sources`, and sends
/// [`Event::Reloaded`] through `proxy` after each save of one of them.
fn watch(
    path: &Path,
    sources: &[PathBuf],
    proxy: EventLoopProxy<Event>,
) -> Result<SceneWatch, WindowError> {
    let cannot = |e: &dyn std::fmt::Display| {
        WindowError::System(format!("cannot watch {} for changes: {e}", path.display()))
    };
    let scene_file = resolve(path).ok_or_else(|| cannot(&"no file name"))?;
    let (tx, rx) = mpsc::channel();
    let events = tx.clone();
    let watcher = notify::recommended_watcher(move |event| {
        let _ = events.send(Message::Changed(event));
    })
    .map_err(|e| cannot(&e))?;
    let mut watch = Watch {
        watcher,
        files: BTreeSet::new(),
        dirs: BTreeSet::new(),
    };
    // The scene's own directory must be watched; one of a mesh or texture that cannot be is
    // said on stderr, and the scene file still reloads.
    watch
        .watcher
        .watch(dir_of(&scene_file), RecursiveMode::NonRecursive)
        .map_err(|e| cannot(&e))?;
    watch.dirs.insert(dir_of(&scene_file).to_owned());
    watch.update(std::iter::once(path).chain(sources.iter().map(PathBuf::as_path)));
    let stopped = Arc::new(AtomicBool::new(false));
    let thread_stopped = stopped.clone();
    let path = path.to_path_buf();
    std::thread::Builder::new()
        .name("whitted-watch".into())
        .spawn(move || reload_on_save(&path, watch, rx, &thread_stopped, proxy))
        .map_err(|e| cannot(&e))?;
    Ok(SceneWatch { stop: tx, stopped })
}

/// The watcher and what it watches.
struct Watch {
    watcher: notify::RecommendedWatcher,
    /// The watched files, as [`resolve`] spells them (event paths are spelled so too).
    files: BTreeSet<PathBuf>,
    /// Their directories, each watched once.
    dirs: BTreeSet<PathBuf>,
}

impl Watch {
    /// Watches `files` from now on, and only them: the directories no longer needed are
    /// dropped, new ones watched.
    fn update<'a>(&mut self, files: impl IntoIterator<Item = &'a Path>) {
        self.files = files.into_iter().filter_map(resolve).collect();
        let dirs = directories(&self.files);
        for gone in self.dirs.difference(&dirs) {
            let _ = self.watcher.unwatch(gone);
        }
        let mut watched = BTreeSet::new();
        for dir in dirs {
            if self.dirs.contains(&dir) {
                watched.insert(dir);
                continue;
            }
            match self.watcher.watch(&dir, RecursiveMode::NonRecursive) {
                Ok(()) => {
                    watched.insert(dir);
                }
                Err(e) => eprintln!("whitted: cannot watch {} for changes: {e}", dir.display()),
            }
        }
        self.dirs = watched;
    }
}

/// `file` as the watch matches it: its directory made absolute and canonical (so that
/// `meshes/../a.obj` and `a.obj` are one file, and event paths, which the watcher reports under
/// the directory as watched, compare equal), joined with its name. `None` for a path without
/// a file name.
fn resolve(file: &Path) -> Option<PathBuf> {
    let name = file.file_name()?;
    let dir = match file.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    // A directory that does not exist (yet) keeps its spelling: watching it fails, and says so.
    let dir = std::fs::canonicalize(dir)
        .or_else(|_| std::path::absolute(dir))
        .unwrap_or_else(|_| dir.to_owned());
    Some(dir.join(name))
}

/// The directory of a [`resolve`]d file.
fn dir_of(file: &Path) -> &Path {
    file.parent().unwrap_or(Path::new("/"))
}

/// The directories that hold `files`, each once.
fn directories(files: &BTreeSet<PathBuf>) -> BTreeSet<PathBuf> {
    files.iter().map(|f| dir_of(f).to_owned()).collect()
}

/// Whether `event` may have changed one of `files` ([`resolve`]d): its contents written, or a
/// file created or renamed to that name. Events on other files in the same directories do not.
fn touches(event: &notify::Event, files: &BTreeSet<PathBuf>) -> bool {
    let changes = matches!(
        event.kind,
        EventKind::Create(_) | EventKind::Modify(_) | EventKind::Any
    );
    changes && event.paths.iter().any(|p| files.contains(p))
}

/// When a save is over: [`QUIET`] after the last event that touched a watched file. Events on
/// other files neither start nor extend the wait.
#[derive(Debug, Default)]
struct Settle {
    /// When the first event of the save was seen, and the last.
    save: Option<(Instant, Instant)>,
}

impl Settle {
    /// Takes in `event`, seen at `now`.
    fn see(&mut self, event: &notify::Event, files: &BTreeSet<PathBuf>, now: Instant) {
        if touches(event, files) {
            let first = self.save.map_or(now, |(first, _)| first);
            self.save = Some((first, now));
        }
    }

    /// When to load, if a save was seen.
    fn due(&self) -> Option<Instant> {
        self.save.map(|(_, last)| last + QUIET)
    }

    /// The save is loaded: returns when its first event was seen, and waits for the next.
    fn take(&mut self) -> Option<Instant> {
        self.save.take().map(|(first, _)| first)
    }
}

/// The watch thread: waits for a change to a watched file, lets the save go quiet, loads the
/// scene and sends it on, then watches the files it now reads, until the watch is stopped or
/// the event loop is gone.
fn reload_on_save(
    path: &Path,
    mut watch: Watch,
    messages: mpsc::Receiver<Message>,
    stopped: &AtomicBool,
    proxy: EventLoopProxy<Event>,
) {
    let mut settle = Settle::default();
    loop {
        let message = match settle.due() {
            None => messages
                .recv()
                .map_err(|_| mpsc::RecvTimeoutError::Disconnected),
            Some(due) => messages.recv_timeout(due.saturating_duration_since(Instant::now())),
        };
        match message {
            Ok(Message::Changed(Ok(event))) => settle.see(&event, &watch.files, Instant::now()),
            Ok(Message::Changed(Err(_))) => {}
            Ok(Message::Stop) | Err(mpsc::RecvTimeoutError::Disconnected) => return,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                let Some(changed) = settle.take() else {
                    continue;
                };
                if !path.exists() {
                    continue; // removed, or between a rename's two halves: the next event loads it
                }
                let result = load_file(path).map(Arc::new);
                if stopped.load(Ordering::Relaxed) {
                    return; // the window closed during the load
                }
                match &result {
                    Ok(scene) => watch.update(scene.sources.iter().map(PathBuf::as_path)),
                    // Those it names too: a mesh it names and that is missing yet loads it
                    // once saved.
                    Err(_) => {
                        let mut files = watch.files.clone();
                        files.extend(files_named(path).iter().filter_map(|f| resolve(f)));
                        watch.update(files.iter().map(PathBuf::as_path));
                    }
                }
                if proxy
                    .send_event(Event::Reloaded(Reload { result, changed }))
                    .is_err()
                {
                    return; // the window is closed
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use notify::event::{CreateKind, DataChange, ModifyKind, RemoveKind, RenameMode};

    fn event(kind: EventKind, paths: &[&str]) -> notify::Event {
        let mut event = notify::Event::new(kind);
        for p in paths {
            event = event.add_path(PathBuf::from(p));
        }
        event
    }

    fn written(path: &str) -> notify::Event {
        event(
            EventKind::Modify(ModifyKind::Data(DataChange::Content)),
            &[path],
        )
    }

    fn files(paths: &[&str]) -> BTreeSet<PathBuf> {
        paths.iter().map(PathBuf::from).collect()
    }

    #[test]
    fn only_changes_to_the_watched_files_count() {
        let watched = files(&["/s/scene.ron", "/m/bunny.obj", "/s/wood.png"]);
        assert!(touches(&written("/s/scene.ron"), &watched));
        assert!(touches(&written("/m/bunny.obj"), &watched));
        assert!(touches(&written("/s/wood.png"), &watched));
        // A save by rename: the new name counts, whichever half of the rename says it.
        let rename = |mode, paths: &[&str]| event(EventKind::Modify(ModifyKind::Name(mode)), paths);
        assert!(touches(
            &rename(RenameMode::Both, &["/s/scene.ron.swp", "/s/scene.ron"]),
            &watched
        ));
        assert!(touches(
            &rename(RenameMode::To, &["/m/bunny.obj"]),
            &watched
        ));
        assert!(touches(
            &event(EventKind::Create(CreateKind::File), &["/s/scene.ron"]),
            &watched
        ));
        // Neighbours in the same directories do not, nor a file of the same name elsewhere.
        for neighbour in [
            "/s/log.txt",
            "/s/scene.ron.swp",
            "/m/scene.ron",
            "/s/bunny.obj",
            "/s",
        ] {
            assert!(!touches(&written(neighbour), &watched), "{neighbour}");
        }
        // A removal is no save (the rename that follows is), nor is reading the file.
        assert!(!touches(
            &event(EventKind::Remove(RemoveKind::File), &["/s/scene.ron"]),
            &watched
        ));
        assert!(!touches(
            &event(
                EventKind::Access(notify::event::AccessKind::Any),
                &["/s/scene.ron"]
            ),
            &watched
        ));
    }

    #[test]
    fn a_busy_neighbour_neither_starts_nor_delays_a_reload() {
        let watched = files(&["/s/scene.ron"]);
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        let mut settle = Settle::default();
        // A log written every 5 ms: nothing to load.
        for ms in (0..100).step_by(5) {
            settle.see(&written("/s/log.txt"), &watched, at(ms));
        }
        assert_eq!(settle.due(), None);
        // A save in three events, the log still going: due QUIET after the save's last event.
        for (ms, path) in [
            (100, "/s/scene.ron"),
            (102, "/s/log.txt"),
            (104, "/s/scene.ron"),
        ] {
            settle.see(&written(path), &watched, at(ms));
        }
        for ms in (105..300).step_by(5) {
            settle.see(&written("/s/log.txt"), &watched, at(ms));
        }
        assert_eq!(settle.due(), Some(at(104) + QUIET));
        // The reload's change is the save's first event, and then nothing is due.
        assert_eq!(settle.take(), Some(at(100)));
        assert_eq!(settle.due(), None);
    }

    #[test]
    fn files_are_matched_by_canonical_directory_and_name() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("meshes")).unwrap();
        let canonical = dir.path().canonicalize().unwrap();
        let direct = resolve(&dir.path().join("a.obj")).unwrap();
        assert_eq!(direct, canonical.join("a.obj"));
        assert_eq!(
            resolve(&dir.path().join("meshes/../a.obj")),
            Some(direct.clone())
        );
        // The file itself need not exist (a mesh not saved yet).
        assert_eq!(
            resolve(&dir.path().join("meshes/b.obj")),
            Some(canonical.join("meshes/b.obj"))
        );
        let watched: BTreeSet<_> = [direct, canonical.join("meshes/b.obj")].into();
        assert_eq!(
            directories(&watched),
            [canonical.clone(), canonical.join("meshes")].into()
        );
        assert_eq!(resolve(Path::new("/")), None);
    }
}
