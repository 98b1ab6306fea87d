//! The liquid of `kernel::mechanics` (HOTM.md section 5) against analytic references:
//! * a liquid block compressed by a pressure P on one face (rollers elsewhere) settles at the
//!   Murnaghan-Tait state: mean pressure P and volume ratio J = (1 + gamma P / C)^(-1/gamma)
//!   (p = (C/gamma)(J^-gamma - 1) inverted), both within 1 %;
//! * a shear wave v_y = V cos(k x) in a viscous liquid decays as exp(-nu k^2 t), nu = eta / rho
//!   (the linear Stokes / diffusion solution, e.g. Landau & Lifshitz, Fluid Mechanics, s. 24),
//!   the measured rate within 5 %.

use crate::mech_common;

use glam::DVec3;
use hotm::kernel::mechanics::{ExternalLoads, MechanicsSettings};
use hotm::plan::MechanicalFace::{Free, Roller};
use mech_common::*;

#[test]
fn compressed_liquid_follows_the_tait_law() {
    let (rho, c_pa, gamma) = (7600.0, 7e7, 7.0);
    let plan = box_plan(
        [0.0, 0.0, -1e-3],
        [1e-3, 1e-3, 0.0],
        0.25e-3,
        liquid_material(rho, c_pa, gamma, 7e-3),
        faces([Roller, Free, Roller, Roller, Roller, Roller]),
    );
    let (disc, eval) = discretize(&plan);
    let pressure = 5e6;
    let mut loads = ExternalLoads::default();
    loads.face_traction_pa[1] = DVec3::new(-pressure, 0.0, 0.0); // pushes the x = L face inwards
    let sound = (c_pa / rho).sqrt();
    let omega = std::f64::consts::PI * sound / (2.0 * 1e-3);
    let mut mech = mechanics(
        &plan,
        &disc,
        &eval,
        MechanicsSettings {
            loads,
            damping_per_s: 2.0 * omega,
            ..Default::default()
        },
    );
    let period = 4.0 * 1e-3 / sound;
    mech.advance(40.0 * period).unwrap();
    let v0: f64 = disc.points.volume.iter().sum();
    let v: f64 = mech.points.iter().map(|p| p.volume_m3).sum();
    let j = v / v0;
    let mean_p: f64 = (0..mech.points.len())
        .map(|p| mech.point_pressure(p) * mech.points[p].volume_m3)
        .sum::<f64>()
        / v;
    let j_tait = (1.0 + gamma * pressure / c_pa).powf(-1.0 / gamma);
    let p_tait = c_pa / gamma * (j.powf(-gamma) - 1.0);
    let (e_j, e_p) = (
        (j - j_tait).abs() / (1.0 - j_tait),
        (mean_p - pressure).abs() / pressure,
    );
    println!(
        "Tait: J = {j:.6} vs {j_tait:.6} (error {:.2} % of the change), mean p = {mean_p:.4e} Pa vs {pressure:.4e} (error {:.2} %); p_tait(J) = {p_tait:.4e}; {} substeps",
        100.0 * e_j,
        100.0 * e_p,
        mech.report.substeps
    );
    assert!(e_j < 0.01 && e_p < 0.01);
}

#[test]
fn viscous_shear_wave_decays_at_the_analytic_rate() {
    let (rho, eta) = (1000.0, 1000.0);
    // One full wavelength along x, v_y = V cos(2 pi x / L). A finite strip with free faces is
    // not the 1D problem (its y faces must be shear free, so it bends and rotates: seen in an
    // earlier version of this test); holding v_x and v_z at every node leaves exactly the
    // plane shear flow of the unbounded liquid, rho dv_y/dt = eta d2v_y/dx2.
    let length = 2e-3;
    let plan = box_plan(
        [0.0, 0.0, -0.2e-3],
        [length, 0.2e-3, 0.0],
        0.1e-3,
        liquid_material(rho, 4e9, 7.0, eta),
        faces([Free, Free, Free, Free, Roller, Roller]),
    );
    let (disc, eval) = discretize(&plan);
    let mut mech = mechanics(&plan, &disc, &eval, MechanicsSettings::default());
    for held in mech.held.iter_mut() {
        held[0] = true;
        held[2] = true;
    }
    let k = 2.0 * std::f64::consts::PI / length;
    let mode: Vec<f64> = mech
        .reference_node_m
        .iter()
        .map(|x| (k * x[0]).cos())
        .collect();
    for (a, m) in mode.iter().enumerate() {
        mech.velocity_m_per_s[a][1] = *m;
    }
    let amplitude = |mech: &hotm::kernel::mechanics::Mechanics| {
        let (mut num, mut den) = (0.0, 0.0);
        for (a, m) in mode.iter().enumerate() {
            num += mech.node_mass_kg[a] * mech.full_step_velocity(a)[1] * m;
            den += mech.node_mass_kg[a] * m * m;
        }
        num / den
    };
    let rate = eta / rho * k * k;
    let tau = 1.0 / rate;
    let mut samples = Vec::new();
    for target in [0.25 * tau, 1.5 * tau] {
        mech.advance(target - mech.time_s).unwrap();
        samples.push((mech.time_s, amplitude(&mech)));
    }
    let measured = (samples[0].1 / samples[1].1).ln() / (samples[1].0 - samples[0].0);
    let error = (measured - rate).abs() / rate;
    println!(
        "viscous decay: rate {measured:.4e} 1/s vs nu k^2 = {rate:.4e} 1/s, error {:.2} % ({} substeps)",
        100.0 * error,
        mech.report.substeps
    );
    assert!(error < 0.05);
}
