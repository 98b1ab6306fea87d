//! Evaporation in the heat solver (`kernel::flux::evaporation`, docs/method.md section 13):
//!
//! * a lumped thin plate under a uniform absorbed flux that evaporation and radiation balance
//!   follows the ODE of its energy balance (integrated here by RK4 far finer than hotm's
//!   steps): temperature history, steady temperature and evaporated mass;
//! * Newton converges quadratically on a step that heats the top face past boiling (the
//!   evaporation tangent is in the Jacobian);
//! * the ledger `absorbed = stored + convected + radiated + fixed_faces + evaporated` closes on
//!   a scene with every flux, and evaporation bounds the peak where conduction alone runs far
//!   past boiling.

use crate::common;
use hotm::kernel::flux::gaussian_laser::Laser as Beam;
use hotm::kernel::grid_fixture;
use hotm::kernel::heat::losses::SurfaceLosses;
use hotm::kernel::heat::newton::{HeatSolver, NewtonSettings, StepFailure, StepInput};
use hotm::kernel::material::ThermalMaterial;
use hotm::kernel::parallel::Parallelism;
use hotm::kernel::run::{run_on, NoObserver, Observer, RunOptions, StepView};
use hotm::measure::simulate;
use hotm::plan::*;

/// The evaporation data of the test material: 316L-like (boiling 3090 K, L_v 7.45 MJ/kg,
/// M 55.8 g/mol, recondensed fraction 0.18).
const BOILING_K: f64 = 3090.0;
const LATENT_VAPORIZATION_J_PER_KG: f64 = 7.45e6;
const MOLAR_MASS_KG_PER_MOL: f64 = 0.0558;
const RECONDENSATION: f64 = 0.18;

fn evaporating(mut m: Material) -> Material {
    m.boiling_k = Some(BOILING_K);
    m.latent_heat_vaporization_j_per_kg = Some(LATENT_VAPORIZATION_J_PER_KG);
    m.molar_mass_kg_per_mol = Some(MOLAR_MASS_KG_PER_MOL);
    m.recondensation = RECONDENSATION;
    m
}

/// Evaporated mass flux, kg/(m^2 s), written out here from the literature rather than taken
/// from hotm: Clausius-Clapeyron about the normal boiling point,
/// `p_sat = p0 exp(L_v M / R (1/T_b - 1/T))`, and Hertz-Knudsen-Langmuir with the recondensed
/// fraction `beta_r` (Anisimov 1968; Knight 1979): `m = (1 - beta_r) p_sat sqrt(M / (2 pi R T))`.
fn mass_flux(t: f64) -> f64 {
    let (r, p0) = (8.314_462_618, 101_325.0);
    let m = MOLAR_MASS_KG_PER_MOL;
    let p_sat = p0 * (LATENT_VAPORIZATION_J_PER_KG * m / r * (1.0 / BOILING_K - 1.0 / t)).exp();
    (1.0 - RECONDENSATION) * p_sat * (m / (2.0 * std::f64::consts::PI * r * t)).sqrt()
}

/// The thin plate: 0.1 x 0.1 mm, 50 um thick, rho 7800, cp 800 (solid and liquid), k 1e5
/// W/(m K) so that it is lumped (Biot number of the evaporation's slope under 1e-3), starting
/// liquid at 2000 K, heated on top by a uniform absorbed flux, evaporating and radiating there
/// (emissivity 0.8, ambient 293 K), adiabatic elsewhere.
const PLATE_WIDTH_M: f64 = 0.1e-3;
const PLATE_THICKNESS_M: f64 = 50e-6;
const PLATE_RHO: f64 = 7800.0;
const PLATE_CP: f64 = 800.0;
const PLATE_T0_K: f64 = 2000.0;
const PLATE_FLUX_W_PER_M2: f64 = 1.5e9;
const PLATE_EMISSIVITY: f64 = 0.8;
const PLATE_AMBIENT_K: f64 = 293.0;

fn plate_plan(step_s: f64, end_s: f64) -> Plan {
    let mut plan = common::column_plan(
        PLATE_WIDTH_M,
        PLATE_THICKNESS_M,
        25e-6,
        step_s,
        end_s,
        PLATE_FLUX_W_PER_M2,
    );
    plan.scene = "evaporating thin plate".into();
    plan.materials = vec![evaporating(common::constant_material(
        1e5, PLATE_CP, PLATE_RHO, 1650.0, 1700.0, 2.7e5,
    ))];
    plan.domain.initial_temperature_k = PLATE_T0_K;
    plan.boundaries = common::adiabatic_faces(PLATE_AMBIENT_K);
    plan.boundaries.z_max.thermal.emissivity = PLATE_EMISSIVITY;
    plan.physics.on = vec![
        Operator::Conduction,
        Operator::Laser,
        Operator::Radiation,
        Operator::LatentHeat,
        Operator::Evaporation,
    ];
    plan.time.max_temperature_change_k = 1e6;
    plan
}

