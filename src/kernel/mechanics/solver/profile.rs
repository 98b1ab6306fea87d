//! The substep phase profile of a profiled run (`MechanicsSettings::profile`): wall time per
//! phase of the substep and, at the end of every `Mechanics::advance`, the problem's size,
//! the re-solves so far and the spread of the points' stable step limits.

use super::Mechanics;

/// Accumulated wall time per phase of the substep, s (a profiled run, `MechanicsSettings::
/// profile`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhaseTimes {
    pub substeps: usize,
    pub stable_s: f64,
    pub velocity_s: f64,
    pub points_s: f64,
    pub reconnect_s: f64,
    pub mass_s: f64,
    pub forces_s: f64,
    pub work_s: f64,
}

/// The substep profile at the end of one `Mechanics::advance`: the phase times so far, the
/// problem's size, the re-solves so far and the spread of the points' stable step limits.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SubstepProfile {
    pub times: PhaseTimes,
    pub points: usize,
    pub support_entries: usize,
    /// Re-solve events and the points they re-solved, so far.
    pub reconnections: usize,
    pub resolved_points: usize,
    /// Points per bin of floor(log2(limit / smallest limit)), the last bin open-ended.
    pub limit_histogram: [usize; 8],
}

/// A profiled run's timing state: the phase times and the profile of the last `advance`.
#[derive(Clone, Debug, Default)]
pub(super) struct Profile {
    pub(super) times: PhaseTimes,
    pub(super) last_advance: Option<SubstepProfile>,
}

impl Mechanics {
    /// Add the time since `clock` to one profile entry; returns the new clock.
    pub(super) fn lap(
        &mut self,
        clock: Option<std::time::Instant>,
        entry: impl Fn(&mut PhaseTimes) -> &mut f64,
    ) -> Option<std::time::Instant> {
        let (Some(start), Some(profile)) = (clock, self.profile.as_mut()) else {
            return None;
        };
        let now = std::time::Instant::now();
        *entry(&mut profile.times) += (now - start).as_secs_f64();
        Some(now)
    }

    /// The substep profile of the last `advance` (None unless `MechanicsSettings::profile`).
    pub fn take_substep_profile(&mut self) -> Option<SubstepProfile> {
        self.profile.as_mut().and_then(|p| p.last_advance.take())
    }
}
