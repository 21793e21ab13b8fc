//! The Julia-set plane (report section 3.7): a quad whose colour is the escape time of the Julia
//! set z ← z² + c at the hit point.

use super::{Flat, Hints, Plane, Shape, Surface, SurfaceDetail};
use crate::math::{Aabb, Color, Ray, Real, Similarity, Vec3};
use crate::texture::Footprint;
use std::ops::Range;

/// The most texture samples per axis that a filtered look-up ([`Shape::surface_over`]) takes:
/// a footprint far wider than the escape bands costs up to this squared orbits instead of one.
/// A benchmark may try others through [`JuliaPlane::surface_over_capped`].
pub const MAX_FILTER_SAMPLES: u32 = 4;

/// A [`Plane`] coloured by a Julia set: the hit's s,t map linearly onto [−r, r] × [−r, r] of the
/// complex plane, z ← z² + c iterates until |z| > r or `max_iterations`, and the count picks a
/// colour from a smooth palette.
#[derive(Clone, Debug, PartialEq)]
pub struct JuliaPlane {
    /// The quad the set is drawn on; its own texture, if any, is ignored.
    pub plane: Plane,
    /// The constant c = (re, im); the report uses 0.32 + 0.5i.
    pub c: (Real, Real),
    /// Half-width of the mapped square and escape radius; the report uses 1.3.
    pub r: Real,
    /// Iteration cap.
    pub max_iterations: u32,
    /// The colour for each escape count 0..=max_iterations, computed once: the palette's three
    /// cosines depend on the count alone, so a hit need not pay for them.
    colors: Vec<Color>,
}

impl JuliaPlane {
    /// The report's set (c = 0.32 + 0.5i, r = 1.3) on `plane`, with 100 iterations.
    pub fn new(plane: Plane) -> Self {
        Self::with_parameters(plane, (0.32, 0.5), 1.3, 100)
    }

    /// A Julia plane with constant `c`, radius `r` and an iteration cap.
    pub fn with_parameters(plane: Plane, c: (Real, Real), r: Real, max_iterations: u32) -> Self {
        let colors = (0..=max_iterations)
            .map(|n| {
                if n == max_iterations {
                    INSIDE
                } else {
                    // sqrt spreads the many low counts far from the set over more of the palette.
                    palette((n as Real / max_iterations as Real).sqrt())
                }
            })
            .collect();
        Self {
            plane,
            c,
            r,
            max_iterations,
            colors,
        }
    }

    /// Iterations before z escapes |z| > r, starting from z = (re, im); `max_iterations` if never.
    pub fn escape_time(&self, re: Real, im: Real) -> u32 {
        self.escape_times([(re, im)])[0]
    }

    /// The colour of escape count `n`, and the count as the texture cell.
    pub fn cell(&self, n: u32) -> Surface {
        Surface {
            color: self.colors[n as usize],
            cell: n,
        }
    }

    /// [`Self::escape_time`] of `LANES` starting points at once. Each lane's orbit is a chain
    /// of dependent products, so one orbit leaves the multipliers idle most of the time;
    /// interleaving independent orbits fills them. Every lane computes exactly what
    /// `escape_time` does.
    // Always inlined, so that a caller compiled for wider vectors (the lanes prototype's AVX2
    // kernel, `crate::lanes`) runs the orbits in its registers.
    #[inline(always)]
    pub fn escape_times<const LANES: usize>(&self, starts: [(Real, Real); LANES]) -> [u32; LANES] {
        let (mut x, mut y) = (starts.map(|s| s.0), starts.map(|s| s.1));
        let r2 = self.r * self.r;
        // Branch-free across lanes, so that they fill vector registers: a lane stays alive
        // until its first |z|² > r² and counts the iterations it was alive after that test,
        // which is its escape count. An escaped lane goes on iterating (towards ∞, then NaN)
        // unseen, as it is never alive again.
        let mut alive = [true; LANES];
        let mut counts = [0u32; LANES];
        for _ in 0..self.max_iterations {
            for l in 0..LANES {
                // "Not escaped" is !(|z|² > r²), which a NaN |z|² (an orbit from a NaN
                // start) passes, as in a plain loop.
                let m2 = x[l] * x[l] + y[l] * y[l];
                alive[l] &= m2 <= r2 || m2.is_nan();
                counts[l] += u32::from(alive[l]);
                (x[l], y[l]) = (
                    x[l] * x[l] - y[l] * y[l] + self.c.0,
                    2.0 * x[l] * y[l] + self.c.1,
                );
            }
            if !alive.contains(&true) {
                break;
            }
        }
        counts
    }

