//! The `physics = auto` rule of evaporation, and the reason `hotm plan` gives for it.
//!
//! Evaporation (`kernel::flux::evaporation`) is on when the recipe says `physics { evaporation
//! = on }`, or, under `auto`, when the scene can reach boiling: the surface peak estimate of
//! `plan::regime` reaches `EVAPORATION_ONSET_FRACTION` of the domain material's boiling point
//! (or when `fields(vars = [recoil_pressure])` asks for its output).
//! The estimate (King et al. 2014's `T_m N / pi` for a moving beam, the steady peak of a still
//! Gaussian for a dwell) takes the properties at the melting point and ignores the latent heat,
//! so it underestimates a run's peak; the onset fraction allows for that, calibrated on
//! measured runs (see the constant). The regime (`plan::regime`) is reported on its own and
//! does not decide evaporation. Evaporation needs the material's boiling point, latent heat of
//! vaporisation and molar mass: forced on without them is an error; under `auto` a scene that
//! would need it without them runs without it, with a warning saying what is missing.

use crate::diagnostic::{Code, Diagnostic, Span};
use crate::lang::recipe;
use crate::plan::physics::Switch;
use crate::plan::regime::surface_peak_estimate_k;
use crate::plan::{FieldVar, LeftOut, Operator, Plan};

/// The fraction of the boiling point the surface peak estimate must reach for `auto` to turn
/// evaporation on. Measured conduction-only runs peak above the estimate: AM-Bench 2018 cases
/// A, B, C (`recipes/amb2018-02`) 3685, 3471, 3048 K against estimates of 2970, 2729, 2229 K
/// (estimate / peak 0.81, 0.79, 0.73), `recipes/stress/thin-wall.amr` 2763 K against 1954 K
/// (0.71). With 0.65, a scene is on when its peak can come within about 10 % of boiling
/// (0.65 / 0.71 = 0.92 T_b) with the lowest measured ratio; the ratio's spread, 0.71-0.81,
/// is the margin's reason. Below the onset the summary still warns if a run peaks above
/// boiling without evaporation.
pub const EVAPORATION_ONSET_FRACTION: f64 = 0.65;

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

/// The onset in words: "0.65 of the boiling point 3186 K".
fn onset_words(plan: &Plan) -> String {
    let boiling = plan
        .materials
        .get(plan.domain.material)
        .and_then(|m| m.boiling_k)
        .unwrap_or(f64::NAN);
    format!("{EVAPORATION_ONSET_FRACTION} of the boiling point {boiling:.0} K")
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
        Switch::Auto if asks_recoil_pressure(plan) && missing.is_empty() => {
            plan.physics.on.push(Operator::Evaporation)
        }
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
                "the surface peak estimate, {t:.0} K, stays below the onset {onset:.0} K ({}), so the scene stays clear of boiling (`physics {{ evaporation = on }}` turns it on)",
                onset_words(plan)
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

/// Whether the plan's field snapshots ask for the recoil pressure, an output of evaporation.
fn asks_recoil_pressure(plan: &Plan) -> bool {
    plan.outputs
        .fields
        .as_ref()
        .is_some_and(|f| f.vars.contains(&FieldVar::RecoilPressure))
}

/// Why a plan runs evaporation, for `hotm plan` (None when it does not: the plan's `left_out`
/// then says why). Read back from the plan: the estimate when it reaches the onset, else the
/// `recoil_pressure` field, else only the recipe's `physics { evaporation = on }` can have
/// turned it on.
pub fn evaporation_reason(plan: &Plan) -> Option<String> {
    if !plan.physics.has(Operator::Evaporation) {
        return None;
    }
    Some(match estimate_and_onset(plan) {
        Some((t, onset)) if t >= onset => format!(
            "the surface peak estimate, {t:.0} K, reaches the onset {onset:.0} K ({}), so the scene can reach boiling (runs without evaporation peak 1.2-1.4 times the estimate)",
            onset_words(plan)
        ),
        _ if asks_recoil_pressure(plan) => {
            "the fields output asks for recoil_pressure (or the recipe turned it on)".into()
        }
        _ => "turned on in the recipe (`physics { evaporation = on }`)".into(),
    })
}
