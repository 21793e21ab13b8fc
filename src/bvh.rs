//! A bounding-volume hierarchy over boxes, so that a ray is tested only against the items whose
//! boxes it crosses: a scene's objects ([`crate::accel`]) or a mesh's triangles
//! ([`crate::shape::Mesh`]). It knows only boxes and rays, so both can build on it.

use crate::math::{Aabb, Ray, Real, Vec3};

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

/// A bounding-volume hierarchy over object boxes, split by the binned surface area heuristic
/// (Wald 2007).
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Object indices in leaf order.
    order: Vec<u32>,
}

/// Objects per leaf at most.
const LEAF_SIZE: usize = 2;
/// Deepest traversal stack: the build halves by count below [`SAH_DEPTH`], so that up to 2^32
/// objects stay below it whatever the boxes.
const STACK: usize = 96;
/// Depth below which the build splits by count, not by area: the area heuristic may peel off
/// one object per level, and the tree must stay shallower than [`STACK`].
const SAH_DEPTH: usize = 56;

/// Bins per axis of the split search.
const BINS: usize = 16;

/// Reorders `items` (more than one) so that `items[..k]` and `items[k..]` are the two children,
/// and returns `k`: the split of the binned surface area heuristic (Wald, "On fast Construction
/// of SAH-based Bounding Volume Hierarchies", IEEE Symposium on Interactive Ray Tracing 2007).
/// The centres are sorted into [`BINS`] bins along each axis, and the plane between bins that
/// minimises area(left)·count(left) + area(right)·count(right), the expected cost of a ray that
/// crosses the parent, is taken. Where every centre falls in one bin (boxes centred alike) the
/// items are halved instead ([`split_in_half`]). `centres` holds the boxes' centres, computed
/// once for the whole build.
fn split_by_area(boxes: &[Aabb], centres: &[Vec3], items: &mut [u32]) -> usize {
    let centre = |i: u32| centres[i as usize];
    let span = Aabb::from_points(items.iter().map(|&i| centre(i)));
    let extent = span.max - span.min;
    let area = |b: &Aabb| {
        let d = (b.max - b.min).max(Vec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    };
    // The bin of item `i` along `axis` (whose extent is positive).
    let per_unit = Vec3::splat(BINS as Real) / extent;
    let bin = |axis: usize, i: u32| {
        (((centre(i)[axis] - span.min[axis]) * per_unit[axis]) as usize).min(BINS - 1)
    };
    // (cost, axis, first bin of the right side)
    let mut best: Option<(Real, usize, usize)> = None;
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let mut bins = [(Aabb::EMPTY, 0usize); BINS];
        for &i in items.iter() {
            let b = &mut bins[bin(axis, i)];
            b.0 = b.0.union(&boxes[i as usize]);
            b.1 += 1;
        }
        // Sweep from the right for the right sides' areas, then from the left.
        let mut right = [(0.0 as Real, 0usize); BINS];
        let (mut acc, mut count) = (Aabb::EMPTY, 0);
        for k in (1..BINS).rev() {
            acc = acc.union(&bins[k].0);
            count += bins[k].1;
            right[k] = (area(&acc), count);
        }
        let (mut acc, mut count) = (Aabb::EMPTY, 0);
        for k in 1..BINS {
            acc = acc.union(&bins[k - 1].0);
            count += bins[k - 1].1;
            let (right_area, right_count) = right[k];
            if count == 0 || right_count == 0 {
                continue;
            }
            let cost = area(&acc) * count as Real + right_area * right_count as Real;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, k));
            }
        }
    }
    match best {
        Some((_, axis, first_right)) => {
            // In place; the order within each side is whatever the swaps leave, the same on
            // every run.
            let mut mid = 0;
            for k in 0..items.len() {
                if bin(axis, items[k]) < first_right {
                    items.swap(mid, k);
                    mid += 1;
                }
            }
            mid
        }
        None => split_in_half(centres, items),
    }
}

