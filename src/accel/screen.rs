//! Screen tiles: the image cut into small squares, each listing the objects whose outline seen
//! from the eye touches it, so that a primary ray is tested only against those (the first-hit
//! speed-up of Weghorst, Hooper and Greenberg, "Improved Computational Methods for Ray
//! Tracing", ACM TOG 3(1), 1984, with outlines in place of their item buffer).

use super::footprint::Footprint;
use super::grid::CandidateGrid;
use crate::camera::Projection;
use crate::math::{Ray, Real};
use crate::scene::Object;

/// Side of a tile, in pixels.
const TILE: u32 = 8;

/// Margin around every outline, in pixels: far above the rounding of projected points, far
/// below a pixel.
const MARGIN: Real = 1e-4;

/// A camera projection with the candidates of each tile of its image.
#[derive(Clone, Debug)]
pub struct ScreenTiles {
    projection: Projection,
    /// Half the image size: the grid is centred on the image.
    centre: (Real, Real),
    grid: CandidateGrid,
}

impl ScreenTiles {
    /// The tiles of a `width`×`height` image seen through `projection`.
    pub fn new(objects: &[Object], projection: Projection, (width, height): (u32, u32)) -> Self {
        let view = projection.view(width, height);
        let footprints: Vec<(u32, Footprint, Real)> = objects
            .iter()
            .enumerate()
            .map(|(i, o)| (i as u32, view.footprint(&o.shape.hull(view.origin)), MARGIN))
            .collect();
        let centre = (0.5 * width as Real, 0.5 * height as Real);
        let grid = CandidateGrid::new(
            [-centre.0, -centre.1],
            [TILE as Real, TILE as Real],
            (width.div_ceil(TILE), height.div_ceil(TILE)),
            &footprints,
        );
        Self {
            projection,
            centre,
            grid,
        }
    }

    /// The projection the tiles were made for.
    pub fn projection(&self) -> &Projection {
        &self.projection
    }

    /// The primary ray through image position (`x`, `y`) and the objects it may hit.
    #[inline]
    pub fn sample(&self, x: Real, y: Real) -> (Ray, &[u32]) {
        let candidates = self.grid.at(x - self.centre.0, y - self.centre.1);
        (self.projection.ray(x, y), candidates)
    }

    /// The mean number of candidates per tile.
    pub fn mean_candidates(&self) -> Real {
        self.grid.mean_candidates()
    }
}
