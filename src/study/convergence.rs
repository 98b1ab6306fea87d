//! Convergence study (error against run time): one plan run at several refinement levels, each
//! level's wall time, counts and output metrics, and each metric's error against a reference.
//!
//! Levels. Level k of n (k = 0 the coarsest) scales the plan's refinement parameters by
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
//!
//! Errors are relative: (value - reference) / reference; for the peak temperature relative to
//! the rise above the initial temperature (in absolute kelvin a 1 % error of a 1300 K rise
//! on 293 K would read as 0.8 %). The reference of each metric is, in order: the analytic one
//! when the plan names it (`Reference::EagarTsai`: melt pool length, width and depth, the
//! peak temperature, and the cooling rate when the plan asks for it; `study::eagar_tsai`);
//! else Richardson extrapolation of the three finest levels when their differences shrink
//! with a consistent observed order p = ln((f1 - f2) / (f2 - f3)) / ln(ratio) in
//! [`MIN_CONSISTENT_ORDER`, `MAX_CONSISTENT_ORDER`], f* = f3 + (f3 - f2) / (ratio^p - 1);
//! else the finest level itself (whose own error is then undefined).
//!
//! Observed order per metric: against an analytic or extrapolated reference, the
//! least-squares slope of ln|error| against ln(refinement factor) over the levels (a plain
//! number even when the errors are not monotone: each level also carries the order from the
//! previous level, so non-monotone behaviour is visible); against the finest level, the
//! three-finest-levels order p above (None when the differences do not shrink).
//!
//! No printing here: the command (`cli::study`) prints, and `output::convergence_png` draws.

use crate::kernel::build::{estimate_counts, BuildOptions};
use crate::kernel::run::{DiscretizationChoice, KernelError, NoObserver, RunOptions};
use crate::measure::{simulate, Simulation};
use crate::plan::{Plan, Reference};
use crate::study::eagar_tsai::EagarTsai;
use serde::Serialize;
use std::time::Instant;

/// Smallest observed order accepted for Richardson extrapolation.
pub const MIN_CONSISTENT_ORDER: f64 = 0.5;
/// Largest observed order accepted for Richardson extrapolation: the kernel is at most second
/// order in space and time; a larger apparent order means the two finest levels agree by
/// chance, and extrapolating from it would claim an accuracy that is not there.
pub const MAX_CONSISTENT_ORDER: f64 = 4.0;
/// Most levels a study may ask for.
pub const MAX_LEVELS: usize = 10;

/// Which refinement parameters a level scales.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Vary {
    /// Spacing and step together.
    Both,
    /// The finest spacing (and the band when scaled) only.
    Spacing,
    /// The thermal step only.
    Step,
}

/// Whether the refined band scales with the finest spacing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Band {
    /// `refine_within_m` scales with the finest spacing (geometrically similar levels).
    Scaled,
    /// `refine_within_m` stays as the recipe has it.
    Fixed,
}

/// How the levels are made.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Settings {
    /// Number of levels, 2..=`MAX_LEVELS`.
    pub levels: usize,
    /// Refinement factor between consecutive levels, > 1 (default sqrt 2).
    pub ratio: f64,
    /// How many of the levels are finer than the recipe (0: the recipe is the finest level).
    pub finer: usize,
    pub vary: Vary,
    pub band: Band,
    /// Runs per level; the wall time reported is their median.
    pub repeat: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            levels: 3,
            ratio: std::f64::consts::SQRT_2,
            finer: 0,
            vary: Vary::Both,
            band: Band::Fixed,
            repeat: 1,
        }
    }
}

/// Why a study cannot be made or run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{what}")]
    Settings { what: String, help: String },
    #[error("level {level}: {source}")]
    Kernel {
        level: usize,
        #[source]
        source: KernelError,
    },
    #[error("level {level}: cannot count the octree: {what}")]
    Estimate { level: usize, what: String },
    #[error("the analytic reference cannot be computed: {0}")]
    Reference(String),
}

