//! Where an object can appear as seen from one point: the conservative outline of its hull on a
//! view window (the camera's image, or one face of a light's cube of directions). The candidate
//! grids ([`super::grid`]) are built from these outlines.
//!
//! A view looks from `origin` along its third axis `c`; a point with view coordinates
//! (a, b, c) appears at (a/c, b/c), and the window is |a/c| ≤ A, |b/c| ≤ B. Perspective maps a
//! convex polytope in front of the origin to the convex hull of its projected vertices, so an
//! object's outline is the 2D hull of its projected hull points, once the hull is clipped to
//! the part in front of the view.

use crate::camera::Projection;
use crate::math::{Real, Vec3};
use crate::shape::Shape;

/// Points whose convex hull every line from `viewpoint` through `shape` crosses: the shape's
/// own set ([`crate::shape::Hints::hull`]), or the corners of its padded bounds.
pub fn hull(shape: &dyn Shape, viewpoint: Vec3) -> Vec<Vec3> {
    shape
        .hull(viewpoint)
        .unwrap_or_else(|| shape.bounds().padded().corners().to_vec())
}

/// How many times its gap from the view's origin a hull may reach before its outline is too
/// rounded to use ([`View::footprint`]).
const FAR_REACH: Real = 1e8;

/// A perspective view from a point.
#[derive(Clone, Debug)]
pub struct View {
    /// The centre of projection.
    pub origin: Vec3,
    /// The a, b and c (depth) axes, not necessarily of unit length: a point at offset d from
    /// the origin has view coordinates (d·a, d·b, d·c).
    pub axes: [Vec3; 3],
    /// Half sizes (A, B) of the window in projected units.
    pub window: (Real, Real),
}

/// Where an object may appear in a view.
#[derive(Clone, Debug)]
pub enum Footprint {
    /// Anywhere: the view's origin is inside or at the object's bounds.
    Everywhere,
    /// Only inside this polygon (in projected units); an empty polygon means nowhere.
    Polygon(ConvexPolygon),
}

impl View {
    /// The view of `projection` whose projected coordinates are image positions relative to the
    /// centre of a `width`×`height` image: a point appears at (x − width/2, y − height/2).
    pub fn of_image(projection: &Projection, width: u32, height: u32) -> Self {
        // ray(x, y) = eye + s·(top_left + x·step_x + y·step_y) with s its depth along
        // `forward`, and the steps orthogonal to it, so x = (d·step_x / |step_x|²) / s + width/2.
        let (step_x, step_y) = projection.pixel_steps();
        Self {
            origin: projection.eye(),
            axes: [
                step_x / step_x.length_squared(),
                step_y / step_y.length_squared(),
                projection.forward(),
            ],
            window: (0.5 * width as Real, 0.5 * height as Real),
        }
    }

