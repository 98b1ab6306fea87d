//! The solidification record against temperature fields with known answers: a planar isotherm
//! moving as a front, `T(x, t) = T0 + G (n . x - V t)` (cooling rate G V, gradient G, velocity V
//! exactly), tent-shaped heat-and-cool histories, a history quadratic in time, and remelting.

use glam::DVec3;
use hotm::output::isotherm_velocity::isotherm_velocities;
use hotm::output::solidification::{
    ObservedStep, SolidificationError, SolidificationRecorder, SolidificationThresholds,
};

/// 316L-like solidus and liquidus, K.
const THRESHOLDS: SolidificationThresholds = SolidificationThresholds {
    solidus_k: 1658.0,
    liquidus_k: 1723.0,
};

fn relative_error(found: f64, expected: f64) -> f64 {
    (found - expected).abs() / expected.abs()
}

/// Feed `temperature(point, t)` and `gradient(point, t)` at the given times.
fn run(
    n_points: usize,
    times_s: &[f64],
    thresholds: SolidificationThresholds,
    temperature_k: impl Fn(usize, f64) -> f64,
    gradient_k_per_m: impl Fn(usize, f64) -> [f64; 3],
) -> SolidificationRecorder {
    let mut recorder = SolidificationRecorder::new(n_points, thresholds).unwrap();
    let mut temperatures = vec![0.0; n_points];
    let mut gradients = vec![DVec3::ZERO; n_points];
    for &time_s in times_s {
        for point_idx in 0..n_points {
            temperatures[point_idx] = temperature_k(point_idx, time_s);
            gradients[point_idx] = DVec3::from(gradient_k_per_m(point_idx, time_s));
        }
        recorder
            .observe(&ObservedStep {
                time_s,
                temperature_k: &temperatures,
                temperature_gradient_k_per_m: &gradients,
            })
            .unwrap();
    }
    recorder
}

/// Non-uniform time steps from 0 to `end_s`, about `dt_s` apart.
fn uneven_times(dt_s: f64, end_s: f64) -> Vec<f64> {
    let mut times = vec![0.0];
    let mut step = 0;
    while *times.last().unwrap() < end_s {
        let factor = 1.0 + 0.5 * (1.7 * step as f64).sin();
        times.push(times.last().unwrap() + dt_s * factor);
        step += 1;
    }
    times
}

#[test]
fn moving_isotherm_gives_cooling_rate_gradient_and_velocity_to_round_off() {
    // Front moving along n = (1, 2, 2)/3 at V; gradient G n; the whole line starts molten.
    let gradient_k_per_m = 2.0e6;
    let velocity_m_per_s = 0.35;
    let normal = [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0];
    let start_k = THRESHOLDS.liquidus_k + 150.0;
    let n_points = 200;
    let positions: Vec<[f64; 3]> = (0..n_points)
        .map(|i| {
            let s = 1.0e-6 * i as f64; // distance along the normal, m
            [
                normal[0] * s + 2.0e-5,
                normal[1] * s - 1.0e-5,
                normal[2] * s,
            ]
        })
        .collect();
    let along = |point_idx: usize| -> f64 {
        let p = positions[point_idx];
        normal[0] * p[0] + normal[1] * p[1] + normal[2] * p[2]
    };
    let temperature = |point_idx: usize, t: f64| {
        start_k + gradient_k_per_m * (along(point_idx) - velocity_m_per_s * t)
    };
    let gradient = |_: usize, _: f64| normal.map(|c| gradient_k_per_m * c);
    // Long enough for the farthest point to cool below the solidus.
    let end_s = (start_k + gradient_k_per_m * along(n_points - 1) - THRESHOLDS.solidus_k + 50.0)
        / (gradient_k_per_m * velocity_m_per_s);
    let times = uneven_times(2.0e-6, end_s);
    let recorder = run(n_points, &times, THRESHOLDS, temperature, gradient);

    assert_eq!(recorder.n_solidified(), n_points);
    assert_eq!(recorder.n_still_molten(), 0);
    let cooling_rate = gradient_k_per_m * velocity_m_per_s;
    let mut worst = [0.0f64; 5];
    for point_idx in 0..n_points {
        let event = recorder.last_event(point_idx).unwrap();
        let base_k = start_k + gradient_k_per_m * along(point_idx);
        let solidus_time = (base_k - THRESHOLDS.solidus_k) / cooling_rate;
        let liquidus_time = (base_k - THRESHOLDS.liquidus_k) / cooling_rate;
        assert_eq!(event.melt_time_s, 0.0, "molten from the first observation");
        let errors = [
            (event.solidification_time_s - solidus_time).abs() / solidus_time,
            (event.liquidus_time_s - liquidus_time).abs() / liquidus_time,
            relative_error(event.cooling_rate_k_per_s, cooling_rate),
            relative_error(event.gradient_k_per_m, gradient_k_per_m),
            relative_error(event.velocity_m_per_s().unwrap(), velocity_m_per_s),
        ];
        for (w, e) in worst.iter_mut().zip(errors) {
            *w = w.max(e);
        }
    }
    eprintln!(
        "worst relative errors [t_s, t_l, cooling rate, G, V]: {:?}",
        worst.map(|e| format!("{e:.2e}"))
    );
    for error in worst {
        assert!(error < 1.0e-9, "round-off only, found {worst:?}");
    }
    // ExaCA rows: one liquidus event per point, tm = 0, cr = G V.
    let events = recorder.liquidus_events();
    assert_eq!(events.len(), n_points);
    for event in events {
        assert_eq!(event.melt_time_s, 0.0);
        assert!(relative_error(event.cooling_rate_k_per_s, cooling_rate) < 1.0e-9);
        assert!(relative_error(event.gradient_k_per_m, gradient_k_per_m) < 1.0e-12);
        assert!(relative_error(event.velocity_m_per_s().unwrap(), velocity_m_per_s) < 1.0e-9);
        let base_k = start_k + gradient_k_per_m * along(event.point_idx);
        assert!(
            relative_error(
                event.liquidus_time_s,
                (base_k - THRESHOLDS.liquidus_k) / cooling_rate
            ) < 1.0e-9
        );
    }
}

