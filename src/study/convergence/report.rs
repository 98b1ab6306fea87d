//! A finished study: its levels' runs with their analysis, as the JSON document, the CSV and
//! the error-against-wall-time series the picture draws.

use super::analysis::{analyse, error_of, Analysis};
use super::metrics::{get, Metric, Metrics};
use super::reference::ReferenceSource;
use super::run::LevelRun;
use super::settings::Settings;
use crate::plan::Plan;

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
