//! Rendering: the lines of an image (rows, or columns as the report's program went) traced in
//! parallel, each sampled uniformly (report 3.6) or adaptively ([`crate::sample`]), and handed
//! to a consumer as they finish (the window, the image writer, the tests).
//!
//! The output is deterministic: every pixel is computed from its own fixed samples by a pure
//! function of the scene, so any thread count and any run give the same bytes.

use crate::accel::{Plan, PlanEdges};
use crate::camera::Camera;
use crate::edges::{Anywhere, EdgeOracle};
pub use crate::image::{Image, Line, Order, SampleMap};
use crate::lanes::LaneScene;
use crate::math::{Real, Vec3};
use crate::region::Region;
use crate::sample::adaptive::{self, Refinement};
use crate::sample::{Adaptive, Eye, Pattern, Uniform};
use crate::scene::Scene;
use crate::stats::RayCounts;
use crate::texture::TextureFilter;
use crate::trace::Tracer;
use crate::visibility::{Linear, Visibility};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// What to render and how.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// N: N×N samples per pixel (the finest grid, for adaptive sampling), 1 or more.
    pub n: u32,
    /// Worker threads; 0 means one per core.
    pub threads: usize,
    /// Where in a pixel its samples lie (uniform N×N, and the finest cells of adaptive
    /// refinement); the report's grid by default.
    pub pattern: Pattern,
    /// Whether textures are point sampled (the report's way, the default) or filtered by
    /// each sample's footprint.
    pub texture_filter: TextureFilter,
    /// Whether the first bounce of primary rays runs in f32 lanes where the scene allows.
    pub lanes: Lanes,
}

/// How the first bounce of primary rays is traced ([`crate::lanes`]): in eight f32 lanes where
/// the scene's shapes have a lane form, with every sample the lanes are unsure of traced again
/// in f64; or all in f64.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Lanes {
    /// Lanes where the scene allows, AVX2 where the CPU has it.
    #[default]
    Auto,
    /// Lanes where the scene allows, in the portable build (SSE), even where the CPU has AVX2.
    Portable,
    /// Every ray in f64, as the report traces them.
    Off,
}

impl Lanes {
    /// The lane form of `scene` seen from `eye`, if these settings and the scene allow one.
    pub fn scene(self, scene: &Scene, eye: Vec3) -> Option<LaneScene> {
        if self == Lanes::Off {
            return None;
        }
        let mut lanes = LaneScene::lower(scene, eye)?;
        lanes.portable = self == Lanes::Portable;
        Some(lanes)
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Lanes::Auto => "auto",
            Lanes::Portable => "portable",
            Lanes::Off => "off",
        }
    }
}

impl Default for RenderSettings {
    /// The report's 1000×1000 image with 2×2 supersampling on every core.
    fn default() -> Self {
        Self {
            width: 1000,
            height: 1000,
            n: 2,
            threads: 0,
            pattern: Pattern::Grid,
            texture_filter: TextureFilter::None,
            lanes: Lanes::Auto,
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
    /// The pixels rendered: the whole image, or the region asked for ([`Renderer::region`]).
    pub region: Region,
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
    #[error("cannot start {threads} render threads")]
    ThreadPool {
        /// Requested thread count.
        threads: usize,
        /// Why.
        source: rayon::ThreadPoolBuildError,
    },
    /// The cancel flag was raised before the last row finished.
    #[error("render cancelled")]
    Cancelled,
    /// The region asked for does not lie within the image.
    #[error("region {region} of a {width}x{height} image")]
    Region {
        /// The region.
        region: Region,
        /// The image width.
        width: u32,
        /// The image height.
        height: u32,
        /// Why it does not fit.
        source: crate::region::RegionError,
    },
}

/// The worker threads renders run on. A window keeps one for its whole life, so that a frame
/// does not pay for starting threads; a headless render makes its own.
pub struct Workers {
    pool: rayon::ThreadPool,
}

impl Workers {
    /// Starts `threads` workers; 0 means one per core.
    pub fn new(threads: usize) -> Result<Self, RenderError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("whitted-render-{i}"))
            .build()
            .map_err(|source| RenderError::ThreadPool { threads, source })?;
        Ok(Self { pool })
    }

