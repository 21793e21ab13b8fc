//! Acceleration: axis-aligned bounding boxes and a bounding-volume hierarchy over a scene's
//! objects, built once per render, so that a ray is tested only against the objects whose boxes
//! it crosses; and, for rays that share an origin (the eye, a light), grids of candidate
//! objects over their directions.

pub mod footprint;
pub mod grid;
pub mod light_buffer;
pub mod screen;

use crate::math::{Ray, Real, Vec3};
use std::ops::Range;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box (the identity of `union`).
    pub const EMPTY: Self = Self {
        min: Vec3::splat(Real::INFINITY),
        max: Vec3::splat(Real::NEG_INFINITY),
    };

    /// The smallest box holding all `points`.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Self {
        points.into_iter().fold(Self::EMPTY, |b, p| Self {
            min: b.min.min(p),
            max: b.max.max(p),
        })
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The box grown by a hair relative to its coordinates, so that flat boxes (a quad's) and
    /// rounding at the faces never cull a ray that hits the shape inside.
    pub fn padded(&self) -> Self {
        let pad = Vec3::splat(1e-9) * (Vec3::ONE + self.min.abs().max(self.max.abs()));
        Self {
            min: self.min - pad,
            max: self.max + pad,
        }
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }

    fn centroid(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// Where a ray with origin `o` and reciprocal direction `inv_dir` enters the box within
    /// `t_range`, if it does (the slab test; Kay and Kajiya 1986).
    ///
    /// Plain comparisons instead of `f64::min`/`max`, which must treat NaN specially and cost
    /// several instructions each: a NaN only arises from 0·inf, a ray lying exactly in a face
    /// plane of the box, and then the test may answer either way, because boxes are padded
    /// (`padded`) and such a ray passes outside the shape inside.
    #[inline]
    pub fn entry(&self, o: Vec3, inv_dir: Vec3, t_range: &Range<Real>) -> Option<Real> {
        #[inline(always)]
        fn lo(a: Real, b: Real) -> Real {
            if a < b {
                a
            } else {
                b
            }
        }
        #[inline(always)]
        fn hi(a: Real, b: Real) -> Real {
            if a > b {
                a
            } else {
                b
            }
        }
        let t_a = (self.min - o) * inv_dir;
        let t_b = (self.max - o) * inv_dir;
        let near = hi(
            hi(lo(t_a.x, t_b.x), lo(t_a.y, t_b.y)),
            hi(lo(t_a.z, t_b.z), t_range.start),
        );
        let far = lo(
            lo(hi(t_a.x, t_b.x), hi(t_a.y, t_b.y)),
            lo(hi(t_a.z, t_b.z), t_range.end),
        );
        (near <= far).then_some(near)
    }
}

/// One node of the hierarchy: a box and either two children or a run of objects.
#[derive(Clone, Debug)]
struct Node {
    bounds: Aabb,
    /// Leaf: index of the first object in `order`; inner: index of the right child (the left
    /// child follows the node directly).
    index: u32,
    /// Objects in the leaf; 0 for an inner node.
    count: u32,
}

/// A bounding-volume hierarchy over object boxes (median split on the widest axis of the box
/// centres: simple and good enough for the few to few hundred objects of a Whitted scene).
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Object indices in leaf order.
    order: Vec<u32>,
}

/// Objects per leaf at most.
const LEAF_SIZE: usize = 2;
/// Deepest traversal stack; median splits of up to 2^32 objects stay far below it.
const STACK: usize = 64;

impl Bvh {
    /// Builds the hierarchy over `boxes` (one per object).
    pub fn new(boxes: &[Aabb]) -> Self {
        let mut bvh = Self {
            nodes: Vec::with_capacity(2 * boxes.len().max(1)),
            order: (0..boxes.len() as u32).collect(),
        };
        if !boxes.is_empty() {
            let mut order = std::mem::take(&mut bvh.order);
            bvh.build(boxes, &mut order, 0);
            bvh.order = order;
        }
        bvh
    }