impl StudyError {
    /// What to try.
    pub fn help(&self) -> String {
        match self {
            StudyError::Settings { help, .. } => help.clone(),
            StudyError::Kernel { source, .. } => source.help().to_string(),
            StudyError::Estimate { .. } => {
                "check the resolution against the domain size, or use fewer or coarser levels"
                    .into()
            }
            StudyError::Reference(_) => {
                "the Eagar-Tsai reference needs a moving laser-on segment and positive properties"
                    .into()
            }
        }
    }
}

fn settings_error(what: impl Into<String>, help: impl Into<String>) -> StudyError {
    StudyError::Settings {
        what: what.into(),
        help: help.into(),
    }
}

/// An output metric of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    Length,
    Width,
    Depth,
    CoolingRate,
    PeakTemperature,
}

impl Metric {
    pub const ALL: [Metric; 5] = [
        Metric::Length,
        Metric::Width,
        Metric::Depth,
        Metric::CoolingRate,
        Metric::PeakTemperature,
    ];

    /// Name of its error and order (`length`, `cooling_rate`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Metric::Length => "length",
            Metric::Width => "width",
            Metric::Depth => "depth",
            Metric::CoolingRate => "cooling_rate",
            Metric::PeakTemperature => "peak_temperature",
        }
    }

    /// Name of its value, with the SI unit (`length_m`, `peak_temperature_K`).
    pub fn key(self) -> &'static str {
        match self {
            Metric::Length => "length_m",
            Metric::Width => "width_m",
            Metric::Depth => "depth_m",
            Metric::CoolingRate => "cooling_rate_K_per_s",
            Metric::PeakTemperature => "peak_temperature_K",
        }
    }

    /// Short label for tables and legends.
    pub fn label(self) -> &'static str {
        match self {
            Metric::Length => "length",
            Metric::Width => "width",
            Metric::Depth => "depth",
            Metric::CoolingRate => "cooling rate",
            Metric::PeakTemperature => "peak T",
        }
    }
}

/// Values of the metrics a run measured (only those it has), in `Metric::ALL` order.
pub type Metrics = Vec<(Metric, f64)>;

fn get(metrics: &Metrics, m: Metric) -> Option<f64> {
    metrics.iter().find(|(k, _)| *k == m).map(|(_, v)| *v)
}

/// The metrics of a run's measurements (non-finite values left out).
pub fn metrics_of(results: &Simulation) -> Metrics {
    let mut out = Vec::new();
    if let Some(p) = &results.melt_pool {
        out.push((Metric::Length, p.length_m));
        out.push((Metric::Width, p.width_m));
        out.push((Metric::Depth, p.depth_m));
    }
    if let Some(c) = results.cooling_rate_k_per_s {
        out.push((Metric::CoolingRate, c));
    }
    out.push((Metric::PeakTemperature, results.peak_temperature_k));
    out.retain(|(_, v)| v.is_finite());
    out
}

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

/// Check the settings.
pub fn check_settings(settings: &Settings) -> Result<(), StudyError> {
    if settings.levels < 2 || settings.levels > MAX_LEVELS {
        return Err(settings_error(
            format!(
                "--levels {}: a convergence study needs 2 to {MAX_LEVELS} levels",
                settings.levels
            ),
            "use e.g. `--levels 3`",
        ));
    }
    if !(settings.ratio.is_finite() && settings.ratio > 1.0 && settings.ratio <= 4.0) {
        return Err(settings_error(
            format!(
                "--ratio {}: the refinement factor between levels must be in (1, 4]",
                settings.ratio
            ),
            "use 1.414 (sqrt 2, the default) or 2",
        ));
    }
    if settings.finer >= settings.levels {
        return Err(settings_error(
            format!(
                "--finer {}: at most {} of {} levels can be finer than the recipe",
                settings.finer,
                settings.levels - 1,
                settings.levels
            ),
            "the coarsest level is at least the recipe's resolution times the ratio",
        ));
    }
    if settings.repeat == 0 || settings.repeat > 20 {
        return Err(settings_error(
            format!("--repeat {}: use 1 to 20 runs per level", settings.repeat),
            "use `--repeat 3` for a median of three",
        ));
    }
    Ok(())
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

/// Where a metric's reference value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceSource {
    /// The analytic solution the plan names.
    EagarTsai,
    /// Richardson extrapolation of the three finest levels.
    Richardson,
    /// The finest level's value.
    FinestLevel,
}

