//! Ray differentials (Igehy, "Tracing Ray Differentials", SIGGRAPH 1999): how a ray's origin
//! and direction change when its sample moves one spacing over in the image, carried through
//! every bounce, so that a hit knows the patch of surface its sample stands for
//! ([`crate::texture::Footprint`]).
//!
//! Each derivative is a first-order change per sample spacing (not per pixel): the offset rays
//! themselves are never traced. Transfer to a surface, reflection and refraction follow Igehy's
//! equations 10–15 term by term.

use super::{Real, Vec3};

/// The derivatives of a ray's origin and unit direction with respect to image x and y, each
/// for one sample spacing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Differentials {
    /// ∂origin/∂x and ∂origin/∂y.
    pub origin: [Vec3; 2],
    /// ∂dir/∂x and ∂dir/∂y.
    pub dir: [Vec3; 2],
}

impl Differentials {
    /// The derivatives of the hit point where the ray along unit `dir` meets, at parameter `t`,
    /// a surface whose unit normal there is `n` (either orientation): the offset rays met on
    /// the tangent plane (Igehy eq. 10–11), ∂p = ∂o + t ∂d + ∂t d with
    /// ∂t = −(∂o + t ∂d)·n / (d·n). A ray grazing the surface (d·n = 0) has no finite answer;
    /// the footprint is then infinite or NaN, which filtered lookups take as "everything".
    #[inline]
    pub fn at_hit(&self, dir: Vec3, t: Real, n: Vec3) -> [Vec3; 2] {
        let d_dot_n = dir.dot(n);
        let transfer = |origin: Vec3, d: Vec3| {
            let moved = origin + t * d;
            moved - (moved.dot(n) / d_dot_n) * dir
        };
        [
            transfer(self.origin[0], self.dir[0]),
            transfer(self.origin[1], self.dir[1]),
        ]
    }

    /// The differentials of the ray that leaves the hit point (whose derivatives are `dp`)
    /// along the mirror image of unit `dir` about unit `n`, where `dn` are the normal's
    /// derivatives (Igehy eq. 14): r = d − 2(d·n)n, so
    /// ∂r = ∂d − 2((d·n) ∂n + ∂(d·n) n) with ∂(d·n) = ∂d·n + d·∂n.
    #[inline]
    pub fn reflected(&self, dir: Vec3, n: Vec3, dp: [Vec3; 2], dn: [Vec3; 2]) -> Self {
        let d_dot_n = dir.dot(n);
        let turn = |dd: Vec3, dn: Vec3| {
            let d_dot_n_change = dd.dot(n) + dir.dot(dn);
            dd - 2.0 * (d_dot_n * dn + d_dot_n_change * n)
        };
        Self {
            origin: dp,
            dir: [turn(self.dir[0], dn[0]), turn(self.dir[1], dn[1])],
        }
    }

    /// The differentials of the ray Snell-refracted at the hit point (derivatives `dp`) from
    /// unit `dir` through unit `n` facing against it, with `eta` = n_from / n_to and `dn` the
    /// normal's derivatives, as [`crate::math::refract`] bends it (Igehy eq. 15). With
    /// cos_i = −d·n and k = 1 − η²(1 − cos_i²), t = ηd + μn where μ = η cos_i − √k, so
    /// ∂t = η ∂d + μ ∂n + ∂μ n with ∂μ = (η − η² cos_i / √k) ∂cos_i and
    /// ∂cos_i = −(∂d·n + d·∂n). `None` beyond the critical angle, as for the ray itself.
    #[inline]
    pub fn refracted(
        &self,
        dir: Vec3,
        n: Vec3,
        eta: Real,
        dp: [Vec3; 2],
        dn: [Vec3; 2],
    ) -> Option<Self> {
        let cos_i = -dir.dot(n);
        let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
        if k < 0.0 {
            return None;
        }
        let root = k.sqrt();
        let mu = eta * cos_i - root;
        let bend = |dd: Vec3, dn: Vec3| {
            let d_cos = -(dd.dot(n) + dir.dot(dn));
            let d_mu = (eta - eta * eta * cos_i / root) * d_cos;
            eta * dd + mu * dn + d_mu * n
        };
        Some(Self {
            origin: dp,
            dir: [bend(self.dir[0], dn[0]), bend(self.dir[1], dn[1])],
        })
    }

