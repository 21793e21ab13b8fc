//! Sampling and rendering: N×N supersampling of each pixel (report 3.6) or adaptive sampling
//! ([`crate::adaptive`]), rows traced in parallel
//! and handed to a consumer as they finish (the window, the PNG writer, the tests).
//!
//! The output is deterministic: every pixel is computed from its own fixed sample grid by a pure
//! function of the scene, so any thread count and any run give the same bytes.

use crate::accel::screen::ScreenTiles;
use crate::adaptive::{self, Adaptive};
use crate::camera::Camera;
use crate::image::to_bytes;
pub use crate::image::{Image, SampleMap};
use crate::math::{Color, Real};
use crate::plan::Plan;
use crate::scene::Scene;
use crate::stats::RayCounts;
use crate::trace::{Tracer, PIXEL_BATCH};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// What to render and how.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// N of the N×N subpixel grid, 1 or more.
    pub samples: u32,
    /// Worker threads; 0 means one per core.
    pub threads: usize,
}

impl Default for RenderSettings {
    /// The report's 1000×1000 image with 2×2 supersampling on every core.
    fn default() -> Self {
        Self {
            width: 1000,
            height: 1000,
            samples: 2,
            threads: 0,
        }
    }
}

/// What a finished render measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderStats {
    /// Wall time of the render, in seconds.
    pub seconds: f64,
    /// Worker threads used.
    pub threads: usize,
    /// Rays cast, by kind.
    pub rays: RayCounts,
    /// The adaptive settings, if the render sampled adaptively.
    pub adaptive: Option<Adaptive>,
}

/// Why a render did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The image has no pixels or the sample grid is empty.
    #[error("nothing to render: image {width}x{height} with {samples}x{samples} samples")]
    Empty {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Requested N.
        samples: u32,
    },
    /// The worker threads could not be started.
    #[error("cannot start {threads} render threads: {source}")]
    ThreadPool {
        /// Requested thread count.
        threads: usize,
        /// Why.
        source: rayon::ThreadPoolBuildError,
    },
    /// The cancel flag was raised before the last row finished.
    #[error("render cancelled")]
    Cancelled,
}

/// A scene prepared for rendering at one size and sampling rate.
pub struct Renderer<'a> {
    scene: &'a Scene,
    /// The camera's projection for this image size, with the candidates of each screen tile.
    tiles: ScreenTiles,
    settings: RenderSettings,
    /// Adaptive sampling with `settings.samples` as the finest grid, instead of uniform N×N.
    adaptive: Option<Adaptive>,
}

impl<'a> Renderer<'a> {
    /// Prepares `scene` for rendering with `settings`.
    pub fn new(scene: &'a Scene, settings: RenderSettings) -> Result<Self, RenderError> {
        Self::with_camera(scene, &scene.camera, settings)
    }

    /// Prepares `scene` for rendering with `settings`, seen through `camera` instead of the
    /// scene's own (the interactive window moves the camera; the scene is shared and not cloned).
    pub fn with_camera(
        scene: &'a Scene,
        camera: &Camera,
        settings: RenderSettings,
    ) -> Result<Self, RenderError> {
        if settings.width == 0 || settings.height == 0 || settings.samples == 0 {
            return Err(RenderError::Empty {
                width: settings.width,
                height: settings.height,
                samples: settings.samples,
            });
        }
        Ok(Self {
            scene,
            tiles: ScreenTiles::new(
                &scene.objects,
                camera.projection(settings.width, settings.height),
                (settings.width, settings.height),
            ),
            settings,
            adaptive: None,
        })
    }

    /// Samples adaptively (see [`crate::adaptive`]): `threshold` is the largest channel
    /// difference between a pixel's first samples that still counts as flat, and N of the
    /// settings is the finest grid a pixel may reach.
    pub fn adaptive(mut self, threshold: Real) -> Self {
        self.adaptive = Some(Adaptive {
            threshold,
            finest: self.settings.samples,
        });
        self
    }

    /// The adaptive settings, if sampling adaptively.
    pub fn sampling(&self) -> Option<Adaptive> {
        self.adaptive
    }

    /// The settings this renderer was made with.
    pub fn settings(&self) -> RenderSettings {
        self.settings
    }

    /// The 8-bit colour of pixel (`x`, `y`): the mean of its N×N samples, each clamped to [0, 1]
    /// first so that an over-bright highlight cannot bleed into its neighbours. No gamma is
    /// applied: colours are shown as the report's program showed them.
    pub fn pixel(&self, x: u32, y: u32, tracer: &mut Tracer<'_>) -> [u8; 3] {
        let mut px = [0; 3];
        let candidates = self.tiles.pixel_candidates(x, y);
        self.pixels(x, y, candidates, tracer, &mut px);
        px
    }