/// The reference of one metric.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MetricReference {
    pub metric: Metric,
    pub value: f64,
    pub source: ReferenceSource,
    /// The observed order used for a Richardson extrapolation.
    pub order: Option<f64>,
}

/// Analytic reference values of the metrics the plan's named reference defines.
pub fn analytic_reference(plan: &Plan) -> Result<Option<Metrics>, StudyError> {
    let Some(Reference::EagarTsai) = plan.reference else {
        return Ok(None);
    };
    let solution = EagarTsai::from_plan(plan)
        .and_then(|e| e.solution())
        .map_err(|e| StudyError::Reference(e.to_string()))?;
    let mut out = Vec::new();
    if let Some(pool) = &plan.outputs.melt_pool {
        let p = solution
            .pool(pool.isotherm_k)
            .map_err(|e| StudyError::Reference(e.to_string()))?;
        out.push((Metric::Length, p.length_m));
        out.push((Metric::Width, p.width_m));
        out.push((Metric::Depth, p.depth_m));
    }
    if let Some(c) = &plan.outputs.cooling_rate {
        let rate = solution
            .cooling_rate(c.from_k, c.to_k)
            .map_err(|e| StudyError::Reference(e.to_string()))?;
        out.push((Metric::CoolingRate, rate));
    }
    out.push((Metric::PeakTemperature, solution.peak_temperature_k()));
    Ok(Some(out))
}

/// Errors and orders of a study.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// Per metric measured by every level (a metric some level lacks, e.g. no melt pool at
    /// a coarse level, is left out of the study).
    pub references: Vec<MetricReference>,
    /// Per level, per metric: the relative error (None where the level is the reference).
    pub errors: Vec<Vec<(Metric, Option<f64>)>>,
    /// Per level: the largest |error| (None when it has none).
    pub max_error: Vec<Option<f64>>,
    /// Per level, per metric: observed order from the previous level (None for the first
    /// level, a zero error or difference).
    pub orders_from_previous: Vec<Vec<(Metric, Option<f64>)>>,
    /// Per metric: the observed order (see the module doc).
    pub observed_order: Vec<(Metric, Option<f64>)>,
}

