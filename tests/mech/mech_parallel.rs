//! The substep's parallel point pass (`mechanics::sweep`) and its incremental bookkeeping on a
//! small plate heated through the mushy range, with mass scaling, artificial viscosity and
//! frequent LME re-solves (a low re-solve fraction):
//! * serial and rayon runs give bit-identical nodes, velocities, masses, forces and stresses;
//! * the lumped masses kept incrementally (inertia factors recomputed only next to points whose
//!   melt fraction changed, base masses only on re-solve) equal a from-scratch evaluation of
//!   m_a = f_a sum_p N_a m_p, f_a = max_p (1 + (s - 1)(1 - alpha_p)), to the bit.

use crate::mech_common;

use hotm::kernel::mechanics::{MassScaling, Mechanics, MechanicsSettings};
use hotm::kernel::parallel::Parallelism;
use hotm::plan::MechanicalFace::{Fixed, Free};
use mech_common::*;

const MASS_FACTOR: f64 = 10.0;

/// A plate fixed at its bottom whose material melts between 450 and 650 K.
fn plate_plan() -> hotm::plan::Plan {
    let mut material = elastic_material(200e9, 0.3, 1.5e-5, 8000.0);
    material.solidus_k = 450.0;
    material.liquidus_k = 650.0;
    box_plan(
        [0.0, 0.0, -0.2e-3],
        [0.3e-3, 0.3e-3, 0.0],
        50e-6,
        material,
        faces([Free, Free, Free, Free, Fixed, Free]),
    )
}

/// Mass scaling, frequent re-solves and artificial viscosity: every cached path is exercised.
fn settings(parallelism: Parallelism) -> MechanicsSettings {
    MechanicsSettings {
        mass_scaling: MassScaling::Factor {
            factor: MASS_FACTOR,
        },
        reconnect_fraction: 0.002,
        artificial_viscosity: 0.1,
        parallelism,
        ..Default::default()
    }
}

fn heated(parallelism: Parallelism) -> Mechanics {
    let plan = plate_plan();
    let (disc, eval) = discretize(&plan);
    let settings = settings(parallelism);
    let mut mech = mechanics(&plan, &disc, &eval, settings);
    // Three "thermal steps" heating a spot at the top centre to 300 + 150, 300, 450 K peaks.
    for peak_k in [150.0, 300.0, 450.0] {
        let nodal: Vec<f64> = disc
            .nodes
            .position
            .iter()
            .map(|x| {
                let r2 = (x[0] - 0.15e-3).powi(2) + (x[1] - 0.15e-3).powi(2) + x[2] * x[2];
                300.0 + peak_k * (-r2 / (0.1e-3f64).powi(2)).exp()
            })
            .collect();
        mech.ramp_nodal_temperatures(&nodal, 1e-7);
        mech.advance(1e-7).expect("substeps");
        mech.set_nodal_temperatures(&nodal).expect("temperatures");
    }
    mech
}

fn expected_masses(mech: &Mechanics) -> Vec<f64> {
    let n = mech.node_mass_kg.len();
    let s = &mech.supports;
    let mut base = vec![0.0; n];
    let mut factor = vec![1.0_f64; n];
    for (p, point) in mech.points.iter().enumerate() {
        for k in s.row(p) {
            let a = s.node[k] as usize;
            base[a] += s.value[k] * point.mass_kg;
            factor[a] = factor[a].max(1.0 + (MASS_FACTOR - 1.0) * (1.0 - point.melt_fraction));
        }
    }
    (0..n).map(|a| base[a] * factor[a]).collect()
}

#[test]
fn serial_and_rayon_agree_to_the_bit_and_masses_match_a_fresh_sum() {
    let serial = heated(Parallelism::Serial);
    let rayon = heated(Parallelism::Rayon);
    let report = &serial.report;
    let melted = serial
        .points
        .iter()
        .filter(|p| p.melt_fraction > 0.0)
        .count();
    println!(
        "{} points, {} substeps, {} re-solve events ({} points), {} points partly molten",
        serial.points.len(),
        report.substeps,
        report.reconnections,
        report.resolved_points,
        melted
    );
    // The run exercises what it is meant to: many substeps, re-solves, melting.
    assert!(serial.points.len() > 1000 && report.substeps > 20);
    assert!(report.reconnections > 0 && melted > 0);
    assert_eq!(serial.report.substeps, rayon.report.substeps);
    assert_eq!(serial.report.resolved_points, rayon.report.resolved_points);
    assert_eq!(serial.node_position_m, rayon.node_position_m);
    assert_eq!(serial.velocity_m_per_s, rayon.velocity_m_per_s);
    assert_eq!(serial.node_mass_kg, rayon.node_mass_kg);
    assert_eq!(serial.internal_force_n, rayon.internal_force_n);
    assert_eq!(serial.supports.gradient, rayon.supports.gradient);
    assert!(serial
        .points
        .iter()
        .zip(&rayon.points)
        .all(|(a, b)| a.stress_pa == b.stress_pa && a.position_m == b.position_m));
    assert_eq!(
        serial.internal_work_j.to_bits(),
        rayon.internal_work_j.to_bits()
    );
    // After the last refresh; every substep is checked in the next test.
    assert_eq!(serial.node_mass_kg, expected_masses(&serial));
}

#[test]
fn masses_kept_incrementally_match_a_fresh_sum() {
    let plan = plate_plan();
    let (disc, eval) = discretize(&plan);
    let settings = settings(Parallelism::default());
    let mut mech = mechanics(&plan, &disc, &eval, settings);
    let nodal: Vec<f64> = disc
        .nodes
        .position
        .iter()
        .map(|x| 300.0 + 400.0 * (-(x[0] - 0.15e-3).powi(2) / 1e-8).exp())
        .collect();
    let duration_s = 3e-7;
    mech.ramp_nodal_temperatures(&nodal, duration_s);
    let mut checked = 0;
    while mech.time_s < duration_s * (1.0 - 1e-9) {
        let (dt, _) = mech.stable_step();
        let dt = dt.min(duration_s - mech.time_s);
        let before: Vec<f64> = mech.points.iter().map(|p| p.melt_fraction).collect();
        mech.substep(dt).expect("substep");
        let changed = mech
            .points
            .iter()
            .zip(&before)
            .any(|(p, b)| p.melt_fraction != *b);
        assert_eq!(
            mech.node_mass_kg,
            expected_masses(&mech),
            "after substep {}",
            mech.report.substeps
        );
        checked += changed as usize;
    }
    println!(
        "{checked} of {} substeps changed melt fractions, {} re-solve events",
        mech.report.substeps, mech.report.reconnections
    );
    assert!(checked > 10 && mech.report.reconnections > 0);
}
