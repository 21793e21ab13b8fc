//! The `--fps-test` benchmark: a scripted orbit of the window's previews, rendered headless and
//! timed, with a digest of the frames so that two runs can be seen to render the same ones.

use crate::metrics::{median, percentile, Digest};
use crate::render::{RenderError, RenderSettings};
use crate::scene::Scene;
use crate::window::orbit::scripted_orbit;
use crate::window::preview::{initial_scale, preview_size, render_preview};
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
}

impl FpsReport {
    /// Frames per second at the median frame time.
    pub fn fps(&self) -> f64 {
        1000.0 / self.median_ms.max(1e-9)
    }

    /// The one line `--fps-test` prints on stdout.
    pub fn line(&self) -> String {
        format!(
            "fps-test: {} frames, median {:.1} ms, p95 {:.1} ms, {:.1} fps",
            self.frames,
            self.median_ms,
            self.p95_ms,
            self.fps()
        )
    }
}

/// The `--fps-test` benchmark: renders `frames` previews of the scripted orbit
/// ([`scripted_orbit`]) of `scene` at `width`×`height` headless, each at the fixed
/// [`initial_scale`] so that every run renders the same frames, and times each from the start of
/// its render to its upscaled full-size pixels (everything the window waits for before copying
/// to the screen). `threads` 0 means one per core.
pub fn fps_test(
    scene: &Scene,
    width: u32,
    height: u32,
    frames: u32,
    threads: usize,
) -> Result<FpsReport, RenderError> {
    let settings = RenderSettings {
        width,
        height,
        samples: 1,
        threads,
        ..RenderSettings::default()
    };
    if frames == 0 {
        return Err(RenderError::Empty {
            width,
            height,
            samples: 1,
        });
    }
    let scale = initial_scale(width, height);
    let never = AtomicBool::new(false);
    let mut times = Vec::with_capacity(frames as usize);
    let mut digest = Digest::new();
    let mut used_threads = 0;
    for frame in 0..frames {
        let camera = scripted_orbit(&scene.camera, frame, frames);
        let start = Instant::now();
        let preview = render_preview(scene, &camera, settings, scale, &never)?;
        times.push(start.elapsed().as_secs_f64() * 1000.0);
        used_threads = preview.stats.threads;
        digest = digest.words(&preview.pixels);
    }
    Ok(FpsReport {
        frames,
        median_ms: median(&times),
        p95_ms: percentile(&times, 95),
        scale,
        preview: preview_size(width, height, scale),
        threads: used_threads,
        digest: digest.value(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::default_scene;

    #[test]
    fn fps_test_renders_the_same_frames_every_run() {
        let scene = default_scene();
        let a = fps_test(&scene, 64, 48, 6, 2).unwrap();
        let b = fps_test(&scene, 64, 48, 6, 1).unwrap();
        assert_eq!(
            a.digest, b.digest,
            "same frames for any thread count and run"
        );
        assert_eq!((a.frames, a.scale, a.preview), (6, 1, (64, 48)));
        let c = fps_test(&scene, 64, 48, 7, 2).unwrap();
        assert_ne!(
            a.digest, c.digest,
            "a different orbit gives different frames"
        );
        assert!(a.median_ms > 0.0);
        let line = a.line();
        assert!(line.starts_with("fps-test: 6 frames, median "), "{line}");
        assert!(fps_test(&scene, 64, 48, 0, 2).is_err());
    }
}