    /// How many workers there are.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
}

/// What every frame of one scene shares, built once: the scene, its plan (light buffers,
/// hierarchy, the objects' reach into solids) and the workers. The window keeps one for its
/// life and swaps the scene in it when the scene file is saved; `--fps-test` renders from one.
pub struct Stage {
    scene: Arc<Scene>,
    plan: Plan,
    workers: Workers,
}

impl Stage {
    /// Plans `scene` and starts `threads` workers (0: one per core).
    pub fn new(scene: Arc<Scene>, threads: usize) -> Result<Self, RenderError> {
        Ok(Self {
            plan: Plan::new(&scene),
            scene,
            workers: Workers::new(threads)?,
        })
    }

    /// The scene.
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
    }

    /// The worker threads.
    pub fn threads(&self) -> usize {
        self.workers.threads()
    }

    /// Replaces the scene (a reloaded file) and plans it, keeping the workers.
    pub fn set_scene(&mut self, scene: Arc<Scene>) {
        self.plan = Plan::new(&scene);
        self.scene = scene;
    }

    /// A frame seen through `camera` with `settings` (whose `threads` are the stage's). A camera
    /// farther out than the plan serves gets a new plan first ([`Plan::reaching`]), kept for
    /// the frames after it.
    pub fn renderer(
        &mut self,
        camera: &Camera,
        settings: RenderSettings,
    ) -> Result<Renderer<'_>, RenderError> {
        if !self.plan.serves(camera.eye) {
            self.plan = Plan::reaching(&self.scene, camera.eye);
        }
        Renderer::shared(&self.scene, &self.plan, &self.workers, camera, settings)
    }
}

/// A value a renderer either owns (built for one render) or borrows (shared by many frames).
enum Held<'a, T> {
    Own(T),
    Lent(&'a T),
}

impl<T> std::ops::Deref for Held<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        match self {
            Held::Own(value) => value,
            Held::Lent(value) => value,
        }
    }
}

/// A scene prepared for rendering at one size and sampling rate.
pub struct Renderer<'a> {
    scene: &'a Scene,
    /// The scene-time plan: per scene, not per frame.
    plan: Held<'a, Plan>,
    workers: Held<'a, Workers>,
    /// The camera prepared for this image size.
    eye: Eye,
    settings: RenderSettings,
    /// Adaptive sampling with `settings.n` as the finest grid, instead of uniform N×N.
    adaptive: Option<Adaptive>,
    /// Rows or columns.
    order: Order,
    /// The seed of a random pattern's numbers.
    seed: u32,
    /// The pixels to render: the whole image unless [`Self::region`] says otherwise.
    region: Region,
    /// The first bounce in f32 lanes, for this camera, if the settings and scene allow.
    lanes: Option<LaneScene>,
}

impl<'a> Renderer<'a> {
    /// Prepares `scene` for rendering with `settings`.
    pub fn new(scene: &'a Scene, settings: RenderSettings) -> Result<Self, RenderError> {
        Self::with_camera(scene, &scene.camera, settings)
    }

    /// Prepares `scene` for rendering with `settings`, seen through `camera` instead of the
    /// scene's own, with its own plan and workers.
    pub fn with_camera(
        scene: &'a Scene,
        camera: &Camera,
        settings: RenderSettings,
    ) -> Result<Self, RenderError> {
        check(settings)?;
        let plan = Plan::seen_from(scene, camera.eye);
        let workers = Workers::new(settings.threads)?;
        Ok(Self::build(
            scene,
            Held::Own(plan),
            Held::Own(workers),
            camera,
            settings,
        ))
    }

