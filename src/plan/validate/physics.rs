//! The operator list: conduction on (the kernel always conducts, a plan that leaves it out says
//! something the run would not do: `physics.on = []` ran with no heating and no warning), each
//! operator named once (on, or left out with a reason, never both), and what mechanics needs
//! of the material (`kernel::mechanics::phase_model`: the solid's Young's modulus, Poisson's
//! ratio and expansion, the liquid's Tait constants) and what evaporation needs (the boiling
//! point, latent heat of vaporisation and molar mass). Unknown operator names never get here:
//! reading the plan refuses them.

use super::refusal;
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::{Operator, Plan};

pub(super) fn conduction_is_on(plan: &Plan, out: &mut Vec<Diagnostic>) {
    if !plan.physics.has(Operator::Conduction) {
        out.push(refusal(
            Code::PhysicsConflict,
            &["physics.on"],
            "the plan's physics leaves conduction out: heat conduction is the core of every run and cannot be turned off",
            "list `conduction` (and `laser`, for the beam to heat) in `physics.on`",
        ));
    }
}

pub(super) fn operators_are_listed_once(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let p = &plan.physics;
    let mut seen: Vec<Operator> = Vec::new();
    let mut repeated: Vec<Operator> = Vec::new();
    let listed = p.on.iter().chain(p.left_out.iter().map(|l| &l.operator));
    for &op in listed {
        if seen.contains(&op) && !repeated.contains(&op) {
            repeated.push(op);
        }
        seen.push(op);
    }
    if !repeated.is_empty() {
        let names: Vec<String> = repeated.iter().map(|op| format!("{op:?}")).collect();
        out.push(refusal(
            Code::DuplicateKey,
            &["physics.on", "physics.left_out"],
            format!(
                "operators named more than once (on twice, or both on and left out): {}",
                names.join(", ")
            ),
            "name each operator once: in `physics.on`, or in `physics.left_out` with its reason",
        ));
    }
}

pub(super) fn mechanics_has_its_properties(plan: &Plan, out: &mut Vec<Diagnostic>) {
    if !plan.physics.has(Operator::Mechanics) {
        return;
    }
    let Some(m) = plan.materials.get(plan.domain.material) else {
        return; // refused by `domain_material_exists`
    };
    let absent = [
        ("solid.young_pa", m.solid.young_pa.is_none()),
        ("solid.poisson", m.solid.poisson.is_none()),
        ("solid.expansion_per_k", m.solid.expansion_per_k.is_none()),
        ("liquid.tait", m.liquid.tait.is_none()),
    ];
    refuse_missing(
        plan,
        &m.id,
        "mechanics",
        &absent,
        "add the mechanical properties, or leave mechanics out of `physics.on`",
        out,
    );
}

pub(super) fn evaporation_has_its_data(plan: &Plan, out: &mut Vec<Diagnostic>) {
    if !plan.physics.has(Operator::Evaporation) {
        return;
    }
    let Some(m) = plan.materials.get(plan.domain.material) else {
        return; // refused by `domain_material_exists`
    };
    let absent = [
        ("boiling_k", m.boiling_k.is_none()),
        (
            "latent_heat_vaporization_j_per_kg",
            m.latent_heat_vaporization_j_per_kg.is_none(),
        ),
        ("molar_mass_kg_per_mol", m.molar_mass_kg_per_mol.is_none()),
    ];
    refuse_missing(
        plan,
        &m.id,
        "evaporation",
        &absent,
        "give the material its boiling point, latent heat of vaporisation and molar mass, or leave evaporation out (`physics { evaporation = off }`)",
        out,
    );
}

/// Refuse an `operator` that is on while the domain material `id` lacks the fields of `absent`
/// marked true (names relative to `materials[i]`), naming each missing plan field.
fn refuse_missing(
    plan: &Plan,
    id: &str,
    operator: &str,
    absent: &[(&str, bool)],
    help: &str,
    out: &mut Vec<Diagnostic>,
) {
    let missing: Vec<&str> = absent
        .iter()
        .filter_map(|&(name, is_absent)| is_absent.then_some(name))
        .collect();
    if missing.is_empty() {
        return;
    }
    let index = plan.domain.material;
    let fields: Vec<String> = missing
        .iter()
        .map(|name| format!("materials[{index}].{name}"))
        .collect();
    let fields: Vec<&str> = fields.iter().map(String::as_str).collect();
    out.push(refusal(
        Code::MissingProperty,
        &fields,
        format!(
            "{operator} is on but material `{id}` lacks {}",
            missing.join(", ")
        ),
        help,
    ));
}
