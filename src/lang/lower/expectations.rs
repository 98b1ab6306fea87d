//! Expectations on an evaluated value (a quantity of a dimension, a word among options, a
//! string, point, list, scan, region, count), each reporting what it found instead.

use super::Lowerer;
use crate::diagnostic::span::FileId;
use crate::diagnostic::{did_you_mean_help, Code, Diagnostic};
use crate::lang::recipe::{ScanValue, Spanned};
use crate::lang::units::Dim;
use crate::lang::value::{SpannedValue, Value};
use crate::scan::Region;

impl<'w> Lowerer<'w> {
    /// A quantity of dimension `dim`, or a diagnostic.
    pub(super) fn want_quantity(
        &mut self,
        scope: FileId,
        sv: Option<SpannedValue>,
        dim: Dim,
        what: &str,
    ) -> Option<Spanned<f64>> {
        let sv = sv?;
        match &sv.value {
            Value::Quantity(q) if q.dim == dim => Some(Spanned::new(q.value, sv.span)),
            Value::Quantity(q) => {
                let help = if q.dim == Dim::NONE {
                    format!("add a unit: {what} is {}", dim.describe())
                } else if dim == Dim::NONE {
                    format!("{what} is a plain number without unit")
                } else {
                    format!("{what} is {}", dim.describe())
                };
                let mut d = Diagnostic::error(
                    Code::UnitMismatch,
                    format!("expected {}, found {}", dim.describe(), q.dim.describe()),
                    sv.span,
                    format!("this is {}", q.dim.describe()),
                )
                .with_help(help);
                if let Some(origin) = sv.origin {
                    d = d.with_label(origin, "defined here");
                }
                self.error(d);
                None
            }
            Value::Word(w) => {
                let w = w.clone();
                self.unknown_word(scope, &w, sv.span, sv.origin);
                None
            }
            other => {
                let kind = other.kind();
                self.error(Diagnostic::error(
                    Code::TypeMismatch,
                    format!("expected {}, found {kind}", dim.describe()),
                    sv.span,
                    format!("this is {kind}"),
                ));
                None
            }
        }
    }

    /// One of the given option words.
    pub(super) fn want_word(
        &mut self,
        sv: Option<SpannedValue>,
        options: &[&str],
        what: &str,
    ) -> Option<Spanned<String>> {
        let sv = sv?;
        match &sv.value {
            Value::Word(w) if options.contains(&w.as_str()) => {
                Some(Spanned::new(w.clone(), sv.span))
            }
            Value::Word(w) => {
                let help = did_you_mean_help(w, options.iter().copied())
                    .unwrap_or_else(|| format!("{what} is one of: {}", options.join(", ")));
                self.error(
                    Diagnostic::error(
                        Code::UnknownOption,
                        format!("unknown {what} `{w}`"),
                        sv.span,
                        "not an option",
                    )
                    .with_help(help),
                );
                None
            }
            other => {
                let kind = other.kind();
                self.error(
                    Diagnostic::error(
                        Code::TypeMismatch,
                        format!("expected {what}, found {kind}"),
                        sv.span,
                        format!("this is {kind}"),
                    )
                    .with_help(format!("{what} is one of: {}", options.join(", "))),
                );
                None
            }
        }
    }

    pub(super) fn want_string(&mut self, sv: Option<SpannedValue>, what: &str) -> Option<String> {
        let sv = sv?;
        match sv.value {
            Value::Str(s) => Some(s),
            other => {
                let kind = other.kind();
                self.error(
                    Diagnostic::error(
                        Code::TypeMismatch,
                        format!("expected a string, found {kind}"),
                        sv.span,
                        format!("this is {kind}"),
                    )
                    .with_help(format!("{what} is text in double quotes")),
                );
                None
            }
        }
    }