    /// Prepares a frame of `scene` seen through `camera`, sharing a `plan` of the scene and the
    /// `workers` with other frames (the window's), so that it costs only its rays and the
    /// camera's screen tiles. `settings.threads` is the workers'. A camera the plan does not
    /// serve ([`Plan::serves`]) gets a plan of its own ([`Plan::reaching`]).
    pub fn shared(
        scene: &'a Scene,
        plan: &'a Plan,
        workers: &'a Workers,
        camera: &Camera,
        settings: RenderSettings,
    ) -> Result<Self, RenderError> {
        check(settings)?;
        let plan = if plan.serves(camera.eye) {
            Held::Lent(plan)
        } else {
            Held::Own(Plan::reaching(scene, camera.eye))
        };
        Ok(Self::build(
            scene,
            plan,
            Held::Lent(workers),
            camera,
            settings,
        ))
    }

    fn build(
        scene: &'a Scene,
        plan: Held<'a, Plan>,
        workers: Held<'a, Workers>,
        camera: &Camera,
        settings: RenderSettings,
    ) -> Self {
        let settings = RenderSettings {
            threads: workers.threads(),
            ..settings
        };
        let eye = Eye::for_samples(
            scene,
            &plan,
            camera,
            (settings.width, settings.height),
            // The most a render of these settings casts (adaptive sampling casts fewer).
            settings.width as u64 * settings.height as u64 * (settings.n as u64).pow(2),
        );
        Self {
            lanes: settings.lanes.scene(scene, camera.eye),
            scene,
            plan,
            workers,
            eye,
            settings,
            adaptive: None,
            order: Order::Rows,
            seed: 0,
            region: Region::whole((settings.width, settings.height)),
        }
    }

    /// Renders only `region` of the image: the image handed back, and the lines handed on, are
    /// the region's, numbered from its top-left pixel, and each pixel is the one the whole
    /// image has there, byte for byte. No sampler looks past a pixel's own corners (adaptive
    /// refinement shares corners between neighbours, but each corner is a pure function of its
    /// position), so no apron of pixels around the region is needed.
    pub fn region(mut self, region: Region) -> Result<Self, RenderError> {
        let (width, height) = (self.settings.width, self.settings.height);
        self.region = region
            .within((width, height))
            .map_err(|source| RenderError::Region {
                region,
                width,
                height,
                source,
            })?;
        Ok(self)
    }

    /// The pixels this renderer renders.
    pub fn rendered_region(&self) -> Region {
        self.region
    }

    /// Samples adaptively (see [`crate::sample::adaptive`]): `threshold` is the largest channel
    /// difference between a pixel's first samples that still counts as flat, and N of the
    /// settings is the finest grid a pixel may reach.
    pub fn adaptive(mut self, threshold: Real) -> Self {
        self.adaptive = Some(Adaptive { threshold });
        self
    }

    /// Renders in `order`: rows (the default) or columns. The pixels are the same either way.
    pub fn order(mut self, order: Order) -> Self {
        self.order = order;
        self
    }

    /// Draws a random pattern's numbers ([`Pattern::Jittered`], [`Pattern::Sobol`]) from
    /// `seed` instead of 0: another seed gives independent samples (the quality benchmark's
    /// reference is the mean of two). The grid and the rotated grid have no randomness.
    pub fn seed(mut self, seed: u32) -> Self {
        self.seed = seed;
        self
    }

    /// The number of lines the image (or its region) is rendered in: rows or columns.
    pub fn lines(&self) -> u32 {
        self.order.lines(self.region.size()).0
    }

    /// The adaptive settings, if sampling adaptively.
    pub fn sampling(&self) -> Option<Adaptive> {
        self.adaptive
    }

    /// The settings this renderer was made with.
    pub fn settings(&self) -> RenderSettings {
        self.settings
    }

