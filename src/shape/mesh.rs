//! A triangle mesh: one shape holding its triangles and its own bounding-volume hierarchy, so
//! that a ray costs about log N triangle tests, and a scene sees it as a single object.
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

/// A triangle mesh with an optional normal and optional texture coordinates per corner.
#[derive(Clone, Debug)]
pub struct Mesh {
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

impl Mesh {
    /// A mesh of `triangles` (corners counter-clockwise seen from outside), with `normals`
    /// at their corners or none (flat shading). Triangles without area are left out, with
    /// their normals; normals of zero length fall back to the triangle's.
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

    /// Whether the mesh has no triangles (never: [`Self::new`] refuses that).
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
        self.nearest(ray, t_range).map(|(t, _, _)| t)
    }

    /// The normal of the triangle nearest to `p`. Hits ask [`Self::normal_at`], which knows
    /// the triangle from the ray; this is for a point alone.
    fn normal(&self, p: Vec3) -> Vec3 {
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

    /// The normal of the triangle hit (the ray searched again about `t`), interpolated for
    /// smooth shading.
    fn normal_at(&self, ray: &Ray, t: Real, p: Vec3) -> Vec3 {
        let Some((i, weights)) = self.triangle_at(ray, t) else {
            return self.normal(p);
        };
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

    fn geometric_normal(&self, ray: &Ray, t: Real, _p: Vec3, shading: Vec3) -> Vec3 {
        if self.normals.is_empty() {
            return shading;
        }
        match self.triangle_at(ray, t) {
            Some((i, _)) => face_normal(&self.triangles[i]),
            None => shading,
        }
    }

    /// The smooth normal normalise(Σ wᵢ nᵢ) changes with the barycentric weights: a move
    /// dp = ∂w₁ e₁ + ∂w₂ e₂ in the triangle's plane (e₁ = b − a, e₂ = c − a, ∂w₀ = −∂w₁ − ∂w₂)
    /// solved from its Gram system, then ∂n = (∂m − n (n·∂m)) / |m|. Flat triangles, and
    /// smooth normals that [`Self::normal_at`] replaced by the face's, do not turn.
    fn normal_change(&self, ray: &Ray, t: Real, _p: Vec3, dp: Vec3) -> Vec3 {
        if self.normals.is_empty() {
            return Vec3::ZERO;
        }
        let Some((i, weights)) = self.triangle_at(ray, t) else {
            return Vec3::ZERO;
        };
        let [a, b, c] = self.triangles[i];
        let corners = self.normals[i];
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

    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn encloses_volume(&self) -> bool {
        self.closed
    }

    fn transformed(&self, by: &Similarity) -> Box<dyn Shape> {
        let triangles = self
            .triangles
            .iter()
            .map(|t| t.map(|p| by.point(p)))
            .collect();
        let normals = (!self.normals.is_empty()).then(|| {
            self.normals
                .iter()
                .map(|n| n.map(|v| by.vector(v)))
                .collect()
        });
        // Texture coordinates belong to the corners, wherever they are moved.
        let uvs = self.has_uvs().then(|| self.uvs.clone());
        match Mesh::with_uvs(triangles, normals, uvs) {
            Ok(mesh) => Box::new(mesh),
            // A similarity keeps every area positive; only underflow could lose them all.
            Err(_) => Box::new(self.clone()),
        }
    }

    /// The corners' coordinates weighted by the hit's barycentrics, on the triangle hit (the
    /// ray searched again about `t`, as for the normal). The changes are the triangle's uv
    /// gradient applied to the footprint's offsets: an offset d on the triangle's plane is
    /// a·e₁ + b·e₂ over its edges from corner 0 (least squares, which drops the part of d off
    /// the plane), and moves uv by a·Δuv₁ + b·Δuv₂. u and v both repeat.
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
        let (i, w) = self.triangle_at(ray, t)?;
        let c = &self.uvs[i];
        let uv = Uv::at(
            c[0][0] * w[0] + c[1][0] * w[1] + c[2][0] * w[2],
            c[0][1] * w[0] + c[1][1] * w[1] + c[2][1] * w[2],
        );
        let Some(footprint) = footprint else {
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
        Some(uv.with_changes(change(footprint.dpdx), change(footprint.dpdy)))
    }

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
}
