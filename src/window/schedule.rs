//! The decisions of the interactive window, without threads or windows ([`Schedule`]): what to
//! render next, what to cancel and what may be shown.

use super::preview::PreviewScale;
use crate::render::RenderSettings;

/// How refined the image on screen is, for the camera it shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quality {
    /// Nothing rendered yet.
    Nothing,
    /// A preview at this scale.
    Preview(u32),
    /// Full resolution with N×N samples per pixel.
    Full(u32),
}

/// A render for the window's render thread.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Task {
    /// Unique, in start order.
    pub id: u64,
    /// The camera it renders, as [`Schedule::camera_changed`] counts them (0: the scene's).
    pub camera: u64,
    /// What to render.
    pub kind: TaskKind,
}

/// What a [`Task`] renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskKind {
    /// A whole preview frame ([`render_preview`](super::preview::render_preview)) at this scale,
    /// shown when complete.
    Preview {
        /// Image pixels per preview pixel, each way.
        scale: u32,
    },
    /// The full-resolution image at N×N samples per pixel, shown row by row.
    Refine {
        /// N.
        samples: u32,
        /// The start-up render (the scene's camera, before any input).
        first: bool,
    },
}

/// The decisions of the interactive window, without threads or windows: what to render next,
/// what to cancel and what may be shown. One task runs at a time.
///
/// - At start-up the full N×N image is rendered directly.
/// - While the screen shows an older camera than the current one, the next task is a preview
///   of the current camera. A running preview is never cancelled (under continuous motion none
///   would ever finish), and it is shown when done: the screen then lags the camera by at most
///   one preview.
/// - When the screen shows the current camera, it is refined: full resolution at 1×1 first
///   (after a preview at reduced resolution), then N×N.
/// - A refinement is cancelled as soon as the camera changes (or N does, unless it is the 1×1
///   step), and from then on none of its rows may be shown. Frames therefore reach the screen in
///   the order of their cameras: nothing rendered for a camera follows a newer camera's frame.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// What the window renders: image size, threads and the N wanted now.
    settings: RenderSettings,
    camera: u64,
    shown: u64,
    achieved: Quality,
    running: Option<Task>,
    next_id: u64,
    scale: PreviewScale,
}

impl Schedule {
    /// A schedule for images of `settings` (N at least 1).
    pub fn new(settings: RenderSettings) -> Self {
        Self {
            settings: RenderSettings {
                n: settings.n.max(1),
                ..settings
            },
            camera: 0,
            shown: 0,
            achieved: Quality::Nothing,
            running: None,
            next_id: 0,
            scale: PreviewScale::new(settings.width, settings.height),
        }
    }

    /// What the window renders, with the N wanted now.
    pub fn settings(&self) -> RenderSettings {
        self.settings
    }

    /// The task running, if any.
    pub fn running(&self) -> Option<Task> {
        self.running
    }

    /// How refined the screen is for the camera it shows.
    pub fn achieved(&self) -> Quality {
        self.achieved
    }

    /// Whether the screen shows the current camera at full resolution and the wanted N.
    pub fn done(&self) -> bool {
        self.shown == self.camera && self.achieved == Quality::Full(self.settings.n)
    }

    /// Whether the screen shows an older camera than the current one.
    pub fn behind(&self) -> bool {
        self.shown != self.camera
    }

    /// How many times the camera has changed ([`Self::camera_changed`]).
    pub fn camera(&self) -> u64 {
        self.camera
    }

    /// The camera count of the frame on screen: [`Self::camera`] when it shows the current one.
    pub fn shown_camera(&self) -> u64 {
        self.shown
    }

    /// The camera moved (or the scene changed under it).
    pub fn camera_changed(&mut self) {
        self.camera += 1;
    }

    /// The user chose N; returns whether it changed.
    pub fn set_n(&mut self, n: u32) -> bool {
        let changed = n.max(1) != self.settings.n;
        self.settings.n = n.max(1);
        changed
    }

    /// Whether `task` still improves the screen. Previews always do (see the type's docs).
    fn useful(&self, task: &Task) -> bool {
        match task.kind {
            TaskKind::Preview { .. } => true,
            TaskKind::Refine { samples, .. } => {
                task.camera == self.camera && (samples == self.settings.n || samples == 1)
            }
        }
    }

    /// The running task if it is to be cancelled: a refinement of an old camera or N.
    pub fn stale(&self) -> Option<Task> {
        self.running.filter(|t| !self.useful(t))
    }

