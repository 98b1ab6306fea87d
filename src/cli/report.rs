//! Every error the `hotm` program reports, from one code enum ([`Code`]: the `amr::` codes of
//! recipe and plan diagnostics, and the codes of runs, files and the command line such as
//! `kernel::numerical` and `io::write`), rendered in one place: diagnostics as miette reports,
//! other errors as `error[code]: message` with their notes and help, either as JSON
//! (`JsonDiagnostic`, the form of `hotm check --format json`). A command returns [`Outcome`]:
//! an error it reported carries its code, and the exit code comes from the code
//! ([`exit_code`], the table of README.md).

use hotm::diagnostic::{JsonDiagnostic, Severity};
use hotm::kernel::run::KernelError;
use hotm::{Code, Diagnostic, LoadError, Sources};
use std::path::Path;

/// A command's end: done, or an error already reported.
pub type Outcome = Result<(), Failed>;

/// A reported error: its code, which gives the exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Failed(pub Code);

impl Failed {
    /// The exit code of this failure.
    pub fn exit(self) -> u8 {
        exit_code(self.0)
    }

    /// The failure of the two that ends with the higher exit code (the first on a tie).
    pub fn worse(self, other: Failed) -> Failed {
        if other.exit() > self.exit() {
            other
        } else {
            self
        }
    }
}

/// The exit code of an error's code: 3 a numerical failure during a run; 2 usage (a command
/// line that does not apply) or input/output (a file that cannot be read or written, no
/// thread pool); 1 bad input of any kind with a diagnostic (recipe, plan file, scan file,
/// command-line values, a plan refused for its size, a discretisation that cannot be built,
/// an unformatted recipe under `hotm fmt --check`). Success is 0 and a panic (a bug) 101.
pub fn exit_code(code: Code) -> u8 {
    match code {
        Code::Numerical => 3,
        Code::Usage | Code::ReadFile | Code::WriteFile | Code::ThreadPool => 2,
        _ => 1,
    }
}

/// The exit code of a command's outcome.
pub fn outcome_exit_code(outcome: &Outcome) -> u8 {
    match outcome {
        Ok(()) => 0,
        Err(failed) => failed.exit(),
    }
}

/// One line under an error's headline.
#[derive(Clone, Debug, PartialEq)]
enum Line {
    Note(String),
    Help(String),
}

/// An error that is not a recipe or plan diagnostic: a code, a message, and lines of notes
/// and help in the order they print.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub code: Code,
    pub message: String,
    lines: Vec<Line>,
}

impl Problem {
    pub fn new(code: Code, message: impl Into<String>) -> Problem {
        Problem {
            code,
            message: message.into(),
            lines: Vec::new(),
        }
    }

    /// What to try.
    pub fn help(mut self, text: impl Into<String>) -> Problem {
        self.lines.push(Line::Help(text.into()));
        self
    }

    /// A line of detail.
    pub fn note(mut self, text: impl Into<String>) -> Problem {
        self.lines.push(Line::Note(text.into()));
        self
    }

    /// `error[code]: message`, then each line indented (help lines as `help: ...`).
    pub fn text(&self) -> String {
        let mut out = format!("error[{}]: {}\n", self.code, self.message);
        for line in &self.lines {
            match line {
                Line::Note(text) => out.push_str(&format!("  {text}\n")),
                Line::Help(text) => out.push_str(&format!("  help: {text}\n")),
            }
        }
        out
    }

    /// The error in the JSON form of diagnostics (no place in a file; notes follow the
    /// message on lines of their own).
    pub fn json(&self) -> JsonDiagnostic {
        let mut message = self.message.clone();
        let mut help: Vec<&str> = Vec::new();
        for line in &self.lines {
            match line {
                Line::Note(text) => {
                    message.push('\n');
                    message.push_str(text);
                }
                Line::Help(text) => help.push(text),
            }
        }
        JsonDiagnostic {
            code: self.code.as_str(),
            severity: Severity::Error,
            message,
            file: None,
            line: None,
            column: None,
            end_line: None,
            end_column: None,
            label: None,
            help: (!help.is_empty()).then(|| help.join("\n")),
        }
    }

    /// Print the error on stderr; the failure it ends the command with.
    pub fn report(self) -> Failed {
        eprint!("{}", self.text());
        Failed(self.code)
    }
}