    /// The colours and escape counts at `LANES` points, their orbits side by side
    /// ([`Self::escape_times`]).
    fn cells<const LANES: usize>(&self, points: [Vec3; LANES]) -> [Surface; LANES] {
        self.escape_times(points.map(|p| self.start(p)))
            .map(|n| self.cell(n))
    }

    /// The point of the complex plane that surface point `p` maps to.
    #[inline(always)]
    pub fn start(&self, p: Vec3) -> (Real, Real) {
        let (s, t) = self.plane.st(p);
        ((2.0 * s - 1.0) * self.r, (2.0 * t - 1.0) * self.r)
    }

    /// The colour, escape count and cell radius at `p` from one orbit: the escape count
    /// falls out of the orbit that bounds the radius ([`crate::shape::Hints::cell_radius`]).
    pub fn surface_with_radius(&self, p: Vec3) -> SurfaceDetail {
        self.surfaces_with_radius([p])[0]
    }

    /// [`Self::surface_with_radius`] of `LANES` points at once, their orbits side by side as in
    /// [`Self::escape_times`]; every lane computes exactly what one orbit does.
    pub fn surfaces_with_radius<const LANES: usize>(
        &self,
        points: [Vec3; LANES],
    ) -> [SurfaceDetail; LANES] {
        let starts = points.map(|p| self.start(p));
        let (mut x, mut y) = (starts.map(|s| s.0), starts.map(|s| s.1));
        let (mut dx, mut dy) = ([1.0 as Real; LANES], [0.0 as Real; LANES]);
        let r2 = self.r * self.r;
        // The least gap²/|dz|² so far, kept as a fraction to keep divisions out of the loop;
        // the gap r − |z| is bounded below by (r² − |z|²)/2r, which needs no square root.
        let (mut num, mut den) = ([1.0 as Real; LANES], [0.0 as Real; LANES]);
        let mut escaped: [Option<Real>; LANES] = [None; LANES];
        let mut counts = [self.max_iterations; LANES];
        let mut running = LANES;
        for i in 0..self.max_iterations {
            for l in 0..LANES {
                if escaped[l].is_some() {
                    continue;
                }
                let m2 = x[l] * x[l] + y[l] * y[l];
                if m2 > r2 {
                    escaped[l] = Some(m2);
                    counts[l] = i;
                    running -= 1;
                    continue;
                }
                let gap = (r2 - m2) / (2.0 * self.r);
                let d2 = dx[l] * dx[l] + dy[l] * dy[l];
                if gap * gap * den[l] < num[l] * d2 {
                    (num[l], den[l]) = (gap * gap, d2);
                }
                (dx[l], dy[l]) = (
                    2.0 * (x[l] * dx[l] - y[l] * dy[l]),
                    2.0 * (x[l] * dy[l] + y[l] * dx[l]),
                );
                (x[l], y[l]) = (
                    x[l] * x[l] - y[l] * y[l] + self.c.0,
                    2.0 * x[l] * y[l] + self.c.1,
                );
            }
            if running == 0 {
                break;
            }
        }
        let [sa, ta] = self.plane.axes_lengths();
        let per_world = 2.0 * self.r * sa.max(ta);
        std::array::from_fn(|l| {
            let mut radius2 = num[l] / den[l];
            if let Some(m2) = escaped[l] {
                let gap = m2.sqrt() - self.r;
                radius2 = radius2.min(gap * gap / (dx[l] * dx[l] + dy[l] * dy[l]));
            }
            SurfaceDetail {
                surface: self.cell(counts[l]),
                cell_radius: radius2.sqrt() / per_world,
            }
        })
    }
}