/// dT/dt of the lumped plate, K/s: `rho cp d dT/dt = q - L_v m(T) - eps sigma (T^4 - T_amb^4)`.
fn plate_rate(t: f64) -> f64 {
    let sigma = 5.670_374_419e-8;
    let radiated = PLATE_EMISSIVITY * sigma * (t.powi(4) - PLATE_AMBIENT_K.powi(4));
    (PLATE_FLUX_W_PER_M2 - LATENT_VAPORIZATION_J_PER_KG * mass_flux(t) - radiated)
        / (PLATE_RHO * PLATE_CP * PLATE_THICKNESS_M)
}

/// RK4 on `(T, evaporated mass per area)` from `(t, state)` to `t_end` in steps of at most
/// `h_s`.
fn rk4(mut state: (f64, f64), t: f64, t_end: f64, h_s: f64) -> (f64, f64) {
    let n = ((t_end - t) / h_s).ceil().max(1.0) as usize;
    let h = (t_end - t) / n as f64;
    let f = |s: (f64, f64)| (plate_rate(s.0), mass_flux(s.0));
    for _ in 0..n {
        let k1 = f(state);
        let k2 = f((state.0 + 0.5 * h * k1.0, state.1 + 0.5 * h * k1.1));
        let k3 = f((state.0 + 0.5 * h * k2.0, state.1 + 0.5 * h * k2.1));
        let k4 = f((state.0 + h * k3.0, state.1 + h * k3.1));
        state.0 += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        state.1 += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
    state
}

/// The time and the mean nodal temperature after every accepted step.
#[derive(Default)]
struct History(Vec<(f64, f64)>);

impl Observer for History {
    fn on_step(&mut self, view: &StepView) {
        let t = view.temperature_k;
        self.0
            .push((view.time_s, t.iter().sum::<f64>() / t.len() as f64));
    }
}

#[test]
fn thin_plate_follows_the_lumped_evaporation_ode() {
    let end_s = 1e-3;
    // The steady temperature: the root of q = L_v m(T) + eps sigma (T^4 - T_amb^4), bisected.
    let (mut lo, mut hi) = (PLATE_T0_K, 2.0 * BOILING_K);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if plate_rate(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let steady_k = 0.5 * (lo + hi);
    // The reference to 1e-8: RK4 at 1 ns against 0.5 ns.
    let a = rk4((PLATE_T0_K, 0.0), 0.0, end_s, 1e-9);
    let b = rk4((PLATE_T0_K, 0.0), 0.0, end_s, 0.5e-9);
    let reference_error = ((a.0 - b.0) / b.0).abs().max(((a.1 - b.1) / b.1).abs());
    assert!(
        reference_error < 1e-8,
        "RK4 reference error {reference_error:.1e}"
    );
    assert!(
        ((b.0 - steady_k) / steady_k).abs() < 1e-6,
        "1 ms reaches the steady state: {} K vs {steady_k} K",
        b.0
    );
    for theta in [0.5, 1.0] {
        let plan = plate_plan(2e-6, end_s);
        let spec = grid_fixture::spec_for_plan(&plan, 1.3, 2, 2).unwrap();
        let (disc, grid) = grid_fixture::build(&spec);
        let options = RunOptions {
            theta,
            ..common::fixture_options()
        };
        let mut history = History::default();
        let results = run_on(&plan, &disc, &grid, &options, &mut history).unwrap();
        // The history against the reference at hotm's own step ends.
        let (mut state, mut t_prev, mut worst) = ((PLATE_T0_K, 0.0), 0.0, 0.0f64);
        for &(t, plate_k) in &history.0 {
            state = rk4(state, t_prev, t, 1e-9);
            t_prev = t;
            worst = worst.max(((plate_k - state.0) / state.0).abs());
        }
        let (end_k, end_mass) = (*history.0.last().unwrap(), state.1);
        let steady_error = ((end_k.1 - steady_k) / steady_k).abs();
        let mass_ref = end_mass * PLATE_WIDTH_M * PLATE_WIDTH_M;
        let e = results.energy;
        let mass_error = ((e.evaporated_kg - mass_ref) / mass_ref).abs();
        eprintln!(
            "theta {theta}: {} steps, steady {steady_k:.2} K, hotm {:.2} K (error {steady_error:.2e}), history max error {worst:.2e}, evaporated {:.4e} kg vs {mass_ref:.4e} kg (error {mass_error:.2e}), {:.3e} J, balance {:.1e}",
            results.counts.steps, end_k.1, e.evaporated_kg, e.evaporated_j, results.balance_error
        );
        assert!(steady_k > BOILING_K, "the plate boils: {steady_k} K");
        assert!(steady_error < 5e-3, "steady error {steady_error}");
        assert!(worst < 5e-3, "history error {worst}");
        assert!(mass_error < 1e-2, "evaporated mass error {mass_error}");
        assert!(results.balance_error.abs() < 1e-6);
        assert!(
            (e.evaporated_j - LATENT_VAPORIZATION_J_PER_KG * e.evaporated_kg).abs()
                <= 1e-12 * e.evaporated_j
        );
    }
}

/// The relative residual after `iterations` Newton iterations of one step of `dt_s` from a
/// uniform 3000 K plate of k 20 W/(m K) under a uniform 2e10 W/m^2 flux (the top face passes
/// boiling within the step), with the convergence tests switched off.
fn residual_after(iterations: usize, dt_s: f64) -> f64 {
    let mut plan = plate_plan(dt_s, dt_s);
    plan.materials[0].solid.conductivity_w_per_m_k = Table::constant(20.0);
    plan.materials[0].liquid.conductivity_w_per_m_k = Table::constant(20.0);
    let flux = 2e10;
    plan.laser.power_w = flux * std::f64::consts::PI * plan.laser.radius_m.powi(2);
    plan.scan.segments[0].power_w = plan.laser.power_w;
    plan.domain.initial_temperature_k = 3000.0;
    let spec = grid_fixture::spec_for_plan(&plan, 1.3, 2, 2).unwrap();
    let (disc, _) = grid_fixture::build(&spec);
    let t0 = plan.domain.initial_temperature_k;
    let materials = vec![ThermalMaterial::new(&plan.materials[0], t0).unwrap()];
    let losses = SurfaceLosses::build(&plan, &disc);
    assert!(losses.evaporation.is_some());
    let settings = NewtonSettings {
        relative_tolerance: 0.0,
        temperature_tolerance_k: 0.0,
        max_iterations: iterations,
        ..NewtonSettings::default()
    };
    let mut solver = HeatSolver::new(
        &disc,
        materials,
        losses,
        Vec::new(),
        t0,
        None,
        Parallelism::Serial,
        settings,
    );
    let n = solver.n_nodes();
    let temperature = vec![t0; n];
    let mut enthalpy = vec![0.0; n];
    solver.node_enthalpies(&temperature, &mut enthalpy);
    let (mut energy_in, mut weights) = (vec![0.0; n], Vec::new());
    Beam::new(&plan, &disc).deposit(&disc, &plan.scan, 0.0, dt_s, &mut energy_in, &mut weights);
    let (flux_old, mut flux_new) = (vec![0.0; n], vec![0.0; n]);
    let input = StepInput {
        temperature_old_k: &temperature,
        enthalpy_old_j: &enthalpy,
        flux_old_w: &flux_old,
        energy_in_j: &energy_in,
        dt_s,
        theta: 1.0,
    };
    let mut trial = temperature.clone();
    match solver.solve_step(&input, &mut trial, &mut flux_new) {
        Err(StepFailure::NotConverged {
            relative_residual, ..
        }) => relative_residual,
        other => panic!("expected the iteration cap, got {other:?}"),
    }
}

#[test]
fn newton_converges_quadratically_with_evaporation() {
    let dt_s = 2e-6;
    let residuals: Vec<f64> = (1..=6).map(|k| residual_after(k, dt_s)).collect();
    eprintln!("relative residuals after 1..6 iterations: {residuals:?}");
    // Quadratic: each residual is at most a modest constant times the square of the one
    // before, while the residual is above the conjugate-gradient tolerance (1e-3 of the
    // residual, which caps the gain of one iteration at about 1e-3).
    let mut quadratic_steps = 0;
    for w in residuals.windows(2) {
        if w[0] > 1e-6 && w[1] > 1e-12 {
            let order = w[1].ln() / w[0].ln();
            eprintln!("{:.3e} -> {:.3e}: order {order:.2}", w[0], w[1]);
            if w[0] < 0.1 {
                assert!(
                    order > 1.8,
                    "{:.3e} -> {:.3e}: order {order:.2}",
                    w[0],
                    w[1]
                );
                quadratic_steps += 1;
            }
        }
    }
    assert!(
        quadratic_steps >= 1,
        "no step in the quadratic range: {residuals:?}"
    );
    assert!(residuals[5] < 1e-9, "converged: {residuals:?}");
}

/// The ledger scene of `heat_ledger` (every flux, temperature-dependent properties, latent
/// heat) at 400 W on a 50 um spot (absorbed peak intensity 4.1e10 W/m^2): far past boiling by
/// conduction alone.
fn hot_lossy_plan(evaporation: bool) -> Plan {
    let mut plan = common::lossy_plan(20e-6);
    plan.materials[0] = evaporating(plan.materials[0].clone());
    plan.laser.power_w = 400.0;
    for s in &mut plan.scan.segments {
        s.power_w = 400.0;
    }
    if evaporation {
        plan.physics.on.push(Operator::Evaporation);
    }
    plan
}

#[test]
fn ledger_balances_with_evaporation_and_the_peak_is_bounded() {
    let conduction_only = simulate(
        &hot_lossy_plan(false),
        &common::fixture_options(),
        &mut NoObserver,
    );
    let without = match conduction_only {
        Ok(s) => s.peak_temperature_k,
        // Refused at the ceiling (twice boiling): also far past boiling.
        Err(e) => {
            eprintln!("conduction only: {e}");
            2.0 * BOILING_K
        }
    };
    let plan = hot_lossy_plan(true);
    let intensity = 2.0 * plan.laser.absorptivity * plan.laser.power_w
        / (std::f64::consts::PI * plan.laser.radius_m.powi(2));
    let (mut lo, mut hi) = (BOILING_K, 3.0 * BOILING_K);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if LATENT_VAPORIZATION_J_PER_KG * mass_flux(mid) < intensity {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let bound_k = 0.5 * (lo + hi);
    for theta in [1.0, 0.5] {
        let options = RunOptions {
            theta,
            ..common::fixture_options()
        };
        let simulation = simulate(&plan, &options, &mut NoObserver).unwrap();
        let r = &simulation.results;
        let e = r.energy;
        let report = r.evaporation.expect("an evaporation report");
        eprintln!(
            "theta {theta}: absorbed {:.5e} stored {:.5e} convected {:.3e} radiated {:.3e} fixed {:.3e} evaporated {:.3e} J ({:.3e} kg), balance {:.2e}, steps {} rejected {} (evaporation {}), peak {:.0} K (surface {:.0} K, recoil {:.3e} Pa), conduction only {without:.0} K",
            e.absorbed_j, e.stored_j, e.convected_j, e.radiated_j, e.fixed_faces_j, e.evaporated_j, e.evaporated_kg, r.balance_error, r.counts.steps, r.counts.rejected_steps, r.counts.rejected_evaporation_change, simulation.peak_temperature_k, report.peak_surface_temperature_k, report.peak_recoil_pressure_pa
        );
        assert!(r.balance_error.abs() < 1e-6, "balance {}", r.balance_error);
        assert!(
            e.evaporated_j > 0.01 * e.absorbed_j,
            "evaporation matters here"
        );
        assert!(e.convected_j > 0.0 && e.radiated_j > 0.0 && e.fixed_faces_j > 0.0);
        assert!(
            without > 1.5 * BOILING_K,
            "conduction alone runs past boiling"
        );
        // A surface point is hottest when the flux it absorbs, at most the beam's peak
        // intensity, no longer exceeds what evaporation and conduction carry away: below T*
        // with L_v m(T*) = 2 A P / (pi r^2) (4432 K here). The margins are the resolution's
        // (20 um nodes under a 50 um spot): surface points 5 %, nodes 10 %.
        assert!(
            report.peak_surface_temperature_k > BOILING_K
                && report.peak_surface_temperature_k < 1.05 * bound_k,
            "surface peak {} K, bound {bound_k} K",
            report.peak_surface_temperature_k
        );
        assert!(
            simulation.peak_temperature_k < 1.1 * bound_k,
            "peak {} K, bound {bound_k} K",
            simulation.peak_temperature_k
        );
        let recoil = 0.54 * mass_flux(report.peak_surface_temperature_k)
            / ((1.0 - RECONDENSATION)
                * (MOLAR_MASS_KG_PER_MOL
                    / (2.0
                        * std::f64::consts::PI
                        * 8.314_462_618
                        * report.peak_surface_temperature_k))
                    .sqrt());
        assert!((report.peak_recoil_pressure_pa - recoil).abs() < 1e-9 * recoil);
    }
}
