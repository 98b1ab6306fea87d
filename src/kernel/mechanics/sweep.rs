//! The substep's pass over the material points together with each point's own rows of the
//! support table (`Supports` keeps a point's entries contiguous): the point range is split
//! recursively in halves, the per-entry arrays at the matching row offsets (`rayon::join`),
//! so every point can push its own gradients forward and write its own entries' force terms
//! in place, with no locks, atomics or per-substep allocation. Each point's work depends only
//! on its own data, so serial and rayon give bit-identical results.

use super::points::PointState;
use crate::kernel::parallel::Parallelism;
use glam::DVec3;

/// A block of consecutive points `first..first + points.len()` and their per-point and
/// per-entry arrays. Per-entry slices start at the block's first entry `offsets[first]`.
pub struct PointBlock<'a> {
    pub first: usize,
    pub points: &'a mut [PointState],
    /// Stable step limit per point, s.
    pub limit_s: &'a mut [f64],
    /// Per-point flags (`NEEDS_RESOLVE`, `MELT_CHANGED`).
    pub flags: &'a mut [u8],
    /// Shape function gradients of the block's rows, 1/m.
    pub gradient: &'a mut [DVec3],
    /// Per-entry internal force terms (sigma_p v_p) grad N_a(x_p) of the block's rows, N.
    pub entry_force_n: &'a mut [DVec3],
}

/// The point's support deformed enough to be re-solved (`reconnect::Reconnection::needs`).
pub const NEEDS_RESOLVE: u8 = 1;
/// The point's melt fraction changed in this substep (its nodes' inertia factors may change).
pub const MELT_CHANGED: u8 = 2;

/// Blocks no smaller than this many points are split no further: a block is a few hundred
/// microseconds of work, so the join overhead stays well below 1 %.
const MIN_BLOCK_POINTS: usize = 256;

impl<'a> PointBlock<'a> {
    fn split(self, offsets: &[u32]) -> (PointBlock<'a>, PointBlock<'a>) {
        let mid = self.points.len() / 2;
        let entries = (offsets[self.first + mid] - offsets[self.first]) as usize;
        let (points_a, points_b) = self.points.split_at_mut(mid);
        let (limit_a, limit_b) = self.limit_s.split_at_mut(mid);
        let (flags_a, flags_b) = self.flags.split_at_mut(mid);
        let (gradient_a, gradient_b) = self.gradient.split_at_mut(entries);
        let (force_a, force_b) = self.entry_force_n.split_at_mut(entries);
        (
            PointBlock {
                first: self.first,
                points: points_a,
                limit_s: limit_a,
                flags: flags_a,
                gradient: gradient_a,
                entry_force_n: force_a,
            },
            PointBlock {
                first: self.first + mid,
                points: points_b,
                limit_s: limit_b,
                flags: flags_b,
                gradient: gradient_b,
                entry_force_n: force_b,
            },
        )
    }
}

/// Run `work` on disjoint blocks covering `block` (in parallel with `Parallelism::Rayon`).
/// `work` returns the first failing point of its block and why; the result is the failure
/// with the smallest point index (the same point whatever the split).
pub fn for_each_block<F>(
    par: Parallelism,
    offsets: &[u32],
    block: PointBlock<'_>,
    work: &F,
) -> Option<(usize, String)>
where
    F: Fn(PointBlock<'_>) -> Option<(usize, String)> + Sync,
{
    if par == Parallelism::Serial || block.points.len() <= MIN_BLOCK_POINTS {
        return work(block);
    }
    let (a, b) = block.split(offsets);
    let (fa, fb) = rayon::join(
        || for_each_block(par, offsets, a, work),
        || for_each_block(par, offsets, b, work),
    );
    match (fa, fb) {
        (Some(x), _) => Some(x),
        (None, y) => y,
    }
}
