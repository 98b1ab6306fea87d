//! Which levels of the ladder run: each level checked before anything runs (its plan through
//! `plan::validate`, its steps and snapshots against the step and disk limits, its body
//! counted, its memory estimate against the limit), and the levels
//! that did not run to the end, each with the `Code` of why.
//!
//! The levels that run are consecutive: from the coarsest level that passes its check up to
//! the first one after it that does not. A level finer than one that cannot run is not run
//! either, and a level that fails while running stops the refinement there, so the ratio
//! between the levels that ran holds and their analysis (errors, Richardson, orders) is that
//! of a shorter ladder. A coarse level that is refused (its spacing coarser than the spot)
//! only moves the start up. Fewer than two levels that can run make no study: none runs.

use super::error::StudyError;
use super::levels::{estimate_level, nominal_step_s, Level, LevelEstimate};
use crate::compile::memory::format_bytes;
use crate::compile::{check_limits, Limits};
use crate::diagnostic::Code;
use serde::Serialize;
use std::ops::Range;

/// How a level of the study ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LevelStatus {
    /// Ran to the end.
    Ok,
    /// Not run: its plan has errors, its body cannot be counted, or its memory estimate
    /// exceeds the limit.
    Refused,
    /// Ran and stopped (a numerical failure, or a plan the kernel refused at its entry).
    Failed,
    /// Not run because a coarser level was refused or failed, or because fewer than two
    /// levels could run.
    Skipped,
}

impl LevelStatus {
    /// As in the JSON and CSV: `ok`, `refused`, `failed`, `skipped`.
    pub fn as_str(self) -> &'static str {
        match self {
            LevelStatus::Ok => "ok",
            LevelStatus::Refused => "refused",
            LevelStatus::Failed => "failed",
            LevelStatus::Skipped => "skipped",
        }
    }
}

/// A level that did not run to the end: what it would have refined to, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct StoppedLevel {
    pub index: usize,
    pub spacing_m: f64,
    pub refine_within_m: f64,
    pub max_travel_per_step_radii: f64,
    /// The nominal step (`levels::nominal_step_s`), s; None when no segment moves.
    pub step_s: Option<f64>,
    pub status: LevelStatus,
    /// Why it was refused or failed; None for a skipped level.
    pub code: Option<Code>,
    /// What went wrong and what to try.
    pub diagnostic: String,
}

impl StoppedLevel {
    pub fn new(
        level: &Level,
        status: LevelStatus,
        code: Option<Code>,
        diagnostic: impl Into<String>,
    ) -> StoppedLevel {
        StoppedLevel {
            index: level.index,
            spacing_m: level.plan.resolution.finest_m,
            refine_within_m: level.plan.resolution.refine_within_m,
            max_travel_per_step_radii: level.plan.time.max_travel_per_step_radii,
            step_s: nominal_step_s(&level.plan),
            status,
            code,
            diagnostic: diagnostic.into(),
        }
    }
}

/// Check one level before anything runs: refused (with its code and message) when
/// `plan::validate` finds an error in its plan (`amr::coarse_resolution` for a spacing coarser
/// than the spot), when its estimated steps or snapshots exceed `limits` (`amr::step_limit`,
/// `amr::disk_limit`: a finer level takes more steps than the recipe), when its body cannot be
/// counted (`kernel::discretization`), or when its estimate exceeds `limit_bytes`
/// (`amr::memory_limit`); else its estimate.
pub fn check_level(
    level: &Level,
    limit_bytes: Option<u64>,
    limits: &Limits,
) -> Result<LevelEstimate, StoppedLevel> {
    let refused =
        |code, text: String| StoppedLevel::new(level, LevelStatus::Refused, Some(code), text);
    // Memory is checked below against the counted body, which is closer than the plan's
    // analytic estimate.
    let size_limits = Limits {
        memory_bytes: None,
        ..*limits
    };
    let mut diagnostics = crate::plan::validate(&level.plan);
    diagnostics.extend(check_limits(&level.plan, &size_limits));
    if let Some(d) = diagnostics.iter().find(|d| d.is_error()) {
        let text = match &d.help {
            Some(help) => format!("{}; {help}", d.message),
            None => d.message.clone(),
        };
        return Err(refused(d.code, text));
    }
    let estimate = estimate_level(level, limit_bytes).map_err(|e| {
        let text = format!("{e}; {}", e.help());
        refused(Code::Discretization, text)
    })?;
    if let Some(limit) = limit_bytes.filter(|&l| estimate.memory_bytes > l) {
        let text = format!(
            "estimated {} ({} nodes, {} material points), more than the limit of {}; use fewer finer levels (`--finer`), a smaller `--ratio`, or raise `--max-memory`",
            format_bytes(estimate.memory_bytes),
            estimate.nodes,
            estimate.material_points,
            format_bytes(limit)
        );
        return Err(refused(Code::MemoryLimit, text));
    }
    Ok(estimate)
}

