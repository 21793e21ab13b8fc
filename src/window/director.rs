//! The director thread: runs the window's renders one at a time, with the render workers under
//! it, and tells the event loop when each is over. The event loop only sends jobs and copies
//! finished pixels, so closing, resizing and input are answered at once however long a render
//! takes.

use super::event::Event;
use super::present::Frame;
use super::preview::render_preview;
use crate::camera::Camera;
use crate::math::Real;
use crate::progress::Progress;
use crate::render::{RenderSettings, Stage};
use crate::scene::Scene;
use std::sync::atomic::AtomicBool;
use std::sync::{mpsc, Arc};
use std::thread::JoinHandle;
use winit::event_loop::EventLoopProxy;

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
    for job in jobs {
        if !Arc::ptr_eq(stage.scene(), &job.scene) {
            stage.set_scene(job.scene.clone());
        }
        let settings = job.settings;
        let event = match job.kind {
            JobKind::Preview { scale } => Event::Preview {
                job: job.id,
                result: render_preview(&mut stage, &job.camera, settings, scale, &job.cancel),
            },
            JobKind::Refine {
                frame,
                progress,
                adaptive,
            } => {
                let order = frame.order();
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
                    })
                });
                if let Some(progress) = &progress {
                    progress.finish();
                }
                Event::Refined {
                    job: job.id,
                    result,
                }
            }
        };
        // The event loop may already be gone (window closed): nothing left to tell.
        if proxy.send_event(event).is_err() {
            return;
        }
    }
}