#[test]
fn heat_and_cool_tent_history_gives_melt_time_and_a_time_varying_gradient() {
    // T rises at `heating` K/s to a peak at t_peak(point), then falls at `cooling` K/s; the
    // gradient changes linearly in time, so its interpolation between steps is exact.
    let heating = 4.0e6;
    let cooling = 1.5e6;
    let peak_k = 2400.0;
    let n_points = 40;
    let peak_time = |point_idx: usize| 2.0e-4 + 3.0e-6 * point_idx as f64;
    let temperature = |point_idx: usize, t: f64| {
        let t_peak = peak_time(point_idx);
        if t <= t_peak {
            peak_k - heating * (t_peak - t)
        } else {
            peak_k - cooling * (t - t_peak)
        }
    };
    let gradient = |point_idx: usize, t: f64| {
        [
            1.0e6 + 2.0e9 * t,
            -3.0e5 * point_idx as f64,
            5.0e5 - 1.0e9 * t,
        ]
    };
    let times = uneven_times(1.0e-6, 1.0e-3);
    let recorder = run(n_points, &times, THRESHOLDS, temperature, gradient);
    assert_eq!(recorder.n_solidified(), n_points);
    for point_idx in 0..n_points {
        let event = recorder.last_event(point_idx).unwrap();
        let t_peak = peak_time(point_idx);
        let melt_time = t_peak - (peak_k - THRESHOLDS.liquidus_k) / heating;
        let solidus_time = t_peak + (peak_k - THRESHOLDS.solidus_k) / cooling;
        let liquidus_time = t_peak + (peak_k - THRESHOLDS.liquidus_k) / cooling;
        assert!(relative_error(event.melt_time_s, melt_time) < 1.0e-11);
        assert!(relative_error(event.solidification_time_s, solidus_time) < 1.0e-11);
        assert!(relative_error(event.liquidus_time_s, liquidus_time) < 1.0e-11);
        assert!(relative_error(event.cooling_rate_k_per_s, cooling) < 1.0e-8);
        let g = gradient(point_idx, solidus_time);
        let magnitude = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        assert!(relative_error(event.gradient_k_per_m, magnitude) < 1.0e-11);
        assert!(relative_error(event.velocity_m_per_s().unwrap(), cooling / magnitude) < 1.0e-8);
    }
}

#[test]
fn quadratic_history_gives_the_cooling_rate_at_the_crossing_not_the_secant() {
    // T = T_start - b t - c t^2: dT/dt at the crossing is -(b + 2 c t). The secant over a step
    // is off by c dt; the three-step quadratic is exact up to round-off.
    let start_k = 1800.0;
    let b = 2.0e5;
    let c = 4.0e9;
    let dt_s = 2.0e-6;
    let temperature = |_: usize, t: f64| start_k - b * t - c * t * t;
    let gradient = |_: usize, _: f64| [0.0, 0.0, 1.0e6];
    let times: Vec<f64> = (0..400).map(|k| dt_s * k as f64).collect();
    let recorder = run(1, &times, THRESHOLDS, temperature, gradient);
    let event = recorder.last_event(0).unwrap();
    // Exact solidus crossing time: root of c t^2 + b t - (T_start - T_s) = 0.
    let drop_k = start_k - THRESHOLDS.solidus_k;
    let exact_time = (-b + (b * b + 4.0 * c * drop_k).sqrt()) / (2.0 * c);
    let exact_rate = b + 2.0 * c * exact_time;
    // Linear interpolation in time: |error| <= max|T''| dt^2 / 8 in temperature.
    let time_bound = 2.0 * c * dt_s * dt_s / 8.0 / exact_rate;
    assert!((event.solidification_time_s - exact_time).abs() <= time_bound);
    // The rate is evaluated at the interpolated time, so its error is 2 c times the time error.
    let rate_bound = 2.0 * c * time_bound + 1.0e-9 * exact_rate;
    let rate_error = (event.cooling_rate_k_per_s - exact_rate).abs();
    assert!(
        rate_error <= rate_bound,
        "rate error {rate_error} > {rate_bound}"
    );
    let rate_at_recorded_time = b + 2.0 * c * event.solidification_time_s;
    assert!(relative_error(event.cooling_rate_k_per_s, rate_at_recorded_time) < 1.0e-9);
    // The secant would be at least this far off somewhere in the step; make sure we beat it.
    assert!(rate_error < 0.1 * c * dt_s);
}

