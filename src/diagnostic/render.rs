//! The one place that renders diagnostics: miette reports for people (a file with a very long
//! line shown shortened around the labels, `excerpt`), JSON for tools.

use super::excerpt::Excerpt;
use super::span::Sources;
use super::{Code, Diagnostic, Label, Severity};
use serde::Serialize;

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
    source: Option<Box<dyn miette::SourceCode>>,
    labels: Vec<miette::LabeledSpan>,
}

impl MietteReport {
    fn new(diagnostic: &Diagnostic, sources: &Sources) -> Self {
        let mut labels = Vec::new();
        let mut source: Option<Box<dyn miette::SourceCode>> = None;
        if let Some(primary) = &diagnostic.primary {
            let file = sources.get(primary.span.file);
            // miette shows one source per report: secondary labels in other files are
            // mentioned in the help instead.
            let same_file: Vec<&Label> = diagnostic
                .secondary
                .iter()
                .filter(|l| l.span.file == primary.span.file)
                .collect();
            let ends: Vec<usize> = std::iter::once(primary)
                .chain(same_file.iter().copied())
                .flat_map(|l| [l.span.start, l.span.end])
                .collect();
            // A file with a very long line is shown shortened around the labels.
            let excerpt = Excerpt::new(&file.name, &file.text, &ends);
            let place = |l: &Label| match &excerpt {
                Some(e) => {
                    let (start, end) = (e.to_excerpt(l.span.start), e.to_excerpt(l.span.end));
                    (start, end.saturating_sub(start))
                }
                None => (l.span.start, l.span.len()),
            };
            labels.push(miette::LabeledSpan::new_primary_with_span(
                Some(primary.text.clone()),
                place(primary),
            ));
            for label in same_file {
                labels.push(miette::LabeledSpan::new_with_span(
                    Some(label.text.clone()),
                    place(label),
                ));
            }
            source = Some(match excerpt {
                Some(e) => Box::new(e),
                None => Box::new(miette::NamedSource::new(
                    file.name.clone(),
                    file.text.clone(),
                )),
            });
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
        self.source.as_deref()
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
