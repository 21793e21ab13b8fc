//! Where the samples of a pixel go and how they become its colour: N×N samples in every pixel
//! ([`uniform`]) or adaptive refinement ([`adaptive`]), their places inside the pixel set by a
//! [`pattern`] (the report's regular grid, 3.6, by default), both drawing their rays from the
//! [`Eye`] and tracing them as batches of [`primary`] samples.

pub mod adaptive;
pub mod pattern;
pub mod primary;
pub mod uniform;

pub use adaptive::Adaptive;
pub use pattern::{Pattern, PixelPattern};
pub use primary::{FirstHit, Primaries, PrimarySample, ShadowBits, ShadowHint, PIXEL_BATCH};
pub use uniform::Uniform;

use crate::accel::screen::ScreenTiles;
use crate::accel::Plan;
use crate::camera::{Camera, Projection};
use crate::math::{Ray, Real};
use crate::scene::Scene;

/// The camera prepared for one image size: its projection, which turns image positions into
/// primary rays, and the screen tiles, which list the objects each of those rays may hit.
#[derive(Clone, Debug)]
pub struct Eye {
    projection: Projection,
    tiles: ScreenTiles,
}

impl Eye {
    /// `camera` looking at `scene` for a `width`×`height` image.
    pub fn new(scene: &Scene, camera: &Camera, size: (u32, u32)) -> Self {
        let projection = camera.projection(size.0, size.1);
        let tiles = ScreenTiles::new(&scene.objects, &projection, size);
        Self { projection, tiles }
    }

    /// [`Self::new`] for an image of about `samples` primary samples, which decides whether the
    /// screen tiles outline the objects ([`ScreenTiles::for_samples`]): a preview of a scene of
    /// thousands of objects does not pay for outlines its few rays cannot use.
    /// `plan` is the scene's, which keeps the tiles of images that are not outlined.
    pub fn for_samples(
        scene: &Scene,
        plan: &Plan,
        camera: &Camera,
        (width, height): (u32, u32),
        samples: u64,
    ) -> Self {
        let projection = camera.projection(width, height);
        let tiles = ScreenTiles::for_samples(
            &scene.objects,
            &projection,
            (width, height),
            samples,
            || plan.whole_scene_tiles(),
        );
        Self { projection, tiles }
    }

    /// The camera's projection.
    pub fn projection(&self) -> &Projection {
        &self.projection
    }

    /// The screen tiles.
    pub fn tiles(&self) -> &ScreenTiles {
        &self.tiles
    }

    /// The primary ray through image position (`x`, `y`), in pixels from the top-left corner.
    #[inline]
    pub fn ray(&self, x: Real, y: Real) -> Ray {
        self.projection.ray(x, y)
    }
}
