//! The refinement ladder: each level's plan scaled from the recipe's, and its size before it
//! runs.
//!
//! Level k of n (k = 0 the coarsest) scales the plan's refinement parameters by
//! `ratio^(n - 1 - finer - k)`: with `finer = 0` the recipe's own resolution is the finest
//! level and every other level is coarser (cheaper), so a study never runs longer per level
//! than the recipe itself unless asked (`finer` levels finer than the recipe). What "refined"
//! means (`Vary`): the finest node spacing (`resolution.finest_m`; the refined band
//! `refine_within_m` is a physical region that should hold the pool, so by default it stays
//! as the recipe has it, `Band::Fixed`, docs/decisions/0030-convergence-band-fixed.md;
//! `Band::Scaled` scales it with the spacing for geometrically similar levels), the thermal step (`time.max_travel_per_step_radii`, or
//! `fixed_step_s` when the plan forces one, and `max_step_s` when set), or both together.
//! The coarsest spacing and the domain stay as the recipe has them (the coarsest spacing is
//! raised to the finest when a coarse level would exceed it).

use super::error::{settings_error, StudyError};
use super::settings::{check_settings, Band, Settings, Vary};
use crate::kernel::build::{estimate_counts, BuildOptions};
use crate::plan::Plan;
use serde::Serialize;

/// One level's plan and what it scales.
#[derive(Clone, Debug)]
pub struct Level {
    pub index: usize,
    /// Spacing factor relative to the recipe (1 = the recipe's spacing).
    pub spacing_factor: f64,
    /// Step factor relative to the recipe.
    pub step_factor: f64,
    pub plan: Plan,
}

impl Level {
    /// The nominal thermal step, s: the forced step, else the travel rule at the first
    /// laser-on segment's speed (None when no segment moves).
    pub fn nominal_step_s(&self) -> Option<f64> {
        nominal_step_s(&self.plan)
    }
}

/// The forced step, or `max_travel_per_step_radii * radius / speed` of the first moving
/// laser-on segment, s.
pub fn nominal_step_s(plan: &Plan) -> Option<f64> {
    if let Some(dt) = plan.time.fixed_step_s {
        return Some(dt);
    }
    let seg = plan
        .scan
        .segments
        .iter()
        .find(|s| s.laser_on && s.end_s > s.start_s && s.length_m() > 0.0)?;
    let speed = seg.length_m() / (seg.end_s - seg.start_s);
    Some(plan.time.max_travel_per_step_radii * plan.laser.radius_m / speed)
}

/// The levels' plans, coarsest first, each with a fresh size estimate.
pub fn levels(base: &Plan, settings: &Settings) -> Result<Vec<Level>, StudyError> {
    check_settings(settings)?;
    let travel = base.time.max_travel_per_step_radii;
    if base.time.fixed_step_s.is_none() && (travel.is_nan() || travel <= 0.0) {
        return Err(settings_error(
            "the recipe's step has no travel rule or forced step to refine",
            "set `step { max_travel = 0.5 }` or a forced `dt`",
        ));
    }
    let n = settings.levels;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let exponent = (n - 1 - settings.finer) as f64 - k as f64;
        let factor = settings.ratio.powf(exponent);
        let (spacing_factor, step_factor) = match settings.vary {
            Vary::Both => (factor, factor),
            Vary::Spacing => (factor, 1.0),
            Vary::Step => (1.0, factor),
        };
        let mut plan = base.clone();
        let r = &mut plan.resolution;
        r.finest_m *= spacing_factor;
        if settings.band == Band::Scaled {
            r.refine_within_m *= spacing_factor;
        }
        r.coarsest_m = r.coarsest_m.max(r.finest_m);
        let t = &mut plan.time;
        t.max_travel_per_step_radii *= step_factor;
        if let Some(dt) = &mut t.fixed_step_s {
            *dt *= step_factor;
        }
        if let Some(dt) = &mut t.max_step_s {
            *dt *= step_factor;
        }
        plan.estimate =
            crate::compile::estimate(&plan.domain, &plan.resolution, &plan.scan.segments);
        out.push(Level {
            index: k,
            spacing_factor,
            step_factor,
            plan,
        });
    }
    Ok(out)
}

/// Size of a level before it runs: the compiler's analytic estimate and the kernel's octree
/// count (which builds the tree but no shape functions).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LevelEstimate {
    pub nodes: u64,
    pub material_points: u64,
    /// The larger of the two estimates, bytes.
    pub memory_bytes: u64,
}

/// Estimate one level: the analytic estimate first, and the octree count only when the
/// analytic one is within `limit_bytes` (so an absurd level is refused without a tree).
pub fn estimate_level(
    level: &Level,
    limit_bytes: Option<u64>,
) -> Result<LevelEstimate, StudyError> {
    let e = &level.plan.estimate;
    let analytic = LevelEstimate {
        nodes: e.nodes,
        material_points: e.material_points,
        memory_bytes: e.memory_bytes,
    };
    if limit_bytes.is_some_and(|l| analytic.memory_bytes > l) {
        return Ok(analytic);
    }
    let counts = estimate_counts(&level.plan).map_err(|e| StudyError::Estimate {
        level: level.index,
        what: e.to_string(),
    })?;
    let options = BuildOptions::for_plan(&level.plan);
    let octree_bytes = crate::kernel::estimated_run_bytes(&counts, &options);
    Ok(LevelEstimate {
        nodes: counts.nodes as u64,
        material_points: counts.material_points as u64,
        memory_bytes: octree_bytes.max(analytic.memory_bytes),
    })
}
