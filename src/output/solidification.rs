//! Solidification record per material point: melt time, solidus crossing time, cooling rate,
//! thermal gradient G and solidification velocity V, from the temperature history the kernel
//! feeds step by step; the data microstructure codes (ExaCA and the like) read.
//!
//! # What is detected
//!
//! With solidus `T_s` and liquidus `T_l` (K, `T_s <= T_l`; equal for a pure metal):
//! - **melting**: the temperature rises to or above `T_l` (a point that only enters the mushy
//!   zone is not counted as melted). The melt time is the crossing time.
//! - **liquidus crossing on cooling** (the ExaCA event `tm, tl, cr`, with G there too): the
//!   first drop below `T_l` after melting. One [`LiquidusEvent`] is logged for every such
//!   melt/cool pair, so a point that remelts appears once per remelt, as ExaCA expects (LLNL/ExaCA
//!   `examples/README.md`; the sparse format of Rolchigo et al., MSMSE 28 (2020) 065003).
//! - **solidification**: the drop below `T_s` after melting. The last one per point is kept as
//!   its [`SolidificationEvent`]; reheating above `T_l` from the mushy zone counts as a remelt.
//!
//! # How the values at a crossing are computed
//!
//! Between two observed steps `(t0, T0, g0)` and `(t1, T1, g1)` the crossing of a threshold
//! `T_c` is at `t_c = t0 + s (t1 - t0)` with `s = (T0 - T_c) / (T0 - T1)` (linear in time).
//! - Cooling rate `dT/dt` at `t_c`: the derivative of the quadratic through the last three
//!   observed steps, which is exact for histories quadratic in time (error O(dt^2) for smooth
//!   ones); if that derivative does not have the sign of the step's secant `(T1 - T0)/(t1 - t0)`
//!   (a kink such as the laser passing), or only two steps exist, the secant is used. The
//!   recorded `cooling_rate_k_per_s` is `-dT/dt`, positive when cooling.
//! - Gradient `g = g0 + s (g1 - g0)` (K/m), linear in time; `G = |g|`.
//! - Solidification velocity `V = R = |dT/dt| / |grad T|` (m/s): the speed of the solidus
//!   isotherm along its normal, exact for an isotherm moving as a front
//!   `T(x, t) = T_0 + G (n . x - V t)`. Undefined (`None`) where `G = 0`. This is the usual
//!   `R = (dT/dt) / G` of solidification maps (Kurz and Fisher, *Fundamentals of
//!   Solidification*), valid where the isotherm moves as a front; it is not the growth speed of
//!   a dendrite inclined to the isotherm normal. It needs `dT/dt` from the point's own
//!   history, poorly sampled when a point is molten for only a few steps, so
//!   `solidification.csv` takes V from the motion of the isotherm instead
//!   ([`super::isotherm_velocity`]: `1 / |grad t_s|` fitted over neighbouring points); this
//!   per-event value stays for the ExaCA-style liquidus events.
//!
//! Tested in `tests/heat/solidification.rs`: the moving front to round-off, and Rosenthal's moving
//! point source, where `V = v |dT/dxi| / |grad T|` exactly, at second order in the time step.
//!
//! # Cost
//!
//! [`SolidificationRecorder::observe`] is O(points) per step, serial, and allocates nothing
//! except an amortised push onto the liquidus event log when a point crosses the liquidus.
//! A point already at or above `T_l` at the first observation is taken as molten since then.

use glam::DVec3;
use std::fmt;

/// Solidus and liquidus temperatures, K.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidificationThresholds {
    /// Solidus temperature, K.
    pub solidus_k: f64,
    /// Liquidus temperature, K (equal to the solidus for a pure metal).
    pub liquidus_k: f64,
}

/// One observed step, as fed by the kernel: per-point temperature and its gradient.
#[derive(Clone, Copy, Debug)]
pub struct ObservedStep<'a> {
    /// Simulation time of the step, s; strictly increasing from step to step.
    pub time_s: f64,
    /// Temperature per point, K.
    pub temperature_k: &'a [f64],
    /// Temperature gradient per point, K/m.
    pub temperature_gradient_k_per_m: &'a [DVec3],
}

