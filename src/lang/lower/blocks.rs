//! Blocks of `key = value` entries: keys checked against the block's list with did-you-mean,
//! duplicates, missing `=`, missing keys, and typed reads of one key.

use super::Lowerer;
use crate::diagnostic::span::{FileId, Span};
use crate::diagnostic::{did_you_mean, did_you_mean_help, Code, Diagnostic};
use crate::lang::recipe::Spanned;
use crate::lang::syntax::{Block, Entry, Expr, ExprKind, Ident};
use crate::lang::units::Dim;
use std::collections::HashMap;

impl<'w> Lowerer<'w> {
    /// Index a block's entries by key, reporting unknown and duplicate keys. Labelled blocks
    /// (`boundary top`) are identified by key and label.
    pub(super) fn entries<'b>(
        &mut self,
        block: &'b Block,
        allowed: &[&str],
        context: &str,
    ) -> Vec<&'b Entry> {
        let mut seen: HashMap<String, Span> = HashMap::new();
        let mut out = Vec::new();
        for entry in &block.entries {
            let (key, label) = match entry {
                Entry::Assign { key, .. } => (key, None),
                Entry::Block { key, label, .. } => (key, label.as_ref()),
                Entry::Bare(expr) => {
                    out.push(entry);
                    let _ = expr;
                    continue;
                }
            };
            if !allowed.contains(&key.name.as_str()) {
                if let Some(suggestion) = did_you_mean(&key.name, allowed.iter().copied()) {
                    self.present_keys
                        .insert((context.to_string(), suggestion.to_string()));
                }
                let help = did_you_mean_help(&key.name, allowed.iter().copied())
                    .unwrap_or_else(|| format!("{context} takes: {}", allowed.join(", ")));
                self.error(
                    Diagnostic::error(
                        Code::UnknownKey,
                        format!("unknown key `{}` in {context}", key.name),
                        key.span,
                        "unknown key",
                    )
                    .with_help(help),
                );
                continue;
            }
            self.present_keys
                .insert((context.to_string(), key.name.clone()));
            let identity = match label {
                Some(l) => format!("{} {}", key.name, l.name),
                None => key.name.clone(),
            };
            let span = label.map_or(key.span, |l| key.span.to(l.span));
            if let Some(first) = seen.get(&identity) {
                self.error(
                    Diagnostic::error(
                        Code::DuplicateKey,
                        format!("`{identity}` is set twice in {context}"),
                        span,
                        "set again here",
                    )
                    .with_label(*first, "first set here")
                    .with_help("remove one of them"),
                );
                continue;
            }
            seen.insert(identity, span);
            out.push(entry);
        }
        out
    }

    /// The value expression of `key = value` among `entries`.
    pub(super) fn assigned<'b>(
        &mut self,
        entries: &[&'b Entry],
        key: &str,
    ) -> Option<(&'b Expr, &'b Ident, Option<String>)> {
        for entry in entries {
            match entry {
                Entry::Assign {
                    key: k,
                    value,
                    source,
                } if k.name == key => {
                    return Some((value, k, source.as_ref().map(|s| s.0.clone())));
                }
                Entry::Block { key: k, .. } if k.name == key => {
                    self.error(
                        Diagnostic::error(
                            Code::TypeMismatch,
                            format!("`{key}` takes a value, not a block"),
                            k.span,
                            "block here",
                        )
                        .with_help(format!("write `{key} = ...`")),
                    );
                    return None;
                }
                _ => {}
            }
        }
        None
    }

    pub(super) fn block_entry<'b>(
        &mut self,
        entries: &[&'b Entry],
        key: &str,
    ) -> Option<(&'b Ident, &'b Block)> {
        for entry in entries {
            match entry {
                Entry::Block { key: k, body, .. } if k.name == key => return Some((k, body)),
                Entry::Assign { key: k, .. } if k.name == key => {
                    self.error(
                        Diagnostic::error(
                            Code::TypeMismatch,
                            format!("`{key}` is a block, not a value"),
                            k.span,
                            "value here",
                        )
                        .with_help(format!("write `{key} {{ ... }}`")),
                    );
                    return None;
                }
                _ => {}
            }
        }
        None
    }

    pub(super) fn reject_bare(&mut self, entries: &[&Entry], context: &str) {
        let mut skip_next = false;
        for (i, entry) in entries.iter().enumerate() {
            let Entry::Bare(expr) = entry else {
                skip_next = false;
                continue;
            };
            if std::mem::take(&mut skip_next) {
                continue;
            }
            // `power 150 W`: a name and then a value, with the `=` left out.
            if let (ExprKind::Name(name), Some(Entry::Bare(value))) =
                (&expr.kind, entries.get(i + 1))
            {
                self.present_keys
                    .insert((context.to_string(), name.clone()));
                let gap = Span::new(
                    expr.span.file,
                    expr.span.end,
                    value.span.start.max(expr.span.end),
                );
                self.error(
                    Diagnostic::error(
                        Code::Syntax,
                        format!("missing `=` after `{name}`"),
                        gap,
                        "`=` here",
                    )
                    .with_help(format!(
                        "write `{name} = {}`",
                        self.sources.text(value.span)
                    )),
                );
                skip_next = true;
                continue;
            }
            self.error(
                Diagnostic::error(
                    Code::Syntax,
                    format!("expected `key = value` in {context}"),
                    expr.span,
                    "not an entry",
                )
                .with_help("entries of a block are `key = value` or `key { ... }`"),
            );
        }
    }

    /// Report `key` missing from a block (with `example` as the help) unless the block has an
    /// entry of that name (whether value or block: a wrong kind is reported where it is read).
    pub(super) fn require_key(
        &mut self,
        entries: &[&Entry],
        at: &Ident,
        key: &str,
        context: &str,
        example: &str,
    ) {
        if self.assigned_silent(entries, key).is_none() {
            self.missing(at, key, context, example);
        }
    }

    /// The sub-block `key`, or None after reporting it missing (with `example` as the help).
    pub(super) fn required_block<'b>(
        &mut self,
        entries: &[&'b Entry],
        at: &Ident,
        key: &str,
        context: &str,
        example: &str,
    ) -> Option<(&'b Ident, &'b Block)> {
        let found = self.block_entry(entries, key);
        if found.is_none() {
            self.missing(at, key, context, example);
        }
        found
    }

    pub(super) fn missing(&mut self, at: &Ident, key: &str, context: &str, example: &str) {
        if self
            .present_keys
            .contains(&(context.to_string(), key.to_string()))
        {
            return;
        }
        self.error(
            Diagnostic::error(
                Code::MissingKey,
                format!("missing `{key}` in {context}"),
                at.span,
                format!("needs `{key}`"),
            )
            .with_help(format!("add `{example}`")),
        );
    }

    /// `key = value` evaluated as a quantity of `dim`; None when absent or bad.
    pub(super) fn key_quantity(
        &mut self,
        scope: FileId,
        entries: &[&Entry],
        key: &str,
        dim: Dim,
    ) -> Option<Spanned<f64>> {
        let (expr, _, _) = self.assigned(entries, key)?;
        let v = self.eval(scope, expr);
        self.want_quantity(scope, v, dim, &format!("`{key}`"))
    }

    pub(super) fn assigned_silent<'b>(
        &self,
        entries: &[&'b Entry],
        key: &str,
    ) -> Option<&'b Entry> {
        entries.iter().copied().find(|e| match e {
            Entry::Assign { key: k, .. } | Entry::Block { key: k, .. } => k.name == key,
            Entry::Bare(_) => false,
        })
    }
}
