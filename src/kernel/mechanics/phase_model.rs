//! The phase-aware constitutive model of the mechanics (docs/method.md section 7, paper eqs 22-23):
//! a thermoelastic solid, a viscous Murnaghan-Tait liquid, a gas above boiling, blended through
//! the mushy range by the melt fraction alpha(T) (the same C1 cubic as the thermal model,
//! `kernel::material`). Stresses are Cauchy stresses in Pa, tension positive.
//!
//! ```text
//! sigma = (1 - alpha) sigma_solid + alpha sigma_liquid
//! sigma_solid  = K(T)/2 (J_e - 1/J_e) I + G(T)/J_e dev(b_e)       J_e = J / J_th(T)
//! J_th(T)      = (1 + a(T) (T - T_0))^3                            a: secant expansion, 1/K
//! sigma_liquid = -p I + 2 eta(T) dev(D)
//! p            = (C/gamma) ((J_l(T) / J)^gamma - 1)                J_l(T) = rho_0 / rho_liquid(T)
//! K = E / (3 (1 - 2 nu)),  G = E / (2 (1 + nu))                   E(T), nu(T) from the tables
//! ```
//!
//! Choices (ours, against the paper's printed form):
//! * The solid is hyperelastic (compressible neo-Hookean with a multiplicative thermal split
//!   F = J_th^(1/3) F_e), not the paper's linearised `(1 + 3 a dT)`: free expansion then gives
//!   exactly J = (1 + a dT)^3 and the model has a stored energy, so an elastic vibration
//!   conserves energy. The isochoric elastic left Cauchy-Green tensor `b_e` (det 1) is carried
//!   per point and updated incrementally, `b_e <- dF_bar b_e dF_bar^T`, which is exactly
//!   `F_bar F_bar^T` while the point stays solid. Melting erases the elastic shear memory:
//!   when alpha rises from alpha_0 to alpha_1, `b_e` relaxes towards I by the fraction
//!   (alpha_1 - alpha_0) / (1 - alpha_0) (so a fully molten point is shear stress free, and it
//!   resolidifies stress free in shear). Valid for small elastic strains (metals), any rotation.
//! * With a `yield_stress` table the solid is elastic-plastic: after this update `b_e` is
//!   returned to the von Mises yield surface (`plasticity`, in `PointState`); `PhaseState`
//!   carries the yield law at min(T, solidus). Without it the solid is purely elastic.
//! * Melting also resets the solid's volumetric reference (`PointState::solid_reference`):
//!   material that melted and resolidifies starts stress free at the liquid's volume and then
//!   contracts thermally; without it the resolidified track would carry GPa tensile stresses
//!   (J_e = J_l / J_th = 1.04 for IN625) and tangle the points behind the pool.
//! * The secant expansion a(T) is taken relative to the body's initial temperature T_0 (the
//!   table's own base, 21 degC for IN625, is within a few kelvin of the usual 293 K start).
//! * The liquid pressure is gauge, zero at the liquid's own density rho_liquid(T) (so a melt
//!   swells by rho_0 / rho_liquid), positive in compression (the physical sign, docs/method.md section 7).
//! * Gas above boiling: the gas phase's density, viscosity and Tait constants when the plan
//!   gives them, otherwise the liquid's (the plan's rule for a missing gas phase); the switch at
//!   boiling is sharp, as in the thermal model. Evaporation recoil is not modelled.
//!
//! Reference: Fan & Li, IMMI 2019 (eqs 22-23); Simo & Hughes, Computational Inelasticity (1998)
//! ch. 9 for the b_e update.

use super::plasticity::YieldLaw;
use super::tensor::{deviator, Mat3};
use crate::kernel::material::{MaterialError, ThermalMaterial};
use crate::plan::{Material, PhaseProperties, Table, Tait};

/// Mechanical properties of one fluid phase.
#[derive(Clone, Debug)]
struct Fluid {
    density_kg_per_m3: Table,
    viscosity_pa_s: Table,
    tait: Tait,
}

