//! The winit application: it hands window events to the parts that answer them, the [`View`]
//! (the window, its surface and the image on it), the [`Input`] (the camera and what the mouse
//! and keys do to it), the [`Link`] (the renderer's schedule, threads and reloads) and the
//! [`Playback`] of the scene's camera path, and carries out what they ask of each other.

use super::controls::{key_help, Command};
use super::error::WindowError;
use super::event::{Event, Reload};
use super::input::{Input, Response};
use super::link::{Link, Reloaded};
use super::play::{self, Playback};
use super::present::FRAME_INTERVAL;
use super::preview::Preview;
use super::snapshot;
use super::view::View;
use super::Options;
use crate::render::{RenderError, RenderSettings, RenderStats};
use crate::scene::Scene;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoopProxy};
use winit::window::WindowId;

/// The window's state on the event-loop thread; `F` runs once the first render is presented.
pub(super) struct App<F> {
    view: View,
    input: Input,
    link: Link,
    /// The scene's camera path, played by Space.
    playback: Playback,
    /// What the title calls the scene ([`Options::scene_name`]).
    scene_name: Option<String>,
    first: FirstRender<F>,
    /// PNG writers started by P, joined at exit so that no file is left half-written.
    saves: Vec<JoinHandle<()>>,
    error: Option<WindowError>,
}

/// The start-up render's statistics on their way to `on_finished`, which runs once its last
/// row is presented.
struct FirstRender<F> {
    /// Finished, not presented yet.
    due: Option<RenderStats>,
    /// Finished and presented.
    presented: Option<RenderStats>,
    on_finished: F,
}

impl<F: FnMut(&RenderStats)> FirstRender<F> {
    /// The screen was presented: announces the start-up render if it is done.
    fn presented(&mut self) {
        if let Some(stats) = self.due.take() {
            self.presented = Some(stats);
            (self.on_finished)(&stats);
        }
    }
}

