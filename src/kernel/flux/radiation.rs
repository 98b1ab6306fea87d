//! Grey-body radiation to the surroundings (paper eq 21, docs/method.md section 5.3): outward flux
//! `q = eps sigma (T^4 - T_amb^4)`, W/m^2, with the implicit Newton tangent
//! `dq/dT = 4 eps sigma T^3`. `sigma` is the CODATA 2018 Stefan-Boltzmann constant 5.670374419e-8
//! W/(m^2 K^4) (the paper printed 5.669e-8, 0.02 % lower). Emissivity in [0, 1]; temperatures in K
//! (>= 0; a negative iterate is clamped to 0 in the tangent only).

/// Stefan-Boltzmann constant, W/(m^2 K^4) (CODATA 2018, exact since the 2019 SI).
pub const STEFAN_BOLTZMANN_W_PER_M2_K4: f64 = 5.670_374_419e-8;

/// Outward flux, W/m^2, and its derivative with respect to the surface temperature,
/// W/(m^2 K).
#[inline]
pub fn outward_flux(emissivity: f64, temperature_k: f64, ambient_k: f64) -> (f64, f64) {
    let c = emissivity * STEFAN_BOLTZMANN_W_PER_M2_K4;
    let t2 = temperature_k * temperature_k;
    let a2 = ambient_k * ambient_k;
    let t = temperature_k.max(0.0);
    (c * (t2 * t2 - a2 * a2), 4.0 * c * t * t * t)
}
