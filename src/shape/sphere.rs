//! Sphere given by centre and radius, with equirectangular texture coordinates.

use super::{Hints, Reentry, Shape};
use crate::math::consts::{PI, TAU};
use crate::math::{Aabb, Ray, Real, Similarity, Vec3};
use crate::texture::{Footprint, Uv};
use std::ops::Range;

/// A sphere.
#[derive(Clone, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius, positive.
    pub radius: Real,
    /// The texture's axes: the images of world x, y and z under the rotations the sphere has
    /// been moved by (world axes at first). Its poles lie along the second, its longitude 0
    /// (the image's middle column) along the third.
    axes: [Vec3; 3],
}

impl Sphere {
    /// A sphere at `center` with `radius`, its texture's poles on the world's y axis.
    pub fn new(center: Vec3, radius: Real) -> Self {
        Self {
            center,
            radius,
            axes: [Vec3::X, Vec3::Y, Vec3::Z],
        }
    }
}

impl Shape for Sphere {
    fn lane_shape(&self) -> Option<crate::lanes::LaneShape> {
        Some(crate::lanes::LaneShape::Sphere {
            center: self.center,
            radius: self.radius,
        })
    }

    /// Haines, Günther and Akenine-Möller, "Precision Improvements for Ray/Sphere Intersection"
    /// (Ray Tracing Gems, ch. 7): the discriminant is taken as r² − |f − (f·d)d|², which does not
    /// cancel when the ray starts far away, and the roots come from the stable quadratic.
    fn intersect(&self, ray: &Ray, t_range: Range<Real>) -> Option<Real> {
        let f = ray.origin - self.center;
        let b = f.dot(ray.dir); // half of the usual b, since |d| = 1
        let perp = f - b * ray.dir;
        let r2 = self.radius * self.radius;
        let disc = r2 - perp.length_squared();
        let c = f.length_squared() - r2;
        // Missed, or from outside (c > 0) moving away (b > 0): both roots are negative.
        if disc < 0.0 || (c > 0.0 && b > 0.0) {
            return None;
        }
        let q = -b - disc.sqrt().copysign(b);
        let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q) };
        let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        [t0, t1].into_iter().find(|t| t_range.contains(t))
    }

    fn normal(&self, p: Vec3) -> Vec3 {
        (p - self.center) / self.radius
    }

    /// The normal (p − c)/r is linear in p.
    fn normal_change(&self, _ray: &Ray, _t: Real, _p: Vec3, dp: Vec3) -> Vec3 {
        dp / self.radius
    }

    fn bounds(&self) -> Aabb {
        let r = Vec3::splat(self.radius);
        Aabb {
            min: self.center - r,
            max: self.center + r,
        }
    }

    fn transformed(&self, by: &Similarity) -> Box<dyn Shape> {
        Box::new(Self {
            axes: self.axes.map(|a| by.vector(a)),
            ..Self::new(by.point(self.center), by.length(self.radius))
        })
    }

    /// Longitude and latitude about the texture's y axis (the world's, unless the sphere was
    /// turned): u = ½ + atan2(x, z) / 2π, so that the image's middle faces +z and, seen from
    /// outside, its left runs to its right as u grows (not mirrored); v = polar angle / π, 0 at
    /// the top (+y) pole, and clamped there: past a pole is not the other pole. The changes
    /// follow by the chain rule: du = (z·dx − x·dz) / (2π(x² + z²)),
    /// dv = −dy / (π·√(x² + z²)), which have no seam where u jumps from 1 to 0 and grow
    /// without bound at the poles (the look-up then averages the whole image).
    fn texture_uv(
        &self,
        _ray: &Ray,
        _t: Real,
        p: Vec3,
        footprint: Option<&Footprint>,
    ) -> Option<Uv> {
        let [x_axis, y_axis, z_axis] = self.axes;
        let local = |w: Vec3| {
            let w = w / self.radius;
            (w.dot(x_axis), w.dot(y_axis), w.dot(z_axis))
        };
        let (x, y, z) = local(p - self.center);
        let uv = Uv::at(0.5 + x.atan2(z) / TAU, y.clamp(-1.0, 1.0).acos() / PI).clamped_v();
        let Some(footprint) = footprint else {
            return Some(uv);
        };
        let around = x * x + z * z;
        let change = |dp: Vec3| {
            let (dx, dy, dz) = local(dp);
            [
                (z * dx - x * dz) / (TAU * around),
                -dy / (PI * around.sqrt()),
            ]
        };
        Some(uv.with_changes(change(footprint.dpdx), change(footprint.dpdy)))
    }
}

