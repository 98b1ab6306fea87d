//! The temperature ceiling: hotm models no evaporation, so a run that heats far beyond the
//! boiling point stops with a diagnostic instead of reporting a keyhole-regime answer.

// Negated comparisons (`!(x > 0.0)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::error::{numerical, KernelError};
use crate::kernel::discretization::Discretization;
use crate::plan::Plan;

/// How far above its boiling point the body may get before the run stops, as a factor on
/// the boiling temperature (K/K).
///
/// hotm models neither evaporation (the latent heat of vaporisation is not released) nor recoil
/// pressure; both hold a real surface close to the boiling point. A pure conduction model keeps
/// heating instead. Peaks somewhat above boiling are common in conduction models of keyhole-free
/// tracks and are only warned about (`output::summary`); beyond twice the boiling point the answer
/// is no longer a conduction-mode melt pool, so the run stops and says why.
/// Chosen by measurement: docs/decisions/0016-boiling-ceiling.md.
pub const BOILING_CEILING_FACTOR: f64 = 2.0;

/// The highest temperature the run accepts, K: `BOILING_CEILING_FACTOR` times the domain
/// material's boiling point; None when the material gives no boiling point.
pub fn temperature_ceiling_k(plan: &Plan) -> Option<f64> {
    let material = plan.materials.get(plan.domain.material)?;
    material.boiling_k.map(|tb| BOILING_CEILING_FACTOR * tb)
}

/// Stop with a diagnostic when a node is above `ceiling_k` (see `BOILING_CEILING_FACTOR`).
pub(super) fn check_ceiling(
    plan: &Plan,
    disc: &Discretization,
    temperature: &[f64],
    ceiling_k: f64,
    time_s: f64,
    step: usize,
) -> Result<(), KernelError> {
    let hottest = temperature
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1));
    let Some((node, &t_max)) = hottest else {
        return Ok(());
    };
    if !(t_max > ceiling_k) {
        return Ok(());
    }
    let material = &plan.materials[plan.domain.material];
    let boiling = material.boiling_k.unwrap_or(f64::NAN);
    Err(numerical(
        format!(
            "temperature reached {t_max:.0} K, more than {BOILING_CEILING_FACTOR} times the boiling point ({boiling:.0} K) of material `{}`: hotm models no evaporation or recoil pressure, which hold a real surface near boiling, so this is outside the model (keyhole regime)",
            material.id
        ),
        time_s,
        step,
        Some(disc.nodes.position[node]),
        "lower the power or the absorptivity, enlarge the spot, or scan faster",
    ))
}