    /// The footprint of an object whose every visible point lies on a line from the origin
    /// through the convex hull of `hull` (see [`crate::shape::Hints::hull`]).
    ///
    /// Clipping: every point of the window's pyramid has depth c equal to its L∞ distance in
    /// window-scaled coordinates, max(|a|/A, |b|/B, c). If the hull's box is at scaled L∞
    /// distance δ > 0 from the origin, no visible point of it has c < δ, so the hull can be cut
    /// at c = δ without losing anything and every remaining point projects to a finite place.
    pub fn footprint(&self, hull: &[Vec3]) -> Footprint {
        let (wa, wb) = self.window;
        let local: Vec<Vec3> = hull
            .iter()
            .map(|&p| {
                let d = p - self.origin;
                Vec3::new(
                    d.dot(self.axes[0]),
                    d.dot(self.axes[1]),
                    d.dot(self.axes[2]),
                )
            })
            .collect();
        let scale = Vec3::new(1.0 / wa, 1.0 / wb, 1.0);
        let (lo, hi) = local.iter().fold(
            (Vec3::splat(Real::INFINITY), Vec3::splat(Real::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p * scale), hi.max(p * scale)),
        );
        let gap = lo.max(-hi).max(Vec3::ZERO).max_element();
        // NaN comes from non-finite input: nothing can be said then either.
        if gap.is_nan() || gap <= 0.0 || local.is_empty() {
            return Footprint::Everywhere;
        }
        if hi.z < gap {
            return Footprint::Polygon(ConvexPolygon::default());
        }
        // The cut's crossings and the projections below lose about reach·ε of each coordinate,
        // reach·ε/δ after the division by depth: for a hull that reaches far beyond its gap (a
        // floor 10²⁰ wide seen from 10 above it) the outline would be noise, and an object
        // would go missing from the cells it covers. Past a reach of 10⁸ δ (a loss of 10⁻⁸ of
        // the window), it is taken to be everywhere.
        let reach = lo.abs().max(hi.abs()).max_element();
        if reach > FAR_REACH * gap {
            return Footprint::Everywhere;
        }
        // Cut a hair in front of δ: keeping a sliver more is harmless, losing one is not.
        let cut = gap * (1.0 - 1e-6);
        let mut kept: Vec<Vec3> = local.iter().copied().filter(|p| p.z >= cut).collect();
        // The cut face: where the segments between kept and dropped points cross c = cut
        // (the hull of all such crossings holds the face, since the hull's edges are among
        // those segments).
        for p in local.iter().filter(|p| p.z >= cut) {
            for q in local.iter().filter(|q| q.z < cut) {
                let s = (cut - q.z) / (p.z - q.z);
                kept.push(*q + s * (*p - *q));
            }
        }
        let projected: Vec<[Real; 2]> = kept.iter().map(|p| [p.x / p.z, p.y / p.z]).collect();
        Footprint::Polygon(ConvexPolygon::hull(&projected))
    }
}

/// A convex polygon, vertices counter-clockwise (x right, y up); it may degenerate to a
/// segment, a point, or nothing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ConvexPolygon {
    points: Vec<[Real; 2]>,
    /// Per edge, its outward normal n and offset c: a point p is beyond the edge where
    /// n·p > c. Kept so that a rectangle test costs one evaluation per edge, not four.
    edges: Vec<[Real; 3]>,
    /// The bounding box, (min, max); meaningless when empty.
    lo: [Real; 2],
    hi: [Real; 2],
}

