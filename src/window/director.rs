//! The director thread: runs the window's renders one at a time, with the render workers under
//! it, and tells the event loop when each is over. The event loop only sends jobs and copies
//! finished pixels, so closing, resizing and input are answered at once however long a render
//! takes.
//!
//! Test-only: with [`HOLD`] (`WHITTED_TEST_HOLD`) naming a file, every refinement at more than
//! one sample per pixel is held while that file exists: each worker, once it has stored a line,
//! waits until the file is removed or the refinement is cancelled. At most one line per worker
//! reaches the screen, so the window tests see a render in mid-course on any machine, however
//! fast, without guessing how long it takes. Previews and the 1×1 step are never held. Nothing
//! but the tests sets the variable.

use super::event::Event;
use super::present::Frame;
use super::preview::render_preview;
use crate::camera::Camera;
use crate::math::Real;
use crate::progress::Progress;
use crate::render::{RenderError, RenderSettings, RenderStats, Stage};
use crate::scene::Scene;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::thread::JoinHandle;
use std::time::Duration;
use winit::event_loop::EventLoopProxy;

/// The environment variable that names the test hold's file (see the module docs).
const HOLD: &str = "WHITTED_TEST_HOLD";
/// How often a held worker looks whether the hold's file is gone or its render cancelled.
const HOLD_POLL: Duration = Duration::from_millis(5);

/// A render for the director thread.
pub(super) struct Job {
    pub id: u64,
    /// The scene to render: the window's, which a reload replaces.
    pub scene: Arc<Scene>,
    pub camera: Camera,
    /// Size, N and threads of the render (a preview takes 1 sample per pixel whatever N is).
    pub settings: RenderSettings,
    pub cancel: Arc<AtomicBool>,
    pub kind: JobKind,
}

pub(super) enum JobKind {
    Preview {
        scale: u32,
    },
    Refine {
        frame: Arc<Frame>,
        /// Report progress on stderr (the first render only, as a headless run would).
        progress: bool,
        /// Sample adaptively with this threshold, N×N the finest grid.
        adaptive: Option<Real>,
    },
}

/// The running director thread and the way to send it jobs.
pub(super) struct Director {
    jobs: mpsc::Sender<Job>,
    thread: JoinHandle<()>,
}

impl Director {
    /// Starts the thread; it renders on `stage` and reports through `proxy`.
    pub fn start(stage: Stage, proxy: EventLoopProxy<Event>) -> Self {
        let (jobs, rx) = mpsc::channel();
        let thread = std::thread::spawn(move || direct(stage, rx, proxy));
        Self { jobs, thread }
    }

    /// Queues `job`; returns false if the thread has stopped (it panicked).
    pub fn send(&self, job: Job) -> bool {
        self.jobs.send(job).is_ok()
    }

    /// Hangs up and waits for the thread to end (after the job it is running).
    pub fn stop(self) {
        drop(self.jobs);
        let _ = self.thread.join();
    }
}

/// Runs jobs one after the other until the event loop hangs up, every one on the same stage:
/// the plan and the workers are built once, not per frame.
fn direct(mut stage: Stage, jobs: mpsc::Receiver<Job>, proxy: EventLoopProxy<Event>) {
    let hold = Hold::from_env();
    for job in jobs {
        if !Arc::ptr_eq(stage.scene(), &job.scene) {
            stage.set_scene(job.scene.clone());
        }
        let event = match job.kind {
            JobKind::Preview { scale } => Event::Preview {
                job: job.id,
                result: render_preview(&mut stage, &job.camera, job.settings, scale, &job.cancel),
            },
            JobKind::Refine {
                ref frame,
                progress,
                adaptive,
            } => {
                // The test hold never stops the 1×1 step, which is on the way to any N.
                let hold = hold.as_ref().filter(|_| job.settings.n > 1);
                Event::Refined {
                    job: job.id,
                    result: refine(&mut stage, &job, frame, progress, adaptive, hold),
                }
            }
        };
        // The event loop may already be gone (window closed): nothing left to tell.
        if proxy.send_event(event).is_err() {
            return;
        }
    }
}

/// Renders refinement `job` on `stage` into `frame`, line by line in the frame's order, with
/// progress on stderr if `progress`, adaptively if `adaptive` gives a threshold; each worker
/// waits on `hold` after each line it stores.
fn refine(
    stage: &mut Stage,
    job: &Job,
    frame: &Frame,
    progress: bool,
    adaptive: Option<Real>,
    hold: Option<&Hold>,
) -> Result<RenderStats, RenderError> {
    let (settings, order) = (job.settings, frame.order());
    let progress = progress.then(|| {
        let (lines, _) = order.lines((settings.width, settings.height));
        Progress::new(lines, order.unit())
    });
    let renderer = stage
        .renderer(&job.camera, settings)
        .map(|r| r.order(order));
    let renderer = match adaptive {
        Some(threshold) => renderer.map(|r| r.adaptive(threshold)),
        None => renderer,
    };
    let result = renderer.and_then(|r| {
        r.render_streaming(&job.cancel, |line, bytes| {
            frame.store_line(line, bytes);
            if let Some(progress) = &progress {
                progress.line_done();
            }
            if let Some(hold) = hold {
                hold.wait(&job.cancel);
            }
        })
    });
    if let Some(progress) = &progress {
        progress.finish();
    }
    result
}

/// The test-only hold of the module docs: the file named by [`HOLD`].
struct Hold(PathBuf);

impl Hold {
    /// The hold the environment asks for, if any.
    fn from_env() -> Option<Self> {
        std::env::var_os(HOLD)
            .filter(|file| !file.is_empty())
            .map(|file| Self(file.into()))
    }

    /// Waits while the file exists, unless `cancel` is raised.
    fn wait(&self, cancel: &AtomicBool) {
        while self.0.exists() && !cancel.load(Ordering::Relaxed) {
            std::thread::sleep(HOLD_POLL);
        }
    }
}
