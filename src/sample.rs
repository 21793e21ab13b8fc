//! Where the samples of a pixel go and how they become its colour: N×N samples in every pixel
//! ([`uniform`]) or adaptive refinement ([`adaptive`]), their places inside the pixel set by a
//! [`pattern`] (the report's regular grid, 3.6, by default), both drawing their rays from the
//! [`Eye`] and tracing them in runs that share a screen tile
//! ([`crate::trace::Tracer::trace_primaries`]).

pub mod adaptive;
pub mod pattern;
pub mod uniform;

pub use adaptive::Adaptive;
pub use pattern::{Pattern, PixelPattern};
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

/// Whether two candidate lists are the same: by address first, since neighbouring samples
/// mostly share a tile and so the very slice, and comparing contents costs a `memcmp` call.
#[inline]
fn same_list(a: &[u32], b: &[u32]) -> bool {
    std::ptr::eq(a, b) || a == b
}

/// Calls `each(run, candidates)` for each run of consecutive `items` whose tiles (`tile_of`)
/// list the same objects, at most `max` items a run, in order: the runs the tracer traces side
/// by side. Each item's tile is looked up once. What `each` leaves of its run starts the next
/// one; `each` returns whether to go on.
fn for_each_tile_run<'t, I, F>(
    items: I,
    tile_of: F,
    max: usize,
    mut each: impl FnMut(TileRun<'_, 't, I, F>, &'t [u32]) -> bool,
) where
    I: Iterator,
    F: Fn(&I::Item) -> &'t [u32],
{
    let mut items = items.peekable();
    while let Some(first) = items.next() {
        let candidates = tile_of(&first);
        let run = TileRun {
            first: Some(first),
            items: &mut items,
            tile_of: &tile_of,
            candidates,
            left: max.max(1) - 1,
        };
        if !each(run, candidates) {
            return;
        }
    }
}

/// The items of one run of [`for_each_tile_run`]: its first, then those that follow in tiles
/// with the same candidates.
struct TileRun<'p, 't, I: Iterator, F> {
    first: Option<I::Item>,
    items: &'p mut std::iter::Peekable<I>,
    tile_of: &'p F,
    candidates: &'t [u32],
    /// How many more may follow the first.
    left: usize,
}

impl<'t, I: Iterator, F: Fn(&I::Item) -> &'t [u32]> Iterator for TileRun<'_, 't, I, F> {
    type Item = I::Item;

    #[inline]
    fn next(&mut self) -> Option<I::Item> {
        if let Some(first) = self.first.take() {
            return Some(first);
        }
        if self.left == 0 {
            return None;
        }
        let (tile_of, candidates) = (self.tile_of, self.candidates);
        let item = self
            .items
            .next_if(|item| same_list(tile_of(item), candidates))?;
        self.left -= 1;
        Some(item)
    }
}
