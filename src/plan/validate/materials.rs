//! Materials: the index the domain uses, ordered phase temperatures and latent heats, the
//! evaporation data where given, and
//! property tables the kernel can evaluate (`plan::Table::at` indexes them: a table must
//! have as many values as temperatures, at least one, finite, at strictly increasing absolute
//! temperatures, with values of the property's sign).

use super::refusal;
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::bounds::temperature_problem;
use crate::plan::{Material, PhaseProperties, Plan, Table};

pub(super) fn domain_material_exists(plan: &Plan, out: &mut Vec<Diagnostic>) {
    if plan.domain.material >= plan.materials.len() {
        out.push(refusal(
            Code::OutOfRange,
            &["domain.material", "materials"],
            "domain material index out of range",
            "name a material the plan defines",
        ));
    } else if plan.domain.material > usize::from(u16::MAX) {
        out.push(refusal(
            Code::OutOfRange,
            &["domain.material"],
            format!(
                "domain material index {} is above the kernel's {}",
                plan.domain.material,
                u16::MAX
            ),
            "keep the materials the plan uses among its first 65536",
        ));
    }
}

/// 0 < solidus < liquidus (< boiling), latent heats finite and not negative.
pub(super) fn phase_temperatures_are_ordered(plan: &Plan, out: &mut Vec<Diagnostic>) {
    for (index, m) in plan.materials.iter().enumerate() {
        let field = |name: &str| format!("materials[{index}].{name}");
        let temperatures = [
            ("solidus_k", Some(m.solidus_k)),
            ("liquidus_k", Some(m.liquidus_k)),
            ("boiling_k", m.boiling_k),
        ];
        let mut in_range = true;
        for (name, value) in temperatures {
            if let Some(problem) = value.and_then(temperature_problem) {
                in_range = false;
                out.push(refusal(
                    Code::NonPositive,
                    &[&field(name)],
                    format!("material `{}`: {name} out of range: {problem}", m.id),
                    "give phase temperatures in kelvin",
                ));
            }
        }
        let boiling_above = m.boiling_k.is_none_or(|b| b > m.liquidus_k);
        if in_range && !(m.liquidus_k > m.solidus_k && boiling_above) {
            out.push(refusal(
                Code::TemperatureOrder,
                &[&field("solidus_k"), &field("liquidus_k")],
                format!(
                    "material `{}`: needs solidus < liquidus < boiling, found {} K, {} K, {}",
                    m.id,
                    m.solidus_k,
                    m.liquidus_k,
                    m.boiling_k
                        .map_or("no boiling point".into(), |b| format!("{b} K"))
                ),
                "order the phase temperatures; for a pure metal spread solidus and liquidus by 1 K",
            ));
        }
        for (name, value) in [
            (
                "latent_heat_fusion_j_per_kg",
                Some(m.latent_heat_fusion_j_per_kg),
            ),
            (
                "latent_heat_vaporization_j_per_kg",
                m.latent_heat_vaporization_j_per_kg,
            ),
        ] {
            if let Some(v) = value.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                out.push(refusal(
                    Code::NonPositive,
                    &[&field(name)],
                    format!(
                        "material `{}`: {name} {v} must be finite and not negative",
                        m.id
                    ),
                    "give latent heats in J/kg, 0 for none",
                ));
            }
        }
    }
}

/// The evaporation data of every material, where given: a molar mass positive and finite
/// (kg/mol), a recondensed fraction in [0, 1) (`kernel::flux::evaporation` divides by nothing
/// but takes `1 - fraction` of the Hertz-Knudsen-Langmuir flux).
pub(super) fn evaporation_data_are_physical(plan: &Plan, out: &mut Vec<Diagnostic>) {
    for (index, m) in plan.materials.iter().enumerate() {
        if let Some(mm) = m
            .molar_mass_kg_per_mol
            .filter(|v| !(*v > 0.0 && v.is_finite()))
        {
            out.push(refusal(
                Code::NonPositive,
                &[&format!("materials[{index}].molar_mass_kg_per_mol")],
                format!("material `{}` has a molar mass of {mm} kg/mol", m.id),
                "give the vapour's molar mass in kg/mol, e.g. 0.0594 for IN625",
            ));
        }
        if !(m.recondensation >= 0.0 && m.recondensation < 1.0) {
            out.push(refusal(
                Code::OutOfRange,
                &[&format!("materials[{index}].recondensation")],
                format!(
                    "material `{}` has a recondensed fraction of {}, outside [0, 1)",
                    m.id, m.recondensation
                ),
                "0.18 is the sonic-outflow value (Anisimov 1968)",
            ));
        }
    }
}

