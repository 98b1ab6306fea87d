//! The mechanics inside `kernel::run` (staggered with heat) on a small heated plate, and the
//! diagnostics of a failing point:
//! * with mechanics on, the run completes, reports the mechanics (substeps, mass scaling,
//!   energies, surface rise > 0 under heating, mass conserved to round-off), and with heat
//!   kept on the reference configuration (one way, `heat_on_current_configuration = false`)
//!   the heat result is bit-identical to the same plan without mechanics (the two-way
//!   coupling is tested in `tests/mech/mech_coupling.rs`);
//! * an inverted point is an error naming the point, its position, the time and the cause.

use crate::mech_common;

use glam::DVec3;
use hotm::kernel::mechanics::MechanicsSettings;
use hotm::kernel::run::{run, DiscretizationChoice, NoObserver, RunOptions};
use hotm::plan::MechanicalFace::{Fixed, Free};
use hotm::plan::*;
use mech_common::*;

fn heated_plate(mechanics: bool) -> Plan {
    let mut plan = box_plan(
        [0.0, 0.0, -0.3e-3],
        [0.6e-3, 0.3e-3, 0.0],
        50e-6,
        elastic_material(200e9, 0.3, 1.5e-5, 8000.0),
        faces([Free, Free, Free, Free, Fixed, Free]),
    );
    let end = 0.2e-3;
    plan.laser = Laser {
        power_w: 60.0,
        radius_m: 100e-6,
        absorptivity: 0.3,
        profile: Profile::Gaussian,
    };
    plan.scan = Scan {
        segments: vec![Segment {
            from: [0.2e-3, 0.15e-3, 0.0],
            to: [0.4e-3, 0.15e-3, 0.0],
            start_s: 0.0,
            end_s: end,
            power_w: 60.0,
            laser_on: true,
        }],
        end_s: end,
        laser_on_length_m: 0.2e-3,
        region_outlines_m: vec![],
    };
    plan.time.end_s = end;
    plan.physics.on = vec![Operator::Conduction, Operator::Laser];
    if mechanics {
        plan.physics.on.push(Operator::Mechanics);
    }
    plan
}

#[test]
fn staggered_run_reports_mechanics_and_keeps_heat_identical() {
    let mut options = RunOptions {
        discretization: DiscretizationChoice::Lme,
        ..Default::default()
    };
    options.mechanics.heat_on_current_configuration = false;
    let with = run(&heated_plate(true), &options, &mut NoObserver).expect("run with mechanics");
    let without = run(&heated_plate(false), &options, &mut NoObserver).expect("thermal run");
    let m = with.mechanics.as_ref().expect("mechanics report");
    println!(
        "heated plate: {} thermal steps, {} substeps, mass scaling {:.0}, rise {:.3e} m, von Mises {:.3e} Pa, KE/IE {:.2e}, mass error {:.1e}; wall {:.2} s with, {:.2} s without",
        with.counts.steps,
        m.substeps,
        m.mass_scaling_factor,
        m.max_surface_rise_m,
        m.max_von_mises_pa,
        m.kinetic_to_internal_ratio,
        m.mass_error,
        with.timings.total_s,
        without.timings.total_s
    );
    assert!(without.mechanics.is_none() && without.displacement_m.is_empty());
    assert_eq!(with.temperature_k, without.temperature_k);
    assert!(m.substeps > with.counts.steps);
    assert!(m.max_surface_rise_m > 0.0 && m.max_von_mises_pa > 0.0);
    assert!(m.mass_error < 1e-13);
    assert!(m.mass_scaling_factor > 1.0);
}

#[test]
fn an_inverted_point_is_reported_with_point_time_and_cause() {
    let plan = heated_plate(true);
    let (disc, eval) = discretize(&plan);
    let mut mech = mechanics(&plan, &disc, &eval, MechanicsSettings::default());
    // u = -2 X: every point is turned inside out (F = -I, det dF = -1).
    let du: Vec<DVec3> = mech.reference_node_m.iter().map(|x| -2.0 * *x).collect();
    let err = mech.apply_increments(&du, 1e-9).unwrap_err();
    let text = err.to_string();
    println!("{text}");
    assert_eq!(err.point, 0);
    assert!(
        text.contains("material point 0") && text.contains("inverted") && text.contains("t = ")
    );
}
