//! Geometry: the [`Shape`] trait every primitive implements, and the primitives themselves.
//!
//! This is the report's `scene_object_t` v-table (section 2) as a Rust trait: `intersect`,
//! `normal`, and a colour lookup that a shape may override (the Julia plane does). Shapes are
//! geometry only; [`crate::scene::Object`] joins a shape with its material.

mod cone;
mod cube;
mod julia;
mod plane;
mod sphere;

pub use cone::Cone;
pub use cube::Cube;
pub use julia::JuliaPlane;
pub use plane::{Checker, Plane};
pub use sphere::Sphere;

use crate::math::Aabb;
use crate::math::{Color, Ray, Real, Vec3};
use std::fmt::Debug;
use std::ops::Range;

/// A surface a ray can hit.
///
/// Ray origins are already offset off their surface by [`crate::math::spawn_ray`], so shapes
/// accept any root inside the given parameter range and need no epsilon of their own.
pub trait Shape: Send + Sync + Debug {
    /// The smallest ray parameter `t` in `t_range` at which `ray` meets the surface. The range
    /// starts at 0 or later: the ray is a half-line, and shapes may reject what lies behind it
    /// before solving for `t`.
    fn intersect(&self, ray: &Ray, t_range: Range<Real>) -> Option<Real>;

    /// [`Self::intersect`] of each of `rays` in `0..t_max[k]`: where ray k hits, `t_max[k]`
    /// becomes the hit's `t` and `nearest[k]` becomes `index`. One candidate tested against a
    /// whole batch in one call: the rays' tests are independent, so, unlike a ray's tests of one
    /// candidate after another (each bounded by the last hit), they overlap in the pipeline.
    fn intersect_each(&self, rays: &[Ray], index: u32, t_max: &mut [Real], nearest: &mut [u32]) {
        for ((ray, t), n) in rays.iter().zip(t_max).zip(nearest) {
            if let Some(hit) = self.intersect(ray, 0.0..*t) {
                *t = hit;
                *n = index;
            }
        }
    }

    /// The outward unit normal at `p`, a point on the surface.
    fn normal(&self, p: Vec3) -> Vec3;

    /// A box holding the whole surface (every shape here is bounded).
    fn bounds(&self) -> Aabb;

    /// The surface colour at `p`; `base` is the material's colour. Patterns override this.
    fn color(&self, p: Vec3, base: Color) -> Color {
        self.surface(p, base).0
    }

    /// The surface colour at `p` and the cell of the pattern it lies in (a checker square, a
    /// Julia escape count; 0 for a plain surface). Adaptive sampling refines between samples in
    /// different cells, whatever their colours.
    fn surface(&self, _p: Vec3, base: Color) -> (Color, u32) {
        (base, 0)
    }

    /// [`Self::surface`] at each of `points`, written to `out` (as long as `points`): the same
    /// answers as one call each. A pattern that costs a loop per point (the Julia plane's
    /// escape time) overrides this to run several points' loops side by side.
    fn surfaces(&self, points: &[Vec3], base: Color, out: &mut [(Color, u32)]) {
        for (p, o) in points.iter().zip(out) {
            *o = self.surface(*p, base);
        }
    }

    /// The largest square (its diagonal, in world units) around `p` that cannot hide a cell of
    /// the pattern of [`Self::surface`] from corners that all lie in one cell: adaptive
    /// sampling does not take a square as flat if it is larger than this at a corner. Infinite
    /// for a plain surface.
    fn pattern_radius(&self, _p: Vec3) -> Real {
        Real::INFINITY
    }

    /// [`Self::surface`] and [`Self::pattern_radius`] at `p` together, for a shape that gets
    /// both from one computation (the Julia plane: one orbit instead of two).
    fn surface_and_radius(&self, p: Vec3, base: Color) -> (Color, u32, Real) {
        let (color, cell) = self.surface(p, base);
        (color, cell, self.pattern_radius(p))
    }

    /// [`Self::surface_and_radius`] at each of `points`, written to `out`, as
    /// [`Self::surfaces`] does for [`Self::surface`].
    fn surfaces_and_radii(&self, points: &[Vec3], base: Color, out: &mut [(Color, u32, Real)]) {
        for (p, o) in points.iter().zip(out) {
            *o = self.surface_and_radius(*p, base);
        }
    }

    /// Whether the surface bounds a solid, so that a ray entering it must leave through it
    /// again (refraction follows such rays inside). Open surfaces are thin sheets.
    fn encloses_volume(&self) -> bool {
        true
    }

    /// Points such that every line from `viewpoint` through the surface passes through their
    /// convex hull: where the surface can appear as seen from there (the candidate grids of
    /// [`crate::accel`] are built from it). The corners of the bounds always qualify; shapes
    /// offer tighter sets.
    fn hull(&self, _viewpoint: Vec3) -> Vec<Vec3> {
        self.bounds().padded().corners().to_vec()
    }

    /// The plane a flat sheet lies in, as a point on it and its unit normal; `None` for a
    /// surface that is not flat (the default).
    fn plane(&self) -> Option<(Vec3, Vec3)> {
        None
    }

    /// When a ray leaving the surface can meet it again. The default knows only flat sheets
    /// ([`Self::plane`]), which a ray leaving them never meets again, and claims nothing for
    /// other surfaces; the plan asks once per render, and shadow rays skip the surface they
    /// start from where it says they cannot.
    fn reentry(&self) -> Reentry {
        if self.plane().is_some() {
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

    /// Whether the surface blocks `ray` anywhere in `(0, t_max)`: the shadow-ray query.
    fn occludes(&self, ray: &Ray, t_max: Real) -> bool {
        self.intersect(ray, 0.0..t_max).is_some()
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
