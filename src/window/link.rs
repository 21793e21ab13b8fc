//! The window's link to the renderer: the scene, the [`Schedule`] of what to render next, the
//! director thread that renders it, the running task's cancel flag, and the live reload that
//! replaces the scene. It starts tasks, cancels stale ones and takes in what comes back; the
//! screen they draw on belongs to the view and is lent to each call.

use super::director::{Director, Job, JobKind};
use super::error::WindowError;
use super::event::{Event, Reload};
use super::present::Screen;
use super::preview::Preview;
use super::schedule::{Schedule, Task, TaskKind};
use super::title;
use super::watch::LiveReload;
use crate::camera::Camera;
use crate::error_chain;
use crate::math::Real;
use crate::render::{RenderError, RenderSettings, RenderStats, Stage};
use crate::scene::Scene;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use winit::event_loop::EventLoopProxy;

/// A refinement that finished for the current camera and N: all its rows are to be shown.
pub(super) struct Refined {
    pub stats: RenderStats,
    /// It was the start-up render (the scene's camera, before any input).
    pub first: bool,
}

/// What a save of the scene file does.
pub(super) enum Reloaded {
    /// The new scene is to be rendered, with its camera if the file changed the camera.
    Scene(Option<Camera>),
    /// The file did not load: the image stays and the title says why.
    Failed,
}

/// The scene, the schedule, and the threads that render and reload it.
pub(super) struct Link {
    scene: Arc<Scene>,
    proxy: EventLoopProxy<Event>,
    /// Started by [`Self::start`]; taken by [`Self::stop`].
    director: Option<Director>,
    /// What to render next; holds the settings (size, N, threads) the window renders with.
    schedule: Schedule,
    /// The adaptive threshold of full-quality frames, if any.
    adaptive: Option<Real>,
    /// The running task's cancel flag.
    cancel: Option<(u64, Arc<AtomicBool>)>,
    /// How long the last finished frame (preview or refinement) took, in seconds.
    last_frame: Option<f64>,
    reload: LiveReload,
}

impl Link {
    /// Nothing started: `scene` at `settings`, full-quality frames `adaptive` if given, the
    /// scene file `watch` reloaded on save if given, events sent through `proxy`.
    pub fn new(
        scene: Arc<Scene>,
        settings: RenderSettings,
        adaptive: Option<Real>,
        watch: Option<PathBuf>,
        proxy: EventLoopProxy<Event>,
    ) -> Self {
        Self {
            scene,
            proxy,
            director: None,
            schedule: Schedule::new(settings),
            adaptive,
            cancel: None,
            last_frame: None,
            reload: LiveReload::new(watch),
        }
    }

    /// Starts the director (on a stage built for the scene) and the watch, those not running.
    pub fn start(&mut self) -> Result<(), WindowError> {
        if self.director.is_none() {
            let stage = Stage::new(self.scene.clone(), self.schedule.settings().threads)?;
            self.director = Some(Director::start(stage, self.proxy.clone()));
        }
        self.reload.start(&self.scene, &self.proxy)
    }

    /// Cancels the running task, and stops the director and the watch.
    pub fn stop(&mut self) {
        self.cancel_running();
        if let Some(director) = self.director.take() {
            director.stop();
        }
        self.reload.stop();
    }

    /// Raises the running task's cancel flag: its workers stop within a pixel.
    pub fn cancel_running(&self) {
        if let Some((_, cancel)) = &self.cancel {
            cancel.store(true, Ordering::Relaxed);
        }
    }

    /// The scene the window renders.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// What the window renders, with the N wanted now.
    pub fn settings(&self) -> RenderSettings {
        self.schedule.settings()
    }

    /// The camera moved: the frames to come are for a new one.
    pub fn camera_changed(&mut self) {
        self.schedule.camera_changed();
    }

    /// The user chose N; returns whether it changed.
    pub fn set_n(&mut self, n: u32) -> bool {
        self.schedule.set_n(n)
    }

    /// Whether the screen shows an older camera than the current one: its preview is not in.
    pub fn behind(&self) -> bool {
        self.schedule.behind()
    }

    /// Whether nothing runs and the screen can be improved.
    pub fn wants_task(&self) -> bool {
        self.schedule.running().is_none() && !self.schedule.done()
    }

    /// Cancels what the [`Schedule`] calls stale (its lines stop reaching `screen`) and starts
    /// what it calls next, seen through `camera`, `moving` whether the camera is still moving.
    /// Before [`Self::start`] and after [`Self::stop`] nothing runs.
    pub fn schedule(
        &mut self,
        screen: &mut Screen,
        camera: &Camera,
        moving: bool,
    ) -> Result<(), WindowError> {
        if self.director.is_none() {
            return Ok(());
        }
        if let Some(stale) = self.schedule.stale() {
            if let Some((id, cancel)) = &self.cancel {
                if *id == stale.id {
                    cancel.store(true, Ordering::Relaxed);
                }
            }
            // Its rows are stale now: none more reaches the screen.
            screen.end_stream(stale.id);
        }
        match self.schedule.next(moving) {
            Some(task) => self.send(task, screen, camera),
            None => Ok(()),
        }
    }

