//! Observers of a run (`kernel::run::Observer`) that collect what the output files hold:
//! the temperature history at named probes (`ProbeRecorder`, for `csv::ProbeHistory` and
//! `probes_png`) and the melt and solidification record per material point
//! (`SolidificationObserver`, for `solidification::SolidificationRecorder` and its CSV). Both
//! record at the start and after every accepted step. `observe` returns the first error; as
//! plain observers they keep it (`error`) and stop recording.

use super::csv::{CsvError, ProbeHistory};
use super::solidification::{
    ObservedStep, SolidificationError, SolidificationRecorder, SolidificationThresholds,
};
use crate::kernel::run::{Observer, StepView};
use glam::DVec3;

/// Temperatures at fixed points, through the shape functions (NaN outside the body).
pub struct ProbeRecorder {
    pub history: ProbeHistory,
    positions_m: Vec<DVec3>,
    scratch: Vec<(u32, f64)>,
    values_k: Vec<f64>,
    error: Option<CsvError>,
}

impl ProbeRecorder {
    /// Probes named `names` at `positions_m` (one position per name; the names become CSV
    /// columns, so they must be safe: `ProbeHistory::new`).
    pub fn new(names: &[&str], positions_m: Vec<DVec3>) -> Result<Self, CsvError> {
        Ok(ProbeRecorder {
            history: ProbeHistory::new(names)?,
            values_k: vec![0.0; names.len()],
            positions_m,
            scratch: Vec::new(),
            error: None,
        })
    }

    /// One row of the history from the view's nodal temperatures.
    pub fn observe(&mut self, view: &StepView) -> Result<(), CsvError> {
        for (value, x) in self.values_k.iter_mut().zip(&self.positions_m) {
            *value = match view.shapes.values_at(*x, &mut self.scratch) {
                Ok(()) => self
                    .scratch
                    .iter()
                    .map(|&(a, n)| n * view.temperature_k[a as usize])
                    .sum(),
                Err(_) => f64::NAN,
            };
        }
        self.history.record(view.time_s, &self.values_k)
    }

    /// The first error met as an observer.
    pub fn error(&self) -> Option<&CsvError> {
        self.error.as_ref()
    }

    fn observe_once(&mut self, view: &StepView) {
        if self.error.is_none() {
            self.error = self.observe(view).err();
        }
    }
}

impl Observer for ProbeRecorder {
    fn on_start(&mut self, view: &StepView) {
        self.observe_once(view);
    }
    fn on_step(&mut self, view: &StepView) {
        self.observe_once(view);
    }
}

/// The solidification record of every material point, from point temperatures and gradients
/// interpolated from the nodal field.
pub struct SolidificationObserver {
    pub recorder: SolidificationRecorder,
    temperature_k: Vec<f64>,
    gradient_k_per_m: Vec<DVec3>,
    error: Option<SolidificationError>,
}

impl SolidificationObserver {
    /// For `n_points` material points with these solidus and liquidus temperatures.
    pub fn new(
        n_points: usize,
        thresholds: SolidificationThresholds,
    ) -> Result<Self, SolidificationError> {
        Ok(SolidificationObserver {
            recorder: SolidificationRecorder::new(n_points, thresholds)?,
            temperature_k: vec![0.0; n_points],
            gradient_k_per_m: vec![DVec3::ZERO; n_points],
            error: None,
        })
    }

    /// Point temperatures and gradients from the view's nodal field, then one recorder step.
    pub fn observe(&mut self, view: &StepView) -> Result<(), SolidificationError> {
        let supports = &view.discretization.point_supports;
        supports.interpolate(view.temperature_k, &mut self.temperature_k);
        supports.gradient_of(view.temperature_k, &mut self.gradient_k_per_m);
        self.recorder.observe(&ObservedStep {
            time_s: view.time_s,
            temperature_k: &self.temperature_k,
            temperature_gradient_k_per_m: &self.gradient_k_per_m,
        })
    }

    /// The first error met as an observer.
    pub fn error(&self) -> Option<&SolidificationError> {
        self.error.as_ref()
    }

    fn observe_once(&mut self, view: &StepView) {
        if self.error.is_none() {
            self.error = self.observe(view).err();
        }
    }
}

impl Observer for SolidificationObserver {
    fn on_start(&mut self, view: &StepView) {
        self.observe_once(view);
    }
    fn on_step(&mut self, view: &StepView) {
        self.observe_once(view);
    }
}