/// The phase-aware model of one material.
#[derive(Clone, Debug)]
pub struct PhaseModel {
    thermal: ThermalMaterial,
    young_pa: Table,
    poisson: Table,
    expansion_per_k: Table,
    /// J2 plasticity of the solid (`plasticity`): sigma_y(T) and H(T), Pa; None: elastic.
    yield_stress_pa: Option<Table>,
    hardening_pa: Option<Table>,
    liquid: Fluid,
    gas: Fluid,
    boiling_k: Option<f64>,
    /// Lagrangian density rho_0 (solid at the initial temperature), kg/m^3.
    pub reference_density_kg_per_m3: f64,
    /// T_0, K.
    pub reference_temperature_k: f64,
}

/// The model's coefficients at one temperature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseState {
    /// Melt fraction alpha in [0, 1] (1 in the gas).
    pub melt_fraction: f64,
    /// Solid bulk modulus K(T), Pa.
    pub bulk_pa: f64,
    /// Solid shear modulus G(T), Pa.
    pub shear_pa: f64,
    /// J_th, thermal volume ratio of the solid.
    pub thermal_volume_ratio: f64,
    /// J_l = rho_0 / rho_fluid(T): the fluid's stress-free volume ratio.
    pub fluid_volume_ratio: f64,
    pub tait_c_pa: f64,
    pub tait_gamma: f64,
    /// Fluid viscosity, Pa s.
    pub viscosity_pa_s: f64,
    /// The solid's yield law at min(T, solidus); None: the solid is elastic.
    pub yield_law: Option<YieldLaw>,
}

fn required<'a>(
    table: &'a Option<Table>,
    id: &str,
    what: &str,
) -> Result<&'a Table, MaterialError> {
    table.as_ref().ok_or_else(|| MaterialError::Invalid {
        id: id.into(),
        what: format!("mechanics needs the {what}"),
    })
}

fn fluid(props: &PhaseProperties, id: &str, phase: &str) -> Result<Fluid, MaterialError> {
    let invalid = |what: String| MaterialError::Invalid {
        id: id.into(),
        what,
    };
    let tait = props
        .tait
        .ok_or_else(|| invalid(format!("mechanics needs the {phase} Tait constants")))?;
    if !(tait.c_pa.is_finite() && tait.c_pa > 0.0 && tait.gamma.is_finite() && tait.gamma > 1.0) {
        return Err(invalid(format!(
            "{phase} Tait constants need C > 0 and gamma > 1 (got {} Pa, {})",
            tait.c_pa, tait.gamma
        )));
    }
    let viscosity = props
        .viscosity_pa_s
        .clone()
        .unwrap_or_else(|| Table::constant(0.0));
    if viscosity
        .values
        .iter()
        .any(|v| !(v.is_finite() && *v >= 0.0))
    {
        return Err(invalid(format!("{phase} viscosity must be >= 0")));
    }
    Ok(Fluid {
        density_kg_per_m3: props.density_kg_per_m3.clone(),
        viscosity_pa_s: viscosity,
        tait,
    })
}

