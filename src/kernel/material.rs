//! Phase-aware thermal properties from the plan's tables: specific enthalpy `H(T)`, its exact
//! derivative `dH/dT`, and conductivity `k(T)` (docs/method.md sections 4.2 and 7; paper eqs 6-7).
//!
//! Phases: solid below the solidus `T_s`, liquid above the liquidus `T_l`, a mushy blend in
//! between, gas above the boiling temperature `T_b` when the plan gives one. The melt fraction
//! `alpha(T)` rises smoothly from 0 at `T_s` to 1 at `T_l` (the C1 cubic `3 s^2 - 2 s^3`,
//! `s = (T - T_s) / (T_l - T_s)`), and
//!
//! ```text
//! c(T) = (1 - alpha) c_solid(T) + alpha c_liquid(T)       (T < T_b; c_gas above T_b)
//! k(T) = (1 - alpha) k_solid(T) + alpha k_liquid(T)       (T < T_b; k_gas above T_b)
//! H(T) = integral_0^T c(T') dT' + L_f alpha(T)            J/kg
//! dH/dT = c(T) + L_f alpha'(T)                            J/(kg K)  (the apparent capacity)
//! ```
//!
//! Tables are piecewise linear and clamped, so `c` is a polynomial of degree <= 4 between
//! breakpoints (table temperatures, `T_s`, `T_l`, `T_b`): `H` is integrated exactly there by
//! 3-point Gauss-Legendre from precomputed knot values, so `H` and `dH/dT` are consistent to
//! round-off. The latent heat of vaporisation is not in `H` (the gas phase only switches the
//! properties): evaporation takes it away as a surface loss (`flux::evaporation`). Mass is Lagrangian: the density used for `m_p = rho v_p` is the solid density
//! at the initial temperature. Valid for `T >= 0` K (continued linearly below, for iterates
//! only); temperatures are in K.

// Negated comparisons (`!(x > 0.0)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::plan::{Material, PhaseProperties, Table};

/// Why a material's tables cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MaterialError {
    #[error("material `{id}`: {what}")]
    Invalid { id: String, what: String },
}

/// Thermal model of one material, ready for fast evaluation.
#[derive(Clone, Debug)]
pub struct ThermalMaterial {
    solidus_k: f64,
    liquidus_k: f64,
    boiling_k: Option<f64>,
    latent_heat_j_per_kg: f64,
    solid_c: Table,
    liquid_c: Table,
    gas_c: Table,
    solid_k: Table,
    liquid_k: Table,
    gas_k: Table,
    /// Breakpoints of `c(T)`, increasing, starting at 0 K.
    knots_k: Vec<f64>,
    /// `integral_0^knot c dT` at each knot, J/kg.
    sensible_at_knot: Vec<f64>,
    /// Density for the Lagrangian mass, kg/m^3.
    pub mass_density_kg_per_m3: f64,
    /// True when c and k do not depend on temperature and there is no latent heat.
    pub is_linear: bool,
    /// True when k does not depend on temperature.
    pub constant_conductivity: bool,
}

/// Gauss-Legendre 3-point nodes and weights on [-1, 1] (exact to degree 5).
const GAUSS3_X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
const GAUSS3_W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];

