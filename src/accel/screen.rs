//! Screen tiles: the image cut into small squares, each listing the objects whose outline seen
//! from the eye touches it, so that a primary ray is tested only against those (the first-hit
//! speed-up of Weghorst, Hooper and Greenberg, "Improved Computational Methods for Ray
//! Tracing", ACM TOG 3(1), 1984, with outlines in place of their item buffer).

use super::footprint::{hull, View};
use super::grid::{CandidateGrid, Layout, Outline};
use super::outlined::OutlinedGrid;
use crate::camera::Projection;
use crate::math::Real;
use crate::scene::Object;
use std::sync::Arc;

/// Side of a tile, in pixels.
const TILE: u32 = 8;

/// Primary samples an object's outline must serve to pay for itself: projecting an outline
/// costs far more than one primary sample saves by testing its tile's list instead of
/// searching the hierarchy, so outlines pay only over many samples per object. An image with
/// fewer samples than this many per object gets no outlines: one list of every object for the
/// whole image, and primary rays search the hierarchy.
const SAMPLES_PER_OUTLINE: u64 = 200;

/// Scenes of at most this many objects are always outlined: it costs next to nothing, and
/// adaptive sampling then knows where silhouettes are.
const ALWAYS_OUTLINED: usize = 64;

/// Margin around every outline, in pixels: far above the rounding of projected points, far
/// below a pixel.
const MARGIN: Real = 1e-4;

/// The candidates of each tile of an image seen through a camera projection.
#[derive(Clone, Debug)]
pub struct ScreenTiles {
    /// Half the image size: the grid is centred on the image.
    centre: (Real, Real),
    /// Over image coordinates relative to the centre; without outlines when they would not pay
    /// ([`Self::for_samples`]), then one tile listing every object.
    grid: OutlinedGrid,
}

/// One tile over any image listing all `objects` objects (lookups clamp to it): the tiles of
/// a scene whose images are not outlined, the same for every camera and size, so that a plan
/// builds it once for every frame ([`crate::accel::Plan::whole_scene_tiles`]).
pub fn whole_scene(objects: usize) -> CandidateGrid {
    CandidateGrid::everywhere(objects)
}

impl ScreenTiles {
    /// The tiles of a `width`×`height` image seen through `projection`, every object outlined.
    pub fn new(objects: &[Object], projection: &Projection, size: (u32, u32)) -> Self {
        Self::for_samples(objects, projection, size, u64::MAX, || {
            Arc::new(whole_scene(objects.len()))
        })
    }

    /// The tiles of a `width`×`height` image of about `samples` primary samples: outlined if
    /// the outlines pay for themselves (`SAMPLES_PER_OUTLINE` samples per object), else one
    /// list of every object, which leaves primary rays to the hierarchy and tells adaptive
    /// sampling that an outline may cross anywhere. The hits are the same either way. `whole`
    /// gives that list ([`whole_scene`]), kept per scene, not made per frame.
    pub fn for_samples(
        objects: &[Object],
        projection: &Projection,
        (width, height): (u32, u32),
        samples: u64,
        whole: impl FnOnce() -> Arc<CandidateGrid>,
    ) -> Self {
        let centre = (0.5 * width as Real, 0.5 * height as Real);
        let outlined = objects.len() <= ALWAYS_OUTLINED
            || (objects.len() as u64).saturating_mul(SAMPLES_PER_OUTLINE) <= samples;
        if !outlined {
            // A clone shares the lists.
            let grid = OutlinedGrid::without_outlines(CandidateGrid::clone(&whole()));
            return Self { centre, grid };
        }
        let view = View::of_image(projection, width, height);
        let outlines: Vec<Outline> = objects
            .iter()
            .map(|o| Outline {
                footprint: view.footprint(&hull(&*o.shape, view.origin)),
                margin: MARGIN,
                silhouette: o.shape.hull_is_silhouette(),
            })
            .collect();
        let layout = Layout {
            origin: [-centre.0, -centre.1],
            cell: [TILE as Real, TILE as Real],
            dims: (width.div_ceil(TILE), height.div_ceil(TILE)),
        };
        Self {
            centre,
            grid: OutlinedGrid::new(layout, outlines, MARGIN),
        }
    }

    /// Whether some object's outline passes through the image rectangle [x0, x1] × [y0, y1]:
    /// there a silhouette may cross, however thin the part of the object on one side of it,
    /// even where no sample saw it. Hidden outlines count too (the test knows nothing of
    /// depth), which costs samples, never misses.
    pub fn outline_crosses(&self, (x0, x1): (Real, Real), (y0, y1): (Real, Real)) -> bool {
        let x = (x0 - self.centre.0, x1 - self.centre.0);
        let y = (y0 - self.centre.1, y1 - self.centre.1);
        self.grid.outline_crosses(x, y, None)
    }

    /// The objects a primary ray through image position (`x`, `y`) may hit: its tile's list.
    /// Positions in one tile get the same slice, so comparing slices by address tells whether
    /// two positions share a tile.
    #[inline]
    pub fn candidates_at(&self, x: Real, y: Real) -> &[u32] {
        self.grid.at(x - self.centre.0, y - self.centre.1)
    }

    /// The objects the primary rays through pixel (`x`, `y`) may hit: the list of its tile,
    /// looked up once for all its samples.
    #[inline]
    pub fn pixel_candidates(&self, x: u32, y: u32) -> &[u32] {
        self.candidates_at(x as Real + 0.5, y as Real + 0.5)
    }

    /// The mean number of candidates per tile.
    pub fn mean_candidates(&self) -> Real {
        self.grid.mean_candidates()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use crate::material::Material;
    use crate::math::Vec3;
    use crate::shape::Sphere;

    #[test]
    fn outlines_are_made_only_where_the_samples_pay_for_them() {
        let objects: Vec<Object> = (0..100)
            .map(|i| {
                let c = Vec3::new(
                    (i % 10) as Real * 3.0 - 15.0,
                    (i / 10) as Real * 3.0 - 15.0,
                    -60.0,
                );
                Object::new(Sphere::new(c, 1.0), Material::default())
            })
            .collect();
        let projection = Camera::default().projection(64, 64);
        let whole = || Arc::new(whole_scene(objects.len()));
        let few = ScreenTiles::for_samples(&objects, &projection, (64, 64), 100 * 199, whole);
        let many = ScreenTiles::for_samples(&objects, &projection, (64, 64), 100 * 200, whole);
        // Without outlines every position lists every object, and an outline may cross anywhere.
        assert_eq!(few.candidates_at(3.0, 60.0).len(), 100);
        assert_eq!(
            few.candidates_at(-1e6, 1e9).len(),
            100,
            "anywhere, even off the image"
        );
        assert!(few.outline_crosses((0.0, 0.5), (0.0, 0.5)));
        // With them, a corner tile lists few, and no outline crosses the empty corner.
        assert!(many.candidates_at(0.5, 0.5).len() < 100);
        assert!(!many.outline_crosses((0.0, 0.5), (0.0, 0.5)));
        // Small scenes are always outlined.
        let small = ScreenTiles::for_samples(&objects[..10], &projection, (64, 64), 1, || {
            unreachable!("a small scene is outlined")
        });
        assert!(!small.outline_crosses((0.0, 0.5), (0.0, 0.5)));
    }
}
