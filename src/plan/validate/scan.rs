//! The laser and the scan: a spot radius and an absorptivity the flux can use, segments that
//! run forward in time one after another inside the bounds, and the laser's power.
//!
//! The laser's power (`plan.laser.power_w`) is the beam's rated power: the kernel heats with
//! each segment's own power (the compiler gives a segment the laser's power unless the recipe
//! sets one per move, an event file carries its own), so a segment asking for more than the
//! laser can give is refused rather than run as written with the laser's power ignored.

use super::refusal;
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::bounds::{
    coordinate_problem, power_problem, size_problem, time_problem, MAX_POWER_W,
};
use crate::plan::Plan;

/// Relative slack when comparing a segment's power with the laser's (round-off of unit
/// conversions: `0.15 kW` against `150 W`).
const POWER_SLACK: f64 = 1e-9;

pub(super) fn laser_radius_is_positive(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let radius_m = plan.laser.radius_m;
    if let Some(problem) = size_problem(radius_m) {
        out.push(refusal(
            Code::NonPositive,
            &["laser.radius_m"],
            format!("laser radius must be positive: {problem}"),
            "set the spot radius (1/e^2), e.g. 50 um",
        ));
    }
}

pub(super) fn absorptivity_is_a_fraction(plan: &Plan, out: &mut Vec<Diagnostic>) {
    if !(0.0..=1.0).contains(&plan.laser.absorptivity) {
        out.push(refusal(
            Code::OutOfRange,
            &["laser.absorptivity"],
            "absorptivity must lie in [0, 1]",
            "set absorptivity between 0 and 1",
        ));
    }
}

/// The first segment that runs backwards in time or has a negative or non-finite power.
pub(super) fn segments_run_forward_with_power(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let bad = plan.scan.segments.iter().position(|seg| {
        !(seg.end_s >= seg.start_s) || !seg.power_w.is_finite() || seg.power_w < 0.0
    });
    if let Some(index) = bad {
        out.push(refusal(
            Code::OutOfRange,
            &[&format!("scan.segments[{index}]")],
            "scan segment with negative duration or power",
            "check the scan",
        ));
    }
}

/// Coordinates, times and powers inside `plan::bounds`, each segment starting no earlier than
/// the previous one ends (the kernel finds the active segment by bisection on the end times).
pub(super) fn segments_are_bounded(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let segments = &plan.scan.segments;
    for (index, seg) in segments.iter().enumerate() {
        let problem = seg
            .from
            .iter()
            .chain(&seg.to)
            .find_map(|&c| coordinate_problem(c))
            .map(|p| format!("a coordinate is out of bounds: {p}"))
            .or_else(|| {
                [seg.start_s, seg.end_s]
                    .into_iter()
                    .find_map(time_problem)
                    .map(|p| format!("a time is out of bounds: {p}"))
            })
            .or_else(|| {
                // A negative or non-finite power is `segments_run_forward_with_power`'s.
                (seg.power_w > MAX_POWER_W)
                    .then(|| format!("the power {:e} W is above {MAX_POWER_W:e} W", seg.power_w))
            })
            .or_else(|| {
                let previous = index.checked_sub(1).and_then(|i| segments.get(i))?;
                let slack = 1e-9 * previous.end_s.abs();
                (seg.start_s < previous.end_s - slack).then(|| {
                    format!(
                        "it starts at {:e} s, before the previous segment ends ({:e} s)",
                        seg.start_s, previous.end_s
                    )
                })
            });
        if let Some(problem) = problem {
            out.push(refusal(
                Code::OutOfRange,
                &[&format!("scan.segments[{index}]")],
                format!("scan segment {index}: {problem}"),
                "give segments in time order, in metres, seconds and watts, within 1 km, a day and 1 MW",
            ));
            return;
        }
    }
    let s = &plan.scan;
    if let Some(problem) = time_problem(s.end_s) {
        out.push(refusal(
            Code::OutOfRange,
            &["scan.end_s"],
            format!("the scan's end time is out of bounds: {problem}"),
            "give the end time of the last segment, s",
        ));
    }
    if !(s.laser_on_length_m.is_finite() && s.laser_on_length_m >= 0.0) {
        out.push(refusal(
            Code::OutOfRange,
            &["scan.laser_on_length_m"],
            format!(
                "the laser-on length {} m must be finite and not negative",
                s.laser_on_length_m
            ),
            "give the total length of the laser-on segments, m",
        ));
    }
}

/// The laser's power inside the bounds and at least every segment's power (see the module doc).
pub(super) fn laser_power_bounds_the_segments(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let laser_w = plan.laser.power_w;
    if let Some(problem) = power_problem(laser_w) {
        out.push(refusal(
            Code::OutOfRange,
            &["laser.power_w"],
            format!("the laser power is out of range: {problem}"),
            "give the laser's power in watts, e.g. 200 W",
        ));
        return;
    }
    let limit = laser_w * (1.0 + POWER_SLACK);
    let over = plan
        .scan
        .segments
        .iter()
        .enumerate()
        .find(|(_, s)| s.power_w > limit);
    if let Some((index, seg)) = over {
        out.push(refusal(
            Code::OutOfRange,
            &[&format!("scan.segments[{index}]"), "laser.power_w"],
            format!(
                "scan segment {index} asks for {} W, more than the laser's power of {} W",
                seg.power_w, laser_w
            ),
            "the laser's power is the most the beam delivers: raise it to the highest power the scan uses, or lower the segment's",
        ));
    }
}

pub(super) fn outlines_are_bounded(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let bad = plan.scan.region_outlines_m.iter().position(|outline| {
        outline
            .iter()
            .flatten()
            .any(|&c| coordinate_problem(c).is_some())
    });
    if let Some(index) = bad {
        out.push(refusal(
            Code::OutOfRange,
            &[&format!("scan.region_outlines_m[{index}]")],
            "a region outline has a coordinate that is not finite or lies beyond 1 km",
            "give outline vertices in metres",
        ));
    }
}