/// Reorders `items` (more than one) so that `items[..k]` and `items[k..]` are the halves by
/// their centres' order along the axis the centres spread widest on, and returns `k`.
fn split_in_half(centres: &[Vec3], items: &mut [u32]) -> usize {
    let centre = |i: u32| centres[i as usize];
    let span = Aabb::from_points(items.iter().map(|&i| centre(i)));
    let extent = span.max - span.min;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |&a, &b| {
        centre(a)[axis].total_cmp(&centre(b)[axis]).then(a.cmp(&b))
    });
    mid
}

impl Bvh {
    /// Builds the hierarchy over `boxes` (one per object).
    pub fn new(boxes: &[Aabb]) -> Self {
        let mut bvh = Self {
            nodes: Vec::with_capacity(2 * boxes.len().max(1)),
            order: (0..boxes.len() as u32).collect(),
        };
        if !boxes.is_empty() {
            let mut order = std::mem::take(&mut bvh.order);
            let centres: Vec<Vec3> = boxes.iter().map(Aabb::centroid).collect();
            bvh.build(boxes, &centres, &mut order, 0, 0);
            bvh.order = order;
        }
        bvh
    }

    fn build(
        &mut self,
        boxes: &[Aabb],
        centres: &[Vec3],
        items: &mut [u32],
        first: usize,
        depth: usize,
    ) -> usize {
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
        let mid = if depth < SAH_DEPTH {
            split_by_area(boxes, centres, items)
        } else {
            split_in_half(centres, items)
        };
        let (left, right) = items.split_at_mut(mid);
        self.build(boxes, centres, left, first, depth + 1);
        let right_node = self.build(boxes, centres, right, first + mid, depth + 1);
        self.nodes[node].index = right_node as u32;
        self.nodes[node].count = 0;
        node
    }

    /// The same hierarchy over the objects renumbered in leaf order, and the renumbering:
    /// object k of the result is object `order[k]` of the boxes it was built over. A caller
    /// that stores its objects in this order keeps each leaf's objects side by side.
    pub fn into_leaf_ordered(mut self) -> (Self, Vec<u32>) {
        let identity = (0..self.order.len() as u32).collect();
        let order = std::mem::replace(&mut self.order, identity);
        (self, order)
    }

