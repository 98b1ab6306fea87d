//! Evaporation from the free surface (docs/method.md section 13): the energy the vapour carries
//! away, its mass, and the recoil pressure it exerts.
//!
//! ```text
//! p_sat(T)  = p0 exp( theta (1/T_b - 1/T) ),       theta = L_v M / R            Pa, K
//! m_dot(T)  = (1 - beta_r) p_sat(T) sqrt( M / (2 pi R T) )                       kg/(m^2 s)
//! q(T)      = L_v m_dot(T)                                                       W/m^2, outward
//! dq/dT     = q(T) (theta / T^2 - 1 / (2 T))                                     W/(m^2 K)
//! p_recoil  = 0.54 p_sat(T)                                                      Pa, absolute
//! ```
//!
//! * Saturation pressure: Clausius-Clapeyron integrated from the normal boiling point
//!   `(T_b, p0 = 101325 Pa)` with a constant molar enthalpy of vaporisation `L_v M` (J/mol):
//!   `L_v` the latent heat of vaporisation per mass (J/kg), `M` the molar mass of the vapour
//!   (kg/mol; hotm's stdlib gives the alloy's mean), `R` the molar gas constant.
//! * Mass flux: Hertz-Knudsen-Langmuir, the one-way flux of a half-Maxwellian at the surface
//!   temperature, of which the fraction `beta_r` recondenses in the Knudsen layer (Anisimov
//!   1968, Sov. Phys. JETP 27, 182; Knight 1979, AIAA J. 17, 519: `beta_r` = 0.18 for sonic
//!   outflow; the form used by Khairallah et al. 2016, Acta Mater. 108, 36). Against an
//!   ambient gas near 1 atm the outflow is subsonic just above boiling and the true net flux is
//!   smaller, so this is an upper bound there, accurate once `p_sat >> p0`.
//! * Energy flux: `L_v m_dot`. The vapour's kinetic energy (about 5 % of `L_v` at Mach 1) and
//!   its enthalpy above the surface temperature are neglected, as in laserbeamFoam and Truchas.
//!   The evaporated mass stays in the body (a diagnostic, not a moving surface), so the
//!   sensible enthalpy it carried stays in the ledger, which is why `L_v m_dot` is the
//!   consistent energy loss.
//! * Recoil pressure: `0.54 p_sat` (Anisimov 1968; laserbeamFoam and MOOSE use 0.54), the
//!   momentum flux of the vapour on the surface, absolute (the ambient is not subtracted).
//!   It is reported, not applied.
//!
//! The flux is applied at every temperature (no switch at `T_b`): it falls off as
//! `exp(-theta/T)` and underflows to zero in a cold body, so the residual stays smooth. Both
//! terms of `dq/dT` are positive below `2 theta` (about 90,000 K for the stdlib alloys), so the
//! flux is increasing and convex over any physical range; the tangent is clamped at zero above.

/// Molar gas constant, J/(mol K) (exact since the 2019 SI).
pub const GAS_CONSTANT_J_PER_MOL_K: f64 = 8.314_462_618;

/// The pressure at which a material's `boiling` point holds, Pa (the normal boiling point,
/// 1 atm).
pub const BOILING_REFERENCE_PRESSURE_PA: f64 = 101_325.0;

/// Recoil pressure over saturation pressure at sonic outflow (Anisimov 1968).
pub const RECOIL_PRESSURE_FACTOR: f64 = 0.54;

/// Fraction of the evaporated flux that recondenses, when the material gives none
/// (Anisimov 1968; Knight 1979 at Mach 1: 0.18).
pub use crate::plan::DEFAULT_RECONDENSATION;

/// The evaporation law of one material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaporation {
    /// Normal boiling point, K.
    pub boiling_k: f64,
    /// Latent heat of vaporisation, J/kg.
    pub latent_heat_j_per_kg: f64,
    /// Molar mass of the vapour, kg/mol.
    pub molar_mass_kg_per_mol: f64,
    /// Recondensed fraction `beta_r`, in [0, 1).
    pub recondensation: f64,
    /// `theta = L_v M / R`, K.
    theta_k: f64,
    /// `(1 - beta_r) p0 sqrt(M / (2 pi R))`, kg K^(1/2) / (m^2 s).
    mass_coefficient: f64,
}

