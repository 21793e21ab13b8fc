//! Preview frames, shown while the camera moves: 1 sample per pixel at a reduced resolution,
//! upscaled nearest-neighbour to the image size, and the choice of that resolution from the last
//! frame times ([`PreviewScale`]).
//!
//! `--fps-test` ([`crate::fps_test`]) renders exactly these previews, so it measures what a
//! person moving the camera waits for, short of the copy to the screen.

use super::present::pack;
use crate::camera::Camera;
use crate::math::Real;
use crate::render::{RenderError, RenderSettings, RenderStats, Stage};
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Most preview pixels the first preview may have, and the fixed preview size of `--fps-test`:
/// the scale is the smallest that brings the preview to at most this many pixels (256²), which
/// is 1/4 resolution at 1000×1000 and 1/2 at 500×500.
pub const PREVIEW_PIXELS: u64 = 256 * 256;
/// Coarsest preview: one preview pixel per 8×8 image pixels.
pub const MAX_PREVIEW_SCALE: u32 = 8;
/// Render time the window aims at for one preview frame. What is left of a 60 Hz frame goes to
/// copying it to the screen.
pub const PREVIEW_BUDGET: Duration = Duration::from_millis(12);
/// A finer preview is only chosen when it is predicted to take at most this share of the budget,
/// so that the scale does not flip between two neighbours on every frame.
const FINER_MARGIN: f64 = 0.75;

/// The size of the preview of a `width`×`height` image at `scale` (one preview pixel per
/// `scale`×`scale` image pixels, rounded up so that the preview covers the whole image).
pub fn preview_size(width: u32, height: u32, scale: u32) -> (u32, u32) {
    let scale = scale.max(1);
    (width.div_ceil(scale), height.div_ceil(scale))
}

fn preview_pixels(width: u32, height: u32, scale: u32) -> u64 {
    let (w, h) = preview_size(width, height, scale);
    w as u64 * h as u64
}

/// The scale of the first preview, and of every `--fps-test` frame: the smallest with at most
/// [`PREVIEW_PIXELS`] preview pixels, at most [`MAX_PREVIEW_SCALE`].
pub fn initial_scale(width: u32, height: u32) -> u32 {
    (1..MAX_PREVIEW_SCALE)
        .find(|&s| preview_pixels(width, height, s) <= PREVIEW_PIXELS)
        .unwrap_or(MAX_PREVIEW_SCALE)
}

/// The camera whose `preview_size` image covers exactly the `scale`-times larger block of image
/// pixels, centred on the image: the preview's pixels are then the image's pixel blocks, and the
/// upscaled preview lines up with the full image even when `scale` does not divide its size.
fn preview_camera(camera: &Camera, width: u32, height: u32, scale: u32) -> Camera {
    let (_, ph) = preview_size(width, height, scale);
    let covered = (ph * scale) as Real / height as Real;
    if covered == 1.0 {
        // Exactly the camera given: a scale-1 preview is then bit-identical to a 1×1 render.
        return camera.clone();
    }
    let half = (0.5 * camera.fov_y_deg).to_radians().tan() * covered;
    Camera {
        fov_y_deg: 2.0 * half.atan().to_degrees(),
        ..camera.clone()
    }
}

/// A finished preview frame.
#[derive(Clone, Debug)]
pub struct Preview {
    /// `width * height` pixels of the full image size, 0x00RRGGBB, upscaled from the preview.
    pub pixels: Vec<u32>,
    /// The scale it was rendered at.
    pub scale: u32,
    /// The render's statistics (its time includes the upscale).
    pub stats: RenderStats,
}

/// Renders a preview of the `stage`'s scene through `camera`: 1 sample per pixel at
/// `settings.width / scale` by `settings.height / scale` (rounded up), upscaled
/// nearest-neighbour to the full `settings` size by the render workers as each row finishes.
/// `settings.samples` and `settings.threads` are ignored (the stage has its workers).
/// Raising `cancel` stops it within a pixel.
pub fn render_preview(
    stage: &mut Stage,
    camera: &Camera,
    settings: RenderSettings,
    scale: u32,
    cancel: &AtomicBool,
) -> Result<Preview, RenderError> {
    let start = Instant::now();
    let scale = scale.clamp(1, MAX_PREVIEW_SCALE);
    let (width, height) = (settings.width, settings.height);
    let (pw, ph) = preview_size(width, height, scale);
    let small = RenderSettings {
        width: pw,
        height: ph,
        n: 1,
        threads: settings.threads,
        // Filtered over the preview's own pixels, as the image will be over its samples.
        texture_filter: settings.texture_filter,
        lanes: settings.lanes,
        // The grid's one sample, the pixel centre, whatever the pattern: a random one would
        // shimmer while the camera moves.
        ..RenderSettings::default()
    };
    let renderer = stage.renderer(&preview_camera(camera, width, height, scale), small)?;
    // The preview block grid overhangs the image by up to scale-1 pixels; split it evenly.
    let (off_x, off_y) = ((pw * scale - width) / 2, (ph * scale - height) / 2);
    let (w, s) = (width as usize, scale as usize);
    // Workers fill disjoint rows, a few times a frame each: one lock per preview row costs
    // nothing next to the rays, where an atomic per pixel would not.
    let out = Mutex::new(vec![0u32; w * height as usize]);
    // Rows: the renderer's default order, whatever the window's.
    let mut stats = renderer.render_streaming(cancel, |line, rgb| {
        let j = line.index();
        // One expanded row, each preview pixel repeated `scale` times, then its `width` image
        // pixels (from the overhang on) copied to every image row this preview row covers.
        let mut row = Vec::with_capacity(rgb.len() / 3 * s);
        for px in rgb.chunks_exact(3) {
            row.extend(std::iter::repeat_n(pack(px), s));
        }
        let row = &row[off_x as usize..off_x as usize + w];
        let first = (j * scale).saturating_sub(off_y) as usize;
        let last = ((j + 1) * scale).saturating_sub(off_y).min(height) as usize;
        let mut out = out.lock().unwrap_or_else(|e| e.into_inner());
        for y in first..last {
            out[y * w..(y + 1) * w].copy_from_slice(row);
        }
    })?;
    let pixels = out.into_inner().unwrap_or_else(|e| e.into_inner());
    stats.seconds = start.elapsed().as_secs_f64();
    Ok(Preview {
        pixels,
        scale,
        stats,
    })
}