    /// Whether the rows task `id` has finished may be copied to the screen now.
    pub fn shows_rows_of(&self, id: u64) -> bool {
        self.running.is_some_and(|t| {
            t.id == id && matches!(t.kind, TaskKind::Refine { .. }) && self.useful(&t)
        })
    }

    /// The task to start now, if none is running and the screen can be improved. `moving`
    /// (the camera changes again on the next tick, as while a key is held) holds refinements
    /// back: they would be thrown away.
    pub fn next(&mut self, moving: bool) -> Option<Task> {
        if self.running.is_some() {
            return None;
        }
        let kind = if self.shown != self.camera {
            TaskKind::Preview {
                scale: self.scale.scale(),
            }
        } else if moving {
            return None;
        } else {
            let samples = match self.achieved {
                Quality::Full(n) if n == self.settings.n => return None,
                // First the whole image sharp at 1 sample, which is quick, then N×N.
                Quality::Preview(_) if self.settings.n > 1 => 1,
                _ => self.settings.n,
            };
            TaskKind::Refine {
                samples,
                first: self.next_id == 0,
            }
        };
        let task = Task {
            id: self.next_id,
            camera: self.camera,
            kind,
        };
        self.next_id += 1;
        self.running = Some(task);
        Some(task)
    }

    fn take(&mut self, id: u64) -> Option<Task> {
        self.running.take_if(|t| t.id == id)
    }

    /// Preview `id` ended: `finished` with the scale and seconds it took, or not (cancelled or
    /// failed). Returns whether it is to be shown.
    pub fn preview_done(&mut self, id: u64, finished: Option<(u32, f64)>) -> bool {
        let (Some(task), Some((scale, seconds))) = (self.take(id), finished) else {
            return false;
        };
        self.scale.record(scale, seconds);
        // Never back in time (it cannot be, one task running at a time, but it is the rule).
        if task.camera <= self.shown {
            return false;
        }
        self.shown = task.camera;
        // At scale 1 a preview is the 1×1 image itself.
        self.achieved = match scale {
            1 => Quality::Full(1),
            s => Quality::Preview(s),
        };
        true
    }

