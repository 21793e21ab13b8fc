//! A triangle mesh: one shape holding its triangles and its own bounding-volume hierarchy, so
//! that a ray costs about log N triangle tests, and a scene sees it as a single object.
//!
//! The triangles and hierarchy ([`MeshData`], in the file's coordinates) are shared by every
//! object that names one file; each [`Mesh`] is that data and a similarity placing it in the
//! world, and takes rays into the file's coordinates rather than copying the triangles.
//!
//! Rays meet triangles by the watertight test of Woop, Benthin and Wald ("Watertight
//! Ray/Triangle Intersection", JCGT 2(1), 2013): a ray that passes exactly through an edge or
//! a vertex shared by several triangles hits at least one of them, so a closed mesh has no
//! pinholes for light or refraction to slip through. Normals are the triangles' own, or the
//! file's vertex normals interpolated across each triangle (smooth shading), kept on the
//! triangle's geometric side.

use super::{Hints, Reentry, Shape};
use crate::bvh::Bvh;
use crate::math::{Aabb, Ray, Real, Similarity, Vec3};
use crate::texture::{Footprint, Uv};
use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

/// Why triangles do not make a mesh.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum MeshError {
    /// No triangle with an area.
    #[error("has no triangles (or only degenerate ones)")]
    Empty,
    /// More triangles than a 32-bit index can name.
    #[error("has {0} triangles, more than 2^32 - 1")]
    TooLarge(usize),
}

/// A mesh's triangles as its file gives them, in the file's own coordinates, with their normals,
/// texture coordinates and hierarchy: what every object naming the file shares (through an
/// `Arc`), each placing it in the world by its own transform ([`Mesh`]).
#[derive(Debug)]
pub struct MeshData {
    /// The corners of each triangle, counter-clockwise seen from outside, in the hierarchy's
    /// leaf order (so that a leaf's triangles sit side by side in memory).
    triangles: Vec<[Vec3; 3]>,
    /// Unit normals at the corners of each triangle, for smooth shading; empty for flat.
    normals: Vec<[Vec3; 3]>,
    /// Texture coordinates (u, v) at the corners of each triangle, in image terms (v = 0 at
    /// the image's top: the OBJ file's `vt` v turned over); empty for none.
    uvs: Vec<[[Real; 2]; 3]>,
    hierarchy: Bvh,
    bounds: Aabb,
    /// Whether every edge is shared by exactly two triangles: the mesh bounds a solid.
    closed: bool,
}

/// A triangle mesh placed in the world: shared [`MeshData`] and the similarity that takes the
/// file's coordinates to the world's. Rays are taken into the file's coordinates to meet the
/// triangles, and what a hit gives (normals, their changes, texture gradients) is taken back,
/// so every object naming one file costs one copy of its triangles and hierarchy.
///
/// The ray's direction is taken back unnormalised, Rᵀ d / s for the placement x ↦ s R x + T:
/// then o' + t d' is the preimage of o + t d for every t, so the ray parameter is the world's
/// and needs no conversion either way. A mesh placed by the identity passes rays and answers
/// through untouched, bit for bit what triangles given in world coordinates give.
#[derive(Clone, Debug)]
pub struct Mesh {
    data: Arc<MeshData>,
    /// File to world; `None` for the identity.
    placement: Option<Similarity>,
    /// The box of the placed triangles' corners (not the placed box of the file's: a rotation
    /// would make that larger).
    bounds: Aabb,
}

/// A ray prepared for the watertight test: the axis it runs most along (kz), the two others
/// (kx, ky, swapped so that the winding is kept), and the shear that maps it onto +z.
struct Sheared {
    origin: Vec3,
    k: [usize; 3],
    shear: [Real; 3],
}

