//! Cooling rate behind the pool (paper eq 24): on the surface centreline of the measurement
//! track at the measurement time, `d1` where T falls through `from_k` (1563 K) and `d2` where
//! it falls through `to_k` (1273 K), both behind the beam; `rate = (from_k - to_k) /
//! ((d1 - d2) / v)`, K/s, with v the scan speed. Lane et al. 2020 flag the AMMT measured rates
//! as unreliable (motion blur): report, weigh lightly.

// Negated comparisons (`!(x > 0.0)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::line::FieldProbe;
use glam::DVec3;

/// Cooling rate, K/s, from the instantaneous field of `probe` along the ray from `origin`
/// (a surface point near the beam) in `direction`; `hottest_s` is the ray parameter of the
/// hottest point. None when the field never reaches `from_k`.
#[allow(clippy::too_many_arguments)]
pub fn cooling_rate(
    probe: &mut FieldProbe,
    origin: DVec3,
    direction: DVec3,
    hottest_s: f64,
    from_k: f64,
    to_k: f64,
    speed_m_per_s: f64,
    step_m: f64,
    reach_m: f64,
) -> Option<f64> {
    if !(from_k > to_k) || speed_m_per_s <= 0.0 {
        return None;
    }
    if !probe
        .on_ray(origin, direction, hottest_s)
        .is_some_and(|v| v >= from_k)
    {
        return None;
    }
    let max_steps = (reach_m / step_m).ceil() as usize + 1;
    let d1 = probe.crossing(origin, direction, hottest_s, -step_m, from_k, max_steps);
    let d2 = probe.crossing(origin, direction, d1, -step_m, to_k, max_steps);
    let distance = d1 - d2;
    (distance > 0.0).then(|| (from_k - to_k) * speed_m_per_s / distance)
}
