//! The two retry paths of the time stepper that the stress suite never reached
//! (`docs/stress.md`, "Three rejection paths are untested"): a step Newton cannot solve, and a
//! step that takes a node below 0 K, each cut in half, retried and counted by cause, through
//! real runs of `kernel::run` on the Eagar-Tsai scene of `tests/common`; and the same causes
//! when the step cannot be cut below `min_step_s`, which must end in a numerical error with
//! what, where, when and what to try (no panic, no NaN).
//!
//! The runs use the Q1 grid fixture (`common::fixture_options`): the stepper's retry logic is
//! the same for every discretization, and these cases were tuned on the fixture (on the LME
//! discretization at the kernel's default gamma the 1 ms Crank-Nicolson step does not swing
//! below 0 K and 4 Newton iterations suffice, so the paths would not be reached).

use crate::common;
use hotm::kernel::heat::newton::NewtonSettings;
use hotm::kernel::run::{run, KernelError, Observer, RunOptions, RunResults, StepView};
use hotm::measure::{simulate, Simulation};
use hotm::plan::{MeltPoolOutput, Operator, Plan};

/// Accepted step sizes and the lowest temperature ever accepted.
#[derive(Default)]
struct Steps {
    dts_s: Vec<f64>,
    min_temperature_k: f64,
}

impl Steps {
    fn record_lowest(&mut self, view: &StepView) {
        let low = view
            .temperature_k
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        self.min_temperature_k = self.min_temperature_k.min(low);
    }
}

impl Observer for Steps {
    fn on_start(&mut self, view: &StepView) {
        self.min_temperature_k = f64::INFINITY;
        self.record_lowest(view);
    }

    fn on_step(&mut self, view: &StepView) {
        self.dts_s.push(view.dt_s);
        self.record_lowest(view);
    }
}

fn run_recording(plan: &Plan, options: &RunOptions) -> (Simulation, Steps) {
    let mut steps = Steps::default();
    let results = simulate(plan, options, &mut steps).expect("the run finishes");
    (results, steps)
}

/// Relative difference of `a` from the reference `b`.
fn relative(a: f64, b: f64) -> f64 {
    (a - b) / b
}

/// Peak temperature and melt-pool length, width, depth of `a` against `b`, each within
/// `tolerance` (relative).
fn assert_close(what: &str, a: &Simulation, b: &Simulation, tolerance: f64) {
    let (pa, pb) = (a.melt_pool.as_ref().unwrap(), b.melt_pool.as_ref().unwrap());
    let errors = [
        ("peak", relative(a.peak_temperature_k, b.peak_temperature_k)),
        ("length", relative(pa.length_m, pb.length_m)),
        ("width", relative(pa.width_m, pb.width_m)),
        ("depth", relative(pa.depth_m, pb.depth_m)),
    ];
    eprintln!("{what}: {errors:?}");
    for (name, error) in errors {
        assert!(
            error.abs() <= tolerance,
            "{what}: {name} off by {error:+.4}"
        );
    }
}

/// The Eagar-Tsai scene with IN625's latent heat, 2.9e5 J/kg, released over a 1 K mushy
/// range at 1563-1564 K: the capacity jumps from 600 to 2.9e5 J/(kg K), which is what makes
/// Newton work hard. The melt pool is measured at the middle of the mushy range.
fn latent_heat_plan() -> Plan {
    let mut plan = common::eagar_tsai_plan(40e-6, 0.5);
    plan.materials[0] = common::constant_material(20.0, 600.0, 8440.0, 1563.0, 1564.0, 2.9e5);
    plan.physics.on.push(Operator::LatentHeat);
    plan.outputs.melt_pool = Some(MeltPoolOutput { isotherm_k: 1563.5 });
    plan.outputs.cooling_rate = None;
    plan
}

/// Backward Euler (forced huge steps, as `RunOptions::theta` advises) with Newton allowed
/// only `max_iterations`.
fn backward_euler(max_iterations: usize) -> RunOptions {
    RunOptions {
        theta: 1.0,
        newton: NewtonSettings {
            max_iterations,
            ..Default::default()
        },
        ..common::fixture_options()
    }
}

#[test]
fn a_step_newton_cannot_solve_is_cut_and_retried() {
    // A forced 100 us step (0.47 spot radii of travel) with Newton limited to 4 iterations:
    // steps that take nodes across the mushy range need more, shorter ones fewer (measured:
    // 59 steps, 21 of the attempts failed).
    let mut plan = latent_heat_plan();
    plan.time.fixed_step_s = Some(1e-4);
    let (cut_run, steps) = run_recording(&plan, &backward_euler(4));
    let (cut, c) = (&cut_run.results, &cut_run.results.counts);
    assert!(c.rejected_newton > 0, "no Newton failure: {c:?}");
    assert_eq!(c.rejected_temperature_change, 0);
    assert_eq!(c.rejected_negative_temperature, 0);
    assert_eq!(c.rejected_steps, c.rejected_newton);
    // A failed attempt is retried at half the step or less: some accepted step (not counting
    // the last, which lands on the end time) is at most half the forced one; none is longer.
    let n = steps.dts_s.len();
    assert!(
        steps.dts_s[..n - 1]
            .iter()
            .any(|&dt| dt <= 0.5e-3 * (1.0 + 1e-12)),
        "{:?}",
        steps.dts_s
    );
    assert!(steps.dts_s.iter().all(|&dt| dt <= 1e-3 * (1.0 + 1e-12)));
    assert_eq!(cut.end_time_s, plan.time.end_s);
    assert!(cut.balance_error.abs() <= 1e-4, "{}", cut.balance_error);
    assert!(cut.temperature_k.iter().all(|t| t.is_finite()));

    // Reference: the same scene and scheme with shorter steps (0.25 spot radii of travel,
    // 53 us) and the default Newton settings (30 iterations), which never fail here.
    let mut reference_plan = latent_heat_plan();
    reference_plan.time.max_travel_per_step_radii = 0.25;
    let (reference, _) = run_recording(&reference_plan, &backward_euler(30));
    assert_eq!(reference.results.counts.rejected_steps, 0);
    // Tolerance: the time-step error of 1 ms backward Euler steps. Measured: the run with
    // cuts is within 5.3 % (peak) of the reference ...
    assert_close("newton retries vs small steps", &cut_run, &reference, 0.10);
}