/// The sign a property's values must have.
#[derive(Clone, Copy)]
enum Sign {
    Positive,
    NonNegative,
    Any,
    /// Poisson's ratio, in (-1, 0.5).
    Poisson,
}

impl Sign {
    fn holds(self, v: f64) -> bool {
        match self {
            Sign::Positive => v > 0.0,
            Sign::NonNegative => v >= 0.0,
            Sign::Any => true,
            Sign::Poisson => v > -1.0 && v < 0.5,
        }
    }

    fn words(self) -> &'static str {
        match self {
            Sign::Positive => "positive",
            Sign::NonNegative => "zero or positive",
            Sign::Any => "finite",
            Sign::Poisson => "between -1 and 0.5",
        }
    }
}

/// Why a table cannot be evaluated, if it cannot, with the code of the problem.
fn table_problem(t: &Table, sign: Sign) -> Option<(Code, String)> {
    let (temperatures, values) = (&t.temperatures_k, &t.values);
    let order = |what: String| Some((Code::TableOrder, what));
    if values.is_empty() || temperatures.len() != values.len() {
        return order(format!(
            "{} temperatures and {} values; a table needs as many of each, at least one",
            temperatures.len(),
            values.len()
        ));
    }
    if values.iter().chain(temperatures).any(|v| !v.is_finite()) {
        return order("holds a number that is not finite".into());
    }
    // One row is a constant: its temperature is not used (`Table::constant` writes 0 K).
    if temperatures.len() > 1 {
        if let Some(problem) = temperatures.iter().find_map(|&t| temperature_problem(t)) {
            return order(format!("a temperature is out of range: {problem}"));
        }
        if temperatures.windows(2).any(|w| !(w[1] > w[0])) {
            return order("its temperatures do not increase strictly".into());
        }
    }
    values.iter().find(|&&v| !sign.holds(v)).map(|v| {
        (
            Code::NonPositive,
            format!("value {v} is not {}", sign.words()),
        )
    })
}

/// Every table of every material, required or optional, and the Tait constants.
pub(super) fn property_tables_are_usable(plan: &Plan, out: &mut Vec<Diagnostic>) {
    for (index, m) in plan.materials.iter().enumerate() {
        let phases = [
            ("solid", Some(&m.solid)),
            ("liquid", Some(&m.liquid)),
            ("gas", m.gas.as_ref()),
        ];
        for (phase, props) in phases {
            let Some(props) = props else { continue };
            check_phase(m, index, phase, props, out);
        }
    }
}

fn check_phase(
    m: &Material,
    index: usize,
    phase: &str,
    p: &PhaseProperties,
    out: &mut Vec<Diagnostic>,
) {
    let tables: [(&str, Option<&Table>, Sign); 9] = [
        (
            "density_kg_per_m3",
            Some(&p.density_kg_per_m3),
            Sign::Positive,
        ),
        (
            "conductivity_w_per_m_k",
            Some(&p.conductivity_w_per_m_k),
            Sign::Positive,
        ),
        (
            "heat_capacity_j_per_kg_k",
            Some(&p.heat_capacity_j_per_kg_k),
            Sign::Positive,
        ),
        ("expansion_per_k", p.expansion_per_k.as_ref(), Sign::Any),
        ("young_pa", p.young_pa.as_ref(), Sign::Positive),
        ("poisson", p.poisson.as_ref(), Sign::Poisson),
        (
            "viscosity_pa_s",
            p.viscosity_pa_s.as_ref(),
            Sign::NonNegative,
        ),
        (
            "yield_stress_pa",
            p.yield_stress_pa.as_ref(),
            Sign::Positive,
        ),
        ("hardening_pa", p.hardening_pa.as_ref(), Sign::NonNegative),
    ];
    for (name, table, sign) in tables {
        let Some((code, problem)) = table.and_then(|t| table_problem(t, sign)) else {
            continue;
        };
        out.push(refusal(
            code,
            &[&format!("materials[{index}].{phase}.{name}")],
            format!("material `{}`: the {phase} {name} table {problem}", m.id),
            "give each table as many values as temperatures, at strictly increasing temperatures in K",
        ));
    }
    if let Some(tait) = p.tait {
        if !(tait.c_pa.is_finite() && tait.c_pa > 0.0 && tait.gamma.is_finite() && tait.gamma > 1.0)
        {
            out.push(refusal(
                Code::NonPositive,
                &[&format!("materials[{index}].{phase}.tait")],
                format!(
                    "material `{}`: the {phase} Tait constants need C > 0 and gamma > 1 (found {} Pa, {})",
                    m.id, tait.c_pa, tait.gamma
                ),
                "liquid metals have C of order 1e10 Pa and gamma 7",
            ));
        }
    }
}