#[test]
fn remelting_from_the_mushy_zone_and_from_solid_is_recorded_per_cycle() {
    // One point, piecewise-linear history through (time us, temperature K) corners.
    let corners = [
        (0.0, 1500.0),
        (10.0, 1800.0), // melt at 1723
        (20.0, 1700.0), // back into the mushy zone (liquidus crossing 1)
        (30.0, 1760.0), // remelt from the mushy zone
        (40.0, 1600.0), // liquidus crossing 2, solidification
        (50.0, 1400.0),
        (60.0, 1900.0), // remelt from solid
        (70.0, 1300.0), // liquidus crossing 3, solidification
        (80.0, 1700.0), // only mushy: no melt
        (90.0, 1200.0),
    ];
    let history = |t_s: f64| {
        let t_us = t_s * 1.0e6;
        let k = corners
            .windows(2)
            .position(|w| t_us <= w[1].0)
            .unwrap_or(corners.len() - 2);
        let ((t0, y0), (t1, y1)) = (corners[k], corners[k + 1]);
        y0 + (y1 - y0) * (t_us - t0) / (t1 - t0)
    };
    // Steps of 1 us put every corner on a step, so interpolation is exact.
    let times: Vec<f64> = (0..=90).map(|k| 1.0e-6 * k as f64).collect();
    let recorder = run(
        1,
        &times,
        THRESHOLDS,
        |_, t| history(t),
        |_, _| [3.0e6, 0.0, 0.0],
    );
    let crossing = |t0_us: f64, y0: f64, t1_us: f64, y1: f64, level: f64| {
        1.0e-6 * (t0_us + (t1_us - t0_us) * (level - y0) / (y1 - y0))
    };
    let events = recorder.liquidus_events();
    assert_eq!(events.len(), 3, "{events:?}");
    let first_melt = crossing(0.0, 1500.0, 10.0, 1800.0, 1723.0);
    let remelt_mushy = crossing(20.0, 1700.0, 30.0, 1760.0, 1723.0);
    let remelt_solid = crossing(50.0, 1400.0, 60.0, 1900.0, 1723.0);
    let close = |a: f64, b: f64| (a - b).abs() < 1.0e-15;
    assert!(close(events[0].melt_time_s, first_melt));
    assert!(close(
        events[0].liquidus_time_s,
        crossing(10.0, 1800.0, 20.0, 1700.0, 1723.0)
    ));
    assert!(relative_error(events[0].cooling_rate_k_per_s, 1.0e7) < 1.0e-9);
    assert!(close(events[1].melt_time_s, remelt_mushy));
    assert!(close(
        events[1].liquidus_time_s,
        crossing(30.0, 1760.0, 40.0, 1600.0, 1723.0)
    ));
    assert!(relative_error(events[1].cooling_rate_k_per_s, 1.6e7) < 1.0e-9);
    assert!(close(events[2].melt_time_s, remelt_solid));
    assert!(relative_error(events[2].cooling_rate_k_per_s, 6.0e7) < 1.0e-9);
    // The kept solidification event is the last cycle.
    let last = recorder.last_event(0).unwrap();
    assert!(close(last.melt_time_s, remelt_solid));
    assert!(close(
        last.solidification_time_s,
        crossing(60.0, 1900.0, 70.0, 1300.0, 1658.0)
    ));
    assert!(relative_error(last.cooling_rate_k_per_s, 6.0e7) < 1.0e-9);
    assert!(relative_error(last.velocity_m_per_s().unwrap(), 6.0e7 / 3.0e6) < 1.0e-9);
    assert_eq!(recorder.n_still_molten(), 0);
}