    /// [`Self::pixel`] for the pixels from (`x`, `y`) on that `out` (3 bytes a pixel) has
    /// room for, all of which lie in tiles with the same `candidates`. Their samples go to the
    /// tracer as one batch, so that the hit search and the Julia orbits of several pixels run
    /// side by side; each pixel's samples are still summed in row order, the order of the sum.
    fn pixels(&self, x: u32, y: u32, candidates: &[u32], tracer: &mut Tracer<'_>, out: &mut [u8]) {
        let n = self.settings.samples;
        let per_pixel = (n * n) as usize;
        let step = 1.0 / n as Real;
        let projection = self.tiles.projection();
        let count = out.len() / 3;
        // One flat range rather than nested iterators, which did not inline (a tenth of the
        // time went to `FlatMap::next`).
        let rays = (0..count as u32 * n * n).map(|k| {
            let (dx, k) = (k / (n * n), k % (n * n));
            let (i, j) = (k % n, k / n);
            let sx = (x + dx) as Real + (i as Real + 0.5) * step;
            let sy = y as Real + (j as Real + 0.5) * step;
            projection.ray(sx, sy)
        });
        let mut sums = [Color::ZERO; PIXEL_BATCH];
        tracer.primary_pixels(rays, candidates, per_pixel, &mut sums[..count]);
        for (px, sum) in out.chunks_exact_mut(3).zip(&sums) {
            px.copy_from_slice(&to_bytes(*sum / per_pixel as Real));
        }
    }

    /// Renders row `y` into `row` (`width * 3` bytes). Returns `false`, leaving the row partly
    /// written, if `cancel` was raised: it is checked per run of pixels batched together (at
    /// most [`PIXEL_BATCH`] samples), so that even a 16×16 row of a large image stops within a
    /// few milliseconds.
    pub fn render_row(
        &self,
        y: u32,
        row: &mut [u8],
        tracer: &mut Tracer<'_>,
        cancel: &AtomicBool,
    ) -> bool {
        let n = self.settings.samples as usize;
        let per_batch = (PIXEL_BATCH / (n * n)).max(1);
        let width = (row.len() / 3) as u32;
        let mut x = 0;
        while x < width {
            if cancel.load(Ordering::Relaxed) {
                return false;
            }
            // The run of pixels from x on whose tiles list the same objects.
            let candidates = self.tiles.pixel_candidates(x, y);
            let mut end = x + 1;
            while end < width
                && ((end - x) as usize) < per_batch
                && self.tiles.pixel_candidates(end, y) == candidates
            {
                end += 1;
            }
            let out = &mut row[3 * x as usize..3 * end as usize];
            self.pixels(x, y, candidates, tracer, out);
            x = end;
        }
        true
    }

    /// Renders every row on the worker threads and calls `on_row(y, bytes)` as each finishes.
    ///
    /// Workers take the next unclaimed row from a shared counter, so rows complete roughly top to
    /// bottom, as a person reads, whatever the thread count. Raising `cancel` stops the workers
    /// within a pixel; rows they had not finished are not reported.
    pub fn render_streaming(
        &self,
        cancel: &AtomicBool,
        on_row: impl Fn(u32, &[u8]) + Sync,
    ) -> Result<RenderStats, RenderError> {
        self.render_streaming_counted(cancel, |y, row, _| on_row(y, row))
    }

