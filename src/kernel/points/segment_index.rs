//! A bounding-box tree over the laser-on path's segments (projected onto the top face), so the
//! refinement rule's question "is this cell within the band of the path?" costs a few box
//! tests and the segments near the cell, not a pass over every segment of the path (which
//! costs a build about 80 us per segment: 8 s for an ORNL file of 1e5 segments).
//!
//! Exact: a subtree is skipped only when its box is farther from the rectangle than the
//! threshold plus a margin far above rounding (coordinates are bounded by the plan's checks),
//! so every segment that could be within the threshold is tested with the same
//! `segment_rectangle_distance` as a full pass, and the answer is the same to the bit.

use crate::plan::planar::segment_rectangle_distance;

/// Most segments in a leaf of the tree.
const LEAF_SEGMENTS: usize = 8;

/// A node: the box of its segments, then either two children or a range of `order`.
#[derive(Clone, Debug)]
struct Node {
    lo: [f64; 2],
    hi: [f64; 2],
    /// Two children (node indices) or, for a leaf, `start..end` of `order`.
    kind: Kind,
}

#[derive(Clone, Debug)]
enum Kind {
    Inner { left: usize, right: usize },
    Leaf { start: usize, end: usize },
}

/// The tree over a list of segments (x0, y0, x1, y1), m.
#[derive(Clone, Debug, Default)]
pub struct SegmentIndex {
    nodes: Vec<Node>,
    /// Segment indices, leaves' ranges in it.
    order: Vec<usize>,
}

fn segment_box(s: &[f64; 4]) -> ([f64; 2], [f64; 2]) {
    (
        [s[0].min(s[2]), s[1].min(s[3])],
        [s[0].max(s[2]), s[1].max(s[3])],
    )
}

/// Distance between two axis-aligned rectangles in the plane (0 when they meet).
fn box_distance(lo: [f64; 2], hi: [f64; 2], a_lo: [f64; 2], a_hi: [f64; 2]) -> f64 {
    let dx = (a_lo[0] - hi[0]).max(lo[0] - a_hi[0]).max(0.0);
    let dy = (a_lo[1] - hi[1]).max(lo[1] - a_hi[1]).max(0.0);
    (dx * dx + dy * dy).sqrt()
}

impl SegmentIndex {
    pub fn new(segments: &[[f64; 4]]) -> Self {
        let mut index = SegmentIndex {
            nodes: Vec::new(),
            order: (0..segments.len()).collect(),
        };
        if !segments.is_empty() {
            index.split(segments, 0, segments.len());
        }
        index
    }

    /// Make the node over `order[start..end]` (and its subtree); returns its index.
    fn split(&mut self, segments: &[[f64; 4]], start: usize, end: usize) -> usize {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for &i in &self.order[start..end] {
            let (a, b) = segment_box(&segments[i]);
            for k in 0..2 {
                lo[k] = lo[k].min(a[k]);
                hi[k] = hi[k].max(b[k]);
            }
        }
        let id = self.nodes.len();
        self.nodes.push(Node {
            lo,
            hi,
            kind: Kind::Leaf { start, end },
        });
        if end - start > LEAF_SEGMENTS {
            // Halve along the longer side of the box, by the segments' midpoints.
            let axis = if hi[0] - lo[0] >= hi[1] - lo[1] { 0 } else { 1 };
            let mid = start + (end - start) / 2;
            let centre = |i: &usize| segments[*i][axis] + segments[*i][axis + 2];
            self.order[start..end]
                .select_nth_unstable_by(mid - start, |a, b| centre(a).total_cmp(&centre(b)));
            let left = self.split(segments, start, mid);
            let right = self.split(segments, mid, end);
            self.nodes[id].kind = Kind::Inner { left, right };
        }
        id
    }

    /// Whether any of `segments` (the list the index was made of) lies within `threshold_m`
    /// of the rectangle `[lo, hi]`: the same answer as
    /// `min over segments of segment_rectangle_distance <= threshold_m`.
    pub fn any_within(
        &self,
        segments: &[[f64; 4]],
        lo: [f64; 2],
        hi: [f64; 2],
        threshold_m: f64,
    ) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        // A box distance is a lower bound of its segments' distances; the margin covers the
        // rounding of both computations (coordinates within 1 km round at about 1e-13 m).
        let prune_above = threshold_m + 1e-9 + 1e-9 * threshold_m.abs();
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            if box_distance(lo, hi, node.lo, node.hi) > prune_above {
                continue;
            }
            match node.kind {
                Kind::Inner { left, right } => {
                    stack.push(right);
                    stack.push(left);
                }
                Kind::Leaf { start, end } => {
                    for &i in &self.order[start..end] {
                        if segment_rectangle_distance(segments[i], lo, hi) <= threshold_m {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The index answers as a pass over every segment, on random paths and rectangles
    /// (thresholds near each rectangle's true distance included, where pruning could err).
    #[test]
    fn any_within_agrees_with_a_full_pass() {
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [1usize, 3, 9, 50, 400] {
            let segments: Vec<[f64; 4]> = (0..n)
                .map(|_| {
                    let (x, y) = (next() * 1e-3, next() * 1e-3);
                    [x, y, x + (next() - 0.5) * 1e-4, y + (next() - 0.5) * 1e-4]
                })
                .collect();
            let index = SegmentIndex::new(&segments);
            for _ in 0..2000 {
                let (x, y) = (next() * 1.2e-3 - 1e-4, next() * 1.2e-3 - 1e-4);
                let (w, h) = (next() * 1e-4, next() * 1e-4);
                let (lo, hi) = ([x, y], [x + w, y + h]);
                let min = segments
                    .iter()
                    .map(|s| segment_rectangle_distance(*s, lo, hi))
                    .fold(f64::INFINITY, f64::min);
                for threshold in [0.0, min, min * (1.0 - 1e-15), next() * 2e-4] {
                    assert_eq!(
                        index.any_within(&segments, lo, hi, threshold),
                        min <= threshold,
                        "n {n} rectangle {lo:?}-{hi:?} threshold {threshold} min {min}"
                    );
                }
            }
        }
        assert!(!SegmentIndex::new(&[]).any_within(&[], [0.0; 2], [1.0; 2], 1.0));
    }
}
