//! Geometry: the [`Shape`] trait every primitive implements, and the primitives themselves.
//!
//! This is the report's `scene_object_t` v-table (section 2) as a Rust trait: `intersect`,
//! `normal`, and a colour lookup that a shape may override (the Julia plane does). Shapes are
//! geometry only; [`crate::scene::Object`] joins a shape with its material. What only the
//! acceleration and adaptive sampling ask of a shape is in its supertrait [`Hints`]. A triangle
//! mesh ([`Mesh`]) is one shape holding its own hierarchy over its triangles, shared with the
//! other meshes placed from the same file ([`MeshData`]).

mod cone;
mod cuboid;
mod hints;
mod julia;
mod mesh;
mod plane;
mod sphere;

pub use cone::Cone;
pub use cuboid::Cuboid;
pub use hints::{Flat, Hints, Reentry};
pub use julia::{JuliaPlane, MAX_FILTER_SAMPLES};
pub use mesh::{Mesh, MeshData, MeshError};
pub use plane::{Checker, Plane};
pub use sphere::Sphere;

use crate::math::{Aabb, Color, Ray, Real, Similarity, Vec3};
use crate::texture::{Footprint, Uv};
use std::fmt::Debug;
use std::ops::Range;

/// The colour of a surface point and the cell of the texture it lies in (a checker square, a
/// Julia escape count; 0 for a plain surface).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Surface {
    /// The colour there.
    pub color: Color,
    /// The texture cell: adaptive sampling refines between samples in different cells,
    /// whatever their colours.
    pub cell: u32,
}

/// A surface point's [`Surface`] and how far around it the texture cell stays the same
/// ([`Hints::cell_radius`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceDetail {
    /// The colour and cell.
    pub surface: Surface,
    /// The cell radius, in world units.
    pub cell_radius: Real,
}

/// A surface a ray can hit.
///
/// Ray origins are already offset off their surface by [`crate::math::spawn_ray`], so shapes
/// accept any root inside the given parameter range and need no epsilon of their own.
pub trait Shape: Hints + Send + Sync + Debug {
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

    /// The outward unit normal where `ray` hit the surface, at `t` and point `p`: what a hit
    /// asks. [`Self::normal`] at `p` unless the point alone does not say which part was hit
    /// (a mesh finds its triangle from the ray).
    #[inline]
    fn normal_at(&self, _ray: &Ray, _t: Real, p: Vec3) -> Vec3 {
        self.normal(p)
    }

    /// A box holding the whole surface (every shape here is bounded).
    fn bounds(&self) -> Aabb;

    /// The surface colour and texture cell at `p`; `base` is the material's colour. Textures
    /// override this.
    fn surface(&self, _p: Vec3, base: Color) -> Surface {
        Surface {
            color: base,
            cell: 0,
        }
    }

    /// [`Self::surface`] at each of `points`, written to `out` (as long as `points`): the same
    /// answers as one call each. A texture that costs a loop per point (the Julia plane's
    /// escape time) overrides this to run several points' loops side by side.
    fn surfaces(&self, points: &[Vec3], base: Color, out: &mut [Surface]) {
        for (p, o) in points.iter().zip(out) {
            *o = self.surface(*p, base);
        }
    }

    /// The surface colour at `p` averaged over `footprint` (a box filter in the texture's own
    /// coordinates), and the texture cell at `p` itself; `base` is the material's colour. A
    /// footprint inside one cell of the texture gives [`Self::surface`] bit for bit. Plain
    /// surfaces, whose colour does not vary, need not override it.
    fn surface_over(&self, p: Vec3, _footprint: &Footprint, base: Color) -> Surface {
        self.surface(p, base)
    }

