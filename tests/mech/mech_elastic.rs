//! The thermoelastic solid of `kernel::mechanics` against analytic references (HOTM.md
//! section 7), on the LME discretization:
//! * free thermal expansion of a uniformly heated, unconstrained block: dV/V = (1 + a dT)^3 - 1
//!   (exact for a stress-free uniform expansion) within 0.5 %;
//! * a step pressure wave in a laterally constrained bar (rollers on the sides, uniaxial
//!   strain) travels at the dilatational speed c = sqrt((K + 4/3 G) / rho) within 2 %
//!   (e.g. Graff, Wave Motion in Elastic Solids, 1975, ch. 2 and 5);
//! * a free elastic vibration conserves kinetic + stored energy within 0.5 % over 100 periods
//!   (central differences are symplectic; the model has a stored energy).

use crate::mech_common;

use glam::DVec3;
use hotm::kernel::mechanics::{ExternalLoads, MechanicsSettings};
use hotm::plan::MechanicalFace::{Free, Roller};
use mech_common::*;

const E: f64 = 200e9;
const NU: f64 = 0.3;
const RHO: f64 = 8000.0;

fn dilatational_speed() -> f64 {
    let k = E / (3.0 * (1.0 - 2.0 * NU));
    let g = E / (2.0 * (1.0 + NU));
    ((k + 4.0 / 3.0 * g) / RHO).sqrt()
}

#[test]
fn free_thermal_expansion_matches_the_cubic_law() {
    let alpha = 1.5e-5;
    let dt_k = 500.0;
    let plan = box_plan(
        [0.0, 0.0, -1e-3],
        [1e-3, 1e-3, 0.0],
        0.25e-3,
        elastic_material(E, NU, alpha, RHO),
        faces([Free; 6]),
    );
    let (disc, eval) = discretize(&plan);
    // Mass-proportional damping near critical for the block's lowest breathing mode
    // (omega ~ pi c / L), so the dynamics settle on the static expanded state.
    let omega = std::f64::consts::PI * dilatational_speed() / 1e-3;
    let mut mech = mechanics(
        &plan,
        &disc,
        &eval,
        MechanicsSettings {
            damping_per_s: 2.0 * omega,
            ..Default::default()
        },
    );
    let temps = vec![300.0 + dt_k; disc.points.position.len()];
    mech.set_point_temperatures(&temps).unwrap();
    let period = 2.0 * 1e-3 / dilatational_speed();
    let steps = mech.advance(30.0 * period).unwrap();
    let v0: f64 = disc.points.volume.iter().sum();
    let v: f64 = mech.points.iter().map(|p| p.volume_m3).sum();
    let measured = v / v0 - 1.0;
    let expected = (1.0 + alpha * dt_k).powi(3) - 1.0;
    let error = (measured - expected).abs() / expected;
    println!("free expansion: dV/V = {measured:.6e}, (1 + a dT)^3 - 1 = {expected:.6e}, error {:.3} % ({steps} substeps)", 100.0 * error);
    assert!(error < 0.005);
}

#[test]
fn pressure_wave_travels_at_the_dilatational_speed() {
    let length = 6e-3;
    let h = 0.1e-3;
    let plan = box_plan(
        [0.0, 0.0, -0.3e-3],
        [length, 0.3e-3, 0.0],
        h,
        elastic_material(E, NU, 0.0, RHO),
        faces([Free, Free, Roller, Roller, Roller, Roller]),
    );
    let (disc, eval) = discretize(&plan);
    let pressure = 1e6;
    let mut loads = ExternalLoads::default();
    loads.face_traction_pa[0] = DVec3::new(pressure, 0.0, 0.0); // pushes into the bar at x = 0
    let mut mech = mechanics(
        &plan,
        &disc,
        &eval,
        MechanicsSettings {
            loads,
            ..Default::default()
        },
    );
    let c = dilatational_speed();
    let plateau = pressure / (RHO * c);
    let stations = [2e-3, 4e-3];
    let mut arrival = [None, None];
    let mut previous = [0.0, 0.0];
    let mut t_prev = 0.0;
    while mech.time_s < 1.2 * stations[1] / c {
        let (dt, _) = mech.stable_step();
        mech.substep(dt).unwrap();
        for s in 0..2 {
            let v = plane_velocity(&mech, stations[s], 0);
            if arrival[s].is_none() && v >= 0.5 * plateau {
                // Linear interpolation of the half-plateau crossing.
                let w = (0.5 * plateau - previous[s]) / (v - previous[s]);
                arrival[s] = Some(t_prev + w * (mech.time_s - t_prev));
            }
            previous[s] = v;
        }
        t_prev = mech.time_s;
    }
    let (t1, t2) = (
        arrival[0].expect("wave reached 2 mm"),
        arrival[1].expect("wave reached 4 mm"),
    );
    let speed = (stations[1] - stations[0]) / (t2 - t1);
    let error = (speed - c).abs() / c;
    println!(
        "wave: arrivals {t1:.4e} s, {t2:.4e} s; speed {speed:.1} m/s vs sqrt((K + 4G/3)/rho) = {c:.1} m/s, error {:.2} % ({} substeps)",
        100.0 * error,
        mech.report.substeps
    );
    assert!(error < 0.02);
}

#[test]
fn free_vibration_conserves_energy_over_100_periods() {
    let length = 2e-3;
    let plan = box_plan(
        [0.0, 0.0, -0.3e-3],
        [length, 0.3e-3, 0.0],
        0.1e-3,
        elastic_material(E, NU, 0.0, RHO),
        faces([Free, Free, Roller, Roller, Roller, Roller]),
    );
    let (disc, eval) = discretize(&plan);
    let mut mech = mechanics(&plan, &disc, &eval, MechanicsSettings::default());
    // The free-free bar's fundamental mode, u ~ cos(pi x / L), started with its velocity.
    for a in 0..mech.reference_node_m.len() {
        let x = mech.reference_node_m[a][0];
        mech.velocity_m_per_s[a][0] = (std::f64::consts::PI * x / length).cos();
    }
    let e0 = mech.kinetic_energy() + mech.stored_energy();
    let period = 2.0 * length / dilatational_speed();
    let end = 100.0 * period;
    let mut worst: f64 = 0.0;
    let mut largest_stored: f64 = 0.0;
    let mut k = 0;
    while mech.time_s < end {
        let (dt, _) = mech.stable_step();
        mech.substep(dt.min(end - mech.time_s + 1e-15)).unwrap();
        k += 1;
        if k % 25 == 0 || mech.time_s >= end {
            let stored = mech.stored_energy();
            largest_stored = largest_stored.max(stored);
            let e = mech.kinetic_energy() + stored;
            worst = worst.max((e - e0).abs() / e0);
        }
    }
    println!(
        "vibration: {} substeps over 100 periods, max |E - E0| / E0 = {:.3e}, largest stored / E0 = {:.3}",
        mech.report.substeps,
        worst,
        largest_stored / e0
    );
    // The energy really went back and forth between kinetic and stored.
    assert!(largest_stored > 0.9 * e0);
    assert!(worst < 0.005);
}
