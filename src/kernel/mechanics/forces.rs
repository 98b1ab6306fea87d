//! Nodal sums over the material points (HOTM.md section 3; paper eqs 12, 15):
//!
//! ```text
//! m_a     = sum_p N_a(x_p) m_p                  lumped (inertial) mass, kg
//! f_int_a = sum_p sigma_p grad N_a(x_p) v_p     internal force, N (sigma in Pa, v_p in m^3)
//! ```
//!
//! Gathered node by node through the inverse support table (`build::NodeEntries`), so each
//! node's sum is taken in a fixed order: serial and rayon give bit-identical results and no
//! atomics are needed.

use super::tensor::Mat3;
use crate::kernel::build::NodeEntries;
use crate::kernel::discretization::Supports;
use crate::kernel::heat::parallel::{fill_with, Parallelism};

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
    out: &mut [[f64; 3]],
) {
    fill_with(par, out, |a| {
        let mut f = [0.0; 3];
        for e in entries.offsets[a] as usize..entries.offsets[a + 1] as usize {
            let g = supports.gradient[entries.entry[e] as usize];
            let s = &stress_volume[entries.point[e] as usize];
            for (i, fi) in f.iter_mut().enumerate() {
                *fi += s[(i, 0)] * g[0] + s[(i, 1)] * g[1] + s[(i, 2)] * g[2];
            }
        }
        f
    });
}