/// Errors against the references, and observed orders, for levels refined by `ratio` per
/// level (coarsest first). `analytic`: the plan's analytic reference values, if any.
/// `initial_temperature_k` is subtracted from temperatures before relative errors.
pub fn analyse(
    runs: &[LevelRun],
    ratio: f64,
    analytic: Option<&Metrics>,
    initial_temperature_k: f64,
) -> Analysis {
    let n = runs.len();
    let ln_ratio = ratio.ln();
    // Metrics every level measured.
    let metrics: Vec<Metric> = Metric::ALL
        .into_iter()
        .filter(|&m| runs.iter().all(|r| get(&r.metrics, m).is_some()))
        .collect();
    let offset = |m: Metric| {
        if m == Metric::PeakTemperature {
            initial_temperature_k
        } else {
            0.0
        }
    };
    let mut references = Vec::new();
    for &m in &metrics {
        let values: Vec<f64> = runs.iter().filter_map(|r| get(&r.metrics, m)).collect();
        if let Some(v) = analytic.and_then(|a| get(a, m)) {
            references.push(MetricReference {
                metric: m,
                value: v,
                source: ReferenceSource::EagarTsai,
                order: None,
            });
            continue;
        }
        let finest = values[n - 1];
        let extrapolated = (n >= 3)
            .then(|| richardson(values[n - 3], values[n - 2], values[n - 1], ratio))
            .flatten();
        references.push(match extrapolated {
            Some((value, order)) => MetricReference {
                metric: m,
                value,
                source: ReferenceSource::Richardson,
                order: Some(order),
            },
            None => MetricReference {
                metric: m,
                value: finest,
                source: ReferenceSource::FinestLevel,
                order: None,
            },
        });
    }
    let mut errors = Vec::with_capacity(n);
    let mut max_error = Vec::with_capacity(n);
    for (k, r) in runs.iter().enumerate() {
        let mut row = Vec::new();
        for reference in &references {
            let m = reference.metric;
            let error = if reference.source == ReferenceSource::FinestLevel && k == n - 1 {
                None
            } else {
                get(&r.metrics, m).and_then(|v| {
                    let base = reference.value - offset(m);
                    let e = (v - reference.value) / base;
                    (base != 0.0 && e.is_finite()).then_some(e)
                })
            };
            row.push((m, error));
        }
        max_error.push(
            row.iter()
                .filter_map(|(_, e)| e.map(f64::abs))
                .fold(None, |acc: Option<f64>, e| {
                    Some(acc.map_or(e, |a| a.max(e)))
                }),
        );
        errors.push(row);
    }
    let mut orders_from_previous = Vec::with_capacity(n);
    for k in 0..n {
        let row = references
            .iter()
            .map(|reference| {
                let m = reference.metric;
                let order = if reference.source == ReferenceSource::FinestLevel {
                    // Successive differences: needs two previous levels.
                    (k >= 2)
                        .then(|| {
                            let f = |j: usize| get(&runs[j].metrics, m);
                            let (a, b, c) = (f(k - 2)?, f(k - 1)?, f(k)?);
                            let q = (a - b) / (b - c);
                            (q > 0.0 && q.is_finite()).then(|| q.ln() / ln_ratio)
                        })
                        .flatten()
                } else {
                    (k >= 1)
                        .then(|| {
                            let e0 = error_of(&errors[k - 1], m)?.abs();
                            let e1 = error_of(&errors[k], m)?.abs();
                            (e0 > 0.0 && e1 > 0.0).then(|| (e0 / e1).ln() / ln_ratio)
                        })
                        .flatten()
                };
                (m, order)
            })
            .collect();
        orders_from_previous.push(row);
    }
    let observed_order = references
        .iter()
        .map(|reference| {
            let m = reference.metric;
            let order = match reference.source {
                ReferenceSource::FinestLevel => (n >= 3)
                    .then(|| {
                        let f = |j: usize| get(&runs[j].metrics, m);
                        let (a, b, c) = (f(n - 3)?, f(n - 2)?, f(n - 1)?);
                        let q = (a - b) / (b - c);
                        (q > 0.0 && q.is_finite()).then(|| q.ln() / ln_ratio)
                    })
                    .flatten(),
                _ => {
                    // ln|e_k| against ln(h_k) with h_k = ratio^(n - 1 - k) (any origin).
                    let points: Vec<(f64, f64)> = (0..n)
                        .filter_map(|k| {
                            let e = error_of(&errors[k], m)?.abs();
                            (e > 0.0).then(|| ((n - 1 - k) as f64 * ln_ratio, e.ln()))
                        })
                        .collect();
                    slope(&points)
                }
            };
            (m, order)
        })
        .collect();
    Analysis {
        references,
        errors,
        max_error,
        orders_from_previous,
        observed_order,
    }
}

fn error_of(row: &[(Metric, Option<f64>)], m: Metric) -> Option<f64> {
    row.iter().find(|(k, _)| *k == m).and_then(|(_, e)| *e)
}

