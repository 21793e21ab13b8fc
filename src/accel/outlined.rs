//! A candidate grid that keeps the outlines it was listed from, so that besides the candidates
//! of a ray through a cell it can tell where an object's outline may cross a rectangle: where
//! a silhouette or a shadow edge may pass between samples that did not see it, which adaptive
//! sampling asks. The screen tiles ([`super::screen`]) and each face of a light buffer
//! ([`super::light_buffer`]) are one of these.

use super::footprint::Footprint;
use super::grid::{CandidateGrid, Layout, Outline};
use crate::math::Real;
use std::sync::OnceLock;

/// Candidates per cell, and the outlines they came from where those were made.
#[derive(Clone, Debug)]
pub struct OutlinedGrid {
    candidates: CandidateGrid,
    outlines: Outlines,
}

/// The outlines behind a grid's lists.
#[derive(Clone, Debug)]
enum Outlines {
    /// Not made: the lists do not say where objects are, so any outline may cross anywhere.
    None,
    /// Made, one per object.
    Some(Kept),
}

/// Outlines kept for the crossing test.
#[derive(Clone, Debug)]
struct Kept {
    /// Per object, in object order.
    each: Vec<Outline>,
    /// The candidates' layout, which the edge grid shares.
    layout: Layout,
    /// How near a rectangle an outline's boundary counts as crossing it: above the rounding of
    /// the rectangle's corners, and no more than any outline's own margin, within which the
    /// edge grid lists it.
    margin: Real,
    /// Per cell, the objects whose outline's boundary passes through it: built when first
    /// asked for ([`OutlinedGrid::outline_crosses`]), since only adaptive sampling asks.
    edges: OnceLock<CandidateGrid>,
}

impl OutlinedGrid {
    /// The grid over `layout` that lists each object where its outline (one per object, in
    /// object order) reaches, keeping the outlines for [`Self::outline_crosses`], which counts
    /// an outline within `margin` of a rectangle as crossing it.
    pub fn new(layout: Layout, outlines: Vec<Outline>, margin: Real) -> Self {
        Self {
            candidates: CandidateGrid::new(layout, &outlines),
            outlines: Outlines::Some(Kept {
                each: outlines,
                layout,
                margin,
                edges: OnceLock::new(),
            }),
        }
    }

    /// A grid of `candidates` listed without outlines: any outline may cross anywhere.
    pub fn without_outlines(candidates: CandidateGrid) -> Self {
        Self {
            candidates,
            outlines: Outlines::None,
        }
    }

    /// The candidates for a ray through window point (`x`, `y`) ([`CandidateGrid::at`]).
    #[inline]
    pub fn at(&self, x: Real, y: Real) -> &[u32] {
        self.candidates.at(x, y)
    }

    /// Whether some object's outline, other than that of object `except`, may pass through the
    /// window rectangle [x0, x1] × [y0, y1]: its boundary comes within the margin of it, or,
    /// for an object whose outline is not its silhouette, any of it does. There an edge may
    /// cross, however thin the part of the object on one side of it. Without outlines, one may
    /// anywhere.
    pub fn outline_crosses(
        &self,
        (x0, x1): (Real, Real),
        (y0, y1): (Real, Real),
        except: Option<u32>,
    ) -> bool {
        let Outlines::Some(kept) = &self.outlines else {
            return true;
        };
        let edges = kept
            .edges
            .get_or_init(|| CandidateGrid::boundaries(kept.layout, &kept.each));
        edges.in_rect([x0, y0], [x1, y1]).any(|i| {
            let outline = &kept.each[i as usize];
            Some(i) != except
                && match (&outline.footprint, outline.silhouette) {
                    (Footprint::Polygon(p), true) => {
                        p.boundary_meets((x0, x1), (y0, y1), kept.margin)
                    }
                    // Edges anywhere the object may be (a mesh's holes).
                    (Footprint::Polygon(p), false) => p.overlaps((x0, x1), (y0, y1), kept.margin),
                    (Footprint::Everywhere, silhouette) => !silhouette,
                }
        })
    }

