//! Definitions and the top-level pass: index every `let`, material and named scan of the
//! loaded files, apply `--set` overrides, then lower lets, materials, scans and scenes.

use super::{FileDir, LetSlot, Lowerer, MaterialDef, ScanDef, SlotState};
use crate::diagnostic::span::{FileId, Origin, Span};
use crate::diagnostic::{did_you_mean, Code, Diagnostic};
use crate::lang::recipe::{LetValue, Recipe, Spanned};
use crate::lang::syntax;
use crate::lang::syntax::{Ident, Item};
use crate::lang::units::format_si;
use crate::lang::value::{SpannedValue, Value};
use crate::Override;
use std::collections::HashMap;
use std::rc::Rc;

impl<'w> Lowerer<'w> {
    pub(super) fn collect_definitions(&mut self) {
        let files: Vec<(FileId, Rc<syntax::File>)> = self
            .files
            .iter()
            .enumerate()
            .filter_map(|(i, f)| f.syntax.clone().map(|s| (FileId(i as u32), s)))
            .rev()
            .collect();
        // Imported files first (they load after their user), so a clash is reported at the
        // definition in the file that uses the library.
        for (file, syntax) in files {
            for item in &syntax.items {
                match item {
                    Item::Let { name, value } => {
                        let key = (file, name.name.clone());
                        if let Some(&previous) = self.let_index.get(&key) {
                            let first = self.lets[previous].name.span;
                            self.error(duplicate_name(name, first, "let"));
                            continue;
                        }
                        self.let_index.insert(key, self.lets.len());
                        self.lets.push(LetSlot {
                            name: name.clone(),
                            overridden: None,
                            scope: file,
                            expr: Rc::new(value.clone()),
                            state: SlotState::Pending,
                        });
                    }
                    Item::Material { name, base, body } => {
                        if !self.register_shared(file, name, Shared::Material) {
                            continue;
                        }
                        self.materials.push(MaterialDef {
                            name: name.clone(),
                            scope: file,
                            body: Rc::new(body.clone()),
                            base: base.clone(),
                            merged: None,
                        });
                    }
                    Item::Scan {
                        name,
                        params,
                        value,
                    } => {
                        if params.is_some() && super::builtins::builtin(&name.name).is_some() {
                            self.error(
                                Diagnostic::error(
                                    Code::BuiltinName,
                                    format!(
                                        "scan `{}` has the name of a built-in function",
                                        name.name
                                    ),
                                    name.span,
                                    "a built-in's name",
                                )
                                .with_help(format!(
                                    "a call `{}(...)` would be ambiguous: give the scan another name",
                                    name.name
                                )),
                            );
                            continue;
                        }
                        if !self.register_shared(file, name, Shared::Scan) {
                            continue;
                        }
                        self.scans.push(ScanDef {
                            name: name.clone(),
                            scope: file,
                            params: params.clone().map(Rc::new),
                            expr: Rc::new(value.clone()),
                            state: SlotState::Pending,
                        });
                    }
                    Item::Use { .. } | Item::Scene { .. } => {}
                }
            }
        }
    }

    /// Index a material or scan about to be pushed; false (reported) when its name is taken
    /// in the same file, or by another file where one of the two is the recipe itself. Two
    /// libraries defining one name are both kept: the bare name is then ambiguous and each is
    /// reached as `library.name`.
    fn register_shared(&mut self, file: FileId, name: &Ident, kind: Shared) -> bool {
        let (by_file, index, next) = match kind {
            Shared::Material => (
                &mut self.material_by_file,
                &mut self.material_index,
                self.materials.len(),
            ),
            Shared::Scan => (
                &mut self.scan_by_file,
                &mut self.scan_index,
                self.scans.len(),
            ),
        };
        let word = match kind {
            Shared::Material => "material",
            Shared::Scan => "scan",
        };
        if let Some(&previous) = by_file.get(&(file, name.name.clone())) {
            let first = match kind {
                Shared::Material => self.materials[previous].name.span,
                Shared::Scan => self.scans[previous].name.span,
            };
            self.error(duplicate_name(name, first, word));
            return false;
        }
        by_file.insert((file, name.name.clone()), next);
        let Some(&previous) = index.get(&name.name) else {
            index.insert(name.name.clone(), next);
            return true;
        };
        let (first, first_file) = match kind {
            Shared::Material => (
                self.materials[previous].name.clone(),
                self.materials[previous].scope,
            ),
            Shared::Scan => (
                self.scans[previous].name.clone(),
                self.scans[previous].scope,
            ),
        };
        if file == self.main || first_file == self.main {
            by_file.remove(&(file, name.name.clone()));
            self.error(duplicate_name(name, first.span, word));
            return false;
        }
        let both = self.ambiguous.entry(name.name.clone()).or_default();
        if both.is_empty() {
            both.push(first);
        }
        both.push(name.clone());
        true
    }

