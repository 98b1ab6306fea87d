//! Time control of the thermal loop: step sizes from the beam travel
//! (`plan.time.max_travel_per_step_radii * radius / speed`), from the largest nodal
//! temperature change (`plan.time.max_temperature_change_k`, steps above it are rejected and
//! retried shorter) and from Newton's behaviour (failures are cut in half and retried, slow
//! convergence shrinks the next step, easy convergence lets it grow at most 2x, and not at all
//! right after a rejection; the temperature rule aims at 90 % of the bound with the largest
//! recent rate of change for 8 steps after a temperature rejection, see `accepted`); steps land
//! exactly on segment boundaries and on `plan.time.end_s`. A forced step
//! (`plan.time.fixed_step_s`) replaces the travel rule (as `docs/language.md` says of `dt`),
//! not the safeguards: a forced step that Newton cannot solve, that takes a node below 0 K or
//! that changes a node by more than `max_temperature_change_k` is cut (and counted as
//! rejected) rather than accepted wrong; after a cut the steps grow back to the forced one by
//! the usual rules.
//! With evaporation, a step is also bounded by the change of the evaporation flux at the top
//! face where it boils: `theta_v |T^(n+1) - T^n| / T^2 <= MAX_EVAPORATION_LOG_CHANGE` (the flux
//! changes by at most that many e-folds; docs/method.md section 13), rejected and retried
//! shorter above it, and the next step aimed at 90 % of it.
//! Step growth: docs/decisions/0014-step-growth-and-rate-memory.md; forced steps:
//! docs/decisions/0015-forced-step-keeps-safeguards.md.

use crate::kernel::flux::gaussian_laser::beam_at;
use crate::plan::Plan;

/// Accepted steps after a temperature-change rejection during which the next step is aimed
/// with the largest recent rate of change.
/// Chosen by measurement: docs/decisions/0014-step-growth-and-rate-memory.md.
const RATE_MEMORY_STEPS: usize = 8;

/// An earlier rate more than this factor above the current one is taken as a falling trend and
/// not remembered (docs/decisions/0014-step-growth-and-rate-memory.md).
const FALLING_RATE_RATIO: f64 = 1.3;

/// Largest change of the logarithm of the evaporation flux over one step at a top-face point
/// at or above boiling: the flux may change by at most `e` per step there (docs/method.md
/// section 13).
pub const MAX_EVAPORATION_LOG_CHANGE: f64 = 1.0;

/// The step-size controller.
#[derive(Clone, Debug)]
pub struct StepController {
    /// Segment boundaries and the end time, sorted, s.
    events_s: Vec<f64>,
    pub end_s: f64,
    fixed_s: Option<f64>,
    max_step_s: Option<f64>,
    pub min_step_s: f64,
    max_change_k: f64,
    travel_m: f64,
    /// Factor on the next step from the last accepted one (temperature and Newton rules).
    growth: f64,
    last_dt_s: Option<f64>,
    /// A step was rejected since the last acceptance: the next one may not grow.
    rejected_since_accept: bool,
    /// Largest nodal rate of temperature change of the last accepted step, K/s.
    last_rate_k_per_s: Option<f64>,
    /// Largest rate among the attempts rejected since the last acceptance, K/s.
    rejected_rate_k_per_s: Option<f64>,
    /// Accepted steps since the last temperature-change rejection.
    accepted_since_overshoot: usize,
    /// The evaporation flux's log change of the step being accepted (0 without evaporation).
    evaporation_log_change: f64,
}

/// Why a proposed step was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rejection {
    NewtonFailed,
    /// A node went below 0 K (an oscillating Crank-Nicolson step or a failed solve).
    NegativeTemperature,
    TemperatureChange {
        change_k: f64,
    },
    /// The evaporation flux changed by more than `MAX_EVAPORATION_LOG_CHANGE` e-folds.
    EvaporationChange {
        log_change: f64,
    },
}

impl StepController {
    pub fn new(plan: &Plan) -> Self {
        let mut events: Vec<f64> = plan
            .scan
            .segments
            .iter()
            .flat_map(|s| [s.start_s, s.end_s])
            .collect();
        events.push(plan.time.end_s);
        events.retain(|t| t.is_finite() && *t > 0.0 && *t <= plan.time.end_s);
        events.sort_by(f64::total_cmp);
        events.dedup();
        StepController {
            events_s: events,
            end_s: plan.time.end_s,
            fixed_s: plan.time.fixed_step_s,
            max_step_s: plan.time.max_step_s,
            min_step_s: plan.time.min_step_s,
            max_change_k: plan.time.max_temperature_change_k,
            travel_m: plan.time.max_travel_per_step_radii * plan.laser.radius_m,
            growth: 1.0,
            last_dt_s: None,
            rejected_since_accept: false,
            last_rate_k_per_s: None,
            rejected_rate_k_per_s: None,
            accepted_since_overshoot: usize::MAX,
            evaporation_log_change: 0.0,
        }
    }

    /// The next event strictly after `t_s`.
    fn next_event(&self, t_s: f64) -> f64 {
        let tol = 1e-12 * self.end_s.max(1e-300);
        let i = self.events_s.partition_point(|&e| e <= t_s + tol);
        self.events_s.get(i).copied().unwrap_or(self.end_s)
    }

    /// Step from the travel rule at `t_s` (None when the beam is off or still).
    fn travel_step(&self, plan: &Plan, t_s: f64) -> Option<f64> {
        let probe = t_s + 1e-9 * (self.next_event(t_s) - t_s);
        beam_at(&plan.scan, probe)?;
        let segs = &plan.scan.segments;
        let i = segs.partition_point(|s| s.end_s <= probe);
        let seg = segs.get(i)?;
        let span = seg.end_s - seg.start_s;
        let speed = if span > 0.0 {
            seg.length_m() / span
        } else {
            0.0
        };
        (speed > 0.0).then(|| self.travel_m / speed)
    }