    /// The differentials of the ray that goes on from the hit point (derivatives `dp`) in the
    /// same direction: transparency, which passes light unbent.
    #[inline]
    pub fn passed(&self, dp: [Vec3; 2]) -> Self {
        Self {
            origin: dp,
            dir: self.dir,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{reflect, refract};

    /// The ray through `o + x·ox + y·oy` along `normalize(d + x·dx + y·dy)`: a family whose
    /// differentials at (0, 0) are known in closed form, for finite differences.
    struct Family {
        o: Vec3,
        ox: Vec3,
        oy: Vec3,
        d: Vec3,
        dx: Vec3,
        dy: Vec3,
    }

    impl Family {
        fn ray(&self, x: Real, y: Real) -> (Vec3, Vec3) {
            (
                self.o + x * self.ox + y * self.oy,
                (self.d + x * self.dx + y * self.dy).normalize(),
            )
        }

        fn differentials(&self) -> Differentials {
            let len = self.d.length();
            let unit = self.d / len;
            let ddir = |v: Vec3| (v - unit * unit.dot(v)) / len;
            Differentials {
                origin: [self.ox, self.oy],
                dir: [ddir(self.dx), ddir(self.dy)],
            }
        }
    }

    fn family() -> Family {
        Family {
            o: Vec3::new(0.3, 1.0, 4.0),
            ox: Vec3::new(0.01, 0.0, 0.002),
            oy: Vec3::new(0.0, -0.01, 0.001),
            d: Vec3::new(0.1, -0.8, -1.0),
            dx: Vec3::new(0.02, 0.001, 0.0),
            dy: Vec3::new(-0.003, 0.015, 0.004),
        }
    }

    /// A plane through `q` with normal `n`: the hit of a ray and the normal (constant).
    fn hit_plane(q: Vec3, n: Vec3, (o, d): (Vec3, Vec3)) -> (Real, Vec3) {
        let t = (q - o).dot(n) / d.dot(n);
        (t, o + t * d)
    }

    /// Central differences of `f` over the family at (0, 0), per unit of x and of y.
    fn central(f: impl Fn(Real, Real) -> Vec3) -> [Vec3; 2] {
        let h = 1e-5;
        [
            (f(h, 0.0) - f(-h, 0.0)) / (2.0 * h),
            (f(0.0, h) - f(0.0, -h)) / (2.0 * h),
        ]
    }

    fn close(a: [Vec3; 2], b: [Vec3; 2], tolerance: Real) {
        for (u, v) in a.iter().zip(&b) {
            assert!(
                (*u - *v).length() <= tolerance * v.length().max(1e-3),
                "{u} against {v}"
            );
        }
    }

    #[test]
    fn the_hit_point_moves_as_the_offset_rays_meet_the_plane() {
        let f = family();
        let (q, n) = (
            Vec3::new(0.0, -2.0, 0.0),
            Vec3::new(0.1, 1.0, 0.2).normalize(),
        );
        let (o, d) = f.ray(0.0, 0.0);
        let (t, _) = hit_plane(q, n, (o, d));
        let analytic = f.differentials().at_hit(d, t, n);
        close(
            analytic,
            central(|x, y| hit_plane(q, n, f.ray(x, y)).1),
            1e-6,
        );
        // Either orientation of the normal gives the same point.
        close(f.differentials().at_hit(d, t, -n), analytic, 1e-12);
    }

    #[test]
    fn reflection_and_refraction_off_a_sphere_turn_as_finite_differences_say() {
        let f = family();
        let (c, r) = (Vec3::new(0.4, -2.0, 1.5), 1.7);
        // The nearer root of the sphere, its point and outward normal.
        let meet = |(o, d): (Vec3, Vec3)| {
            let oc = o - c;
            let b = oc.dot(d);
            let t = -b - (b * b - oc.length_squared() + r * r).sqrt();
            let p = o + t * d;
            (t, p, (p - c) / r)
        };
        let (o, d) = f.ray(0.0, 0.0);
        let (t, _, n) = meet((o, d));
        let diff = f.differentials();
        let dp = diff.at_hit(d, t, n);
        close(dp, central(|x, y| meet(f.ray(x, y)).1), 1e-6);
        let dn = dp.map(|v| v / r);
        let mirrored = diff.reflected(d, n, dp, dn);
        let want = central(|x, y| {
            let (o, d) = f.ray(x, y);
            let (_, _, n) = meet((o, d));
            reflect(d, n)
        });
        close(mirrored.dir, want, 1e-6);
        for eta in [1.0 / 1.5, 1.0 / 1.33, 0.9] {
            let bent = diff.refracted(d, n, eta, dp, dn).unwrap();
            let want = central(|x, y| {
                let (o, d) = f.ray(x, y);
                let (_, _, n) = meet((o, d));
                refract(d, n, eta).unwrap()
            });
            close(bent.dir, want, 1e-6);
            assert_eq!(bent.origin, dp);
        }
        let through = diff.passed(dp);
        assert_eq!(through.dir, diff.dir);
    }

    #[test]
    fn refraction_beyond_the_critical_angle_has_no_differentials() {
        let d = Vec3::new(0.9, -0.2, 0.0).normalize();
        let none = Differentials::default();
        assert_eq!(
            none.refracted(d, Vec3::Y, 1.5, [Vec3::ZERO; 2], [Vec3::ZERO; 2]),
            None
        );
    }
}
