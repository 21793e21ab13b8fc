//! The interactive raytracer without window types: preview frames (1 sample per pixel at a
//! reduced resolution, upscaled nearest-neighbour to the image size), the adaptive choice of that
//! resolution from the last frame times, the `--fps-test` benchmark that replays a scripted orbit
//! of previews headless, and the small helpers of the window's keys (the key list, the name of a
//! saved PNG).
//!
//! The window (`src/window.rs`) renders exactly these previews, so the benchmark measures what a
//! person moving the camera waits for, short of the copy to the screen.

use crate::camera::Camera;
use crate::math::Real;
use crate::metrics::{median, percentile, Digest};
use crate::orbit::scripted_orbit;
use crate::render::{Image, RenderError, RenderSettings, RenderStats, Renderer};
use crate::scene::Scene;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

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

/// Packs an RGB pixel as softbuffer's 0x00RRGGBB.
#[inline]
pub fn pack(rgb: &[u8]) -> u32 {
    (rgb[0] as u32) << 16 | (rgb[1] as u32) << 8 | rgb[2] as u32
}

/// Unpacks 0x00RRGGBB pixels into an RGB image.
pub fn unpack(pixels: &[u32], width: u32, height: u32) -> Image {
    Image {
        width,
        height,
        pixels: pixels
            .iter()
            .flat_map(|p| [(p >> 16) as u8, (p >> 8) as u8, *p as u8])
            .collect(),
    }
}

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

/// Renders a preview of `scene` through `camera`: 1 sample per pixel at `settings.width /
/// scale` by `settings.height / scale` (rounded up), upscaled nearest-neighbour to the full
/// `settings` size by the render workers as each row finishes. `settings.samples` is ignored.
/// Raising `cancel` stops it within a pixel.
pub fn render_preview(
    scene: &Scene,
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
        samples: 1,
        threads: settings.threads,
    };
    let renderer =
        Renderer::with_camera(scene, &preview_camera(camera, width, height, scale), small)?;
    // The preview block grid overhangs the image by up to scale-1 pixels; split it evenly.
    let (off_x, off_y) = ((pw * scale - width) / 2, (ph * scale - height) / 2);
    let out: Vec<AtomicU32> = (0..width as usize * height as usize)
        .map(|_| AtomicU32::new(0))
        .collect();
    let (w, s) = (width as usize, scale as usize);
    let mut stats = renderer.render_streaming(cancel, |j, rgb| {
        // One expanded row, then copied to every image row this preview row covers.
        let row: Vec<u32> = rgb
            .chunks_exact(3)
            .flat_map(|px| std::iter::repeat_n(pack(px), s))
            .skip(off_x as usize)
            .take(w)
            .collect();
        let first = (j * scale).saturating_sub(off_y);
        let last = ((j + 1) * scale).saturating_sub(off_y).min(height);
        for y in first..last {
            let start = y as usize * w;
            for (slot, &p) in out[start..start + w].iter().zip(&row) {
                slot.store(p, Ordering::Relaxed);
            }
        }
    })?;
    // The workers have been joined: their stores are visible here.
    let pixels = out.into_iter().map(AtomicU32::into_inner).collect();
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
    /// A whole preview frame ([`render_preview`]) at this scale, shown when complete.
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
    samples: u32,
    camera: u64,
    shown: u64,
    achieved: Quality,
    running: Option<Task>,
    next_id: u64,
    scale: PreviewScale,
}

impl Schedule {
    /// A schedule for a `width`×`height` image at N = `samples`.
    pub fn new(width: u32, height: u32, samples: u32) -> Self {
        Self {
            samples: samples.max(1),
            camera: 0,
            shown: 0,
            achieved: Quality::Nothing,
            running: None,
            next_id: 0,
            scale: PreviewScale::new(width, height),
        }
    }

    /// The N wanted now.
    pub fn samples(&self) -> u32 {
        self.samples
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
        self.shown == self.camera && self.achieved == Quality::Full(self.samples)
    }