impl Evaporation {
    /// The law from its data (SI units).
    pub fn new(
        boiling_k: f64,
        latent_heat_j_per_kg: f64,
        molar_mass_kg_per_mol: f64,
        recondensation: f64,
    ) -> Self {
        let r = GAS_CONSTANT_J_PER_MOL_K;
        Evaporation {
            boiling_k,
            latent_heat_j_per_kg,
            molar_mass_kg_per_mol,
            recondensation,
            theta_k: latent_heat_j_per_kg * molar_mass_kg_per_mol / r,
            mass_coefficient: (1.0 - recondensation)
                * BOILING_REFERENCE_PRESSURE_PA
                * (molar_mass_kg_per_mol / (2.0 * std::f64::consts::PI * r)).sqrt(),
        }
    }

    /// The law of a plan material; None when it lacks the boiling point, the latent heat of
    /// vaporisation or the molar mass.
    pub fn of_material(m: &crate::plan::Material) -> Option<Self> {
        Some(Evaporation::new(
            m.boiling_k?,
            m.latent_heat_vaporization_j_per_kg?,
            m.molar_mass_kg_per_mol?,
            m.recondensation,
        ))
    }

    /// `theta = L_v M / R`, K: `d ln p_sat / dT = theta / T^2`.
    pub fn theta_k(&self) -> f64 {
        self.theta_k
    }

    /// Saturation pressure, Pa (zero at or below 0 K).
    #[inline]
    pub fn saturation_pressure_pa(&self, temperature_k: f64) -> f64 {
        if temperature_k <= 0.0 {
            return 0.0;
        }
        BOILING_REFERENCE_PRESSURE_PA
            * (self.theta_k * (1.0 / self.boiling_k - 1.0 / temperature_k)).exp()
    }

    /// Net evaporated mass flux, kg/(m^2 s), and its derivative, kg/(m^2 s K) (both zero at
    /// or below 0 K).
    #[inline]
    pub fn mass_flux(&self, temperature_k: f64) -> (f64, f64) {
        if temperature_k <= 0.0 {
            return (0.0, 0.0);
        }
        let t = temperature_k;
        let m = self.mass_coefficient * (self.theta_k * (1.0 / self.boiling_k - 1.0 / t)).exp()
            / t.sqrt();
        let slope = m * (self.theta_k / (t * t) - 0.5 / t);
        (m, slope.max(0.0))
    }

    /// Outward energy flux `L_v m_dot`, W/m^2, and its derivative, W/(m^2 K).
    #[inline]
    pub fn outward_flux(&self, temperature_k: f64) -> (f64, f64) {
        let (m, dm) = self.mass_flux(temperature_k);
        (
            self.latent_heat_j_per_kg * m,
            self.latent_heat_j_per_kg * dm,
        )
    }

    /// Recoil pressure on the surface, Pa (absolute).
    #[inline]
    pub fn recoil_pressure_pa(&self, temperature_k: f64) -> f64 {
        RECOIL_PRESSURE_FACTOR * self.saturation_pressure_pa(temperature_k)
    }

