//! Bounded planar quad given by four corners (the course template's `Plane`), with s,t texture
//! coordinates and an optional two-colour checker pattern.

use super::{Flat, Hints, Shape, Surface};
use crate::math::{Aabb, Color, Ray, Real, Similarity, Vec3};
use std::ops::Range;

/// A checkerboard of square cells `size` units wide, measured along the quad's edges from its
/// first corner.
#[derive(Clone, Debug, PartialEq)]
pub struct Checker {
    /// Side of one square, in world units.
    pub size: Real,
    /// The two colours; `colors[0]` is at the first corner.
    pub colors: [Color; 2],
}

/// A convex planar quad with corners `a, b, c, d` in order. The front face (the normal) is the one
/// from which the corners run counter-clockwise.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    corners: [Vec3; 4],
    normal: Vec3,
    /// Edge a→b divided by its squared length: s = (p − a)·s_axis.
    s_axis: Vec3,
    /// Edge a→d divided by its squared length: t = (p − a)·t_axis.
    t_axis: Vec3,
    /// |s_axis| and |t_axis|, which the checker needs at every hit.
    axes_lengths: [Real; 2],
    /// Whether c = b + d − a (to rounding): then "inside" is just 0 ≤ s, t ≤ 1, two dot
    /// products instead of four edge tests.
    parallelogram: bool,
    checker: Option<Checker>,
}

impl Plane {
    /// A quad through four corners given in order. The corners should be coplanar and the quad
    /// convex (scene loading validates this); s,t are exact for parallelograms.
    pub fn new(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> Self {
        let (ab, ad) = (b - a, d - a);
        let scale = ab.length().max(ad.length());
        let (s_axis, t_axis) = (ab / ab.length_squared(), ad / ad.length_squared());
        Self {
            corners: [a, b, c, d],
            normal: ab.cross(ad).normalize(),
            s_axis,
            t_axis,
            axes_lengths: [s_axis.length(), t_axis.length()],
            parallelogram: (c - (b + ad)).length() <= 1e-12 * scale,
            checker: None,
        }
    }

    /// The same quad with a checker pattern.
    pub fn with_checker(mut self, checker: Checker) -> Self {
        self.checker = Some(checker);
        self
    }

    /// The quad moved by `by`, its checker scaled with it.
    pub fn moved(&self, by: &Similarity) -> Self {
        let [a, b, c, d] = self.corners.map(|p| by.point(p));
        Self {
            checker: self.checker.as_ref().map(|checker| Checker {
                size: by.length(checker.size),
                colors: checker.colors,
            }),
            ..Self::new(a, b, c, d)
        }
    }

    /// The corners, in order.
    pub fn corners(&self) -> [Vec3; 4] {
        self.corners
    }

    /// How fast s and t grow per world unit along the edges: |a→b|⁻¹ and |a→d|⁻¹.
    pub fn axes_lengths(&self) -> [Real; 2] {
        self.axes_lengths
    }

    /// Texture coordinates of `p`: s runs 0→1 from corner a to b, t from a to d.
    pub fn st(&self, p: Vec3) -> (Real, Real) {
        let ap = p - self.corners[0];
        (ap.dot(self.s_axis), ap.dot(self.t_axis))
    }

    fn contains(&self, p: Vec3) -> bool {
        if self.parallelogram {
            let (s, t) = self.st(p);
            return (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t);
        }
        (0..4).all(|i| {
            let (from, to) = (self.corners[i], self.corners[(i + 1) % 4]);
            (to - from).cross(p - from).dot(self.normal) >= 0.0
        })
    }
}

impl Shape for Plane {
    fn intersect(&self, ray: &Ray, t_range: Range<Real>) -> Option<Real> {
        let denom = ray.dir.dot(self.normal);
        // A ray parallel to the plane never meets it (and must not produce NaN or ±inf).
        if denom.abs() < 1e-12 {
            return None;
        }
        let towards = (self.corners[0] - ray.origin).dot(self.normal);
        // Opposite signs put the plane behind the ray: no division needed to reject it.
        if towards * denom < 0.0 {
            return None;
        }
        let t = towards / denom;
        (t_range.contains(&t) && self.contains(ray.at(t))).then_some(t)
    }

    fn encloses_volume(&self) -> bool {
        false
    }

    fn normal(&self, _p: Vec3) -> Vec3 {
        self.normal
    }

    fn bounds(&self) -> Aabb {
        Aabb::from_points(self.corners)
    }

    fn transformed(&self, by: &Similarity) -> Box<dyn Shape> {
        Box::new(self.moved(by))
    }

    /// (s, 1 − t): the image spans the quad once, its left edge along a→d and its top along
    /// d→c, so that it reads unmirrored from the front face (s and t run counter-clockwise,
    /// while an image's rows run down). The changes are dp·s_axis and −dp·t_axis.
    fn texture_uv(
        &self,
        _ray: &Ray,
        _t: Real,
        p: Vec3,
        footprint: Option<&crate::texture::Footprint>,
    ) -> Option<crate::texture::Uv> {
        let (s, t) = self.st(p);
        let uv = crate::texture::Uv::at(s, 1.0 - t);
        let change = |dp: Vec3| [dp.dot(self.s_axis), -dp.dot(self.t_axis)];
        Some(match footprint {
            Some(f) => uv.with_changes(change(f.dpdx), change(f.dpdy)),
            None => uv,
        })
    }

