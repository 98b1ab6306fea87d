//! Support search: a static kd-tree over the node positions answering "all nodes within radius
//! R of x" (the LME support, R = h sqrt(-ln tol / gamma)).
//!
//! Hand-written rather than a crate (kiddo and others): the node set is fixed once built, the
//! only query is a fixed-radius ball, the tree is ~100 lines, needs no allocation per query
//! (the caller passes the output buffer) and returns indices in ascending order, so the CSR
//! rows are deterministic whatever the thread count. Splits are at the median of the widest
//! axis; leaves hold up to `BUCKET` nodes. Works for any spacing (adaptive octrees), unlike
//! uniform cell lists (docs/decisions/0027-hand-written-hot-loop-helpers.md).

use glam::DVec3;

/// Largest number of nodes in a leaf bucket.
const BUCKET: usize = 12;

#[derive(Clone, Debug)]
enum KdNode {
    /// Nodes `order[start..end]`.
    Leaf { start: u32, end: u32 },
    /// Children at `left` and `left + 1`... stored explicitly.
    Split {
        axis: u8,
        value: f64,
        left: u32,
        right: u32,
    },
}

/// A kd-tree of points in 3D.
#[derive(Clone, Debug)]
pub struct KdTree {
    /// Positions permuted into tree order (contiguous per bucket).
    position: Vec<DVec3>,
    /// Original index of each permuted position.
    order: Vec<u32>,
    nodes: Vec<KdNode>,
}

impl KdTree {
    pub fn new(points: &[DVec3]) -> KdTree {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut tree = KdTree {
            position: Vec::new(),
            order: Vec::new(),
            nodes: Vec::new(),
        };
        if !points.is_empty() {
            tree.build(points, &mut order, 0);
        }
        tree.position = order.iter().map(|&i| points[i as usize]).collect();
        tree.order = order;
        tree
    }

    /// Build the subtree over `order[..]` whose first element sits at `offset`; returns the
    /// index of its root in `self.nodes`.
    fn build(&mut self, points: &[DVec3], order: &mut [u32], offset: usize) -> u32 {
        let id = self.nodes.len() as u32;
        if order.len() <= BUCKET {
            self.nodes.push(KdNode::Leaf {
                start: offset as u32,
                end: (offset + order.len()) as u32,
            });
            return id;
        }
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        for &i in order.iter() {
            for a in 0..3 {
                lo[a] = lo[a].min(points[i as usize][a]);
                hi[a] = hi[a].max(points[i as usize][a]);
            }
        }
        let axis = (0..3)
            .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
            .unwrap_or(0);
        let mid = order.len() / 2;
        // Ties broken by index so the tree (and so the traversal order) is deterministic.
        order.select_nth_unstable_by(mid, |&i, &j| {
            points[i as usize][axis]
                .total_cmp(&points[j as usize][axis])
                .then(i.cmp(&j))
        });
        let value = points[order[mid] as usize][axis];
        self.nodes.push(KdNode::Leaf { start: 0, end: 0 });
        let (left_part, right_part) = order.split_at_mut(mid);
        let left = self.build(points, left_part, offset);
        let right = self.build(points, right_part, offset + mid);
        self.nodes[id as usize] = KdNode::Split {
            axis: axis as u8,
            value,
            left,
            right,
        };
        id
    }

    pub fn len(&self) -> usize {
        self.order.len()
    }

    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Indices of all points with |p - x| <= radius, ascending, written into `out` (cleared
    /// first). `stack` is scratch (kept by the caller so queries do not allocate).
    pub fn within(&self, x: DVec3, radius: f64, out: &mut Vec<u32>, stack: &mut Vec<u32>) {
        out.clear();
        stack.clear();
        if self.nodes.is_empty() {
            return;
        }
        let r2 = radius * radius;
        stack.push(0);
        while let Some(id) = stack.pop() {
            match self.nodes[id as usize] {
                KdNode::Leaf { start, end } => {
                    for k in start as usize..end as usize {
                        if self.position[k].distance_squared(x) <= r2 {
                            out.push(self.order[k]);
                        }
                    }
                }
                KdNode::Split {
                    axis,
                    value,
                    left,
                    right,
                } => {
                    // Left holds coordinates <= value, right >= value (ties on both sides).
                    let d = x[axis as usize] - value;
                    if d <= radius {
                        stack.push(left);
                    }
                    if d >= -radius {
                        stack.push(right);
                    }
                }
            }
        }
        out.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_brute_force_set() {
        // A jittered lattice with duplicates of coordinates along every axis.
        let mut points = Vec::new();
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            points.push(DVec3::new(
                (rand() * 10.0).floor(),
                rand(),
                (rand() * 4.0).floor() * 0.25,
            ));
        }
        let tree = KdTree::new(&points);
        let (mut out, mut stack) = (Vec::new(), Vec::new());
        for q in 0..200 {
            let x = DVec3::new(rand() * 10.0, rand(), rand());
            let r = 0.1 + 0.02 * q as f64;
            tree.within(x, r, &mut out, &mut stack);
            let brute: Vec<u32> = (0..points.len() as u32)
                .filter(|&i| {
                    let p = points[i as usize];
                    (0..3).map(|a| (p[a] - x[a]).powi(2)).sum::<f64>() <= r * r
                })
                .collect();
            assert_eq!(out, brute);
        }
    }
}
