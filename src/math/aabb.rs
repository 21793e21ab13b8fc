//! Axis-aligned bounding boxes: what every shape reports of its extent, and the slab test
//! the acceleration structures use to skip shapes a ray cannot reach.

use super::{Real, Vec3};
use std::ops::Range;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box (the identity of `union`).
    pub const EMPTY: Self = Self {
        min: Vec3::splat(Real::INFINITY),
        max: Vec3::splat(Real::NEG_INFINITY),
    };

    /// The smallest box holding all `points`.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Self {
        points.into_iter().fold(Self::EMPTY, |b, p| Self {
            min: b.min.min(p),
            max: b.max.max(p),
        })
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The box grown by a hair relative to its coordinates, so that flat boxes (a quad's) and
    /// rounding at the faces never cull a ray that hits the shape inside.
    pub fn padded(&self) -> Self {
        let pad = Vec3::splat(1e-9) * (Vec3::ONE + self.min.abs().max(self.max.abs()));
        Self {
            min: self.min - pad,
            max: self.max + pad,
        }
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }

    pub(crate) fn centroid(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// Where a ray with origin `o` and reciprocal direction `inv_dir` enters the box within
    /// `t_range`, if it does (the slab test; Kay and Kajiya 1986).
    ///
    /// Plain comparisons instead of `f64::min`/`max`, which must treat NaN specially and cost
    /// several instructions each: a NaN only arises from 0·inf, a ray lying exactly in a face
    /// plane of the box, and then the test may answer either way, because boxes are padded
    /// (`padded`) and such a ray passes outside the shape inside.
    #[inline]
    pub fn entry(&self, o: Vec3, inv_dir: Vec3, t_range: &Range<Real>) -> Option<Real> {
        #[inline(always)]
        fn lo(a: Real, b: Real) -> Real {
            if a < b {
                a
            } else {
                b
            }
        }
        #[inline(always)]
        fn hi(a: Real, b: Real) -> Real {
            if a > b {
                a
            } else {
                b
            }
        }
        let t_a = (self.min - o) * inv_dir;
        let t_b = (self.max - o) * inv_dir;
        let near = hi(
            hi(lo(t_a.x, t_b.x), lo(t_a.y, t_b.y)),
            hi(lo(t_a.z, t_b.z), t_range.start),
        );
        let far = lo(
            lo(hi(t_a.x, t_b.x), hi(t_a.y, t_b.y)),
            lo(hi(t_a.z, t_b.z), t_range.end),
        );
        (near <= far).then_some(near)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Ray;

    fn cube_at(x: Real) -> Aabb {
        Aabb {
            min: Vec3::new(x - 0.5, -0.5, -0.5),
            max: Vec3::new(x + 0.5, 0.5, 0.5),
        }
    }

    #[test]
    fn slab_entry_and_miss() {
        let b = cube_at(5.0);
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        let inv = ray.dir.recip();
        assert_eq!(b.entry(ray.origin, inv, &(0.0..100.0)), Some(4.5));
        assert_eq!(b.entry(ray.origin, inv, &(0.0..4.0)), None);
        let up = Ray::new(Vec3::ZERO, Vec3::Y);
        assert_eq!(b.entry(up.origin, up.dir.recip(), &(0.0..100.0)), None);
    }
}
