//! Time control: steps sized by beam travel, a forced step used as given, steps that change a
//! node by more than the bound rejected and retried (counted), and failures reported as
//! errors with what/where/when/what-to-try instead of panics or NaN.

use crate::common;
use hotm::kernel::run::{run, KernelError, NoObserver, Observer, RunOptions, StepView};

struct Recorder {
    dts: Vec<f64>,
    max_jump: f64,
    last: Vec<f64>,
}

impl Observer for Recorder {
    fn on_start(&mut self, view: &StepView) {
        self.last = view.temperature_k.to_vec();
    }

    fn on_step(&mut self, view: &StepView) {
        self.dts.push(view.dt_s);
        let jump = view
            .temperature_k
            .iter()
            .zip(&self.last)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        self.max_jump = self.max_jump.max(jump);
        self.last = view.temperature_k.to_vec();
    }
}

#[test]
fn steps_follow_the_travel_rule_and_land_on_the_end() {
    let plan = common::eagar_tsai_plan(40e-6, 0.5);
    let mut rec = Recorder {
        dts: vec![],
        max_jump: 0.0,
        last: vec![],
    };
    let r = run(&plan, &common::fixture_options(), &mut rec).unwrap();
    let travel_dt = 0.5 * 85e-6 / 0.4;
    assert!(rec.dts.iter().all(|&dt| dt <= travel_dt * (1.0 + 1e-9)));
    assert_eq!(r.counts.steps, rec.dts.len());
    assert_eq!(
        r.counts.steps,
        (plan.time.end_s / travel_dt).ceil() as usize
    );
    assert_eq!(r.end_time_s, plan.time.end_s);
    assert_eq!(r.counts.rejected_steps, 0);
}

#[test]
fn forced_step_is_used_as_given() {
    let mut plan = common::eagar_tsai_plan(40e-6, 0.5);
    plan.time.fixed_step_s = Some(0.25e-3);
    let mut rec = Recorder {
        dts: vec![],
        max_jump: 0.0,
        last: vec![],
    };
    let r = run(&plan, &common::fixture_options(), &mut rec).unwrap();
    assert_eq!(r.counts.steps, 15);
    assert!(rec.dts.iter().all(|&dt| (dt - 0.25e-3).abs() < 1e-15));
    assert!(r.balance_error.abs() < 1e-6);
}

#[test]
fn large_temperature_changes_are_rejected_and_retried() {
    let mut plan = common::eagar_tsai_plan(40e-6, 2.0);
    plan.time.max_temperature_change_k = 150.0;
    let mut rec = Recorder {
        dts: vec![],
        max_jump: 0.0,
        last: vec![],
    };
    let r = run(&plan, &common::fixture_options(), &mut rec).unwrap();
    assert!(r.counts.rejected_steps > 0);
    assert!(
        rec.max_jump <= 150.0 + 1e-9,
        "accepted a jump of {} K",
        rec.max_jump
    );
    assert!(r.balance_error.abs() < 1e-6);
}

#[test]
fn impossible_bounds_end_with_a_diagnostic() {
    let mut plan = common::eagar_tsai_plan(40e-6, 0.5);
    plan.time.max_temperature_change_k = 1e-3;
    plan.time.min_step_s = 1e-6;
    match run(&plan, &common::fixture_options(), &mut NoObserver) {
        Err(e @ KernelError::Numerical { .. }) => {
            let KernelError::Numerical {
                position_m, step, ..
            } = &e
            else {
                unreachable!()
            };
            assert!(position_m.is_some());
            assert_eq!(*step, 0);
            assert!(!e.help().is_empty());
            eprintln!("{e}\nhelp: {}", e.help());
        }
        other => panic!("expected a numerical error, got {other:?}"),
    }
}

#[test]
fn bad_plans_are_errors_not_panics() {
    let mut plan = common::eagar_tsai_plan(40e-6, 0.5);
    plan.laser.radius_m = f64::NAN;
    assert!(matches!(
        run(&plan, &common::fixture_options(), &mut NoObserver),
        Err(KernelError::InvalidPlan { .. })
    ));
    let mut plan = common::eagar_tsai_plan(40e-6, 0.5);
    plan.materials[0].solid.conductivity_w_per_m_k.values[0] = -1.0;
    // Refused by the plan check at the kernel's entry (before, by the material model).
    assert!(matches!(
        run(&plan, &common::fixture_options(), &mut NoObserver),
        Err(KernelError::InvalidPlan { what, .. }) if what.contains("conductivity")
    ));
    let mut plan = common::eagar_tsai_plan(40e-6, 0.5);
    plan.time.fixed_step_s = Some(1e-15);
    assert!(matches!(
        run(&plan, &common::fixture_options(), &mut NoObserver),
        Err(KernelError::InvalidPlan { .. })
    ));
    let plan = common::eagar_tsai_plan(40e-6, 0.5);
    let options = RunOptions {
        theta: 0.2,
        ..common::fixture_options()
    };
    assert!(matches!(
        run(&plan, &options, &mut NoObserver),
        Err(KernelError::InvalidPlan { .. })
    ));
}

/// The step controller alone, on a model of AM-Bench case A's steady track: the largest nodal
/// rate of change alternates between 22.5 and 18.1 K/us from one accepted step to the next
/// (measured on case A, 15 um, where the node lattice passes the pool front about every two
/// steps). Aiming at 90 % of the 500 K bound from the last step alone overshot every third
/// attempt (43 rejections for 106 steps); with the recent rates remembered after a rejection,
/// at most one attempt in nine may be rejected, and the step stays above 0.85 of the largest
/// one the bound allows at the high rate.
#[test]
fn a_fluctuating_rate_of_change_does_not_keep_overshooting() {
    use hotm::kernel::stepper::StepController;
    let mut plan = common::eagar_tsai_plan(40e-6, 0.5);
    plan.time.max_temperature_change_k = 500.0;
    plan.time.max_step_s = None;
    let mut control = StepController::new(&plan);
    let rates_k_per_s = [22.5e6, 18.1e6];
    let (mut t, mut accepted, mut rejected) = (0.0, 0usize, 0usize);
    let mut accepted_dt = vec![];
    while accepted < 100 {
        let (mut dt, clipped) = control.propose(&plan, t);
        loop {
            let change_k = rates_k_per_s[accepted % 2] * dt;
            match control.check(change_k, dt) {
                Ok(()) => {
                    control.accepted(dt, change_k, 4, clipped);
                    accepted += 1;
                    accepted_dt.push(dt);
                    t += dt;
                    break;
                }
                Err(why) => {
                    rejected += 1;
                    dt = control.cut(dt, why);
                }
            }
        }
    }
    assert!(rejected <= 100 / 8, "{rejected} rejections for 100 steps");
    let allowed_s = 500.0 / rates_k_per_s[0];
    let mean_s = accepted_dt[20..].iter().sum::<f64>() / 80.0;
    assert!(mean_s > 0.85 * allowed_s, "mean step {mean_s:e} s");
}
