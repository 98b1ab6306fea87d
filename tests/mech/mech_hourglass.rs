//! Zero-energy (hourglass) modes of the LME point quadrature (HOTM.md section 3, "known OTM
//! troubles"): the small-strain stiffness K = sum_p v_p B_p^T C B_p of a free block, built from
//! the material points' LME gradients, must have exactly the six rigid-body modes as its null
//! space (a spurious mode is a displacement field that stores no strain energy). Checked by
//! the full eigen-decomposition on a 3 x 3 x 3-cell block, with the default 2 points per cell
//! edge; 1 point per cell (the paper's barycentres) is printed for comparison. The mechanics'
//! internal force for a small random displacement must equal K du (ties K to the code).

use crate::mech_common;

use glam::DVec3;
use hotm::kernel::discretization::Discretization;
use hotm::kernel::mechanics::MechanicsSettings;
use hotm::plan::MechanicalFace;
use mech_common::*;
use nalgebra::DMatrix;

const E: f64 = 200e9;
const NU: f64 = 0.3;

fn stiffness(disc: &Discretization) -> DMatrix<f64> {
    let lambda = E * NU / ((1.0 + NU) * (1.0 - 2.0 * NU));
    let mu = E / (2.0 * (1.0 + NU));
    let n = disc.nodes.position.len();
    let mut k = DMatrix::<f64>::zeros(3 * n, 3 * n);
    let s = &disc.point_supports;
    for p in 0..s.n_rows() {
        let v = disc.points.volume[p];
        for ka in s.row(p) {
            let (a, ga) = (s.node[ka] as usize, s.gradient[ka]);
            for kb in s.row(p) {
                let (b, gb) = (s.node[kb] as usize, s.gradient[kb]);
                let dot = ga[0] * gb[0] + ga[1] * gb[1] + ga[2] * gb[2];
                for i in 0..3 {
                    for j in 0..3 {
                        let mut kij = lambda * ga[i] * gb[j] + mu * ga[j] * gb[i];
                        if i == j {
                            kij += mu * dot;
                        }
                        k[(3 * a + i, 3 * b + j)] += v * kij;
                    }
                }
            }
        }
    }
    k
}

fn zero_modes(
    points_per_edge: u32,
) -> (
    usize,
    usize,
    f64,
    Discretization,
    hotm::plan::Plan,
    hotm::kernel::build::LmeEvaluator,
) {
    let mut plan = box_plan(
        [0.0, 0.0, -0.75e-3],
        [0.75e-3, 0.75e-3, 0.0],
        0.25e-3,
        elastic_material(E, NU, 0.0, 8000.0),
        faces([MechanicalFace::Free; 6]),
    );
    plan.resolution.points_per_cell_edge = Some(points_per_edge);
    let (disc, eval) = discretize(&plan);
    let k = stiffness(&disc);
    let eig = k.clone().symmetric_eigen();
    let max = eig.eigenvalues.iter().cloned().fold(0.0, f64::max);
    let mut sorted: Vec<f64> = eig.eigenvalues.iter().cloned().collect();
    sorted.sort_by(f64::total_cmp);
    let zero = sorted.iter().filter(|&&l| l < 1e-8 * max).count();
    // Ratio of the smallest non-rigid eigenvalue to the largest.
    let gap = sorted[6] / max;
    (zero, disc.points.position.len(), gap, disc, plan, eval)
}

#[test]
fn only_rigid_body_modes_store_no_energy() {
    let (zero1, points1, gap1, ..) = zero_modes(1);
    let (zero2, points2, gap2, disc, plan, eval) = zero_modes(2);
    println!(
        "zero-energy modes: 1 point per cell: {zero1} ({points1} points, 7th eigenvalue / max {gap1:.2e}); \
         2 per edge: {zero2} ({points2} points, 7th / max {gap2:.2e}); 6 are rigid-body modes"
    );
    assert_eq!(
        zero2, 6,
        "spurious zero-energy modes with the default quadrature"
    );
    assert!(
        gap2 > 1e-4,
        "a near-zero-energy mode: 7th eigenvalue / max = {gap2:e}"
    );

    // The mechanics' internal force for a small random displacement is K du.
    let k = stiffness(&disc);
    let mut mech = mechanics(&plan, &disc, &eval, MechanicsSettings::default());
    let mut seed = 7u64;
    let mut rand = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let du: Vec<DVec3> = (0..disc.nodes.position.len())
        .map(|_| DVec3::new(1e-10 * rand(), 1e-10 * rand(), 1e-10 * rand()))
        .collect();
    mech.apply_increments(&du, 1.0).unwrap();
    let flat = nalgebra::DVector::from_iterator(3 * du.len(), du.iter().flat_map(|u| u.to_array()));
    let expected = &k * flat;
    let got = nalgebra::DVector::from_iterator(
        3 * du.len(),
        mech.internal_force_n.iter().flat_map(|f| f.to_array()),
    );
    let error = (&got - &expected).norm() / expected.norm();
    println!("internal force vs K du: relative error {error:.2e}");
    assert!(error < 1e-4);
}
