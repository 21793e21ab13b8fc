//! A box (cuboid) with faces aligned to its own axes: rotated about the world y axis in scene
//! files, any way once a scene is turned ([`crate::math::Similarity`]).

use super::{Hints, Reentry, Shape};
use crate::math::{Aabb, Ray, Real, Similarity, Vec3};
use std::ops::Range;

/// A box given by centre and half extents along its own three axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Cuboid {
    center: Vec3,
    half: Vec3,
    /// The box's axes in world space (unit, orthogonal). For a turn about y by an angle a they
    /// are (cos a, 0, −sin a), y and (sin a, 0, cos a), and the changes of frame below reduce
    /// exactly (products with 0 and 1) to the two-term rotation about y.
    axes: [Vec3; 3],
    /// Whether the box is turned about y only (every box of a scene file): then the changes of
    /// frame are the two-term rotation, without the products with 0.
    upright: bool,
}

impl Cuboid {
    /// A box with `center`, `half` extents (all positive), turned by `rotation_y` radians about
    /// the vertical axis through its centre (positive turns x towards −z, the right-hand rule
    /// about +y).
    pub fn new(center: Vec3, half: Vec3, rotation_y: Real) -> Self {
        let (sin, cos) = (rotation_y.sin(), rotation_y.cos());
        Self {
            center,
            half,
            axes: [Vec3::new(cos, 0.0, -sin), Vec3::Y, Vec3::new(sin, 0.0, cos)],
            upright: true,
        }
    }

    /// The axis-aligned box between two opposite corners.
    pub fn from_corners(min: Vec3, max: Vec3) -> Self {
        Self::new(0.5 * (min + max), 0.5 * (max - min).abs(), 0.0)
    }

    /// The eight corners, in world space.
    fn corners(&self) -> [Vec3; 8] {
        let h = self.half;
        std::array::from_fn(|i| {
            let corner = Vec3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            );
            self.center + self.to_world(corner)
        })
    }

    /// World direction to the box's frame.
    #[inline]
    fn to_local(&self, v: Vec3) -> Vec3 {
        let [x, y, z] = self.axes;
        if self.upright {
            return Vec3::new(x.x * v.x + x.z * v.z, v.y, z.x * v.x + z.z * v.z);
        }
        Vec3::new(v.dot(x), v.dot(y), v.dot(z))
    }

    /// The box's frame to world.
    #[inline]
    fn to_world(&self, v: Vec3) -> Vec3 {
        let [x, y, z] = self.axes;
        if self.upright {
            return Vec3::new(x.x * v.x + z.x * v.z, v.y, x.z * v.x + z.z * v.z);
        }
        x * v.x + y * v.y + z * v.z
    }
}

impl Shape for Cuboid {
    /// Boxes turned about y only (every box of a scene file): the lanes turn rays about y.
    fn lane_shape(&self) -> Option<crate::lanes::LaneShape> {
        (self.axes[1] == Vec3::Y).then_some(crate::lanes::LaneShape::Box {
            center: self.center,
            half: self.half,
            axes: self.axes,
        })
    }

    /// The slab test (Kay and Kajiya, "Ray Tracing Complex Scenes", SIGGRAPH 1986). A zero
    /// direction component gives ±inf reciprocals, which the min/max handle; `Real::min`/`max`
    /// drop the NaN of 0·inf when the origin lies exactly on a slab plane.
    fn intersect(&self, ray: &Ray, t_range: Range<Real>) -> Option<Real> {
        let o = self.to_local(ray.origin - self.center);
        let inv = self.to_local(ray.dir).recip();
        let t_a = (-self.half - o) * inv;
        let t_b = (self.half - o) * inv;
        // Component by component with Real::min/max, which drop the NaN of 0·inf (a ray lying
        // in a face plane); glam's vector `min`/`max` are plain comparisons that pass it on.
        let near = t_a.x.min(t_b.x).max(t_a.y.min(t_b.y).max(t_a.z.min(t_b.z)));
        let far = t_a.x.max(t_b.x).min(t_a.y.max(t_b.y).min(t_a.z.max(t_b.z)));
        if near > far {
            return None;
        }
        [near, far].into_iter().find(|t| t_range.contains(t))
    }

    fn bounds(&self) -> Aabb {
        Aabb::from_points(self.corners())
    }