    /// Renders every line (row or column, [`Self::order`]) on the worker threads and calls
    /// `on_line(line, bytes)` as each finishes.
    ///
    /// Workers take the next unclaimed line from a shared counter, so lines complete roughly in
    /// order (top to bottom, or left to right), whatever the thread count. Raising `cancel`
    /// stops the workers within a pixel; lines they had not finished are not reported.
    pub fn render_streaming(
        &self,
        cancel: &AtomicBool,
        on_line: impl Fn(Line, &[u8]) + Sync,
    ) -> Result<RenderStats, RenderError> {
        self.render_streaming_counted(cancel, |line, bytes, _| on_line(line, bytes))
    }

    /// [`Self::render_streaming`], also handing on each line's primary samples per pixel (as
    /// in [`SampleMap`]): `on_line(line, bytes, samples)`.
    pub fn render_streaming_counted(
        &self,
        cancel: &AtomicBool,
        on_line: impl Fn(Line, &[u8], &[u32]) + Sync,
    ) -> Result<RenderStats, RenderError> {
        // Only adaptive sampling asks where edges are; a uniform frame of a crowd does not pay
        // for the per-object answers.
        if self.adaptive.is_none() {
            return self.render_over(&*self.plan, &Anywhere, cancel, on_line);
        }
        let eye = self.eye.projection().eye();
        let edges = PlanEdges::new(&self.plan, self.scene, eye, self.eye.tiles());
        self.render_over(&*self.plan, &edges, cancel, on_line)
    }

    /// [`Self::render_with_sample_map`] through the reference: every ray answered by
    /// [`Linear`], and adaptive sampling told that outlines and shadow edges may pass anywhere
    /// ([`Anywhere`]). Slow; for tests that hold the plan to it.
    pub fn render_reference(&self) -> Result<(Image, SampleMap, RenderStats), RenderError> {
        self.collect(|on_line| {
            let never = AtomicBool::new(false);
            self.render_over(&Linear, &Anywhere, &never, on_line)
        })
    }

    /// The texture filter the samplers use: the settings', unless no object's colour varies
    /// over its surface, when filtering would change nothing and its differentials are skipped.
    fn texture_filter(&self) -> TextureFilter {
        match self.settings.texture_filter {
            TextureFilter::None => TextureFilter::None,
            filter if self.scene.objects.iter().any(|o| o.varies()) => filter,
            _ => TextureFilter::None,
        }
    }

    /// Renders every line on the workers, asking `visibility` what rays meet and `edges` where
    /// adaptive sampling may take a square as flat.
    fn render_over<V: Visibility, O: EdgeOracle>(
        &self,
        visibility: &V,
        edges: &O,
        cancel: &AtomicBool,
        on_line: impl Fn(Line, &[u8], &[u32]) + Sync,
    ) -> Result<RenderStats, RenderError> {
        let start = Instant::now();
        let next_line = AtomicU32::new(0);
        let totals = Mutex::new(RayCounts::default());
        let n = self.settings.n;
        let refinement = self.adaptive.map(|adaptive| Refinement {
            adaptive,
            n,
            eye: &self.eye,
            edges,
            size: self.region.size(),
            origin: self.region.origin(),
            pattern: self.settings.pattern,
            seed: self.seed,
            filter: self.texture_filter(),
        });
        self.workers.pool.broadcast(|_| {
            let mut tracer = Tracer::new(self.scene, visibility).with_lanes(self.lanes.as_ref());
            match &refinement {
                Some(refinement) => {
                    self.adaptive_lines(refinement, &mut tracer, &next_line, cancel, &on_line)
                }
                None => self.uniform_lines(&mut tracer, &next_line, cancel, &on_line),
            }
            *totals.lock().unwrap_or_else(|e| e.into_inner()) += tracer.counts;
        });
        if cancel.load(Ordering::Relaxed) {
            return Err(RenderError::Cancelled);
        }
        Ok(RenderStats {
            seconds: start.elapsed().as_secs_f64(),
            threads: self.settings.threads,
            rays: totals.into_inner().unwrap_or_else(|e| e.into_inner()),
            adaptive: self.adaptive,
            region: self.region,
        })
    }

