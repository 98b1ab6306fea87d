//! Material point update of one explicit step (docs/method.md section 3, step 3; OTM, Li et
//! al. 2010):
//!
//! ```text
//! dF   = I + sum_a du_a (x) grad N_a(x_p^n)       incremental deformation gradient
//! x_p += sum_a N_a(x_p^n) du_a                    position, m
//! F    = dF F,  J = det F,  v_p = J V_p,  rho_p = m_p / v_p  (mass exactly constant)
//! D    = sym((dF - I) ((dF + I)/2)^-1) / dt        midpoint rate of deformation, 1/s
//! grad N_a(x_p^(n+1)) = dF^-T grad N_a(x_p^n)     push-forward between LME solves
//! ```
//!
//! The push-forward keeps linear consistency exactly: if sum_a x_a^n (x) grad N_a = I then
//! sum_a x_a^(n+1) (x) dF^-T grad N_a = dF dF^-1 = I. `det dF <= 0` (an inverted point) or a
//! non-finite value is reported, never clamped.

use super::phase_model::{update_elastic_strain, PhaseModel, PhaseState};
use super::plasticity::{relax_plastic_strain, return_map};
use super::tensor::{symmetric, Mat3};
use glam::DVec3;

/// One material point's mechanical state.
#[derive(Clone, Debug, PartialEq)]
pub struct PointState {
    /// Current position, m.
    pub position_m: DVec3,
    /// Reference (initial) volume V_p, m^3.
    pub reference_volume_m3: f64,
    /// Current volume v_p = J V_p, m^3.
    pub volume_m3: f64,
    /// Mass m_p = rho_0 V_p, kg (constant).
    pub mass_kg: f64,
    /// Deformation gradient F from the reference configuration.
    pub deformation: Mat3,
    /// J = det F.
    pub jacobian: f64,
    /// Isochoric elastic left Cauchy-Green tensor (`phase_model`).
    pub elastic: Mat3,
    /// Melt fraction at the last update.
    pub melt_fraction: f64,
    /// Rate of deformation of the last step, 1/s.
    pub rate: Mat3,
    /// Cauchy stress, Pa.
    pub stress_pa: Mat3,
    /// Temperature (frozen during substeps), K.
    pub temperature_k: f64,
    /// Product of the increments dF since the last LME solve of this point.
    pub since_solve: Mat3,
    /// Index into the plan's materials.
    pub material: u16,
    /// The solid's stress-free volume ratio relative to the thermal one, s: the solid part
    /// uses J_e = J / (J_th s). 1 for material never molten; reset to J / J_th while fully
    /// liquid, so resolidified material starts stress free (`phase_with_reference`).
    pub solid_reference: f64,
    /// Equivalent plastic strain e_p of the solid (`plasticity`), dimensionless; 0 while the
    /// material has no yield stress, reset by melting.
    pub plastic_strain: f64,
}

impl PointState {
    pub fn new(position_m: DVec3, volume_m3: f64, density_kg_per_m3: f64, material: u16) -> Self {
        PointState {
            position_m,
            reference_volume_m3: volume_m3,
            volume_m3,
            mass_kg: density_kg_per_m3 * volume_m3,
            deformation: Mat3::identity(),
            jacobian: 1.0,
            elastic: Mat3::identity(),
            melt_fraction: 0.0,
            rate: Mat3::zeros(),
            stress_pa: Mat3::zeros(),
            temperature_k: 0.0,
            since_solve: Mat3::identity(),
            material,
            solid_reference: 1.0,
            plastic_strain: 0.0,
        }
    }

    /// Current density m_p / v_p, kg/m^3.
    pub fn density_kg_per_m3(&self) -> f64 {
        self.mass_kg / self.volume_m3
    }

    /// Recompute the stress at the current temperature (after a thermal step), relaxing the
    /// elastic shear memory if the point melted further.
    pub fn refresh_stress(&mut self, model: &PhaseModel) -> Result<PhaseState, String> {
        let phase = self.phase_with_reference(model);
        self.update_solid_memory(&Mat3::identity(), &phase);
        self.stress_pa = phase.stress(self.jacobian, &self.elastic, &self.rate);
        check_finite(&self.stress_pa)?;
        Ok(phase)
    }

