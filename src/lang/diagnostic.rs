//! Diagnostics as data (code, message, labelled spans, help) and the one place that renders
//! them: miette reports for people, JSON for tools.
//!
//! Every kind of problem has a stable [`Code`] (`amr::unit_mismatch`); messages are short
//! lowercase phrases without a final period; a likely fix goes into `help`.

use super::span::{Sources, Span};
use serde::Serialize;

/// The stable code of each kind of diagnostic. The string form (`amr::...`) never changes
/// meaning once released; golden tests pin them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Code {
    // Reading and parsing.
    Syntax,
    InvalidNumber,
    // Names and structure.
    UnknownKey,
    DuplicateKey,
    MissingKey,
    UnknownName,
    DuplicateName,
    UnknownFunction,
    UnknownArgument,
    MissingArgument,
    DuplicateArgument,
    UnknownOption,
    TypeMismatch,
    Cycle,
    ImportNotFound,
    ImportCycle,
    NoScene,
    SeveralScenes,
    // Units and arithmetic.
    UnknownUnit,
    UnitMismatch,
    TemperatureUnit,
    BadArithmetic,
    // Values.
    TemperatureOrder,
    TableOrder,
    NonPositive,
    OutOfRange,
    EmptyRegion,
    HatchSpacing,
    ResolutionOrder,
    MissingProperty,
    /// An output or condition needs an operator the recipe turned off.
    PhysicsConflict,
    ScanExpansion,
    ScanFile,
    // Command line.
    SetUnknown,
    SetSyntax,
    MemoryLimit,
    // Warnings.
    HighAbsorptivity,
    LargeSpot,
    CoarseResolution,
    ScanOutsideDomain,
}

impl Code {
    /// All codes, for documentation and for the golden test that wants every one covered.
    pub const ALL: &'static [Code] = &[
        Code::Syntax,
        Code::InvalidNumber,
        Code::UnknownKey,
        Code::DuplicateKey,
        Code::MissingKey,
        Code::UnknownName,
        Code::DuplicateName,
        Code::UnknownFunction,
        Code::UnknownArgument,
        Code::MissingArgument,
        Code::DuplicateArgument,
        Code::UnknownOption,
        Code::TypeMismatch,
        Code::Cycle,
        Code::ImportNotFound,
        Code::ImportCycle,
        Code::NoScene,
        Code::SeveralScenes,
        Code::UnknownUnit,
        Code::UnitMismatch,
        Code::TemperatureUnit,
        Code::BadArithmetic,
        Code::TemperatureOrder,
        Code::TableOrder,
        Code::NonPositive,
        Code::OutOfRange,
        Code::EmptyRegion,
        Code::HatchSpacing,
        Code::ResolutionOrder,
        Code::MissingProperty,
        Code::PhysicsConflict,
        Code::ScanExpansion,
        Code::ScanFile,
        Code::SetUnknown,
        Code::SetSyntax,
        Code::MemoryLimit,
        Code::HighAbsorptivity,
        Code::LargeSpot,
        Code::CoarseResolution,
        Code::ScanOutsideDomain,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Code::Syntax => "amr::syntax",
            Code::InvalidNumber => "amr::invalid_number",
            Code::UnknownKey => "amr::unknown_key",
            Code::DuplicateKey => "amr::duplicate_key",
            Code::MissingKey => "amr::missing_key",
            Code::UnknownName => "amr::unknown_name",
            Code::DuplicateName => "amr::duplicate_name",
            Code::UnknownFunction => "amr::unknown_function",
            Code::UnknownArgument => "amr::unknown_argument",
            Code::MissingArgument => "amr::missing_argument",
            Code::DuplicateArgument => "amr::duplicate_argument",
            Code::UnknownOption => "amr::unknown_option",
            Code::TypeMismatch => "amr::type_mismatch",
            Code::Cycle => "amr::cycle",
            Code::ImportNotFound => "amr::import_not_found",
            Code::ImportCycle => "amr::import_cycle",
            Code::NoScene => "amr::no_scene",
            Code::SeveralScenes => "amr::several_scenes",
            Code::UnknownUnit => "amr::unknown_unit",
            Code::UnitMismatch => "amr::unit_mismatch",
            Code::TemperatureUnit => "amr::temperature_unit",
            Code::BadArithmetic => "amr::bad_arithmetic",
            Code::TemperatureOrder => "amr::temperature_order",
            Code::TableOrder => "amr::table_order",
            Code::NonPositive => "amr::non_positive",
            Code::OutOfRange => "amr::out_of_range",
            Code::EmptyRegion => "amr::empty_region",
            Code::HatchSpacing => "amr::hatch_spacing",
            Code::ResolutionOrder => "amr::resolution_order",
            Code::MissingProperty => "amr::missing_property",
            Code::PhysicsConflict => "amr::physics_conflict",
            Code::ScanExpansion => "amr::scan_expansion",
            Code::ScanFile => "amr::scan_file",
            Code::SetUnknown => "amr::set_unknown",
            Code::SetSyntax => "amr::set_syntax",
            Code::MemoryLimit => "amr::memory_limit",
            Code::HighAbsorptivity => "amr::high_absorptivity",
            Code::LargeSpot => "amr::large_spot",
            Code::CoarseResolution => "amr::coarse_resolution",
            Code::ScanOutsideDomain => "amr::scan_outside_domain",
        }
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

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

/// One problem found in a recipe.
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
        }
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

