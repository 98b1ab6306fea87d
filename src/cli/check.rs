//! `hotm check FILE...`: parse, lower, check and compile every scene of each recipe, every
//! file even when one cannot be read; the diagnostics as miette reports with a line per file,
//! or (`--format json` or `--json`) as one JSON document in which every error is a
//! diagnostic, a file that cannot be read included. The exit code is the worst of the files'.

use super::args::{Overrides, SizeLimits};
use super::report::{self, load_error, Failed, Outcome, Problem};
use clap::{Args, ValueEnum};
use hotm::compile::Limits;
use hotm::diagnostic::JsonDiagnostic;
use hotm::{Checked, Code, Override};
use std::path::{Path, PathBuf};

/// Arguments of `hotm check`.
#[derive(Args)]
pub struct CheckArgs {
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output format of the diagnostics.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
    /// The same as `--format json`.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub overrides: Overrides,
    #[command(flatten)]
    pub limits: SizeLimits,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Human,
    Json,
}

/// What checking one file found: its diagnostics, or the problem that stopped it (an
/// unreadable file, a malformed `--set`).
enum Found {
    Checked(Checked),
    Stopped(Problem),
}

impl Found {
    /// The failure this file ends the command with, if any.
    fn failure(&self) -> Option<Failed> {
        match self {
            Found::Checked(c) if c.has_errors() => Some(report::refused(&c.diagnostics)),
            Found::Checked(_) => None,
            Found::Stopped(p) => Some(Failed(p.code)),
        }
    }
}

/// Check every file.
pub fn check(args: &CheckArgs, color: bool) -> Outcome {
    let json = args.json || args.format == Format::Json;
    // The overrides and the limits `hotm run` applies with the same flags, memory included;
    // under JSON output a bad value is each file's error.
    let overrides = args
        .overrides
        .read()
        .and_then(|o| args.limits.read_all().map(|l| (o, l)));
    if let (Err(problem), false) = (&overrides, json) {
        return Err(problem.clone().report());
    }
    let mut worst: Option<Failed> = None;
    let mut document = Vec::new();
    for file in &args.files {
        let found = check_file(file, &overrides);
        if let Some(failed) = found.failure() {
            worst = Some(worst.map_or(failed, |w| w.worse(failed)));
        }
        if json {
            document.push(json_entry(file, &found));
        } else {
            print_human(file, &found, color);
        }
    }
    if json {
        let text = serde_json::to_string_pretty(&document).map_err(|e| {
            Problem::new(Code::WriteFile, format!("cannot write JSON: {e}")).report()
        })?;
        report::print_stdout(&format!("{text}\n"))?;
    }
    worst.map_or(Ok(()), Err)
}

fn check_file(file: &Path, overrides: &Result<(Vec<Override>, Limits), Problem>) -> Found {
    let (overrides, limits) = match overrides {
        Ok((o, l)) => (o, l),
        Err(problem) => return Found::Stopped(problem.clone()),
    };
    match hotm::check_with(&super::world(), file, overrides, limits) {
        Ok(checked) => Found::Checked(checked),
        Err(e) => Found::Stopped(load_error(&e)),
    }
}

/// The file's reports and its line: `FILE: ok (N warnings)` or `FILE: N errors, M warnings`.
fn print_human(file: &Path, found: &Found, color: bool) {
    match found {
        Found::Checked(checked) => {
            report::print_diagnostics(&checked.diagnostics, &checked.sources, color);
            let n_errors = checked.diagnostics.iter().filter(|d| d.is_error()).count();
            let n_warnings = checked.diagnostics.len() - n_errors;
            if n_errors == 0 {
                eprintln!(
                    "{}: ok ({n_warnings} warning{})",
                    file.display(),
                    plural(n_warnings)
                );
            } else {
                eprintln!(
                    "{}: {n_errors} error{}, {n_warnings} warning{}",
                    file.display(),
                    plural(n_errors),
                    plural(n_warnings)
                );
            }
        }
        Found::Stopped(problem) => {
            eprint!("{}", problem.text());
            eprintln!("{}: not checked", file.display());
        }
    }
}

/// `{"file", "ok", "diagnostics"}`; a file that was not checked has its problem as the one
/// diagnostic.
fn json_entry(file: &Path, found: &Found) -> serde_json::Value {
    let diagnostics: Vec<JsonDiagnostic> = match found {
        Found::Checked(checked) => checked
            .diagnostics
            .iter()
            .map(|d| JsonDiagnostic::new(d, &checked.sources))
            .collect(),
        Found::Stopped(problem) => {
            let mut diagnostic = problem.json();
            if problem.code == Code::ReadFile {
                diagnostic.file = Some(file.display().to_string());
            }
            vec![diagnostic]
        }
    };
    serde_json::json!({
        "file": file.display().to_string(),
        "ok": found.failure().is_none(),
        "diagnostics": diagnostics,
    })
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}