    /// Advance by the nodal displacement increments `du` (m) seen through this point's row
    /// (`node`, `value`, `gradient` in 1/m), over a step `dt_s`. Returns dF, the phase state
    /// at the point's temperature and the point's speed |dx| / dt, m/s.
    pub fn advance(
        &mut self,
        node: &[u32],
        value: &[f64],
        gradient: &[DVec3],
        du: &[DVec3],
        dt_s: f64,
        model: &PhaseModel,
    ) -> Result<(Mat3, PhaseState, f64), String> {
        let mut f_inc = Mat3::identity();
        let mut dx = DVec3::ZERO;
        for k in 0..node.len() {
            let u = du[node[k] as usize];
            let g = gradient[k];
            dx += value[k] * u;
            for i in 0..3 {
                for j in 0..3 {
                    f_inc[(i, j)] += u[i] * g[j];
                }
            }
        }
        let j_inc = f_inc.determinant();
        if !(j_inc > 0.0 && j_inc.is_finite()) {
            return Err(format!(
                "the point inverted or degenerated (det dF = {j_inc:.3e}); the step is too long or the material too soft"
            ));
        }
        self.position_m += dx;
        self.deformation = f_inc * self.deformation;
        self.jacobian = self.deformation.determinant();
        if !(self.jacobian > 0.0 && self.jacobian.is_finite()) {
            return Err(format!("the point inverted (J = {:.3e})", self.jacobian));
        }
        self.volume_m3 = self.jacobian * self.reference_volume_m3;
        let mid = (f_inc + Mat3::identity()) * 0.5;
        let mid_inverse = mid
            .try_inverse()
            .ok_or_else(|| "singular midpoint deformation".to_string())?;
        self.rate = symmetric(&((f_inc - Mat3::identity()) * mid_inverse)) / dt_s;
        self.since_solve = f_inc * self.since_solve;
        let phase = self.phase_with_reference(model);
        self.update_solid_memory(&f_inc, &phase);
        self.stress_pa = phase.stress(self.jacobian, &self.elastic, &self.rate);
        check_finite(&self.stress_pa)?;
        let speed = dx.length() / dt_s;
        Ok((f_inc, phase, speed))
    }
}

impl PointState {
    /// Advance the solid's memory by the increment `f_inc` into `phase`: push b_e forward,
    /// relax b_e and e_p for melting since the last update, then return b_e to the yield
    /// surface when the material has a yield stress (`plasticity`; the solid fraction carries
    /// the plastic solid stress through the mushy range); record the melt fraction.
    fn update_solid_memory(&mut self, f_inc: &Mat3, phase: &PhaseState) {
        self.elastic = update_elastic_strain(
            &self.elastic,
            f_inc,
            self.melt_fraction,
            phase.melt_fraction,
        );
        if let Some(law) = &phase.yield_law {
            self.plastic_strain =
                relax_plastic_strain(self.plastic_strain, self.melt_fraction, phase.melt_fraction);
            if phase.melt_fraction < 1.0 {
                (self.elastic, self.plastic_strain) =
                    return_map(&self.elastic, phase.shear_pa, law, self.plastic_strain);
            }
        }
        self.melt_fraction = phase.melt_fraction;
    }

    /// The phase state at the point's temperature with the solid's reference volume updated
    /// for melting since the last update (melting relaxes the solid's volumetric reference to
    /// the current state by the melted fraction, as `b_e` in shear; a fully liquid point
    /// holds s = J / J_th), and folded into the returned thermal volume ratio.
    fn phase_with_reference(&mut self, model: &PhaseModel) -> PhaseState {
        let mut phase = model.at(self.temperature_k);
        let (old, new) = (self.melt_fraction, phase.melt_fraction);
        let current = self.jacobian / phase.thermal_volume_ratio;
        if new >= 1.0 {
            self.solid_reference = current;
        } else if new > old {
            let w = (new - old) / (1.0 - old);
            self.solid_reference = self.solid_reference.powf(1.0 - w) * current.powf(w);
        }
        phase.thermal_volume_ratio *= self.solid_reference;
        phase
    }
}

fn check_finite(sigma: &Mat3) -> Result<(), String> {
    if sigma.iter().all(|s| s.is_finite()) {
        Ok(())
    } else {
        Err("the stress became NaN or infinite".into())
    }
}
