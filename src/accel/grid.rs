//! A grid of cells over a view window, each listing the objects whose footprint touches it: the
//! candidates a ray through that cell must be tested against. Lists keep object order, so a
//! nearest-hit search over one returns exactly what a search over all objects would.

use super::footprint::Footprint;
use crate::math::Real;

/// Cells over the rectangle from `origin`, `cols` × `rows` of size `cell`.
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
    offsets: Vec<u32>,
    objects: Vec<u32>,
}

impl CandidateGrid {
    /// Lists, for every cell, the objects whose footprint comes within its margin of the cell.
    /// `footprints` holds (object index, footprint, margin) in object order.
    pub fn new(
        origin: [Real; 2],
        cell: [Real; 2],
        dims: (u32, u32),
        footprints: &[(u32, Footprint, Real)],
    ) -> Self {
        Self::build(origin, cell, dims, footprints, false)
    }

    /// Lists, for every cell, the objects whose outline's boundary comes within its margin of
    /// the cell: where an object's silhouette may pass. Objects seen everywhere have none.
    pub fn boundaries(
        origin: [Real; 2],
        cell: [Real; 2],
        dims: (u32, u32),
        footprints: &[(u32, Footprint, Real)],
    ) -> Self {
        Self::build(origin, cell, dims, footprints, true)
    }

    fn build(
        origin: [Real; 2],
        cell: [Real; 2],
        (cols, rows): (u32, u32),
        footprints: &[(u32, Footprint, Real)],
        boundary: bool,
    ) -> Self {
        let cells = (cols * rows) as usize;
        // (cell, object) for every listing, in object order; sorted into cells below.
        let mut listed: Vec<(u32, u32)> = Vec::new();
        // The cells from `first` to `last` along an axis, clamped to the grid, if any.
        let span = |first: Real, last: Real, axis: usize, n: u32| {
            let first = ((first - origin[axis]) / cell[axis]).floor();
            let last = ((last - origin[axis]) / cell[axis]).floor();
            let clamp = |v: Real| v.clamp(0.0, n as Real - 1.0) as u32;
            (first < n as Real && last >= 0.0).then(|| clamp(first)..=clamp(last))
        };
        for (object, footprint, margin) in footprints {
            match footprint {
                Footprint::Everywhere if boundary => {}
                Footprint::Everywhere => listed.extend((0..cells as u32).map(|k| (k, *object))),
                Footprint::Polygon(polygon) => {
                    let Some((lo, hi)) = polygon.bounds() else {
                        continue;
                    };
                    let Some(ys) = span(lo[1] - margin, hi[1] + margin, 1, rows) else {
                        continue;
                    };
                    for j in ys {
                        let y0 = origin[1] + j as Real * cell[1];
                        let y = (y0, y0 + cell[1]);
                        if !boundary {
                            // The row's cells that the polygon's part in the band reaches,
                            // with the margin on every side (twice on x: touching counts).
                            let Some((a, b)) = polygon.x_range_in_band(y.0 - margin, y.1 + margin)
                            else {
                                continue;
                            };
                            if let Some(xs) = span(a - 2.0 * margin, b + 2.0 * margin, 0, cols) {
                                listed.extend(xs.map(|i| (j * cols + i, *object)));
                            }
                            continue;
                        }
                        let Some(xs) = span(lo[0] - margin, hi[0] + margin, 0, cols) else {
                            continue;
                        };
                        for i in xs {
                            let x0 = origin[0] + i as Real * cell[0];
                            if polygon.boundary_meets((x0, x0 + cell[0]), y, *margin) {
                                listed.push((j * cols + i, *object));
                            }
                        }
                    }
                }
            }
        }
        // A counting sort by cell, stable, so that each cell keeps object order.
        let mut offsets = vec![0u32; cells + 1];
        for &(k, _) in &listed {
            offsets[k as usize + 1] += 1;
        }
        for k in 0..cells {
            offsets[k + 1] += offsets[k];
        }
        let mut next = offsets.clone();
        let mut objects = vec![0u32; listed.len()];
        for &(k, object) in &listed {
            objects[next[k as usize] as usize] = object;
            next[k as usize] += 1;
        }
        Self {
            origin,
            per_unit: [1.0 / cell[0], 1.0 / cell[1]],
            last: [cols as i32 - 1, rows as i32 - 1],
            cols,
            rows,
            offsets,
            objects,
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
        // real first and converting to usize costs several times the instructions: a range
        // check, NaN handling and an unsigned 64-bit conversion.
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
}

#[cfg(test)]
mod tests {
    use super::super::footprint::ConvexPolygon;
    use super::*;

    #[test]
    fn cells_list_the_objects_that_touch_them_in_order() {
        let tri = ConvexPolygon::hull(&[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]);
        let grid = CandidateGrid::new(
            [0.0, 0.0],
            [1.0, 1.0],
            (4, 4),
            &[
                (0, Footprint::Everywhere, 0.0),
                (3, Footprint::Polygon(tri), 1e-9),
                (5, Footprint::Polygon(ConvexPolygon::default()), 0.0),
            ],
        );
        assert_eq!(grid.at(0.5, 0.5), &[0, 3]);
        assert_eq!(grid.at(3.5, 3.5), &[0]); // beyond the hypotenuse
        assert_eq!(grid.at(2.5, 1.5), &[0, 3]); // the cell touches x + y = 4 at a corner
        assert_eq!(grid.at(-7.0, 0.2), &[0, 3]); // clamped into the edge cell
        assert_eq!(grid.at(Real::NAN, 9.0), &[0, 3]); // NaN counts as column 0
    }

    #[test]
    fn every_cell_a_polygon_overlaps_lists_it() {
        // The cells are listed a row at a time from the polygon's extent in the row's band; the
        // cell-by-cell separating-axis test is the reference they must cover.
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as Real / (1u64 << 53) as Real
        };
        let (origin, cell, dims) = ([-8.0, -6.0], [1.0, 1.5], (16, 9));
        for _ in 0..200 {
            let points: Vec<[Real; 2]> = (0..2 + (next() * 6.0) as usize)
                .map(|_| [next() * 24.0 - 12.0, next() * 18.0 - 9.0])
                .collect();
            let polygon = ConvexPolygon::hull(&points);
            let margin = if next() < 0.5 { 0.0 } else { 1e-3 };
            let grid = CandidateGrid::new(
                origin,
                cell,
                dims,
                &[(7, Footprint::Polygon(polygon.clone()), margin)],
            );
            for j in 0..dims.1 {
                for i in 0..dims.0 {
                    let x0 = origin[0] + i as Real * cell[0];
                    let y0 = origin[1] + j as Real * cell[1];
                    let (x, y) = ((x0, x0 + cell[0]), (y0, y0 + cell[1]));
                    let listed = grid.at(x0 + 0.5 * cell[0], y0 + 0.5 * cell[1]) == [7];
                    if polygon.overlaps(x, y, margin) {
                        assert!(listed, "{points:?}: cell ({i}, {j}) overlapped, not listed");
                    }
                    // Nothing far from the polygon is listed either.
                    let far = (x.0 - 1.0, x.1 + 1.0);
                    if listed {
                        assert!(polygon.overlaps(far, (y.0 - 1.0, y.1 + 1.0), margin));
                    }
                }
            }
        }
    }
}
