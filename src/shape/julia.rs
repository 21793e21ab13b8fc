//! The Julia-set plane (report section 3.7): a quad whose colour is the escape time of the Julia
//! set z ← z² + c at the hit point.

use super::{Plane, Shape};
use crate::accel::Aabb;
use crate::math::{Color, Ray, Real, Vec3};
use std::ops::Range;

/// A [`Plane`] coloured by a Julia set: the hit's s,t map linearly onto [−r, r] × [−r, r] of the
/// complex plane, z ← z² + c iterates until |z| > r or `max_iterations`, and the count picks a
/// colour from a smooth palette.
#[derive(Clone, Debug, PartialEq)]
pub struct JuliaPlane {
    /// The quad the set is drawn on; its own pattern, if any, is ignored.
    pub plane: Plane,
    /// The constant c = (re, im); the report uses 0.32 + 0.5i.
    pub c: (Real, Real),
    /// Half-width of the mapped square and escape radius; the report uses 1.3.
    pub r: Real,
    /// Iteration cap.
    pub max_iterations: u32,
    /// The colour for each escape count 0..=max_iterations, computed once: the palette's three
    /// cosines per hit were a tenth of the default scene's render time.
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
        let (mut x, mut y) = (re, im);
        let r2 = self.r * self.r;
        for i in 0..self.max_iterations {
            if x * x + y * y > r2 {
                return i;
            }
            (x, y) = (x * x - y * y + self.c.0, 2.0 * x * y + self.c.1);
        }
        self.max_iterations
    }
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
    fn intersect(&self, ray: &Ray, t_range: Range<Real>) -> Option<Real> {
        self.plane.intersect(ray, t_range)
    }

    fn encloses_volume(&self) -> bool {
        false
    }

    fn normal(&self, p: Vec3) -> Vec3 {
        self.plane.normal(p)
    }

    fn bounds(&self) -> Aabb {
        self.plane.bounds()
    }

    fn hull(&self, viewpoint: Vec3) -> Vec<Vec3> {
        self.plane.hull(viewpoint)
    }

    fn may_reenter(&self, outward_dot_dir: Real) -> bool {
        self.plane.may_reenter(outward_dot_dir)
    }

    fn surface(&self, p: Vec3, _base: Color) -> (Color, u32) {
        let (s, t) = self.plane.st(p);
        let (re, im) = ((2.0 * s - 1.0) * self.r, (2.0 * t - 1.0) * self.r);
        let n = self.escape_time(re, im);
        (self.colors[n as usize], n)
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
        let corner = j.color(Vec3::new(-0.99, -0.99, -5.0), Color::ZERO);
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
}