    /// One worker's share of an adaptive render: bands of lines, claimed in order from
    /// `next_line`, so that corner lines are shared.
    fn adaptive_lines<V: Visibility, O: EdgeOracle>(
        &self,
        refinement: &Refinement<'_, O>,
        tracer: &mut Tracer<'_, V>,
        next_line: &AtomicU32,
        cancel: &AtomicBool,
        on_line: &(impl Fn(Line, &[u8], &[u32]) + Sync),
    ) {
        let (lines, along) = self.order.lines(self.region.size());
        let mut buffers = adaptive::Buffers::new(along, self.settings.n);
        loop {
            let first = next_line.fetch_add(adaptive::BAND, Ordering::Relaxed);
            let band = (self.order, first);
            if first >= lines
                || !refinement.render_band(tracer, band, &mut buffers, cancel, on_line)
            {
                return;
            }
        }
    }

    /// One worker's share of a uniform render: lines claimed in order from `next_line`.
    fn uniform_lines<V: Visibility>(
        &self,
        tracer: &mut Tracer<'_, V>,
        next_line: &AtomicU32,
        cancel: &AtomicBool,
        on_line: &(impl Fn(Line, &[u8], &[u32]) + Sync),
    ) {
        let n = self.settings.n;
        let uniform = Uniform {
            n,
            pattern: self.settings.pattern,
            seed: self.seed,
            filter: self.texture_filter(),
            origin: self.region.origin(),
        };
        let (lines, along) = self.order.lines(self.region.size());
        let mut bytes = vec![0u8; along as usize * 3];
        let spent = vec![n * n; along as usize];
        loop {
            let index = next_line.fetch_add(1, Ordering::Relaxed);
            if index >= lines {
                return;
            }
            let line = self.order.line(index);
            if !uniform.render_line(&self.eye, line, &mut bytes, tracer, cancel) {
                return;
            }
            on_line(line, &bytes, &spent);
        }
    }

    /// For each pixel in row order, whether its four corners lie on one object whose pattern has
    /// detail finer than the pixel (deep in a Julia set, far checkers): where a mean of corners
    /// cannot stand for the pixel, so every sampler must spend samples inside. Traced on the
    /// calling thread, for measurements such as the quality benchmark's.
    pub fn pattern_limited_pixels(&self) -> Vec<bool> {
        let mut tracer = Tracer::new(self.scene, &*self.plan);
        adaptive::texture_limited(
            &self.eye,
            &mut tracer,
            (self.settings.width, self.settings.height),
        )
    }

    /// Renders the whole image, calling `on_line(line)` after each row or column (for
    /// progress).
    pub fn render(
        &self,
        on_line: impl Fn(Line) + Sync,
    ) -> Result<(Image, RenderStats), RenderError> {
        let (image, _, stats) = self.render_with_sample_map(on_line)?;
        Ok((image, stats))
    }

    /// [`Self::render`], and the primary samples each pixel took.
    pub fn render_with_sample_map(
        &self,
        on_line: impl Fn(Line) + Sync,
    ) -> Result<(Image, SampleMap, RenderStats), RenderError> {
        self.collect(|store| {
            let never = AtomicBool::new(false);
            self.render_streaming_counted(&never, |line, bytes, spent| {
                store(line, bytes, spent);
                on_line(line);
            })
        })
    }

    /// The image and sample map that `render` fills through the line consumer it is handed.
    fn collect(
        &self,
        render: impl FnOnce(&(dyn Fn(Line, &[u8], &[u32]) + Sync)) -> Result<RenderStats, RenderError>,
    ) -> Result<(Image, SampleMap, RenderStats), RenderError> {
        let (width, height) = self.region.size();
        let pixels = width as usize * height as usize;
        let image = Mutex::new(Image {
            width,
            height,
            pixels: vec![0u8; pixels * 3],
        });
        let samples = Mutex::new(vec![0u32; pixels]);
        let stats = render(&|line, bytes, spent| {
            image
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .store_line(line, bytes);
            let mut samples = samples.lock().unwrap_or_else(|e| e.into_inner());
            for (k, &n) in line.indices(width, spent.len() as u32).zip(spent) {
                samples[k] = n;
            }
        })?;
        let image = image.into_inner().unwrap_or_else(|e| e.into_inner());
        let map = SampleMap {
            width,
            height,
            samples: samples.into_inner().unwrap_or_else(|e| e.into_inner()),
        };
        Ok((image, map, stats))
    }
}

