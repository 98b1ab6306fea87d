//! Artificial (numerical) viscosity at the spacing scale, for explicit runs with shocks and a
//! shear-free melt (von Neumann & Richtmyer 1950; Landshoff's linear form, e.g. Belytschko,
//! Liu & Moran, Nonlinear Finite Elements, 2000, s. 6.2.4):
//!
//! ```text
//! eta_art = kappa rho c h          (Pa s; rho inertial density, c wave speed, h spacing)
//! sigma  += 2 eta_art dev(D) + eta_art tr(D) I
//! ```
//!
//! kappa (dimensionless) 0 switches it off (the default of `MechanicsSettings`, and of every
//! analytic test); `hotm run` uses 0.1 (`coupling`). It damps only motions at the scale of a
//! few spacings (its decay time ~ h / (kappa c) per mode of wavelength h); it dissipates, so
//! it belongs in the internal work, not the stored energy. Why it is needed: the melt has no
//! shear stiffness and a viscosity of mPa s, so every isochoric node motion is free; an
//! impulsive melt swelling then tangles the points within a few thermal steps.
//! Chosen by measurement: docs/decisions/0023-mechanics-artificial-viscosity.md.

use super::tensor::{deviator, Mat3};

/// The artificial viscous stress for rate of deformation `d` (1/s), Pa.
pub fn stress(
    kappa: f64,
    density_kg_per_m3: f64,
    wave_speed_m_per_s: f64,
    spacing_m: f64,
    d: &Mat3,
) -> Mat3 {
    if kappa == 0.0 {
        return Mat3::zeros();
    }
    let eta = kappa * density_kg_per_m3 * wave_speed_m_per_s * spacing_m;
    deviator(d) * (2.0 * eta) + Mat3::identity() * (eta * d.trace())
}

/// The viscosity itself, Pa s (for the stable step).
pub fn viscosity(
    kappa: f64,
    density_kg_per_m3: f64,
    wave_speed_m_per_s: f64,
    spacing_m: f64,
) -> f64 {
    kappa * density_kg_per_m3 * wave_speed_m_per_s * spacing_m
}
