//! Library names: every used file is reachable under its file name (`use lab/scans` makes
//! `scans.islands`, `scans.hatch`), so what two libraries define never collides silently; a
//! bare name that two libraries define is refused as ambiguous with both places shown.

use super::Lowerer;
use crate::diagnostic::span::{FileId, Span};
use crate::diagnostic::{did_you_mean_help, Code, Diagnostic};

/// A definition reached as `library.name`.
#[derive(Clone, Copy, Debug)]
pub(super) enum Qualified {
    Let(usize),
    Material(usize),
    Scan(usize),
}

/// The library name of a `use` path: its last part without `.amr` (`materials/in625` ->
/// `in625`).
pub(super) fn library_name(path: &str) -> String {
    let last = path.rsplit('/').next().unwrap_or(path);
    last.strip_suffix(".amr").unwrap_or(last).to_string()
}

impl<'w> Lowerer<'w> {
    /// Record the library name of a used file; two different files under one name are
    /// refused at the second `use`.
    pub(super) fn register_namespace(&mut self, path: &str, span: Span, id: FileId) {
        let name = library_name(path);
        match self.namespaces.get(&name) {
            Some(&other) if other != id => {
                let other_name = self.sources.get(other).name.clone();
                let this_name = self.sources.get(id).name.clone();
                self.error(
                    Diagnostic::error(
                        Code::LibraryNameClash,
                        format!("two used libraries are both named `{name}`"),
                        span,
                        format!("this is {this_name}"),
                    )
                    .with_help(format!(
                        "`{name}` is already {other_name}; a library is reached by its file name (`{name}.x`), so rename one of the files"
                    )),
                );
            }
            Some(_) => {}
            None => {
                self.namespaces.insert(name, id);
            }
        }
    }

    /// Whether `name` is the name of a used library.
    pub(super) fn is_library(&self, name: &str) -> bool {
        self.namespaces.contains_key(name)
    }

    /// `library.name` to its definition; None (reported) when the library is not used or
    /// does not define the name. `span` is the whole dotted name.
    pub(super) fn qualified(&mut self, library: &str, name: &str, span: Span) -> Option<Qualified> {
        let Some(&file) = self.namespaces.get(library) else {
            let names: Vec<String> = self.namespaces.keys().cloned().collect();
            let help = did_you_mean_help(library, names.iter().map(String::as_str))
                .unwrap_or_else(|| format!("`use` the library first: `use {library}`"));
            self.error(
                Diagnostic::error(
                    Code::UnknownName,
                    format!("no library `{library}` is used"),
                    span,
                    "not a used library",
                )
                .with_help(help),
            );
            return None;
        };
        if let Some(&i) = self.let_index.get(&(file, name.to_string())) {
            return Some(Qualified::Let(i));
        }
        if let Some(&i) = self.material_by_file.get(&(file, name.to_string())) {
            return Some(Qualified::Material(i));
        }
        if let Some(&i) = self.scan_by_file.get(&(file, name.to_string())) {
            return Some(Qualified::Scan(i));
        }
        let mut names: Vec<String> = self
            .lets
            .iter()
            .filter(|l| l.scope == file)
            .map(|l| l.name.name.clone())
            .collect();
        names.extend(
            self.materials
                .iter()
                .filter(|m| m.scope == file)
                .map(|m| m.name.name.clone()),
        );
        names.extend(
            self.scans
                .iter()
                .filter(|m| m.scope == file)
                .map(|m| m.name.name.clone()),
        );
        let file_name = self.sources.get(file).name.clone();
        let help = did_you_mean_help(name, names.iter().map(String::as_str)).unwrap_or_else(|| {
            if names.is_empty() {
                format!("{file_name} defines nothing")
            } else {
                format!("{file_name} defines: {}", names.join(", "))
            }
        });
        self.error(
            Diagnostic::error(
                Code::UnknownName,
                format!("library `{library}` has no `{name}`"),
                span,
                "not defined there",
            )
            .with_help(help),
        );
        None
    }

    /// Refuse a bare material or scan name that several libraries define (true: reported).
    pub(super) fn refuse_ambiguous(&mut self, name: &str, span: Span) -> bool {
        let Some(places) = self.ambiguous.get(name).cloned() else {
            return false;
        };
        let mut qualified = Vec::new();
        let mut d = Diagnostic::error(
            Code::AmbiguousName,
            format!("`{name}` is defined by {} used libraries", places.len()),
            span,
            "which one?",
        );
        for place in &places {
            let library = self
                .namespaces
                .iter()
                .find(|(_, f)| **f == place.span.file)
                .map(|(n, _)| n.clone())
                .unwrap_or_default();
            d = d.with_label(place.span, format!("defined in `{library}` here"));
            qualified.push(format!("`{library}.{name}`"));
        }
        self.error(d.with_help(format!("name the library: {}", qualified.join(" or "))));
        true
    }

    /// The key a material is known by in the lowered recipe: its name, or `library.name` when
    /// several libraries define the name.
    pub(super) fn material_key(&self, index: usize) -> String {
        let m = &self.materials[index];
        if !self.ambiguous.contains_key(&m.name.name) {
            return m.name.name.clone();
        }
        let library = self
            .namespaces
            .iter()
            .find(|(_, f)| **f == m.scope)
            .map(|(n, _)| n.clone())
            .unwrap_or_default();
        format!("{library}.{}", m.name.name)
    }
}