    /// Refinement `id` ended, `finished` or not. Returns whether it finished and still matches
    /// the camera and N, so that all its rows are to be shown.
    pub fn refine_done(&mut self, id: u64, finished: bool) -> bool {
        let Some(task) = self.take(id) else {
            return false;
        };
        let TaskKind::Refine { samples, .. } = task.kind else {
            return false;
        };
        if !(finished && self.useful(&task)) {
            return false;
        }
        self.achieved = Quality::Full(samples);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A schedule for a `side`×`side` image at N = `n`.
    fn schedule(side: u32, n: u32) -> Schedule {
        Schedule::new(RenderSettings {
            width: side,
            height: side,
            n,
            threads: 1,
            ..RenderSettings::default()
        })
    }

    fn refine(samples: u32, first: bool) -> TaskKind {
        TaskKind::Refine { samples, first }
    }

    #[test]
    fn start_up_renders_the_full_image_directly() {
        let mut s = schedule(1000, 4);
        let t = s.next(false).unwrap();
        assert_eq!((t.camera, t.kind), (0, refine(4, true)));
        assert_eq!(s.next(false), None, "one task at a time");
        assert!(s.shows_rows_of(t.id));
        assert!(s.refine_done(t.id, true));
        assert!(s.done());
        assert_eq!(s.next(false), None, "nothing left to do");
    }

    #[test]
    fn motion_previews_then_refines_at_1x1_then_nxn() {
        let mut s = schedule(1000, 4);
        let t = s.next(false).unwrap();
        s.refine_done(t.id, true);
        s.camera_changed();
        let p = s.next(false).unwrap();
        assert_eq!(p.kind, TaskKind::Preview { scale: 4 });
        // More motion while it renders: the preview is not cancelled, and it is shown.
        s.camera_changed();
        assert_eq!(s.stale(), None);
        assert!(s.preview_done(p.id, Some((4, 0.005))));
        assert!(s.behind());
        // The screen is one camera behind: another preview, of the newest camera.
        let p2 = s.next(false).unwrap();
        assert!(matches!(p2.kind, TaskKind::Preview { .. }));
        assert_eq!(p2.camera, 2);
        assert!(s.preview_done(p2.id, Some((4, 0.005))));
        assert!(!s.behind());
        let r1 = s.next(false).unwrap();
        assert_eq!(r1.kind, refine(1, false));
        assert!(s.refine_done(r1.id, true));
        let r4 = s.next(false).unwrap();
        assert_eq!(r4.kind, refine(4, false));
        assert!(s.refine_done(r4.id, true));
        assert!(s.done());
    }

    #[test]
    fn input_cancels_a_refinement_and_its_rows_are_never_shown() {
        let mut s = schedule(1000, 16);
        let first = s.next(false).unwrap();
        assert!(s.shows_rows_of(first.id));
        s.camera_changed();
        assert_eq!(s.stale(), Some(first));
        assert!(!s.shows_rows_of(first.id));
        // Even if it finished just as it was cancelled, it is not shown.
        assert!(!s.refine_done(first.id, true));
        assert!(!s.done());
        assert!(matches!(
            s.next(false).unwrap().kind,
            TaskKind::Preview { .. }
        ));
    }

    #[test]
    fn a_new_n_cancels_the_nxn_level_but_not_the_1x1_step() {
        let mut s = schedule(1000, 2);
        let t = s.next(false).unwrap();
        s.refine_done(t.id, true);
        s.camera_changed();
        let p = s.next(false).unwrap();
        s.preview_done(p.id, Some((4, 0.005)));
        let r1 = s.next(false).unwrap();
        assert!(s.set_n(3));
        assert!(!s.set_n(3));
        assert_eq!(s.stale(), None, "the 1x1 step is on the way to any N");
        assert!(s.refine_done(r1.id, true));
        let r3 = s.next(false).unwrap();
        assert_eq!(r3.kind, refine(3, false));
        s.set_n(5);
        assert_eq!(s.stale(), Some(r3));
        assert!(!s.refine_done(r3.id, false));
        assert_eq!(s.next(false).unwrap().kind, refine(5, false));
    }

    #[test]
    fn holding_a_key_holds_refinement_back() {
        let mut s = schedule(500, 2);
        let t = s.next(false).unwrap();
        s.refine_done(t.id, true);
        s.camera_changed();
        let p = s.next(true).unwrap();
        assert!(
            matches!(p.kind, TaskKind::Preview { .. }),
            "previews still run"
        );
        s.preview_done(p.id, Some((2, 0.005)));
        assert_eq!(s.next(true), None);
        assert_eq!(s.next(false).unwrap().kind, refine(1, false));
    }

    #[test]
    fn frames_reach_the_screen_in_camera_order_under_any_input() {
        // A seeded random mix of input, N changes and tasks ending (finished or not): what is
        // shown is never of an older camera than what was shown before, refinement rows are
        // only ever of the current camera, and once input stops the image gets done.
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut random = move |n: u64| {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (seed >> 33) % n
        };
        for _ in 0..200 {
            let mut s = schedule(1000, 1 + random(8) as u32);
            let mut camera = 0;
            let mut shown = 0;
            for _ in 0..100 {
                match random(6) {
                    0 => {
                        s.camera_changed();
                        camera += 1;
                    }
                    1 => {
                        s.set_n(1 + random(8) as u32);
                    }
                    2 | 3 => {
                        s.next(random(4) == 0);
                    }
                    _ => {
                        let Some(t) = s.running() else { continue };
                        if s.shows_rows_of(t.id) {
                            assert_eq!(t.camera, camera);
                            assert!(t.camera >= shown);
                        }
                        let finished = random(4) != 0;
                        let accepted = match t.kind {
                            TaskKind::Preview { scale } => {
                                s.preview_done(t.id, finished.then_some((scale, 0.01)))
                            }
                            TaskKind::Refine { .. } => {
                                let ok = s.refine_done(t.id, finished);
                                assert!(!ok || t.camera == camera, "stale refinement shown");
                                ok
                            }
                        };
                        if accepted {
                            assert!(t.camera >= shown, "camera {} after {shown}", t.camera);
                            shown = t.camera;
                        }
                    }
                }
                if let Some(stale) = s.stale() {
                    assert!(matches!(stale.kind, TaskKind::Refine { .. }));
                    assert!(!s.shows_rows_of(stale.id));
                }
            }
            // Input stops: at most a preview, the 1x1 step and N×N (and the running task).
            for _ in 0..4 {
                if let Some(t) = s.running().or_else(|| s.next(false)) {
                    match t.kind {
                        TaskKind::Preview { scale } => s.preview_done(t.id, Some((scale, 0.01))),
                        TaskKind::Refine { .. } => s.refine_done(t.id, true),
                    };
                }
            }
            assert!(s.done(), "{s:?}");
        }
    }
}
