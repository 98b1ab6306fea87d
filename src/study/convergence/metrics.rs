//! The output metrics a study compares (melt-pool length, width and depth, cooling rate, peak
//! temperature) and their values in a run's measurements.

use crate::measure::Simulation;
use serde::Serialize;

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

pub(super) fn get(metrics: &Metrics, m: Metric) -> Option<f64> {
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
