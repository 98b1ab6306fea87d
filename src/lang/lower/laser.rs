//! The scene's `laser` block: power, spot size (`radius` or `d4sigma`), absorptivity, profile.

use super::Lowerer;
use crate::diagnostic::span::FileId;
use crate::diagnostic::{Code, Diagnostic};
use crate::lang::recipe::{LaserValue, Spanned};
use crate::lang::syntax::{Block, Ident};
use crate::lang::units::Dim;
use crate::plan::Profile;

impl<'w> Lowerer<'w> {
    pub(super) fn lower_laser(
        &mut self,
        scope: FileId,
        key: &Ident,
        block: &Block,
    ) -> Option<LaserValue> {
        let context = "`laser`";
        let entries = self.entries(
            block,
            &["power", "radius", "d4sigma", "absorptivity", "profile"],
            context,
        );
        self.reject_bare(&entries, context);
        let power = self.key_quantity(scope, &entries, "power", Dim::POWER);
        self.require_key(&entries, key, "power", context, "power = 200 W");
        let radius = self.key_quantity(scope, &entries, "radius", Dim::LENGTH);
        let d4sigma = self.key_quantity(scope, &entries, "d4sigma", Dim::LENGTH);
        let has_radius = self.assigned_silent(&entries, "radius").is_some();
        let has_d4sigma = self.assigned_silent(&entries, "d4sigma").is_some();
        let radius = match (has_radius, has_d4sigma) {
            (true, true) => {
                let span = d4sigma.map_or(key.span, |d| d.span);
                self.error(
                    Diagnostic::error(
                        Code::DuplicateKey,
                        "both `radius` and `d4sigma` are set",
                        span,
                        "second spot size",
                    )
                    .with_help("give one: `radius` is the 1/e^2 radius, `d4sigma` the D4sigma diameter (= 2 radius)"),
                );
                None
            }
            (false, false) => {
                self.missing(key, "radius", context, "radius = 50 um");
                None
            }
            (true, false) => radius,
            (false, true) => d4sigma.map(|d| Spanned::new(d.value / 2.0, d.span)),
        };
        let absorptivity = self.key_quantity(scope, &entries, "absorptivity", Dim::NONE);
        self.require_key(
            &entries,
            key,
            "absorptivity",
            context,
            "absorptivity = 0.35",
        );
        let profile = match self.assigned(&entries, "profile") {
            Some((expr, _, _)) => {
                let v = self.eval(scope, expr);
                self.want_word(v, &["gaussian", "top_hat"], "beam profile")
                    .map(|w| {
                        if w.value == "top_hat" {
                            Profile::TopHat
                        } else {
                            Profile::Gaussian
                        }
                    })
            }
            None => Some(Profile::Gaussian),
        };
        if power.is_none() || radius.is_none() || absorptivity.is_none() || profile.is_none() {
            let mut found = Vec::new();
            crate::lang::check::check_laser_values(power, radius, absorptivity, &mut found);
            self.diagnostics.extend(found);
        }
        Some(LaserValue {
            power_w: power?,
            radius_m: radius?,
            absorptivity: absorptivity?,
            profile: profile?,
        })
    }
}
