//! Nodal sums over the material points (docs/method.md section 3; paper eqs 12, 15):
//!
//! ```text
//! m_a     = sum_p N_a(x_p) m_p                  lumped (inertial) mass, kg
//! f_int_a = sum_p sigma_p grad N_a(x_p) v_p     internal force, N (sigma in Pa, v_p in m^3)
//! ```
//!
//! Gathered node by node through the inverse support table (`build::NodeEntries`), so each
//! node's sum is taken in a fixed order: serial and rayon give bit-identical results and no
//! atomics are needed. The substep splits the force sum in two (`row_forces`, written by each
//! point into its own rows while its gradients are in cache, then `gather_forces`): the same
//! terms added in the same order as `internal_forces`, so bit-identical to it.

use super::tensor::{mat_vec, Mat3};
use crate::kernel::build::NodeEntries;
use crate::kernel::discretization::Supports;
use crate::kernel::parallel::{fill_with, Parallelism};
use glam::DVec3;

/// `out[a] = sum_p N_a(x_p) mass[p]`, kg.
pub fn lumped_mass(
    par: Parallelism,
    supports: &Supports,
    entries: &NodeEntries,
    point_mass_kg: &[f64],
    out: &mut [f64],
) {
    fill_with(par, out, |a| {
        let mut m = 0.0;
        for e in entries.offsets[a] as usize..entries.offsets[a + 1] as usize {
            m += supports.value[entries.entry[e] as usize]
                * point_mass_kg[entries.point[e] as usize];
        }
        m
    });
}

/// `out[a] = sum_p (sigma_p v_p) grad N_a(x_p)`, N, from `stress_volume[p] = sigma_p v_p`
/// (Pa m^3).
pub fn internal_forces(
    par: Parallelism,
    supports: &Supports,
    entries: &NodeEntries,
    stress_volume: &[Mat3],
    out: &mut [DVec3],
) {
    fill_with(par, out, |a| {
        let mut f = DVec3::ZERO;
        for e in entries.offsets[a] as usize..entries.offsets[a + 1] as usize {
            let g = supports.gradient[entries.entry[e] as usize];
            f += mat_vec(&stress_volume[entries.point[e] as usize], g);
        }
        f
    });
}

/// The force terms of one point's row, `out[k] = S grad N_k` with `S = sigma_p v_p` (Pa m^3),
/// N: the summands of `internal_forces`, evaluated the same way.
pub fn row_forces(stress_volume: &Mat3, gradient: &[DVec3], out: &mut [DVec3]) {
    for (o, &g) in out.iter_mut().zip(gradient) {
        *o = mat_vec(stress_volume, g);
    }
}

/// `out[a] = sum of node a's entry terms` (`row_forces`, indexed like `Supports`), N.
pub fn gather_forces(
    par: Parallelism,
    entries: &NodeEntries,
    entry_force_n: &[DVec3],
    out: &mut [DVec3],
) {
    fill_with(par, out, |a| {
        let mut f = DVec3::ZERO;
        for e in entries.offsets[a] as usize..entries.offsets[a + 1] as usize {
            f += entry_force_n[entries.entry[e] as usize];
        }
        f
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::build::node_entries;

    /// The split sum (row terms, then the gather) equals the direct gather bit for bit.
    #[test]
    fn row_terms_and_gather_equal_the_direct_sum() {
        // 3 points over 4 nodes, rows of different lengths, values from a fixed recurrence.
        let mut x = 0.37_f64;
        let mut next = || {
            x = (x * 3.7 + 0.11).fract();
            x - 0.5
        };
        let node = vec![0, 1, 3, 1, 2, 0, 2, 3, 1];
        let offsets = vec![0, 3, 5, 9];
        let gradient: Vec<DVec3> = node
            .iter()
            .map(|_| DVec3::new(next(), next(), next()))
            .collect();
        let supports = Supports {
            offsets,
            value: vec![0.0; node.len()],
            node,
            gradient,
        };
        let entries = node_entries(&supports, 4);
        let sv: Vec<Mat3> = (0..3).map(|_| Mat3::from_fn(|_, _| 1e9 * next())).collect();
        let mut direct = vec![DVec3::ZERO; 4];
        internal_forces(Parallelism::Serial, &supports, &entries, &sv, &mut direct);
        let mut terms = vec![DVec3::ZERO; supports.node.len()];
        for (p, s) in sv.iter().enumerate() {
            let r = supports.row(p);
            row_forces(s, &supports.gradient[r.clone()], &mut terms[r]);
        }
        let mut split = vec![DVec3::ZERO; 4];
        gather_forces(Parallelism::Rayon, &entries, &terms, &mut split);
        assert_eq!(direct, split);
        assert!(direct.iter().any(|f| f.abs().max_element() > 0.0));
    }
}