impl Sheared {
    fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Self {
            origin: ray.origin,
            k: [kx, ky, kz],
            shear: [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]],
        }
    }

    /// The ray parameter of the hit on `tri` within `t_range`, and its barycentric weights of
    /// the three corners.
    #[inline]
    fn hit(&self, tri: &[Vec3; 3], t_range: &Range<Real>) -> Option<(Real, [Real; 3])> {
        let [kx, ky, kz] = self.k;
        let [sx, sy, sz] = self.shear;
        // Each corner relative to the origin and sheared: the same numbers for a corner
        // whichever triangle it belongs to, which is what makes shared edges watertight.
        let project = |p: Vec3| {
            let p = p - self.origin;
            (p[kx] - sx * p[kz], p[ky] - sy * p[kz], sz * p[kz])
        };
        let (ax, ay, az) = project(tri[0]);
        let (bx, by, bz) = project(tri[1]);
        let (cx, cy, cz) = project(tri[2]);
        // Edge functions; a neighbour computes the same products for a shared edge, negated.
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let t = (u * az + v * bz + w * cz) / det;
        (t > t_range.start && t < t_range.end).then(|| (t, [u / det, v / det, w / det]))
    }
}

impl MeshData {
    /// The mesh of `triangles` (corners counter-clockwise seen from outside), with `normals`
    /// at their corners or none (flat shading), and texture coordinates (u, v) at their
    /// corners in image terms ((0, 0) the top-left corner, [`crate::texture::Uv`]) or none.
    /// Triangles without area are left out, with their normals and coordinates; normals of
    /// zero length fall back to the triangle's.
    pub fn new(
        triangles: Vec<[Vec3; 3]>,
        normals: Option<Vec<[Vec3; 3]>>,
        uvs: Option<Vec<[[Real; 2]; 3]>>,
    ) -> Result<Self, MeshError> {
        let area = |t: &[Vec3; 3]| (t[1] - t[0]).cross(t[2] - t[0]).length();
        let keep: Vec<usize> = (0..triangles.len())
            .filter(|&i| area(&triangles[i]) > 0.0)
            .collect();
        if keep.is_empty() {
            return Err(MeshError::Empty);
        }
        if keep.len() > u32::MAX as usize {
            return Err(MeshError::TooLarge(keep.len()));
        }
        let closed = is_closed(keep.iter().map(|&i| &triangles[i]));
        let boxes: Vec<Aabb> = keep
            .iter()
            .map(|&i| Aabb::from_points(triangles[i]).padded())
            .collect();
        let (hierarchy, order) = Bvh::new(&boxes).into_leaf_ordered();
        let sorted: Vec<[Vec3; 3]> = order.iter().map(|&k| triangles[keep[k as usize]]).collect();
        let normals = normals.map_or_else(Vec::new, |normals| {
            order
                .iter()
                .map(|&k| {
                    let i = keep[k as usize];
                    let flat = face_normal(&triangles[i]);
                    normals[i].map(|n| n.try_normalize().unwrap_or(flat))
                })
                .collect()
        });
        let uvs = uvs.map_or_else(Vec::new, |uvs| {
            order.iter().map(|&k| uvs[keep[k as usize]]).collect()
        });
        let bounds = sorted
            .iter()
            .fold(Aabb::EMPTY, |b, t| b.union(&Aabb::from_points(*t)));
        Ok(Self {
            triangles: sorted,
            normals,
            uvs,
            hierarchy,
            bounds,
            closed,
        })
    }

    /// The number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether there are no triangles (never: [`Self::new`] refuses that).
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Whether every edge is shared by exactly two triangles, so that the mesh bounds a solid
    /// (and can be glass).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// Whether the file's normals shade it smoothly.
    pub fn is_smooth(&self) -> bool {
        !self.normals.is_empty()
    }

    /// Whether the mesh has texture coordinates, so that it can carry an image texture.
    pub fn has_uvs(&self) -> bool {
        !self.uvs.is_empty()
    }

    /// The box of the triangles, in the file's coordinates.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Every corner of every triangle (a corner shared by several triangles once for each).
    fn corners(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.triangles.iter().flatten().copied()
    }

    /// The triangle `ray` hit at `t` and the hit's barycentric weights: the ray searched again
    /// within a few ulps of `t`, which finds the triangle hit there (or, through an edge, its
    /// neighbour, which agrees with it along the edge).
    fn triangle_at(&self, ray: &Ray, t: Real) -> Option<(usize, [Real; 3])> {
        let slack = 4.0 * Real::EPSILON * t.abs() + Real::MIN_POSITIVE;
        self.nearest(ray, (t - slack).max(0.0)..t + slack)
            .map(|(_, i, weights)| (i, weights))
    }

