//! The interactive window: watch the image appear row by row, or column by column as the
//! report's program showed it (section 4, [`Order`]), then move the
//! camera with the mouse and keys ([`CONTROLS`]) and watch it refine. The only module that
//! imports winit and softbuffer; a consumer of finished rows, like the PNG writer.
//!
//! What is shown:
//! - At start-up, before any input: the full N×N image with the scene's camera, row by row,
//!   exactly the headless image.
//! - While the camera moves: previews (`preview::render_preview`: 1 sample per pixel at a
//!   reduced resolution chosen from the last frame times, upscaled), each presented whole.
//!   A preview is never cancelled by input, or continuous motion would show nothing; when it is
//!   done, the next one starts with the newest camera.
//! - When the camera has not moved for 50 ms: refinement, streamed row by row over the preview:
//!   full resolution at 1 sample per pixel, then N×N. New input (or a new N) cancels a
//!   refinement, the workers stop within a pixel, and its rows are no longer copied: frames
//!   reach the screen in the order of their cameras, and nothing rendered for an older camera
//!   follows a newer camera's frame.
//! - While the scene's camera path plays (Space, its `animation`): its frames as previews, one
//!   after another as each is shown, at most at the path's rate, looping; stopped (Space again,
//!   or any camera move), the frame on screen refines as when the camera stops.
//! - When the `--scene` file is saved: the new scene, as if the camera had moved (preview, then
//!   refinement), the moved camera kept unless the file's changed; a file that does not load
//!   leaves the image and puts its error in the title (`watch`).
//!
//! Every frame renders on one [`crate::render::Stage`], the scene's plan and the worker pool
//! built once: a frame pays for its camera's screen tiles and its rays.
//!
//! The parts, from the event loop down:
//! - `app`: the winit application, which hands each event to the part that answers it:
//!   - `view`: the window and its surface, the image shown and when to present it, the title;
//!   - `input`: the camera the user moves, the drag, the flying keys and the cursor;
//!   - `link`: the link to the renderer: the scene, the schedule, the director, the running
//!     task's cancel flag and the live reload.
//! - [`controls`]: which key and button does what, and how far it moves the camera.
//! - [`orbit`]: the camera moves themselves, pure functions of a camera (public so that tests
//!   can predict the window's frames).
//! - `play`: the camera path played, which frame when.
//! - `schedule`: what to render next, what to cancel, what may be shown; no threads.
//! - `director`: the thread that runs one render at a time and reports back.
//! - `watch`: live reload, the scene file watched and loaded again when it is saved.
//! - `event`: what the director and the watch tell the event loop.
//! - `preview`: the reduced-resolution frames shown while the camera moves, and their scale.
//! - `present`: rows on their way to the screen: packed pixels, the shared frame, the blit.
//! - `snapshot`: the image on screen saved as a PNG (P).
//! - `title`: the window's title, which says N, the mode and the last frame's time.
//! - [`fps_test`]: `--fps-test`, the previews of a scripted orbit rendered headless and timed
//!   (no window; the crate root re-exports it).

mod app;
pub mod controls;
mod director;
mod error;
mod event;
pub mod fps_test;
mod input;
mod link;
pub mod orbit;
mod play;
mod present;
mod preview;
mod schedule;
mod snapshot;
mod title;
mod view;
mod watch;

pub use controls::{key_help, CONTROLS};
pub use error::WindowError;
pub use present::FRAME_INTERVAL;

use crate::image::Order;
use crate::math::Real;
use crate::render::{RenderSettings, RenderStats};
use crate::scene::Scene;
use app::App;
use event::Event;
use std::path::PathBuf;
use std::sync::Arc;
use winit::event_loop::EventLoop;

/// How the window renders, besides the settings of its images.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Full-quality frames sample adaptively with this threshold, N×N the finest grid
    /// ([`crate::render::Renderer::adaptive`]).
    pub adaptive: Option<Real>,
    /// Refinements stream in this order: rows or columns.
    pub order: Order,
    /// The scene file to watch: each save re-renders it (live reload).
    pub watch: Option<PathBuf>,
    /// What the title calls the scene: its file's name; `None` for the built-in scene.
    pub scene_name: Option<String>,
}

/// How a windowed run ended.
#[derive(Debug)]
pub enum Outcome {
    /// The first render (the scene's camera, before any input) finished and was shown before
    /// the window closed.
    Finished(RenderStats),
    /// The window was closed before that.
    Closed,
}

/// Checks the environment for a display before winit is asked for one, so the user gets a plain
/// sentence rather than a backend error.
fn display_name() -> Result<String, WindowError> {
    let var = |name| std::env::var(name).ok().filter(|v: &String| !v.is_empty());
    var("WAYLAND_DISPLAY")
        .map(|w| format!("WAYLAND_DISPLAY={w}"))
        .or_else(|| var("DISPLAY").map(|d| format!("DISPLAY={d}")))
        .ok_or_else(|| WindowError::NoDisplay("neither DISPLAY nor WAYLAND_DISPLAY is set".into()))
}

/// Renders `scene` into a new window, presenting rows as they finish, then lets the user move
/// the camera, and returns when the window is closed (Esc, Q or the close button); `options`
/// say how (adaptive sampling, the order of rows, the file to reload on save).
/// `on_finished` runs on the event-loop thread right after the first complete image (the
/// scene's camera at `settings`) has been presented, if no input interrupted it.
pub fn show(
    scene: Arc<Scene>,
    settings: RenderSettings,
    options: Options,
    on_finished: impl FnMut(&RenderStats),
) -> Result<Outcome, WindowError> {
    let display = display_name()?;
    // winit's own error text names source files inside its crate: say it in our words.
    let event_loop = EventLoop::<Event>::with_user_event()
        .build()
        .map_err(|_| WindowError::NoDisplay(format!("cannot connect to {display}")))?;
    let mut app = App::new(
        scene,
        settings,
        options,
        event_loop.create_proxy(),
        on_finished,
    );
    let run = event_loop.run_app(&mut app);
    // Whatever ended the loop, stop the workers and the director before returning.
    let first = app.shut_down()?;
    run.map_err(|e| WindowError::System(e.to_string()))?;
    Ok(match first {
        Some(stats) => Outcome::Finished(stats),
        None => Outcome::Closed,
    })
}