fn cross(o: [Real; 2], a: [Real; 2], b: [Real; 2]) -> Real {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

impl ConvexPolygon {
    /// The bytes its vertices and edges take on the heap.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of::<[Real; 2]>() * self.points.capacity()
            + std::mem::size_of::<[Real; 3]>() * self.edges.capacity()
    }

    /// The convex hull of `points` (Andrew's monotone chain, 1979).
    pub fn hull(points: &[[Real; 2]]) -> Self {
        let mut p: Vec<[Real; 2]> = points
            .iter()
            .copied()
            .filter(|q| q[0].is_finite() && q[1].is_finite())
            .collect();
        p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        p.dedup();
        if p.len() <= 2 {
            return Self::from_points(p);
        }
        let mut hull: Vec<[Real; 2]> = Vec::with_capacity(2 * p.len());
        for pass in 0..2 {
            let start = hull.len();
            let order: Box<dyn Iterator<Item = &[Real; 2]>> = if pass == 0 {
                Box::new(p.iter())
            } else {
                Box::new(p.iter().rev())
            };
            for &q in order {
                while hull.len() >= start + 2
                    && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
                {
                    hull.pop();
                }
                hull.push(q);
            }
            hull.pop(); // the last point starts the other chain
        }
        Self::from_points(hull)
    }

    /// The polygon with counter-clockwise vertices `points`, with its edges and box.
    fn from_points(points: Vec<[Real; 2]>) -> Self {
        let n = points.len();
        // A segment gets both directions of its one edge; a point none.
        let edges = if n >= 2 {
            (0..n)
                .map(|i| {
                    let (a, b) = (points[i], points[(i + 1) % n]);
                    let normal = [b[1] - a[1], a[0] - b[0]];
                    [normal[0], normal[1], normal[0] * a[0] + normal[1] * a[1]]
                })
                .collect()
        } else {
            Vec::new()
        };
        let (mut lo, mut hi) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
        for q in &points {
            lo = [lo[0].min(q[0]), lo[1].min(q[1])];
            hi = [hi[0].max(q[0]), hi[1].max(q[1])];
        }
        Self {
            points,
            edges,
            lo,
            hi,
        }
    }

    /// Where the rectangle lies against the polygon: (`overlaps`, `inside`). For each edge the
    /// rectangle's nearest and farthest points are its centre's signed offset ∓ its extent
    /// along the edge's normal.
    #[inline]
    fn against(
        &self,
        (x0, x1): (Real, Real),
        (y0, y1): (Real, Real),
        margin: Real,
    ) -> (bool, bool) {
        let (x0, x1, y0, y1) = (x0 - margin, x1 + margin, y0 - margin, y1 + margin);
        if self.points.is_empty()
            || self.hi[0] < x0
            || self.lo[0] > x1
            || self.hi[1] < y0
            || self.lo[1] > y1
        {
            return (false, false);
        }
        let (cx, cy, hw, hh) = (
            0.5 * (x0 + x1),
            0.5 * (y0 + y1),
            0.5 * (x1 - x0),
            0.5 * (y1 - y0),
        );
        let mut inside = self.points.len() >= 3;
        for &[nx, ny, c] in &self.edges {
            let centre = nx * cx + ny * cy - c;
            let extent = nx.abs() * hw + ny.abs() * hh;
            if centre - extent > 0.0 {
                return (false, false); // wholly beyond this edge
            }
            inside &= centre + extent < 0.0;
        }
        (true, inside)
    }

    /// The x extent of the part of the polygon within the band `y0 ≤ y ≤ y1`, or `None` if
    /// none of it is. The polygon is convex, so that part is too, and a rectangle spanning the
    /// band meets the polygon exactly where its x range meets this one: one pass over the
    /// edges lists a whole row of grid cells.
    pub fn x_range_in_band(&self, y0: Real, y1: Real) -> Option<(Real, Real)> {
        if self.points.is_empty() || self.hi[1] < y0 || self.lo[1] > y1 {
            return None;
        }
        let (mut lo, mut hi) = (Real::INFINITY, Real::NEG_INFINITY);
        let mut take = |x: Real| {
            lo = lo.min(x);
            hi = hi.max(x);
        };
        let n = self.points.len();
        for (i, &[ax, ay]) in self.points.iter().enumerate() {
            if (y0..=y1).contains(&ay) {
                take(ax);
            }
            let [bx, by] = self.points[(i + 1) % n];
            // Where the edge crosses the band's lines (horizontal edges have their ends above).
            for y in [y0, y1] {
                if (ay < y) != (by < y) {
                    take(ax + (bx - ax) * ((y - ay) / (by - ay)));
                }
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// The vertices, counter-clockwise.
    pub fn points(&self) -> &[[Real; 2]] {
        &self.points
    }

    /// The polygon's bounding box (min, max), or `None` if it is empty.
    pub fn bounds(&self) -> Option<([Real; 2], [Real; 2])> {
        (!self.points.is_empty()).then_some((self.lo, self.hi))
    }

    /// Whether the rectangle [x0, x1] × [y0, y1], grown by `margin`, lies wholly inside.
    pub fn contains(&self, x: (Real, Real), y: (Real, Real), margin: Real) -> bool {
        self.against(x, y, margin).1
    }

    /// Whether the polygon's boundary passes within `margin` of the rectangle: it overlaps the
    /// rectangle without holding all of it.
    #[inline]
    pub fn boundary_meets(&self, x: (Real, Real), y: (Real, Real), margin: Real) -> bool {
        let (overlaps, inside) = self.against(x, y, margin);
        overlaps && !inside
    }

    /// Whether the polygon comes within `margin` of the rectangle [x0, x1] × [y0, y1]
    /// (separating-axis test: the rectangle's axes, then the polygon's edge normals).
    #[inline]
    pub fn overlaps(&self, x: (Real, Real), y: (Real, Real), margin: Real) -> bool {
        self.against(x, y, margin).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_x_range_in_a_band_is_the_polygons_extent_there() {
        // A diamond with corners (±2, 0) and (0, ±2).
        let d = ConvexPolygon::hull(&[[2.0, 0.0], [0.0, 2.0], [-2.0, 0.0], [0.0, -2.0]]);
        assert_eq!(d.x_range_in_band(-0.5, 0.5), Some((-2.0, 2.0)));
        assert_eq!(d.x_range_in_band(1.0, 3.0), Some((-1.0, 1.0)));
        assert_eq!(d.x_range_in_band(1.5, 1.5), Some((-0.5, 0.5)));
        assert_eq!(d.x_range_in_band(2.0, 5.0), Some((0.0, 0.0)));
        assert_eq!(d.x_range_in_band(2.5, 5.0), None);
        // A horizontal segment, a point, nothing.
        let s = ConvexPolygon::hull(&[[1.0, 1.0], [3.0, 1.0]]);
        assert_eq!(s.x_range_in_band(0.0, 1.0), Some((1.0, 3.0)));
        assert_eq!(s.x_range_in_band(1.5, 2.0), None);
        let p = ConvexPolygon::hull(&[[1.0, 1.0]]);
        assert_eq!(p.x_range_in_band(0.0, 2.0), Some((1.0, 1.0)));
        assert_eq!(ConvexPolygon::default().x_range_in_band(-1.0, 1.0), None);
    }

    #[test]
    fn the_view_projects_points_to_their_pixels() {
        let p = crate::camera::Camera::default().projection(1000, 500);
        let view = View::of_image(&p, 1000, 500);
        let point = p.ray(123.25, 321.5).at(77.0);
        let d = point - view.origin;
        let (a, b, c) = (
            d.dot(view.axes[0]),
            d.dot(view.axes[1]),
            d.dot(view.axes[2]),
        );
        assert!((a / c + 500.0 - 123.25).abs() < 1e-9);
        assert!((b / c + 250.0 - 321.5).abs() < 1e-9);
    }

    fn square() -> ConvexPolygon {
        ConvexPolygon::hull(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]])
    }

    #[test]
    fn hull_drops_inner_points_and_runs_counter_clockwise() {
        let s = square();
        assert_eq!(s.points().len(), 4);
        let p = s.points();
        let area: Real = (0..4)
            .map(|i| cross([0.0, 0.0], p[i], p[(i + 1) % 4]))
            .sum();
        assert!((area - 2.0).abs() < 1e-12, "twice the area: {area}");
    }

    #[test]
    fn rectangle_overlap_is_exact_for_a_triangle() {
        let t = ConvexPolygon::hull(&[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]);
        assert!(t.overlaps((1.0, 1.5), (1.0, 1.5), 0.0));
        // Inside the bounding box but beyond the hypotenuse x + y = 4.
        assert!(!t.overlaps((2.5, 3.0), (2.5, 3.0), 0.0));
        assert!(t.overlaps((2.5, 3.0), (2.5, 3.0), 0.8)); // within the margin
        assert!(!t.overlaps((5.0, 6.0), (0.0, 1.0), 0.0));
    }

    #[test]
    fn containment_and_boundary() {
        let s = square();
        assert!(s.contains((0.2, 0.8), (0.2, 0.8), 0.1));
        assert!(!s.contains((0.2, 0.8), (0.2, 0.8), 0.3));
        assert!(!s.boundary_meets((0.2, 0.8), (0.2, 0.8), 0.1));
        assert!(s.boundary_meets((0.9, 1.2), (0.2, 0.8), 0.0));
        assert!(!s.boundary_meets((1.5, 2.0), (0.2, 0.8), 0.0)); // outside altogether
        let seg = ConvexPolygon::hull(&[[0.0, 0.0], [2.0, 2.0]]);
        assert!(!seg.contains((0.9, 1.1), (0.9, 1.1), 0.0));
    }

    #[test]
    fn segments_and_points_overlap_what_they_touch() {
        let seg = ConvexPolygon::hull(&[[0.0, 0.0], [2.0, 2.0]]);
        assert!(seg.overlaps((0.9, 1.1), (0.9, 1.1), 0.0));
        assert!(!seg.overlaps((1.5, 2.0), (0.0, 0.4), 0.0));
        let point = ConvexPolygon::hull(&[[1.0, 1.0], [1.0, 1.0]]);
        assert!(point.overlaps((0.0, 1.0), (1.0, 2.0), 0.0));
        assert!(!ConvexPolygon::default().overlaps((0.0, 1.0), (0.0, 1.0), 1.0));
    }

    fn forward_view() -> View {
        View {
            origin: Vec3::ZERO,
            axes: [Vec3::X, Vec3::Y, -Vec3::Z],
            window: (1.0, 1.0),
        }
    }

    #[test]
    fn a_hull_reaching_far_beyond_its_gap_is_everywhere() {
        let floor = |half: Real| {
            [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)]
                .map(|(x, z)| Vec3::new(x * half, -10.0, z * half))
        };
        // 10⁶ wide seen from 10 above: an outline, reaching below the view's centre.
        match forward_view().footprint(&floor(1e6)) {
            Footprint::Polygon(p) => assert!(p.contains((-0.1, 0.1), (-0.6, -0.5), 0.0)),
            e => panic!("{e:?}"),
        }
        // 10²⁰: its cut would be rounded to noise.
        assert!(matches!(
            forward_view().footprint(&floor(1e20)),
            Footprint::Everywhere
        ));
    }

    #[test]
    fn a_box_in_front_projects_to_its_perspective_outline() {
        let corners: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    if i & 1 == 0 { 1.0 } else { 2.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -2.0 } else { -4.0 },
                )
            })
            .collect();
        let Footprint::Polygon(p) = forward_view().footprint(&corners) else {
            panic!("expected a polygon");
        };
        let xs: Vec<Real> = p.points().iter().map(|q| q[0]).collect();
        let lo = xs.iter().copied().fold(Real::INFINITY, Real::min);
        let hi = xs.iter().copied().fold(Real::NEG_INFINITY, Real::max);
        assert!(
            (lo - 0.25).abs() < 1e-12 && (hi - 1.0).abs() < 1e-12,
            "{lo} {hi}"
        );
    }

    #[test]
    fn a_box_around_the_origin_is_everywhere_and_one_behind_is_nowhere() {
        let around = [Vec3::splat(-1.0), Vec3::splat(1.0)];
        assert!(matches!(
            forward_view().footprint(&around),
            Footprint::Everywhere
        ));
        let behind = [Vec3::new(-1.0, -1.0, 2.0), Vec3::new(1.0, 1.0, 3.0)];
        match forward_view().footprint(&behind) {
            Footprint::Polygon(p) => assert!(p.points().is_empty()),
            f => panic!("{f:?}"),
        }
    }

    #[test]
    fn a_box_beside_the_origin_is_cut_not_lost() {
        // Spans from beside the eye (z = +1) to far in front (z = −9), off to the right: the
        // visible part must still reach the window's right edge and beyond.
        let slab = [Vec3::new(3.0, -0.5, 1.0), Vec3::new(4.0, 0.5, -9.0)];
        let hull: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new(slab[i & 1].x, slab[(i >> 1) & 1].y, slab[(i >> 2) & 1].z))
            .collect();
        let Footprint::Polygon(p) = forward_view().footprint(&hull) else {
            panic!("expected a polygon");
        };
        // The far end appears at x = 3/9; the part 3 units off at depth 3 at x = 1.
        assert!(p.overlaps((0.34, 0.4), (-0.01, 0.01), 0.0));
        assert!(p.overlaps((0.99, 1.0), (-0.01, 0.01), 0.0));
        assert!(!p.overlaps((-1.0, 0.3), (-1.0, 1.0), 0.0));
    }
}
