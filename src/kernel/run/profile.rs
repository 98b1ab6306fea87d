//! Profile and debug data of a run, collected only when `RunOptions::profile` is set (the
//! command line prints them under `hotm run --profile`). Collecting them changes no result.

use crate::kernel::lme::correction::CorrectionReport;
use crate::kernel::mechanics::coupling::MechanicsStepProfile;

/// What a profiled run records besides its results.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunProfile {
    /// The build's variationally consistent gradient correction (None when the build made
    /// none, or when the caller built the discretization and did not hand its report in).
    pub correction: Option<CorrectionReport>,
    /// The mechanics after each accepted thermal step (empty without mechanics).
    pub mechanics_steps: Vec<MechanicsStepProfile>,
    /// Conduction matrix assemblies (full or partial row refills) over the run.
    pub conduction_assemblies: usize,
    /// Their wall time, s.
    pub conduction_assembly_s: f64,
}