    /// [`Self::render_streaming`], also handing on each row's primary samples per pixel (as in
    /// [`SampleMap`]): `on_row(y, bytes, samples)`.
    pub fn render_streaming_counted(
        &self,
        cancel: &AtomicBool,
        on_row: impl Fn(u32, &[u8], &[u32]) + Sync,
    ) -> Result<RenderStats, RenderError> {
        let threads = self.settings.threads;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("whitted-render-{i}"))
            .build()
            .map_err(|source| RenderError::ThreadPool { threads, source })?;
        let start = Instant::now();
        let next_row = AtomicU32::new(0);
        let totals = Mutex::new(RayCounts::default());
        let (width, height) = (self.settings.width, self.settings.height);
        let plan = Plan::new(self.scene);
        let shadows_only_others =
            plan.shadows_only_others(self.scene, self.tiles.projection().eye());
        pool.broadcast(|_| {
            let mut tracer = Tracer::with_plan(self.scene, &plan);
            if let Some(adaptive) = &self.adaptive {
                // Bands of rows, claimed in order, so that corner rows are shared.
                let mut buffers = adaptive::Buffers::new(width, adaptive.finest);
                loop {
                    let y0 = next_row.fetch_add(adaptive::BAND, Ordering::Relaxed);
                    if y0 >= height {
                        break;
                    }
                    if !adaptive::render_band(
                        adaptive,
                        &self.tiles,
                        &plan,
                        &shadows_only_others,
                        &mut tracer,
                        (width, height),
                        y0,
                        &mut buffers,
                        cancel,
                        &on_row,
                    ) {
                        break;
                    }
                }
                *totals.lock().unwrap_or_else(|e| e.into_inner()) += tracer.counts;
                return;
            }
            let mut row = vec![0u8; width as usize * 3];
            let n = self.settings.samples;
            let spent = vec![n * n; width as usize];
            loop {
                let y = next_row.fetch_add(1, Ordering::Relaxed);
                if y >= height || !self.render_row(y, &mut row, &mut tracer, cancel) {
                    break;
                }
                on_row(y, &row, &spent);
            }
            *totals.lock().unwrap_or_else(|e| e.into_inner()) += tracer.counts;
        });
        if cancel.load(Ordering::Relaxed) {
            return Err(RenderError::Cancelled);
        }
        Ok(RenderStats {
            seconds: start.elapsed().as_secs_f64(),
            threads: pool.current_num_threads(),
            rays: totals.into_inner().unwrap_or_else(|e| e.into_inner()),
            adaptive: self.adaptive,
        })
    }

    /// For each pixel in row order, whether its four corners lie on one object whose pattern has
    /// detail finer than the pixel (deep in a Julia set, far checkers): where a mean of corners
    /// cannot stand for the pixel, so every sampler must spend samples inside. Traced on the
    /// calling thread, for measurements such as the quality benchmark's.
    pub fn pattern_limited_pixels(&self) -> Vec<bool> {
        let plan = Plan::new(self.scene);
        let mut tracer = Tracer::with_plan(self.scene, &plan);
        adaptive::pattern_limited(
            &self.tiles,
            &mut tracer,
            (self.settings.width, self.settings.height),
        )
    }

    /// Renders the whole image, calling `on_row(y)` after each row (for progress).
    pub fn render(&self, on_row: impl Fn(u32) + Sync) -> Result<(Image, RenderStats), RenderError> {
        let (image, _, stats) = self.render_collected(on_row, false)?;
        Ok((image, stats))
    }

    /// [`Self::render`], and the primary samples each pixel took.
    pub fn render_with_sample_map(
        &self,
        on_row: impl Fn(u32) + Sync,
    ) -> Result<(Image, SampleMap, RenderStats), RenderError> {
        let (image, samples, stats) = self.render_collected(on_row, true)?;
        let map = SampleMap {
            width: image.width,
            height: image.height,
            samples,
        };
        Ok((image, map, stats))
    }

    /// The whole image, and the samples per pixel if `count` (empty otherwise).
    fn render_collected(
        &self,
        on_row: impl Fn(u32) + Sync,
        count: bool,
    ) -> Result<(Image, Vec<u32>, RenderStats), RenderError> {
        let (width, height) = (self.settings.width, self.settings.height);
        let stride = width as usize * 3;
        let pixels = Mutex::new(vec![0u8; stride * height as usize]);
        let counts = Mutex::new(if count {
            vec![0u32; width as usize * height as usize]
        } else {
            Vec::new()
        });
        let never = AtomicBool::new(false);
        let stats = self.render_streaming_counted(&never, |y, row, spent| {
            let start = y as usize * stride;
            pixels.lock().unwrap_or_else(|e| e.into_inner())[start..start + stride]
                .copy_from_slice(row);
            if count {
                let start = y as usize * width as usize;
                counts.lock().unwrap_or_else(|e| e.into_inner())[start..start + spent.len()]
                    .copy_from_slice(spent);
            }
            on_row(y);
        })?;
        let pixels = pixels.into_inner().unwrap_or_else(|e| e.into_inner());
        let counts = counts.into_inner().unwrap_or_else(|e| e.into_inner());
        Ok((
            Image {
                width,
                height,
                pixels,
            },
            counts,
            stats,
        ))
    }
}

/// Renders `scene` with `settings` on the calling side, without progress: the library's one-call
/// entry point for tests and benchmarks.
pub fn render_image(scene: &Scene, settings: RenderSettings) -> Result<Image, RenderError> {
    Ok(Renderer::new(scene, settings)?.render(|_| {})?.0)
}