/// The last completed melt-and-solidify cycle of one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidificationEvent {
    /// Time the point rose to the liquidus, s.
    pub melt_time_s: f64,
    /// Time it fell below the liquidus, s.
    pub liquidus_time_s: f64,
    /// Time it fell below the solidus, s.
    pub solidification_time_s: f64,
    /// Cooling rate `-dT/dt` at the solidus crossing, K/s (positive when cooling).
    pub cooling_rate_k_per_s: f64,
    /// Thermal gradient magnitude `|grad T|` at the solidus crossing, K/m.
    pub gradient_k_per_m: f64,
}

impl SolidificationEvent {
    /// Solidification velocity `V = |dT/dt| / |grad T|`, m/s; `None` where the gradient is zero.
    pub fn velocity_m_per_s(&self) -> Option<f64> {
        if self.gradient_k_per_m > 0.0 {
            Some(self.cooling_rate_k_per_s.abs() / self.gradient_k_per_m)
        } else {
            None
        }
    }
}

/// One ExaCA-style melt event: the point went above the liquidus at `melt_time_s` and back
/// below it at `liquidus_time_s`, cooling at `cooling_rate_k_per_s` there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiquidusEvent {
    /// Index of the point in the observed arrays.
    pub point_idx: usize,
    /// ExaCA `tm`: time the point rose to the liquidus, s.
    pub melt_time_s: f64,
    /// ExaCA `tl` (or `ts`): time it fell below the liquidus, s.
    pub liquidus_time_s: f64,
    /// ExaCA `cr`: cooling rate `-dT/dt` at the liquidus crossing, K/s.
    pub cooling_rate_k_per_s: f64,
    /// Thermal gradient magnitude at the liquidus crossing, K/m (for G-V maps at the
    /// dendrite tips; not part of the ExaCA file).
    pub gradient_k_per_m: f64,
}

impl LiquidusEvent {
    /// Liquidus isotherm velocity `|dT/dt| / |grad T|`, m/s; `None` where the gradient is zero.
    pub fn velocity_m_per_s(&self) -> Option<f64> {
        if self.gradient_k_per_m > 0.0 {
            Some(self.cooling_rate_k_per_s.abs() / self.gradient_k_per_m)
        } else {
            None
        }
    }
}

/// Why the recorder cannot be built or fed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolidificationError {
    #[error(
        "solidus {solidus_k} K and liquidus {liquidus_k} K must be finite with solidus <= liquidus"
    )]
    BadThresholds { solidus_k: f64, liquidus_k: f64 },
    #[error("step has {found} {what} but the recorder follows {expected} points")]
    LengthMismatch {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    #[error("step time {time_s} s is not finite or not after the previous step at {previous_s} s")]
    BadTime { time_s: f64, previous_s: f64 },
}

/// Where a point is in its melt cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PointState {
    /// Below the solidus since its last solidification, or never melted.
    Solid,
    /// Melted and not yet back below the liquidus.
    Liquid,
    /// Melted, below the liquidus, not yet below the solidus.
    Mushy,
}

/// Follows every point's temperature history and keeps its solidification record.
pub struct SolidificationRecorder {
    thresholds: SolidificationThresholds,
    n_observed_steps: usize,
    /// Times of the last two observed steps, s: `[t_{k-2}, t_{k-1}]`.
    previous_times_s: [f64; 2],
    previous_temperature_k: Vec<f64>,
    second_previous_temperature_k: Vec<f64>,
    previous_gradient_k_per_m: Vec<DVec3>,
    state: Vec<PointState>,
    current_melt_time_s: Vec<f64>,
    current_liquidus_time_s: Vec<f64>,
    last_event: Vec<Option<SolidificationEvent>>,
    liquidus_events: Vec<LiquidusEvent>,
}

impl fmt::Debug for SolidificationRecorder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SolidificationRecorder")
            .field("thresholds", &self.thresholds)
            .field("n_points", &self.n_points())
            .field("n_observed_steps", &self.n_observed_steps)
            .field("n_liquidus_events", &self.liquidus_events.len())
            .finish()
    }
}

impl SolidificationRecorder {
    /// A recorder for `n_points` points; all storage is allocated here.
    pub fn new(
        n_points: usize,
        thresholds: SolidificationThresholds,
    ) -> Result<Self, SolidificationError> {
        let SolidificationThresholds {
            solidus_k,
            liquidus_k,
        } = thresholds;
        if !(solidus_k.is_finite() && liquidus_k.is_finite() && solidus_k <= liquidus_k) {
            return Err(SolidificationError::BadThresholds {
                solidus_k,
                liquidus_k,
            });
        }
        Ok(SolidificationRecorder {
            thresholds,
            n_observed_steps: 0,
            previous_times_s: [f64::NAN; 2],
            previous_temperature_k: vec![0.0; n_points],
            second_previous_temperature_k: vec![0.0; n_points],
            previous_gradient_k_per_m: vec![DVec3::ZERO; n_points],
            state: vec![PointState::Solid; n_points],
            current_melt_time_s: vec![f64::NAN; n_points],
            current_liquidus_time_s: vec![f64::NAN; n_points],
            last_event: vec![None; n_points],
            liquidus_events: Vec::new(),
        })
    }

