//! Files and `use` imports: parse each file once, resolve `use` from the file's folder, then
//! the folders of the library path (`World::lib_path`), then the standard library, and report
//! missing files and import cycles.

use super::{FileDir, FileInfo, ImportKey, Lowerer};
use crate::diagnostic::span::{FileId, Origin, Span};
use crate::diagnostic::{did_you_mean, Code, Diagnostic};
use crate::lang::syntax;
use crate::lang::syntax::Item;
use crate::lang::world::{join_stdlib, normalize};
use std::path::{Path, PathBuf};
use std::rc::Rc;

impl<'w> Lowerer<'w> {
    pub(super) fn add_source(
        &mut self,
        name: String,
        origin: Origin,
        text: String,
        dir: FileDir,
    ) -> FileId {
        let id = self.sources.add(name, origin, text);
        self.files.push(FileInfo { syntax: None, dir });
        id
    }

    pub(super) fn load_file(
        &mut self,
        key: ImportKey,
        name: String,
        origin: Origin,
        text: String,
        dir: FileDir,
        stack: &mut Vec<(ImportKey, Span)>,
    ) -> FileId {
        let id = self.add_source(name, origin, text, dir);
        self.loaded.insert(key.clone(), id);
        let parsed = syntax::parse(id, &self.sources.get(id).text);
        let file = match parsed {
            Ok(file) => Rc::new(file),
            Err(d) => {
                self.error(d);
                return id;
            }
        };
        self.files[id.0 as usize].syntax = Some(file.clone());
        stack.push((key, Span::default()));
        for item in &file.items {
            if let Item::Use { path, span } = item {
                if let Some(last) = stack.last_mut() {
                    last.1 = *span;
                }
                self.resolve_use(id, path, *span, stack);
            }
        }
        stack.pop();
        id
    }

    pub(super) fn resolve_use(
        &mut self,
        from: FileId,
        path: &str,
        span: Span,
        stack: &mut Vec<(ImportKey, Span)>,
    ) {
        let relative = if path.ends_with(".amr") {
            path.to_string()
        } else {
            format!("{path}.amr")
        };
        let dir = self.files[from.0 as usize].dir.clone();
        let mut searched = Vec::new();
        // The recipe's own folder first.
        let mut found: Option<(ImportKey, String, Origin, String, FileDir)> = None;
        match &dir {
            FileDir::Disk(d) => {
                let candidate = normalize(&d.join(&relative));
                searched.push(candidate.display().to_string());
                found = self.disk_candidate(candidate, stack);
            }
            FileDir::Stdlib(d) => {
                let candidate = join_stdlib(d, &relative);
                if !d.is_empty() {
                    searched.push(format!("stdlib/{candidate}"));
                    found = self.stdlib_candidate(&candidate, stack);
                }
            }
            FileDir::None => {}
        }
        if !matches!(dir, FileDir::Stdlib(_)) {
            for lib in self.world.lib_path() {
                if found.is_some() {
                    break;
                }
                let candidate = normalize(&lib.join(&relative));
                searched.push(candidate.display().to_string());
                found = self.disk_candidate(candidate, stack);
            }
        }
        if found.is_none() {
            let candidate = join_stdlib("", &relative);
            searched.push(format!("stdlib/{candidate}"));
            found = self.stdlib_candidate(&candidate, stack);
        }
        let Some((key, name, origin, text, file_dir)) = found else {
            let names: Vec<String> = self
                .world
                .stdlib_files()
                .into_iter()
                .map(|(p, _)| p.trim_end_matches(".amr").to_string())
                .collect();
            let help = match did_you_mean(path, names.iter().map(String::as_str)) {
                Some(s) => format!("did you mean `use {s}`? (searched {})", searched.join(", ")),
                None => format!("searched {}", searched.join(", ")),
            };
            self.import_failed = true;
            self.error(
                Diagnostic::error(
                    Code::ImportNotFound,
                    format!("cannot find `{path}`"),
                    span,
                    "not found",
                )
                .with_help(help),
            );
            return;
        };
        if let Some(position) = stack.iter().position(|(k, _)| *k == key) {
            let mut chain: Vec<String> = stack[position..]
                .iter()
                .map(|(k, _)| short_name(&k.display()))
                .collect();
            chain.push(short_name(&key.display()));
            let mut d = Diagnostic::error(
                Code::ImportCycle,
                format!("import cycle: {}", chain.join(" -> ")),
                span,
                "this `use` closes the cycle",
            )
            .with_help(
                "remove one of the `use`s; a file cannot use itself, directly or through others",
            );
            for (_, use_span) in &stack[position..stack.len() - 1] {
                if *use_span != Span::default() {
                    d = d.with_label(*use_span, "used from here");
                }
            }
            self.error(d);
            return;
        }
        let id = match self.loaded.get(&key) {
            Some(&id) => id,
            None => self.load_file(key, name, origin, text, file_dir, stack),
        };
        self.register_namespace(path, span, id);
    }

    /// The file at `candidate` if it exists (or is loaded or being loaded already).
    pub(super) fn disk_candidate(
        &self,
        candidate: PathBuf,
        stack: &[(ImportKey, Span)],
    ) -> Option<(ImportKey, String, Origin, String, FileDir)> {
        let key = ImportKey::Disk(candidate.clone());
        if self.loaded.contains_key(&key) || stack.iter().any(|(k, _)| *k == key) {
            return Some((
                key,
                String::new(),
                Origin::Text,
                String::new(),
                FileDir::None,
            ));
        }
        let text = self.world.read(&candidate).ok()?;
        let parent = candidate
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        Some((
            key,
            candidate.display().to_string(),
            Origin::File(candidate.clone()),
            text,
            FileDir::Disk(parent),
        ))
    }

    pub(super) fn stdlib_candidate(
        &self,
        candidate: &str,
        stack: &[(ImportKey, Span)],
    ) -> Option<(ImportKey, String, Origin, String, FileDir)> {
        let key = ImportKey::Stdlib(candidate.to_string());
        if self.loaded.contains_key(&key) || stack.iter().any(|(k, _)| *k == key) {
            return Some((
                key,
                String::new(),
                Origin::Text,
                String::new(),
                FileDir::None,
            ));
        }
        let text = self.world.stdlib(candidate)?;
        let dir = candidate
            .rsplit_once('/')
            .map(|(d, _)| d.to_string())
            .unwrap_or_default();
        Some((
            key,
            format!("stdlib/{candidate}"),
            Origin::Stdlib(candidate.to_string()),
            text,
            FileDir::Stdlib(dir),
        ))
    }
}

fn short_name(path: &str) -> String {
    path.to_string()
}