    /// Whether the screen shows an older camera than the current one.
    pub fn behind(&self) -> bool {
        self.shown != self.camera
    }

    /// The camera moved.
    pub fn camera_changed(&mut self) {
        self.camera += 1;
    }

    /// The user chose N; returns whether it changed.
    pub fn set_samples(&mut self, samples: u32) -> bool {
        let changed = samples.max(1) != self.samples;
        self.samples = samples.max(1);
        changed
    }

    /// Whether `task` still improves the screen. Previews always do (see the type's docs).
    fn useful(&self, task: &Task) -> bool {
        match task.kind {
            TaskKind::Preview { .. } => true,
            TaskKind::Refine { samples, .. } => {
                task.camera == self.camera && (samples == self.samples || samples == 1)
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
                Quality::Full(n) if n == self.samples => return None,
                // First the whole image sharp at 1 sample, which is quick, then N×N.
                Quality::Preview(_) if self.samples > 1 => 1,
                _ => self.samples,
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

/// The window's controls, printed by H.
pub const KEY_HELP: &str = "\
whitted controls:
  left drag                      orbit around the look-at point
  right drag, shift + left drag  pan (middle drag too)
  wheel                          dolly towards / away from the look-at point
  W A S D, arrow keys (hold)     fly forward, left, back, right
  Page Up / Page Down (hold)     fly up / down
  R                              reset to the scene's camera
  1 ... 8                        set N (N x N samples per pixel) and re-render
  P                              save the image as a PNG in the working directory
  H                              this list
  Esc, Q                         quit
While the camera moves, frames are 1 sample per pixel at reduced resolution; when it stops,
the image refines to full resolution and N x N samples, row by row.";

/// The file name a snapshot taken at `time` gets: `whitted-YYYYMMDD-HHMMSS.png`, in UTC.
pub fn snapshot_name(time: SystemTime) -> String {
    let secs = time.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rest) = (secs / 86_400, secs % 86_400);
    let (year, month, day) = civil_from_days(days as i64);
    format!(
        "whitted-{year:04}{month:02}{day:02}-{:02}{:02}{:02}.png",
        rest / 3600,
        rest / 60 % 60,
        rest % 60
    )
}

/// A path in `dir` for a snapshot taken at `time` that no file has yet: the
/// [`snapshot_name`], with `-2`, `-3`, ... before the extension if several are taken within
/// a second.
pub fn snapshot_path(dir: &Path, time: SystemTime) -> PathBuf {
    let name = snapshot_name(time);
    let stem = name.trim_end_matches(".png");
    (1..)
        .map(|i| match i {
            1 => dir.join(&name),
            _ => dir.join(format!("{stem}-{i}.png")),
        })
        .find(|p| !p.exists())
        .unwrap_or_else(|| dir.join(name.clone()))
}

/// The proleptic Gregorian date of `days` since 1970-01-01 (Howard Hinnant's algorithm), so
/// that a timestamp needs no date library.
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::render_image;
    use crate::scene::default_scene;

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
        let scene = default_scene();
        let settings = RenderSettings {
            width: 60,
            height: 40,
            samples: 1,
            threads: 2,
        };
        let never = AtomicBool::new(false);
        let preview = render_preview(&scene, &scene.camera, settings, 1, &never).unwrap();
        let image = render_image(&scene, settings).unwrap();
        assert_eq!(unpack(&preview.pixels, 60, 40), image);
    }

    #[test]
    fn previews_upscale_blocks_of_the_matching_coarse_render() {
        // At a scale that divides the size, the preview is the coarse 1x1 render, each pixel
        // repeated over its block.
        let scene = default_scene();
        let never = AtomicBool::new(false);
        let settings = RenderSettings {
            width: 90,
            height: 60,
            samples: 1,
            threads: 2,
        };
        let preview = render_preview(&scene, &scene.camera, settings, 3, &never).unwrap();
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
        let scene = default_scene();
        let never = AtomicBool::new(false);
        for (side, scale) in [(100u32, 3u32), (103, 7), (101, 5)] {
            let settings = RenderSettings {
                width: side,
                height: side,
                samples: 1,
                threads: 2,
            };
            let full = render_image(&scene, settings).unwrap();
            let preview = render_preview(&scene, &scene.camera, settings, scale, &never).unwrap();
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
            // of view), which flips a few pixels on the Julia set's chaotic boundary (measured:
            // 97% to 99.7% match).
            assert!(
                aligned >= 0.95,
                "{side}/{scale}: {aligned} of block centres match"
            );
            // The check can tell: one pixel off matches far less (measured: 15% to 21%).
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

    fn refine(samples: u32, first: bool) -> TaskKind {
        TaskKind::Refine { samples, first }
    }

    #[test]
    fn start_up_renders_the_full_image_directly() {
        let mut s = Schedule::new(1000, 1000, 4);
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
        let mut s = Schedule::new(1000, 1000, 4);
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
        let mut s = Schedule::new(1000, 1000, 16);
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
        let mut s = Schedule::new(1000, 1000, 2);
        let t = s.next(false).unwrap();
        s.refine_done(t.id, true);
        s.camera_changed();
        let p = s.next(false).unwrap();
        s.preview_done(p.id, Some((4, 0.005)));
        let r1 = s.next(false).unwrap();
        assert!(s.set_samples(3));
        assert!(!s.set_samples(3));
        assert_eq!(s.stale(), None, "the 1x1 step is on the way to any N");
        assert!(s.refine_done(r1.id, true));
        let r3 = s.next(false).unwrap();
        assert_eq!(r3.kind, refine(3, false));
        s.set_samples(5);
        assert_eq!(s.stale(), Some(r3));
        assert!(!s.refine_done(r3.id, false));
        assert_eq!(s.next(false).unwrap().kind, refine(5, false));
    }

    #[test]
    fn holding_a_key_holds_refinement_back() {
        let mut s = Schedule::new(500, 500, 2);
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
            let mut s = Schedule::new(1000, 1000, 1 + random(8) as u32);
            let mut camera = 0;
            let mut shown = 0;
            for _ in 0..100 {
                match random(6) {
                    0 => {
                        s.camera_changed();
                        camera += 1;
                    }
                    1 => {
                        s.set_samples(1 + random(8) as u32);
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
        assert!(a.median_ms > 0.0 && a.p95_ms >= a.median_ms);
        let line = a.line();
        assert!(line.starts_with("fps-test: 6 frames, median "), "{line}");
        assert!(fps_test(&scene, 64, 48, 0, 2).is_err());
    }

    #[test]
    fn snapshot_names_are_utc_timestamps() {
        let t = UNIX_EPOCH + Duration::from_secs(1_709_210_096); // 2024-02-29 12:34:56 UTC
        assert_eq!(snapshot_name(t), "whitted-20240229-123456.png");
        assert_eq!(snapshot_name(UNIX_EPOCH), "whitted-19700101-000000.png");
        let t = UNIX_EPOCH + Duration::from_secs(951_782_400); // 2000-02-29 00:00:00
        assert_eq!(snapshot_name(t), "whitted-20000229-000000.png");
    }

    #[test]
    fn snapshot_paths_do_not_overwrite() {
        let dir = std::env::temp_dir().join(format!("whitted-snap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = UNIX_EPOCH + Duration::from_secs(1_000_000_000);
        let first = snapshot_path(&dir, t);
        assert_eq!(first, dir.join(snapshot_name(t)));
        std::fs::write(&first, b"taken").unwrap();
        let second = snapshot_path(&dir, t);
        assert_ne!(second, first);
        assert!(second.to_string_lossy().ends_with("-2.png"), "{second:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