impl JuliaPlane {
    /// [`Shape::surface_over`] with at most `cap` texture samples per axis (at least one)
    /// instead of [`MAX_FILTER_SAMPLES`].
    pub fn surface_over_capped(&self, p: Vec3, footprint: &Footprint, cap: u32) -> Surface {
        self.filtered(p, footprint, self.surface_with_radius(p), cap)
    }

    /// The surface over `footprint` given the point sample and cell radius at its centre
    /// (`centre`, from [`Self::surfaces_with_radius`]): the point sample where the footprint
    /// fits within the cell radius, else the mean colour of K×K texture samples.
    fn filtered(&self, p: Vec3, footprint: &Footprint, centre: SurfaceDetail, cap: u32) -> Surface {
        let radius = footprint.radius();
        // Within the cell radius no escape count differs from the centre's (to first order),
        // so the average is the point sample. A zero footprint covers nothing; a NaN or
        // infinite one gives no area the orbits could sample (an infinite patch has no finite
        // sample positions), so these are the point sample too.
        if !(radius >= centre.cell_radius && radius > 0.0 && radius.is_finite()) {
            return centre.surface;
        }
        let k = samples_per_axis(radius / centre.cell_radius, cap);
        Surface {
            color: self.mean_over(p, footprint, k),
            cell: centre.surface.cell,
        }
    }

    /// The mean of the escape-count colours at the centres of a k×k grid of strata over the
    /// patch `p + a·dpdx + b·dpdy`, a, b ∈ [−½, ½]: a box filter of the report's colours, not a
    /// smooth colouring. Orbits only, eight side by side ([`Self::escape_times`]) then four,
    /// then one by one, as [`Shape::surfaces`] runs them.
    fn mean_over(&self, p: Vec3, footprint: &Footprint, k: u32) -> Color {
        let total = k * k;
        let at = |n: u32| {
            let offset = |i: u32| (i as Real + 0.5) / k as Real - 0.5;
            p + offset(n % k) * footprint.dpdx + offset(n / k) * footprint.dpdy
        };
        let mut sum = Color::ZERO;
        let mut n = 0;
        while n + 8 <= total {
            for s in self.cells::<8>(std::array::from_fn(|l| at(n + l as u32))) {
                sum += s.color;
            }
            n += 8;
        }
        if n + 4 <= total {
            for s in self.cells::<4>(std::array::from_fn(|l| at(n + l as u32))) {
                sum += s.color;
            }
            n += 4;
        }
        for m in n..total {
            sum += self.cell(self.escape_times([self.start(at(m))])[0]).color;
        }
        sum / total as Real
    }
}

/// Texture samples per axis for a footprint `ratio` times the cell radius (at least 1): two
/// just over it, one more for each doubling, at most `cap` (and at least one). The cell radius
/// is the distance to the nearest change of count, not the width of a band, so a large ratio
/// says the patch may hold many bands, or that its centre lies close to one edge; the cap keeps
/// the second, common next to every edge, from costing more than a few orbits.
fn samples_per_axis(ratio: Real, cap: u32) -> u32 {
    // log2 of ∞ (a zero cell radius: on an edge) saturates in the cast.
    let k = (2.0 + ratio.log2().floor()).max(2.0) as u32;
    k.min(cap).max(1)
}

/// `out[k] = one(points[k])` for every point, `N` at a time through `many` (whose lanes answer
/// as `one` does, only side by side); the points left over (fewer than `N`) go to `rest`.
fn in_lanes<T: Copy, const N: usize>(
    points: &[Vec3],
    out: &mut [T],
    many: impl Fn([Vec3; N]) -> [T; N],
    rest: impl FnOnce(&[Vec3], &mut [T]),
) {
    let mut groups = points.chunks_exact(N);
    let mut outs = out.chunks_exact_mut(N);
    for (p, o) in (&mut groups).zip(&mut outs) {
        o.copy_from_slice(&many(std::array::from_fn(|l| p[l])));
    }
    rest(groups.remainder(), outs.into_remainder());
}