impl PhaseModel {
    pub fn new(material: &Material, initial_temperature_k: f64) -> Result<Self, MaterialError> {
        let id = material.id.as_str();
        let thermal = ThermalMaterial::new(material, initial_temperature_k)?;
        let young = required(&material.solid.young_pa, id, "solid Young's modulus")?.clone();
        let poisson = required(&material.solid.poisson, id, "solid Poisson's ratio")?.clone();
        let expansion = required(
            &material.solid.expansion_per_k,
            id,
            "solid thermal expansion",
        )?
        .clone();
        if young.values.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(MaterialError::Invalid {
                id: id.into(),
                what: "Young's modulus must be positive".into(),
            });
        }
        if poisson
            .values
            .iter()
            .any(|v| !(v.is_finite() && *v > -1.0 && *v < 0.5))
        {
            return Err(MaterialError::Invalid {
                id: id.into(),
                what: "Poisson's ratio must lie in (-1, 0.5)".into(),
            });
        }
        if expansion.values.iter().any(|v| !v.is_finite()) {
            return Err(MaterialError::Invalid {
                id: id.into(),
                what: "thermal expansion must be finite".into(),
            });
        }
        let yield_stress = material.solid.yield_stress_pa.clone();
        if let Some(y) = &yield_stress {
            if y.values.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(MaterialError::Invalid {
                    id: id.into(),
                    what: "the yield stress must be positive".into(),
                });
            }
        }
        let hardening = material.solid.hardening_pa.clone();
        if let Some(h) = &hardening {
            if h.values.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(MaterialError::Invalid {
                    id: id.into(),
                    what: "the hardening modulus must be >= 0".into(),
                });
            }
        }
        let liquid = fluid(&material.liquid, id, "liquid")?;
        let gas = match &material.gas {
            Some(g) if g.tait.is_some() => fluid(g, id, "gas")?,
            _ => liquid.clone(),
        };
        Ok(PhaseModel {
            thermal,
            young_pa: young,
            poisson,
            expansion_per_k: expansion,
            yield_stress_pa: yield_stress,
            hardening_pa: hardening,
            liquid,
            gas,
            boiling_k: material.boiling_k,
            reference_density_kg_per_m3: material.solid.density_kg_per_m3.at(initial_temperature_k),
            reference_temperature_k: initial_temperature_k,
        })
    }

    /// Coefficients at temperature `t_k`.
    pub fn at(&self, t_k: f64) -> PhaseState {
        let gas = self.boiling_k.is_some_and(|tb| t_k >= tb);
        let melt_fraction = if gas {
            1.0
        } else {
            self.thermal.melt_fraction(t_k).0
        };
        // Solid moduli are evaluated at min(T, solidus): the tables end below the solidus and
        // only the solid fraction carries them.
        let t_solid = t_k.min(self.thermal.solidus_k());
        let e = self.young_pa.at(t_solid);
        let nu = self.poisson.at(t_solid);
        let linear =
            1.0 + self.expansion_per_k.at(t_solid) * (t_solid - self.reference_temperature_k);
        let fluid = if gas { &self.gas } else { &self.liquid };
        PhaseState {
            melt_fraction,
            bulk_pa: e / (3.0 * (1.0 - 2.0 * nu)),
            shear_pa: e / (2.0 * (1.0 + nu)),
            thermal_volume_ratio: linear * linear * linear,
            fluid_volume_ratio: self.reference_density_kg_per_m3 / fluid.density_kg_per_m3.at(t_k),
            tait_c_pa: fluid.tait.c_pa,
            tait_gamma: fluid.tait.gamma,
            viscosity_pa_s: fluid.viscosity_pa_s.at(t_k),
            yield_law: self.yield_stress_pa.as_ref().map(|y| YieldLaw {
                yield_stress_pa: y.at(t_solid),
                hardening_pa: self.hardening_pa.as_ref().map_or(0.0, |h| h.at(t_solid)),
            }),
        }
    }

    /// Melt fraction only.
    pub fn melt_fraction(&self, t_k: f64) -> f64 {
        self.at(t_k).melt_fraction
    }
}

impl PhaseState {
    /// Tait gauge pressure p = (C/gamma)((J_l/J)^gamma - 1), Pa (compression positive).
    pub fn tait_pressure(&self, j: f64) -> f64 {
        self.tait_c_pa / self.tait_gamma
            * ((self.fluid_volume_ratio / j).powf(self.tait_gamma) - 1.0)
    }

    /// Cauchy stress for total volume ratio `j`, isochoric elastic left Cauchy-Green `b_e`
    /// and rate of deformation `d` (1/s), Pa.
    pub fn stress(&self, j: f64, b_e: &Mat3, d: &Mat3) -> Mat3 {
        let alpha = self.melt_fraction;
        let mut sigma = Mat3::zeros();
        if alpha < 1.0 {
            let je = j / self.thermal_volume_ratio;
            let volumetric = 0.5 * self.bulk_pa * (je - 1.0 / je);
            let solid = Mat3::identity() * volumetric + deviator(b_e) * (self.shear_pa / je);
            sigma += solid * (1.0 - alpha);
        }
        if alpha > 0.0 {
            let fluid = Mat3::identity() * (-self.tait_pressure(j))
                + deviator(d) * (2.0 * self.viscosity_pa_s);
            sigma += fluid * alpha;
        }
        sigma
    }

    /// Tangent bulk modulus d sigma_mean / d ln J, Pa, and the shear modulus, Pa, of the blend
    /// at `j`: the wave speed is sqrt((K_t + 4/3 G) / rho).
    pub fn wave_moduli(&self, j: f64) -> (f64, f64) {
        let alpha = self.melt_fraction;
        let je = j / self.thermal_volume_ratio;
        let solid_bulk = 0.5 * self.bulk_pa * (je + 1.0 / je);
        // Skipped in the pure solid (a pow per point and substep): alpha * fluid_bulk is 0.
        let fluid_bulk = if alpha > 0.0 {
            self.tait_c_pa * (self.fluid_volume_ratio / j).powf(self.tait_gamma)
        } else {
            0.0
        };
        (
            (1.0 - alpha) * solid_bulk + alpha * fluid_bulk,
            (1.0 - alpha) * self.shear_pa,
        )
    }

