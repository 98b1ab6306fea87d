//! The arithmetic of the kernel's root grid (`kernel::points::octree::RootGrid::new`) for a box
//! and a resolution: how many levels lie below the root cells and how many root cells each axis
//! has. The compiler's size estimate counts on this lattice and `plan::validate` refuses the
//! grids the kernel refuses (too many levels, too many finest cells along an axis, cells far
//! wider than thick), so both live here, beside the plan, on which the kernel may depend and
//! the compiler too. The numbers repeat the kernel's constants; a unit test below checks that they agree.

/// Most levels below the root cells (`kernel::points::octree::MAX_LEVEL`).
pub const MAX_LEVEL: u32 = 15;
/// Most finest cells along one axis (`kernel::points::octree::MAX_FINE_UNITS_PER_AXIS`).
pub const MAX_FINE_UNITS_PER_AXIS: f64 = (1u64 << 20) as f64;
/// Relative round-off allowed when counting root cells per axis
/// (`kernel::points::octree::ROUND_OFF`).
pub const ROUND_OFF: f64 = 1e-9;

/// Levels and root cells of the kernel's root grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootGrid {
    /// Levels below the roots: `round(log2(coarsest / finest))`, lowered while the root edge
    /// `finest 2^levels` exceeds the thinnest side. May exceed [`MAX_LEVEL`] (the kernel then
    /// refuses the plan).
    pub levels: u32,
    /// Root cells per axis: the fewest whose edge is at most the root edge (at least 1).
    /// Floating point, as large as the box and spacing make it (the kernel refuses more than
    /// [`MAX_FINE_UNITS_PER_AXIS`] finest cells per axis).
    pub roots: [f64; 3],
}

impl RootGrid {
    /// The root grid for a box of sides `side` (m); None unless the sides and spacings are
    /// positive and finite with `coarsest >= finest`. Never loops more than about a thousand
    /// times, whatever the numbers (a ratio of spacings that overflows counts as 1100 levels).
    pub fn new(side: [f64; 3], finest_m: f64, coarsest_m: f64) -> Option<RootGrid> {
        let finite_positive = |x: f64| x.is_finite() && x > 0.0;
        if !(side.iter().all(|&s| finite_positive(s))
            && finite_positive(finest_m)
            && finite_positive(coarsest_m)
            && coarsest_m >= finest_m)
        {
            return None;
        }
        let mut levels = (coarsest_m / finest_m).log2().round().clamp(0.0, 1100.0) as i32;
        let thinnest = side.iter().cloned().fold(f64::INFINITY, f64::min);
        while levels > 0 && finest_m * f64::powi(2.0, levels) > thinnest {
            levels -= 1;
        }
        let root_edge = finest_m * f64::powi(2.0, levels);
        let roots = side.map(|s| (s / root_edge * (1.0 - ROUND_OFF)).ceil().max(1.0));
        Some(RootGrid {
            levels: levels as u32,
            roots,
        })
    }

    /// Finest cells along each axis (roots times 2^levels).
    pub fn fine_units(&self) -> [f64; 3] {
        self.roots.map(|n| n * f64::powi(2.0, self.levels as i32))
    }

    /// Edges of the finest cells along each axis, m.
    pub fn finest_edges_m(&self, side: [f64; 3]) -> [f64; 3] {
        let units = self.fine_units();
        [0, 1, 2].map(|a| side[a] / units[a])
    }

    /// Whether the kernel builds this grid: at most [`MAX_LEVEL`] levels and
    /// [`MAX_FINE_UNITS_PER_AXIS`] finest cells along every axis.
    pub fn within_kernel_limits(&self) -> bool {
        self.levels <= MAX_LEVEL
            && self
                .fine_units()
                .iter()
                .all(|&u| u <= MAX_FINE_UNITS_PER_AXIS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limits_are_the_kernels() {
        use crate::kernel::points::octree;
        assert_eq!(MAX_LEVEL, u32::from(octree::MAX_LEVEL));
        assert_eq!(
            MAX_FINE_UNITS_PER_AXIS,
            octree::MAX_FINE_UNITS_PER_AXIS as f64
        );
    }

    #[test]
    fn the_grid_follows_the_thinnest_side() {
        // 1 x 1 x 0.5 mm at 20 / 80 um: two levels, 80 um roots, 13 x 13 x 7 of them.
        let g = RootGrid::new([1e-3, 1e-3, 0.5e-3], 20e-6, 80e-6).unwrap();
        assert_eq!(g.levels, 2);
        assert_eq!(g.roots, [13.0, 13.0, 7.0]);
        // A 5 um thin plate: no level fits, one 5 um cell across, 20 um in the plane.
        let g = RootGrid::new([1e-3, 1e-3, 5e-6], 20e-6, 80e-6).unwrap();
        assert_eq!(g.levels, 0);
        assert_eq!(g.finest_edges_m([1e-3, 1e-3, 5e-6])[2], 5e-6);
    }

    #[test]
    fn absurd_spacings_end_quickly() {
        for (finest, coarsest) in [(1e-313, 1e-5), (5e-324, f64::MAX)] {
            let g = RootGrid::new([1e-3; 3], finest, coarsest).unwrap();
            assert!(!g.within_kernel_limits(), "{g:?}");
        }
        // A huge coarsest spacing is capped by the box: the roots are at most its thinnest side.
        let g = RootGrid::new([1e-3; 3], 1e-5, 1e308).unwrap();
        assert_eq!((g.levels, g.roots), (6, [2.0; 3]));
        assert_eq!(RootGrid::new([1e-3; 3], f64::NAN, 1e-3), None);
        assert_eq!(RootGrid::new([1e-3, 1e-3, f64::INFINITY], 1e-5, 1e-3), None);
    }
}
