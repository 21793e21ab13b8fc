//! Numeric building blocks shared by every module: the vector and colour types, rays,
//! reflection and Snell refraction, a numerically stable quadratic solver, bounding boxes, and
//! the similarity transforms that move a whole scene.
//!
//! All geometry is in [`Real`]: `f64` by default, `f32` with the `f32` cargo feature, which exists
//! to measure what single precision would cost in accuracy and gain in speed
//! (docs/accuracy.md). The default scene spans hundreds of units, and double precision keeps hit
//! points on their surfaces without per-shape epsilon tuning.

mod aabb;
pub mod differential;
mod similarity;

pub use aabb::Aabb;
pub use differential::Differentials;
pub use similarity::Similarity;

use std::ops::Range;

/// The floating-point type of all geometry and colour.
#[cfg(not(feature = "f32"))]
pub type Real = f64;
/// The floating-point type of all geometry and colour.
#[cfg(feature = "f32")]
pub type Real = f32;

/// A point or direction in world space.
#[cfg(not(feature = "f32"))]
pub type Vec3 = glam::DVec3;
/// A point or direction in world space.
#[cfg(feature = "f32")]
pub type Vec3 = glam::Vec3;

/// Mathematical constants in [`Real`].
#[cfg(feature = "f32")]
pub use std::f32::consts;
/// Mathematical constants in [`Real`].
#[cfg(not(feature = "f32"))]
pub use std::f64::consts;

/// A linear RGB colour; 1.0 is full intensity. Channels may exceed 1 before display.
pub type Color = Vec3;

/// A half-line `origin + t * dir`. `dir` is unit length wherever the tracer creates a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

impl Ray {
    /// A ray from `origin` along `dir` (normalised here).
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Self {
            origin,
            dir: dir.normalize(),
        }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: Real) -> Vec3 {
        self.origin + t * self.dir
    }

    /// Where a shadow ray towards a light at distance `t` stops: short of it by the
    /// [`spawn_offset`] of the point there, the lift a ray leaving that point would get, so
    /// that a surface at the light's own position does not count as in its way.
    #[inline]
    pub fn short_of(&self, t: Real) -> Real {
        t - spawn_offset(self.at(t), 0.0)
    }
}

/// Relative size of the offset that lifts a spawned ray off its surface: about 4,500 ulps of
/// the largest number a hit point comes from, above the rounding error tests/stress.rs allows
/// any shape's hit point (1024 ulps of that scale for the cone, 16 for the others), and far
/// below any feature of a scene.
#[cfg(not(feature = "f32"))]
const SPAWN_OFFSET: Real = 1e-12;
/// In `f32` the same role needs about 800 ulps.
#[cfg(feature = "f32")]
const SPAWN_OFFSET: Real = 1e-4;

/// The offset for a ray leaving `p`, a point computed from numbers up to `reach` in size
/// beyond its own coordinates (for a hit: the size of its object and the length of the ray
/// that found it, [`crate::scene::Hit::reach`]; 0 for a point computed from nothing, such as a
/// light's position).
///
/// The rounding error of a hit point grows with the numbers it is computed from: its own
/// coordinates, those of its shape and of the ray's origin (pbrt-v4, §6.8.6, "Robust Spawned Ray
/// Origins", bounds it per coordinate; we take one conservative bound). The origin is within
/// `t` of the point and the shape within its size, so the larger of |p| and `reach` bounds them
/// all. Each scales with the scene, so the offset does too, with no absolute floor: a floor
/// would be the whole offset of a scene smaller than a unit, and stop it being scale-invariant;
/// and with a small multiple of the rounding error rather than a large one, a small scene far
/// from the origin keeps its contacts and edges.
#[inline]
pub fn spawn_offset(p: Vec3, reach: Real) -> Real {
    // A plain comparison rather than `max_element`, whose NaN-ignoring max costs a compare and
    // a blend per pair on the shadow path's chain; for a point with a NaN coordinate the
    // origin is NaN either way.
    let max = |u: Real, v: Real| if u > v { u } else { v };
    let a = p.abs();
    SPAWN_OFFSET * max(max(max(a.x, a.y), a.z), reach)
}

/// The origin of a ray leaving the surface point `p` (of [`spawn_offset`]'s `reach`) on the
/// side the unit normal `n` faces: `p` moved off the surface by [`spawn_offset`], so that the
/// ray cannot hit the same surface at t ≈ 0.
#[inline]
pub fn spawn_origin(p: Vec3, reach: Real, n: Vec3) -> Vec3 {
    p + spawn_offset(p, reach) * n
}

/// A ray leaving the surface point `p` (of [`spawn_offset`]'s `reach`; unit normal `n`, either
/// orientation) along unit `dir`, from [`spawn_origin`] on the side `dir` goes. Every secondary
/// ray is created here or, for shadow rays that all leave on one side, from one
/// [`spawn_origin`].
#[inline]
pub fn spawn_ray(p: Vec3, reach: Real, n: Vec3, dir: Vec3) -> Ray {
    let side = if dir.dot(n) >= 0.0 { n } else { -n };
    Ray {
        origin: spawn_origin(p, reach, side),
        dir,
    }
}

/// Mirror `incident` about the unit normal `n` (either orientation).
#[inline]
pub fn reflect(incident: Vec3, n: Vec3) -> Vec3 {
    incident - 2.0 * incident.dot(n) * n
}

/// Snell refraction of the unit `incident` through a surface with unit normal `n` facing against
/// `incident`, where `eta` = n_from / n_to. `None` means total internal reflection.
///
/// The vector form is the one in Glassner, *An Introduction to Ray Tracing* (1989), ch. 6.
#[inline]
pub fn refract(incident: Vec3, n: Vec3, eta: Real) -> Option<Vec3> {
    let cos_i = -incident.dot(n);
    let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    if k < 0.0 {
        return None;
    }
    Some(eta * incident + (eta * cos_i - k.sqrt()) * n)
}

