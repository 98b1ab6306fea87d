//! The recipe's `finest` spacing is an upper bound of the octree's finest cells
//! (`kernel::points::octree::RootGrid::new`): on random boxes and spacings no finest leaf edge
//! exceeds `finest` (to round-off) and one root cell fewer on any axis would (so the bound
//! costs no cell more than needed); on the Eagar-Tsai and AM-Bench recipes at spacings that
//! straddle a jump of the root-cell count (20.0 / 20.03 um, where a rule that rounded to the
//! nearest count gave 16.7 / 25 um cells in z) the finest leaf
//! stays at or below `finest`, and the compiler's size estimate (`plan.estimate`, which repeats
//! the rule in `compile::estimate`) still matches the kernel's octree count within 5 %.

use glam::DVec3;
use hotm::kernel::build::estimate_counts;
use hotm::kernel::points::octree::{RootGrid, ROUND_OFF};
use hotm::kernel::points::{Geometry, DEFAULT_MAX_CELLS, DEFAULT_TRANSITION_CELLS};
use hotm::{FsWorld, Override};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn finest_leaf_is_at_most_finest_with_the_fewest_roots(
        sides in (1e-5f64..1e-2, 1e-5f64..1e-2, 1e-5f64..1e-2),
        finest in 1e-6f64..1e-4,
        ratio in 1.0f64..200.0,
    ) {
        let max_m = [sides.0, sides.1, sides.2];
        let coarsest = finest * ratio;
        let Ok(grid) = RootGrid::new(DVec3::ZERO, DVec3::from(max_m), finest, coarsest) else {
            // Too many finest cells: refused, which is not this test's concern.
            return Ok(());
        };
        let edge = grid.cell_spacing_m(grid.max_level);
        prop_assert!(edge <= finest * (1.0 + 2.0 * ROUND_OFF), "finest leaf {edge} > {finest}");
        let root_edge = finest * f64::powi(2.0, grid.max_level as i32);
        for (axis, (side, n)) in max_m.iter().zip(grid.n_roots).enumerate() {
            // One root fewer would make this axis's cells coarser than asked.
            if n > 1 {
                prop_assert!(side / (n - 1) as f64 > root_edge, "axis {axis}: {n} roots of {root_edge}");
            }
        }
    }
}

/// A box whose side is an exact multiple of the root edge gets exactly that many roots (the
/// round-off allowance), not one more.
#[test]
fn exact_multiples_get_no_extra_root() {
    let grid = RootGrid::new(DVec3::ZERO, DVec3::new(2e-3, 1e-3, 1e-3), 1e-4, 4e-4).unwrap();
    assert_eq!(grid.max_level, 2);
    assert_eq!(grid.n_roots, [5, 3, 3]);
    // 0.3 mm / 0.1 mm is 2.9999999999999996 in floating point, 0.7 / 0.1 is 6.999999999999999.
    let grid = RootGrid::new(DVec3::ZERO, DVec3::new(0.7e-3, 0.3e-3, 0.3e-3), 1e-4, 1e-4).unwrap();
    assert_eq!(grid.n_roots, [7, 3, 3]);
    let grid = RootGrid::new(
        DVec3::new(-0.1e-3, 0.0, -0.3e-3),
        DVec3::new(0.6e-3, 0.3e-3, 0.0),
        0.1e-3,
        0.1e-3,
    )
    .unwrap();
    assert_eq!(grid.n_roots, [7, 3, 3]);
}

/// The recipe at `--set finest=H`: the kernel's finest leaf and the estimate against the
/// octree count.
fn check(recipe: &str, finest_um: f64) -> String {
    let set = Override::parse(&format!("finest={finest_um}um")).unwrap();
    let compiled = hotm::compile_file(&FsWorld::default(), recipe, &[set], None).unwrap();
    let plan = compiled.plan.expect("the recipe compiles");
    let geometry = Geometry::from_plan(&plan).unwrap();
    let tree = geometry
        .octree(DEFAULT_TRANSITION_CELLS, DEFAULT_MAX_CELLS)
        .unwrap();
    let edges = tree.grid.cell_edges_m(tree.grid.max_level);
    let finest_m = finest_um * 1e-6;
    for (axis, edge) in edges.to_array().iter().enumerate() {
        assert!(
            *edge <= finest_m * (1.0 + 2.0 * ROUND_OFF),
            "{recipe} at {finest_um} um: axis {axis} finest leaf {edge} m"
        );
        assert!(
            *edge > 0.5 * finest_m,
            "{recipe}: axis {axis} leaf {edge} m"
        );
    }
    let counts = estimate_counts(&plan).unwrap();
    let node_ratio = plan.estimate.nodes as f64 / counts.nodes as f64;
    let point_ratio = plan.estimate.material_points as f64 / counts.material_points as f64;
    for (what, ratio) in [("nodes", node_ratio), ("material points", point_ratio)] {
        assert!(
            (0.95..=1.05).contains(&ratio),
            "{recipe} at {finest_um} um: {what} estimate off by {ratio:.3}"
        );
    }
    format!(
        "{recipe} {finest_um} um: leaves {:.2} {:.2} {:.2} um, {} nodes (estimate {node_ratio:.3}, points {point_ratio:.3})",
        edges[0] * 1e6,
        edges[1] * 1e6,
        edges[2] * 1e6,
        counts.nodes
    )
}

#[test]
fn recipes_finest_leaf_is_a_bound_and_the_estimate_matches() {
    let mut report = Vec::new();
    for finest_um in [10.0, 14.0, 14.17, 17.0, 19.0, 20.0, 20.03, 22.0, 28.3, 40.0] {
        report.push(check("recipes/verify/eagar-tsai.amr", finest_um));
    }
    for finest_um in [15.0, 21.0, 30.0] {
        report.push(check("recipes/amb2018-02/case-a.amr", finest_um));
    }
    println!("{}", report.join("\n"));
}
