//! Playing the scene's camera path (Space, [`crate::animation`]): which frame the window shows
//! and when the next one is due. At most one frame per preview shown (the window moves on only
//! once the frame is on screen) and at most the path's rate, looping at the end. Time comes in
//! as instants and durations given by the caller, so the pacing is tested without a window or
//! a clock.

use crate::math::Real;
use std::time::{Duration, Instant};

/// The frame of the path the window is at, and whether it is playing.
#[derive(Clone, Debug)]
pub(super) struct Playback {
    /// The frame shown or last shown: where playing starts again.
    frame: u32,
    /// While playing: since when the frame has been the camera's.
    since: Option<Instant>,
}

impl Playback {
    /// At frame 0, not playing.
    pub fn new() -> Self {
        Self {
            frame: 0,
            since: None,
        }
    }

    /// The frame shown or last shown.
    pub fn frame(&self) -> u32 {
        self.frame
    }

    /// Whether the path is playing.
    pub fn playing(&self) -> bool {
        self.since.is_some()
    }

    /// Starts playing at `now`, from the current frame kept within a path of `frames` frames;
    /// returns that frame.
    pub fn start(&mut self, frames: u32, now: Instant) -> u32 {
        self.fit(frames);
        self.since = Some(now);
        self.frame
    }

    /// Stops playing; returns whether it was.
    pub fn stop(&mut self) -> bool {
        self.since.take().is_some()
    }

    /// The path now has `frames` frames (the scene was reloaded): the frame is kept within it,
    /// clamped to the last as a path clamps frames past its end.
    pub fn fit(&mut self, frames: u32) {
        self.frame = self.frame.min(frames.max(1) - 1);
    }

    /// While playing, with the frame on screen: moves to the next frame of a `frames`-frame
    /// path if it is due at `now`, frames `interval` apart ([`advance`]); returns whether it
    /// moved.
    pub fn tick(&mut self, frames: u32, interval: Duration, now: Instant) -> bool {
        let Some(since) = self.since else {
            return false;
        };
        let elapsed = now.saturating_duration_since(since);
        let Some((next, late)) = advance(self.frame, frames, elapsed, interval) else {
            return false;
        };
        self.frame = next;
        self.since = Some(now.checked_sub(late).unwrap_or(now));
        true
    }

    /// When the next frame is due, frames `interval` apart, if playing (and if that is a time
    /// the clock can say).
    pub fn due(&self, interval: Duration) -> Option<Instant> {
        self.since?.checked_add(interval)
    }
}

/// The time between frames at `fps` frames a second; a rate that is not positive and finite
/// (no path that loads has one) never moves on.
// f64 from f64 is no cast, but from f32 (the `f32` feature) it is.
#[allow(clippy::unnecessary_cast)]
pub(super) fn interval(fps: Real) -> Duration {
    // 1/fps is negative, infinite or NaN for those, and too long for a Duration for the tiny.
    Duration::try_from_secs_f64(1.0 / fps as f64).unwrap_or(Duration::MAX)
}