    /// Number of points followed.
    pub fn n_points(&self) -> usize {
        self.state.len()
    }

    /// The thresholds in use.
    pub fn thresholds(&self) -> SolidificationThresholds {
        self.thresholds
    }

    /// Feed one step. O(points); see the module docs for the detection rules.
    pub fn observe(&mut self, step: &ObservedStep) -> Result<(), SolidificationError> {
        let n_points = self.n_points();
        if step.temperature_k.len() != n_points {
            return Err(SolidificationError::LengthMismatch {
                what: "temperatures",
                expected: n_points,
                found: step.temperature_k.len(),
            });
        }
        if step.temperature_gradient_k_per_m.len() != n_points {
            return Err(SolidificationError::LengthMismatch {
                what: "temperature gradients",
                expected: n_points,
                found: step.temperature_gradient_k_per_m.len(),
            });
        }
        let time_s = step.time_s;
        let previous_s = self.previous_times_s[1];
        let time_ok = time_s.is_finite() && (self.n_observed_steps == 0 || time_s > previous_s);
        if !time_ok {
            return Err(SolidificationError::BadTime { time_s, previous_s });
        }

        if self.n_observed_steps == 0 {
            let liquidus_k = self.thresholds.liquidus_k;
            for point_idx in 0..n_points {
                if step.temperature_k[point_idx] >= liquidus_k {
                    self.state[point_idx] = PointState::Liquid;
                    self.current_melt_time_s[point_idx] = time_s;
                }
            }
        } else {
            let history = StepHistory {
                second_previous_time_s: self.previous_times_s[0],
                previous_time_s: previous_s,
                time_s,
                has_three_steps: self.n_observed_steps >= 2,
            };
            for point_idx in 0..n_points {
                self.observe_point(point_idx, &history, step);
            }
        }

        // Shift the history by one step (copies, no allocation).
        std::mem::swap(
            &mut self.second_previous_temperature_k,
            &mut self.previous_temperature_k,
        );
        self.previous_temperature_k
            .copy_from_slice(step.temperature_k);
        self.previous_gradient_k_per_m
            .copy_from_slice(step.temperature_gradient_k_per_m);
        self.previous_times_s = [previous_s, time_s];
        self.n_observed_steps += 1;
        Ok(())
    }

    fn observe_point(&mut self, point_idx: usize, history: &StepHistory, step: &ObservedStep) {
        let SolidificationThresholds {
            solidus_k,
            liquidus_k,
        } = self.thresholds;
        let temperatures = PointTemperatures {
            second_previous_k: self.second_previous_temperature_k[point_idx],
            previous_k: self.previous_temperature_k[point_idx],
            now_k: step.temperature_k[point_idx],
        };
        let (previous_k, now_k) = (temperatures.previous_k, temperatures.now_k);
        let mut state = self.state[point_idx];

        // Rules applied in order so one long step can melt, cool through the liquidus and
        // solidify; a point reheated from the mushy zone above the liquidus is remelted.
        if state != PointState::Liquid && previous_k < liquidus_k && now_k >= liquidus_k {
            let fraction = (liquidus_k - previous_k) / (now_k - previous_k);
            self.current_melt_time_s[point_idx] = history.time_at(fraction);
            state = PointState::Liquid;
        }
        if state == PointState::Liquid && previous_k >= liquidus_k && now_k < liquidus_k {
            let fraction = (previous_k - liquidus_k) / (previous_k - now_k);
            let liquidus_time_s = history.time_at(fraction);
            let rate_k_per_s = history.rate_at(&temperatures, liquidus_time_s);
            self.current_liquidus_time_s[point_idx] = liquidus_time_s;
            self.liquidus_events.push(LiquidusEvent {
                point_idx,
                melt_time_s: self.current_melt_time_s[point_idx],
                liquidus_time_s,
                cooling_rate_k_per_s: -rate_k_per_s,
                gradient_k_per_m: self.gradient_magnitude_at(point_idx, fraction, step),
            });
            state = PointState::Mushy;
        }
        if state == PointState::Mushy && previous_k >= solidus_k && now_k < solidus_k {
            let fraction = (previous_k - solidus_k) / (previous_k - now_k);
            let solidification_time_s = history.time_at(fraction);
            let rate_k_per_s = history.rate_at(&temperatures, solidification_time_s);
            let gradient_k_per_m = self.gradient_magnitude_at(point_idx, fraction, step);
            self.last_event[point_idx] = Some(SolidificationEvent {
                melt_time_s: self.current_melt_time_s[point_idx],
                liquidus_time_s: self.current_liquidus_time_s[point_idx],
                solidification_time_s,
                cooling_rate_k_per_s: -rate_k_per_s,
                gradient_k_per_m,
            });
            state = PointState::Solid;
        }
        self.state[point_idx] = state;
    }

