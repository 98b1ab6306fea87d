//! The compiler's size estimate (`plan.estimate`, an analytic model of the octree made before
//! anything is built) against the kernel's count of the octree it would really build
//! (`kernel::build::estimate_counts`), on every recipe in `recipes/`: within 5 % either way
//! (measured 2026-12-14: 0.97-1.00 of the nodes and of the material points; the estimate
//! counts the tree before the kernel's 2:1 balance, which adds up to 3 %).

use hotm::FsWorld;

#[test]
fn compiler_estimate_is_close_to_the_octree_count() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut report = Vec::new();
    let mut recipes: Vec<std::path::PathBuf> = Vec::new();
    let mut folders = vec![root.join("recipes")];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).expect("recipes/ is readable") {
            let path = entry.expect("a directory entry").path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "amr") {
                recipes.push(path);
            }
        }
    }
    recipes.sort();
    for path in recipes {
        let recipe = path
            .strip_prefix(root)
            .unwrap_or(&path)
            .display()
            .to_string();
        let compiled =
            hotm::compile_file(&FsWorld, &path, &[], None).unwrap_or_else(|e| panic!("{e}"));
        let plan = compiled.plan.unwrap_or_else(|| {
            panic!(
                "{}",
                hotm::render(&compiled.diagnostics, &compiled.sources, false)
            )
        });
        let counts =
            hotm::kernel::build::estimate_counts(&plan).unwrap_or_else(|e| panic!("{e:?}"));
        let node_ratio = plan.estimate.nodes as f64 / counts.nodes as f64;
        let point_ratio = plan.estimate.material_points as f64 / counts.material_points as f64;
        let bounds = 0.95..=1.05;
        for (what, ratio) in [("nodes", node_ratio), ("material points", point_ratio)] {
            assert!(
                bounds.contains(&ratio),
                "{recipe}: {what} estimate off by {ratio:.2}"
            );
        }
        report.push(format!(
            "{recipe}: estimate {} nodes / {} points, octree {} nodes / {} points (ratios {node_ratio:.2}, {point_ratio:.2})",
            plan.estimate.nodes, plan.estimate.material_points, counts.nodes, counts.material_points
        ));
    }
    assert!(!report.is_empty(), "no recipe found");
    println!("{}", report.join("\n"));
}