/// The help "did you mean `x`?" for the candidate nearest `word`, if one is near enough.
pub fn did_you_mean_help<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    did_you_mean(word, candidates).map(|s| format!("did you mean `{s}`?"))
}

/// The closest candidate to `word` by edit distance, when close enough to be a likely typo.
pub fn did_you_mean<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let lower = word.to_lowercase();
    let mut best: Option<(usize, &str)> = None;
    for candidate in candidates {
        let distance = edit_distance(&lower, &candidate.to_lowercase());
        let limit = (candidate.chars().count().max(word.chars().count()) / 3).max(1);
        if distance <= limit && best.is_none_or(|(d, _)| distance < d) {
            best = Some((distance, candidate));
        }
    }
    best.map(|(_, c)| c)
}

/// Levenshtein distance in characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    let mut current = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        current[0] = i;
        for j in 1..=b.len() {
            let substitution = previous[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            current[j] = substitution.min(previous[j] + 1).min(current[j - 1] + 1);
        }
        std::mem::swap(&mut previous, &mut current);
    }
    previous[b.len()]
}

/// Render diagnostics as miette reports, one after another. `color` off gives plain text
/// (the form the snapshot tests pin).
pub fn render(diagnostics: &[Diagnostic], sources: &Sources, color: bool) -> String {
    use miette::{GraphicalReportHandler, GraphicalTheme};
    let theme = if color {
        GraphicalTheme::unicode()
    } else {
        GraphicalTheme::unicode_nocolor()
    };
    let handler = GraphicalReportHandler::new_themed(theme)
        .with_links(false)
        .with_width(100);
    let mut out = String::new();
    for diagnostic in diagnostics {
        let report = MietteReport::new(diagnostic, sources);
        if handler.render_report(&mut out, &report).is_err() {
            out.push_str(&format!("{}: {}\n", diagnostic.code, diagnostic.message));
        }
    }
    out
}

/// A diagnostic bound to its source text, in the shape miette renders.
struct MietteReport {
    code: Code,
    severity: Severity,
    message: String,
    help: Option<String>,
    source: Option<miette::NamedSource<String>>,
    labels: Vec<miette::LabeledSpan>,
}

impl MietteReport {
    fn new(diagnostic: &Diagnostic, sources: &Sources) -> Self {
        let mut labels = Vec::new();
        let mut source = None;
        if let Some(primary) = &diagnostic.primary {
            let file = sources.get(primary.span.file);
            source = Some(miette::NamedSource::new(
                file.name.clone(),
                file.text.clone(),
            ));
            labels.push(miette::LabeledSpan::new_primary_with_span(
                Some(primary.text.clone()),
                (primary.span.start, primary.span.len()),
            ));
            // miette shows one source per report: secondary labels in other files are
            // mentioned in the help instead.
            for label in &diagnostic.secondary {
                if label.span.file == primary.span.file {
                    labels.push(miette::LabeledSpan::new_with_span(
                        Some(label.text.clone()),
                        (label.span.start, label.span.len()),
                    ));
                }
            }
        }
        let mut help = diagnostic.help.clone();
        if let Some(primary) = &diagnostic.primary {
            for label in &diagnostic.secondary {
                if label.span.file != primary.span.file {
                    let (line, column) = sources.line_column(label.span.file, label.span.start);
                    let note = format!(
                        "{}: {}:{}:{}",
                        label.text,
                        sources.get(label.span.file).name,
                        line,
                        column
                    );
                    help = Some(match help {
                        Some(h) => format!("{h}\n{note}"),
                        None => note,
                    });
                }
            }
        }
        MietteReport {
            code: diagnostic.code,
            severity: diagnostic.severity,
            message: diagnostic.message.clone(),
            help,
            source,
            labels,
        }
    }
}

impl std::fmt::Debug for MietteReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.code, self.message)
    }
}

impl std::fmt::Display for MietteReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for MietteReport {}

impl miette::Diagnostic for MietteReport {
    fn code<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        Some(Box::new(self.code.as_str()))
    }

    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }

    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn std::fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        self.source.as_ref().map(|s| s as &dyn miette::SourceCode)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        if self.labels.is_empty() {
            None
        } else {
            Some(Box::new(self.labels.iter().cloned()))
        }
    }
}

/// A diagnostic in the machine-readable form of `hotm check --format json`.
#[derive(Clone, Debug, Serialize)]
pub struct JsonDiagnostic {
    pub code: &'static str,
    pub severity: Severity,
    pub message: String,
    pub file: Option<String>,
    /// 1-based line and column of the primary span's start.
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub end_line: Option<usize>,
    pub end_column: Option<usize>,
    pub label: Option<String>,
    pub help: Option<String>,
}

impl JsonDiagnostic {
    pub fn new(diagnostic: &Diagnostic, sources: &Sources) -> Self {
        let (file, start, end) = match &diagnostic.primary {
            Some(label) => (
                Some(sources.get(label.span.file).name.clone()),
                Some(sources.line_column(label.span.file, label.span.start)),
                Some(sources.line_column(label.span.file, label.span.end)),
            ),
            None => (None, None, None),
        };
        JsonDiagnostic {
            code: diagnostic.code.as_str(),
            severity: diagnostic.severity,
            message: diagnostic.message.clone(),
            file,
            line: start.map(|s| s.0),
            column: start.map(|s| s.1),
            end_line: end.map(|e| e.0),
            end_column: end.map(|e| e.1),
            label: diagnostic.primary.as_ref().map(|l| l.text.clone()),
            help: diagnostic.help.clone(),
        }
    }
}
