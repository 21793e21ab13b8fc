//! Cone with an open base (report section 3.1), standing on its base along an axis: upright
//! (+y) in scene files, any direction once a scene is turned ([`crate::math::Similarity`]).

use super::{Hints, Reentry, Shape};
use crate::math::{first_root, solve_quadratic, Aabb, Ray, Real, Similarity, Vec3};
use std::ops::Range;

/// A cone standing on `base` (the centre of its open base circle) with its apex `height` away
/// along its axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Cone {
    /// Centre of the base circle.
    pub base: Vec3,
    /// Radius of the base, positive.
    pub radius: Real,
    /// Distance of the apex from the base, positive.
    pub height: Real,
    /// The cone's own frame: two unit vectors across the base and, between them, the unit axis
    /// from the base towards the apex. The report's upright cone is x, y, z, and in that frame
    /// every change of coordinates below is exact (products with 0 and 1), so an upright
    /// cone's hits are bit for bit those of the report's formulas.
    frame: [Vec3; 3],
    /// Whether the frame is x, y, z: then the changes of frame are skipped, as they change
    /// nothing.
    upright: bool,
}

impl Cone {
    /// An upright cone (axis +y) on `base` with `radius` and `height`.
    pub fn new(base: Vec3, radius: Real, height: Real) -> Self {
        Self {
            base,
            radius,
            height,
            frame: [Vec3::X, Vec3::Y, Vec3::Z],
            upright: true,
        }
    }

    /// The unit axis, from the base towards the apex.
    pub fn axis(&self) -> Vec3 {
        self.frame[1]
    }

    /// World direction to the cone's frame, in which the axis is y.
    #[inline]
    fn to_local(&self, v: Vec3) -> Vec3 {
        let [u, axis, w] = self.frame;
        Vec3::new(v.dot(u), v.dot(axis), v.dot(w))
    }

    /// The cone's frame to world.
    #[inline]
    fn to_world(&self, v: Vec3) -> Vec3 {
        let [u, axis, w] = self.frame;
        u * v.x + axis * v.y + w * v.z
    }
}

impl Shape for Cone {
    /// Upright cones only: the lanes' cone has its axis along y.
    fn lane_shape(&self) -> Option<crate::lanes::LaneShape> {
        self.upright.then_some(crate::lanes::LaneShape::Cone {
            base: self.base,
            radius: self.radius,
            height: self.height,
        })
    }

    /// The report's quadratic (section 3.1) with α = (R/H)², solved with the stable formula, in
    /// the cone's frame.
    ///
    /// Fix over the report: it only tested the nearer root against the height range. When that
    /// root lies on the mirrored upper nappe or below the base, the farther root can still be on
    /// the cone (looking up into the open base, or out of the cone from inside), so both roots
    /// are tried in order.
    ///
    /// Precision: the quadratic is solved from the point of the ray nearest the cone's middle,
    /// not from the ray's origin, so that a far origin does not make b² and 4ac huge and nearly
    /// equal (the cancellation that Haines et al., Ray Tracing Gems ch. 7, remove for spheres).
    fn intersect(&self, ray: &Ray, t_range: Range<Real>) -> Option<Real> {
        let axis = self.axis();
        let middle = self.base + axis * (0.5 * self.height);
        let t_near = (middle - ray.origin).dot(ray.dir);
        let near = ray.origin + t_near * ray.dir - self.base;
        let (d, p) = if self.upright {
            (ray.dir, near)
        } else {
            (self.to_local(ray.dir), self.to_local(near))
        };
        let alpha = (self.radius / self.height).powi(2);
        let h = self.height - p.y; // distance below the apex
        let a = d.x * d.x + d.z * d.z - alpha * d.y * d.y;
        let b = 2.0 * (d.x * p.x + d.z * p.z + alpha * d.y * h);
        let c = p.x * p.x + p.z * p.z - alpha * h * h;
        let (t0, t1) = solve_quadratic(a, b, c)?;
        first_root((t_near + t0, t_near + t1), &t_range, |t| {
            let y = if self.upright {
                ray.origin.y + t * ray.dir.y - self.base.y
            } else {
                (ray.origin + t * ray.dir - self.base).dot(axis)
            };
            (0.0..=self.height).contains(&y)
        })
    }

    fn bounds(&self) -> Aabb {
        // The base circle reaches r·√(uᵢ² + wᵢ²) along world axis i.
        let [u, _, w] = self.frame;
        let reach = self.radius * (u * u + w * w).map(Real::sqrt);
        let apex = self.base + self.axis() * self.height;
        Aabb::from_points([self.base - reach, self.base + reach, apex])
    }