/// Richardson extrapolation of coarse, medium, fine values refined by `ratio`: the limit and
/// the observed order, when the differences shrink with an order in the consistent range.
pub fn richardson(coarse: f64, medium: f64, fine: f64, ratio: f64) -> Option<(f64, f64)> {
    let q = (coarse - medium) / (medium - fine);
    if !(q.is_finite() && q > 1.0) {
        return None;
    }
    let order = q.ln() / ratio.ln();
    if !(MIN_CONSISTENT_ORDER..=MAX_CONSISTENT_ORDER).contains(&order) {
        return None;
    }
    let limit = fine + (fine - medium) / (ratio.powf(order) - 1.0);
    limit.is_finite().then_some((limit, order))
}

/// Least-squares slope of y against x (None for fewer than two distinct x).
fn slope(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// A finished study.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    pub scene: String,
    pub settings: Settings,
    pub runs: Vec<LevelRun>,
    pub analysis: Analysis,
    /// Whether the plan names an analytic reference (then errors are against it).
    pub analytic: bool,
}

impl Study {
    /// Analyse finished runs; `analytic` from [`analytic_reference`] (computed before the
    /// runs, so a reference that cannot be computed stops the study before it costs anything).
    pub fn new(
        base: &Plan,
        settings: Settings,
        runs: Vec<LevelRun>,
        analytic: Option<&Metrics>,
    ) -> Study {
        let analysis = analyse(
            &runs,
            settings.ratio,
            analytic,
            base.domain.initial_temperature_k,
        );
        Study {
            scene: base.scene.clone(),
            settings,
            runs,
            analysis,
            analytic: analytic.is_some(),
        }
    }