#[test]
fn one_long_step_can_melt_cool_and_solidify_and_a_pure_metal_works() {
    // Pure metal (solidus = liquidus); first step heats through the melt point, the second
    // falls from above it to below it: melting, liquidus and solidus crossings all found.
    let pure = SolidificationThresholds {
        solidus_k: 1728.0,
        liquidus_k: 1728.0,
    };
    let temperatures = [300.0, 2000.0, 1000.0];
    let times = [0.0, 1.0e-5, 2.0e-5];
    let recorder = run(
        1,
        &times,
        pure,
        |_, t| temperatures[(t / 1.0e-5).round() as usize],
        |_, _| [0.0; 3],
    );
    let event = recorder.last_event(0).unwrap();
    assert!((event.melt_time_s - 1.0e-5 * (1728.0 - 300.0) / 1700.0).abs() < 1e-18);
    let solidus_time = 1.0e-5 + 1.0e-5 * (2000.0 - 1728.0) / 1000.0;
    assert!((event.solidification_time_s - solidus_time).abs() < 1e-18);
    assert_eq!(event.liquidus_time_s, event.solidification_time_s);
    assert!(event.cooling_rate_k_per_s > 0.0);
    // Zero gradient: the velocity is undefined, not infinite or NaN.
    assert_eq!(event.gradient_k_per_m, 0.0);
    assert_eq!(event.velocity_m_per_s(), None);
}

#[test]
fn points_that_only_reach_the_mushy_zone_or_stay_molten_are_not_solidified() {
    let temperature = |point_idx: usize, t: f64| match point_idx {
        0 => 1000.0 + 7.0e5 * t.min(1.0e-3), // up to 1700 K: mushy only
        1 => 1000.0 + 2.0e6 * t,             // melts and stays molten
        _ => 1000.0,                         // never warms
    };
    let times: Vec<f64> = (0..=100).map(|k| 1.0e-5 * k as f64).collect();
    let recorder = run(3, &times, THRESHOLDS, temperature, |_, _| [1.0; 3]);
    assert_eq!(recorder.n_solidified(), 0);
    assert_eq!(recorder.solidified().count(), 0);
    assert_eq!(recorder.n_still_molten(), 1);
    assert!(recorder.liquidus_events().is_empty());
}