/// [`in_lanes`] four at a time, the one to three left over one by one.
fn in_fours<T: Copy>(
    points: &[Vec3],
    out: &mut [T],
    four: impl Fn([Vec3; 4]) -> [T; 4],
    one: impl Fn(Vec3) -> T,
) {
    in_lanes(points, out, four, |points, out| {
        for (p, o) in points.iter().zip(out) {
            *o = one(*p);
        }
    });
}

/// Points that never escape: near-black.
const INSIDE: Color = Color::new(0.02, 0.01, 0.05);

/// A cosine palette (Quilez, "Palettes", 1999): a + b·cos(2π(c·t + d)), here running from deep
/// blue through violet and orange to pale yellow as `t` goes 0 → 1.
fn palette(t: Real) -> Color {
    let a = Color::new(0.5, 0.5, 0.5);
    let b = Color::new(0.5, 0.5, 0.5);
    let c = Color::new(1.0, 1.0, 0.5);
    let d = Color::new(0.80, 0.90, 0.30);
    let phase = crate::math::consts::TAU * (c * t + d);
    a + b * Color::new(phase.x.cos(), phase.y.cos(), phase.z.cos())
}

impl Shape for JuliaPlane {
    /// The report's set only (the lanes build their f64 set from the corners, and check that
    /// it colours as this one does).
    fn lane_shape(&self) -> Option<crate::lanes::LaneShape> {
        let report = self.c == (0.32, 0.5) && self.r == 1.3 && self.max_iterations == 100;
        match self.plane.lane_shape()? {
            crate::lanes::LaneShape::Quad { corners, .. } if report => {
                Some(crate::lanes::LaneShape::Julia { corners })
            }
            _ => None,
        }
    }

    fn intersect(&self, ray: &Ray, t_range: Range<Real>) -> Option<Real> {
        self.plane.intersect(ray, t_range)
    }

    fn encloses_volume(&self) -> bool {
        false
    }

    fn varies(&self) -> bool {
        true
    }

    fn normal(&self, p: Vec3) -> Vec3 {
        self.plane.normal(p)
    }

    fn bounds(&self) -> Aabb {
        self.plane.bounds()
    }

    /// The set stays on the quad's own s,t: it moves and scales with it.
    fn transformed(&self, by: &Similarity) -> Box<dyn Shape> {
        Box::new(Self {
            plane: self.plane.moved(by),
            ..self.clone()
        })
    }

    fn surface(&self, p: Vec3, _base: Color) -> Surface {
        let (re, im) = self.start(p);
        self.cell(self.escape_time(re, im))
    }

    /// Eight orbits at a time ([`JuliaPlane::escape_times`]), then four, then one by one.
    /// Each orbit is a chain of dependent products: eight side by side fill four vector
    /// registers, enough to hide the latency of each product.
    fn surfaces(&self, points: &[Vec3], base: Color, out: &mut [Surface]) {
        in_lanes(
            points,
            out,
            |p| self.cells::<8>(p),
            |points, out| in_fours(points, out, |p| self.cells(p), |p| self.surface(p, base)),
        );
    }

    /// The point sample where the footprint fits within the cell radius at `p`
    /// ([`Hints::cell_radius`]: no count changes there, to first order), bit for bit; else the
    /// mean of the escape-count colours over the footprint from K×K texture samples (orbits,
    /// no rays), K from 2 up to [`MAX_FILTER_SAMPLES`] as the footprint outgrows the cell
    /// radius. The cell is the count at `p`.
    fn surface_over(&self, p: Vec3, footprint: &Footprint, _base: Color) -> Surface {
        self.surface_over_capped(p, footprint, MAX_FILTER_SAMPLES)
    }

