//! Errors of every level against the references, and the observed orders.
//!
//! Errors are relative: (value - reference) / reference; for the peak temperature relative to
//! the rise above the initial temperature (in absolute kelvin a 1 % error of a 1300 K rise
//! on 293 K would read as 0.8 %).
//!
//! Observed order per metric: against an analytic or extrapolated reference, the
//! least-squares slope of ln|error| against ln(refinement factor) over the levels (a plain
//! number even when the errors are not monotone: each level also carries the order from the
//! previous level, so non-monotone behaviour is visible); against the finest level, the
//! three-finest-levels order p of `reference.rs` (None when the differences do not shrink).

use super::metrics::{get, Metric, Metrics};
use super::reference::{richardson, MetricReference, ReferenceSource};
use super::run::LevelRun;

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
    if n == 0 {
        // No level ran: nothing to compare.
        return Analysis {
            references: Vec::new(),
            errors: Vec::new(),
            max_error: Vec::new(),
            orders_from_previous: Vec::new(),
            observed_order: Vec::new(),
        };
    }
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

pub(super) fn error_of(row: &[(Metric, Option<f64>)], m: Metric) -> Option<f64> {
    row.iter().find(|(k, _)| *k == m).and_then(|(_, e)| *e)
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

#[cfg(test)]
mod tests {
    use super::*;

    use super::super::run::LevelCounts;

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
}
