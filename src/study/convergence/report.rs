//! A finished study: its levels' runs with their analysis, and the levels that did not run to
//! the end with why, as the JSON document, the CSV and the error-against-wall-time series the
//! picture draws.

use super::analysis::{analyse, error_of, Analysis};
use super::ladder::{LevelStatus, StoppedLevel};
use super::metrics::{get, Metric, Metrics};
use super::reference::ReferenceSource;
use super::run::LevelRun;
use super::settings::Settings;
use crate::diagnostic::Code;
use crate::output::csv::text_field;
use crate::plan::Plan;

/// A finished study.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    pub scene: String,
    pub settings: Settings,
    /// The levels that ran, coarsest first: consecutive levels of the ladder.
    pub runs: Vec<LevelRun>,
    /// The levels refused, failed or skipped, in level order.
    pub stopped: Vec<StoppedLevel>,
    /// Of the levels that ran.
    pub analysis: Analysis,
    /// Whether the plan names an analytic reference (then errors are against it).
    pub analytic: bool,
}

impl Study {
    /// Analyse finished runs (the levels that did not run to the end in `stopped`);
    /// `analytic` from [`analytic_reference`] (computed before the runs, so a reference that
    /// cannot be computed stops the study before it costs anything).
    pub fn new(
        base: &Plan,
        settings: Settings,
        runs: Vec<LevelRun>,
        stopped: Vec<StoppedLevel>,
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
            stopped,
            analysis,
            analytic: analytic.is_some(),
        }
    }

    /// The codes of the levels that were refused or failed, in level order (none when every
    /// level ran); the command's exit code is that of the worst.
    pub fn codes(&self) -> impl Iterator<Item = Code> + '_ {
        self.stopped.iter().filter_map(|s| s.code)
    }

    /// The JSON document: `levels` in level order (each with `status`, `code`, `diagnostic`,
    /// `spacing_m`, `step_s`; a level that ran also `wall_time_s`, `metrics`, `errors`,
    /// `max_error`, counts and orders), `observed_order`, `reference`.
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
                    "status": LevelStatus::Ok,
                    "code": Value::Null,
                    "diagnostic": Value::Null,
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
        let mut levels = levels;
        for stop in &self.stopped {
            let at = levels
                .iter()
                .position(|l| l["level"].as_u64().is_some_and(|k| k as usize > stop.index))
                .unwrap_or(levels.len());
            levels.insert(
                at,
                json!({
                    "level": stop.index,
                    "status": stop.status,
                    "code": stop.code.map(|c| c.as_str()),
                    "diagnostic": stop.diagnostic,
                    "spacing_m": stop.spacing_m,
                    "refine_within_m": stop.refine_within_m,
                    "max_travel_per_step_radii": stop.max_travel_per_step_radii,
                    "step_s": num(stop.step_s),
                }),
            );
        }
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
        s.push_str(",max_error,status,code,diagnostic\n");
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
        let mut stopped = self.stopped.iter().peekable();
        // A level that did not run: what it would have refined to, empty measurements, why.
        let stopped_row = |s: &mut String, stop: &StoppedLevel| {
            let mut cells = vec![
                stop.index.to_string(),
                format!("{:e}", stop.spacing_m),
                format!("{:e}", stop.refine_within_m),
                stop.max_travel_per_step_radii.to_string(),
                opt(stop.step_s),
            ];
            // mean_step_s, wall_time_s, nodes, material_points, steps, the metrics and their
            // errors, max_error.
            cells.extend(std::iter::repeat_n(String::new(), 6 + 2 * metrics.len()));
            cells.push(stop.status.as_str().into());
            cells.push(stop.code.map_or("", |c| c.as_str()).into());
            cells.push(text_field(&stop.diagnostic));
            let _ = writeln!(s, "{}", cells.join(","));
        };
        for (k, r) in self.runs.iter().enumerate() {
            while let Some(stop) = stopped.next_if(|stop| stop.index < r.index) {
                stopped_row(&mut s, stop);
            }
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
            let _ = writeln!(s, ",{},ok,,", opt(self.analysis.max_error[k]));
        }
        for stop in stopped {
            stopped_row(&mut s, stop);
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