/// Why `settings` cannot be rendered, if they cannot.
fn check(settings: RenderSettings) -> Result<(), RenderError> {
    if settings.width == 0 || settings.height == 0 || settings.n == 0 {
        return Err(RenderError::Empty {
            width: settings.width,
            height: settings.height,
            samples: settings.n,
        });
    }
    Ok(())
}

/// Renders `scene` with `settings` on the calling side, without progress: the library's one-call
/// entry point for tests and benchmarks.
pub fn render_image(scene: &Scene, settings: RenderSettings) -> Result<Image, RenderError> {
    Ok(Renderer::new(scene, settings)?.render(|_| {})?.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use crate::scene::default_scene;

    fn settings() -> RenderSettings {
        RenderSettings {
            width: 48,
            height: 40,
            n: 2,
            threads: 2,
            ..RenderSettings::default()
        }
    }

    fn image(renderer: &Renderer<'_>) -> Image {
        renderer.render(|_| {}).unwrap().0
    }

    #[test]
    fn a_stage_renders_every_camera_as_a_fresh_renderer_does() {
        let scene = Arc::new(default_scene());
        let mut stage = Stage::new(scene.clone(), 2).unwrap();
        let home = scene.camera.clone();
        let cameras = [
            home.clone(),
            Camera {
                eye: Vec3::new(30.0, 20.0, -10.0),
                ..home.clone()
            },
            // Far beyond the scene camera's reach: the stage plans again for it.
            Camera {
                eye: Vec3::new(0.0, 50.0, 4000.0),
                fov_y_deg: 2.0,
                ..home.clone()
            },
            home,
        ];
        for camera in &cameras {
            let fresh = Renderer::with_camera(&scene, camera, settings()).unwrap();
            let shared = stage.renderer(camera, settings()).unwrap();
            assert_eq!(image(&shared), image(&fresh), "{camera:?}");
        }
        assert!(
            stage.plan.serves(cameras[2].eye),
            "re-planned for the far eye"
        );
        assert_eq!(stage.threads(), 2);
    }

    #[test]
    fn a_stage_takes_a_new_scene_and_keeps_its_workers() {
        let mut stage = Stage::new(Arc::new(default_scene()), 1).unwrap();
        let mut other = default_scene();
        other.objects.truncate(3);
        let other = Arc::new(other);
        stage.set_scene(other.clone());
        assert!(Arc::ptr_eq(stage.scene(), &other));
        let camera = other.camera.clone();
        let shared = image(&stage.renderer(&camera, settings()).unwrap());
        assert_eq!(shared, render_image(&other, settings()).unwrap());
        assert_ne!(shared, render_image(&default_scene(), settings()).unwrap());
        assert_eq!(stage.threads(), 1);
    }

    #[test]
    fn a_shared_renderer_reports_the_workers_threads() {
        let scene = default_scene();
        let plan = Plan::new(&scene);
        let workers = Workers::new(3).unwrap();
        let zero = RenderSettings {
            threads: 0,
            ..settings()
        };
        let renderer = Renderer::shared(&scene, &plan, &workers, &scene.camera, zero).unwrap();
        assert_eq!(renderer.settings().threads, 3);
        let (_, stats) = renderer.render(|_| {}).unwrap();
        assert_eq!(stats.threads, 3);
        let empty = RenderSettings {
            width: 0,
            ..settings()
        };
        assert!(Renderer::shared(&scene, &plan, &workers, &scene.camera, empty).is_err());
    }
}