    /// A point: a tuple of two or three lengths (z defaults to 0, the top face).
    pub(super) fn want_point(
        &mut self,
        scope: FileId,
        sv: Option<SpannedValue>,
    ) -> Option<[f64; 3]> {
        let sv = sv?;
        let Value::Tuple(items) = &sv.value else {
            let kind = sv.value.kind();
            self.error(
                Diagnostic::error(
                    Code::TypeMismatch,
                    format!("expected a point, found {kind}"),
                    sv.span,
                    format!("this is {kind}"),
                )
                .with_help("a point is a tuple of lengths: `(x, y)` or `(x, y, z)`, e.g. `(0.35 mm, 0 mm)`"),
            );
            return None;
        };
        if items.len() != 2 && items.len() != 3 {
            self.error(
                Diagnostic::error(
                    Code::TypeMismatch,
                    format!(
                        "expected a point of 2 or 3 coordinates, found {}",
                        items.len()
                    ),
                    sv.span,
                    "wrong number of coordinates",
                )
                .with_help("a point is `(x, y)` or `(x, y, z)`"),
            );
            return None;
        }
        let mut point = [0.0; 3];
        let mut ok = true;
        for (i, item) in items.iter().enumerate() {
            match self.want_quantity(scope, Some(item.clone()), Dim::LENGTH, "a coordinate") {
                Some(v) => point[i] = v.value,
                None => ok = false,
            }
        }
        ok.then_some(point)
    }

    pub(super) fn want_list(
        &mut self,
        sv: Option<SpannedValue>,
        what: &str,
    ) -> Option<Vec<SpannedValue>> {
        let sv = sv?;
        match sv.value {
            Value::List(items) => Some(items),
            other => {
                let kind = other.kind();
                self.error(
                    Diagnostic::error(
                        Code::TypeMismatch,
                        format!("expected a list, found {kind}"),
                        sv.span,
                        format!("this is {kind}"),
                    )
                    .with_help(format!(
                        "{what} is a list in square brackets: `[a, b, ...]`"
                    )),
                );
                None
            }
        }
    }

    pub(super) fn want_scan(&mut self, sv: Option<SpannedValue>) -> Option<ScanValue> {
        let sv = sv?;
        match sv.value {
            Value::Scan(s) => Some(s),
            Value::Word(w) => {
                let names: Vec<String> = self.scan_index.keys().cloned().collect();
                let help = did_you_mean_help(&w, names.iter().map(String::as_str))
                    .unwrap_or_else(|| {
                        "name a scan defined with `scan NAME = ...`, or write one, e.g. `track(...)`".into()
                    });
                self.error(
                    Diagnostic::error(
                        Code::UnknownName,
                        format!("unknown scan `{w}`"),
                        sv.span,
                        "not defined",
                    )
                    .with_help(help),
                );
                None
            }
            other => {
                let kind = other.kind();
                self.error(Diagnostic::error(
                    Code::TypeMismatch,
                    format!("expected a scan, found {kind}"),
                    sv.span,
                    format!("this is {kind}"),
                ));
                None
            }
        }
    }

    pub(super) fn want_region(&mut self, sv: Option<SpannedValue>) -> Option<Spanned<Region>> {
        let sv = sv?;
        match sv.value {
            Value::Region(r) => Some(Spanned::new(r, sv.span)),
            other => {
                let kind = other.kind();
                self.error(
                    Diagnostic::error(
                        Code::TypeMismatch,
                        format!("expected a region, found {kind}"),
                        sv.span,
                        format!("this is {kind}"),
                    )
                    .with_help("a region is `rect(W, H)`, `rect(W, H, center = (x, y))` or `polygon([P, P, P])`"),
                );
                None
            }
        }
    }

    pub(super) fn want_count(
        &mut self,
        scope: FileId,
        sv: Option<SpannedValue>,
        what: &str,
    ) -> Option<Spanned<u32>> {
        let q = self.want_quantity(scope, sv, Dim::NONE, what)?;
        if q.value.fract() != 0.0 || q.value < 1.0 || q.value > 1e6 {
            self.error(Diagnostic::error(
                Code::OutOfRange,
                format!("{what} must be a whole number from 1 to 1000000"),
                q.span,
                "not a positive whole number",
            ));
            return None;
        }
        Some(Spanned::new(q.value as u32, q.span))
    }
}
