//! The winit application: the window and its surface (made in `resumed`, dropped in
//! `suspended`), mouse and key input moving the camera, the title, and the glue that sends the
//! [`Schedule`]'s tasks to the director and presents what comes back.

use super::controls::{
    wheel_notches, Command, Drag, Flight, Fly, DOLLY_PER_NOTCH, FLY_SPEED, KEY_HELP,
    ORBIT_PER_PIXEL, SETTLE, TAP,
};
use super::director::{Director, Event, Job, JobKind};
use super::error::WindowError;
use super::orbit::{self, Rig};
use super::present::{Screen, FRAME_INTERVAL};
use super::preview::Preview;
use super::schedule::{Schedule, Task, TaskKind};
use super::snapshot;
use super::title;
use super::watch::{self, Reload, SceneWatch};
use super::Options;
use crate::error_chain;
use crate::math::Real;
use crate::math::Vec3;
use crate::render::{RenderError, RenderSettings, RenderStats, Stage};
use crate::scene::Scene;
use crate::stats::RayCounts;
use crate::visibility::{Linear, Visibility};
use std::num::NonZeroU32;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoopProxy};
use winit::keyboard::PhysicalKey;
use winit::window::{Window, WindowId};

/// The window's state on the event-loop thread; `F` runs once the first render is presented.
pub(super) struct App<F> {
    scene: Arc<Scene>,
    proxy: EventLoopProxy<Event>,
    /// Started on the first `resumed`; taken at shut-down.
    director: Option<Director>,
    window: Option<Rc<Window>>,
    surface: Option<softbuffer::Surface<Rc<Window>, Rc<Window>>>,

    rig: Rig,
    /// What to render next; holds the settings (size, N, threads) the window renders with.
    schedule: Schedule,
    /// The adaptive threshold of full-quality frames, if any.
    adaptive: Option<Real>,
    /// The scene file to reload on save, and its watch once started.
    watch_path: Option<PathBuf>,
    watch: Option<SceneWatch>,
    /// Why the last save of the scene file did not load, until a save loads.
    reload_error: Option<String>,
    /// A reloaded scene on its way to the screen: when its save was seen, and the schedule's
    /// camera count that its first frame reaches.
    reloading: Option<(Instant, u64)>,
    /// The running task's cancel flag.
    cancel: Option<(u64, Arc<AtomicBool>)>,
    screen: Screen,
    /// The pending redraw is ours: only dirty rows need sending. Any other redraw (expose,
    /// resize) sends the whole window.
    partial_redraw: bool,
    last_present: Instant,
    title: String,
    /// How long the last finished frame (preview or refinement) took, in seconds.
    last_frame: Option<f64>,

    cursor: Option<PhysicalPosition<f64>>,
    drag: Option<Drag>,
    shift: bool,
    flight: Flight,
    /// When the camera last moved.
    last_move: Option<Instant>,
    /// PNG writers started by P, joined at exit so that no file is left half-written.
    saves: Vec<JoinHandle<()>>,

    /// The first render's statistics, to announce once its last row is presented.
    announce: Option<RenderStats>,
    first_stats: Option<RenderStats>,
    on_finished: F,
    error: Option<WindowError>,
}

impl<F: FnMut(&RenderStats)> App<F> {
    /// The window's state before the loop runs: nothing rendered, `scene`'s camera, `settings`.
    pub fn new(
        scene: Arc<Scene>,
        settings: RenderSettings,
        options: Options,
        proxy: EventLoopProxy<Event>,
        on_finished: F,
    ) -> Self {
        Self {
            rig: Rig::new(scene.camera.clone()),
            scene,
            proxy,
            director: None,
            window: None,
            surface: None,
            schedule: Schedule::new(settings),
            adaptive: options.adaptive,
            watch_path: options.watch,
            watch: None,
            reload_error: None,
            reloading: None,
            cancel: None,
            screen: Screen::new(settings.width, settings.height, options.order),
            partial_redraw: false,
            last_present: Instant::now(),
            title: String::new(),
            last_frame: None,
            cursor: None,
            drag: None,
            shift: false,
            flight: Flight::new(),
            last_move: None,
            saves: Vec::new(),
            announce: None,
            first_stats: None,
            on_finished,
            error: None,
        }
    }

