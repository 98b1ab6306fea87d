//! The stable explicit step from the current state (docs/method.md section 3, step 1):
//!
//! ```text
//! dt = CFL min_p min( h_p / (c_p + |v_p|),  h_p^2 rho_p / (2 (4/3) alpha eta) )
//! c_p = sqrt((K_t + 4/3 G) / rho_p),   h_p = h_p,0 J^(1/3)
//! ```
//!
//! K_t is the blend's tangent bulk modulus at the current J (the Tait liquid stiffens under
//! compression: recomputed every step), G the solid fraction's shear modulus, rho_p the
//! inertial density (mass-scaled in the solid fraction: rho (1 + (s - 1)(1 - alpha))), v_p the
//! material point's velocity, and the second term the explicit limit of the viscous
//! diffusion. Units: s, m, m/s, Pa, kg/m^3.
//!
//! Mass scaling (docs/method.md section 3): the inertia of the solid fraction only, by a factor s >= 1
//! (wave speed / sqrt(s), step * sqrt(s)); never the heat capacity. The nodal masses carry
//! the largest factor of the points they support (`solver::Mechanics::update_mass`), so a
//! point's own inertial density here bounds the masses of the nodes it pushes from below
//! for solid points and the limit stays safe. A legitimate choice for
//! quasi-static solid regions; the kinetic to internal energy ratio tells whether it held.
//! Chosen by measurement: docs/decisions/0020-mechanics-mass-scaling.md.

use super::phase_model::{PhaseModel, PhaseState};
use super::points::PointState;

/// The inertial density of a point, kg/m^3, with the solid mass scaling `factor`.
pub fn inertial_density(point: &PointState, factor: f64) -> f64 {
    point.density_kg_per_m3() * (1.0 + (factor - 1.0) * (1.0 - point.melt_fraction))
}

/// The stable step limit of one point, s.
pub fn point_limit(
    point: &PointState,
    model: &PhaseModel,
    reference_spacing_m: f64,
    speed_m_per_s: f64,
    mass_factor: f64,
    cfl: f64,
    artificial_kappa: f64,
) -> f64 {
    limit_in_phase(
        point,
        &model.at(point.temperature_k),
        reference_spacing_m,
        speed_m_per_s,
        mass_factor,
        cfl,
        artificial_kappa,
    )
}

/// The wave speed sqrt((K_t + 4/3 G) / rho_inertial) of a point in `phase`, m/s.
pub fn wave_speed(point: &PointState, phase: &PhaseState, mass_factor: f64) -> f64 {
    let (bulk, shear) = phase.wave_moduli(point.jacobian);
    ((bulk + 4.0 / 3.0 * shear) / inertial_density(point, mass_factor)).sqrt()
}

/// `point_limit` with the phase state already evaluated at the point's temperature.
pub fn limit_in_phase(
    point: &PointState,
    phase: &PhaseState,
    reference_spacing_m: f64,
    speed_m_per_s: f64,
    mass_factor: f64,
    cfl: f64,
    artificial_kappa: f64,
) -> f64 {
    let wave = WaveState::of(point, phase, reference_spacing_m, mass_factor);
    wave.limit(phase, speed_m_per_s, cfl, artificial_kappa)
}

/// What the stable step and the artificial viscosity need of a point in its phase state,
/// evaluated once per point and substep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveState {
    /// Inertial density (mass-scaled in the solid fraction), kg/m^3.
    pub density_kg_per_m3: f64,
    /// sqrt((K_t + 4/3 G) / rho_inertial), m/s.
    pub speed_m_per_s: f64,
    /// Current spacing h_0 J^(1/3), m.
    pub spacing_m: f64,
}

impl WaveState {
    pub fn of(
        point: &PointState,
        phase: &PhaseState,
        reference_spacing_m: f64,
        mass_factor: f64,
    ) -> WaveState {
        let (bulk, shear) = phase.wave_moduli(point.jacobian);
        let rho = inertial_density(point, mass_factor);
        WaveState {
            density_kg_per_m3: rho,
            speed_m_per_s: ((bulk + 4.0 / 3.0 * shear) / rho).sqrt(),
            spacing_m: reference_spacing_m * point.jacobian.cbrt(),
        }
    }

    /// The stable step limit (module doc) for a point moving at `speed_m_per_s`, s.
    pub fn limit(
        &self,
        phase: &PhaseState,
        speed_m_per_s: f64,
        cfl: f64,
        artificial_kappa: f64,
    ) -> f64 {
        let (rho, c, h) = (self.density_kg_per_m3, self.speed_m_per_s, self.spacing_m);
        let mut dt = h / (c + speed_m_per_s);
        let viscosity = phase.melt_fraction * phase.viscosity_pa_s
            + super::artificial_viscosity::viscosity(artificial_kappa, rho, c, h);
        if viscosity > 0.0 {
            dt = dt.min(h * h * rho / (2.0 * 4.0 / 3.0 * viscosity));
        }
        cfl * dt
    }
}

/// Dilatational wave speed of the solid at temperature `t_k` and J = J_th (stress free), m/s.
pub fn solid_wave_speed(model: &PhaseModel, t_k: f64) -> f64 {
    let mut phase = model.at(t_k);
    phase.melt_fraction = 0.0;
    let (bulk, shear) = phase.wave_moduli(phase.thermal_volume_ratio);
    ((bulk + 4.0 / 3.0 * shear) / model.reference_density_kg_per_m3).sqrt()
}

/// Tait sound speed of the liquid at its stress-free density at `t_k`: sqrt(C / rho_l), m/s.
pub fn liquid_sound_speed(model: &PhaseModel, t_k: f64) -> f64 {
    let phase = model.at(t_k);
    (phase.tait_c_pa * phase.fluid_volume_ratio / model.reference_density_kg_per_m3).sqrt()
}