    /// Sends `task` to the director; a refinement streams into `screen`.
    fn send(
        &mut self,
        task: Task,
        screen: &mut Screen,
        camera: &Camera,
    ) -> Result<(), WindowError> {
        let cancel = Arc::new(AtomicBool::new(false));
        let mut settings = self.schedule.settings();
        let kind = match task.kind {
            TaskKind::Preview { scale } => JobKind::Preview { scale },
            TaskKind::Refine { samples, first } => {
                settings.n = samples;
                JobKind::Refine {
                    frame: screen.stream(task.id),
                    progress: first,
                    // The 1×1 step has nothing to adapt.
                    adaptive: self.adaptive.filter(|_| samples > 1),
                }
            }
        };
        let job = Job {
            id: task.id,
            scene: self.scene.clone(),
            camera: camera.clone(),
            settings,
            cancel: cancel.clone(),
            kind,
        };
        self.cancel = Some((task.id, cancel));
        // The director only stops when we hang up, or if it panicked: then nothing renders, and
        // the event loop ends with the error.
        if self.director.as_ref().is_some_and(|d| d.send(job)) {
            Ok(())
        } else {
            Err(WindowError::System("the render thread stopped".into()))
        }
    }

    /// Preview `id` ended with `result`; returns whether it is now on `screen`.
    pub fn preview_done(
        &mut self,
        id: u64,
        result: Result<Preview, RenderError>,
        screen: &mut Screen,
    ) -> Result<bool, WindowError> {
        match result {
            Ok(preview) => {
                let timing = Some((preview.scale, preview.stats.seconds));
                let shown = self.schedule.preview_done(id, timing);
                if shown {
                    self.last_frame = Some(preview.stats.seconds);
                    screen.show(preview.pixels);
                }
                Ok(shown)
            }
            Err(RenderError::Cancelled) => {
                self.schedule.preview_done(id, None);
                Ok(false)
            }
            Err(e) => Err(e.into()),
        }
    }

    /// Refinement `id` ended with `result`; returns it if it finished and is to be shown whole
    /// on `screen`.
    pub fn refine_done(
        &mut self,
        id: u64,
        result: Result<RenderStats, RenderError>,
        screen: &mut Screen,
    ) -> Result<Option<Refined>, WindowError> {
        // Every row of a finished refinement is in: take them all now, before the next level
        // replaces the stream (nothing is copied if it is stale).
        self.absorb(screen);
        let first = matches!(
            self.schedule.running(),
            Some(Task { id: running, kind: TaskKind::Refine { first: true, .. }, .. }) if running == id
        );
        let refined = match result {
            Ok(stats) => self.schedule.refine_done(id, true).then(|| {
                self.last_frame = Some(stats.seconds);
                Refined { stats, first }
            }),
            Err(RenderError::Cancelled) => {
                self.schedule.refine_done(id, false);
                None
            }
            Err(e) => return Err(e.into()),
        };
        screen.end_stream(id);
        Ok(refined)
    }

    /// Copies the stream's newly finished rows into `screen`, if they may be shown.
    pub fn absorb(&self, screen: &mut Screen) {
        screen.absorb(|id| self.schedule.shows_rows_of(id));
    }

    /// The scene file was saved: renders what it now says, or keeps the last good image and
    /// says why it did not load.
    pub fn reloaded(&mut self, reload: Reload) -> Reloaded {
        match reload.result {
            Ok(scene) => {
                // A camera the file did not change stays where the user moved it.
                let camera = (scene.camera != self.scene.camera).then(|| scene.camera.clone());
                self.scene = scene;
                self.schedule.camera_changed();
                self.reload.loaded(reload.changed, self.schedule.camera());
                Reloaded::Scene(camera)
            }
            Err(e) => {
                self.reload.failed(error_chain::chain(&e));
                Reloaded::Failed
            }
        }
    }

    /// The screen was presented: a reloaded scene's first frame may have reached it.
    pub fn presented(&mut self) {
        self.reload.presented(self.schedule.shown_camera());
    }

    /// The window's title, with `percent` of the streaming refinement's rows on screen.
    pub fn title(&self, percent: u64, scene: Option<&str>) -> String {
        match self.reload.error() {
            // The error names the file already.
            Some(error) => format!("whitted: {error}"),
            None => title::title(
                &self.schedule,
                percent,
                self.adaptive.is_some(),
                self.last_frame,
                scene,
            ),
        }
    }
}