    /// The centres' orbits four at a time ([`JuliaPlane::surfaces_with_radius`]); then only
    /// the footprints wider than their cell radii take texture samples.
    fn surfaces_over(
        &self,
        points: &[Vec3],
        footprints: &[Footprint],
        _base: Color,
        out: &mut [Surface],
    ) {
        let mut centres = [SurfaceDetail::default(); 4];
        let groups = points.chunks(4).zip(footprints.chunks(4));
        for ((points, footprints), out) in groups.zip(out.chunks_mut(4)) {
            let centres = &mut centres[..points.len()];
            in_fours(
                points,
                centres,
                |p| self.surfaces_with_radius(p),
                |p| self.surface_with_radius(p),
            );
            for (((p, f), c), o) in points.iter().zip(footprints).zip(centres).zip(out) {
                *o = self.filtered(*p, f, *c, MAX_FILTER_SAMPLES);
            }
        }
    }
}

impl Hints for JuliaPlane {
    /// A flat convex quad: its outline is where it is seen.
    fn hull_is_silhouette(&self) -> bool {
        true
    }

    fn hull(&self, viewpoint: Vec3) -> Option<Vec<Vec3>> {
        self.plane.hull(viewpoint)
    }

    fn flat(&self) -> Option<Flat> {
        self.plane.flat()
    }

    /// First order: a disc of radius ρ around z₀ maps after k steps into one of radius
    /// ρ·|dz_k/dz₀| (dz_{k+1} = 2 z_k dz_k) around z_k, so the escape count cannot change while
    /// that stays inside the gap between |z_k| and the escape radius, for every k up to the
    /// escape. Converted from the complex plane to world units by the larger of the quad's two
    /// scales. Second-order terms are ignored: the first order sets the radius's scale, and the
    /// adaptive error is insensitive to a constant factor on it.
    fn cell_radius(&self, p: Vec3) -> Real {
        self.surface_with_radius(p).cell_radius
    }

    /// Four orbits at a time ([`JuliaPlane::surfaces_with_radius`]).
    fn surface_details(&self, points: &[Vec3], out: &mut [SurfaceDetail]) -> bool {
        in_fours(
            points,
            out,
            |p| self.surfaces_with_radius(p),
            |p| self.surface_with_radius(p),
        );
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn julia() -> JuliaPlane {
        JuliaPlane::new(Plane::new(
            Vec3::new(-1.0, -1.0, -5.0),
            Vec3::new(1.0, -1.0, -5.0),
            Vec3::new(1.0, 1.0, -5.0),
            Vec3::new(-1.0, 1.0, -5.0),
        ))
    }

    #[test]
    fn the_escape_count_holds_within_the_cell_radius() {
        let j = julia();
        let count = |p: Vec3| j.surface(p, Color::ONE).cell;
        let (mut checked, mut held, mut changed_beyond) = (0, 0, 0);
        for k in 0..400 {
            let a = k as Real * 0.618_033_988_75;
            let p = Vec3::new((a * 7.0).sin() * 0.9, (a * 3.0).cos() * 0.9, -5.0);
            let r = j.cell_radius(p);
            if !(r > 0.0 && r < 0.05) {
                continue; // far from any edge, or on one
            }
            for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y] {
                checked += 1;
                held += usize::from(count(p + 0.5 * r * d) == count(p));
                changed_beyond += usize::from(count(p + 20.0 * r * d) != count(p));
            }
        }
        assert!(checked > 200, "only {checked} offsets");
        // First order, so not exact, but close; and not vacuous: far beyond it, counts change.
        assert!(held as f64 >= 0.98 * checked as f64, "{held} of {checked}");
        assert!(
            changed_beyond as f64 >= 0.3 * checked as f64,
            "{changed_beyond} of {checked}"
        );
        // The one-loop form agrees with the plain escape count.
        for k in 0..1000 {
            let a = k as Real * 0.414_213_562_37;
            let p = Vec3::new((a * 5.0).sin(), (a * 11.0).cos(), -5.0);
            assert_eq!(j.surface_with_radius(p).surface, j.surface(p, Color::ONE));
        }
    }

    /// One orbit with an early exit, as the report writes the recurrence: the reference for
    /// the branch-free lanes of [`JuliaPlane::escape_times`].
    fn plain_escape_time(j: &JuliaPlane, (mut x, mut y): (Real, Real)) -> u32 {
        for i in 0..j.max_iterations {
            if x * x + y * y > j.r * j.r {
                return i;
            }
            (x, y) = (x * x - y * y + j.c.0, 2.0 * x * y + j.c.1);
        }
        j.max_iterations
    }