/// The levels that run, and those that will not.
#[derive(Clone, Debug, PartialEq)]
pub struct Ladder {
    /// The indices of the levels to run, coarsest first (empty when fewer than two can).
    pub run: Range<usize>,
    /// The levels refused by their check or skipped, in level order.
    pub stopped: Vec<StoppedLevel>,
}

/// Check every level (see [`check_level`]) and choose the consecutive levels that run.
pub fn ladder(levels: &[Level], limit_bytes: Option<u64>, limits: &Limits) -> Ladder {
    let checks: Vec<Option<StoppedLevel>> = levels
        .iter()
        .map(|level| check_level(level, limit_bytes, limits).err())
        .collect();
    let start = checks
        .iter()
        .position(Option::is_none)
        .unwrap_or(levels.len());
    let end = checks[start..]
        .iter()
        .position(Option::is_some)
        .map_or(levels.len(), |k| start + k);
    let too_few = end - start < 2;
    let mut stopped = Vec::new();
    for (k, (level, check)) in levels.iter().zip(checks).enumerate() {
        match check {
            Some(refused) => stopped.push(refused),
            None if too_few => stopped.push(StoppedLevel::new(
                level,
                LevelStatus::Skipped,
                None,
                "not run: fewer than two levels of the ladder can run, and a convergence study needs two",
            )),
            None if k >= end => stopped.push(StoppedLevel::new(
                level,
                LevelStatus::Skipped,
                None,
                format!("not run: finer than level {end}, which was refused"),
            )),
            None => {}
        }
    }
    Ladder {
        run: if too_few { start..start } else { start..end },
        stopped,
    }
}

/// A level whose run stopped: `failed` with `kernel::numerical`, or `refused` when the kernel
/// refused its plan at its entry (`kernel::plan`: it never ran).
pub fn stopped_run(level: &Level, error: &StudyError) -> StoppedLevel {
    let code = match error {
        StudyError::Kernel { source, .. } => crate::study::kernel_code(source),
        StudyError::Estimate { .. } => Code::Discretization,
        StudyError::Settings { .. } => Code::StudySettings,
        StudyError::Reference(_) => Code::StudyReference,
    };
    let status = if code == Code::Numerical {
        LevelStatus::Failed
    } else {
        LevelStatus::Refused
    };
    let text = match error {
        StudyError::Kernel { source, .. } => format!("{source}; {}", error.help()),
        _ => format!("{error}; {}", error.help()),
    };
    StoppedLevel::new(level, status, Some(code), text)
}