    /// A bound on the temperature change of an evaporating surface over which the flux
    /// changes by at most the factor `e^fraction`: `fraction T^2 / theta`, K.
    pub fn temperature_scale_k(&self, temperature_k: f64, fraction: f64) -> f64 {
        fraction * temperature_k * temperature_k / self.theta_k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// IN625 proxy data (nickel's boiling point, latent heat of vaporisation and molar mass, as
    /// in `docs/materials.md`); the reference values below follow from the equations at the
    /// top of this file (Clausius-Clapeyron, Hertz-Knudsen-Langmuir), worked by hand.
    fn in625_proxy() -> Evaporation {
        Evaporation::new(3186.0, 6.31e6, 0.0587, 0.18)
    }

    #[test]
    fn saturation_pressure_is_one_atmosphere_at_boiling() {
        let e = in625_proxy();
        let p = e.saturation_pressure_pa(3186.0);
        assert!((p - 101_325.0).abs() < 1e-9 * 101_325.0, "{p}");
        // theta = L_v M / R = 44,549 K for these data (L_v M / R, the Clausius-Clapeyron exponent).
        assert!((e.theta_k() - 44_549.0).abs() < 1.0, "{}", e.theta_k());
        // p_sat(1.1 T_b) = 3.57 atm, p_sat(1.2 T_b) = 10.3 atm (Clausius-Clapeyron about 1 atm at T_b).
        let atm = |t: f64| e.saturation_pressure_pa(t) / 101_325.0;
        assert!(
            (atm(1.1 * 3186.0) - 3.57).abs() < 0.01,
            "{}",
            atm(1.1 * 3186.0)
        );
        assert!(
            (atm(1.2 * 3186.0) - 10.3).abs() < 0.05,
            "{}",
            atm(1.2 * 3186.0)
        );
    }

    #[test]
    fn mass_and_energy_flux_match_hand_values() {
        let e = in625_proxy();
        // m_dot(T_b) = 0.82 p0 sqrt(M / (2 pi R T_b)), computed by hand here.
        let expected = 0.82
            * 101_325.0
            * (0.0587 / (2.0 * std::f64::consts::PI * GAS_CONSTANT_J_PER_MOL_K * 3186.0)).sqrt();
        let (m, _) = e.mass_flux(3186.0);
        assert!((m - expected).abs() < 1e-12 * expected);
        // By hand from the same law: 49.34 kg/(m^2 s), 3.11e8 W/m^2 at T_b; 463.2 and 2.92e9 at 1.2 T_b.
        assert!((m - 49.34).abs() < 0.01, "{m}");
        let (q, _) = e.outward_flux(3186.0);
        assert!((q / 3.11e8 - 1.0).abs() < 0.005, "{q}");
        let (m12, _) = e.mass_flux(1.2 * 3186.0);
        assert!((m12 / 463.2 - 1.0).abs() < 0.002, "{m12}");
        // Recoil 0.54 p_sat: 5.47e4 Pa at T_b.
        assert!((e.recoil_pressure_pa(3186.0) - 0.54 * 101_325.0).abs() < 1e-6);
    }

    #[test]
    fn tangent_matches_finite_differences() {
        let e = in625_proxy();
        for t in [
            800.0, 1623.0, 2500.0, 3186.0, 3500.0, 3823.0, 4779.0, 6372.0,
        ] {
            let (q, dq) = e.outward_flux(t);
            let (m, dm) = e.mass_flux(t);
            // A step of a thousandth of the flux's e-folding temperature: truncation ~1e-7.
            let h = 1e-3 * t * t / e.theta_k();
            let fd_q = (e.outward_flux(t + h).0 - e.outward_flux(t - h).0) / (2.0 * h);
            let fd_m = (e.mass_flux(t + h).0 - e.mass_flux(t - h).0) / (2.0 * h);
            assert!(
                (dq - fd_q).abs() <= 1e-6 * fd_q.abs(),
                "T {t}: {dq} vs {fd_q}"
            );
            assert!(
                (dm - fd_m).abs() <= 1e-6 * fd_m.abs(),
                "T {t}: {dm} vs {fd_m}"
            );
            // The closed form: d ln q / dT = theta / T^2 - 1 / (2 T).
            let log_slope = e.theta_k() / (t * t) - 0.5 / t;
            assert!((dq / q - log_slope).abs() <= 1e-12 * log_slope);
            assert!((dm / m - log_slope).abs() <= 1e-12 * log_slope);
        }
    }

    #[test]
    fn cold_and_invalid_temperatures_give_zero_not_nan() {
        let e = in625_proxy();
        for t in [-10.0, 0.0, 1e-300, 1.0, 293.0] {
            let (q, dq) = e.outward_flux(t);
            assert!(
                q.is_finite() && dq.is_finite() && q >= 0.0 && dq >= 0.0,
                "{t}"
            );
            assert!(q < 1e-40, "{t}: {q}");
        }
        // Far above boiling the exponent is bounded by theta / T_b: finite, no overflow.
        let (q, dq) = e.outward_flux(1e7);
        assert!(q.is_finite() && dq.is_finite() && dq >= 0.0);
    }

    #[test]
    fn flux_is_increasing_and_convex_in_the_physical_range() {
        let e = in625_proxy();
        let mut last = (0.0, 0.0);
        for i in 1..200 {
            let t = 40.0 * i as f64;
            let (q, dq) = e.outward_flux(t);
            assert!(q >= last.0 && dq >= last.1, "{t}");
            last = (q, dq);
        }
    }

    #[test]
    fn recondensation_scales_the_flux() {
        let a = Evaporation::new(3186.0, 6.31e6, 0.0587, 0.18);
        let b = Evaporation::new(3186.0, 6.31e6, 0.0587, 0.0);
        let t = 3400.0;
        assert!((a.mass_flux(t).0 / b.mass_flux(t).0 - 0.82).abs() < 1e-12);
        assert_eq!(a.saturation_pressure_pa(t), b.saturation_pressure_pa(t));
    }
}
