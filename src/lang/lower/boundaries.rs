//! `boundary FACE { ... }` blocks: thermal conditions and the mechanical condition of a face.

use super::Lowerer;
use crate::diagnostic::span::FileId;
use crate::diagnostic::{did_you_mean_help, Code, Diagnostic};
use crate::lang::recipe::{BoundaryValue, Spanned};
use crate::lang::syntax::{Block, Entry, Expr, ExprKind, Ident};
use crate::lang::units::Dim;
use crate::plan::MechanicalFace;

impl<'w> Lowerer<'w> {
    pub(super) fn lower_boundary(
        &mut self,
        scope: FileId,
        key: &Ident,
        label: Option<&Ident>,
        block: &Block,
    ) -> Option<BoundaryValue> {
        const FACES: &[(&str, usize)] = &[
            ("left", 0),
            ("right", 1),
            ("front", 2),
            ("back", 3),
            ("bottom", 4),
            ("top", 5),
            ("x_min", 0),
            ("x_max", 1),
            ("y_min", 2),
            ("y_max", 3),
            ("z_min", 4),
            ("z_max", 5),
        ];
        let Some(label) = label else {
            self.error(
                Diagnostic::error(Code::MissingKey, "`boundary` needs a face", key.span, "which face?").with_help(
                    "write `boundary top { ... }` (faces: top bottom left right front back, or x_min ... z_max)",
                ),
            );
            return None;
        };
        let face = FACES
            .iter()
            .find(|(n, _)| *n == label.name)
            .map(|(_, i)| *i);
        let context = format!("`boundary {}`", label.name);
        let allowed = [
            "convection",
            "emissivity",
            "ambient",
            "temperature",
            "mechanics",
        ];
        let mut entries = self.entries(block, &allowed, &context);
        entries.retain(|e| match e {
            Entry::Bare(Expr {
                kind: ExprKind::Name(n),
                ..
            }) => n != "adiabatic",
            _ => true,
        });
        self.reject_bare(&entries, &context);
        let face = match face {
            Some(f) => f,
            None => {
                let names: Vec<&str> = FACES.iter().map(|f| f.0).collect();
                let help = did_you_mean_help(&label.name, names.iter().copied())
                    .unwrap_or_else(|| format!("faces are: {}", names.join(", ")));
                self.error(
                    Diagnostic::error(
                        Code::UnknownOption,
                        format!("unknown face `{}`", label.name),
                        label.span,
                        "not a face",
                    )
                    .with_help(help),
                );
                return None;
            }
        };
        let convection = self.key_quantity(scope, &entries, "convection", Dim::HEAT_TRANSFER);
        let emissivity = self.key_quantity(scope, &entries, "emissivity", Dim::NONE);
        let ambient = self.key_quantity(scope, &entries, "ambient", Dim::TEMPERATURE);
        let temperature = self.key_quantity(scope, &entries, "temperature", Dim::TEMPERATURE);
        let mechanics = match self.assigned(&entries, "mechanics") {
            Some((expr, _, _)) => {
                let v = self.eval(scope, expr);
                self.want_word(v, &["free", "fixed", "roller"], "mechanical condition")
                    .map(|w| {
                        let m = match w.value.as_str() {
                            "fixed" => MechanicalFace::Fixed,
                            "roller" => MechanicalFace::Roller,
                            _ => MechanicalFace::Free,
                        };
                        Spanned::new(m, w.span)
                    })
            }
            None => None,
        };
        Some(BoundaryValue {
            face,
            span: key.span.to(label.span),
            convection,
            emissivity,
            ambient_k: ambient,
            temperature_k: temperature,
            mechanics,
        })
    }
}