#[test]
fn bad_thresholds_lengths_and_times_are_errors() {
    for (solidus_k, liquidus_k) in [
        (1700.0, 1600.0),
        (f64::NAN, 1600.0),
        (1600.0, f64::INFINITY),
    ] {
        let thresholds = SolidificationThresholds {
            solidus_k,
            liquidus_k,
        };
        assert!(matches!(
            SolidificationRecorder::new(3, thresholds),
            Err(SolidificationError::BadThresholds { .. })
        ));
    }
    let mut recorder = SolidificationRecorder::new(2, THRESHOLDS).unwrap();
    let temperatures = [300.0, 300.0];
    let gradients = [DVec3::ZERO; 2];
    let short = [300.0];
    assert!(matches!(
        recorder.observe(&ObservedStep {
            time_s: 0.0,
            temperature_k: &short,
            temperature_gradient_k_per_m: &gradients,
        }),
        Err(SolidificationError::LengthMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
    assert!(matches!(
        recorder.observe(&ObservedStep {
            time_s: 0.0,
            temperature_k: &temperatures,
            temperature_gradient_k_per_m: &gradients[..1],
        }),
        Err(SolidificationError::LengthMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
    let ok = ObservedStep {
        time_s: 1.0e-3,
        temperature_k: &temperatures,
        temperature_gradient_k_per_m: &gradients,
    };
    recorder.observe(&ok).unwrap();
    for time_s in [1.0e-3, 0.5e-3, f64::NAN] {
        let step = ObservedStep { time_s, ..ok };
        assert!(
            matches!(
                recorder.observe(&step),
                Err(SolidificationError::BadTime { .. })
            ),
            "{time_s}"
        );
    }
}

/// One-million-point observe timing (HOTM_LONG=1): a front sweeping the points so every step
/// has crossings, to show the per-step cost is O(points) and small next to a kernel step.
#[test]
fn one_million_points_observe_timing_when_long() {
    if std::env::var("HOTM_LONG").is_err() {
        return;
    }
    let n_points = 1_000_000;
    let n_steps = 50;
    let mut recorder = SolidificationRecorder::new(n_points, THRESHOLDS).unwrap();
    let mut temperatures = vec![0.0; n_points];
    let gradients = vec![DVec3::new(1.0e6, 0.0, 0.0); n_points];
    let mut observe_s = 0.0;
    for step in 0..n_steps {
        let t = 1.0e-6 * step as f64;
        for (point_idx, temperature) in temperatures.iter_mut().enumerate() {
            // Hot at first, cooling at a rate that varies across the points.
            *temperature = 2000.0 - (1.0e7 + 10.0 * point_idx as f64) * t;
        }
        let start = std::time::Instant::now();
        recorder
            .observe(&ObservedStep {
                time_s: t,
                temperature_k: &temperatures,
                temperature_gradient_k_per_m: &gradients,
            })
            .unwrap();
        observe_s += start.elapsed().as_secs_f64();
    }
    eprintln!(
        "observe: {n_points} points, {:.2} ms a step on average over {n_steps} steps, {} solidified",
        1.0e3 * observe_s / n_steps as f64,
        recorder.n_solidified()
    );
    assert_eq!(recorder.n_solidified(), n_points);
    let positions: Vec<[f64; 3]> = (0..n_points)
        .map(|i| [1.0e-6 * i as f64, 2.0e-5, -1.0e-5])
        .collect();
    let start = std::time::Instant::now();
    let velocities = vec![Some(0.1); n_points];
    let table =
        hotm::output::csv::solidification_csv(&dvec3s(&positions), &recorder, &velocities).unwrap();
    let table_s = start.elapsed().as_secs_f64();
    let start = std::time::Instant::now();
    let exaca = hotm::output::csv::exaca_csv(&dvec3s(&positions), &recorder).unwrap();
    let exaca_s = start.elapsed().as_secs_f64();
    let start = std::time::Instant::now();
    let catemp = hotm::output::csv::exaca_catemp(&dvec3s(&positions), &recorder).unwrap();
    let catemp_s = start.elapsed().as_secs_f64();
    eprintln!(
        "solidification csv {:.0} MB in {table_s:.2} s, ExaCA csv {:.0} MB in {exaca_s:.2} s, .catemp {:.0} MB in {catemp_s:.3} s",
        table.len() as f64 / 1e6,
        exaca.len() as f64 / 1e6,
        catemp.len() as f64 / 1e6
    );
    assert_eq!(table.lines().count(), n_points + 1);
}

/// Rosenthal's moving point source on a half-space (Rosenthal 1946; e.g. Kou, *Welding
/// Metallurgy*, eq. 2.1): `T = T0 + q / (2 pi k R) exp(-v (xi + R) / (2 alpha))`, `xi = x - v t`.
/// The field is steady in the source frame, so at a fixed point `dT/dt = -v dT/dxi` and the
/// solidification velocity is `V = v |dT/dxi| / |grad T|`, exactly, at the crossing.
struct Rosenthal {
    ambient_k: f64,
    absorbed_power_w: f64,
    conductivity_w_per_m_k: f64,
    diffusivity_m2_per_s: f64,
    speed_m_per_s: f64,
    start_x_m: f64,
}

impl Rosenthal {
    fn relative(&self, point: [f64; 3], t: f64) -> [f64; 3] {
        [
            point[0] - (self.start_x_m + self.speed_m_per_s * t),
            point[1],
            point[2],
        ]
    }
    fn temperature_k(&self, point: [f64; 3], t: f64) -> f64 {
        let [xi, y, z] = self.relative(point, t);
        let r = (xi * xi + y * y + z * z).sqrt();
        let a = self.absorbed_power_w / (2.0 * std::f64::consts::PI * self.conductivity_w_per_m_k);
        self.ambient_k
            + a / r * (-self.speed_m_per_s * (xi + r) / (2.0 * self.diffusivity_m2_per_s)).exp()
    }
    fn gradient_k_per_m(&self, point: [f64; 3], t: f64) -> [f64; 3] {
        let [xi, y, z] = self.relative(point, t);
        let r = (xi * xi + y * y + z * z).sqrt();
        let rise = self.temperature_k(point, t) - self.ambient_k;
        let k = self.speed_m_per_s / (2.0 * self.diffusivity_m2_per_s);
        [
            rise * (-xi / (r * r) - k * (1.0 + xi / r)),
            rise * (-y / (r * r) - k * y / r),
            rise * (-z / (r * r) - k * z / r),
        ]
    }
    /// Time the point cools through `level_k` behind the source (bisection on the tail).
    fn cooling_crossing_time(&self, point: [f64; 3], level_k: f64) -> f64 {
        // Peak near xi = 0; search between the peak and far behind the source.
        let t_at_xi = |xi: f64| (point[0] - xi - self.start_x_m) / self.speed_m_per_s;
        let (mut hot, mut cold) = (t_at_xi(0.0), t_at_xi(-5.0e-3));
        assert!(
            self.temperature_k(point, hot) > level_k && self.temperature_k(point, cold) < level_k
        );
        for _ in 0..200 {
            let mid = 0.5 * (hot + cold);
            if self.temperature_k(point, mid) > level_k {
                hot = mid;
            } else {
                cold = mid;
            }
        }
        0.5 * (hot + cold)
    }
}

/// Observed (worst over 12 points; solidus time error in s, the others relative):
///
/// | dt     | time     | cooling rate | G       | V       |
/// |--------|----------|--------------|---------|---------|
/// | 4 us   | 3.38e-9  | 1.35e-5      | 3.21e-6 | 1.57e-5 |
/// | 2 us   | 8.48e-10 | 4.82e-6      | 8.14e-7 | 5.07e-6 |
/// | 1 us   | 2.09e-10 | 9.63e-7      | 2.09e-7 | 1.08e-6 |
/// | order  | 2.01     | 1.91         | 1.97    | 1.93    |
///
/// With the secant alone the cooling-rate order drops to 0.85, which is why the recorder uses
/// the three-step quadratic.
#[test]
fn rosenthal_moving_source_converges_at_second_order_in_the_time_step() {
    // 316L-like: absorbed 100 W, k = 20 W/(m K), alpha = 5e-6 m^2/s, 0.5 m/s.
    let source = Rosenthal {
        ambient_k: 300.0,
        absorbed_power_w: 100.0,
        conductivity_w_per_m_k: 20.0,
        diffusivity_m2_per_s: 5.0e-6,
        speed_m_per_s: 0.5,
        start_x_m: -2.0e-4,
    };
    let mut points = Vec::new();
    for y_um in [0.0, 10.0, 20.0, 30.0] {
        for z_um in [-10.0, -20.0, -30.0] {
            points.push([0.0, 1.0e-6 * y_um, 1.0e-6 * z_um]);
        }
    }
    let end_s: f64 = 3.0e-3;
    let mut worst_by_step = Vec::new();
    for dt_s in [4.0e-6f64, 2.0e-6, 1.0e-6] {
        let times: Vec<f64> = (0..=(end_s / dt_s).round() as usize)
            .map(|k| dt_s * k as f64)
            .collect();
        let recorder = run(
            points.len(),
            &times,
            THRESHOLDS,
            |p, t| source.temperature_k(points[p], t),
            |p, t| source.gradient_k_per_m(points[p], t),
        );
        assert_eq!(recorder.n_solidified(), points.len());
        let mut worst = [0.0f64; 4];
        for (point_idx, point) in points.iter().enumerate() {
            let event = recorder.last_event(point_idx).unwrap();
            let exact_time = source.cooling_crossing_time(*point, THRESHOLDS.solidus_k);
            let g = source.gradient_k_per_m(*point, exact_time);
            let g_magnitude = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
            let exact_rate = source.speed_m_per_s * g[0]; // -dT/dt = v dT/dxi
            let exact_velocity = exact_rate.abs() / g_magnitude;
            let errors = [
                (event.solidification_time_s - exact_time).abs(),
                relative_error(event.cooling_rate_k_per_s, exact_rate),
                relative_error(event.gradient_k_per_m, g_magnitude),
                relative_error(event.velocity_m_per_s().unwrap(), exact_velocity),
            ];
            for (w, e) in worst.iter_mut().zip(errors) {
                *w = w.max(e);
            }
            // On the centre line the front moves with the source, tilted by the depth only.
            assert!(exact_velocity <= source.speed_m_per_s * (1.0 + 1e-12));
        }
        eprintln!(
            "dt {dt_s:.0e} s: worst [time error s, cooling rate, G, V relative errors] {:?}",
            worst.map(|e| format!("{e:.2e}"))
        );
        worst_by_step.push(worst);
    }
    // Second order: over dt -> dt / 4 the worst errors fall by 4^p with p >= 1.8 (observed
    // about 2; the worst over points is noisy step to step, so the order is taken over the range).
    let quantities = ["solidus time", "cooling rate", "G", "V"];
    for (quantity_idx, quantity) in quantities.iter().enumerate() {
        let order =
            (worst_by_step[0][quantity_idx] / worst_by_step[2][quantity_idx]).ln() / 4.0f64.ln();
        eprintln!("{quantity}: observed order {order:.2}");
        assert!(order > 1.8, "{quantity}: observed order {order:.2}");
    }
    let finest = worst_by_step.last().unwrap();
    assert!(
        finest[1] < 1.0e-4 && finest[2] < 1.0e-4 && finest[3] < 1.0e-4,
        "{finest:?}"
    );
}

/// Points on a lattice, `n` per axis, `spacing_m` apart, starting at `origin_m`.
fn lattice(origin_m: [f64; 3], spacing_m: f64, n: [usize; 3]) -> Vec<[f64; 3]> {
    let mut points = Vec::new();
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                points.push([
                    origin_m[0] + spacing_m * i as f64,
                    origin_m[1] + spacing_m * j as f64,
                    origin_m[2] + spacing_m * k as f64,
                ]);
            }
        }
    }
    points
}

#[test]
fn isotherm_velocity_of_a_planar_front_on_a_lattice_is_exact_to_round_off() {
    // T = T0 + G (n . x - V t) over a 3D lattice: the crossing times are linear in position, so
    // the least-squares gradient of t_s is exact and V = 1 / |grad t_s| to round-off.
    let gradient_k_per_m = 2.0e6;
    let velocity_m_per_s = 0.35;
    let normal = [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0];
    let start_k = THRESHOLDS.liquidus_k + 150.0;
    let positions = lattice([0.0, -2.0e-5, -3.0e-5], 5.0e-6, [8, 8, 8]);
    let along = |p: [f64; 3]| normal[0] * p[0] + normal[1] * p[1] + normal[2] * p[2];
    let far = positions.iter().map(|p| along(*p)).fold(0.0, f64::max);
    let end_s = (start_k + gradient_k_per_m * far - THRESHOLDS.solidus_k + 50.0)
        / (gradient_k_per_m * velocity_m_per_s);
    let recorder = run(
        positions.len(),
        &uneven_times(2.0e-6, end_s),
        THRESHOLDS,
        |p, t| start_k + gradient_k_per_m * (along(positions[p]) - velocity_m_per_s * t),
        |_, _| normal.map(|c| gradient_k_per_m * c),
    );
    assert_eq!(recorder.n_solidified(), positions.len());
    let velocities = isotherm_velocities(&dvec3s(&positions), &recorder, 7.5e-6, false);
    for (point_idx, v) in velocities.iter().enumerate() {
        let v = v.unwrap_or_else(|| panic!("point {point_idx}: no velocity"));
        assert!(
            relative_error(v, velocity_m_per_s) < 1.0e-9,
            "point {point_idx}: {v}"
        );
    }
}

#[test]
fn isotherm_velocity_keeps_two_passes_of_the_pool_apart() {
    // Points with x < 0 are melted and solidified by a front moving along +y at 0.2 m/s; then,
    // much later, the points with x >= 0 by one moving along -y at 0.5 m/s. Neighbours across
    // x = 0 were molten at disjoint times, so no fit mixes the passes: each half gets its
    // front's speed exactly (a fit across the 1 ms jump in t_s would give a far smaller V).
    let gradient_k_per_m = 1.0e6;
    let positions = lattice([-2.0e-5, 0.0, -2.0e-5], 5.0e-6, [8, 8, 5]);
    let first = |p: [f64; 3], t: f64| 1750.0 + gradient_k_per_m * (p[1] - 0.2 * t);
    let second = |p: [f64; 3], t: f64| {
        let t = t - 1.0e-3;
        if t < 0.0 {
            300.0
        } else {
            1900.0 + gradient_k_per_m * (-p[1] + 4.0e-5 - 0.5 * t)
        }
    };
    let temperature = |point_idx: usize, t: f64| {
        let p = positions[point_idx];
        if p[0] < 0.0 {
            first(p, t).max(300.0)
        } else if t < 1.0e-3 {
            300.0
        } else {
            second(p, t).max(300.0)
        }
    };
    let gradient = |point_idx: usize, _: f64| {
        let sign = if positions[point_idx][0] < 0.0 {
            1.0
        } else {
            -1.0
        };
        [0.0, sign * gradient_k_per_m, 0.0]
    };
    // The first half starts molten (1750 K and up) and is solid by 0.64 ms; steps of 1 us.
    let times: Vec<f64> = (0..=2500).map(|k| 1.0e-6 * k as f64).collect();
    let recorder = run(positions.len(), &times, THRESHOLDS, temperature, gradient);
    assert_eq!(recorder.n_solidified(), positions.len());
    let velocities = isotherm_velocities(&dvec3s(&positions), &recorder, 7.5e-6, false);
    for (point_idx, v) in velocities.iter().enumerate() {
        let expected = if positions[point_idx][0] < 0.0 {
            0.2
        } else {
            0.5
        };
        let v = v.unwrap_or_else(|| panic!("point {point_idx}: no velocity"));
        assert!(
            relative_error(v, expected) < 1.0e-6,
            "point {point_idx} at {:?}: {v} against {expected}",
            positions[point_idx]
        );
    }
}

#[test]
fn isotherm_velocity_behind_rosenthal_source_stays_below_the_scan_speed() {
    // Rosenthal's source at 0.5 m/s over a half-lattice y >= 0 (mirrored, as for a symmetric
    // plan) sampled with steps of 20 us (10 um of travel, about two point spacings): the
    // point-wise |dT/dt| / G and the arrival-time fit both approximate V = v |dT/dxi| / |grad T|.
    // The fit never exceeds the scan speed by more than 2 % (observed: max 1.000 v) and its
    // median error is below 1 % of v (observed 0.11 %, worst 6 % at the pool's edge).
    let source = Rosenthal {
        ambient_k: 300.0,
        absorbed_power_w: 100.0,
        conductivity_w_per_m_k: 20.0,
        diffusivity_m2_per_s: 5.0e-6,
        speed_m_per_s: 0.5,
        start_x_m: -2.0e-4,
    };
    let positions = lattice([-5.0e-5, 2.5e-6, -4.75e-5], 5.0e-6, [20, 16, 10]);
    let dt_s = 2.0e-5;
    let times: Vec<f64> = (0..=(3.0e-3 / dt_s) as usize)
        .map(|k| dt_s * k as f64)
        .collect();
    let recorder = run(
        positions.len(),
        &times,
        THRESHOLDS,
        |p, t| source.temperature_k(positions[p], t),
        |p, t| source.gradient_k_per_m(positions[p], t),
    );
    assert!(recorder.n_solidified() > 300, "{}", recorder.n_solidified());
    let velocities = isotherm_velocities(&dvec3s(&positions), &recorder, 7.5e-6, true);
    let mut errors = Vec::new();
    let mut fastest: f64 = 0.0;
    for (point_idx, event) in recorder.solidified() {
        let v = velocities[point_idx].unwrap();
        fastest = fastest.max(v);
        let point = positions[point_idx];
        // The exact crossing by bisection within two steps of the recorded one.
        let level = THRESHOLDS.solidus_k;
        let (mut hot, mut cold) = (
            event.solidification_time_s - 2.0 * dt_s,
            event.solidification_time_s + 2.0 * dt_s,
        );
        assert!(source.temperature_k(point, hot) > level);
        assert!(source.temperature_k(point, cold) < level);
        for _ in 0..100 {
            let mid = 0.5 * (hot + cold);
            if source.temperature_k(point, mid) > level {
                hot = mid;
            } else {
                cold = mid;
            }
        }
        let exact_time = 0.5 * (hot + cold);
        let g = source.gradient_k_per_m(point, exact_time);
        let exact =
            source.speed_m_per_s * g[0].abs() / (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        errors.push((v - exact).abs() / source.speed_m_per_s);
        assert!(event.solidification_time_s > 0.0);
    }
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    eprintln!(
        "Rosenthal arrival-time fit: {} points, fastest {:.3} v, median error {:.4} v, worst {:.3} v",
        errors.len(),
        fastest / source.speed_m_per_s,
        median,
        errors.last().unwrap()
    );
    assert!(fastest <= 1.02 * source.speed_m_per_s, "fastest {fastest}");
    assert!(median < 0.01, "median error {median} v");
}

#[test]
fn isotherm_velocity_is_left_out_next_to_points_still_molten_at_the_end() {
    // The planar front of the lattice test, stopped while it is half way through: points
    // within the fit radius of a still-molten point get no V (their fit would be one-sided in
    // time); the others keep the exact V.
    let gradient_k_per_m = 2.0e6;
    let velocity_m_per_s = 0.35;
    let start_k = THRESHOLDS.liquidus_k + 150.0;
    let positions = lattice([0.0, 0.0, 0.0], 5.0e-6, [12, 4, 4]);
    // Front along +x: x = 30 um solidifies at this time.
    let end_s = (start_k + gradient_k_per_m * 30.0e-6 - THRESHOLDS.solidus_k)
        / (gradient_k_per_m * velocity_m_per_s);
    let recorder = run(
        positions.len(),
        &uneven_times(1.0e-6, end_s),
        THRESHOLDS,
        |p, t| start_k + gradient_k_per_m * (positions[p][0] - velocity_m_per_s * t),
        |_, _| [gradient_k_per_m, 0.0, 0.0],
    );
    assert!(recorder.n_still_molten() > 0 && recorder.n_solidified() > 0);
    let radius_m = 7.5e-6;
    let velocities = isotherm_velocities(&dvec3s(&positions), &recorder, radius_m, false);
    let first_molten_x = positions
        .iter()
        .enumerate()
        .filter(|(k, _)| recorder.is_still_molten(*k))
        .map(|(_, p)| p[0])
        .fold(f64::INFINITY, f64::min);
    let (mut kept, mut left_out) = (0, 0);
    for (point_idx, p) in positions.iter().enumerate() {
        if recorder.last_event(point_idx).is_none() {
            assert_eq!(velocities[point_idx], None);
            continue;
        }
        if first_molten_x - p[0] <= radius_m {
            assert_eq!(velocities[point_idx], None, "point at {p:?}");
            left_out += 1;
        } else {
            let v = velocities[point_idx].unwrap();
            assert!(relative_error(v, velocity_m_per_s) < 1.0e-9, "{p:?}: {v}");
            kept += 1;
        }
    }
    assert!(kept > 0 && left_out > 0, "kept {kept}, left out {left_out}");
}

/// Positions as the output API takes them.
fn dvec3s(points: &[[f64; 3]]) -> Vec<DVec3> {
    points.iter().map(|&p| DVec3::from(p)).collect()
}
