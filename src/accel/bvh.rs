//! A bounding-volume hierarchy over a scene's object boxes, so that a ray is tested only
//! against the objects whose boxes it crosses.

use crate::math::{Aabb, Ray, Real};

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
    /// Calls `visit(object)` for every object whose box may overlap `query` (the boxes touch or
    /// overlap; closed intervals on every axis): the candidates of a box against box search.
    pub fn overlapping(&self, query: &Aabb, mut visit: impl FnMut(usize)) {
        let meets = |b: &Aabb| b.min.cmple(query.max).all() && query.min.cmple(b.max).all();
        let mut stack = Vec::with_capacity(STACK);
        if self.nodes.first().is_some_and(|root| meets(&root.bounds)) {
            stack.push(0usize);
        }
        while let Some(node) = stack.pop() {
            let n = &self.nodes[node];
            if n.count > 0 {
                let first = n.index as usize;
                for &object in &self.order[first..first + n.count as usize] {
                    visit(object as usize);
                }
                continue;
            }
            for child in [node + 1, n.index as usize] {
                if meets(&self.nodes[child].bounds) {
                    stack.push(child);
                }
            }
        }
    }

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
    use crate::math::Vec3;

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