/// The levels after `failed` in `run` that will not run because it failed.
pub fn skipped_after(levels: &[Level], failed: usize, run: &Range<usize>) -> Vec<StoppedLevel> {
    levels[failed + 1..run.end]
        .iter()
        .map(|level| {
            StoppedLevel::new(
                level,
                LevelStatus::Skipped,
                None,
                format!("not run: finer than level {failed}, which failed"),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::levels::levels;
    use super::super::settings::Settings;
    use super::*;

    fn ladder_of(n: usize) -> Vec<Level> {
        let compiled = crate::compile_file(
            &crate::FsWorld::default(),
            concat!(env!("CARGO_MANIFEST_DIR"), "/recipes/verify/eagar-tsai.amr"),
            &[],
            None,
        )
        .unwrap();
        // Ratio sqrt 2 from the recipe's 14.2 um: every level finer than the 85 um spot.
        let settings = Settings {
            levels: n,
            ..Settings::default()
        };
        levels(&compiled.plan.unwrap(), &settings).unwrap()
    }

    fn statuses(l: &Ladder) -> Vec<(usize, LevelStatus, Option<Code>)> {
        l.stopped
            .iter()
            .map(|s| (s.index, s.status, s.code))
            .collect()
    }

    #[test]
    fn the_ladder_stops_below_the_first_level_over_the_limit() {
        let levels = ladder_of(4);
        let estimate = |k: usize| estimate_level(&levels[k], None).unwrap().memory_bytes;
        assert!(estimate(2) < estimate(3));
        // Level 3 is over the limit: levels 0 to 2 run.
        let l = ladder(&levels, Some(estimate(2)), &Limits::none());
        assert_eq!(l.run, 0..3);
        assert_eq!(
            statuses(&l),
            [(3, LevelStatus::Refused, Some(Code::MemoryLimit))]
        );
        assert!(l.stopped[0].diagnostic.contains("more than the limit"));
        // Levels 2 and 3 are over it: both refused, 0 and 1 run.
        let l = ladder(&levels, Some(estimate(1)), &Limits::none());
        assert_eq!(l.run, 0..2);
        assert_eq!(l.stopped.len(), 2);
        // Only level 0 fits: nothing runs.
        let l = ladder(&levels, Some(estimate(0)), &Limits::none());
        assert!(l.run.is_empty());
        assert_eq!(l.stopped[0].status, LevelStatus::Skipped);
        assert!(l.stopped[1..]
            .iter()
            .all(|s| s.code == Some(Code::MemoryLimit)));
        // No limit: every level runs.
        let l = ladder(&levels, None, &Limits::none());
        assert_eq!((l.run, l.stopped.len()), (0..4, 0));
    }

    #[test]
    fn a_coarse_level_refused_by_validate_moves_the_start_and_a_hole_ends_the_ladder() {
        let mut levels = ladder_of(4);
        // The coarsest level's spacing above the spot radius: `amr::coarse_resolution`.
        let r = levels[0].plan.laser.radius_m;
        levels[0].plan.resolution.finest_m = 2.0 * r;
        levels[0].plan.resolution.coarsest_m = levels[0].plan.resolution.coarsest_m.max(2.0 * r);
        let l = ladder(&levels, None, &Limits::none());
        assert_eq!(l.run, 1..4);
        assert_eq!(
            statuses(&l),
            [(0, LevelStatus::Refused, Some(Code::CoarseResolution))]
        );
        // A refused level in the middle: the finer ones are skipped, not run.
        levels[2].plan.resolution.finest_m = 2.0 * r;
        levels[2].plan.resolution.coarsest_m = levels[2].plan.resolution.coarsest_m.max(2.0 * r);
        let l = ladder(&levels, None, &Limits::none());
        assert!(l.run.is_empty(), "only level 1 could run");
        assert_eq!(
            statuses(&l),
            [
                (0, LevelStatus::Refused, Some(Code::CoarseResolution)),
                (1, LevelStatus::Skipped, None),
                (2, LevelStatus::Refused, Some(Code::CoarseResolution)),
                (3, LevelStatus::Skipped, None),
            ]
        );
        let skipped = skipped_after(&levels, 1, &(1..4));
        assert_eq!(skipped.iter().map(|s| s.index).collect::<Vec<_>>(), [2, 3]);
        assert!(skipped[0].diagnostic.contains("level 1, which failed"));
    }

    #[test]
    fn a_level_over_the_step_limit_is_refused_with_its_code() {
        let levels = ladder_of(3);
        let steps = |k: usize| {
            let plan = &levels[k].plan;
            crate::compile::run_estimate::run_estimate(plan, &plan.estimate).time_steps
        };
        // Finer levels take more steps (their travel per step shrinks with the spacing).
        assert!(steps(1) < steps(2), "{} {}", steps(1), steps(2));
        let limits = Limits {
            time_steps: Some(steps(1).ceil() as u64),
            ..Limits::none()
        };
        let l = ladder(&levels, None, &limits);
        assert_eq!(l.run, 0..2);
        assert_eq!(
            statuses(&l),
            [(2, LevelStatus::Refused, Some(Code::StepLimit))]
        );
    }
}