    /// Propose the step from `t_s`, and whether it was shortened to land on an event.
    pub fn propose(&self, plan: &Plan, t_s: f64) -> (f64, bool) {
        let to_event = self.next_event(t_s) - t_s;
        let dt = if let Some(fixed) = self.fixed_s {
            match self.last_dt_s {
                // Recovering from a cut: grow back towards the forced step.
                Some(last) if last < fixed => fixed.min(last * self.growth),
                _ => fixed,
            }
        } else {
            let mut dt = f64::INFINITY;
            if let Some(travel) = self.travel_step(plan, t_s) {
                dt = dt.min(travel);
            }
            if let Some(cap) = self.max_step_s {
                dt = dt.min(cap);
            }
            if let Some(last) = self.last_dt_s {
                dt = dt.min(last * self.growth);
            }
            if !dt.is_finite() {
                // Nothing bounds the step (beam off, no cap): take a tenth of what is left.
                dt = (self.end_s - t_s) / 10.0;
            }
            dt
        };
        // Avoid a sliver before an event: stretch to it when within 1 % of the step.
        if dt >= to_event * 0.99 {
            (to_event, to_event < dt)
        } else {
            (dt, false)
        }
    }

    /// Whether an attempted step is acceptable.
    pub fn check(&self, change_k: f64, dt_s: f64) -> Result<(), Rejection> {
        if change_k > self.max_change_k && dt_s > self.min_step_s {
            return Err(Rejection::TemperatureChange { change_k });
        }
        Ok(())
    }

    /// Whether the evaporation flux's log change `log_change` over an attempted step of `dt_s`
    /// is acceptable.
    pub fn check_evaporation(&self, log_change: f64, dt_s: f64) -> Result<(), Rejection> {
        if log_change > MAX_EVAPORATION_LOG_CHANGE && dt_s > self.min_step_s {
            return Err(Rejection::EvaporationChange { log_change });
        }
        Ok(())
    }

    /// The evaporation flux's log change of the step about to be `accepted` (it aims the next
    /// step; not called without evaporation).
    pub fn record_evaporation(&mut self, log_change: f64) {
        self.evaporation_log_change = log_change;
    }

    /// Step to retry with after a rejection of `dt_s`.
    pub fn cut(&mut self, dt_s: f64, why: Rejection) -> f64 {
        self.rejected_since_accept = true;
        if let Rejection::TemperatureChange { change_k } = why {
            let rate = change_k / dt_s;
            self.accepted_since_overshoot = 0;
            self.rejected_rate_k_per_s =
                Some(self.rejected_rate_k_per_s.map_or(rate, |r| r.max(rate)));
        }
        match why {
            Rejection::NewtonFailed | Rejection::NegativeTemperature => 0.5 * dt_s,
            Rejection::TemperatureChange { change_k } => {
                dt_s * (0.8 * self.max_change_k / change_k).clamp(0.2, 0.8)
            }
            Rejection::EvaporationChange { log_change } => {
                dt_s * (0.8 * MAX_EVAPORATION_LOG_CHANGE / log_change).clamp(0.2, 0.8)
            }
        }
    }

    /// Record an accepted step: the next step may grow by the temperature and Newton rules.
    /// A step shortened only to land on an event does not shrink the next one.
    pub fn accepted(
        &mut self,
        dt_s: f64,
        change_k: f64,
        newton_iterations: usize,
        clipped_to_event: bool,
    ) {
        // The largest nodal change is not smooth from step to step: under a moving beam it
        // depends on where the nodes sit relative to the pool front, so aiming at 90 % of the
        // bound from the last step alone overshoots often. So for a few steps after a
        // temperature rejection the target uses the larger of this step's rate, the previous
        // step's and the rejected attempts', unless the rate is clearly falling (cooling after
        // the beam leaves, where the memory would only hold steps short).
        // Chosen by measurement: docs/decisions/0014-step-growth-and-rate-memory.md.
        let rate = change_k / dt_s;
        let mut estimate = rate;
        if self.accepted_since_overshoot < RATE_MEMORY_STEPS {
            for earlier in [self.last_rate_k_per_s, self.rejected_rate_k_per_s]
                .into_iter()
                .flatten()
            {
                if earlier <= FALLING_RATE_RATIO * rate {
                    estimate = estimate.max(earlier);
                }
            }
        }
        self.last_rate_k_per_s = Some(rate);
        self.accepted_since_overshoot = self.accepted_since_overshoot.saturating_add(1);
        self.rejected_rate_k_per_s = None;
        let by_temperature = if estimate > 0.0 {
            0.9 * self.max_change_k / (estimate * dt_s)
        } else {
            2.0
        };
        let by_newton = if newton_iterations > 8 { 0.7 } else { 2.0 };
        let by_evaporation = if self.evaporation_log_change > 0.0 {
            0.9 * MAX_EVAPORATION_LOG_CHANGE / self.evaporation_log_change
        } else {
            2.0
        };
        self.evaporation_log_change = 0.0;
        let cap = if self.rejected_since_accept { 1.0 } else { 2.0 };
        self.growth = by_temperature
            .min(by_newton)
            .min(by_evaporation)
            .clamp(0.2, cap);
        self.rejected_since_accept = false;
        if !(clipped_to_event && self.last_dt_s.is_some_and(|last| last > dt_s)) {
            self.last_dt_s = Some(dt_s);
        }
    }
}