impl Hints for Sphere {
    /// A 64-gon circumscribing the circle where the sphere's tangent lines from `viewpoint`
    /// touch it: every line from the viewpoint through the sphere crosses that disc.
    fn hull(&self, viewpoint: Vec3) -> Option<Vec<Vec3>> {
        let w = self.center - viewpoint;
        let d = w.length();
        if d <= self.radius * (1.0 + 1e-6) {
            return None; // seen from inside: the bounds stand for it
        }
        let axis = w / d;
        let r2 = self.radius * self.radius;
        let centre = viewpoint + axis * (d - r2 / d);
        let rho = self.radius * (d * d - r2).sqrt() / d;
        // 64 sides keep the outline within 0.12% of the silhouette's radius: adaptive sampling
        // refines where outlines cross a pixel, so slack there costs samples.
        let sides = 64;
        let reach = rho / (crate::math::consts::PI / sides as Real).cos() * (1.0 + 1e-9)
            + 1e-9 * self.radius;
        let (a, b) = axis.any_orthonormal_pair();
        let outline = (0..sides).map(|k| {
            let angle = 2.0 * crate::math::consts::PI * k as Real / sides as Real;
            centre + reach * (angle.cos() * a + angle.sin() * b)
        });
        Some(outline.collect())
    }

    fn reentry(&self) -> Reentry {
        Reentry::Inwards
    }

    fn hull_is_silhouette(&self) -> bool {
        true
    }

    fn ball(&self) -> Option<(Vec3, Real)> {
        Some((self.center, self.radius))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: Range<Real> = 0.0..Real::INFINITY;

    fn unit() -> Sphere {
        Sphere::new(Vec3::new(0.0, 0.0, -10.0), 2.0)
    }

    #[test]
    fn head_on_hit_is_at_the_near_surface() {
        let ray = Ray::new(Vec3::ZERO, -Vec3::Z);
        let t = unit().intersect(&ray, ALL).unwrap();
        assert!((t - 8.0).abs() < 1e-12);
        let n = unit().normal(ray.at(t));
        assert!((n - Vec3::Z).length() < 1e-12);
    }

    #[test]
    fn miss_and_behind() {
        let s = unit();
        assert_eq!(s.intersect(&Ray::new(Vec3::ZERO, Vec3::Y), ALL), None);
        assert_eq!(s.intersect(&Ray::new(Vec3::ZERO, Vec3::Z), ALL), None);
    }

    #[test]
    fn grazing_ray_touches_once() {
        let ray = Ray::new(Vec3::new(2.0, 0.0, 0.0), -Vec3::Z);
        let t = unit().intersect(&ray, ALL).unwrap();
        assert!((t - 10.0).abs() < 1e-6);
        let ray = Ray::new(Vec3::new(2.0 + 1e-9, 0.0, 0.0), -Vec3::Z);
        assert_eq!(unit().intersect(&ray, ALL), None);
    }

    #[test]
    fn ray_from_inside_hits_the_far_side() {
        let ray = Ray::new(Vec3::new(0.0, 0.0, -10.0), Vec3::X);
        let t = unit().intersect(&ray, ALL).unwrap();
        assert!((t - 2.0).abs() < 1e-12);
        assert!((unit().normal(ray.at(t)) - Vec3::X).length() < 1e-12);
    }

    #[test]
    fn far_origin_keeps_the_hit_on_the_surface() {
        let s = Sphere::new(Vec3::ZERO, 1.0);
        let ray = Ray::new(Vec3::new(0.3, 0.2, 1e7), -Vec3::Z);
        let p = ray.at(s.intersect(&ray, ALL).unwrap());
        assert!((p.length() - 1.0).abs() < 1e-8, "|p| = {}", p.length());
    }

    #[test]
    fn hull_outline_holds_the_silhouette_tightly() {
        let s = unit();
        let eye = Vec3::new(1.0, 0.5, 0.0);
        let hull = s.hull(eye).expect("seen from outside");
        // Every point of the hull lies just outside the tangent cone, and not far outside.
        let axis = (s.center - eye).normalize();
        let half_angle = (s.radius / (s.center - eye).length()).asin();
        for p in &hull {
            let angle = (*p - eye).normalize().dot(axis).clamp(-1.0, 1.0).acos();
            assert!(
                angle >= half_angle && angle <= half_angle * 1.002,
                "{angle} {half_angle}"
            );
        }
    }

    #[test]
    fn range_limits_are_respected() {
        let ray = Ray::new(Vec3::ZERO, -Vec3::Z);
        assert_eq!(unit().intersect(&ray, 0.0..7.9), None);
        let t = unit().intersect(&ray, 9.0..Real::INFINITY).unwrap();
        assert!((t - 12.0).abs() < 1e-12);
        assert!(unit().occludes(&ray, 9.0));
        assert!(!unit().occludes(&ray, 7.0));
    }
}
