//! The sizes a run may reach before it is refused: memory (`memory`), thermal time steps and
//! the disk its field snapshots take (`run_estimate`). Each limit has a default and is lifted
//! by a flag the refusal names (`--max-memory`, `--max-steps`, `--max-disk`); the library takes
//! the limits as a [`Limits`] value, the command line fills it from its flags.

// Negated comparisons (`!(x > y)`) are deliberate: they also catch NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::memory::{self, format_bytes};
use super::run_estimate::{run_estimate, RunEstimate};
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::Plan;

/// Most thermal time steps a run may take unless told otherwise: a million steps take hours
/// even on a small scene (about 10 ms a step on AM-Bench case A), days on a large one.
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000;
/// Most bytes the field snapshots of a run may write unless told otherwise (50 GB).
pub const DEFAULT_MAX_DISK_BYTES: u64 = 50_000_000_000;

/// Limits on a run's size; None lifts a limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Estimated peak memory, bytes (`--max-memory`).
    pub memory_bytes: Option<u64>,
    /// Estimated thermal time steps (`--max-steps`).
    pub time_steps: Option<u64>,
    /// Estimated bytes of field snapshots (`--max-disk`).
    pub disk_bytes: Option<u64>,
}

impl Default for Limits {
    /// The step and disk limits at their defaults; memory left to the caller (the command
    /// line checks `--max-memory` itself for `hotm plan` and `hotm run`).
    fn default() -> Self {
        Limits {
            memory_bytes: None,
            time_steps: Some(DEFAULT_MAX_STEPS),
            disk_bytes: Some(DEFAULT_MAX_DISK_BYTES),
        }
    }
}

impl Limits {
    /// Every limit at its default, memory at 80 % of this machine's (what `hotm check`
    /// refuses, so it refuses what `hotm run` would).
    pub fn machine() -> Self {
        Limits {
            memory_bytes: memory::default_limit_bytes(),
            ..Limits::default()
        }
    }

    /// No limit at all.
    pub fn none() -> Self {
        Limits {
            memory_bytes: None,
            time_steps: None,
            disk_bytes: None,
        }
    }
}

/// The refusals of a plan over `limits`: `amr::memory_limit`, `amr::step_limit` and
/// `amr::disk_limit`, each with the estimate, the limit and the flag that lifts it, naming the
/// plan fields that set the size (so a compiled recipe's refusal points at them).
pub fn check_limits(plan: &Plan, limits: &Limits) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    if let Some(d) = limits
        .memory_bytes
        .and_then(|l| memory::check_limit(plan, l))
    {
        out.push(d);
    }
    let estimate = run_estimate(plan, &plan.estimate);
    if let Some(d) = limits
        .time_steps
        .and_then(|l| check_steps(plan, &estimate, l))
    {
        out.push(d);
    }
    if let Some(d) = limits.disk_bytes.and_then(|l| check_disk(&estimate, l)) {
        out.push(d);
    }
    out
}

/// A count for messages: `1.2e8`, or the plain number below a million.
fn count(x: f64) -> String {
    if x < 1e6 {
        format!("{x:.0}")
    } else {
        format!("{x:.1e}")
    }
}

fn check_steps(plan: &Plan, estimate: &RunEstimate, limit: u64) -> Option<Diagnostic> {
    if !(estimate.time_steps > limit as f64) {
        return None;
    }
    let fields: &[&str] = if plan.time.fixed_step_s.is_some() {
        &["time.fixed_step_s", "time.end_s"]
    } else if plan.time.max_step_s.is_some() {
        &["time.max_step_s", "time.end_s"]
    } else {
        &["time.end_s", "scan"]
    };
    Some(
        Diagnostic::detached(
            Code::StepLimit,
            format!(
                "the run would take about {} time steps to reach {} s, more than the limit of {}",
                count(estimate.time_steps),
                plan.time.end_s,
                count(limit as f64)
            ),
        )
        .with_help(
            "check the units of `until`, the scan's lengths and speeds and `dt`/`max_dt`; raise `max_travel` or `max_dt`, or raise the limit with `--max-steps`",
        )
        .with_plan_fields(fields),
    )
}

fn check_disk(estimate: &RunEstimate, limit: u64) -> Option<Diagnostic> {
    if !(estimate.disk_bytes > limit as f64) {
        return None;
    }
    let bytes = if estimate.disk_bytes >= u64::MAX as f64 {
        "more than 18 EB".to_string()
    } else {
        format_bytes(estimate.disk_bytes as u64)
    };
    Some(
        Diagnostic::detached(
            Code::DiskLimit,
            format!(
                "the field snapshots would take about {bytes} ({} snapshots), more than the limit of {}",
                count(estimate.snapshots),
                format_bytes(limit)
            ),
        )
        .with_help("write snapshots less often (`fields(every = ...)`), ask for fewer `vars`, or raise the limit with `--max-disk`")
        .with_plan_fields(&["outputs.fields.every_s"]),
    )
}