    fn normal(&self, p: Vec3) -> Vec3 {
        let q = self.to_local(p - self.center) / self.half;
        let a = q.abs();
        let local = if a.x >= a.y && a.x >= a.z {
            Vec3::new(q.x.signum(), 0.0, 0.0)
        } else if a.y >= a.z {
            Vec3::new(0.0, q.y.signum(), 0.0)
        } else {
            Vec3::new(0.0, 0.0, q.z.signum())
        };
        self.to_world(local)
    }

    fn transformed(&self, by: &Similarity) -> Box<dyn Shape> {
        let axes = self.axes.map(|v| by.vector(v));
        Box::new(Self {
            center: by.point(self.center),
            half: by.scale() * self.half,
            axes,
            upright: axes[1] == Vec3::Y && axes[0].y == 0.0 && axes[2].y == 0.0,
        })
    }
}

impl Hints for Cuboid {
    /// The eight corners.
    fn hull(&self, _viewpoint: Vec3) -> Option<Vec<Vec3>> {
        Some(self.corners().to_vec())
    }

    fn reentry(&self) -> Reentry {
        Reentry::Inwards
    }

    fn hull_is_silhouette(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::consts::{FRAC_PI_4, SQRT_2};

    const ALL: Range<Real> = 0.0..Real::INFINITY;

    fn cube() -> Cuboid {
        Cuboid::from_corners(Vec3::new(-1.0, -1.0, -12.0), Vec3::new(1.0, 1.0, -8.0))
    }

    #[test]
    fn front_face_hit_and_normal() {
        let ray = Ray::new(Vec3::ZERO, -Vec3::Z);
        let t = cube().intersect(&ray, ALL).unwrap();
        assert!((t - 8.0).abs() < 1e-12);
        assert_eq!(cube().normal(ray.at(t)), Vec3::Z);
    }

    #[test]
    fn axis_parallel_rays_outside_a_slab_miss() {
        let ray = Ray::new(Vec3::new(1.5, 0.0, 0.0), -Vec3::Z);
        assert_eq!(cube().intersect(&ray, ALL), None);
        let ray = Ray::new(Vec3::new(0.0, 0.0, 0.0), Vec3::X);
        assert_eq!(cube().intersect(&ray, ALL), None);
    }

    #[test]
    fn origin_on_a_slab_plane_gives_no_nan() {
        // o.x − half.x = 0 and dir.x = 0: the slab product is 0·inf.
        let ray = Ray::new(Vec3::new(1.0, 0.0, 0.0), -Vec3::Z);
        let t = cube().intersect(&ray, ALL);
        assert!(t.is_none_or(|t| !t.is_nan()));
    }

    #[test]
    fn grazing_rays_beside_an_edge() {
        // Just inside the top face's edge: hits the front face; just outside: misses.
        let inside = Ray::new(Vec3::new(0.0, 1.0 - 1e-9, 0.0), -Vec3::Z);
        let t = cube().intersect(&inside, ALL).unwrap();
        assert!((t - 8.0).abs() < 1e-12);
        let outside = Ray::new(Vec3::new(0.0, 1.0 + 1e-9, 0.0), -Vec3::Z);
        assert_eq!(cube().intersect(&outside, ALL), None);
    }

    #[test]
    fn ray_from_inside_hits_the_far_face() {
        let ray = Ray::new(Vec3::new(0.0, 0.0, -10.0), Vec3::Y);
        let t = cube().intersect(&ray, ALL).unwrap();
        assert!((t - 1.0).abs() < 1e-12);
        assert_eq!(cube().normal(ray.at(t)), Vec3::Y);
    }

    #[test]
    fn rotated_cube_is_hit_at_its_corner() {
        // A unit cube turned 45° presents an edge to the camera at distance √2 from its centre.
        let c = Cuboid::new(Vec3::new(0.0, 0.0, -10.0), Vec3::ONE, FRAC_PI_4);
        let ray = Ray::new(Vec3::ZERO, -Vec3::Z);
        let t = c.intersect(&ray, ALL).unwrap();
        assert!((t - (10.0 - SQRT_2)).abs() < 1e-12, "t = {t}");
        // Slightly to the right the face normal is a 45° diagonal, unit length, facing the ray.
        let ray = Ray::new(Vec3::new(0.2, 0.0, 0.0), -Vec3::Z);
        let n = c.normal(ray.at(c.intersect(&ray, ALL).unwrap()));
        assert!((n.length() - 1.0).abs() < 1e-12);
        assert!((n.x - FRAC_PI_4.sin()).abs() < 1e-12 && (n.z - FRAC_PI_4.cos()).abs() < 1e-12);
    }
}
