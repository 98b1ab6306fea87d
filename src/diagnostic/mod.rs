//! Diagnostics as data (code, message, labelled spans, help), shared by every stage that can
//! refuse an input: the recipe front end (`lang`), the compiler (`compile`) and plan validation
//! (`plan::validate`). Rendering (miette for people, JSON for tools) is in `render`.
//!
//! Every kind of problem has a stable [`Code`] (`amr::unit_mismatch`); messages are short
//! lowercase phrases without a final period; a likely fix goes into `help`. A diagnostic about
//! a plan rather than a source text has no span (`Diagnostic::detached`) and names the plan
//! field in its message.

mod code;
mod excerpt;
mod render;
pub mod span;
mod suggest;

pub use code::Code;
pub use render::{render, JsonDiagnostic};
pub use span::{FileId, Origin, SourceFile, Sources, Span};
pub use suggest::{did_you_mean, did_you_mean_help, edit_distance};

use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    Error,
    Warning,
}

/// A span with a short text saying what is there.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub text: String,
}

/// One problem found in a recipe or a plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub code: Code,
    pub severity: Severity,
    /// Short lowercase phrase, no final period.
    pub message: String,
    /// The exact text at fault. None only for problems with no place in a file (usage).
    pub primary: Option<Label>,
    /// Related places ("declared here", "first set here").
    pub secondary: Vec<Label>,
    pub help: Option<String>,
    /// For a diagnostic about a plan (`plan::validate`): the plan fields at fault, such as
    /// `resolution.finest_m`, so that the compiler, which knows the recipe text each field came
    /// from, can point at it. Empty for diagnostics about a source text.
    pub plan_fields: Vec<String>,
}

impl Diagnostic {
    pub fn error(
        code: Code,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            code,
            severity: Severity::Error,
            message: message.into(),
            primary: Some(Label {
                span,
                text: label.into(),
            }),
            secondary: Vec::new(),
            help: None,
            plan_fields: Vec::new(),
        }
    }

    pub fn warning(
        code: Code,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message, span, label)
        }
    }

    /// A problem with no place in a source file (for example a command-line value).
    pub fn detached(code: Code, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: Severity::Error,
            message: message.into(),
            primary: None,
            secondary: Vec::new(),
            help: None,
            plan_fields: Vec::new(),
        }
    }

    /// The same diagnostic as a warning.
    pub fn as_warning(mut self) -> Self {
        self.severity = Severity::Warning;
        self
    }

    /// Name the plan fields the diagnostic is about (see [`Diagnostic::plan_fields`]).
    pub fn with_plan_fields(mut self, fields: &[&str]) -> Self {
        self.plan_fields = fields.iter().map(|f| f.to_string()).collect();
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn with_maybe_help(mut self, help: Option<String>) -> Self {
        self.help = help;
        self
    }

    pub fn with_label(mut self, span: Span, text: impl Into<String>) -> Self {
        self.secondary.push(Label {
            span,
            text: text.into(),
        });
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// True when any diagnostic is an error (warnings allow a run).
pub fn has_errors(diagnostics: &[Diagnostic]) -> bool {
    diagnostics.iter().any(Diagnostic::is_error)
}