    /// The base is open, so the cone is a thin shell.
    fn encloses_volume(&self) -> bool {
        false
    }

    /// Fix over the report: it took α = arctan(x/z), which loses the quadrant (points with z < 0
    /// got normals pointing into the cone). The same normal, (sin α cos θ, sin θ, cos α cos θ)
    /// with tan θ = R/H, is written directly as normalise(x, r·R/H, z), r = √(x² + z²), in the
    /// cone's frame.
    fn normal(&self, p: Vec3) -> Vec3 {
        let q = self.to_local(p - self.base);
        let r = (q.x * q.x + q.z * q.z).sqrt();
        if r == 0.0 {
            return self.axis(); // the apex: any direction in the normal cone is as good
        }
        self.to_world(Vec3::new(q.x, r * self.radius / self.height, q.z).normalize())
    }

    /// The derivative of [`Self::normal`]'s normalise(m), m = (x, r·R/H, z): with
    /// ∂r = (x ∂x + z ∂z)/r, ∂m = (∂x, ∂r·R/H, ∂z) and ∂n = (∂m − n (n·∂m)) / |m|.
    fn normal_change(&self, _ray: &Ray, _t: Real, p: Vec3, dp: Vec3) -> Vec3 {
        let (q, dq) = (self.to_local(p - self.base), self.to_local(dp));
        let r = (q.x * q.x + q.z * q.z).sqrt();
        if r == 0.0 {
            return Vec3::ZERO; // the apex has no derivative
        }
        let k = self.radius / self.height;
        let m = Vec3::new(q.x, r * k, q.z);
        let dm = Vec3::new(dq.x, (q.x * dq.x + q.z * dq.z) / r * k, dq.z);
        let (len, n) = (m.length(), m.normalize());
        self.to_world((dm - n * n.dot(dm)) / len)
    }

    fn transformed(&self, by: &Similarity) -> Box<dyn Shape> {
        let frame = self.frame.map(|v| by.vector(v));
        Box::new(Self {
            base: by.point(self.base),
            radius: by.length(self.radius),
            height: by.length(self.height),
            frame,
            upright: frame == [Vec3::X, Vec3::Y, Vec3::Z],
        })
    }
}

impl Hints for Cone {
    /// A line through the solid cone crosses the base plane once, so it meets the side.
    fn hull_is_silhouette(&self) -> bool {
        true
    }

    /// The apex and a 64-gon circumscribing the base circle (tight, as for the sphere).
    fn hull(&self, _viewpoint: Vec3) -> Option<Vec<Vec3>> {
        let sides = 64;
        let reach = self.radius / (crate::math::consts::PI / sides as Real).cos() * (1.0 + 1e-9);
        let mut points: Vec<Vec3> = (0..sides)
            .map(|k| {
                let angle = 2.0 * crate::math::consts::PI * k as Real / sides as Real;
                self.base + reach * self.to_world(Vec3::new(angle.cos(), 0.0, angle.sin()))
            })
            .collect();
        points.push(self.base + self.axis() * self.height);
        Some(points)
    }

