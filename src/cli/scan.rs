//! `hotm scan export FILE`: a recipe's compiled scan path as an ORNL event file (AdditiveFOAM,
//! Finch, 3DThesis, adamantine), on stdout or written atomically with `--output`.

use super::args::RecipeInput;
use super::report::{self, cannot_write, load_error, Outcome};
use clap::{Args, Subcommand, ValueEnum};
use hotm::output::atomic::write_atomic;
use std::path::PathBuf;

/// Arguments of `hotm scan`.
#[derive(Args)]
pub struct ScanArgs {
    #[command(subcommand)]
    pub action: ScanAction,
}

#[derive(Subcommand)]
pub enum ScanAction {
    /// Write a recipe's scan path as an ORNL event file (AdditiveFOAM, Finch, 3DThesis,
    /// adamantine): `mode x y z power parameter`, with a header line.
    Export(ExportArgs),
}

/// Arguments of `hotm scan export`.
#[derive(Args)]
pub struct ExportArgs {
    #[command(flatten)]
    pub input: RecipeInput,
    /// Output format.
    #[arg(long, value_enum, default_value_t = ScanFormat::Ornl)]
    pub format: ScanFormat,
    /// Length unit of the file's coordinates.
    #[arg(long, value_enum, default_value_t = ScanUnit::M)]
    pub unit: ScanUnit,
    /// Write here (atomically) instead of stdout.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ScanFormat {
    Ornl,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ScanUnit {
    M,
    Mm,
}

/// `hotm scan ...`.
pub fn scan(args: &ScanArgs, color: bool) -> Outcome {
    match &args.action {
        ScanAction::Export(export_args) => export(export_args, color),
    }
}

/// The compiled scan as an ORNL event file.
fn export(args: &ExportArgs, color: bool) -> Outcome {
    let overrides = args.input.overrides.parse()?;
    let compiled = hotm::compile_file(
        &super::world(),
        &args.input.file,
        &overrides,
        args.input.scene.as_deref(),
    )
    .map_err(|e| load_error(&e).report())?;
    report::print_diagnostics(&compiled.diagnostics, &compiled.sources, color);
    let Some(plan) = compiled.plan else {
        return Err(report::refused(&compiled.diagnostics));
    };
    let ScanFormat::Ornl = args.format;
    let unit = match args.unit {
        ScanUnit::M => hotm::scan::LengthUnit::Metre,
        ScanUnit::Mm => hotm::scan::LengthUnit::Millimetre,
    };
    let text = hotm::scan::write_ornl(&plan.scan.segments, unit);
    match &args.output {
        Some(path) => {
            write_atomic(path, text.as_bytes()).map_err(|e| cannot_write(path, e).report())
        }
        None => report::print_stdout(&text),
    }
}