    /// [`Self::surface_over`] at each of `points` with its footprint, written to `out` (all
    /// three as long): the same answers as one call each, which a texture that costs a loop per
    /// point may compute side by side.
    fn surfaces_over(
        &self,
        points: &[Vec3],
        footprints: &[Footprint],
        base: Color,
        out: &mut [Surface],
    ) {
        for ((p, f), o) in points.iter().zip(footprints).zip(out) {
            *o = self.surface_over(*p, f, base);
        }
    }

    /// The normal of the plane the surface actually lies in where `ray` hit it at `t`, point
    /// `p`, whose shading normal ([`Self::normal_at`]) is `shading`: the same but for a smooth
    /// mesh, whose shading normals are interpolated across flat triangles. Footprints lie in
    /// this plane, since that is where neighbouring rays meet the surface.
    #[inline]
    fn geometric_normal(&self, _ray: &Ray, _t: Real, _p: Vec3, shading: Vec3) -> Vec3 {
        shading
    }

    /// How the unit normal turns when the hit point moves by `dp` along the surface, to first
    /// order: the derivative ∂n/∂p applied to `dp` (the shape operator; for a sphere of radius
    /// r, dp / r). `ray`, `t` and `p` are the hit's, as for [`Self::normal_at`]. Zero for flat
    /// surfaces, the default. Ray differentials need it to follow a footprint through a
    /// reflection or refraction (Igehy 1999, eq. 14–15).
    fn normal_change(&self, _ray: &Ray, _t: Real, _p: Vec3, _dp: Vec3) -> Vec3 {
        Vec3::ZERO
    }

    /// [`Self::surface`] and [`Hints::cell_radius`] at each of `points`, written to `out` (as
    /// long as `points`): from one computation where the shape has one
    /// ([`Hints::surface_details`]: the Julia plane's orbits), else point by point.
    fn surfaces_and_radii(&self, points: &[Vec3], base: Color, out: &mut [SurfaceDetail]) {
        if self.surface_details(points, out) {
            return;
        }
        for (&p, o) in points.iter().zip(out) {
            *o = SurfaceDetail {
                surface: self.surface(p, base),
                cell_radius: self.cell_radius(p),
            };
        }
    }

    /// The image-texture coordinates where `ray` hit the surface at `t`, point `p`
    /// ([`crate::texture::Uv`]: (0, 0) the image's top-left corner), and with a `footprint`
    /// their changes over its two axes; `None` for a surface that has none (the default), on
    /// which a scene refuses a texture. Moving the surface ([`Self::transformed`]) moves its
    /// coordinates with it.
    fn texture_uv(
        &self,
        _ray: &Ray,
        _t: Real,
        _p: Vec3,
        _footprint: Option<&Footprint>,
    ) -> Option<Uv> {
        None
    }

    /// Whether the surface colour varies over the surface (a checker, the Julia set), so that
    /// [`Self::surface_over`] can differ from [`Self::surface`]. False, the default, lets a
    /// filtered render skip the footprints of plain surfaces, and of scenes that have none.
    fn varies(&self) -> bool {
        false
    }

    /// Whether the surface bounds a solid, so that a ray entering it must leave through it
    /// again (refraction follows such rays inside). Open surfaces are thin sheets.
    fn encloses_volume(&self) -> bool {
        true
    }

    /// The same surface moved by `by`, its texture with it (a checker's squares scale with the
    /// quad): what [`crate::scene::Scene::transformed`] builds a moved scene from.
    fn transformed(&self, by: &Similarity) -> Box<dyn Shape>;

    /// Whether the surface blocks `ray` anywhere in `(0, t_max)`: the shadow-ray query.
    fn occludes(&self, ray: &Ray, t_max: Real) -> bool {
        self.intersect(ray, 0.0..t_max).is_some()
    }

    /// The shape as the first bounce's f32 lanes trace it ([`crate::lanes`]), if they can:
    /// asked once a frame, when the lanes are set up. None (the default) keeps every scene
    /// with this shape on the scalar path.
    fn lane_shape(&self) -> Option<crate::lanes::LaneShape> {
        None
    }
}