#[test]
fn a_step_that_goes_below_zero_kelvin_is_cut_and_retried() {
    // Crank-Nicolson (the default) with a forced 1 ms step, 12x the 40 um cell's diffusion
    // time (rho c h^2 / k = 81 us): the stiffest modes are amplified by about -1 per step,
    // so the step after the beam's first deposit swings the cold neighbours of the heated
    // nodes below 0 K.
    let mut plan = common::eagar_tsai_plan(40e-6, 0.5);
    plan.time.fixed_step_s = Some(1e-3);
    let (cut_run, steps) = run_recording(&plan, &common::fixture_options());
    let (cut, c) = (&cut_run.results, &cut_run.results.counts);
    assert!(
        c.rejected_negative_temperature > 0,
        "no negative temperature: {c:?}"
    );
    assert_eq!(c.rejected_newton, 0);
    assert_eq!(c.rejected_temperature_change, 0);
    assert_eq!(c.rejected_steps, c.rejected_negative_temperature);
    // Some accepted step is shorter than the forced one (not counting the last, landing on
    // the end time), and no accepted state has a node below 0 K.
    let n = steps.dts_s.len();
    assert!(
        steps.dts_s[..n - 1].iter().any(|&dt| dt < 0.99e-3),
        "{:?}",
        steps.dts_s
    );
    assert!(
        steps.min_temperature_k >= 0.0,
        "{}",
        steps.min_temperature_k
    );
    assert_eq!(cut.end_time_s, plan.time.end_s);
    assert!(cut.balance_error.abs() <= 1e-4, "{}", cut.balance_error);

    let reference_plan = common::eagar_tsai_plan(40e-6, 0.5);
    let (reference, _) = run_recording(&reference_plan, &common::fixture_options());
    assert_eq!(reference.results.counts.rejected_steps, 0);
    assert_close(
        "negative-temperature retries vs small steps",
        &cut_run,
        &reference,
        0.10,
    );
}

/// The parts of a numerical error, after checking it has them all.
fn numerical_error(outcome: Result<RunResults, KernelError>) -> (String, f64, usize, String) {
    match outcome {
        Err(
            ref e @ KernelError::Numerical {
                ref what,
                time_s,
                step,
                position_m,
                ..
            },
        ) => {
            let position = position_m.expect("the error says where");
            assert!(position.is_finite());
            assert!(time_s.is_finite() && time_s >= 0.0);
            assert!(!e.help().is_empty());
            let message = e.to_string();
            assert!(message.contains(" m"), "no position in {message}");
            assert!(!message.contains("NaN"), "{message}");
            eprintln!("{message}\n  help: {}", e.help());
            (what.clone(), time_s, step, e.help().to_string())
        }
        other => panic!("expected a numerical error, got {other:?}"),
    }
}

#[test]
fn newton_failing_at_the_minimum_step_is_a_diagnostic() {
    // One Newton iteration cannot solve any step that crosses the mushy range; with the
    // minimum step at 0.3 ms the first cut (1 ms -> 0.5 ms) is allowed, the second
    // (-> 0.25 ms) is not.
    let mut plan = latent_heat_plan();
    plan.time.fixed_step_s = Some(1e-3);
    plan.time.min_step_s = 0.3e-3;
    let (what, time_s, step, help) =
        numerical_error(run(&plan, &backward_euler(1), &mut Steps::default()));
    assert!(what.contains("Newton did not converge"), "{what}");
    assert!(what.contains("5.000e-4 s"), "{what}");
    assert_eq!((time_s, step), (0.0, 0));
    assert!(help.contains("minimum step"), "{help}");
}

#[test]
fn a_node_below_zero_kelvin_at_the_minimum_step_is_a_diagnostic() {
    // The Crank-Nicolson swing of the test above, with no room to cut: the minimum step is
    // 0.6 ms, so the 1 ms step that goes below 0 K cannot be halved.
    let mut plan = common::eagar_tsai_plan(40e-6, 0.5);
    plan.time.fixed_step_s = Some(1e-3);
    plan.time.min_step_s = 0.6e-3;
    let (what, time_s, step, help) = numerical_error(run(
        &plan,
        &common::fixture_options(),
        &mut Steps::default(),
    ));
    assert!(what.contains("below 0 K"), "{what}");
    assert!(time_s > 0.0 && step > 0, "at t = {time_s} s, step {step}");
    assert!(help.contains("minimum step"), "{help}");
}
