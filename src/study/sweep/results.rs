//! What a sweep produced: each case's outcome (status, measurements, flags) and the report
//! that holds them all.

use super::axes::Axis;
use super::compiled::CompiledCase;
use super::regime::{Criteria, RegimeFlags};
use serde::Serialize;
use std::collections::BTreeMap;

/// How a case ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseStatus {
    Ok,
    /// The kernel stopped with a numerical error (or non-finite results).
    Failed,
    /// Not run: its estimated memory exceeds the limit.
    Refused,
}

/// The outcome of one case, SI units (absent values are `null` in JSON, empty in CSV).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseResult {
    pub index: usize,
    /// The varied values by name, SI.
    pub values: BTreeMap<String, f64>,
    /// The same in axis order.
    #[serde(skip)]
    pub values_si: Vec<f64>,
    #[serde(skip)]
    pub grid_index: Vec<usize>,
    pub status: CaseStatus,
    /// What went wrong and what to try (failed and refused cases).
    pub diagnostic: Option<String>,
    pub length_m: Option<f64>,
    pub width_m: Option<f64>,
    pub depth_m: Option<f64>,
    #[serde(rename = "peak_temperature_K")]
    pub peak_temperature_k: Option<f64>,
    #[serde(rename = "cooling_rate_K_per_s")]
    pub cooling_rate_k_per_s: Option<f64>,
    /// Energy balance error relative to the absorbed energy.
    pub balance_error: Option<f64>,
    pub wall_time_s: f64,
    pub nodes: Option<usize>,
    pub steps: Option<usize>,
    /// The larger of the compiler's and the octree count's memory estimates, bytes.
    pub estimated_memory_bytes: u64,
    /// None when the case did not run or has no melt-pool measurement.
    pub flags: Option<RegimeFlags>,
}

impl CaseResult {
    pub(super) fn new(case: &CompiledCase, axes: &[Axis]) -> CaseResult {
        CaseResult {
            index: case.spec.index,
            values: axes
                .iter()
                .zip(&case.spec.values_si)
                .map(|(a, &v)| (a.name.clone(), v))
                .collect(),
            values_si: case.spec.values_si.clone(),
            grid_index: case.spec.grid_index.clone(),
            status: CaseStatus::Ok,
            diagnostic: None,
            length_m: None,
            width_m: None,
            depth_m: None,
            peak_temperature_k: None,
            cooling_rate_k_per_s: None,
            balance_error: None,
            wall_time_s: 0.0,
            nodes: None,
            steps: None,
            estimated_memory_bytes: case.plan.estimate.memory_bytes,
            flags: None,
        }
    }
}

/// The machine-readable sweep (`--json`, `sweep.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepReport {
    pub recipe: String,
    pub scene: String,
    /// The melt-pool isotherm, K (None when the recipe measures no melt pool).
    #[serde(rename = "isotherm_K")]
    pub isotherm_k: Option<f64>,
    pub axes: Vec<Axis>,
    pub criteria: Criteria,
    pub jobs: usize,
    pub threads_per_case: usize,
    pub wall_time_s: f64,
    pub cases: Vec<CaseResult>,
}