    fn build(&mut self, boxes: &[Aabb], items: &mut [u32], first: usize) -> usize {
        let bounds = items
            .iter()
            .fold(Aabb::EMPTY, |b, &i| b.union(&boxes[i as usize]));
        let node = self.nodes.len();
        self.nodes.push(Node {
            bounds,
            index: first as u32,
            count: items.len() as u32,
        });
        if items.len() <= LEAF_SIZE {
            return node;
        }
        let centres = Aabb::from_points(items.iter().map(|&i| boxes[i as usize].centroid()));
        let extent = centres.max - centres.min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |&a, &b| {
            let (ca, cb) = (boxes[a as usize].centroid(), boxes[b as usize].centroid());
            ca[axis].total_cmp(&cb[axis])
        });
        let (left, right) = items.split_at_mut(mid);
        self.build(boxes, left, first);
        let right_node = self.build(boxes, right, first + mid);
        self.nodes[node].index = right_node as u32;
        self.nodes[node].count = 0;
        node
    }

    /// Visits, nearest box first, every leaf object whose box `ray` crosses within
    /// `0..t_max`; `visit(object, t_max)` tests one object and may shrink the range by returning
    /// a new `t_max`, or stop the walk by returning `None`.
    ///
    /// Each box is tested once: a child's entry distance is computed when its parent is opened
    /// and kept on the stack, so that a postponed child is dropped without a second slab test
    /// when a nearer hit has already shrunk `t_max` below it.
    #[inline]
    pub fn traverse(
        &self,
        ray: &Ray,
        mut t_max: Real,
        mut visit: impl FnMut(usize, Real) -> Option<Real>,
    ) {
        let Some(root) = self.nodes.first() else {
            return;
        };
        let inv_dir = ray.dir.recip();
        let entry =
            |node: &Node, t_max: Real| node.bounds.entry(ray.origin, inv_dir, &(0.0..t_max));
        let Some(mut near) = entry(root, t_max) else {
            return;
        };
        let mut stack = [(0u32, 0.0 as Real); STACK];
        let mut depth = 0;
        let mut node = 0usize;
        loop {
            if near <= t_max {
                let n = &self.nodes[node];
                if n.count > 0 {
                    let first = n.index as usize;
                    for &object in &self.order[first..first + n.count as usize] {
                        match visit(object as usize, t_max) {
                            Some(t) => t_max = t,
                            None => return,
                        }
                    }
                } else {
                    // Open the nearer child now and postpone the other.
                    let (left, right) = (node + 1, n.index as usize);
                    let children = (
                        entry(&self.nodes[left], t_max),
                        entry(&self.nodes[right], t_max),
                    );
                    let next = match children {
                        (Some(a), Some(b)) => {
                            let (first, second) = if b < a {
                                ((right, b), (left, a))
                            } else {
                                ((left, a), (right, b))
                            };
                            stack[depth] = (second.0 as u32, second.1);
                            depth += 1;
                            Some(first)
                        }
                        (Some(a), None) => Some((left, a)),
                        (None, Some(b)) => Some((right, b)),
                        (None, None) => None,
                    };
                    if let Some((child, t)) = next {
                        node = child;
                        near = t;
                        continue;
                    }
                }
            }
            if depth == 0 {
                return;
            }
            depth -= 1;
            let (child, t) = stack[depth];
            node = child as usize;
            near = t;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_at(x: Real) -> Aabb {
        Aabb {
            min: Vec3::new(x - 0.5, -0.5, -0.5),
            max: Vec3::new(x + 0.5, 0.5, 0.5),
        }
    }

    #[test]
    fn slab_entry_and_miss() {
        let b = cube_at(5.0);
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        let inv = ray.dir.recip();
        assert_eq!(b.entry(ray.origin, inv, &(0.0..100.0)), Some(4.5));
        assert_eq!(b.entry(ray.origin, inv, &(0.0..4.0)), None);
        let up = Ray::new(Vec3::ZERO, Vec3::Y);
        assert_eq!(b.entry(up.origin, up.dir.recip(), &(0.0..100.0)), None);
    }

    #[test]
    fn traversal_visits_exactly_the_crossed_boxes_nearest_first() {
        let boxes: Vec<Aabb> = (0..20).map(|i| cube_at(3.0 * i as Real)).collect();
        let bvh = Bvh::new(&boxes);
        let ray = Ray::new(Vec3::new(-10.0, 0.0, 0.0), Vec3::X);
        let mut seen = Vec::new();
        bvh.traverse(&ray, Real::INFINITY, |i, t| {
            seen.push(i);
            Some(t)
        });
        seen.sort();
        assert_eq!(seen, (0..20).collect::<Vec<_>>());
        // A ray above every box visits none.
        let above = Ray::new(Vec3::new(-10.0, 2.0, 0.0), Vec3::X);
        bvh.traverse(&above, Real::INFINITY, |i, _| panic!("visited {i}"));
        // Shrinking t_max at the first box prunes the rest: nearest-first order.
        let mut visited = 0;
        bvh.traverse(&ray, Real::INFINITY, |_, _| {
            visited += 1;
            Some(9.0)
        });
        assert!(visited <= 2, "visited {visited}");
    }
}
