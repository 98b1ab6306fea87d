//! The `hotm` command line (clap): one file per command, each with its `Args` struct, the
//! argument groups they share (`args`), and the one report module that renders every error
//! and gives the exit code (`report`). The only code of hotm that prints.

pub mod args;
pub mod check;
pub mod fmt;
pub mod load;
pub mod output_folder;
pub mod plan;
pub mod profile;
pub mod progress;
pub mod report;
pub mod run;
pub mod run_progress;
pub mod scan;
pub mod stdlib;
pub mod study;
pub mod sweep;

use clap::{Parser, Subcommand};
use std::io::IsTerminal;

#[derive(Parser)]
#[command(
    name = "hotm",
    version,
    about = "Laser additive manufacturing simulator (HOTM meshfree method)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Check recipes: everything short of running (syntax, units, names, values, scan, plan).
    Check(check::CheckArgs),
    /// Compile a recipe to its plan and summarise it (physics, sizes, scan).
    Plan(plan::PlanArgs),
    /// Scan-path tools.
    Scan(scan::ScanArgs),
    /// Run a recipe (or a plan JSON written by `hotm plan --json`) on the HOTM kernel.
    Run(run::RunArgs),
    /// Run a grid of cases over varied `let`s (process maps): `--vary power=100W..300W:5`.
    Sweep(sweep::SweepArgs),
    /// Studies over many runs of a recipe.
    Study(study::StudyArgs),
    /// List what the embedded standard library offers: materials, scans, built-in functions.
    Stdlib(stdlib::StdlibArgs),
    /// Reformat recipes in the canonical layout.
    Fmt(fmt::FmtArgs),
}

/// Colour on stderr: when it is a terminal and `NO_COLOR` is unset.
pub fn color() -> bool {
    std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
}
