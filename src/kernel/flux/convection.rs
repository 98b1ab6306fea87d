//! Newtonian convection (paper eq 20, docs/method.md section 5.2): outward flux `q = h_c (T - T_amb)`, W/m^2, with
//! `h_c` in W/(m^2 K) (>= 0) and temperatures in K. Linear, so its tangent is exact.

/// Outward flux, W/m^2, and its derivative with respect to the surface temperature,
/// W/(m^2 K).
#[inline]
pub fn outward_flux(coefficient_w_per_m2_k: f64, temperature_k: f64, ambient_k: f64) -> (f64, f64) {
    (
        coefficient_w_per_m2_k * (temperature_k - ambient_k),
        coefficient_w_per_m2_k,
    )
}
