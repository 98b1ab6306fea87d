//! Derived materials, `material lab625 = in625 { boiling = 3100 K  solid { ... } }`: the
//! base's entries with the given ones replacing the entries of the same key (a phase block
//! merges key by key), so a library's material is changed without copying it. Unknown bases
//! and bases that lead back to the material are refused.

use super::Lowerer;
use crate::diagnostic::{did_you_mean_help, Code, Diagnostic};
use crate::lang::syntax::{Block, Entry};
use std::rc::Rc;

impl<'w> Lowerer<'w> {
    /// Give every material its merged body (`MaterialDef::merged`).
    pub(super) fn merge_derived_materials(&mut self) {
        for index in 0..self.materials.len() {
            self.merged_body(index, &mut Vec::new());
        }
    }

    /// The merged body of material `index`; None (reported) when its base is unknown or
    /// leads back to it. `chain`: the materials whose bodies are being merged.
    fn merged_body(&mut self, index: usize, chain: &mut Vec<usize>) -> Option<Rc<Block>> {
        if let Some(body) = &self.materials[index].merged {
            return Some(body.clone());
        }
        let Some(base) = self.materials[index].base.clone() else {
            let body = self.materials[index].body.clone();
            self.materials[index].merged = Some(body.clone());
            return Some(body);
        };
        let name = self.materials[index].name.clone();
        if chain.contains(&index) {
            self.error(
                Diagnostic::error(
                    Code::Cycle,
                    format!("material `{}` is derived from itself", name.name),
                    base.span,
                    "this base leads back to it",
                )
                .with_label(name.span, "defined here")
                .with_help("derive from a material that does not derive from this one"),
            );
            return None;
        }
        let base_index = match base.name.split_once('.') {
            Some((library, bare)) => match self.qualified(library, bare, base.span)? {
                super::namespaces::Qualified::Material(i) => i,
                _ => {
                    self.error(Diagnostic::error(
                        Code::TypeMismatch,
                        format!("`{}` is not a material", base.name),
                        base.span,
                        "a material is derived from a material",
                    ));
                    return None;
                }
            },
            None => {
                let Some(&i) = self.material_index.get(&base.name) else {
                    let names: Vec<String> = self.material_index.keys().cloned().collect();
                    let help = did_you_mean_help(&base.name, names.iter().map(String::as_str))
                        .unwrap_or_else(|| {
                            "derive from a material defined here or in a used library".into()
                        });
                    self.error(
                        Diagnostic::error(
                            Code::UnknownName,
                            format!("unknown material `{}`", base.name),
                            base.span,
                            "no such material",
                        )
                        .with_help(self.note_failed_import(help)),
                    );
                    return None;
                };
                if self.refuse_ambiguous(&base.name, base.span) {
                    return None;
                }
                i
            }
        };
        chain.push(index);
        let base_body = self.merged_body(base_index, chain);
        chain.pop();
        let base_body = base_body?;
        let merged = Rc::new(merge(&base_body, &self.materials[index].body));
        self.materials[index].merged = Some(merged.clone());
        Some(merged)
    }
}

/// `base` with `changes` applied: an assignment replaces the base's of the same key, a block
/// merges into the base's block of the same key and label, anything else is added.
fn merge(base: &Block, changes: &Block) -> Block {
    let mut entries = base.entries.clone();
    for change in &changes.entries {
        let same = entries.iter().position(|e| match (e, change) {
            (Entry::Assign { key: a, .. }, Entry::Assign { key: b, .. }) => a.name == b.name,
            (
                Entry::Block {
                    key: a, label: la, ..
                },
                Entry::Block {
                    key: b, label: lb, ..
                },
            ) => a.name == b.name && la.as_ref().map(|l| &l.name) == lb.as_ref().map(|l| &l.name),
            _ => false,
        });
        match (same, change) {
            (Some(i), Entry::Assign { .. }) => entries[i] = change.clone(),
            (Some(i), Entry::Block { key, label, body }) => {
                let Entry::Block { body: old, .. } = &entries[i] else {
                    continue;
                };
                let body = merge(old, body);
                entries[i] = Entry::Block {
                    key: key.clone(),
                    label: label.clone(),
                    body,
                };
            }
            _ => entries.push(change.clone()),
        }
    }
    Block {
        entries,
        span: changes.span,
    }
}
