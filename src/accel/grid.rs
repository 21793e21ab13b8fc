//! A grid of cells over a view window, each listing the objects whose footprint touches it: the
//! candidates a ray through that cell must be tested against. Lists keep object order, so a
//! nearest-hit search over one returns exactly what a search over all objects would.

use super::footprint::{ConvexPolygon, Footprint};
use crate::math::Real;
use std::ops::RangeInclusive;
use std::sync::Arc;

/// Where a grid's cells lie on its window.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// The lower corner of the first cell.
    pub origin: [Real; 2],
    /// The size of a cell.
    pub cell: [Real; 2],
    /// Columns and rows.
    pub dims: (u32, u32),
}

/// An object as a grid lists it.
#[derive(Clone, Debug)]
pub struct Outline {
    /// Where the object may appear on the grid's window.
    pub footprint: Footprint,
    /// How far beyond its footprint the object is listed: above the rounding of its projected
    /// points, and wide enough for rays that pass a hair off the view's origin.
    pub margin: Real,
    /// Whether the footprint's boundary is the object's silhouette
    /// ([`crate::shape::Hints::hull_is_silhouette`]); if not, an edge of the object may be
    /// anywhere inside it.
    pub silhouette: bool,
}

impl Layout {
    /// Adds (cell, `object`) to `listed` for every cell that `outline`'s footprint comes within
    /// its margin of.
    fn list_reach(&self, outline: &Outline, object: u32, listed: &mut Vec<(u32, u32)>) {
        let (cols, margin) = (self.dims.0, outline.margin);
        let polygon = match &outline.footprint {
            Footprint::Everywhere => {
                listed.extend((0..self.cells() as u32).map(|k| (k, object)));
                return;
            }
            Footprint::Polygon(polygon) => polygon,
        };
        for (j, y) in self.rows_of(polygon, margin) {
            // The row's cells that the polygon's part in the band reaches, with the margin on
            // every side (twice on x: touching counts).
            let Some((a, b)) = polygon.x_range_in_band(y.0 - margin, y.1 + margin) else {
                continue;
            };
            if let Some(xs) = self.span(a - 2.0 * margin, b + 2.0 * margin, 0) {
                listed.extend(xs.map(|i| (j * cols + i, object)));
            }
        }
    }

    /// The number of cells.
    fn cells(&self) -> usize {
        (self.dims.0 * self.dims.1) as usize
    }

    /// The cells from coordinate `first` to `last` along `axis` (0: columns, 1: rows), clamped
    /// to the grid; `None` if the range misses it.
    fn span(&self, first: Real, last: Real, axis: usize) -> Option<RangeInclusive<u32>> {
        let n = if axis == 0 { self.dims.0 } else { self.dims.1 };
        let (origin, cell) = (self.origin[axis], self.cell[axis]);
        let first = ((first - origin) / cell).floor();
        let last = ((last - origin) / cell).floor();
        let clamp = |v: Real| v.clamp(0.0, n as Real - 1.0) as u32;
        (first < n as Real && last >= 0.0).then(|| clamp(first)..=clamp(last))
    }

    /// The lower edge of column (`axis` 0) or row (1) `k`.
    fn edge(&self, k: u32, axis: usize) -> Real {
        self.origin[axis] + k as Real * self.cell[axis]
    }

    /// The rows that `polygon`, grown by `margin`, may reach: each with its index and band.
    fn rows_of(
        &self,
        polygon: &ConvexPolygon,
        margin: Real,
    ) -> impl Iterator<Item = (u32, (Real, Real))> + '_ {
        let rows = polygon
            .bounds()
            .and_then(|(lo, hi)| self.span(lo[1] - margin, hi[1] + margin, 1));
        rows.into_iter().flatten().map(|j| {
            let y0 = self.edge(j, 1);
            (j, (y0, y0 + self.cell[1]))
        })
    }
}

/// Cells over a layout's rectangle, each listing its candidates in object order. The lists are
/// shared, so a clone is cheap: a scene's whole-scene grid is made once and handed to every
/// frame ([`super::screen::whole_scene`]).
#[derive(Clone, Debug)]
pub struct CandidateGrid {
    origin: [Real; 2],
    /// 1 / cell size, so that a lookup multiplies instead of dividing.
    per_unit: [Real; 2],
    /// The last column and row.
    last: [i32; 2],
    cols: u32,
    rows: u32,
    /// Cell k lists `objects[offsets[k]..offsets[k + 1]]`.
    offsets: Arc<[u32]>,
    objects: Arc<[u32]>,
}

impl CandidateGrid {
    /// Lists, for every cell, the objects whose footprint comes within its margin of the cell.
    /// `outlines` holds one outline per object, in object order.
    pub fn new(layout: Layout, outlines: &[Outline]) -> Self {
        // (cell, object) for every listing, in object order.
        let mut listed: Vec<(u32, u32)> = Vec::new();
        for (object, outline) in (0..).zip(outlines) {
            layout.list_reach(outline, object, &mut listed);
        }
        Self::sorted(layout, &listed)
    }