    /// The mean number of candidates per cell.
    pub fn mean_candidates(&self) -> Real {
        self.candidates.mean_candidates()
    }

    /// The bytes its lists and outlines take on the heap (not the edge grid, made only when
    /// adaptive sampling asks: no larger than the lists).
    pub fn heap_bytes(&self) -> usize {
        self.candidates.heap_bytes()
            + match &self.outlines {
                Outlines::None => 0,
                Outlines::Some(kept) => kept.each.iter().map(Outline::bytes).sum(),
            }
    }
}

#[cfg(test)]
mod tests {
    use super::super::footprint::ConvexPolygon;
    use super::*;

    /// `side`×`side` cells of side 1 from the origin.
    fn unit_cells(side: u32) -> Layout {
        Layout {
            origin: [0.0, 0.0],
            cell: [1.0, 1.0],
            dims: (side, side),
        }
    }

    #[test]
    fn only_a_boundary_crosses_and_without_outlines_anything_may() {
        let layout = unit_cells(8);
        let square = |lo: Real, hi: Real| Outline {
            footprint: Footprint::Polygon(ConvexPolygon::hull(&[
                [lo, lo],
                [hi, lo],
                [hi, hi],
                [lo, hi],
            ])),
            margin: 1e-9,
            silhouette: true,
        };
        let everywhere = Outline {
            footprint: Footprint::Everywhere,
            margin: 0.0,
            silhouette: true,
        };
        let grid = OutlinedGrid::new(layout, vec![square(1.0, 5.0), everywhere], 1e-9);
        assert_eq!(grid.at(3.0, 3.0), &[0, 1]);
        assert_eq!(grid.at(6.5, 6.5), &[1]);
        // Across the square's side at x = 5, not inside it, not beyond it; and an object seen
        // everywhere has no outline to cross.
        assert!(grid.outline_crosses((4.5, 5.5), (2.0, 2.5), None));
        assert!(!grid.outline_crosses((4.5, 5.5), (2.0, 2.5), Some(0)));
        assert!(!grid.outline_crosses((2.0, 4.0), (2.0, 4.0), None));
        assert!(!grid.outline_crosses((6.0, 7.5), (6.0, 7.5), None));
        // A rectangle over several cells, the side inside it.
        assert!(grid.outline_crosses((0.2, 7.0), (2.0, 3.0), None));
        let bare = OutlinedGrid::without_outlines(CandidateGrid::everywhere(2));
        assert_eq!(bare.at(3.0, 3.0), &[0, 1]);
        assert!(bare.outline_crosses((6.0, 7.5), (6.0, 7.5), None));
    }

    #[test]
    fn an_outline_that_is_not_a_silhouette_may_be_crossed_anywhere_inside() {
        let layout = unit_cells(8);
        let square = ConvexPolygon::hull(&[[1.0, 1.0], [5.0, 1.0], [5.0, 5.0], [1.0, 5.0]]);
        let mesh = |footprint| Outline {
            footprint,
            margin: 1e-9,
            silhouette: false,
        };
        let grid = OutlinedGrid::new(layout, vec![mesh(Footprint::Polygon(square))], 1e-9);
        // Deep inside: a hole's edge may be there. Outside: nothing.
        assert!(grid.outline_crosses((2.0, 4.0), (2.0, 4.0), None));
        assert!(grid.outline_crosses((4.5, 5.5), (2.0, 2.5), None));
        assert!(!grid.outline_crosses((6.0, 7.5), (6.0, 7.5), None));
        assert!(!grid.outline_crosses((2.0, 4.0), (2.0, 4.0), Some(0)));
        // Seen from inside its bounds: anywhere.
        let inside = OutlinedGrid::new(layout, vec![mesh(Footprint::Everywhere)], 1e-9);
        assert!(inside.outline_crosses((6.0, 7.5), (6.0, 7.5), None));
    }
}
