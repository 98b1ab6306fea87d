//! Time control: a positive end time within a day of simulated time, positive and finite step
//! controls, and a forced step that reaches the end in a bounded number of steps.

use super::refusal;
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::bounds::{time_problem, MAX_TIME_S};
use crate::plan::Plan;

/// Most steps a forced time step may take to reach the end time.
pub const MAX_FORCED_STEPS: f64 = 5e7;

pub(super) fn end_time_is_positive(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let end_s = plan.time.end_s;
    if !(end_s.is_finite() && end_s > 0.0) {
        out.push(refusal(
            Code::NonPositive,
            &["time.end_s"],
            format!("end time {end_s} s must be positive"),
            "set a positive end time",
        ));
    } else if end_s > MAX_TIME_S {
        out.push(refusal(
            Code::OutOfRange,
            &["time.end_s"],
            format!(
                "end time {end_s:e} s is more than a day ({MAX_TIME_S} s) of simulated time"
            ),
            "check the unit of the end time (`until`): a laser track lasts milliseconds, a build hours",
        ));
    }
}

pub(super) fn travel_per_step_is_positive(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let t = &plan.time;
    let travel = t.max_travel_per_step_radii;
    if !(travel > 0.0 && travel.is_finite()) && t.fixed_step_s.is_none() {
        out.push(refusal(
            Code::NonPositive,
            &["time.max_travel_per_step_radii"],
            "max travel per step must be positive",
            "use e.g. 0.25 spot radii per step",
        ));
    }
}

pub(super) fn fixed_step_is_positive_and_reaches_the_end(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let t = &plan.time;
    let Some(f) = t.fixed_step_s else { return };
    if !(f > 0.0 && f.is_finite()) {
        out.push(refusal(
            Code::NonPositive,
            &["time.fixed_step_s"],
            "forced time step must be positive",
            "remove the forced step or make it positive",
        ));
    } else if t.end_s / f > MAX_FORCED_STEPS {
        out.push(refusal(
            Code::OutOfRange,
            &["time.fixed_step_s", "time.end_s"],
            format!(
                "forced step {f:e} s needs {:.1e} steps to reach {:e} s",
                t.end_s / f,
                t.end_s
            ),
            "use a larger step or let the kernel choose (travel per step)",
        ));
    }
}

pub(super) fn step_bounds_are_positive(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let t = &plan.time;
    let positive = |x: f64| x > 0.0 && x.is_finite();
    if !positive(t.min_step_s) || !positive(t.max_temperature_change_k) {
        out.push(refusal(
            Code::NonPositive,
            &["time.min_step_s", "time.max_temperature_change_k"],
            "min step and max temperature change must be positive",
            "use e.g. 1e-9 s and 200 K",
        ));
    }
    if let Some(cap) = t.max_step_s {
        if !positive(cap) || time_problem(cap).is_some() {
            out.push(refusal(
                Code::NonPositive,
                &["time.max_step_s"],
                format!("the largest step {cap} s must be positive, at most a day"),
                "remove the step bound or make it positive, e.g. 1 ms",
            ));
        }
    }
}