/// The window's preview scale, adapted to the measured frame times: after each preview, the
/// finest scale predicted to render within [`PREVIEW_BUDGET`].
///
/// The prediction is the cost per preview pixel times the pixels. The cost follows a slowdown at
/// once (a costly view must not stall the motion) and a speed-up gradually, and a finer scale
/// must fit with a margin, so the scale settles instead of oscillating.
#[derive(Clone, Debug)]
pub struct PreviewScale {
    width: u32,
    height: u32,
    scale: u32,
    seconds_per_pixel: Option<f64>,
}

impl PreviewScale {
    /// Starts at [`initial_scale`] for a `width`×`height` image.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            scale: initial_scale(width, height),
            seconds_per_pixel: None,
        }
    }

    /// The scale for the next preview.
    pub fn scale(&self) -> u32 {
        self.scale
    }

    /// Records that a preview at `scale` took `seconds`, and picks the next scale.
    pub fn record(&mut self, scale: u32, seconds: f64) {
        if !(seconds.is_finite() && seconds >= 0.0) {
            return;
        }
        let cost = seconds / preview_pixels(self.width, self.height, scale) as f64;
        let cost = match self.seconds_per_pixel {
            Some(old) if cost < old => 0.75 * old + 0.25 * cost,
            _ => cost,
        };
        self.seconds_per_pixel = Some(cost);
        let budget = PREVIEW_BUDGET.as_secs_f64();
        self.scale = (1..=MAX_PREVIEW_SCALE)
            .find(|&s| {
                let allowed = if s < self.scale {
                    budget * FINER_MARGIN
                } else {
                    budget
                };
                cost * preview_pixels(self.width, self.height, s) as f64 <= allowed
            })
            .unwrap_or(MAX_PREVIEW_SCALE);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::render_image;
    use crate::scene::default_scene;
    use crate::window::present::unpack;
    use std::sync::Arc;

    /// The default scene's stage, and the scene.
    fn default_stage() -> (Stage, Arc<crate::scene::Scene>) {
        let stage = Stage::new(Arc::new(default_scene()), 2).unwrap();
        let scene = stage.scene().clone();
        (stage, scene)
    }

    #[test]
    fn initial_scale_keeps_previews_within_the_pixel_budget() {
        assert_eq!(initial_scale(1000, 1000), 4);
        assert_eq!(initial_scale(500, 500), 2);
        assert_eq!(initial_scale(256, 256), 1);
        assert_eq!(initial_scale(257, 256), 2);
        assert_eq!(initial_scale(16384, 16384), MAX_PREVIEW_SCALE);
        for (w, h) in [(1000, 1000), (640, 480), (1, 5000), (3000, 7)] {
            let s = initial_scale(w, h);
            assert!(preview_pixels(w, h, s) <= PREVIEW_PIXELS || s == MAX_PREVIEW_SCALE);
            assert!(s == 1 || preview_pixels(w, h, s - 1) > PREVIEW_PIXELS);
        }
    }

    #[test]
    fn a_scale_1_preview_is_the_1x1_render() {
        let (mut stage, scene) = default_stage();
        let settings = RenderSettings {
            width: 60,
            height: 40,
            n: 1,
            threads: 2,
            ..RenderSettings::default()
        };
        let never = AtomicBool::new(false);
        let preview = render_preview(&mut stage, &scene.camera, settings, 1, &never).unwrap();
        let image = render_image(&scene, settings).unwrap();
        assert_eq!(unpack(&preview.pixels, 60, 40), image);
    }

    #[test]
    fn previews_upscale_blocks_of_the_matching_coarse_render() {
        // At a scale that divides the size, the preview is the coarse 1x1 render, each pixel
        // repeated over its block.
        let (mut stage, scene) = default_stage();
        let never = AtomicBool::new(false);
        let settings = RenderSettings {
            width: 90,
            height: 60,
            n: 1,
            threads: 2,
            ..RenderSettings::default()
        };
        let preview = render_preview(&mut stage, &scene.camera, settings, 3, &never).unwrap();
        let coarse = render_image(
            &scene,
            RenderSettings {
                width: 30,
                height: 20,
                ..settings
            },
        )
        .unwrap();
        for y in 0..60 {
            for x in 0..90 {
                let i = ((y / 3) * 30 + x / 3) as usize * 3;
                assert_eq!(
                    preview.pixels[(y * 90 + x) as usize],
                    pack(&coarse.pixels[i..i + 3]),
                    "({x}, {y})"
                );
            }
        }
    }

    #[test]
    fn an_uneven_preview_lines_up_with_the_full_image() {
        // When the scale does not divide the size, the preview's blocks overhang the image and
        // are centred on it. At an odd scale with an even overhang, a block's centre is the
        // centre of its middle image pixel: the preview there sees what the full 1x1 image sees.
        let (mut stage, scene) = default_stage();
        let never = AtomicBool::new(false);
        for (side, scale) in [(100u32, 3u32), (103, 7), (101, 5)] {
            let settings = RenderSettings {
                width: side,
                height: side,
                n: 1,
                threads: 2,
                ..RenderSettings::default()
            };
            let full = render_image(&scene, settings).unwrap();
            let preview =
                render_preview(&mut stage, &scene.camera, settings, scale, &never).unwrap();
            let (blocks, _) = preview_size(side, side, scale);
            let off = (blocks * scale - side) / 2;
            assert_eq!(
                (blocks * scale - side) % 2,
                0,
                "test sizes have even overhangs"
            );
            // The middle pixels of the blocks that lie wholly inside the image.
            let middles: Vec<u32> = (0..blocks)
                .map(|i| i * scale + (scale - 1) / 2)
                .filter(|&m| m >= off && m - off + scale / 2 < side)
                .map(|m| m - off)
                .collect();
            let matching = |dx: u32| {
                let mut same = 0;
                for &y in &middles {
                    for &x in &middles {
                        let i = (y * side + x) as usize;
                        let j = (y * side + (x + dx).min(side - 1)) as usize * 3;
                        same += usize::from(preview.pixels[i] == pack(&full.pixels[j..j + 3]));
                    }
                }
                same as f64 / (middles.len() * middles.len()) as f64
            };
            let (aligned, shifted) = (matching(0), matching(1));
            // Not all: the preview's rays differ from the image's in the last bits (another field
            // of view), which flips a few pixels on the Julia set's chaotic boundary.
            assert!(
                aligned >= 0.95,
                "{side}/{scale}: {aligned} of block centres match"
            );
            // The check can tell: one pixel off, most block centres see another pixel.
            assert!(
                shifted < 0.5,
                "{side}/{scale}: {shifted} match one pixel off"
            );
        }
    }

    #[test]
    fn preview_scale_adapts_to_frame_times() {
        let mut p = PreviewScale::new(1000, 1000);
        assert_eq!(p.scale(), 4);
        // 62,500 px in 40 ms: far over budget, coarser at once.
        p.record(4, 0.040);
        assert!(p.scale() > 4, "{}", p.scale());
        let slow = p.scale();
        // Very fast frames: finer, gradually, down to full resolution.
        for _ in 0..40 {
            let s = p.scale();
            p.record(s, 1e-9 * preview_pixels(1000, 1000, s) as f64);
        }
        assert_eq!(p.scale(), 1);
        // A cost at which scale 3 takes 70% of the budget (and scale 2 over 150%): from 4, the
        // scale settles at 3 and stays.
        let mut p = PreviewScale::new(1000, 1000);
        let budget = PREVIEW_BUDGET.as_secs_f64();
        let per_pixel = 0.7 * budget / preview_pixels(1000, 1000, 3) as f64;
        let mut seen = Vec::new();
        for _ in 0..20 {
            let s = p.scale();
            p.record(s, per_pixel * preview_pixels(1000, 1000, s) as f64);
            seen.push(p.scale());
        }
        assert!(seen.iter().all(|&s| s == 3), "{seen:?} (slow {slow})");
        // Hysteresis: at a cost where scale 3 takes exactly the budget, 3 stays 3, and 4 does
        // not go finer to 3 (it would need a margin), so the scale does not flip every frame.
        let per_pixel = budget / preview_pixels(1000, 1000, 3) as f64;
        p.record(3, per_pixel * preview_pixels(1000, 1000, 3) as f64);
        assert_eq!(p.scale(), 3);
        let mut from4 = PreviewScale::new(1000, 1000);
        from4.record(4, per_pixel * preview_pixels(1000, 1000, 4) as f64);
        assert_eq!(from4.scale(), 4);
        // Nonsense timings are ignored.
        let before = p.scale();
        p.record(3, f64::NAN);
        p.record(3, -1.0);
        assert_eq!(p.scale(), before);
    }
}