    fn surface(&self, p: Vec3, base: Color) -> Surface {
        let Some(checker) = &self.checker else {
            return Surface {
                color: base,
                cell: 0,
            };
        };
        let (s, t) = self.st(p);
        let [s_length, t_length] = self.axes_lengths;
        let (u, v) = (s / s_length / checker.size, t / t_length / checker.size);
        // floor, not truncation, so that the cells keep alternating across negative coordinates.
        let (i, j) = (u.floor() as i64, v.floor() as i64);
        let parity = (i + j).rem_euclid(2);
        // Neighbouring squares get different cell numbers (the low bits of i and j).
        let cell = ((i & 0xffff) as u32) | (((j & 0xffff) as u32) << 16);
        Surface {
            color: checker.colors[parity as usize],
            cell,
        }
    }
}

impl Hints for Plane {
    /// A flat convex quad: its outline is where it is seen.
    fn hull_is_silhouette(&self) -> bool {
        true
    }

    fn hull(&self, _viewpoint: Vec3) -> Option<Vec<Vec3>> {
        Some(self.corners.to_vec())
    }

    fn flat(&self) -> Option<Flat> {
        Some(Flat {
            point: self.corners[0],
            normal: self.normal,
        })
    }

    /// The side of a checker square. A square of the image smaller than that cannot hold a
    /// whole checker square, and a straight edge or a corner where four squares meet always
    /// puts its corners in different squares, so the cells at the corners tell everything
    /// (the distance to the nearest edge would refine a band around every edge for nothing).
    fn cell_radius(&self, _p: Vec3) -> Real {
        self.checker.as_ref().map_or(Real::INFINITY, |c| c.size)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: Range<Real> = 0.0..Real::INFINITY;

    fn floor() -> Plane {
        Plane::new(
            Vec3::new(-10.0, -1.0, 0.0),
            Vec3::new(10.0, -1.0, 0.0),
            Vec3::new(10.0, -1.0, -20.0),
            Vec3::new(-10.0, -1.0, -20.0),
        )
    }

    #[test]
    fn cell_radius_is_the_checker_size() {
        let colors = [Color::ONE, Color::ZERO];
        let f = floor().with_checker(Checker { size: 5.0, colors });
        let p = Vec3::new(1.5, -1.0, -4.5);
        assert_eq!(f.cell_radius(p), 5.0);
        assert_eq!(floor().cell_radius(p), Real::INFINITY);
    }

    #[test]
    fn normal_faces_the_counter_clockwise_side() {
        assert_eq!(floor().normal(Vec3::ZERO), Vec3::Y);
    }

    #[test]
    fn hit_inside_and_miss_outside_the_quad() {
        let ray = Ray::new(Vec3::new(0.0, 5.0, -10.0), -Vec3::Y);
        assert!((floor().intersect(&ray, ALL).unwrap() - 6.0).abs() < 1e-12);
        let outside = Ray::new(Vec3::new(11.0, 5.0, -10.0), -Vec3::Y);
        assert_eq!(floor().intersect(&outside, ALL), None);
        let behind = Ray::new(Vec3::new(0.0, -5.0, -10.0), -Vec3::Y);
        assert_eq!(floor().intersect(&behind, ALL), None);
    }

    #[test]
    fn back_face_is_hit_too() {
        let ray = Ray::new(Vec3::new(0.0, -5.0, -10.0), Vec3::Y);
        assert!((floor().intersect(&ray, ALL).unwrap() - 4.0).abs() < 1e-12);
    }

    #[test]
    fn grazing_ray_at_a_shallow_angle_hits_where_the_algebra_says() {
        // Starting 0.01 above the floor and falling 1 in 1000, it lands 10 units further on.
        let dir = Vec3::new(0.0, -1.0, -1000.0);
        let ray = Ray::new(Vec3::new(0.0, -1.0 + 0.01, 0.0), dir);
        let t = floor().intersect(&ray, ALL).unwrap();
        assert!((ray.at(t).y + 1.0).abs() < 1e-12);
        assert!((ray.at(t).z + 10.0).abs() < 1e-9);
    }

    #[test]
    fn parallel_ray_misses_without_nan() {
        let ray = Ray::new(Vec3::new(0.0, -1.0, 0.0), -Vec3::Z);
        assert_eq!(floor().intersect(&ray, ALL), None);
    }

    #[test]
    fn st_runs_from_the_first_corner() {
        let (s, t) = floor().st(Vec3::new(0.0, -1.0, -5.0));
        assert!((s - 0.5).abs() < 1e-12 && (t - 0.25).abs() < 1e-12);
    }

    #[test]
    fn checker_alternates_every_cell() {
        let dark = Color::splat(0.2);
        let light = Color::splat(0.8);
        let p = floor().with_checker(Checker {
            size: 5.0,
            colors: [light, dark],
        });
        let at = |x: Real, z: Real| p.surface(Vec3::new(x, -1.0, z), Color::ONE).color;
        assert_eq!(at(-9.0, -1.0), light);
        assert_eq!(at(-4.0, -1.0), dark);
        assert_eq!(at(-4.0, -6.0), light);
        assert_eq!(at(1.0, -6.0), dark);
    }
}
