//! The mechanics inside the thermal time loop (`kernel::run`), HOTM.md section 4
//! "Staggering": after every accepted thermal step [t, t + dt] the mechanics marches the same
//! interval in explicit substeps (stable step each substep) with the step's end temperatures
//! frozen; then the next thermal step runs. Heat runs on the reference configuration
//! (total-Lagrangian; the conductivity is not pulled back by F, an O(strain) approximation:
//! a few percent in the melt's 3-4 % linear swelling, far less in the solid).
//!
//! The step's temperature change is ramped linearly over the substeps
//! (`Mechanics::ramp_nodal_temperatures`), so melting swells the melt smoothly instead of by
//! an impulse at the start of the step. Run-time choices (`RunOptions::mechanics`): CFL 0.5,
//! artificial viscosity kappa 0.1 (`artificial_viscosity`); the solid's inertia scaled so its
//! dilatational speed at the initial temperature matches the liquid's Tait sound speed at the
//! liquidus (the melt then sets the step either way; reported), re-solve fraction 0.5.

use super::stable_step::{liquid_sound_speed, solid_wave_speed};
use super::{MassScaling, Mechanics, MechanicsSettings};
use crate::kernel::discretization::{Discretization, ShapeEvaluator};
use crate::kernel::run::KernelError;
use crate::plan::Plan;

/// How `hotm run` sets the mechanics up.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RunMassScaling {
    /// No mass scaling.
    None,
    /// Solid speed = liquid Tait sound speed at the liquidus (the default).
    MatchLiquid,
    /// An explicit factor on the solid's inertia.
    Factor { factor: f64 },
}

/// Mechanics options of a run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MechanicsRunOptions {
    pub cfl: f64,
    pub mass_scaling: RunMassScaling,
    pub reconnect_fraction: f64,
    /// Artificial viscosity kappa (`artificial_viscosity`).
    pub artificial_viscosity: f64,
}

impl Default for MechanicsRunOptions {
    fn default() -> Self {
        MechanicsRunOptions {
            cfl: 0.5,
            mass_scaling: RunMassScaling::MatchLiquid,
            reconnect_fraction: 0.5,
            artificial_viscosity: 0.1,
        }
    }
}

fn invalid(what: String) -> KernelError {
    KernelError::InvalidPlan {
        what,
        help: "give the material its mechanical properties (young, poisson, expansion; liquid tait and viscosity), or leave mechanics out (`physics { mechanics = off }`)".into(),
    }
}

/// Set the mechanics up on the run's discretization.
pub fn start(
    plan: &Plan,
    disc: &Discretization,
    shapes: &dyn ShapeEvaluator,
    options: &MechanicsRunOptions,
    parallelism: crate::kernel::heat::parallel::Parallelism,
) -> Result<Mechanics, KernelError> {
    let t0 = plan.domain.initial_temperature_k;
    let mass_scaling = match options.mass_scaling {
        RunMassScaling::None => MassScaling::None,
        RunMassScaling::Factor { factor } => MassScaling::Factor { factor },
        RunMassScaling::MatchLiquid => {
            let mut factor: f64 = 1.0;
            for m in &plan.materials {
                let model = super::phase_model::PhaseModel::new(m, t0)
                    .map_err(|e| invalid(e.to_string()))?;
                let ratio = solid_wave_speed(&model, t0) / liquid_sound_speed(&model, m.liquidus_k);
                factor = factor.max(ratio * ratio);
            }
            MassScaling::Factor { factor }
        }
    };
    let settings = MechanicsSettings {
        cfl: options.cfl,
        mass_scaling,
        reconnect_fraction: options.reconnect_fraction,
        artificial_viscosity: options.artificial_viscosity,
        parallelism,
        ..Default::default()
    };
    let spacing = |x: [f64; 3]| {
        shapes
            .lme_spacing_at(x)
            .unwrap_or_else(|| crate::kernel::lme::LocalSpacing::uniform(1.0))
    };
    let reconnect = match (
        shapes.lme_params(),
        shapes.lme_spacing_at(disc.points.position.first().copied().unwrap_or_default()),
    ) {
        (Some(params), Some(_)) => Some((&spacing as &(dyn Fn([f64; 3]) -> _ + Sync), params)),
        _ => None,
    };
    Mechanics::new(plan, disc, reconnect, settings).map_err(invalid)
}

/// March the mechanics over an accepted thermal step of `dt_s` with the step's end
/// temperatures `temperature_k` (nodal, K) frozen. `step` is the thermal step count.
pub fn follow_thermal_step(
    mech: &mut Mechanics,
    temperature_k: &[f64],
    dt_s: f64,
    step: usize,
) -> Result<(), KernelError> {
    let fail = |e: super::MechanicsError| {
        KernelError::Numerical {
        what: format!(
            "mechanics failed at material point {}: {}",
            e.point, e.cause
        ),
        time_s: e.time_s,
        step,
        position_m: Some(e.position_m),
        help: "lower the CFL number or the mass scaling, refine the spacing near the beam, or leave mechanics out".into(),
    }
    };
    mech.ramp_nodal_temperatures(temperature_k, dt_s);
    mech.advance(dt_s).map_err(fail)?;
    // Land exactly on the step's end temperatures (stresses, masses, forces refreshed).
    mech.set_nodal_temperatures(temperature_k).map_err(fail)?;
    if std::env::var("HOTM_DEBUG_MECHANICS").is_ok() {
        eprintln!(
            "mechanics: step {step} t {:.4e} s substeps {} rise {:.3e} m von Mises {:.3e} Pa KE {:.3e} J stored {:.3e} J resolved {}",
            mech.time_s,
            mech.report.substeps,
            mech.max_surface_rise(),
            mech.max_von_mises(),
            mech.kinetic_energy(),
            mech.stored_energy(),
            mech.report.resolved_points
        );
    }
    Ok(())
}
