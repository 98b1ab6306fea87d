//! The scene's `physics` choice: `auto` or a block of on/off/auto switches per operator.

use super::Lowerer;
use crate::diagnostic::span::{FileId, Span};
use crate::diagnostic::{Code, Diagnostic};
use crate::lang::recipe::PhysicsChoice;
use crate::lang::syntax::Entry;
use crate::plan::physics::Switch;

impl<'w> Lowerer<'w> {
    /// The physics choice, and the span of `mechanics = off` when written (for the check
    /// that refuses mechanical outputs without mechanics).
    pub(super) fn lower_physics(
        &mut self,
        scope: FileId,
        entries: &[&Entry],
    ) -> (PhysicsChoice, Option<Span>) {
        let mut choice = PhysicsChoice::default();
        let mut mechanics_off = None;
        let is_value = matches!(
            self.assigned_silent(entries, "physics"),
            Some(Entry::Assign { .. })
        );
        if !is_value {
            // handled below as a block (or absent)
        } else if let Some((expr, _, _)) = self.assigned(entries, "physics") {
            let v = self.eval(scope, expr);
            self.want_word(v, &["auto"], "physics choice");
            return (choice, None);
        }
        let Some((_, block)) = self.block_entry(entries, "physics") else {
            return (choice, None);
        };
        const KEYS: &[&str] = &[
            "convection",
            "radiation",
            "evaporation",
            "latent_heat",
            "phase_tracking",
            "mechanics",
            "conduction",
            "laser",
        ];
        let inner = self.entries(block, KEYS, "`physics`");
        self.reject_bare(&inner, "`physics`");
        for key in KEYS {
            let Some((expr, k, _)) = self.assigned(&inner, key) else {
                continue;
            };
            let k = k.clone();
            let v = self.eval(scope, expr);
            let Some(w) = self.want_word(v, &["on", "off", "auto"], "physics switch") else {
                continue;
            };
            let switch = match w.value.as_str() {
                "on" => Switch::On,
                "off" => Switch::Off,
                _ => Switch::Auto,
            };
            match *key {
                "conduction" | "laser" => {
                    if switch == Switch::Off {
                        self.error(
                            Diagnostic::error(
                                Code::OutOfRange,
                                format!("`{}` cannot be turned off", k.name),
                                w.span,
                                "always on",
                            )
                            .with_help("heat conduction and the laser are the core of every scene"),
                        );
                    }
                }
                "convection" => choice.convection = switch,
                "radiation" => choice.radiation = switch,
                "evaporation" => choice.evaporation = switch,
                "latent_heat" => choice.latent_heat = switch,
                "phase_tracking" => choice.phase_tracking = switch,
                _ => {
                    choice.mechanics = switch;
                    mechanics_off = (switch == Switch::Off).then_some(w.span);
                }
            }
        }
        (choice, mechanics_off)
    }
}