    /// The JSON document: `levels` (each with `spacing_m`, `step_s`, `wall_time_s`,
    /// `metrics`, `errors`, `max_error`, counts and orders), `observed_order`, `reference`.
    pub fn to_json(&self) -> serde_json::Value {
        use serde_json::{json, Map, Value};
        let num = |x: Option<f64>| x.filter(|v| v.is_finite()).map_or(Value::Null, Value::from);
        let by_metric = |row: &[(Metric, Option<f64>)]| {
            let mut map = Map::new();
            for (m, v) in row {
                map.insert(m.name().into(), num(*v));
            }
            Value::Object(map)
        };
        let levels: Vec<Value> = self
            .runs
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let mut metrics = Map::new();
                for (m, v) in &r.metrics {
                    metrics.insert(m.key().into(), num(Some(*v)));
                }
                json!({
                    "level": r.index,
                    "spacing_m": r.spacing_m,
                    "refine_within_m": r.refine_within_m,
                    "max_travel_per_step_radii": r.max_travel_per_step_radii,
                    "step_s": r.step_s,
                    "mean_step_s": r.mean_step_s,
                    "wall_time_s": r.wall_time_s,
                    "wall_times_s": r.wall_times_s,
                    "counts": r.counts,
                    "balance_error": num(Some(r.balance_error)),
                    "metrics": Value::Object(metrics),
                    "errors": by_metric(&self.analysis.errors[k]),
                    "max_error": num(self.analysis.max_error[k]),
                    "order_from_previous": by_metric(&self.analysis.orders_from_previous[k]),
                })
            })
            .collect();
        let mut reference = Map::new();
        for r in &self.analysis.references {
            reference.insert(
                r.metric.name().into(),
                json!({
                    "key": r.metric.key(),
                    "value": num(Some(r.value)),
                    "source": r.source,
                    "order": num(r.order),
                }),
            );
        }
        json!({
            "scene": self.scene,
            "vary": self.settings.vary,
            "band": self.settings.band,
            "ratio": self.settings.ratio,
            "finer": self.settings.finer,
            "repeat": self.settings.repeat,
            "reference": {
                "kind": self.reference_kind(),
                "metrics": Value::Object(reference),
            },
            "levels": levels,
            "observed_order": by_metric(&self.analysis.observed_order),
        })
    }

    /// `eagar_tsai` with an analytic reference; else `finest_level` or `richardson` when
    /// every metric has that source, `richardson_or_finest_level` when they differ.
    pub fn reference_kind(&self) -> &'static str {
        let sources = || self.analysis.references.iter().map(|r| r.source);
        if self.analytic {
            "eagar_tsai"
        } else if sources().all(|s| s == ReferenceSource::Richardson) {
            "richardson"
        } else if sources().all(|s| s == ReferenceSource::FinestLevel) {
            "finest_level"
        } else {
            "richardson_or_finest_level"
        }
    }

    /// CSV: one row per level (SI units; errors relative, empty where undefined).
    pub fn to_csv(&self) -> String {
        use std::fmt::Write;
        let metrics: Vec<Metric> = self.analysis.references.iter().map(|r| r.metric).collect();
        let mut s = String::from(
            "level,spacing_m,refine_within_m,max_travel_per_step_radii,step_s,mean_step_s,wall_time_s,nodes,material_points,steps",
        );
        for m in &metrics {
            let _ = write!(s, ",{},error_{}", m.key(), m.name());
        }
        s.push_str(",max_error\n");
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
        for (k, r) in self.runs.iter().enumerate() {
            let _ = write!(
                s,
                "{},{:e},{:e},{},{:e},{:e},{:.4},{},{},{}",
                r.index,
                r.spacing_m,
                r.refine_within_m,
                r.max_travel_per_step_radii,
                r.step_s,
                r.mean_step_s,
                r.wall_time_s,
                r.counts.nodes,
                r.counts.material_points,
                r.counts.steps
            );
            for m in &metrics {
                let _ = write!(
                    s,
                    ",{},{}",
                    opt(get(&r.metrics, *m)),
                    opt(error_of(&self.analysis.errors[k], *m))
                );
            }
            let _ = writeln!(s, ",{}", opt(self.analysis.max_error[k]));
        }
        s
    }

    /// Points (wall time s, |error|) per metric, for the plot (levels without an error left
    /// out).
    pub fn error_series(&self) -> Vec<(Metric, Vec<[f64; 2]>)> {
        self.analysis
            .references
            .iter()
            .map(|r| {
                let points = self
                    .runs
                    .iter()
                    .enumerate()
                    .filter_map(|(k, run)| {
                        let e = error_of(&self.analysis.errors[k], r.metric)?.abs();
                        (e > 0.0).then_some([run.wall_time_s, e])
                    })
                    .collect();
                (r.metric, points)
            })
            .collect()
    }

    /// The errors of a level and metric (for tables).
    pub fn error(&self, level: usize, metric: Metric) -> Option<f64> {
        self.analysis
            .errors
            .get(level)
            .and_then(|row| error_of(row, metric))
    }
}