    /// The objects in the order of the leaves, neighbours in space mostly next to each other.
    pub fn leaf_order(&self) -> impl Iterator<Item = usize> + '_ {
        self.order.iter().map(|&i| i as usize)
    }

    /// Calls `visit(object)` for every object whose box may overlap `query` (the boxes touch or
    /// overlap; closed intervals on every axis): the candidates of a box against box search.
    /// `visit` returns whether to go on; the result is whether every candidate was visited.
    pub fn overlapping(&self, query: &Aabb, mut visit: impl FnMut(usize) -> bool) -> bool {
        let meets = |b: &Aabb| b.min.cmple(query.max).all() && query.min.cmple(b.max).all();
        // On the stack, as in `traverse`: the plan asks once per solid.
        let mut stack = [0u32; STACK];
        let mut depth = 0;
        if self.nodes.first().is_some_and(|root| meets(&root.bounds)) {
            depth = 1; // stack[0] is already 0, the root
        }
        while depth > 0 {
            depth -= 1;
            let node = stack[depth] as usize;
            let n = &self.nodes[node];
            if n.count > 0 {
                let first = n.index as usize;
                for &object in &self.order[first..first + n.count as usize] {
                    if !visit(object as usize) {
                        return false;
                    }
                }
                continue;
            }
            for child in [node + 1, n.index as usize] {
                if meets(&self.nodes[child].bounds) {
                    stack[depth] = child as u32;
                    depth += 1;
                }
            }
        }
        true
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

    /// The depth of the deepest leaf.
    fn depth(bvh: &Bvh, node: usize) -> usize {
        let n = &bvh.nodes[node];
        if n.count > 0 {
            1
        } else {
            1 + depth(bvh, node + 1).max(depth(bvh, n.index as usize))
        }
    }

    #[test]
    fn the_area_split_tree_finds_every_crossed_box_and_each_once() {
        let mut next = crate::math::test_numbers(0x9e37_79b9_7f4a_7c15);
        // Clusters of small boxes and a few large ones: where area splits differ from halving.
        let boxes: Vec<Aabb> = (0..3000)
            .map(|k| {
                let cluster = Vec3::new((k % 5) as Real * 20.0, 0.0, (k % 3) as Real * 15.0);
                let c = cluster + Vec3::new(next(), next(), next()) * 4.0;
                let size = if k % 100 == 0 { 10.0 } else { 0.3 * next() };
                Aabb::from_points([c - Vec3::splat(size), c + Vec3::splat(size)])
            })
            .collect();
        let bvh = Bvh::new(&boxes);
        assert!(depth(&bvh, 0) < STACK);
        let mut leaves: Vec<usize> = bvh.leaf_order().collect();
        leaves.sort_unstable();
        assert_eq!(leaves, (0..boxes.len()).collect::<Vec<_>>());
        let mut crossed = 0;
        for _ in 0..500 {
            let origin = Vec3::new(next() * 120.0 - 10.0, next() * 10.0 - 5.0, -20.0);
            let dir = Vec3::new(next() - 0.5, next() - 0.5, 1.0).normalize();
            let ray = Ray::new(origin, dir);
            let mut seen = Vec::new();
            bvh.traverse(&ray, Real::INFINITY, |i, t| {
                seen.push(i);
                Some(t)
            });
            seen.sort_unstable();
            let visits = seen.len();
            seen.dedup();
            assert_eq!(seen.len(), visits, "an object visited twice");
            // Every crossed box is visited (and a leaf's other object with it).
            let inv = dir.recip();
            for i in (0..boxes.len()).filter(|&i| {
                boxes[i]
                    .entry(origin, inv, &(0.0..Real::INFINITY))
                    .is_some()
            }) {
                assert!(
                    seen.binary_search(&i).is_ok(),
                    "box {i} crossed, not visited"
                );
            }
            crossed += seen.len();
        }
        assert!(crossed > 1000, "the rays cross few boxes: {crossed}");
    }

    #[test]
    fn boxes_the_area_heuristic_would_peel_one_by_one_keep_the_tree_shallow() {
        // Nested shells around one point, then a row of ever larger boxes: an area split
        // takes one box off per level here, until the build turns to halving.
        let mut boxes: Vec<Aabb> = (1..=5000)
            .map(|k| Aabb::from_points([Vec3::splat(-(k as Real)), Vec3::splat(k as Real)]))
            .collect();
        boxes.extend((0..60).map(|k| {
            let size = (1.5 as Real).powi(k);
            Aabb::from_points([Vec3::new(size, 0.0, 0.0), Vec3::new(2.0 * size, 1.0, 1.0)])
        }));
        let bvh = Bvh::new(&boxes);
        assert!(depth(&bvh, 0) < STACK, "depth {}", depth(&bvh, 0));
        let mut count = 0;
        bvh.traverse(
            &Ray::new(Vec3::new(0.0, 0.5, 0.5), Vec3::X),
            Real::INFINITY,
            |_, t| {
                count += 1;
                Some(t)
            },
        );
        assert_eq!(count, boxes.len());
    }

    #[test]
    fn traversal_visits_exactly_the_crossed_boxes_nearest_first() {
        // Unit boxes along x, 3 apart.
        let boxes: Vec<Aabb> = (0..20)
            .map(|i| {
                let centre = Vec3::new(3.0 * i as Real, 0.0, 0.0);
                Aabb::from_points([centre - Vec3::splat(0.5), centre + Vec3::splat(0.5)])
            })
            .collect();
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
