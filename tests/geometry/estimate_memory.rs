//! The plan's memory estimate assumes the kernel's LME defaults (the plan may not depend on the
//! kernel, so `compile::estimate` repeats them): keep the two in step.

use hotm::compile::{matrix_entries_per_node, KERNEL_DEFAULT_GAMMA};
use hotm::kernel::lme::{DEFAULT_GAMMA, DEFAULT_TOLERANCE};

#[test]
fn estimate_uses_the_kernels_lme_defaults() {
    assert_eq!(KERNEL_DEFAULT_GAMMA, DEFAULT_GAMMA);
    // The entries model uses the support radius for a tolerance of 1e-4.
    assert_eq!(DEFAULT_TOLERANCE, 1e-4);
    // At and above gamma = ln(1e4) the support is the leaf's own nodes: the 27-node stencil.
    assert!((matrix_entries_per_node(10.0) - 30.0).abs() < 1e-12);
    assert!(matrix_entries_per_node(1.8) > 25.0 * matrix_entries_per_node(10.0));
}