    /// Lists, for every cell, the objects whose outline's boundary comes within its margin of
    /// the cell: where an object's silhouette may pass. Objects seen everywhere have none,
    /// unless their outline is not their silhouette: those are listed wherever they reach.
    pub fn boundaries(layout: Layout, outlines: &[Outline]) -> Self {
        let cols = layout.dims.0;
        let mut listed: Vec<(u32, u32)> = Vec::new();
        for (object, outline) in (0..).zip(outlines) {
            if !outline.silhouette {
                layout.list_reach(outline, object, &mut listed);
                continue;
            }
            let (Footprint::Polygon(polygon), margin) = (&outline.footprint, &outline.margin)
            else {
                continue;
            };
            let Some((lo, hi)) = polygon.bounds() else {
                continue;
            };
            let Some(xs) = layout.span(lo[0] - margin, hi[0] + margin, 0) else {
                continue;
            };
            for (j, y) in layout.rows_of(polygon, *margin) {
                for i in xs.clone() {
                    let x0 = layout.edge(i, 0);
                    if polygon.boundary_meets((x0, x0 + layout.cell[0]), y, *margin) {
                        listed.push((j * cols + i, object));
                    }
                }
            }
        }
        Self::sorted(layout, &listed)
    }

    /// One cell over any window, listing every one of `objects` objects: lookups anywhere
    /// clamp to it.
    pub fn everywhere(objects: usize) -> Self {
        let layout = Layout {
            origin: [0.0, 0.0],
            cell: [1.0, 1.0],
            dims: (1, 1),
        };
        let listed: Vec<(u32, u32)> = (0..objects as u32).map(|i| (0, i)).collect();
        Self::sorted(layout, &listed)
    }

    /// The grid of `listed` (cell, object) pairs, in object order, sorted into their cells by a
    /// counting sort, which is stable: each cell keeps object order.
    fn sorted(layout: Layout, listed: &[(u32, u32)]) -> Self {
        let (cols, rows) = layout.dims;
        let cells = layout.cells();
        let mut offsets = vec![0u32; cells + 1];
        for &(k, _) in listed {
            offsets[k as usize + 1] += 1;
        }
        for k in 0..cells {
            offsets[k + 1] += offsets[k];
        }
        let mut next = offsets.clone();
        let mut objects = vec![0u32; listed.len()];
        for &(k, object) in listed {
            objects[next[k as usize] as usize] = object;
            next[k as usize] += 1;
        }
        let cell = layout.cell;
        Self {
            origin: layout.origin,
            per_unit: [1.0 / cell[0], 1.0 / cell[1]],
            last: [cols as i32 - 1, rows as i32 - 1],
            cols,
            rows,
            offsets: offsets.into(),
            objects: objects.into(),
        }
    }

    /// The candidates for a ray through window point (`x`, `y`); points outside the grid count
    /// as in its nearest edge cell.
    #[inline]
    pub fn at(&self, x: Real, y: Real) -> &[u32] {
        let (i, j) = (self.cell(x, 0), self.cell(y, 1));
        let k = j * self.cols as usize + i;
        &self.objects[self.offsets[k] as usize..self.offsets[k + 1] as usize]
    }

    /// The column (`axis` 0) or row (1) of window coordinate `v`, clamped to the grid.
    #[inline]
    fn cell(&self, v: Real, axis: usize) -> usize {
        // `as i32` saturates and maps NaN to 0; `max` then `min` keep it in the grid (not
        // `clamp`, which checks its bounds' order and so carries a panic branch). Clamping the
        // real first and converting to usize would add a range check, NaN handling and an
        // unsigned 64-bit conversion to every lookup.
        (((v - self.origin[axis]) * self.per_unit[axis]) as i32)
            .max(0)
            .min(self.last[axis]) as usize
    }

    /// The lists of every cell that the rectangle from `lo` to `hi` touches, concatenated (an
    /// object may repeat).
    pub fn in_rect(&self, lo: [Real; 2], hi: [Real; 2]) -> impl Iterator<Item = u32> + '_ {
        let (i0, i1) = (self.cell(lo[0], 0), self.cell(hi[0], 0));
        let (j0, j1) = (self.cell(lo[1], 1), self.cell(hi[1], 1));
        (j0..=j1).flat_map(move |j| {
            let row = j * self.cols as usize;
            let (a, b) = (self.offsets[row + i0], self.offsets[row + i1 + 1]);
            // Cells of one row are consecutive, so their lists are one run.
            self.objects[a as usize..b as usize].iter().copied()
        })
    }

    /// The mean list length over all cells.
    pub fn mean_candidates(&self) -> Real {
        self.objects.len() as Real / (self.cols * self.rows) as Real
    }

    /// The bytes its lists take on the heap.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of::<u32>() * (self.offsets.len() + self.objects.len())
    }
}