    /// `|g0 + fraction (g1 - g0)|`, K/m: the gradient interpolated linearly in time.
    fn gradient_magnitude_at(&self, point_idx: usize, fraction: f64, step: &ObservedStep) -> f64 {
        let g0 = self.previous_gradient_k_per_m[point_idx];
        let g1 = step.temperature_gradient_k_per_m[point_idx];
        (g0 + fraction * (g1 - g0)).length()
    }

    /// Last solidification event of every point that melted and solidified, by point index.
    pub fn solidified(&self) -> impl Iterator<Item = (usize, &SolidificationEvent)> + '_ {
        self.last_event
            .iter()
            .enumerate()
            .filter_map(|(point_idx, event)| event.as_ref().map(|e| (point_idx, e)))
    }

    /// Last solidification event of one point, if it has melted and solidified.
    pub fn last_event(&self, point_idx: usize) -> Option<&SolidificationEvent> {
        self.last_event.get(point_idx).and_then(|e| e.as_ref())
    }

    /// Every liquidus melt/cool pair so far, in the order they happened (ExaCA rows).
    pub fn liquidus_events(&self) -> &[LiquidusEvent] {
        &self.liquidus_events
    }

    /// Number of points that have melted and solidified at least once.
    pub fn n_solidified(&self) -> usize {
        self.last_event.iter().filter(|e| e.is_some()).count()
    }

    /// Whether the point is melted now and not yet below the solidus (false out of range).
    pub fn is_still_molten(&self, point_idx: usize) -> bool {
        self.state
            .get(point_idx)
            .is_some_and(|s| *s != PointState::Solid)
    }

    /// Number of points melted now and not yet below the solidus.
    pub fn n_still_molten(&self) -> usize {
        self.state
            .iter()
            .filter(|s| **s != PointState::Solid)
            .count()
    }
}

/// Times of the steps bracketing a crossing.
struct StepHistory {
    second_previous_time_s: f64,
    previous_time_s: f64,
    time_s: f64,
    has_three_steps: bool,
}

/// One point's temperatures at the last three steps, K.
struct PointTemperatures {
    second_previous_k: f64,
    previous_k: f64,
    now_k: f64,
}

impl StepHistory {
    /// Time at `fraction` of the way from the previous step to this one, s.
    fn time_at(&self, fraction: f64) -> f64 {
        self.previous_time_s + fraction * (self.time_s - self.previous_time_s)
    }

    /// dT/dt at `time_s` (K/s): quadratic through three steps when its sign agrees with the
    /// secant of the last step, else the secant (see the module docs).
    fn rate_at(&self, temperatures: &PointTemperatures, time_s: f64) -> f64 {
        let (ta, tb, tc) = (
            self.second_previous_time_s,
            self.previous_time_s,
            self.time_s,
        );
        let (ya, yb, yc) = (
            temperatures.second_previous_k,
            temperatures.previous_k,
            temperatures.now_k,
        );
        let secant = (yc - yb) / (tc - tb);
        if !self.has_three_steps {
            return secant;
        }
        // Derivative of the Lagrange quadratic through (ta, ya), (tb, yb), (tc, yc).
        let quadratic = ya * ((time_s - tb) + (time_s - tc)) / ((ta - tb) * (ta - tc))
            + yb * ((time_s - ta) + (time_s - tc)) / ((tb - ta) * (tb - tc))
            + yc * ((time_s - ta) + (time_s - tb)) / ((tc - ta) * (tc - tb));
        if quadratic.is_finite() && quadratic * secant > 0.0 {
            quadratic
        } else {
            secant
        }
    }
}