/// The frame after `frame` of a `frames`-frame path, if it is due: `frame` has been shown for
/// `elapsed`, and frames are `interval` apart. Returns it (the path loops: after the last comes
/// frame 0), with how late it is, which the caller takes off the new frame's clock so that
/// a steady rate does not drift. A frame late by a whole interval or more (its preview took
/// that long) is not made up for: the frame after it gets its full interval, and no frame is
/// skipped. A path of one frame never moves on.
pub(super) fn advance(
    frame: u32,
    frames: u32,
    elapsed: Duration,
    interval: Duration,
) -> Option<(u32, Duration)> {
    if frames <= 1 || elapsed < interval {
        return None;
    }
    let late = elapsed - interval;
    let late = if late < interval {
        late
    } else {
        Duration::ZERO
    };
    Some(((frame % frames + 1) % frames, late))
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn the_next_frame_comes_after_one_interval_and_the_path_loops() {
        let i = 40 * MS;
        assert_eq!(advance(3, 10, 39 * MS, i), None);
        assert_eq!(advance(3, 10, 40 * MS, i), Some((4, Duration::ZERO)));
        assert_eq!(advance(3, 10, 47 * MS, i), Some((4, 7 * MS)), "7 ms late");
        assert_eq!(
            advance(9, 10, 40 * MS, i),
            Some((0, Duration::ZERO)),
            "loops"
        );
        // Very late (a slow preview): one frame on, not two, and a full interval for it.
        assert_eq!(advance(3, 10, 95 * MS, i), Some((4, Duration::ZERO)));
        assert_eq!(advance(0, 1, Duration::from_secs(9), i), None, "one frame");
        assert_eq!(advance(0, 0, Duration::from_secs(9), i), None, "none");
        assert_eq!(advance(12, 10, 40 * MS, i), Some((3, Duration::ZERO)));
    }

    #[test]
    fn intervals_follow_the_rate_and_bad_rates_never_move_on() {
        assert_eq!(interval(25.0), 40 * MS);
        assert_eq!(interval(0.5), 2000 * MS);
        for bad in [0.0, -24.0, Real::NAN, 1e-300] {
            assert_eq!(interval(bad), Duration::MAX, "{bad}");
        }
        assert_eq!(
            advance(0, 10, Duration::from_secs(1 << 40), interval(0.0)),
            None
        );
    }

    /// Plays a `frames`-frame path at `fps` for `millis` milliseconds, the event loop waking every
    /// millisecond and each frame's preview on screen `render` after the frame is set; returns
    /// the frames shown, in order.
    fn play(frames: u32, fps: Real, render: Duration, millis: u64) -> Vec<u32> {
        let start = Instant::now();
        let mut playback = Playback::new();
        let mut shown = vec![playback.start(frames, start)];
        let mut set_at = start;
        let step = interval(fps);
        for ms in 1..=millis {
            let now = start + Duration::from_millis(ms);
            // The window moves on only once the frame is on screen.
            if now < set_at + render {
                continue;
            }
            if playback.tick(frames, step, now) {
                shown.push(playback.frame());
                set_at = now;
            }
        }
        shown
    }

    #[test]
    fn fast_previews_play_at_the_paths_rate_without_drifting() {
        let shown = play(10, 25.0, 5 * MS, 2010);
        // 2 s at 25 fps: 50 frames after the first, looping through 0..9.
        assert_eq!(shown.len(), 51);
        assert!(shown.iter().enumerate().all(|(k, &f)| f == k as u32 % 10));
        // A rate that does not divide the wake-ups: 24 fps is 41.67 ms, each frame moves on at
        // the next whole millisecond, and the lateness carried over keeps the count to the
        // rate's (without it, every frame would last 42 ms: 119 in 5 s).
        assert_eq!(play(120, 24.0, 5 * MS, 5010).len(), 121);
    }

    #[test]
    fn slow_previews_show_every_frame_one_per_preview() {
        // 100 ms a preview at 25 fps: 10 frames a second, none skipped.
        let shown = play(120, 25.0, 100 * MS, 2010);
        assert_eq!(shown.len(), 21);
        assert!(shown.iter().enumerate().all(|(k, &f)| f == k as u32));
    }

    #[test]
    fn stopping_keeps_the_frame_and_a_shorter_path_clamps_it() {
        let now = Instant::now();
        let mut playback = Playback::new();
        assert!(!playback.tick(10, 40 * MS, now), "not playing");
        assert_eq!(playback.due(40 * MS), None);
        playback.start(10, now);
        assert_eq!(playback.due(40 * MS), Some(now + 40 * MS));
        for k in 1..=7 {
            assert!(playback.tick(10, 40 * MS, now + k * 40 * MS));
        }
        assert!(playback.stop() && !playback.stop());
        assert_eq!(playback.frame(), 7);
        assert_eq!(playback.start(10, now), 7, "on from where it stopped");
        playback.fit(5);
        assert_eq!(playback.frame(), 4);
        assert_eq!(playback.start(0, now), 0);
    }
}
