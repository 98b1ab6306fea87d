//! The plan checks of evaporation (`plan::validate` runs them with the others): the
//! evaporation data of every material are physical where given, and a plan that lists the
//! evaporation operator gives its domain material all three of boiling point, latent heat of
//! vaporisation and molar mass.

// Negated comparisons (`!(x > 0.0)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{Operator, Plan};
use crate::diagnostic::{Code, Diagnostic};

/// Push what is wrong with the evaporation data of `plan`.
pub fn evaporation_data_is_complete(plan: &Plan, out: &mut Vec<Diagnostic>) {
    for (i, m) in plan.materials.iter().enumerate() {
        if let Some(mm) = m.molar_mass_kg_per_mol {
            if !(mm > 0.0 && mm.is_finite()) {
                out.push(
                    Diagnostic::detached(
                        Code::NonPositive,
                        format!("material `{}` has a molar mass of {mm} kg/mol (plan field `materials[{i}].molar_mass_kg_per_mol`)", m.id),
                    )
                    .with_help("give the vapour's molar mass in kg/mol, e.g. 0.0594 for IN625"),
                );
            }
        }
        if !(m.recondensation >= 0.0 && m.recondensation < 1.0) {
            out.push(
                Diagnostic::detached(
                    Code::OutOfRange,
                    format!("material `{}` has a recondensed fraction of {}, outside [0, 1) (plan field `materials[{i}].recondensation`)", m.id, m.recondensation),
                )
                .with_help("0.18 is the sonic-outflow value (Anisimov 1968)"),
            );
        }
    }
    if !plan.physics.has(Operator::Evaporation) {
        return;
    }
    let Some(m) = plan.materials.get(plan.domain.material) else {
        return;
    };
    let missing: Vec<&str> = [
        ("boiling", m.boiling_k.is_none()),
        (
            "latent_heat_vaporization",
            m.latent_heat_vaporization_j_per_kg.is_none(),
        ),
        ("molar_mass", m.molar_mass_kg_per_mol.is_none()),
    ]
    .into_iter()
    .filter_map(|(name, absent)| absent.then_some(name))
    .collect();
    if !missing.is_empty() {
        out.push(
            Diagnostic::detached(
                Code::MissingProperty,
                format!(
                    "evaporation is on but material `{}` lacks {} (plan fields `materials[{}].boiling_k`, `latent_heat_vaporization_j_per_kg`, `molar_mass_kg_per_mol`)",
                    m.id,
                    missing.join(", "),
                    plan.domain.material
                ),
            )
            .with_help("give the material its boiling point, latent heat of vaporisation and molar mass, or leave evaporation out (`physics { evaporation = off }`)"),
        );
    }
}