    pub(super) fn apply_overrides(&mut self, overrides: &[Override]) {
        for o in overrides {
            let key = (self.main, o.name.clone());
            let Some(&index) = self.let_index.get(&key) else {
                let names: Vec<String> = self
                    .lets
                    .iter()
                    .filter(|l| l.scope == self.main)
                    .map(|l| l.name.name.clone())
                    .collect();
                let help = match did_you_mean(&o.name, names.iter().map(String::as_str)) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None if names.is_empty() => "the recipe has no top-level `let`".to_string(),
                    None => format!("the recipe's top-level lets are: {}", names.join(", ")),
                };
                self.error(
                    Diagnostic::detached(
                        Code::SetUnknown,
                        format!(
                            "`--set {}`: no top-level `let {}` in the recipe",
                            o.name, o.name
                        ),
                    )
                    .with_help(help),
                );
                continue;
            };
            let id = self.add_source(
                format!("--set {}", o.name),
                Origin::Text,
                o.value.clone(),
                FileDir::None,
            );
            match syntax::parse_expr(id, &o.value) {
                Ok(expr) => {
                    self.lets[index].overridden = Some(expr.span);
                    self.lets[index].expr = Rc::new(expr);
                }
                Err(d) => {
                    let mut d = d;
                    d.code = Code::SetSyntax;
                    d.help = Some(format!(
                        "write `--set {}=VALUE` with a value as in a recipe, e.g. `200W` or `\"200 W\"`",
                        o.name
                    ));
                    self.error(d);
                }
            }
        }
    }

    pub(super) fn lower_all(&mut self) -> Recipe {
        let mut recipe = Recipe::default();
        // Every let of every file is evaluated, so errors in unused ones are reported too.
        for index in 0..self.lets.len() {
            let value = self.eval_let(index);
            if self.lets[index].scope == self.main {
                let display = match value.as_ref().map(|v| &v.value) {
                    Some(Value::Quantity(q)) => format_si(*q),
                    Some(Value::Str(s)) => format!("{s:?}"),
                    Some(other) => other.kind(),
                    None => "(error)".to_string(),
                };
                let name = &self.lets[index].name;
                let quantity = match value.as_ref().map(|v| &v.value) {
                    Some(Value::Quantity(q)) => Some(*q),
                    _ => None,
                };
                recipe.lets.push(LetValue {
                    name: Spanned::new(name.name.clone(), name.span),
                    display,
                    quantity,
                });
            }
        }
        for index in 0..self.materials.len() {
            if let Some(material) = self.lower_material(index) {
                recipe.materials.push(material);
            }
        }
        for index in 0..self.scans.len() {
            // A parameterised scan is evaluated where it is called; here only when every
            // parameter has a default (its value as `scan = NAME` would give it).
            let value = match &self.scans[index].params {
                None => self.eval_scan(index),
                Some(params) if params.iter().all(|p| p.default.is_some()) => {
                    let span = self.scans[index].name.span;
                    self.scan_value(index, span)
                }
                Some(_) => None,
            };
            if let Some(SpannedValue {
                value: Value::Scan(scan),
                ..
            }) = value
            {
                let name = &self.scans[index].name;
                recipe
                    .scans
                    .push((Spanned::new(name.name.clone(), name.span), scan));
            }
        }
        let main_syntax = self
            .files
            .get(self.main.0 as usize)
            .and_then(|f| f.syntax.clone());
        if let Some(syntax) = main_syntax {
            let mut scene_names: HashMap<String, Span> = HashMap::new();
            for item in &syntax.items {
                if let Item::Scene { name, body } = item {
                    if let Some(first) = scene_names.get(&name.name) {
                        let first = *first;
                        self.error(duplicate_name(name, first, "scene"));
                        continue;
                    }
                    scene_names.insert(name.name.clone(), name.span);
                    if let Some(scene) = self.lower_scene(self.main, name, body, &recipe.materials)
                    {
                        recipe.scenes.push(scene);
                    }
                }
            }
        }
        recipe
    }
}

/// What `register_shared` indexes.
#[derive(Clone, Copy)]
enum Shared {
    Material,
    Scan,
}

pub(super) fn duplicate_name(name: &Ident, first: Span, kind: &str) -> Diagnostic {
    Diagnostic::error(
        Code::DuplicateName,
        format!("{kind} `{}` is defined twice", name.name),
        name.span,
        "defined again here",
    )
    .with_label(first, "first defined here")
    .with_help("rename one of them")
}
