//! One level run on the HOTM discretization: its wall time (median of the repeats), counts
//! and metrics.

use super::error::{settings_error, StudyError};
use super::levels::Level;
use super::metrics::{get, metrics_of, Metric, Metrics};
use crate::kernel::run::{DiscretizationChoice, NoObserver, RunOptions};
use crate::measure::simulate;
use serde::Serialize;
use std::time::Instant;

/// Counts of one level's run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LevelCounts {
    pub nodes: usize,
    pub material_points: usize,
    pub steps: usize,
    pub rejected_steps: usize,
}

/// What one level measured.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelRun {
    pub index: usize,
    pub spacing_m: f64,
    pub refine_within_m: f64,
    pub max_travel_per_step_radii: f64,
    /// Nominal step (see [`nominal_step_s`]), else the mean accepted step, s.
    pub step_s: f64,
    /// Mean accepted step (simulated time / steps), s: smaller than `step_s` when other
    /// bounds (the temperature change per step) limit the steps.
    pub mean_step_s: f64,
    /// Median wall time of the runs (discretization build and time loop; the recipe is
    /// compiled once for all levels), s.
    pub wall_time_s: f64,
    /// Every run's wall time, s.
    pub wall_times_s: Vec<f64>,
    pub counts: LevelCounts,
    pub metrics: Metrics,
    /// Relative energy balance error of the run.
    pub balance_error: f64,
}

/// Run one level `repeat` times on the HOTM discretization (octree + LME, as `hotm run`),
/// in the current rayon pool.
pub fn run_level(level: &Level, repeat: usize) -> Result<LevelRun, StudyError> {
    let options = RunOptions {
        discretization: DiscretizationChoice::Lme,
        ..RunOptions::default()
    };
    let mut walls = Vec::with_capacity(repeat);
    let mut last = None;
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        let results = simulate(&level.plan, &options, &mut NoObserver).map_err(|source| {
            StudyError::Kernel {
                level: level.index,
                source,
            }
        })?;
        walls.push(start.elapsed().as_secs_f64());
        last = Some(results);
    }
    let results = last.ok_or_else(|| settings_error("no run", "use --repeat 1 or more"))?;
    let c = &results.results.counts;
    let mean_step = results.results.end_time_s / c.steps.max(1) as f64;
    Ok(LevelRun {
        index: level.index,
        spacing_m: level.plan.resolution.finest_m,
        refine_within_m: level.plan.resolution.refine_within_m,
        max_travel_per_step_radii: level.plan.time.max_travel_per_step_radii,
        step_s: level.nominal_step_s().unwrap_or(mean_step),
        mean_step_s: mean_step,
        wall_time_s: median(&walls),
        wall_times_s: walls,
        counts: LevelCounts {
            nodes: c.nodes,
            material_points: c.material_points,
            steps: c.steps,
            rejected_steps: c.rejected_steps,
        },
        metrics: metrics_of(&results),
        balance_error: results.results.balance_error,
    })
}

/// Median of a non-empty list (0 for an empty one).
pub fn median(values: &[f64]) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Metric value of a run.
pub fn value(run: &LevelRun, metric: Metric) -> Option<f64> {
    get(&run.metrics, metric)
}
