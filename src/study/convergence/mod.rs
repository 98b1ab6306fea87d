//! Convergence study (error against run time): one plan run at several refinement levels, each
//! level's wall time, counts and output metrics, and each metric's error against a reference.
//!
//! One job per file: `settings.rs` (how the levels are made, and their checks), `levels.rs`
//! (the refinement ladder: each level's plan and its size estimate), `ladder.rs` (which
//! levels run: each checked before anything runs, the consecutive ones that pass; the levels
//! refused, failed or skipped, each with its code), `run.rs` (one level run
//! on the kernel, its wall time, counts and metrics), `metrics.rs` (the measured metrics),
//! `reference.rs` (the analytic reference and Richardson extrapolation), `analysis.rs`
//! (errors against the references and the observed orders), `report.rs` (the finished study:
//! JSON, CSV, the error-against-time series) and `error.rs`.
//!
//! No printing here: the command (`cli::study`) prints, and `output::convergence_png` draws.

mod analysis;
mod error;
mod ladder;
mod levels;
mod metrics;
mod reference;
mod report;
mod run;
mod settings;

pub use analysis::{analyse, Analysis};
pub use error::StudyError;
pub use ladder::{
    check_level, ladder, skipped_after, stopped_run, Ladder, LevelStatus, StoppedLevel,
};
pub use levels::{estimate_level, levels, nominal_step_s, Level, LevelEstimate};
pub use metrics::{metrics_of, Metric, Metrics};
pub use reference::{
    analytic_reference, richardson, MetricReference, ReferenceSource, MAX_CONSISTENT_ORDER,
    MIN_CONSISTENT_ORDER,
};
pub use report::Study;
pub use run::{median, run_level, value, LevelCounts, LevelRun};
pub use settings::{check_settings, Band, Settings, Vary, MAX_LEVELS};