/// The earlier of `wake` and `at`.
fn earliest(wake: Option<Instant>, at: Instant) -> Option<Instant> {
    Some(wake.map_or(at, |w| w.min(at)))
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
            view: View::new(settings.width, settings.height, options.order),
            input: Input::new(scene.camera.clone()),
            link: Link::new(scene, settings, options.adaptive, options.watch, proxy),
            playback: Playback::new(),
            scene_name: options.scene_name,
            first: FirstRender {
                due: None,
                presented: None,
                on_finished,
            },
            saves: Vec::new(),
            error: None,
        }
    }

    /// Stops the workers, the director, the watch and the snapshot writers, whatever ended the
    /// loop. Returns the first render's statistics if it was presented, or the error that
    /// ended it.
    pub fn shut_down(mut self) -> Result<Option<RenderStats>, WindowError> {
        self.link.stop();
        for save in self.saves.drain(..) {
            let _ = save.join();
        }
        match self.error.take() {
            Some(error) => Err(error),
            None => Ok(self.first.presented.take()),
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, error: WindowError) {
        self.error.get_or_insert(error);
        self.quit(event_loop);
    }

    fn quit(&mut self, event_loop: &ActiveEventLoop) {
        // Stop the workers now, not when the loop has wound down.
        self.link.cancel_running();
        event_loop.exit();
    }

    /// The camera moved: a new frame for it.
    fn camera_changed(&mut self) {
        self.link.camera_changed();
        self.schedule();
    }

    /// Cancels what is stale and starts what is next.
    fn schedule(&mut self) {
        // A path playing is a camera in motion: previews only, refinement when it stops.
        let moving = self.input.moving() || self.playback.playing();
        let scheduled = self
            .link
            .schedule(&mut self.view.screen, self.input.camera(), moving);
        if let Err(e) = scheduled {
            // Nothing renders any more: `about_to_wait` ends the loop with the error.
            self.error.get_or_insert(e);
        }
        self.update_title();
    }

    fn reloaded(&mut self, reload: Reload) {
        match self.link.reloaded(reload) {
            Reloaded::Scene(camera) => {
                if let Some(camera) = camera {
                    self.input.rehome(camera);
                }
                if self.playback.playing() {
                    // Playing on, along the new path from the new scene's camera.
                    let path = self.link.scene().animation.as_ref();
                    match path.map(|p| (p.frames(), p.fps())) {
                        Some((frames, fps)) => {
                            self.playback.fit(frames);
                            say_playing(
                                "the reloaded camera path",
                                self.playback.frame(),
                                frames,
                                fps,
                            );
                            self.show_frame();
                        }
                        None => {
                            self.stop_playing(Some("the reloaded scene has no `animation`"));
                        }
                    }
                }
                // As if the camera had moved: a preview, then refinement.
                self.input.moved();
                self.schedule();
            }
            Reloaded::Failed => self.update_title(),
        }
    }

    fn preview_done(
        &mut self,
        event_loop: &ActiveEventLoop,
        id: u64,
        result: Result<Preview, RenderError>,
    ) {
        match self.link.preview_done(id, result, &mut self.view.screen) {
            Ok(true) => self.view.request_redraw(),
            Ok(false) => {}
            Err(e) => return self.fail(event_loop, e),
        }
        self.schedule();
    }

    fn refine_done(
        &mut self,
        event_loop: &ActiveEventLoop,
        id: u64,
        result: Result<RenderStats, RenderError>,
    ) {
        match self.link.refine_done(id, result, &mut self.view.screen) {
            Ok(Some(refined)) => {
                if refined.first {
                    self.first.due = Some(refined.stats);
                }
                self.view.request_redraw();
            }
            Ok(None) => {}
            Err(e) => return self.fail(event_loop, e),
        }
        self.schedule();
    }

    fn draw(&mut self, event_loop: &ActiveEventLoop) {
        self.link.absorb(&mut self.view.screen);
        match self.view.present() {
            Ok(true) => {}
            Ok(false) => return,
            Err(e) => return self.fail(event_loop, e),
        }
        self.link.presented();
        self.first.presented();
        self.update_title();
    }

    fn update_title(&mut self) {
        let title = self
            .link
            .title(self.view.screen.percent(), self.scene_name.as_deref());
        self.view.set_title(title);
    }

    fn respond(&mut self, event_loop: &ActiveEventLoop, response: Response) {
        match response {
            Response::Moved => {
                self.stop_playing(Some("the camera moved"));
                self.camera_changed();
            }
            Response::Released => self.schedule(),
            Response::Command(Command::Quit) => self.quit(event_loop),
            Response::Command(Command::Help) => println!("{}", key_help()),
            Response::Command(Command::Reset) => {
                let stopped = self.stop_playing(Some("the camera moved"));
                if self.input.reset() {
                    self.camera_changed();
                } else if stopped {
                    // At the scene's camera already: it refines now.
                    self.schedule();
                }
            }
            Response::Command(Command::Play) => self.toggle_playing(),
            Response::Command(Command::Save) => self.save(),
            Response::Command(Command::Samples(n)) => {
                if self.link.set_n(n) {
                    self.schedule();
                }
            }
        }
    }

    /// Space: plays the scene's camera path from the frame it is at, or stops it there (the
    /// frame then refines, as when the camera stops).
    fn toggle_playing(&mut self) {
        if self.playback.playing() {
            self.stop_playing(None);
            return self.schedule();
        }
        let Some(path) = self.link.scene().animation.as_ref() else {
            return println!(
                "the scene has no `animation` (a camera path) to play: see docs/scene-format.md, Animation"
            );
        };
        let (frames, fps) = (path.frames(), path.fps());
        let frame = self.playback.start(frames, Instant::now());
        say_playing("the camera path", frame, frames, fps);
        self.show_frame();
    }

    /// Stops the path if it is playing, saying where and, if not by Space, `why`; returns
    /// whether it was playing.
    fn stop_playing(&mut self, why: Option<&str>) -> bool {
        let stopped = self.playback.stop();
        if stopped {
            let why = why.map(|w| format!(": {w}")).unwrap_or_default();
            println!(
                "stopped the camera path at frame {}{why}",
                self.playback.frame()
            );
        }
        stopped
    }

    /// Puts the camera at the path's current frame, from the scene's camera; a new camera is
    /// rendered as a moving one.
    fn show_frame(&mut self) {
        let scene = self.link.scene();
        let Some(path) = scene.animation.as_ref() else {
            return;
        };
        let camera = path.camera(&scene.camera, self.playback.frame());
        if self.input.place(camera) {
            self.camera_changed();
        } else {
            self.schedule();
        }
    }

    /// While the path plays and its frame is on screen: moves on to the next frame when it is
    /// due at `now`. Returns when to look again: the next frame's time, or `None` while the
    /// frame's preview is not in (its arrival wakes the loop).
    fn play(&mut self, now: Instant) -> Option<Instant> {
        if !self.playback.playing() || self.link.behind() {
            return None;
        }
        let path = self.link.scene().animation.as_ref()?;
        let (frames, interval) = (path.frames(), play::interval(path.fps()));
        if self.playback.tick(frames, interval, now) {
            self.show_frame();
            if self.link.behind() {
                return None;
            }
        }
        self.playback.due(interval)
    }

    /// Saves the image on screen as a PNG in the working directory.
    fn save(&mut self) {
        self.link.absorb(&mut self.view.screen);
        let what = self
            .view
            .title()
            .trim_start_matches("whitted: ")
            .to_string();
        self.saves
            .push(snapshot::save(self.view.screen.image(), what));
    }
}

impl<F: FnMut(&RenderStats)> ApplicationHandler<Event> for App<F> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if let Err(e) = self.view.open(event_loop).and_then(|()| self.link.start()) {
            return self.fail(event_loop, e);
        }
        self.schedule();
    }

    fn suspended(&mut self, _event_loop: &ActiveEventLoop) {
        self.view.suspend();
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
            WindowEvent::Resized(_) => self.view.request_full_redraw(),
            WindowEvent::RedrawRequested => self.draw(event_loop),
            event => {
                let settings = self.link.settings();
                let size = (settings.width, settings.height);
                if let Some(response) = self.input.window_event(&event, self.link.scene(), size) {
                    self.respond(event_loop, response);
                }
            }
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if self.error.is_some() {
            return event_loop.exit();
        }
        let now = Instant::now();
        let mut wake: Option<Instant> = None;
        if let Some(moved) = self.input.fly(now) {
            if moved {
                self.stop_playing(Some("the camera moved"));
                self.camera_changed();
            }
            wake = earliest(wake, now + FRAME_INTERVAL);
        }
        if let Some(due) = self.play(now) {
            wake = earliest(wake, due);
        }
        if self.link.wants_task() {
            match self.input.settles_at() {
                Some(settled) => wake = earliest(wake, settled),
                None => self.schedule(),
            }
        }
        if let Some(next) = self.view.next_present(now) {
            wake = earliest(wake, next);
        }
        event_loop.set_control_flow(wake.map_or(ControlFlow::Wait, ControlFlow::WaitUntil));
    }
}

/// The console line for a path that plays from `frame` of its `frames` at `fps`.
fn say_playing(what: &str, frame: u32, frames: u32, fps: crate::math::Real) {
    println!(
        "playing {what} from frame {frame} (frames 0 to {}, {fps} a second)",
        frames - 1
    );
}
