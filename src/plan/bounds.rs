//! The magnitudes hotm accepts wherever a number comes in: a recipe (`lang::check`, with the
//! span of the value), an event file (`scan::ornl`, with its line) and a plan (`plan::validate`,
//! with the plan field). The bounds are far outside any laser additive manufacturing scene and
//! exist to refuse absurd input (`coarsest = 1e308 m`, `until = 1e300 s`, a coordinate of
//! `1e30` in an event file) before it reaches code that loops or allocates by it; the sizes of a
//! run (memory, time steps, disk) have their own, liftable limits in `compile::limits`.

/// Largest coordinate or size, m (1 km): no build plate comes near it.
pub const MAX_LENGTH_M: f64 = 1e3;
/// Smallest positive spacing, radius, hatch, layer thickness or region size, m (1 angstrom,
/// the size of an atom, below which a continuum model means nothing).
pub const MIN_LENGTH_M: f64 = 1e-10;
/// Longest simulated time, scan time or duration, s (one day).
pub const MAX_TIME_S: f64 = 86_400.0;
/// Highest temperature anywhere (initial, ambient, fixed, material tables, isotherms), K
/// (tests place a melting range out of reach at 1e5 K; no process comes near 1e6 K).
pub const MAX_TEMPERATURE_K: f64 = 1e6;
/// Largest laser power, W (1 MW; industrial lasers reach 100 kW).
pub const MAX_POWER_W: f64 = 1e6;
/// Largest scan or jump speed, m/s (galvanometer scanners reach tens of m/s).
pub const MAX_SPEED_M_PER_S: f64 = 1e3;

/// Why `value_m` is not a coordinate hotm accepts (None when it is).
pub fn coordinate_problem(value_m: f64) -> Option<String> {
    if !value_m.is_finite() {
        return Some(format!("{value_m} is not a finite number"));
    }
    (value_m.abs() > MAX_LENGTH_M).then(|| format!("{value_m:e} m is beyond 1 km from the origin"))
}

/// Why `value_m` is not a positive size hotm accepts (None when it is): finite, at least
/// [`MIN_LENGTH_M`] and at most [`MAX_LENGTH_M`].
pub fn size_problem(value_m: f64) -> Option<String> {
    if !value_m.is_finite() {
        return Some(format!("{value_m} is not a finite number"));
    }
    if value_m < MIN_LENGTH_M {
        return Some(format!(
            "{value_m:e} m is below 1e-10 m (the size of an atom)"
        ));
    }
    (value_m > MAX_LENGTH_M).then(|| format!("{value_m:e} m is beyond 1 km"))
}

/// Why `value_s` is not a time or duration hotm accepts (None when it is): finite, at least 0,
/// at most [`MAX_TIME_S`].
pub fn time_problem(value_s: f64) -> Option<String> {
    if !value_s.is_finite() {
        return Some(format!("{value_s} is not a finite number"));
    }
    if value_s < 0.0 {
        return Some(format!("{value_s:e} s is negative"));
    }
    (value_s > MAX_TIME_S)
        .then(|| format!("{value_s:e} s is longer than a day ({MAX_TIME_S} s) of simulated time"))
}

/// Why `value_k` is not an absolute temperature hotm accepts (None when it is): finite,
/// above 0 K, at most [`MAX_TEMPERATURE_K`].
pub fn temperature_problem(value_k: f64) -> Option<String> {
    if !value_k.is_finite() {
        return Some(format!("{value_k} is not a finite number"));
    }
    if value_k <= 0.0 {
        return Some(format!("{value_k} K is not above absolute zero"));
    }
    (value_k > MAX_TEMPERATURE_K).then(|| format!("{value_k:e} K is beyond 1e6 K"))
}

/// Why `value_w` is not a power hotm accepts (None when it is): finite, at least 0, at most
/// [`MAX_POWER_W`].
pub fn power_problem(value_w: f64) -> Option<String> {
    if !value_w.is_finite() {
        return Some(format!("{value_w} is not a finite number"));
    }
    if value_w < 0.0 {
        return Some(format!("{value_w} W is negative"));
    }
    (value_w > MAX_POWER_W).then(|| format!("{value_w:e} W is beyond 1 MW"))
}

/// Why `value_m_per_s` is not a speed hotm accepts (None when it is): finite, above 0, at most
/// [`MAX_SPEED_M_PER_S`].
pub fn speed_problem(value_m_per_s: f64) -> Option<String> {
    if !value_m_per_s.is_finite() {
        return Some(format!("{value_m_per_s} is not a finite number"));
    }
    if value_m_per_s <= 0.0 {
        return Some(format!("{value_m_per_s} m/s is not positive"));
    }
    (value_m_per_s > MAX_SPEED_M_PER_S).then(|| format!("{value_m_per_s:e} m/s is beyond 1 km/s"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages spell the bounds out in words: they must stay these numbers.
    #[test]
    fn the_words_match_the_numbers() {
        assert_eq!(
            (MAX_LENGTH_M, MIN_LENGTH_M, MAX_TIME_S),
            (1e3, 1e-10, 86_400.0)
        );
        assert_eq!(
            (MAX_TEMPERATURE_K, MAX_POWER_W, MAX_SPEED_M_PER_S),
            (1e6, 1e6, 1e3)
        );
    }

    #[test]
    fn bounds_accept_the_usual_and_refuse_the_absurd() {
        assert_eq!(coordinate_problem(-2e-3), None);
        assert!(coordinate_problem(1e30).is_some());
        assert!(coordinate_problem(f64::NAN).is_some());
        assert_eq!(size_problem(10e-6), None);
        assert!(size_problem(1e-313).is_some());
        assert!(size_problem(1e308).is_some());
        assert_eq!(time_problem(0.0), None);
        assert!(time_problem(1e300).is_some());
        assert!(time_problem(-1.0).is_some());
        assert_eq!(temperature_problem(293.0), None);
        assert!(temperature_problem(0.0).is_some());
        assert!(temperature_problem(f64::INFINITY).is_some());
        assert_eq!(power_problem(0.0), None);
        assert!(power_problem(150e6).is_some());
        assert_eq!(speed_problem(0.8), None);
        assert!(speed_problem(0.0).is_some());
    }
}