    #[test]
    fn side_by_side_orbits_and_batches_answer_as_one_at_a_time() {
        let j = julia();
        let points: Vec<Vec3> = (0..23)
            .map(|k| {
                let a = k as Real * 0.618_033_988_75;
                Vec3::new((a * 7.0).sin() * 0.9, (a * 3.0).cos() * 0.9, -5.0)
            })
            .collect();
        let one = |p: Vec3| j.surface(p, Color::ONE);
        // Every batch length: whole groups of four, and one, two or three left over.
        for len in 0..=points.len() {
            let mut out = vec![Surface::default(); len];
            j.surfaces(&points[..len], Color::ONE, &mut out);
            for (p, o) in points.iter().zip(&out) {
                assert_eq!(*o, one(*p), "batch of {len}");
                assert_eq!(o.cell, plain_escape_time(&j, j.start(*p)), "batch of {len}");
            }
            let mut judged = vec![SurfaceDetail::default(); len];
            assert!(j.surface_details(&points[..len], &mut judged));
            for (p, o) in points.iter().zip(&judged) {
                let want = j.surface_with_radius(*p);
                assert_eq!(o.surface, want.surface, "batch of {len}");
                assert_eq!(
                    o.cell_radius.to_bits(),
                    want.cell_radius.to_bits(),
                    "batch of {len}"
                );
                assert_eq!(want.surface, one(*p));
            }
        }
        let mut out = vec![Surface::default(); points.len()];
        j.surfaces(&points, Color::ONE, &mut out);
        // Lanes that escape at once, late and never, side by side.
        let starts = [(1.3, 0.1), (0.0, 0.0), (0.5, 0.5), (0.1, -0.2)];
        let counts = j.escape_times(starts);
        assert_eq!(counts, starts.map(|(x, y)| j.escape_time(x, y)));
        assert_eq!(counts, starts.map(|s| plain_escape_time(&j, s)));
        // A NaN start never escapes, in a lane as in the plain loop.
        let eight = [
            starts[0],
            starts[1],
            (Real::NAN, 0.0),
            starts[2],
            starts[3],
            (2.0, 2.0),
            (0.3, 0.0),
            (-0.4, 0.6),
        ];
        assert_eq!(
            j.escape_times(eight),
            eight.map(|s| plain_escape_time(&j, s))
        );
        let spread: std::collections::HashSet<u32> = out.iter().map(|o| o.cell).collect();
        assert!(
            spread.len() > 5,
            "counts too alike to test lanes: {spread:?}"
        );
    }

    #[test]
    fn escape_time_matches_hand_iteration() {
        let j = julia();
        // Outside the radius already: zero iterations.
        assert_eq!(j.escape_time(1.3, 0.1), 0);
        assert_eq!(j.escape_time(1.2, 1.2), 0);
        // Counts checked against a plain Python loop of the same recurrence.
        assert_eq!(j.escape_time(0.0, 0.0), 31);
        assert_eq!(j.escape_time(0.5, 0.5), 4);
    }

