//! The `physics = auto` rule of evaporation, and the reason `hotm plan` gives for it.
//!
//! Evaporation (`kernel::flux::evaporation`) is on when the recipe says `physics { evaporation
//! = on }`, or, under `auto`, when the scene can reach boiling: the surface peak estimate of
//! `plan::regime` reaches the domain material's boiling point. For a moving beam that is
//! King et al. 2014's conduction threshold `N = pi T_b / T_m`, so `auto` runs evaporation in
//! the transition and keyhole regimes and leaves a conduction-mode track to conduction; a
//! still beam (a dwell) counts by the steady peak of a still Gaussian. Evaporation needs the
//! material's boiling point, latent heat of vaporisation and molar mass: forced on without them
//! is an error; under `auto` a scene that would need it without them runs without it, with a
//! warning saying what is missing.

use crate::diagnostic::{Code, Diagnostic, Span};
use crate::lang::recipe;
use crate::plan::physics::Switch;
use crate::plan::regime::surface_peak_estimate_k;
use crate::plan::{LeftOut, Operator, Plan};

/// The fraction of the boiling point the surface peak estimate must reach for `auto` to turn
/// evaporation on: 1, King et al. 2014's threshold. A conduction-mode track may still peak
/// somewhat above boiling in a run (the estimate neglects the rise of the properties and the
/// latent heat); the summary then warns that evaporation was left out.
pub const EVAPORATION_ONSET_FRACTION: f64 = 1.0;

/// What evaporation data the material lacks, as recipe keys.
fn missing_data(m: &recipe::Material) -> Vec<&'static str> {
    [
        ("boiling", m.boiling_k.is_none()),
        (
            "latent_heat_vaporization",
            m.latent_heat_vaporization.is_none(),
        ),
        ("molar_mass", m.molar_mass.is_none()),
    ]
    .into_iter()
    .filter_map(|(name, absent)| absent.then_some(name))
    .collect()
}

/// The estimate and the onset temperature of `plan`, K, when the material has a boiling point
/// and the scan a laser-on segment.
fn estimate_and_onset(plan: &Plan) -> Option<(f64, f64)> {
    let boiling = plan.materials.get(plan.domain.material)?.boiling_k?;
    let estimate = surface_peak_estimate_k(plan)?;
    Some((estimate, EVAPORATION_ONSET_FRACTION * boiling))
}

/// Decide evaporation for a compiled `plan` from the recipe's `switch` and its domain
/// material `m` (used at `used_at`): push it to the plan's operators or to those left out with
/// the reason, and report missing data.
pub(super) fn decide(
    switch: Switch,
    plan: &mut Plan,
    m: &recipe::Material,
    used_at: Span,
    out: &mut Vec<Diagnostic>,
) {
    let missing = missing_data(m);
    let estimate = estimate_and_onset(plan);
    let left_out = |reason: String| LeftOut {
        operator: Operator::Evaporation,
        reason,
    };
    let lacks = || format!("material `{}` lacks {}", m.id.value, missing.join(", "));
    match switch {
        Switch::Off => plan
            .physics
            .left_out
            .push(left_out("turned off in the recipe".into())),
        Switch::On if !missing.is_empty() => out.push(
            Diagnostic::error(
                Code::MissingProperty,
                format!("evaporation is on but {}", lacks()),
                used_at,
                "this material",
            )
            .with_label(m.id.span, "material defined here")
            .with_help("add `boiling`, `latent_heat_vaporization` and `molar_mass` to the material (docs/materials.md), or leave evaporation out (`physics { evaporation = off }`)"),
        ),
        Switch::On => plan.physics.on.push(Operator::Evaporation),
        Switch::Auto => match estimate {
            None if m.boiling_k.is_none() => plan.physics.left_out.push(left_out(format!(
                "material `{}` has no boiling point",
                m.id.value
            ))),
            None => plan
                .physics
                .left_out
                .push(left_out("no laser-on segment heats the body".into())),
            Some((t, onset)) if t < onset => plan.physics.left_out.push(left_out(format!(
                "the surface peak estimate, {t:.0} K, stays below the boiling point, {onset:.0} K (conduction regime; `physics {{ evaporation = on }}` turns it on)"
            ))),
            Some((t, _)) if !missing.is_empty() => {
                out.push(
                    Diagnostic::warning(
                        Code::MissingProperty,
                        format!(
                            "the scene can reach boiling (surface peak estimate {t:.0} K) but {}, so it runs without evaporation",
                            lacks()
                        ),
                        used_at,
                        "this material",
                    )
                    .with_label(m.id.span, "material defined here")
                    .with_help("add `boiling`, `latent_heat_vaporization` and `molar_mass` to the material (docs/materials.md), or write `physics { evaporation = off }` to silence this"),
                );
                plan.physics.left_out.push(left_out(format!(
                    "{} (the scene can reach boiling: surface peak estimate {t:.0} K)",
                    lacks()
                )));
            }
            Some(_) => plan.physics.on.push(Operator::Evaporation),
        },
    }
}

/// Why a plan runs evaporation, for `hotm plan` (None when it does not: the plan's `left_out`
/// then says why). Read back from the plan: the estimate when it reaches the onset, else only
/// the recipe's `physics { evaporation = on }` can have turned it on.
pub fn evaporation_reason(plan: &Plan) -> Option<String> {
    if !plan.physics.has(Operator::Evaporation) {
        return None;
    }
    Some(match estimate_and_onset(plan) {
        Some((t, onset)) if t >= onset => {
            format!("the surface peak estimate, {t:.0} K, reaches the boiling point, {onset:.0} K")
        }
        _ => "turned on in the recipe (`physics { evaporation = on }`)".into(),
    })
}