impl Outline {
    /// The bytes it takes, its footprint's vertices included.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + match &self.footprint {
                Footprint::Polygon(p) => p.heap_bytes(),
                Footprint::Everywhere => 0,
            }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polygon(outline: ConvexPolygon, margin: Real) -> Outline {
        Outline {
            footprint: Footprint::Polygon(outline),
            margin,
            silhouette: true,
        }
    }

    #[test]
    fn cells_list_the_objects_that_touch_them_in_order() {
        let tri = ConvexPolygon::hull(&[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]);
        let layout = Layout {
            origin: [0.0, 0.0],
            cell: [1.0, 1.0],
            dims: (4, 4),
        };
        let outlines = [
            Outline {
                footprint: Footprint::Everywhere,
                margin: 0.0,
                silhouette: true,
            },
            polygon(tri, 1e-9),
            polygon(ConvexPolygon::default(), 0.0),
        ];
        let grid = CandidateGrid::new(layout, &outlines);
        assert_eq!(grid.at(0.5, 0.5), &[0, 1]);
        assert_eq!(grid.at(3.5, 3.5), &[0]); // beyond the hypotenuse
        assert_eq!(grid.at(2.5, 1.5), &[0, 1]); // the cell touches x + y = 4 at a corner
        assert_eq!(grid.at(-7.0, 0.2), &[0, 1]); // clamped into the edge cell
        assert_eq!(grid.at(Real::NAN, 9.0), &[0, 1]); // NaN counts as column 0
                                                      // Only the triangle has a boundary; the cells wholly inside it list nothing.
        let edges = CandidateGrid::boundaries(layout, &outlines);
        assert_eq!(edges.at(0.5, 0.5), &[1]);
        assert_eq!(edges.at(1.5, 1.5), &[1]);
        assert!(edges.at(3.5, 3.5).is_empty());
        let inner = CandidateGrid::boundaries(
            layout,
            &[polygon(
                ConvexPolygon::hull(&[[-1.0, -1.0], [5.0, -1.0], [-1.0, 5.0]]),
                0.0,
            )],
        );
        assert!(inner.at(0.5, 0.5).is_empty());
        // The cells that x + y = 4 passes through or touches: i + j from 2 to 4.
        assert_eq!(inner.in_rect([0.5, 0.5], [3.5, 3.5]).count(), 10);
    }

    #[test]
    fn one_cell_everywhere_lists_every_object() {
        let grid = CandidateGrid::everywhere(5);
        assert_eq!(grid.at(-1e9, 3.0), &[0, 1, 2, 3, 4]);
        assert_eq!(grid.at(7.0, Real::INFINITY), &[0, 1, 2, 3, 4]);
        assert!(CandidateGrid::everywhere(0).at(0.0, 0.0).is_empty());
    }

    #[test]
    fn every_cell_a_polygon_overlaps_lists_it() {
        // The cells are listed a row at a time from the polygon's extent in the row's band; the
        // cell-by-cell separating-axis test is the reference they must cover. The boundaries
        // are listed cell by cell: exactly where the boundary meets the cell.
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as Real / (1u64 << 53) as Real
        };
        let (origin, cell, dims) = ([-8.0, -6.0], [1.0, 1.5], (16, 9));
        let layout = Layout { origin, cell, dims };
        for _ in 0..200 {
            let points: Vec<[Real; 2]> = (0..2 + (next() * 6.0) as usize)
                .map(|_| [next() * 24.0 - 12.0, next() * 18.0 - 9.0])
                .collect();
            let outline = ConvexPolygon::hull(&points);
            let margin = if next() < 0.5 { 0.0 } else { 1e-3 };
            let outlines = [polygon(outline.clone(), margin)];
            let grid = CandidateGrid::new(layout, &outlines);
            let edges = CandidateGrid::boundaries(layout, &outlines);
            for j in 0..dims.1 {
                for i in 0..dims.0 {
                    let x0 = origin[0] + i as Real * cell[0];
                    let y0 = origin[1] + j as Real * cell[1];
                    let (x, y) = ((x0, x0 + cell[0]), (y0, y0 + cell[1]));
                    let centre = (x0 + 0.5 * cell[0], y0 + 0.5 * cell[1]);
                    let listed = grid.at(centre.0, centre.1) == [0];
                    if outline.overlaps(x, y, margin) {
                        assert!(listed, "{points:?}: cell ({i}, {j}) overlapped, not listed");
                    }
                    // Nothing far from the polygon is listed either.
                    let far = (x.0 - 1.0, x.1 + 1.0);
                    if listed {
                        assert!(outline.overlaps(far, (y.0 - 1.0, y.1 + 1.0), margin));
                    }
                    let edge = edges.at(centre.0, centre.1) == [0];
                    assert_eq!(
                        edge,
                        outline.boundary_meets(x, y, margin),
                        "cell ({i}, {j})"
                    );
                }
            }
        }
    }
}