    /// Stops the workers, the director and the snapshot writers, whatever ended the loop.
    /// Returns the first render's statistics if it was presented, or the error that ended it.
    pub fn shut_down(mut self) -> Result<Option<RenderStats>, WindowError> {
        self.cancel_running();
        if let Some(director) = self.director.take() {
            director.stop();
        }
        for save in self.saves.drain(..) {
            let _ = save.join();
        }
        drop(self.watch.take());
        match self.error.take() {
            Some(error) => Err(error),
            None => Ok(self.first_stats.take()),
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, error: WindowError) {
        self.error.get_or_insert(error);
        self.quit(event_loop);
    }

    fn quit(&mut self, event_loop: &ActiveEventLoop) {
        // Stop the workers now, not when the loop has wound down.
        self.cancel_running();
        event_loop.exit();
    }

    fn cancel_running(&self) {
        if let Some((_, cancel)) = &self.cancel {
            cancel.store(true, Ordering::Relaxed);
        }
    }

    fn request_redraw(&mut self) {
        if let Some(window) = &self.window {
            self.partial_redraw = true;
            window.request_redraw();
        }
    }

    fn start_director(&mut self, event_loop: &ActiveEventLoop) {
        if self.director.is_none() {
            let threads = self.schedule.settings().threads;
            match Stage::new(self.scene.clone(), threads) {
                Ok(stage) => self.director = Some(Director::start(stage, self.proxy.clone())),
                Err(e) => self.fail(event_loop, e.into()),
            }
        }
    }

    fn start_watch(&mut self, event_loop: &ActiveEventLoop) {
        if let (None, Some(path)) = (&self.watch, &self.watch_path) {
            match watch::watch(path, self.proxy.clone()) {
                Ok(watch) => self.watch = Some(watch),
                Err(e) => self.fail(event_loop, e),
            }
        }
    }

    /// The watched scene file was saved: render what it now says, or keep the last good image
    /// and say why it did not load.
    fn reloaded(&mut self, reload: Reload) {
        match reload.result {
            Ok(scene) => {
                // A camera the file did not change stays where the user moved it.
                if scene.camera != self.scene.camera {
                    self.rig.rehome(scene.camera.clone());
                }
                self.scene = scene;
                self.reload_error = None;
                self.camera_changed();
                self.reloading = Some((reload.changed, self.schedule.camera()));
            }
            Err(e) => {
                let message = error_chain::chain(&e);
                eprintln!("whitted: {message}");
                self.reload_error = Some(message);
                self.update_title();
            }
        }
    }

    /// The camera moved: a new frame for it.
    fn camera_changed(&mut self) {
        self.last_move = Some(Instant::now());
        self.schedule.camera_changed();
        self.schedule();
    }

    /// Whether the camera is still moving: a key is held, or it moved within [`SETTLE`].
    fn moving(&self) -> bool {
        self.flight.flying() || self.last_move.is_some_and(|t| t.elapsed() < SETTLE)
    }

    /// Cancels what [`Schedule`] calls stale and starts what it calls next.
    fn schedule(&mut self) {
        if self.director.is_none() {
            return; // not resumed yet, or shutting down
        }
        if let Some(stale) = self.schedule.stale() {
            if let Some((id, cancel)) = &self.cancel {
                if *id == stale.id {
                    cancel.store(true, Ordering::Relaxed);
                }
            }
            // Its rows are stale now: none more reaches the screen.
            self.screen.end_stream(stale.id);
        }
        if let Some(task) = self.schedule.next(self.moving()) {
            self.start(task);
        }
        self.update_title();
    }

    fn start(&mut self, task: Task) {
        let cancel = Arc::new(AtomicBool::new(false));
        let mut settings = self.schedule.settings();
        let kind = match task.kind {
            TaskKind::Preview { scale } => JobKind::Preview { scale },
            TaskKind::Refine { samples, first } => {
                settings.samples = samples;
                JobKind::Refine {
                    frame: self.screen.stream(task.id),
                    progress: first,
                    // The 1×1 step has nothing to adapt.
                    adaptive: self.adaptive.filter(|_| samples > 1),
                }
            }
        };
        let job = Job {
            id: task.id,
            scene: self.scene.clone(),
            camera: self.rig.camera().clone(),
            settings,
            cancel: cancel.clone(),
            kind,
        };
        self.cancel = Some((task.id, cancel));
        // The director only stops when we hang up, or if it panicked: then nothing renders, and
        // `about_to_wait` ends the loop with the error.
        if self
            .director
            .as_ref()
            .is_none_or(|director| !director.send(job))
        {
            self.error
                .get_or_insert(WindowError::System("the render thread stopped".into()));
        }
    }

    fn preview_done(
        &mut self,
        event_loop: &ActiveEventLoop,
        id: u64,
        result: Result<Preview, RenderError>,
    ) {
        match result {
            Ok(preview) => {
                let timing = Some((preview.scale, preview.stats.seconds));
                if self.schedule.preview_done(id, timing) {
                    self.last_frame = Some(preview.stats.seconds);
                    self.screen.show(preview.pixels);
                    self.request_redraw();
                }
            }
            Err(RenderError::Cancelled) => {
                self.schedule.preview_done(id, None);
            }
            Err(e) => return self.fail(event_loop, e.into()),
        }
        self.schedule();
    }

    fn refine_done(
        &mut self,
        event_loop: &ActiveEventLoop,
        id: u64,
        result: Result<RenderStats, RenderError>,
    ) {
        // Every row of a finished refinement is in: take them all now, before the next level
        // replaces the stream (nothing is copied if it is stale).
        self.absorb_stream();
        let first = matches!(
            self.schedule.running(),
            Some(Task { id: running, kind: TaskKind::Refine { first: true, .. }, .. }) if running == id
        );
        match result {
            Ok(stats) => {
                if self.schedule.refine_done(id, true) {
                    self.last_frame = Some(stats.seconds);
                    if first {
                        self.announce = Some(stats);
                    }
                    self.request_redraw();
                }
            }
            Err(RenderError::Cancelled) => {
                self.schedule.refine_done(id, false);
            }
            Err(e) => return self.fail(event_loop, e.into()),
        }
        self.screen.end_stream(id);
        self.schedule();
    }

    /// Copies the stream's newly finished rows into the display, if it may be shown.
    fn absorb_stream(&mut self) {
        let schedule = &self.schedule;
        self.screen.absorb(|id| schedule.shows_rows_of(id));
    }

    fn draw(&mut self, event_loop: &ActiveEventLoop) {
        self.absorb_stream();
        let partial = std::mem::take(&mut self.partial_redraw);
        let (Some(window), Some(surface)) = (&self.window, &mut self.surface) else {
            return;
        };
        let size = window.inner_size();
        let (Some(w), Some(h)) = (NonZeroU32::new(size.width), NonZeroU32::new(size.height)) else {
            return; // minimised
        };
        if let Err(e) = self.screen.present(surface, w, h, partial) {
            return self.fail(event_loop, WindowError::System(e.to_string()));
        }
        self.last_present = Instant::now();
        if let Some((changed, camera)) = self.reloading {
            if self.schedule.shown_camera() >= camera {
                self.reloading = None;
                let path = self.watch_path.as_deref().unwrap_or(Path::new("?"));
                eprintln!(
                    "reloaded {}: on screen {:.0} ms after the save",
                    path.display(),
                    changed.elapsed().as_secs_f64() * 1000.0
                );
            }
        }
        if let Some(stats) = self.announce.take() {
            self.first_stats = Some(stats);
            (self.on_finished)(&stats);
        }
        self.update_title();
    }

    fn update_title(&mut self) {
        let title = match &self.reload_error {
            Some(error) => format!("whitted: {error}"),
            None => title::title(
                &self.schedule,
                self.screen.percent(),
                self.adaptive.is_some(),
                self.last_frame,
            ),
        };
        if title != self.title {
            if let Some(window) = &self.window {
                window.set_title(&title);
            }
            self.title = title;
        }
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, event: KeyEvent) {
        let pressed = event.state == ElementState::Pressed;
        if let PhysicalKey::Code(code) = event.physical_key {
            if let Some(fly) = Fly::from_key(code) {
                if pressed && self.flight.press(fly) {
                    // A tap moves too, however short; holding continues in `about_to_wait`.
                    self.fly(fly.axes(), TAP);
                } else if !pressed && self.flight.release(fly) {
                    // Released: the camera may now refine.
                    self.schedule();
                }
                return;
            }
        }
        if !pressed || event.repeat {
            return;
        }
        match Command::from_key(&event.logical_key) {
            Some(Command::Quit) => self.quit(event_loop),
            Some(Command::Help) => println!("{KEY_HELP}"),
            Some(Command::Reset) if self.rig.reset() => self.camera_changed(),
            Some(Command::Save) => self.save(),
            Some(Command::Samples(n)) if self.schedule.set_samples(n) => self.schedule(),
            _ => {}
        }
    }

    /// Moves the camera along (forward, right, up) for `time` of flying.
    fn fly(&mut self, (forward, right, up): (Real, Real, Real), time: Duration) {
        let step = FLY_SPEED * orbit::distance(self.rig.home()) * time.as_secs_f64() as Real;
        if self.rig.walk(forward * step, right * step, up * step) {
            self.camera_changed();
        }
    }

    /// The scene point under the cursor: the nearest hit of the ray through the centre of the
    /// image pixel there, seen by the current camera. `None` over the sky, outside the image,
    /// or without a cursor.
    fn point_under_cursor(&self) -> Option<Vec3> {
        let cursor = self.cursor?;
        let settings = self.schedule.settings();
        let (x, y) = (cursor.x.floor(), cursor.y.floor());
        if !(0.0..settings.width as f64).contains(&x) || !(0.0..settings.height as f64).contains(&y)
        {
            return None;
        }
        let projection = self
            .rig
            .camera()
            .projection(settings.width, settings.height);
        let ray = projection.ray(x as Real + 0.5, y as Real + 0.5);
        let mut counts = RayCounts::default();
        Linear
            .nearest_hit(&self.scene, &ray, &mut counts)
            .map(|hit| hit.point)
    }

    /// Saves the image on screen as a PNG in the working directory.
    fn save(&mut self) {
        self.absorb_stream();
        let what = self.title.trim_start_matches("whitted: ").to_string();
        self.saves.push(snapshot::save(self.screen.image(), what));
    }
}

impl<F: FnMut(&RenderStats)> ApplicationHandler<Event> for App<F> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none() {
            let settings = self.schedule.settings();
            let attributes = Window::default_attributes()
                .with_title("whitted")
                .with_inner_size(PhysicalSize::new(settings.width, settings.height));
            match event_loop.create_window(attributes) {
                Ok(window) => self.window = Some(Rc::new(window)),
                Err(e) => return self.fail(event_loop, WindowError::System(e.to_string())),
            }
        }
        let Some(window) = self.window.clone() else {
            return;
        };
        let surface = softbuffer::Context::new(window.clone())
            .and_then(|context| softbuffer::Surface::new(&context, window.clone()));
        match surface {
            Ok(surface) => self.surface = Some(surface),
            Err(e) => return self.fail(event_loop, WindowError::System(e.to_string())),
        }
        window.request_redraw();
        self.start_director(event_loop);
        self.start_watch(event_loop);
        self.schedule();
    }

    fn suspended(&mut self, _event_loop: &ActiveEventLoop) {
        self.surface = None;
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: Event) {
        match event {
            Event::Preview { job, result } => self.preview_done(event_loop, job, result),
            Event::Refined { job, result } => self.refine_done(event_loop, job, result),
            Event::Reloaded(reload) => self.reloaded(reload),
        }
        self.update_title();
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => self.quit(event_loop),
            WindowEvent::KeyboardInput { event, .. } => self.key(event_loop, event),
            WindowEvent::ModifiersChanged(modifiers) => {
                self.shift = modifiers.state().shift_key();
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let drag = Drag::after_button(self.drag, state, button, self.shift);
                if drag.is_some() && self.drag.is_none() {
                    // A drag starts: it turns about (or pans with) what is under the cursor.
                    let point = self.point_under_cursor();
                    self.rig.grab(point);
                }
                self.drag = drag;
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let (Some(drag), Some(last)) = (self.drag, self.cursor) {
                    let (dx, dy) = ((position.x - last.x) as Real, (position.y - last.y) as Real);
                    let changed = match drag {
                        // Turntable: the scene turns with the cursor, so the eye goes the other
                        // way; dragging down shows the scene from higher up.
                        Drag::Orbit => self.rig.orbit(-dx * ORBIT_PER_PIXEL, dy * ORBIT_PER_PIXEL),
                        Drag::Pan => {
                            let height = self.schedule.settings().height;
                            self.rig.pan_pixels(dx, dy, height)
                        }
                    };
                    if changed {
                        self.camera_changed();
                    }
                }
                self.cursor = Some(position);
            }
            WindowEvent::CursorLeft { .. } => self.cursor = None,
            WindowEvent::MouseWheel { delta, .. } => {
                let notches = wheel_notches(delta);
                // Up (away from the user) brings the eye closer.
                let point = self.point_under_cursor();
                if notches.is_finite()
                    && self.rig.dolly(point, DOLLY_PER_NOTCH.powf(notches as Real))
                {
                    self.camera_changed();
                }
            }
            WindowEvent::Focused(false) => {
                // Keys and buttons released elsewhere never report here: forget them.
                self.flight.release_all();
                self.drag = None;
                self.schedule();
            }
            WindowEvent::Resized(_) => {
                if let Some(window) = &self.window {
                    window.request_redraw();
                }
            }
            WindowEvent::RedrawRequested => self.draw(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if self.error.is_some() {
            return event_loop.exit();
        }
        let now = Instant::now();
        let mut wake: Option<Instant> = None;
        if let Some((axes, time)) = self.flight.tick(now) {
            self.fly(axes, time);
            wake = Some(now + FRAME_INTERVAL);
        }
        if self.schedule.running().is_none() && !self.schedule.done() {
            match self.last_move {
                Some(t) if self.moving() => {
                    let settled = t + SETTLE;
                    wake = Some(wake.map_or(settled, |w| w.min(settled)));
                }
                _ => self.schedule(),
            }
        }
        if self.screen.is_streaming() {
            let next = self.last_present + FRAME_INTERVAL;
            if now >= next {
                if self.screen.lines_waiting() {
                    self.request_redraw();
                }
                wake = Some(wake.map_or(now + FRAME_INTERVAL, |w| w.min(now + FRAME_INTERVAL)));
            } else {
                wake = Some(wake.map_or(next, |w| w.min(next)));
            }
        }
        event_loop.set_control_flow(wake.map_or(ControlFlow::Wait, ControlFlow::WaitUntil));
    }
}
