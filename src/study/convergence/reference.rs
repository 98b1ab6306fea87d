//! The reference each metric's error is measured against: the analytic solution the plan
//! names, else Richardson extrapolation of the three finest levels, else the finest level.
//!
//! The reference of each metric is, in order: the analytic one when the plan names it
//! (`Reference::EagarTsai`: melt pool length, width and depth, the peak temperature, and the
//! cooling rate when the plan asks for it; `study::eagar_tsai`); else Richardson
//! extrapolation of the three finest levels when their differences shrink with a consistent
//! observed order p = ln((f1 - f2) / (f2 - f3)) / ln(ratio) in [`MIN_CONSISTENT_ORDER`,
//! `MAX_CONSISTENT_ORDER`], f* = f3 + (f3 - f2) / (ratio^p - 1); else the finest level
//! itself (whose own error is then undefined).

use super::error::StudyError;
use super::metrics::{Metric, Metrics};
use crate::plan::{Plan, Reference};
use crate::study::eagar_tsai::EagarTsai;
use serde::Serialize;

/// Smallest observed order accepted for Richardson extrapolation.
pub const MIN_CONSISTENT_ORDER: f64 = 0.5;
/// Largest observed order accepted for Richardson extrapolation: the kernel is at most second
/// order in space and time; a larger apparent order means the two finest levels agree by
/// chance, and extrapolating from it would claim an accuracy that is not there.
pub const MAX_CONSISTENT_ORDER: f64 = 4.0;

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
