//! The `--fps-test` benchmark: a scripted orbit of the window's previews, rendered headless and
//! timed, with a digest of the frames so that two runs can be seen to render the same ones.
//! It sits beside the previews and the camera moves it drives, which stay private to the
//! window; it opens no window itself (the crate root re-exports it as `crate::fps_test`).
//! The frames are rendered as the window renders them: on one [`Stage`] (the scene's plan and
//! the workers, built once before the first frame), each frame paying for its camera and rays.

use super::orbit::scripted_orbit;
use super::preview::{initial_scale, preview_size, render_preview, MAX_PREVIEW_SCALE};
use crate::metrics::{median, percentile, Digest};
use crate::render::{Lanes, RenderError, RenderSettings, Stage};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// What `--fps-test` measured.
#[derive(Clone, Debug, PartialEq)]
pub struct FpsReport {
    /// Frames rendered.
    pub frames: u32,
    /// Median frame time, in milliseconds.
    pub median_ms: f64,
    /// 95th-percentile frame time (nearest rank), in milliseconds.
    pub p95_ms: f64,
    /// The preview scale of every frame.
    pub scale: u32,
    /// The preview size of every frame.
    pub preview: (u32, u32),
    /// Worker threads used.
    pub threads: usize,
    /// A hash of every frame's pixels, in order: equal digests mean the same frames.
    pub digest: u64,
    /// Each frame's time in milliseconds and its rays, in order.
    pub each: Vec<(f64, u64)>,
}

impl FpsReport {
    /// Frames per second at the median frame time.
    pub fn fps(&self) -> f64 {
        1000.0 / self.median_ms.max(1e-9)
    }

    /// Rays cast by all the frames.
    pub fn rays(&self) -> u64 {
        self.each.iter().map(|&(_, rays)| rays).sum()
    }

    /// The rendering time of all the frames, in seconds.
    pub fn seconds(&self) -> f64 {
        self.each.iter().map(|&(ms, _)| ms).sum::<f64>() / 1000.0
    }

    /// Millions of rays per second over all the frames.
    pub fn mrays_per_second(&self) -> f64 {
        self.rays() as f64 / self.seconds().max(1e-12) / 1e6
    }

    /// Rays a frame, on average.
    pub fn rays_per_frame(&self) -> f64 {
        self.rays() as f64 / self.frames.max(1) as f64
    }

    /// The one line `--fps-test` prints on stdout.
    pub fn line(&self) -> String {
        format!(
            "fps-test: {} frames, median {:.1} ms, p95 {:.1} ms, {:.1} fps, {:.2} M rays/s",
            self.frames,
            self.median_ms,
            self.p95_ms,
            self.fps(),
            self.mrays_per_second()
        )
    }
}

/// The `--fps-test` benchmark: renders `frames` previews of the scripted orbit
/// ([`scripted_orbit`]) of the `stage`'s scene at `width`×`height` headless, each at the fixed
/// `scale` (1: full resolution; `None`: the window's first preview scale) so that every run
/// renders the same frames, and times each from the start of its render to its upscaled
/// full-size pixels (everything the window waits for before copying to the screen).
pub fn fps_test(
    stage: &mut Stage,
    width: u32,
    height: u32,
    frames: u32,
    (scale, lanes): (Option<u32>, Lanes),
) -> Result<FpsReport, RenderError> {
    let settings = RenderSettings {
        width,
        height,
        n: 1,
        threads: stage.threads(),
        lanes,
        ..RenderSettings::default()
    };
    if frames == 0 {
        return Err(RenderError::Empty {
            width,
            height,
            samples: 1,
        });
    }
    let scale = scale
        .unwrap_or_else(|| initial_scale(width, height))
        .clamp(1, MAX_PREVIEW_SCALE);
    let never = AtomicBool::new(false);
    let mut digest = Digest::new();
    let mut each = Vec::with_capacity(frames as usize);
    let home = stage.scene().camera.clone();
    for frame in 0..frames {
        let camera = scripted_orbit(&home, frame, frames);
        let start = Instant::now();
        let preview = render_preview(stage, &camera, settings, scale, &never)?;
        let ms = start.elapsed().as_secs_f64() * 1000.0;
        each.push((ms, preview.stats.rays.total()));
        digest = digest.words(&preview.pixels);
    }
    let times: Vec<f64> = each.iter().map(|&(ms, _)| ms).collect();
    Ok(FpsReport {
        frames,
        median_ms: median(&times),
        p95_ms: percentile(&times, 95),
        scale,
        preview: preview_size(width, height, scale),
        threads: stage.threads(),
        digest: digest.value(),
        each,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::default_scene;
    use std::sync::Arc;

    #[test]
    fn fps_test_renders_the_same_frames_every_run() {
        let scene = Arc::new(default_scene());
        let mut two = Stage::new(scene.clone(), 2).unwrap();
        let mut one = Stage::new(scene, 1).unwrap();
        let a = fps_test(&mut two, 64, 48, 6, (None, Lanes::Auto)).unwrap();
        let b = fps_test(&mut one, 64, 48, 6, (None, Lanes::Auto)).unwrap();
        assert_eq!(
            a.digest, b.digest,
            "same frames for any thread count and run"
        );
        assert_eq!((a.frames, a.scale, a.preview), (6, 1, (64, 48)));
        let c = fps_test(&mut two, 64, 48, 7, (None, Lanes::Auto)).unwrap();
        assert_ne!(
            a.digest, c.digest,
            "a different orbit gives different frames"
        );
        assert!(a.median_ms > 0.0);
        let line = a.line();
        assert!(line.starts_with("fps-test: 6 frames, median "), "{line}");
        assert!(fps_test(&mut two, 64, 48, 0, (None, Lanes::Auto)).is_err());
        // Every frame casts at least its primary rays, and the figures follow from them.
        assert!(a.rays() >= 6 * 64 * 48, "{}", a.rays());
        assert!(a.mrays_per_second() > 0.0 && a.mrays_per_second().is_finite());
        assert!(line.ends_with(" M rays/s"), "{line}");
    }

    #[test]
    fn a_scale_picks_the_preview_size() {
        let mut stage = Stage::new(Arc::new(default_scene()), 2).unwrap();
        let full = fps_test(&mut stage, 64, 48, 2, (Some(1), Lanes::Auto)).unwrap();
        assert_eq!((full.scale, full.preview), (1, (64, 48)));
        let half = fps_test(&mut stage, 64, 48, 2, (Some(2), Lanes::Auto)).unwrap();
        assert_eq!((half.scale, half.preview), (2, (32, 24)));
        assert!(
            half.rays() < full.rays(),
            "{} against {}",
            half.rays(),
            full.rays()
        );
        let coarsest = fps_test(&mut stage, 64, 48, 2, (Some(99), Lanes::Auto)).unwrap();
        assert_eq!(coarsest.scale, MAX_PREVIEW_SCALE);
    }
}