impl ThermalMaterial {
    /// Build from a plan material; `initial_temperature_k` fixes the Lagrangian density.
    pub fn new(material: &Material, initial_temperature_k: f64) -> Result<Self, MaterialError> {
        let invalid = |what: String| MaterialError::Invalid {
            id: material.id.clone(),
            what,
        };
        let (ts, tl) = (material.solidus_k, material.liquidus_k);
        if !(ts.is_finite() && tl.is_finite() && ts > 0.0 && tl > ts) {
            return Err(invalid(format!(
                "needs 0 < solidus < liquidus, found {ts} K and {tl} K"
            )));
        }
        if let Some(tb) = material.boiling_k {
            if !(tb.is_finite() && tb > tl) {
                return Err(invalid(format!(
                    "boiling temperature {tb} K must exceed the liquidus"
                )));
            }
        }
        let latent = material.latent_heat_fusion_j_per_kg;
        if !(latent.is_finite() && latent >= 0.0) {
            return Err(invalid(format!(
                "latent heat of fusion {latent} J/kg must be >= 0"
            )));
        }
        let gas: &PhaseProperties = material.gas.as_ref().unwrap_or(&material.liquid);
        for (phase, props) in [
            ("solid", &material.solid),
            ("liquid", &material.liquid),
            ("gas", gas),
        ] {
            check_table(&props.heat_capacity_j_per_kg_k, true)
                .map_err(|e| invalid(format!("{phase} heat capacity: {e}")))?;
            check_table(&props.conductivity_w_per_m_k, true)
                .map_err(|e| invalid(format!("{phase} conductivity: {e}")))?;
            check_table(&props.density_kg_per_m3, true)
                .map_err(|e| invalid(format!("{phase} density: {e}")))?;
        }
        let mut knots = vec![0.0, ts, tl];
        if let Some(tb) = material.boiling_k {
            knots.push(tb);
        }
        for props in [&material.solid, &material.liquid, gas] {
            knots.extend(
                props
                    .heat_capacity_j_per_kg_k
                    .temperatures_k
                    .iter()
                    .copied()
                    .filter(|t| *t > 0.0),
            );
        }
        knots.sort_by(f64::total_cmp);
        knots.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1.0));
        let constant_conductivity = material.solid.conductivity_w_per_m_k.is_constant()
            && material.liquid.conductivity_w_per_m_k.is_constant()
            && gas.conductivity_w_per_m_k.is_constant()
            && material.solid.conductivity_w_per_m_k.values[0]
                == material.liquid.conductivity_w_per_m_k.values[0]
            && material.solid.conductivity_w_per_m_k.values[0]
                == gas.conductivity_w_per_m_k.values[0];
        let constant_capacity = material.solid.heat_capacity_j_per_kg_k.is_constant()
            && material.liquid.heat_capacity_j_per_kg_k.is_constant()
            && gas.heat_capacity_j_per_kg_k.is_constant()
            && material.solid.heat_capacity_j_per_kg_k.values[0]
                == material.liquid.heat_capacity_j_per_kg_k.values[0]
            && material.solid.heat_capacity_j_per_kg_k.values[0]
                == gas.heat_capacity_j_per_kg_k.values[0];
        let mut out = ThermalMaterial {
            solidus_k: ts,
            liquidus_k: tl,
            boiling_k: material.boiling_k,
            latent_heat_j_per_kg: latent,
            solid_c: material.solid.heat_capacity_j_per_kg_k.clone(),
            liquid_c: material.liquid.heat_capacity_j_per_kg_k.clone(),
            gas_c: gas.heat_capacity_j_per_kg_k.clone(),
            solid_k: material.solid.conductivity_w_per_m_k.clone(),
            liquid_k: material.liquid.conductivity_w_per_m_k.clone(),
            gas_k: gas.conductivity_w_per_m_k.clone(),
            sensible_at_knot: vec![0.0; knots.len()],
            knots_k: knots,
            mass_density_kg_per_m3: material.solid.density_kg_per_m3.at(initial_temperature_k),
            is_linear: constant_conductivity && constant_capacity && latent == 0.0,
            constant_conductivity,
        };
        for i in 1..out.knots_k.len() {
            let (a, b) = (out.knots_k[i - 1], out.knots_k[i]);
            out.sensible_at_knot[i] = out.sensible_at_knot[i - 1] + out.integrate_capacity(a, b);
        }
        Ok(out)
    }

    pub fn solidus_k(&self) -> f64 {
        self.solidus_k
    }

    pub fn liquidus_k(&self) -> f64 {
        self.liquidus_k
    }

    /// Melt fraction alpha(T) in [0, 1] and its derivative, 1/K.
    pub fn melt_fraction(&self, temperature_k: f64) -> (f64, f64) {
        let width = self.liquidus_k - self.solidus_k;
        let s = (temperature_k - self.solidus_k) / width;
        if s <= 0.0 {
            (0.0, 0.0)
        } else if s >= 1.0 {
            (1.0, 0.0)
        } else {
            (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / width)
        }
    }

    fn is_gas(&self, temperature_k: f64) -> bool {
        self.boiling_k.is_some_and(|tb| temperature_k >= tb)
    }

    /// Specific heat capacity c(T) without latent heat, J/(kg K).
    pub fn heat_capacity(&self, temperature_k: f64) -> f64 {
        if self.is_gas(temperature_k) {
            return self.gas_c.at(temperature_k);
        }
        let (alpha, _) = self.melt_fraction(temperature_k);
        if alpha == 0.0 {
            self.solid_c.at(temperature_k)
        } else if alpha == 1.0 {
            self.liquid_c.at(temperature_k)
        } else {
            (1.0 - alpha) * self.solid_c.at(temperature_k) + alpha * self.liquid_c.at(temperature_k)
        }
    }

    /// Thermal conductivity k(T), W/(m K).
    pub fn conductivity(&self, temperature_k: f64) -> f64 {
        if self.is_gas(temperature_k) {
            return self.gas_k.at(temperature_k);
        }
        let (alpha, _) = self.melt_fraction(temperature_k);
        if alpha == 0.0 {
            self.solid_k.at(temperature_k)
        } else if alpha == 1.0 {
            self.liquid_k.at(temperature_k)
        } else {
            (1.0 - alpha) * self.solid_k.at(temperature_k) + alpha * self.liquid_k.at(temperature_k)
        }
    }

    /// Exact integral of c over [a, b] when no breakpoint lies strictly inside.
    fn integrate_capacity(&self, a: f64, b: f64) -> f64 {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        (0..3)
            .map(|i| GAUSS3_W[i] * self.heat_capacity(mid + half * GAUSS3_X[i]))
            .sum::<f64>()
            * half
    }

    /// Specific enthalpy H(T), J/kg (zero at 0 K), and dH/dT, J/(kg K).
    pub fn enthalpy(&self, temperature_k: f64) -> (f64, f64) {
        // Below 0 K (only ever an unconverged or oscillating iterate) H continues linearly,
        // so that H and dH/dT stay consistent and Newton can get back.
        if temperature_k < 0.0 {
            let c0 = self.heat_capacity(0.0);
            return (c0 * temperature_k, c0);
        }
        let t = temperature_k;
        // Index of the last knot <= t (knots are few: a binary search keeps it O(log n)).
        let i = self.knots_k.partition_point(|&k| k <= t).saturating_sub(1);
        let sensible = self.sensible_at_knot[i] + self.integrate_capacity(self.knots_k[i], t);
        let (alpha, dalpha) = self.melt_fraction(t);
        let h = sensible + self.latent_heat_j_per_kg * alpha;
        let dh = self.heat_capacity(t) + self.latent_heat_j_per_kg * dalpha;
        (h, dh)
    }
}

fn check_table(table: &Table, positive: bool) -> Result<(), String> {
    if table.temperatures_k.is_empty() || table.temperatures_k.len() != table.values.len() {
        return Err("table needs as many values as temperatures, at least one".into());
    }
    if table.temperatures_k.windows(2).any(|w| !(w[1] > w[0])) {
        return Err("table temperatures must increase strictly".into());
    }
    if table
        .values
        .iter()
        .chain(&table.temperatures_k)
        .any(|v| !v.is_finite())
    {
        return Err("table holds a non-finite number".into());
    }
    if positive && table.values.iter().any(|v| *v <= 0.0) {
        return Err("table values must be positive".into());
    }
    Ok(())
}