    /// Stored (Helmholtz) energy per reference volume, J/m^3, whose derivative gives the
    /// elastic and pressure parts of `stress` at fixed temperature:
    /// (1 - alpha) J_th [K/4 (J_e^2 - 1 - 2 ln J_e) + G/2 (tr b_e - 3)]
    /// + alpha (C/gamma) [J_l^gamma J^(1-gamma)/(gamma-1) + J - J_l gamma/(gamma-1)].
    pub fn stored_energy(&self, j: f64, b_e: &Mat3) -> f64 {
        let alpha = self.melt_fraction;
        let jth = self.thermal_volume_ratio;
        let je = j / jth;
        let solid = jth
            * (0.25 * self.bulk_pa * (je * je - 1.0 - 2.0 * je.ln())
                + 0.5 * self.shear_pa * (b_e.trace() - 3.0));
        let (c, g, jl) = (self.tait_c_pa, self.tait_gamma, self.fluid_volume_ratio);
        let fluid = c / g * (jl.powf(g) * j.powf(1.0 - g) / (g - 1.0) + j - jl * g / (g - 1.0));
        (1.0 - alpha) * solid + alpha * fluid
    }
}

/// Advance the isochoric elastic left Cauchy-Green tensor by the increment `f_inc` (det > 0)
/// and relax it for a melt-fraction rise from `alpha_old` to `alpha_new` (module doc).
pub fn update_elastic_strain(b_e: &Mat3, f_inc: &Mat3, alpha_old: f64, alpha_new: f64) -> Mat3 {
    let j_inc = f_inc.determinant();
    let f_bar = f_inc * j_inc.powf(-1.0 / 3.0);
    let mut b = f_bar * b_e * f_bar.transpose();
    if alpha_new >= 1.0 {
        return Mat3::identity();
    }
    if alpha_new > alpha_old {
        let w = (alpha_new - alpha_old) / (1.0 - alpha_old);
        b = b * (1.0 - w) + Mat3::identity() * w;
        let det = b.determinant();
        if det > 0.0 {
            b *= det.powf(-1.0 / 3.0);
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> PhaseState {
        PhaseState {
            melt_fraction: 0.0,
            bulk_pa: 1.5e11,
            shear_pa: 8e10,
            thermal_volume_ratio: 1.01,
            fluid_volume_ratio: 1.1,
            tait_c_pa: 7e7,
            tait_gamma: 7.0,
            viscosity_pa_s: 7e-3,
            yield_law: None,
        }
    }

    /// The stress is the derivative of the stored energy: sigma_mean = dW/dJ (per reference
    /// volume) for the solid and the liquid, checked by central differences.
    #[test]
    fn pressure_is_the_energy_derivative() {
        for alpha in [0.0, 0.3, 1.0] {
            let s = PhaseState {
                melt_fraction: alpha,
                ..state()
            };
            let j = 1.02;
            let h = 1e-6;
            let dw = (s.stored_energy(j + h, &Mat3::identity())
                - s.stored_energy(j - h, &Mat3::identity()))
                / (2.0 * h);
            let mean = s.stress(j, &Mat3::identity(), &Mat3::zeros()).trace() / 3.0;
            assert!(
                (dw - mean).abs() <= 1e-6 * mean.abs().max(1e3),
                "{alpha}: {dw} vs {mean}"
            );
        }
    }

    #[test]
    fn free_states_are_stress_free() {
        let s = state();
        let sigma = s.stress(s.thermal_volume_ratio, &Mat3::identity(), &Mat3::zeros());
        assert!(sigma.norm() < 1e-3);
        let l = PhaseState {
            melt_fraction: 1.0,
            ..s
        };
        assert!(l.tait_pressure(l.fluid_volume_ratio).abs() < 1e-6);
        // Compression gives positive pressure.
        assert!(l.tait_pressure(0.99 * l.fluid_volume_ratio) > 0.0);
    }
}
