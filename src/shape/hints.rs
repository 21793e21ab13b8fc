//! What the acceleration and adaptive sampling may ask of a shape beyond its geometry: where it
//! can appear seen from a point, whether it is a flat sheet, whether a ray leaving it can meet it
//! again, and how fine its texture is. Every answer has a conservative default, so a new shape
//! needs none of them to render correctly, only to render fast.

use super::SurfaceDetail;
use crate::math::{Real, Vec3};

/// A flat sheet's plane: a point on it and its unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flat {
    /// A point of the plane.
    pub point: Vec3,
    /// Its unit normal.
    pub normal: Vec3,
}

/// The optional knowledge of a shape ([`super::Shape`]'s supertrait).
pub trait Hints {
    /// Points such that every line from `viewpoint` through the surface passes through their
    /// convex hull: where the surface can appear as seen from there (the candidate grids of
    /// [`crate::accel`] are built from it). `None` (the default) lets the corners of the
    /// bounds stand for the shape.
    fn hull(&self, _viewpoint: Vec3) -> Option<Vec<Vec3>> {
        None
    }

    /// Whether the outline of [`Self::hull`] is the surface's silhouette from any viewpoint
    /// outside it, up to the hull's slack: every line through the outline meets the surface, so
    /// the surface's edges seen from there, and the edges of its shadow, lie along the outline
    /// alone. True of the convex shapes and the open cone, whose hulls are tight. The default,
    /// false, lets an edge be anywhere inside the outline, as a mesh's holes and concavities
    /// put them; adaptive sampling then refines wherever the object may appear.
    fn hull_is_silhouette(&self) -> bool {
        false
    }

    /// The centre and radius of a ball the surface is (a sphere); `None` for any other shape
    /// (the default). The plan tells solids that only look close by their boxes apart with it.
    fn ball(&self) -> Option<(Vec3, Real)> {
        None
    }

    /// The plane of a flat sheet; `None` for a surface that is not flat (the default).
    fn flat(&self) -> Option<Flat> {
        None
    }

    /// When a ray leaving the surface can meet it again. The default knows only flat sheets
    /// ([`Self::flat`]), which a ray leaving them never meets again, and claims nothing for
    /// other surfaces; the plan asks once per scene, and shadow rays skip the surface they
    /// start from where it says they cannot.
    fn reentry(&self) -> Reentry {
        if self.flat().is_some() {
            Reentry::Never
        } else {
            Reentry::Always
        }
    }

    /// Whether a ray leaving the surface, with `outward_dot_dir` the cosine between its
    /// direction and the outward normal there, can meet the surface again ([`Self::reentry`]).
    fn may_reenter(&self, outward_dot_dir: Real) -> bool {
        self.reentry().allows(outward_dot_dir)
    }

    /// The largest square (its diagonal, in world units) around `p` that cannot hide a cell of
    /// the texture of [`super::Shape::surface`] from corners that all lie in one cell: adaptive
    /// sampling does not take a square as flat if it is larger than this at a corner. Infinite
    /// for a plain surface.
    fn cell_radius(&self, _p: Vec3) -> Real {
        Real::INFINITY
    }

    /// The surface and cell radius at each of `points`, written to `out`, for a shape that
    /// gets both from one computation (the Julia plane: one orbit instead of two). Returns
    /// `false`, writing nothing, for a shape without one (the default). Callers ask
    /// [`super::Shape::surfaces_and_radii`], which falls back to one point at a time.
    fn surface_details(&self, _points: &[Vec3], _out: &mut [SurfaceDetail]) -> bool {
        false
    }
}

/// When a ray leaving a surface can meet the same surface again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reentry {
    /// A flat sheet: never.
    Never,
    /// A convex solid: only rays going inwards.
    Inwards,
    /// No claim: it may.
    Always,
}

impl Reentry {
    /// Whether a ray whose direction makes cosine `outward_dot_dir` with the outward normal
    /// may meet the surface again.
    #[inline]
    pub fn allows(self, outward_dot_dir: Real) -> bool {
        match self {
            Self::Never => false,
            Self::Inwards => outward_dot_dir <= 0.0,
            Self::Always => true,
        }
    }
}
