//! Bounded planar quad given by four corners (the course template's `Plane`), with s,t texture
//! coordinates and an optional two-colour checker pattern.

use super::{Flat, Hints, Shape, Surface};
use crate::math::{Aabb, Color, Ray, Real, Similarity, Vec3};
use crate::texture::Footprint;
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

/// The unit normal of edges `ab` and `ad`, the longer `scale` long. Their cross product is
/// normalised as it is where its length is finite; beyond (edges longer than about 1e77, which
/// scene files allow up to 1e150) the edges are scaled down first.
fn unit_normal(ab: Vec3, ad: Vec3, scale: Real) -> Vec3 {
    let n = ab.cross(ad);
    if n.length_squared().is_finite() {
        n.normalize()
    } else {
        (ab / scale).cross(ad / scale).normalize()
    }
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
            normal: unit_normal(ab, ad, scale),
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
    /// Parallelograms only: the lanes' inside test is 0 ≤ s, t ≤ 1.
    fn lane_shape(&self) -> Option<crate::lanes::LaneShape> {
        self.parallelogram.then(|| crate::lanes::LaneShape::Quad {
            corners: self.corners,
            checker: self.checker.as_ref().map(|c| (c.size, c.colors)),
        })
    }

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

    fn varies(&self) -> bool {
        self.checker.is_some()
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

    /// The checker box filtered over the footprint's bounding box in checker-square units
    /// (u, v as in [`Shape::surface`]): the colour is the two colours mixed by the fraction of
    /// the box that `colors[1]` covers, in closed form (the separable box integral of the
    /// checkerboard: Pharr, Jakob and Humphreys, *Physically Based Rendering*, 3rd ed. §10.5.1,
    /// `Checkerboard2DTexture`; 4th ed. §10.5, `Checkerboard()`). A box inside one square
    /// is the point sample, bit for bit; a zero or NaN footprint too; an infinite one the mean
    /// of the two colours. The cell is the point sample's.
    fn surface_over(&self, p: Vec3, footprint: &Footprint, base: Color) -> Surface {
        let point = self.surface(p, base);
        let Some(checker) = &self.checker else {
            return point;
        };
        let (s, t) = self.st(p);
        let [s_length, t_length] = self.axes_lengths;
        // The same expressions as the point sample's, so that its squares are the ones filtered.
        let (u, v) = (s / s_length / checker.size, t / t_length / checker.size);
        // du/dx = dpdx·s_axis / (|s_axis|·size), and likewise for y and v: u and v are linear
        // in p. The box bounding the parallelogram p + a·dpdx + b·dpdy (a, b ∈ [−½, ½]) has
        // half-widths (|du/dx| + |du/dy|)/2 and (|dv/dx| + |dv/dy|)/2.
        let du = |d: Vec3| d.dot(self.s_axis) / s_length / checker.size;
        let dv = |d: Vec3| d.dot(self.t_axis) / t_length / checker.size;
        // A NaN footprint (or hit point) says nothing about the area: keep the point sample.
        if footprint.dpdx.is_nan() || footprint.dpdy.is_nan() || !(u.is_finite() && v.is_finite()) {
            return point;
        }
        // An infinite footprint's products may still be NaN (∞·0, ∞ − ∞): it covers everything.
        let half = |a: Real, b: Real| {
            let h = 0.5 * (a.abs() + b.abs());
            if h.is_nan() {
                Real::INFINITY
            } else {
                h
            }
        };
        let hu = half(du(footprint.dpdx), du(footprint.dpdy));
        let hv = half(dv(footprint.dpdx), dv(footprint.dpdy));
        let (fu, u_inside) = odd_cover(u, hu);
        let (fv, v_inside) = odd_cover(v, hv);
        if u_inside && v_inside {
            return point;
        }
        // Square (i, j) has colours[1] when exactly one of i, j is odd; the box is a product of
        // intervals and the pattern a product of square waves (as ±1), so the fraction of it in
        // such squares is fu·(1 − fv) + fv·(1 − fu).
        let f = fu * (1.0 - fv) + fv * (1.0 - fu);
        Surface {
            color: checker.colors[0] * (1.0 - f) + checker.colors[1] * f,
            cell: point.cell,
        }
    }
}

/// Half-widths beyond which an interval holds so many squares that its odd fraction is ½ to
/// within rounding (the error is at most 1/(4h)).
const MANY_SQUARES: Real = 1e15;

/// The fraction of the interval [x − h, x + h] (h ≥ 0, not NaN) that lies in odd squares
/// (⌊y⌋ odd), and whether the interval lies within one square.
///
/// The integral of the odd squares' indicator from 0 to y is bumpInt(y) = ⌊y/2⌋ +
/// 2·max(y/2 − ⌊y/2⌋ − ½, 0) (pbrt, as cited at [`Plane::surface_over`]), so the fraction is
/// (bumpInt(x + h) − bumpInt(x − h)) / 2h. Taken literally that difference cancels: at
/// x = 10⁶ and h = 10⁻⁶ both terms are near 5·10⁵ and their rounding (10⁻¹⁰) is 10⁻⁴ of the
/// width, and even near 0 the fractional parts lose a tiny interval next to an edge. So x is
/// first moved by the integer n nearest it (exact: the two are within a factor of two, or n
/// is 0), which leaves x in [−½, ½] with its nearest edge at 0, where floats are finest; an odd
/// n swaps odd and even. Then the integral is split into the lengths of the two end squares'
/// pieces, each computed from its own edge (also exact, or nearly), and the whole odd squares
/// between them, an integer count.
fn odd_cover(x: Real, h: Real) -> (Real, bool) {
    if h >= MANY_SQUARES {
        return (0.5, false);
    }
    let odd = |k: Real| (0.5 * k).floor() != 0.5 * k;
    let n = x.round();
    let x = x - n;
    let (lo, hi) = (x - h, x + h);
    let (a, b) = (lo.floor(), hi.floor());
    let inside = a == b;
    let fraction = if inside {
        Real::from(u8::from(odd(a)))
    } else {
        // Odd squares wholly inside: the odd integers k with a + 1 ≤ k < b, ⌊b/2⌋ − ⌊(a+1)/2⌋.
        let whole = (0.5 * b).floor() - (0.5 * (a + 1.0)).floor();
        let first = if odd(a) { a + 1.0 - lo } else { 0.0 };
        let last = if odd(b) { hi - b } else { 0.0 };
        // Each term is accurate but their sum may round a hair outside [0, 1].
        ((whole + first + last) / (hi - lo)).clamp(0.0, 1.0)
    };
    if odd(n) {
        (1.0 - fraction, inside)
    } else {
        (fraction, inside)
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

    /// A rectangle in a general position (edges along neither axis, not through the origin)
    /// with a 0.7-unit checker of two colours, its corners in order or reversed (the other
    /// face, and the squares counted from the other corner).
    fn tilted(reversed: bool) -> Plane {
        let (e_s, e_t) = tilted_axes();
        let a = Vec3::new(3.0, -2.0, 1.5);
        let mut corners = [
            a,
            a + 40.0 * e_s,
            a + 40.0 * e_s + 30.0 * e_t,
            a + 30.0 * e_t,
        ];
        if reversed {
            corners.reverse();
        }
        let [a, b, c, d] = corners;
        Plane::new(a, b, c, d).with_checker(Checker {
            size: 0.7,
            colors: [Color::new(0.1, 0.2, 0.9), Color::new(0.9, 0.5, 0.1)],
        })
    }

    /// Two orthonormal directions of [`tilted`]'s plane.
    fn tilted_axes() -> (Vec3, Vec3) {
        let e_s = Vec3::new(1.0, 2.0, 0.5).normalize();
        let e_t = e_s.cross(Vec3::new(0.0, 0.3, 1.0)).normalize();
        (e_s, e_t)
    }

    /// u, v of `p` in checker squares, as [`Plane::surface`] computes them, and the unit edge
    /// directions along which they grow.
    fn uv(plane: &Plane, p: Vec3) -> ((Real, Real), (Vec3, Vec3)) {
        let (s, t) = plane.st(p);
        let [sl, tl] = plane.axes_lengths();
        let size = plane.checker.as_ref().unwrap().size;
        let along = (plane.s_axis / sl, plane.t_axis / tl);
        ((s / sl / size, t / tl / size), along)
    }

    /// SplitMix64: a tiny seeded generator for the brute force's jitter.
    fn splitmix(state: &mut u64) -> Real {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as Real / (1u64 << 53) as Real
    }

    /// The box filter by brute force: the mean of `Plane::surface` over an n×n jittered
    /// (stratified) grid of points of the filter's (u, v) box, the one `surface_over` bounds
    /// the footprint by, mapped back onto the plane.
    fn brute_force(plane: &Plane, p: Vec3, f: &Footprint, n: usize, seed: u64) -> Color {
        let (_, (e_u, e_v)) = uv(plane, p);
        let size = plane.checker.as_ref().unwrap().size;
        let half = |e: Vec3| 0.5 * (f.dpdx.dot(e).abs() + f.dpdy.dot(e).abs()) / size;
        let (hu, hv) = (half(e_u), half(e_v));
        let mut rng = seed;
        let mut sum = Color::ZERO;
        for i in 0..n {
            for j in 0..n {
                let a = -hu + 2.0 * hu * (i as Real + splitmix(&mut rng)) / n as Real;
                let b = -hv + 2.0 * hv * (j as Real + splitmix(&mut rng)) / n as Real;
                sum += plane
                    .surface(p + size * (a * e_u + b * e_v), Color::ONE)
                    .color;
            }
        }
        sum / (n * n) as Real
    }

    fn runner(cases: u32) -> proptest::test_runner::TestRunner {
        use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
        let config = Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        };
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
    }

    #[test]
    fn filtered_checker_is_the_box_average_of_point_samples() {
        use proptest::prelude::*;
        // Footprint edges 10⁻⁶ to 10³ squares long, any direction in the plane, any centre
        // up to 10⁶ squares out, on both faces of the quad.
        let case = (
            (-1.0e6..1.0e6 as Real, -1.0e6..1.0e6 as Real),
            (-6.0..3.0 as Real, 0.0..std::f64::consts::TAU as Real),
            (-6.0..3.0 as Real, 0.0..std::f64::consts::TAU as Real),
            any::<bool>(),
            any::<u64>(),
        );
        const N: usize = 400;
        let result = runner(48).run(&case, |((cu, cv), (lx, ax), (ly, ay), reversed, seed)| {
            let plane = tilted(reversed);
            let (e_s, e_t) = tilted_axes();
            let size = 0.7;
            // Half the centres near the origin, where the squares are small numbers, half far.
            let far = seed % 2 == 0;
            let (cu, cv) = if far {
                (cu, cv)
            } else {
                (cu * 1e-5, cv * 1e-5)
            };
            let p = plane.corners()[0] + size * (cu * e_s + cv * e_t);
            let side = |l: Real, angle: Real| {
                size * (10.0 as Real).powf(l) * (angle.cos() * e_s + angle.sin() * e_t)
            };
            let f = Footprint {
                dpdx: side(lx, ax),
                dpdy: side(ly, ay),
            };
            let got = plane.surface_over(p, &f, Color::ONE);
            let want = brute_force(&plane, p, &f, N, seed);
            prop_assert_eq!(got.cell, plane.surface(p, Color::ONE).cell);
            // Jittered strata are unbiased; only strata an edge crosses vary, so the standard
            // deviation of the mean is at most 1/(2N) of the colours' difference (0.8 here).
            // Ten of them, and the position error of points 10⁶ squares out (10⁻¹⁰ squares
            // against a box 2·10⁻⁶ wide: 10⁻⁴), leave room.
            let tolerance = 10.0 / (2.0 * N as Real) * 0.8 + 1e-4;
            let error = (got.color - want).abs().max_element();
            prop_assert!(
                error <= tolerance,
                "p {p} f {f:?}: {} against {want}, off by {error}",
                got.color
            );
            Ok(())
        });
        result.unwrap();
    }

    #[test]
    fn a_footprint_inside_one_square_is_the_point_sample() {
        let (e_s, e_t) = tilted_axes();
        for reversed in [false, true] {
            let plane = tilted(reversed);
            let a = plane.corners()[0];
            for (u, v) in [(0.5, 0.5), (3.25, -7.75), (1.0e6 + 0.5, -2.0e6 + 0.1)] {
                let p = a + 0.7 * (u * e_s + v * e_t);
                // Up to a hair under the distance to the nearest edge, in any direction.
                let margin = 0.7 * 0.09 / std::f64::consts::SQRT_2 as Real;
                for k in 0..16 {
                    let angle = k as Real * 0.4;
                    let d = margin * (angle.cos() * e_s + angle.sin() * e_t);
                    let f = Footprint {
                        dpdx: d,
                        dpdy: d.cross(plane.normal) * 0.3,
                    };
                    let got = plane.surface_over(p, &f, Color::ONE);
                    let want = plane.surface(p, Color::ONE);
                    assert_eq!(got.cell, want.cell);
                    assert_eq!(
                        got.color.to_array().map(Real::to_bits),
                        want.color.to_array().map(Real::to_bits)
                    );
                }
            }
        }
    }

    #[test]
    fn a_footprint_over_many_squares_tends_to_the_mean_colour() {
        let (e_s, e_t) = tilted_axes();
        let plane = tilted(false);
        let colors = plane.checker.as_ref().unwrap().colors;
        let mean = 0.5 * (colors[0] + colors[1]);
        let p = plane.corners()[0] + 0.7 * (2.3 * e_s + 4.1 * e_t);
        let mut last = Real::INFINITY;
        for squares in [3.3, 33.3, 333.3, 3333.3, 1.0e9 + 0.3] {
            let f = Footprint {
                dpdx: 0.7 * squares * (0.8 * e_s + 0.6 * e_t),
                dpdy: 0.7 * squares * (-0.6 * e_s + 0.8 * e_t),
            };
            let error = (plane.surface_over(p, &f, Color::ONE).color - mean)
                .abs()
                .max_element();
            // A box h squares wide is off the even split by at most one square's worth in each
            // axis: ≤ 1/(2·2h) of each fraction, so the error falls as 1/h.
            assert!(error <= 0.8 / squares, "{squares} squares: off by {error}");
            assert!(error <= last);
            last = error;
        }
    }

    #[test]
    fn degenerate_footprints_neither_panic_nor_give_nan() {
        let (e_s, e_t) = tilted_axes();
        let plane = tilted(false);
        let colors = plane.checker.as_ref().unwrap().colors;
        // On an edge and at a corner of squares as well as inside one.
        for (u, v) in [(0.5, 0.5), (1.0, 0.5), (2.0, -3.0), (1.0e6, 1.0e6)] {
            let p = plane.corners()[0] + 0.7 * (u * e_s + v * e_t);
            let point = plane.surface(p, Color::ONE);
            let at = |dpdx: Vec3, dpdy: Vec3| {
                plane.surface_over(p, &Footprint { dpdx, dpdy }, Color::ONE)
            };
            assert_eq!(at(Vec3::ZERO, Vec3::ZERO), point);
            assert_eq!(plane.surface_over(p, &Footprint::POINT, Color::ONE), point);
            assert_eq!(at(Vec3::NAN, e_t), point);
            assert_eq!(at(e_s, Vec3::splat(Real::NAN)), point);
            let mean = 0.5 * (colors[0] + colors[1]);
            for (dpdx, dpdy) in [
                (Vec3::INFINITY, Vec3::ZERO),
                (e_s * Real::INFINITY, e_t * Real::INFINITY),
                (e_s * 1e200, e_t),
                (e_s * Real::MAX, e_t * Real::MAX),
            ] {
                let got = at(dpdx, dpdy);
                assert!(got.color.is_finite(), "{dpdx} {dpdy}: {}", got.color);
                assert!(
                    (got.color - mean).abs().max_element() < 1e-9,
                    "{dpdx} {dpdy}: {}",
                    got.color
                );
                assert_eq!(got.cell, point.cell);
            }
            // Far below a float's spacing: still a colour between the two.
            let tiny = at(e_s * 1e-300, e_t * 1e-300).color;
            assert!(tiny.is_finite());
            assert!(
                tiny.cmpge(colors[0].min(colors[1])).all()
                    && tiny.cmple(colors[0].max(colors[1])).all()
            );
        }
        // A plane without a checker has nothing to filter.
        let f = Footprint {
            dpdx: Vec3::X,
            dpdy: Vec3::Z,
        };
        assert_eq!(
            floor().surface_over(Vec3::ZERO, &f, Color::ONE).color,
            Color::ONE
        );
    }

    #[test]
    fn a_box_astride_one_edge_is_split_by_where_the_edge_crosses_it() {
        // The cancellation case: 10⁶ squares out, a box 2·10⁻⁶ wide with the edge a quarter of
        // the way across it; the exact odd fraction is ¼ or ¾.
        let (e_s, e_t) = tilted_axes();
        let plane = tilted(false);
        for base in [0.0, 1.0e6, -1.0e6 - 1.0] {
            let p = plane.corners()[0] + 0.7 * ((base + 0.5e-6) * e_s + 0.5 * e_t);
            let f = Footprint {
                dpdx: 0.7 * 2.0e-6 * e_s,
                dpdy: Vec3::ZERO,
            };
            let got = plane.surface_over(p, &f, Color::ONE).color;
            let left = plane.surface(p - 0.7 * 1.0e-6 * e_s, Color::ONE).color;
            let right = plane.surface(p + 0.7 * 1.0e-6 * e_s, Color::ONE).color;
            assert_ne!(left, right);
            let want = 0.25 * left + 0.75 * right;
            // The centre itself is only known to 10⁻¹⁰ squares out there: 10⁻⁴ of the box.
            assert!(
                (got - want).abs().max_element() < 2e-4,
                "{base}: {got} against {want}"
            );
        }
    }
}