    /// The nearest hit of `ray` within `t_range`: its `t`, triangle and barycentric weights.
    fn nearest(&self, ray: &Ray, t_range: Range<Real>) -> Option<(Real, usize, [Real; 3])> {
        let sheared = Sheared::new(ray);
        let mut nearest = None;
        let start = t_range.start;
        self.hierarchy.traverse(ray, t_range.end, |i, t_max| {
            match sheared.hit(&self.triangles[i], &(start..t_max)) {
                Some((t, weights)) => {
                    nearest = Some((t, i, weights));
                    Some(t)
                }
                None => Some(t_max),
            }
        });
        nearest
    }

    /// Whether `ray` meets a triangle in `(0, t_max)`.
    fn occludes(&self, ray: &Ray, t_max: Real) -> bool {
        let sheared = Sheared::new(ray);
        let mut blocked = false;
        self.hierarchy.traverse(ray, t_max, |i, t| {
            if sheared.hit(&self.triangles[i], &(0.0..t)).is_some() {
                blocked = true;
                None
            } else {
                Some(t)
            }
        });
        blocked
    }

    /// The normal of the triangle nearest to `p`, for a point alone (no ray to find it by).
    fn nearest_face_normal(&self, p: Vec3) -> Vec3 {
        let distance = |t: &[Vec3; 3]| {
            let n = face_normal(t);
            let inside = (0..3).all(|k| (t[(k + 1) % 3] - t[k]).cross(p - t[k]).dot(n) >= 0.0);
            if inside {
                (p - t[0]).dot(n).abs()
            } else {
                t.iter()
                    .map(|c| (p - *c).length())
                    .fold(Real::INFINITY, Real::min)
            }
        };
        let nearest = (0..self.triangles.len())
            .min_by(|&a, &b| distance(&self.triangles[a]).total_cmp(&distance(&self.triangles[b])))
            .unwrap_or(0);
        face_normal(&self.triangles[nearest])
    }

    /// The shading normal of triangle `i` at barycentric `weights`: its corners' normals
    /// interpolated, or the face's.
    fn shading_normal(&self, i: usize, weights: [Real; 3]) -> Vec3 {
        let flat = face_normal(&self.triangles[i]);
        let Some(corners) = self.normals.get(i) else {
            return flat;
        };
        let smooth = (corners[0] * weights[0] + corners[1] * weights[1] + corners[2] * weights[2])
            .try_normalize()
            .unwrap_or(flat);
        // A shading normal that turns past the surface would put the lit side behind it.
        if smooth.dot(flat) > 0.0 {
            smooth
        } else {
            flat
        }
    }