    /// The solid cone is convex: a ray leaving its surface outwards does not come back.
    fn reentry(&self) -> Reentry {
        Reentry::Inwards
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: Range<Real> = 0.0..Real::INFINITY;

    fn cone() -> Cone {
        Cone::new(Vec3::new(0.0, 0.0, -20.0), 4.0, 8.0)
    }

    #[test]
    fn side_hit_at_the_analytic_radius() {
        // At height 4 the radius is 2; a ray along -x at that height hits at x = 2.
        let ray = Ray::new(Vec3::new(10.0, 4.0, -20.0), -Vec3::X);
        let t = cone().intersect(&ray, ALL).unwrap();
        assert!((t - 8.0).abs() < 1e-12, "t = {t}");
    }

    #[test]
    fn miss_above_the_apex_and_below_the_base() {
        assert_eq!(
            cone().intersect(&Ray::new(Vec3::new(10.0, 9.0, -20.0), -Vec3::X), ALL),
            None
        );
        assert_eq!(
            cone().intersect(&Ray::new(Vec3::new(10.0, -1.0, -20.0), -Vec3::X), ALL),
            None
        );
    }

    #[test]
    fn normals_point_outward_in_every_quadrant() {
        // The report's arctan(x/z) flips the normal for z < 0; the direct form must not.
        let c = cone();
        for angle_deg in (0..360).step_by(15) {
            let a = (angle_deg as Real).to_radians();
            let (x, z) = (a.cos(), a.sin());
            let p = c.base + Vec3::new(2.0 * x, 4.0, 2.0 * z); // on the surface at half height
            let n = c.normal(p);
            assert!((n.length() - 1.0).abs() < 1e-12);
            let outward = Vec3::new(x, 0.0, z);
            assert!(n.dot(outward) > 0.0, "inward normal at {angle_deg}°: {n}");
            // The slope: tan θ = R/H = 0.5, so n.y / |n.xz| = 0.5.
            let horizontal = (n.x * n.x + n.z * n.z).sqrt();
            assert!((n.y / horizontal - 0.5).abs() < 1e-12);
        }
    }

    #[test]
    fn looking_up_into_the_open_base_hits_the_inside() {
        // The ray passes under the rim: its nearer root lies on the cone's extension below the
        // base (y ≈ −2.1, rejected by the height test) and the report gave up there. The
        // farther root is on the inside of the far wall (y ≈ 2.1).
        let c = cone();
        let ray = Ray::new(
            c.base + Vec3::new(20.0, -10.0, 0.0),
            Vec3::new(-19.0, 10.0, 0.0),
        );
        let t = c
            .intersect(&ray, ALL)
            .expect("the inside of the cone is visible");
        let p = ray.at(t);
        let y = p.y - c.base.y;
        assert!(y > 0.0 && y < c.height);
        let r = ((p.x - c.base.x).powi(2) + (p.z - c.base.z).powi(2)).sqrt();
        assert!((r - c.radius * (1.0 - y / c.height)).abs() < 1e-9);
        // The ray meets the surface from inside: against the outward normal's direction.
        assert!(ray.dir.dot(c.normal(p)) > 0.0);
    }

    #[test]
    fn tangent_ray_touches_and_a_hair_outside_misses() {
        // At height 4 the radius is 2: a ray along −x at z = 2 touches the side at x = 0.
        let c = cone();
        let touch = Ray::new(c.base + Vec3::new(10.0, 4.0, 2.0 - 1e-7), -Vec3::X);
        let t = c.intersect(&touch, ALL).expect("tangent ray touches");
        assert!((t - 10.0).abs() < 1e-2, "t = {t}");
        let miss = Ray::new(c.base + Vec3::new(10.0, 4.0, 2.0 + 1e-7), -Vec3::X);
        assert_eq!(c.intersect(&miss, ALL), None);
    }

    #[test]
    fn ray_from_inside_leaves_through_the_wall() {
        let c = cone();
        let ray = Ray::new(c.base + Vec3::new(0.0, 2.0, 0.0), Vec3::X);
        let t = c.intersect(&ray, ALL).unwrap();
        assert!((t - 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_turned_cone_is_hit_where_the_turned_ray_hits_the_upright_one() {
        let turn = Similarity::translation(Vec3::new(3.0, -1.0, 2.0))
            .after(&Similarity::rotation(Vec3::new(1.0, 1.0, 0.3), 1.1))
            .after(&Similarity::scaling(2.0));
        let c = cone();
        let turned = c.transformed(&turn);
        let ray = Ray::new(Vec3::new(10.0, 4.0, -20.0), -Vec3::X);
        let moved = Ray::new(turn.point(ray.origin), turn.vector(ray.dir));
        let (t, t_turned) = (
            c.intersect(&ray, ALL).unwrap(),
            turned.intersect(&moved, ALL).unwrap(),
        );
        assert!(
            (t_turned - 2.0 * t).abs() < 1e-12,
            "{t_turned} against 2 × {t}"
        );
        let p = ray.at(t);
        let n = turned.normal(moved.at(t_turned));
        assert!((n - turn.vector(c.normal(p))).length() < 1e-12);
        let b = turned.bounds();
        for q in [
            turn.point(c.base + Vec3::new(4.0, 0.0, 0.0)),
            turn.point(c.base + 8.0 * Vec3::Y),
        ] {
            assert!(
                b.min.cmple(q + 1e-12).all() && b.max.cmpge(q - 1e-12).all(),
                "{q} outside {b:?}"
            );
        }
    }

    #[test]
    fn a_scaled_cone_is_hit_at_the_scaled_distance() {
        // Radius 5, height 12; a ray along −x at height 4 meets the side at x = 10/3. Scaled
        // by k the hit scales by k: the solver's degeneracy test must not depend on the scale.
        for k in [1e-6, 1.0, 3e5, 1e6, 1e8] {
            let c = Cone::new(Vec3::ZERO, 5.0 * k, 12.0 * k);
            let ray = Ray::new(Vec3::new(20.0, 4.0, 0.0) * k, -Vec3::X);
            let t = c.intersect(&ray, ALL).expect("the side is hit");
            let want = (20.0 - 10.0 / 3.0) * k;
            assert!(
                (t - want).abs() <= 1e-12 * want,
                "k = {k}: t = {t}, want {want}"
            );
        }
    }
}