    #[test]
    fn colour_comes_from_the_set_not_the_material() {
        let j = julia();
        let corner = j.surface(Vec3::new(-0.99, -0.99, -5.0), Color::ZERO).color;
        assert_eq!(corner, palette(0.0));
        assert_ne!(corner, Color::ZERO);
        for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let c = palette(t);
            assert!(c.min_element() >= 0.0 && c.max_element() <= 1.0);
        }
    }

    #[test]
    fn geometry_is_the_plane() {
        let j = julia();
        let ray = Ray::new(Vec3::ZERO, -Vec3::Z);
        assert_eq!(j.intersect(&ray, 0.0..Real::INFINITY), Some(5.0));
        assert_eq!(j.normal(Vec3::ZERO), Vec3::Z);
    }

    /// Points spread over the set, where the counts vary.
    fn spread(n: usize) -> Vec<Vec3> {
        (0..n)
            .map(|k| {
                let a = k as Real * 0.618_033_988_75;
                Vec3::new((a * 7.0).sin() * 0.9, (a * 3.0).cos() * 0.9, -5.0)
            })
            .collect()
    }

    /// A footprint of two unequal, oblique sides in the quad's plane, about `size` long.
    fn footprint(size: Real, k: usize) -> Footprint {
        let angle = k as Real * 0.7;
        let (c, s) = (angle.cos(), angle.sin());
        Footprint {
            dpdx: size * Vec3::new(c, s, 0.0),
            dpdy: 0.6 * size * Vec3::new(-s + 0.3 * c, c + 0.3 * s, 0.0),
        }
    }

    // u64 from f64 is no cast, but from f32 (the `f32` feature) it is.
    #[allow(clippy::unnecessary_cast)]
    fn bits(s: Surface) -> ([u64; 3], u32) {
        (s.color.to_array().map(|c| c.to_bits() as u64), s.cell)
    }

    #[test]
    fn a_footprint_within_the_cell_radius_is_the_point_sample() {
        let j = julia();
        let mut inside = 0;
        for (k, p) in spread(300).into_iter().enumerate() {
            let point = j.surface(p, Color::ONE);
            let r = j.cell_radius(p);
            assert_eq!(
                bits(j.surface_over(p, &Footprint::POINT, Color::ONE)),
                bits(point)
            );
            for f in [
                Footprint::POINT,
                Footprint {
                    dpdx: Vec3::NAN,
                    dpdy: Vec3::X,
                },
                Footprint {
                    dpdx: Vec3::INFINITY,
                    dpdy: Vec3::Y,
                },
            ] {
                assert_eq!(bits(j.surface_over(p, &f, Color::ONE)), bits(point));
            }
            if r.is_finite() && r > 0.0 {
                inside += 1;
                // Scaled so that its radius (half the longer diagonal) is 0.9 r.
                let f = footprint(1.0, k);
                let f = f.scaled(0.9 * r / f.radius());
                assert_eq!(bits(j.surface_over(p, &f, Color::ONE)), bits(point));
            }
        }
        assert!(inside > 250, "{inside}");
    }

    #[test]
    fn samples_per_axis_grow_with_the_footprint_up_to_the_cap() {
        assert_eq!(samples_per_axis(1.0, 4), 2);
        assert_eq!(samples_per_axis(1.9, 4), 2);
        assert_eq!(samples_per_axis(2.0, 4), 3);
        assert_eq!(samples_per_axis(4.0, 4), 4);
        assert_eq!(samples_per_axis(1e9, 4), 4);
        assert_eq!(samples_per_axis(Real::INFINITY, 6), 6);
        assert_eq!(samples_per_axis(1e9, 1), 1);
        assert_eq!(samples_per_axis(1e9, 0), 1);
        // Just over the cell radius: 4 orbits; far over: the cap's square.
        let j = julia();
        let p = spread(1)[0];
        let r = j.cell_radius(p);
        let f = footprint(1.0, 0);
        let wide = j.surface_over(p, &f.scaled(1e3 * r / f.radius()), Color::ONE);
        assert_eq!(wide.cell, j.surface(p, Color::ONE).cell);
        assert_eq!(
            bits(wide),
            bits(Surface {
                color: j.mean_over(p, &f.scaled(1e3 * r / f.radius()), MAX_FILTER_SAMPLES),
                cell: wide.cell
            })
        );
    }

    #[test]
    fn batches_over_footprints_answer_as_one_at_a_time() {
        let j = julia();
        let points = spread(23);
        // Footprints inside the cell radius, zero, just over it and far over it, mixed.
        let footprints: Vec<Footprint> = points
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                let r = j.cell_radius(p);
                let f = footprint(1.0, k);
                match k % 4 {
                    0 => f.scaled(0.5 * r / f.radius()),
                    1 => Footprint::POINT,
                    2 => f.scaled(1.5 * r / f.radius()),
                    _ => f.scaled(0.3),
                }
            })
            .collect();
        let mut filtered = 0;
        for len in 0..=points.len() {
            let mut out = vec![Surface::default(); len];
            j.surfaces_over(&points[..len], &footprints[..len], Color::ONE, &mut out);
            for ((p, f), o) in points.iter().zip(&footprints).zip(&out) {
                let one = j.surface_over(*p, f, Color::ONE);
                assert_eq!(bits(*o), bits(one), "batch of {len}");
                filtered += usize::from(one != j.surface(*p, Color::ONE));
            }
        }
        // Not vacuous: a fair share of the answers are averages.
        assert!(
            filtered >= 30,
            "only {filtered} answers differ from the point sample"
        );
    }

    /// SplitMix64: a tiny seeded generator for the brute force's jitter.
    fn splitmix(state: &mut u64) -> Real {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as Real / (1u64 << 53) as Real
    }

    #[test]
    fn the_filtered_colour_converges_to_the_box_average_as_k_grows() {
        let j = julia();
        let points = spread(60);
        let mut rng = 7;
        let ks = [1, 2, 4, 8, 16];
        let mut errors = [0.0 as Real; 5];
        for (n, &p) in points.iter().enumerate() {
            let f = footprint(0.04, n);
            // The brute force: 64×64 jittered point samples over the same parallelogram.
            let mut sum = Color::ZERO;
            for a in 0..64 {
                for b in 0..64 {
                    let a = (a as Real + splitmix(&mut rng)) / 64.0 - 0.5;
                    let b = (b as Real + splitmix(&mut rng)) / 64.0 - 0.5;
                    sum += j.surface(p + a * f.dpdx + b * f.dpdy, Color::ONE).color;
                }
            }
            let want = sum / 4096.0;
            for (e, &k) in errors.iter_mut().zip(&ks) {
                *e += (j.mean_over(p, &f, k) - want).abs().max_element() / points.len() as Real;
            }
        }
        eprintln!("mean error against 64×64 for K = {ks:?}: {errors:?}");
        assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
        assert!(errors[4] < 0.25 * errors[1], "{errors:?}");
        assert!(errors[4] < 0.01, "{errors:?}");
    }

    /// What a filtered look-up costs against a point one, on footprints just over and far over
    /// the cell radius: `cargo test --lib shape::julia::tests::filtered_lookup_cost --
    /// --ignored --nocapture` (timings, so not part of the suite).
    #[test]
    #[ignore]
    fn filtered_lookup_cost() {
        use std::hint::black_box;
        use std::time::Instant;
        let j = julia();
        let points = spread(4096);
        let time = |name: &str, f: &dyn Fn(Vec3, usize) -> Surface| {
            let start = Instant::now();
            let mut sum = Color::ZERO;
            for _ in 0..5 {
                for (k, &p) in points.iter().enumerate() {
                    sum += black_box(f(black_box(p), k)).color;
                }
            }
            let ns = start.elapsed().as_nanos() as f64 / (5 * points.len()) as f64;
            eprintln!("{name}: {ns:.0} ns per look-up ({sum})");
        };
        time("point (surface)", &|p, _| j.surface(p, Color::ONE));
        time("surface_with_radius", &|p, _| {
            j.surface_with_radius(p).surface
        });
        for scale in [0.001, 0.01, 0.05] {
            let fs: Vec<Footprint> = (0..points.len()).map(|k| footprint(scale, k)).collect();
            let filtered = points
                .iter()
                .zip(&fs)
                .filter(|(p, f)| f.radius() >= j.cell_radius(**p))
                .count();
            for cap in [2, 4, 6] {
                time(
                    &format!("footprint {scale}, cap {cap} ({filtered} of 4096 filtered)"),
                    &|p, k| j.surface_over_capped(p, &fs[k], cap),
                );
            }
            let start = Instant::now();
            let mut out = vec![Surface::default(); points.len()];
            for _ in 0..5 {
                j.surfaces_over(&points, &fs, Color::ONE, &mut out);
                black_box(&out);
            }
            let ns = start.elapsed().as_nanos() as f64 / (5 * points.len()) as f64;
            eprintln!("footprint {scale}, surfaces_over (cap {MAX_FILTER_SAMPLES}): {ns:.0} ns");
        }
    }
}