/// The real roots of `a t² + b t + c = 0`, smaller first.
///
/// Uses the cancellation-free form q = −(b + sign(b)·√Δ)/2, t₀ = q/a, t₁ = c/q
/// (Press et al., *Numerical Recipes*, §5.6) so that neither root loses digits when b² ≫ 4ac.
/// The same form covers a vanishing `a` without a threshold: then q → −b, t₁ = c/q tends to the
/// linear equation's root −c/b, and t₀ = q/a to ±∞ (exactly ∞ for a = 0), the root that went to
/// infinity. A test such as |a| < ε·(|b| + |c|) would compare a dimensionless coefficient with a
/// length and an area, and so depend on the scene's scale: scaled up, every ray's equation
/// would become "linear" and lose its far root.
#[inline]
pub fn solve_quadratic(a: Real, b: Real, c: Real) -> Option<(Real, Real)> {
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    if q == 0.0 {
        // b = 0 and ac = 0: both roots zero if a ≠ 0; if a = 0 too, c ≠ 0 has no root and
        // c = 0 is the degenerate everywhere (a ray lying in the surface), which is no hit.
        return (a != 0.0).then_some((0.0, 0.0));
    }
    let (t0, t1) = (q / a, c / q);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// The first of the roots `(t0, t1)` (t0 ≤ t1) that lies in `range` and passes `accept`.
#[inline]
pub fn first_root(
    (t0, t1): (Real, Real),
    range: &Range<Real>,
    mut accept: impl FnMut(Real) -> bool,
) -> Option<Real> {
    [t0, t1]
        .into_iter()
        .find(|&t| range.contains(&t) && accept(t))
}

/// Numbers in [0, 1) from Marsaglia's xorshift64 (2003) started at `seed`: the unit tests'
/// fixed "random" inputs.
#[cfg(test)]
pub(crate) fn test_numbers(seed: u64) -> impl FnMut() -> Real {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as Real / (1u64 << 53) as Real
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_roots_scale_with_the_equation() {
        // a is dimensionless, b a length, c an area: scaling lengths by k scales the roots by
        // k. A degeneracy threshold on |a| against |b| + |c| would break this for large k.
        let (a, b, c) = (0.01, -3.0, 2.0);
        let (r0, r1) = solve_quadratic(a, b, c).unwrap();
        for k in [1e-9, 1e-6, 1e-3, 1.0, 1e3, 1e6, 1e9, 1e12] {
            let (t0, t1) = solve_quadratic(a, b * k, c * k * k).unwrap();
            assert!((t0 / k - r0).abs() <= 1e-14 * r0, "k = {k}: t0 = {t0}");
            assert!((t1 / k - r1).abs() <= 1e-14 * r1, "k = {k}: t1 = {t1}");
        }
    }

    #[test]
    fn a_linear_equation_has_its_root_and_one_at_infinity() {
        // The infinite root's sign is the limit's from the side the zero's sign gives.
        let root = |a, b, c| solve_quadratic(a, b, c);
        assert_eq!(root(0.0, 2.0, -4.0), Some((Real::NEG_INFINITY, 2.0)));
        assert_eq!(root(-0.0, 2.0, -4.0), Some((2.0, Real::INFINITY)));
        assert_eq!(root(0.0, -2.0, -4.0), Some((-2.0, Real::INFINITY)));
        assert_eq!(solve_quadratic(0.0, 0.0, 1.0), None);
        assert_eq!(solve_quadratic(0.0, 0.0, 0.0), None);
        assert_eq!(solve_quadratic(3.0, 0.0, 0.0), Some((0.0, 0.0)));
    }

    #[test]
    fn quadratic_roots_are_exact_for_simple_cases() {
        assert_eq!(solve_quadratic(1.0, -3.0, 2.0), Some((1.0, 2.0)));
        assert_eq!(solve_quadratic(1.0, 0.0, 1.0), None);
    }

    #[test]
    fn quadratic_keeps_the_small_root_when_b_dominates() {
        // Roots 1e-9 and 1e9: the textbook formula returns 0 for the small one.
        let (t0, t1) = solve_quadratic(1.0, -(1e9 + 1e-9), 1.0).unwrap();
        assert!((t0 - 1e-9).abs() / 1e-9 < 1e-12, "t0 = {t0}");
        assert!((t1 - 1e9).abs() / 1e9 < 1e-12, "t1 = {t1}");
    }

    #[test]
    fn reflect_mirrors_about_the_normal() {
        let r = reflect(Vec3::new(1.0, -1.0, 0.0), Vec3::Y);
        assert_eq!(r, Vec3::new(1.0, 1.0, 0.0));
    }

    #[test]
    fn refract_obeys_snell_and_detects_total_internal_reflection() {
        let theta_i = Real::to_radians(30.0);
        let d = Vec3::new(theta_i.sin(), -theta_i.cos(), 0.0);
        let t = refract(d, Vec3::Y, 1.0 / 1.5).unwrap();
        let sin_t = t.x / t.length();
        assert!((theta_i.sin() - 1.5 * sin_t).abs() < 1e-12);
        assert!((t.length() - 1.0).abs() < 1e-12);
        // From glass to air beyond the critical angle (41.8°) nothing is transmitted.
        let steep = Real::to_radians(60.0);
        let d = Vec3::new(steep.sin(), -steep.cos(), 0.0);
        assert_eq!(refract(d, Vec3::Y, 1.5), None);
        // Head-on rays pass undeviated.
        assert_eq!(refract(-Vec3::Y, Vec3::Y, 1.0 / 1.5), Some(-Vec3::Y));
    }
}