    /// The change of [`Self::shading_normal`] of triangle `i` at `weights` along `dp`. The
    /// smooth normal normalise(Σ wᵢ nᵢ) changes with the barycentric weights: a move
    /// dp = ∂w₁ e₁ + ∂w₂ e₂ in the triangle's plane (e₁ = b − a, e₂ = c − a, ∂w₀ = −∂w₁ − ∂w₂)
    /// solved from its Gram system, then ∂n = (∂m − n (n·∂m)) / |m|. Flat triangles, and
    /// smooth normals that [`Self::shading_normal`] replaced by the face's, do not turn.
    fn normal_change(&self, i: usize, weights: [Real; 3], dp: Vec3) -> Vec3 {
        let Some(&corners) = self.normals.get(i) else {
            return Vec3::ZERO;
        };
        let [a, b, c] = self.triangles[i];
        let m = corners[0] * weights[0] + corners[1] * weights[1] + corners[2] * weights[2];
        let Some(n) = m.try_normalize() else {
            return Vec3::ZERO;
        };
        if n.dot(face_normal(&self.triangles[i])) <= 0.0 {
            return Vec3::ZERO;
        }
        let (e1, e2) = (b - a, c - a);
        let (g11, g12, g22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let det = g11 * g22 - g12 * g12;
        if det == 0.0 {
            return Vec3::ZERO;
        }
        let (r1, r2) = (dp.dot(e1), dp.dot(e2));
        let dw1 = (g22 * r1 - g12 * r2) / det;
        let dw2 = (g11 * r2 - g12 * r1) / det;
        let dm = corners[1] * dw1 + corners[2] * dw2 - corners[0] * (dw1 + dw2);
        (dm - n * n.dot(dm)) / m.length()
    }

    /// The texture coordinates of triangle `i` at barycentric `w`, and with `offsets` (the
    /// footprint's two axes) their changes over them: the corners' coordinates weighted by
    /// the barycentrics; an offset d on the triangle's plane is a·e₁ + b·e₂ over its edges
    /// from corner 0 (least squares, which drops the part of d off the plane), and moves uv by
    /// a·Δuv₁ + b·Δuv₂. u and v both repeat.
    fn uv(&self, i: usize, w: [Real; 3], offsets: Option<[Vec3; 2]>) -> Option<Uv> {
        let c = self.uvs.get(i)?;
        let uv = Uv::at(
            c[0][0] * w[0] + c[1][0] * w[1] + c[2][0] * w[2],
            c[0][1] * w[0] + c[1][1] * w[1] + c[2][1] * w[2],
        );
        let Some([dx, dy]) = offsets else {
            return Some(uv);
        };
        let [p0, p1, p2] = self.triangles[i];
        let (e1, e2) = (p1 - p0, p2 - p0);
        let (a11, a12, a22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        // Positive for a triangle with area, which the mesh keeps only.
        let det = a11 * a22 - a12 * a12;
        let delta = |k: usize| [c[k][0] - c[0][0], c[k][1] - c[0][1]];
        let (d1, d2) = (delta(1), delta(2));
        let change = |d: Vec3| {
            let (b1, b2) = (d.dot(e1), d.dot(e2));
            let (a, b) = ((a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det);
            [a * d1[0] + b * d2[0], a * d1[1] + b * d2[1]]
        };
        Some(uv.with_changes(change(dx), change(dy)))
    }
}

impl Mesh {
    /// A mesh of `triangles` in world coordinates (corners counter-clockwise seen from
    /// outside), with `normals` at their corners or none (flat shading): [`MeshData::new`],
    /// placed by the identity.
    pub fn new(
        triangles: Vec<[Vec3; 3]>,
        normals: Option<Vec<[Vec3; 3]>>,
    ) -> Result<Self, MeshError> {
        Self::with_uvs(triangles, normals, None)
    }

    /// [`Self::new`], with texture coordinates (u, v) at the corners of each triangle, in
    /// image terms ((0, 0) the top-left corner, [`crate::texture::Uv`]), or none.
    pub fn with_uvs(
        triangles: Vec<[Vec3; 3]>,
        normals: Option<Vec<[Vec3; 3]>>,
        uvs: Option<Vec<[[Real; 2]; 3]>>,
    ) -> Result<Self, MeshError> {
        let data = MeshData::new(triangles, normals, uvs)?;
        Ok(Self::placed(Arc::new(data), &Similarity::IDENTITY))
    }

    /// `data` placed in the world by `to_world` (file to world), sharing its triangles. Costs
    /// one pass over the corners for the placed bounds, none for the identity.
    pub fn placed(data: Arc<MeshData>, to_world: &Similarity) -> Self {
        if to_world.is_identity() {
            return Self {
                bounds: data.bounds,
                data,
                placement: None,
            };
        }
        // The corners moved one by one, as triangles given in world coordinates would be.
        let bounds = Aabb::from_points(data.corners().map(|p| to_world.point(p)));
        Self {
            data,
            placement: Some(*to_world),
            bounds,
        }
    }

    /// The triangles, normals and hierarchy, shared with every mesh placed from them.
    pub fn data(&self) -> &Arc<MeshData> {
        &self.data
    }

    /// The placement, file to world.
    pub fn placement(&self) -> Similarity {
        self.placement.unwrap_or(Similarity::IDENTITY)
    }

    /// The number of triangles.
    pub fn len(&self) -> usize {
        self.data.len()
    }

    /// Whether the mesh has no triangles (never: [`MeshData::new`] refuses that).
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Whether every edge is shared by exactly two triangles, so that the mesh bounds a solid
    /// (and can be glass).
    pub fn is_closed(&self) -> bool {
        self.data.closed
    }

    /// Whether the file's normals shade it smoothly.
    pub fn is_smooth(&self) -> bool {
        self.data.is_smooth()
    }

    /// Whether the mesh has texture coordinates, so that it can carry an image texture.
    pub fn has_uvs(&self) -> bool {
        self.data.has_uvs()
    }

    /// `ray` in the file's coordinates, its direction unnormalised so that `t` is kept (the
    /// type's docs).
    #[inline]
    fn ray_to_file(&self, ray: &Ray) -> Ray {
        match &self.placement {
            None => *ray,
            Some(s) => Ray {
                origin: s.inverse_point(ray.origin),
                dir: s.inverse_displacement(ray.dir),
            },
        }
    }

    /// A world displacement (a footprint's axis, a move of the hit) in the file's coordinates.
    #[inline]
    fn displacement_to_file(&self, d: Vec3) -> Vec3 {
        match &self.placement {
            None => d,
            Some(s) => s.inverse_displacement(d),
        }
    }

    /// A normal, or a normal's change, from the file's coordinates to the world's: the rotation
    /// alone. A normal's change is ∂n/∂p applied to a move; with n_world = R n_file and
    /// p_file = Rᵀ (p_world − T) / s, that is R (∂n/∂p)_file Rᵀ dp / s, the file's answer for
    /// the move taken back ([`Self::displacement_to_file`]), rotated.
    #[inline]
    fn normal_to_world(&self, n: Vec3) -> Vec3 {
        match &self.placement {
            None => n,
            Some(s) => s.vector(n),
        }
    }
}

/// The unit normal of a triangle by its winding.
fn face_normal(t: &[Vec3; 3]) -> Vec3 {
    (t[1] - t[0]).cross(t[2] - t[0]).normalize()
}

/// Whether every edge of `triangles` is shared by exactly two of them, corners matched by
/// their exact coordinates.
fn is_closed<'a>(triangles: impl Iterator<Item = &'a [Vec3; 3]>) -> bool {
    // Keyed by the bits (of -0 made +0), so that equal coordinates are one corner.
    let mut ids = HashMap::new();
    let mut id = |p: Vec3| {
        let key = p.to_array().map(|c| (c + 0.0).to_bits());
        let next = ids.len() as u32;
        *ids.entry(key).or_insert(next)
    };
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in triangles {
        let v = t.map(&mut id);
        for k in 0..3 {
            let (a, b) = (v[k], v[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    edges.values().all(|&n| n == 2)
}

impl Hints for Mesh {
    fn reentry(&self) -> Reentry {
        Reentry::Always
    }
}

impl Shape for Mesh {
    fn intersect(&self, ray: &Ray, t_range: Range<Real>) -> Option<Real> {
        self.data
            .nearest(&self.ray_to_file(ray), t_range)
            .map(|(t, _, _)| t)
    }

    /// The normal of the triangle nearest to `p`. Hits ask [`Self::normal_at`], which knows
    /// the triangle from the ray; this is for a point alone.
    fn normal(&self, p: Vec3) -> Vec3 {
        let p = match &self.placement {
            None => p,
            Some(s) => s.inverse_point(p),
        };
        self.normal_to_world(self.data.nearest_face_normal(p))
    }

    /// The normal of the triangle hit (the ray searched again about `t`), interpolated for
    /// smooth shading.
    fn normal_at(&self, ray: &Ray, t: Real, p: Vec3) -> Vec3 {
        match self.data.triangle_at(&self.ray_to_file(ray), t) {
            Some((i, weights)) => self.normal_to_world(self.data.shading_normal(i, weights)),
            None => self.normal(p),
        }
    }

    fn geometric_normal(&self, ray: &Ray, t: Real, _p: Vec3, shading: Vec3) -> Vec3 {
        if !self.data.is_smooth() {
            return shading;
        }
        match self.data.triangle_at(&self.ray_to_file(ray), t) {
            Some((i, _)) => self.normal_to_world(face_normal(&self.data.triangles[i])),
            None => shading,
        }
    }

    /// The smooth normal normalise(Σ wᵢ nᵢ) changes with the barycentric weights of the
    /// triangle hit, the weights' change solved from the triangle's Gram system (derived at
    /// `MeshData::normal_change`): in the file's coordinates, for the move taken there, the
    /// answer rotated back. Flat triangles, and smooth normals that [`Self::normal_at`]
    /// replaced by the face's, do not turn.
    fn normal_change(&self, ray: &Ray, t: Real, _p: Vec3, dp: Vec3) -> Vec3 {
        if !self.data.is_smooth() {
            return Vec3::ZERO;
        }
        let Some((i, weights)) = self.data.triangle_at(&self.ray_to_file(ray), t) else {
            return Vec3::ZERO;
        };
        let change = self
            .data
            .normal_change(i, weights, self.displacement_to_file(dp));
        self.normal_to_world(change)
    }

    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn encloses_volume(&self) -> bool {
        self.data.closed
    }

    /// The same triangles placed by `by` after this placement: nothing is copied.
    fn transformed(&self, by: &Similarity) -> Box<dyn Shape> {
        Box::new(Self::placed(
            self.data.clone(),
            &by.after(&self.placement()),
        ))
    }

    /// The corners' coordinates weighted by the hit's barycentrics, on the triangle hit (the
    /// ray searched again about `t`, as for the normal), and their changes over the footprint
    /// (derived at `MeshData::uv`). Texture coordinates belong to the corners, wherever they
    /// are placed; the
    /// footprint's offsets are taken into the file's coordinates, where the least-squares
    /// coefficients are the same (every length there is the world's over the scale).
    fn texture_uv(
        &self,
        ray: &Ray,
        t: Real,
        _p: Vec3,
        footprint: Option<&Footprint>,
    ) -> Option<Uv> {
        if !self.has_uvs() {
            return None;
        }
        let (i, w) = self.data.triangle_at(&self.ray_to_file(ray), t)?;
        let offsets = footprint.map(|f| {
            [
                self.displacement_to_file(f.dpdx),
                self.displacement_to_file(f.dpdy),
            ]
        });
        self.data.uv(i, w, offsets)
    }

    fn occludes(&self, ray: &Ray, t_max: Real) -> bool {
        self.data.occludes(&self.ray_to_file(ray), t_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::consts::TAU;

    /// A smooth closed torus (radii 2 and 0.7) of `n`·2`n` quads, each two triangles, its
    /// normals exact, with texture coordinates: the file-coordinate triangles, normals, uvs.
    #[allow(clippy::type_complexity)]
    fn torus(n: usize) -> (Vec<[Vec3; 3]>, Vec<[Vec3; 3]>, Vec<[[Real; 2]; 3]>) {
        let (rings, sides) = (2 * n, n);
        let at = |i: usize, j: usize| {
            let (u, v) = (
                (i % rings) as Real / rings as Real * TAU,
                (j % sides) as Real / sides as Real * TAU,
            );
            let normal = Vec3::new(u.cos() * v.cos(), v.sin(), u.sin() * v.cos());
            let centre = Vec3::new(2.0 * u.cos(), 0.0, 2.0 * u.sin());
            let uv = [i as Real / rings as Real, j as Real / sides as Real];
            (centre + 0.7 * normal, normal, uv)
        };
        let (mut triangles, mut normals, mut uvs) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..rings {
            for j in 0..sides {
                let quad = [at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)];
                for [a, b, c] in [[0, 1, 2], [0, 2, 3]] {
                    triangles.push([quad[a].0, quad[b].0, quad[c].0]);
                    normals.push([quad[a].1, quad[b].1, quad[c].1]);
                    uvs.push([quad[a].2, quad[b].2, quad[c].2]);
                }
            }
        }
        (triangles, normals, uvs)
    }

    /// An instance (the ray taken into the file) answers as the same triangles moved into the
    /// world and built again (the mesh baked): the same hits, t within 1e-12 relative, and the
    /// same normals, geometric normals, normal changes, texture coordinates and gradients,
    /// bounds bit for bit, within 1e-9. Both round, in different places, so only a tolerance
    /// can hold; the bound is about a thousand ulps of the unit quantities compared.
    #[test]
    fn an_instance_answers_as_the_mesh_baked_into_the_world() {
        let (triangles, normals, uvs) = torus(24);
        let by = Similarity::translation(Vec3::new(3e4, -2.0, 7.0)).after(
            &Similarity::rotation(Vec3::new(1.0, 2.0, 0.5), 0.7).after(&Similarity::scaling(2.5)),
        );
        let baked = Mesh::with_uvs(
            triangles.iter().map(|t| t.map(|p| by.point(p))).collect(),
            Some(normals.iter().map(|n| n.map(|v| by.vector(v))).collect()),
            Some(uvs.clone()),
        )
        .unwrap();
        let data = Arc::new(MeshData::new(triangles, Some(normals), Some(uvs)).unwrap());
        let instance = Mesh::placed(data, &by);
        assert_eq!(instance.bounds(), baked.bounds(), "the corners moved alike");
        assert!(instance.is_closed() && baked.is_closed() && instance.is_smooth());
        let mut next = crate::math::test_numbers(7);
        let mut hits = 0;
        let close = |a: Vec3, b: Vec3, what: &str| {
            assert!(
                (a - b).length() <= 1e-9 * (1.0 + b.length()),
                "{what}: {a} vs {b}"
            )
        };
        for k in 0..2000 {
            let from =
                by.point(Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize() * 8.0);
            let to = by.point(Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 5.0);
            let ray = Ray::new(from, to - from);
            let (a, b) = (
                instance.intersect(&ray, 0.0..Real::INFINITY),
                baked.intersect(&ray, 0.0..Real::INFINITY),
            );
            assert_eq!(
                instance.occludes(&ray, 1e9),
                baked.occludes(&ray, 1e9),
                "ray {k}"
            );
            let (Some(a), Some(b)) = (a, b) else {
                assert_eq!(a, b, "ray {k}");
                continue;
            };
            hits += 1;
            assert!((a - b).abs() <= 1e-12 * b, "ray {k}: t {a} vs {b}");
            let p = ray.at(b);
            let n = baked.normal_at(&ray, b, p);
            close(instance.normal_at(&ray, a, p), n, "normal");
            close(
                instance.geometric_normal(&ray, a, p, n),
                baked.geometric_normal(&ray, b, p, n),
                "geometric normal",
            );
            let dp = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 0.01;
            close(
                instance.normal_change(&ray, a, p, dp),
                baked.normal_change(&ray, b, p, dp),
                "normal change",
            );
            let footprint = Footprint {
                dpdx: dp,
                dpdy: dp.cross(n),
            };
            let (u, v) = (
                instance.texture_uv(&ray, a, p, Some(&footprint)).unwrap(),
                baked.texture_uv(&ray, b, p, Some(&footprint)).unwrap(),
            );
            let flat = |uv: &Uv| Vec3::new(uv.u, uv.v, 0.0);
            close(flat(&u), flat(&v), "uv");
            let grad = |uv: &Uv| [uv.dx, uv.dy].map(|d| Vec3::new(d[0], d[1], 0.0));
            close(grad(&u)[0], grad(&v)[0], "uv change along x");
            close(grad(&u)[1], grad(&v)[1], "uv change along y");
        }
        assert!(hits > 500, "{hits}");
        // The nearest triangle to a point alone: to its centroid, that triangle (a point off
        // the surface may lie as near to several, and the two orders pick different ones).
        for t in baked.data.triangles.iter().step_by(37) {
            let p = (t[0] + t[1] + t[2]) / 3.0;
            close(
                instance.normal(p),
                face_normal(t),
                "normal of a point alone",
            );
            close(baked.normal(p), face_normal(t), "normal of a point alone");
        }
    }

    /// Moving a mesh (what the invariance suite does to whole scenes) shares its triangles and
    /// places them by the composed similarity; placing by the identity changes nothing.
    #[test]
    fn a_moved_mesh_shares_its_triangles_and_the_identity_passes_rays_through() {
        let (triangles, normals, _) = torus(6);
        let mesh = Mesh::new(triangles, Some(normals)).unwrap();
        assert!(mesh.placement.is_none());
        let by = Similarity::translation(Vec3::new(1.0, 2.0, 3.0));
        let moved = Mesh::placed(mesh.data().clone(), &by);
        assert!(Arc::ptr_eq(mesh.data(), moved.data()));
        assert_eq!(Arc::strong_count(mesh.data()), 2);
        let ray = Ray::new(Vec3::new(0.3, 5.0, 2.1), Vec3::new(0.0, -1.0, 0.05));
        assert_eq!(mesh.ray_to_file(&ray), ray, "the identity: bit for bit");
        let t = mesh.intersect(&ray, 0.0..Real::INFINITY).unwrap();
        let there = Ray {
            origin: ray.origin + Vec3::new(1.0, 2.0, 3.0),
            ..ray
        };
        let t_moved = moved.intersect(&there, 0.0..Real::INFINITY).unwrap();
        assert!((t - t_moved).abs() < 1e-12, "{t} vs {t_moved}");
    }
}