/// A file that cannot be read.
pub fn cannot_read(path: &Path, reason: impl std::fmt::Display) -> Problem {
    Problem::new(
        Code::ReadFile,
        format!("cannot read {}: {reason}", path.display()),
    )
}

/// The recipe file that cannot be read.
pub fn load_error(e: &LoadError) -> Problem {
    Problem::new(Code::ReadFile, e.to_string())
}

/// A file that cannot be written.
pub fn cannot_write(path: &Path, reason: impl std::fmt::Display) -> Problem {
    Problem::new(
        Code::WriteFile,
        format!("cannot write {}: {reason}", path.display()),
    )
}

/// A kernel failure: `kernel::numerical` for a failure during the time loop, `kernel::plan`
/// for a plan the kernel cannot run as given; with the kernel's help.
pub fn kernel_error(e: &KernelError) -> Problem {
    Problem::new(hotm::study::kernel_code(e), e.to_string()).help(e.help())
}

/// Print diagnostics (errors and warnings) of a recipe or plan on stderr.
pub fn print_diagnostics(diagnostics: &[Diagnostic], sources: &Sources, color: bool) {
    eprint!("{}", hotm::render(diagnostics, sources, color));
}

/// The failure of input refused by these diagnostics (already printed): the first error's
/// code.
pub fn refused(diagnostics: &[Diagnostic]) -> Failed {
    let code = diagnostics
        .iter()
        .find(|d| d.is_error())
        .map_or(Code::Syntax, |d| d.code);
    Failed(code)
}

/// Print `text` on stdout. A reader that went away (`hotm stdlib | head`) ends the command
/// quietly with `io::write`; another failure to write is reported.
pub fn print_stdout(text: &str) -> Outcome {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Failed(Code::WriteFile)),
        Err(e) => {
            Err(Problem::new(Code::WriteFile, format!("cannot write to stdout: {e}")).report())
        }
    }
}

/// Report an error of the argument parser (clap) with its code: `cli::value` for a value
/// it refused (`--threads 0`, `--levels x`), `cli::usage` for the rest (an unknown flag, a
/// missing argument or command); `--help` and `--version` print and succeed.
pub fn command_line_error(e: &clap::Error) -> Outcome {
    use clap::error::ErrorKind;
    let code = match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            return Ok(());
        }
        ErrorKind::InvalidValue | ErrorKind::ValueValidation => Code::FlagValue,
        _ => Code::Usage,
    };
    let text = e.render().to_string();
    let text = match text.strip_prefix("error: ") {
        Some(rest) => format!("error[{code}]: {rest}"),
        // `hotm` or `hotm study` alone: the help, as the error's detail.
        None => format!("error[{code}]: a command is missing\n\n{text}"),
    };
    eprint!("{text}");
    Err(Failed(code))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes_follow_the_table() {
        assert_eq!(exit_code(Code::Numerical), 3);
        for code in [
            Code::Usage,
            Code::ReadFile,
            Code::WriteFile,
            Code::ThreadPool,
        ] {
            assert_eq!(exit_code(code), 2, "{code}");
        }
        for code in Code::ALL {
            assert_eq!(exit_code(*code), 1, "{code}");
        }
        for code in [
            Code::FlagValue,
            Code::PlanFile,
            Code::Discretization,
            Code::KernelPlan,
            Code::StudySettings,
            Code::StudyReference,
            Code::SweepVary,
            Code::SweepLayerThickness,
            Code::Unformatted,
        ] {
            assert_eq!(exit_code(code), 1, "{code}");
        }
        let (input, io) = (Failed(Code::Syntax), Failed(Code::ReadFile));
        assert_eq!(input.worse(io), io);
        assert_eq!(io.worse(input), io);
    }

    #[test]
    fn a_problem_prints_its_lines_in_order() {
        let p = Problem::new(Code::Numerical, "it failed")
            .help("try less")
            .note("outputs stay valid");
        assert_eq!(
            p.text(),
            "error[kernel::numerical]: it failed\n  help: try less\n  outputs stay valid\n"
        );
        let json = p.json();
        assert_eq!(json.code, "kernel::numerical");
        assert_eq!(json.message, "it failed\noutputs stay valid");
        assert_eq!(json.help.as_deref(), Some("try less"));
    }
}
