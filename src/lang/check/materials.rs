//! Checks of a material: phase temperatures in order, positive latent heats, a positive molar
//! mass and a recondensed fraction in [0, 1) where given, property tables
//! with strictly increasing absolute temperatures and values of the property's sign, and the
//! plasticity keys in the solid.

use super::{fmt, non_negative, positive};
use crate::diagnostic::{Code, Diagnostic};
use crate::lang::recipe::*;

pub(super) fn check_material(m: &Material, out: &mut Vec<Diagnostic>) {
    super::magnitudes::material(m, out);
    let name = &m.id.value;
    positive(m.solidus_k, "the solidus temperature", out);
    positive(m.liquidus_k, "the liquidus temperature", out);
    positive(m.boiling_k, "the boiling temperature", out);
    non_negative(m.latent_heat, "the latent heat", out);
    non_negative(
        m.latent_heat_vaporization,
        "the latent heat of vaporization",
        out,
    );
    positive(m.molar_mass, "the molar mass", out);
    if let Some(r) = m.recondensation {
        if !(0.0..1.0).contains(&r.value) {
            out.push(
                Diagnostic::error(
                    Code::OutOfRange,
                    format!("the recondensed fraction of material `{name}` must be in [0, 1)"),
                    r.span,
                    format!("{} is outside [0, 1)", fmt(r.value)),
                )
                .with_help("the fraction of the evaporated flux that returns to the surface: 0.18 for sonic outflow (Anisimov 1968)"),
            );
        }
    }
    if let (Some(s), Some(l)) = (m.solidus_k, m.liquidus_k) {
        if s.value >= l.value {
            out.push(
                Diagnostic::error(
                    Code::TemperatureOrder,
                    format!("solidus must be below liquidus in material `{name}`"),
                    l.span,
                    format!("liquidus {} K", fmt(l.value)),
                )
                .with_label(s.span, format!("solidus {} K", fmt(s.value)))
                .with_help("the alloy melts between solidus and liquidus; for a pure metal, spread them by 1 K"),
            );
        }
    }
    if let (Some(l), Some(b)) = (m.liquidus_k, m.boiling_k) {
        if l.value >= b.value {
            out.push(
                Diagnostic::error(
                    Code::TemperatureOrder,
                    format!("liquidus must be below boiling in material `{name}`"),
                    b.span,
                    format!("boiling {} K", fmt(b.value)),
                )
                .with_label(l.span, format!("liquidus {} K", fmt(l.value))),
            );
        }
    }
    for phase in [&m.solid, &m.liquid, &m.gas].into_iter().flatten() {
        let props: [(&Option<Property>, &str, Sign); 9] = [
            (&phase.density, "density", Sign::Positive),
            (&phase.conductivity, "conductivity", Sign::Positive),
            (&phase.heat_capacity, "heat capacity", Sign::Positive),
            (&phase.expansion, "expansion coefficient", Sign::Any),
            (&phase.young, "Young's modulus", Sign::Positive),
            (&phase.poisson, "Poisson's ratio", Sign::Poisson),
            (&phase.viscosity, "viscosity", Sign::Positive),
            (&phase.yield_stress, "yield stress", Sign::Positive),
            (&phase.hardening, "hardening modulus", Sign::NonNegative),
        ];
        for (property, what, sign) in props {
            if let Some(p) = property {
                check_property(p, what, sign, out);
            }
        }
        if let Some((c, gamma)) = phase.tait {
            positive(Some(c), "the Tait constant C", out);
            positive(Some(gamma), "the Tait exponent gamma", out);
        }
    }
    check_plasticity_keys(m, out);
}

/// `yield_stress` and `hardening` belong to the solid (the fluids carry no shear memory), and
/// `hardening` means nothing without a yield stress.
fn check_plasticity_keys(m: &Material, out: &mut Vec<Diagnostic>) {
    for (phase, block) in [(&m.liquid, "liquid"), (&m.gas, "gas")] {
        let Some(phase) = phase else { continue };
        for (property, key) in [
            (&phase.yield_stress, "yield_stress"),
            (&phase.hardening, "hardening"),
        ] {
            if let Some(p) = property {
                out.push(
                    Diagnostic::error(
                        Code::UnknownKey,
                        format!("`{key}` is a solid property, not a {block} one"),
                        p.span,
                        format!("`{key}` in the {block} block"),
                    )
                    .with_help(
                        "move it into the `solid` block: only the solid yields (J2 plasticity)",
                    ),
                );
            }
        }
    }
    if let Some(solid) = &m.solid {
        if let (Some(h), None) = (&solid.hardening, &solid.yield_stress) {
            out.push(
                Diagnostic::error(
                    Code::MissingProperty,
                    "`hardening` needs a `yield_stress` in the same solid block",
                    h.span,
                    "hardening without a yield stress",
                )
                .with_help("add `yield_stress = table { ... }` (Pa), or remove `hardening` to keep the solid elastic"),
            );
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Sign {
    Positive,
    Any,
    /// Zero or more (a hardening modulus).
    NonNegative,
    /// Poisson's ratio lies in (-1, 0.5).
    Poisson,
}

fn check_property(p: &Property, what: &str, sign: Sign, out: &mut Vec<Diagnostic>) {
    let mut previous: Option<Spanned<f64>> = None;
    for (t, v) in &p.rows {
        if let Some(t) = t {
            if t.value <= 0.0 {
                out.push(Diagnostic::error(
                    Code::NonPositive,
                    "table temperatures must be positive (absolute)",
                    t.span,
                    format!("{} K", fmt(t.value)),
                ));
            }
            if let Some(prev) = previous {
                if t.value <= prev.value {
                    out.push(
                        Diagnostic::error(
                            Code::TableOrder,
                            format!("{what} table temperatures must be strictly increasing"),
                            t.span,
                            format!("{} K is not above {} K", fmt(t.value), fmt(prev.value)),
                        )
                        .with_label(prev.span, "previous row")
                        .with_help("sort the rows by temperature and remove repeated temperatures"),
                    );
                }
            }
            previous = Some(*t);
        }
        match sign {
            Sign::Positive if v.value <= 0.0 => out.push(Diagnostic::error(
                Code::NonPositive,
                format!("{what} must be positive"),
                v.span,
                format!("{} is not positive", fmt(v.value)),
            )),
            Sign::NonNegative if v.value < 0.0 => out.push(Diagnostic::error(
                Code::NonPositive,
                format!("{what} must not be negative"),
                v.span,
                format!("{} is negative", fmt(v.value)),
            )),
            Sign::Poisson if !(v.value > -1.0 && v.value < 0.5) => out.push(
                Diagnostic::error(
                    Code::OutOfRange,
                    "Poisson's ratio must lie between -1 and 0.5",
                    v.span,
                    format!("{} is outside (-1, 0.5)", fmt(v.value)),
                )
                .with_help("metals have about 0.3"),
            ),
            _ => {}
        }
    }
}