/// Metric value of a run.
pub fn value(run: &LevelRun, metric: Metric) -> Option<f64> {
    get(&run.metrics, metric)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_with(index: usize, values: &[(Metric, f64)]) -> LevelRun {
        LevelRun {
            index,
            spacing_m: 1e-5,
            refine_within_m: 2e-5,
            max_travel_per_step_radii: 0.5,
            step_s: 1e-4,
            mean_step_s: 1e-4,
            wall_time_s: 1.0 + index as f64,
            wall_times_s: vec![1.0],
            counts: LevelCounts {
                nodes: 1,
                material_points: 1,
                steps: 1,
                rejected_steps: 0,
            },
            metrics: values.to_vec(),
            balance_error: 0.0,
        }
    }

    #[test]
    fn richardson_recovers_a_second_order_limit() {
        // f(h) = 10 + 3 h^2 at h = 4, 2, 1 (ratio 2): limit 10, order 2.
        let f = |h: f64| 10.0 + 3.0 * h * h;
        let (limit, order) = richardson(f(4.0), f(2.0), f(1.0), 2.0).unwrap();
        assert!((limit - 10.0).abs() < 1e-12, "{limit}");
        assert!((order - 2.0).abs() < 1e-12, "{order}");
        // Growing differences: no extrapolation.
        assert!(richardson(1.0, 1.1, 1.5, 2.0).is_none());
        // Oscillating: none.
        assert!(richardson(1.0, 1.2, 1.1, 2.0).is_none());
    }

    #[test]
    fn errors_against_an_analytic_reference_and_their_order() {
        // Errors 4 %, 1 %, 0.25 % at ratio 2: order 2.
        let runs: Vec<LevelRun> = [1.04, 1.01, 1.0025]
            .iter()
            .enumerate()
            .map(|(k, v)| run_with(k, &[(Metric::Length, *v)]))
            .collect();
        let reference = vec![(Metric::Length, 1.0)];
        let a = analyse(&runs, 2.0, Some(&reference), 0.0);
        assert_eq!(a.references[0].source, ReferenceSource::EagarTsai);
        let e: Vec<f64> = a.errors.iter().map(|r| r[0].1.unwrap()).collect();
        assert!((e[0] - 0.04).abs() < 1e-12 && (e[2] - 0.0025).abs() < 1e-12);
        let order = a.observed_order[0].1.unwrap();
        assert!((order - 2.0).abs() < 1e-9, "{order}");
        assert!((a.max_error[1].unwrap() - 0.01).abs() < 1e-12);
    }

    #[test]
    fn without_a_reference_the_finest_level_or_its_extrapolation() {
        // Consistent: extrapolated, so the finest level has an error too.
        let f = |h: f64| 2.0 + 0.5 * h * h;
        let runs: Vec<LevelRun> = [4.0, 2.0, 1.0]
            .iter()
            .enumerate()
            .map(|(k, h)| run_with(k, &[(Metric::Depth, f(*h))]))
            .collect();
        let a = analyse(&runs, 2.0, None, 0.0);
        assert_eq!(a.references[0].source, ReferenceSource::Richardson);
        assert!((a.references[0].value - 2.0).abs() < 1e-12);
        assert!(a.errors[2][0].1.unwrap() > 0.0);
        // Not monotone: against the finest level, whose own error is undefined.
        let runs: Vec<LevelRun> = [1.0, 1.2, 1.1]
            .iter()
            .enumerate()
            .map(|(k, v)| run_with(k, &[(Metric::Depth, *v)]))
            .collect();
        let a = analyse(&runs, 2.0, None, 0.0);
        assert_eq!(a.references[0].source, ReferenceSource::FinestLevel);
        assert_eq!(a.errors[2][0].1, None);
        assert_eq!(a.max_error[2], None);
        assert!((a.errors[0][0].1.unwrap() - (1.0 / 1.1 - 1.0)).abs() < 1e-12);
    }

    #[test]
    fn peak_temperature_error_is_relative_to_the_rise() {
        // 1200 K against 1300 K on 300 K: -100 K of a 1000 K rise.
        let runs = vec![run_with(0, &[(Metric::PeakTemperature, 1200.0)])];
        let reference = vec![(Metric::PeakTemperature, 1300.0)];
        let a = analyse(&runs, 2.0, Some(&reference), 300.0);
        assert!((a.errors[0][0].1.unwrap() + 0.1).abs() < 1e-12);
    }

    #[test]
    fn bad_settings_are_refused() {
        for s in [
            Settings {
                levels: 0,
                ..Settings::default()
            },
            Settings {
                ratio: 1.0,
                ..Settings::default()
            },
            Settings {
                finer: 3,
                ..Settings::default()
            },
            Settings {
                repeat: 0,
                ..Settings::default()
            },
        ] {
            assert!(check_settings(&s).is_err(), "{s:?}");
        }
        assert!(check_settings(&Settings::default()).is_ok());
    }
}
