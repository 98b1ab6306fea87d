//! J2 (von Mises) plasticity of the solid with linear isotropic hardening, in the `b_e`
//! framework of finite-strain multiplicative plasticity (Simo, CMAME 99, 1992; Simo & Hughes,
//! Computational Inelasticity, 1998, box 9.1): the return map of one step at one point.
//!
//! ```text
//! b_trial = dF_bar b_e dF_bar^T                       (the elastic predictor, phase_model)
//! s_trial = G dev(b_trial)                            Kirchhoff deviator (rel. to J_e), Pa
//! f_trial = |s_trial| - sqrt(2/3) (sigma_y(T) + H e_p)            yield function, Pa
//! if f_trial <= 0: elastic, b_e = b_trial
//! else:  mu_bar = G tr(b_trial) / 3,   n = s_trial / |s_trial|
//!        dgamma = f_trial / (2 mu_bar (1 + H / (3 mu_bar)))
//!        s      = s_trial - 2 mu_bar dgamma n,   e_p += sqrt(2/3) dgamma
//!        b_e    = s / G + x I,  x the root of det(s / G + x I) = 1 near tr(b_trial) / 3
//! ```
//!
//! The returned deviator satisfies f = 0 to round-off (dev(b_e) = s / G whatever x is), and
//! det b_e = 1 (Simo & Hughes section 9.3: the trace correction keeps the plastic flow
//! isochoric). The stress is then the solid's of `phase_model`, sigma_dev = G/J_e dev(b_e), so
//! the Kirchhoff von Mises stress J_e sigma_vm equals sigma_y + H e_p on the yield surface (the
//! Cauchy value differs by the elastic volume change J_e, within 1e-2 for metals).
//!
//! Units: G, sigma_y, H in Pa; e_p (equivalent plastic strain) dimensionless. Valid for small
//! elastic strains (|b_e - I| << 1), any plastic strain and rotation; rate-independent (no
//! viscoplasticity), no kinematic hardening.

use super::tensor::{deviator, Mat3};

/// sqrt(2/3).
const ROOT_TWO_THIRDS: f64 = 0.816_496_580_927_726;

/// The yield data of the solid at one temperature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YieldLaw {
    /// Initial yield stress sigma_y(T), Pa (> 0).
    pub yield_stress_pa: f64,
    /// Linear isotropic hardening modulus H(T), Pa (>= 0).
    pub hardening_pa: f64,
}

impl YieldLaw {
    /// Current yield stress sigma_y + H e_p, Pa.
    pub fn flow_stress(&self, plastic_strain: f64) -> f64 {
        self.yield_stress_pa + self.hardening_pa * plastic_strain
    }
}

/// f = |G dev(b_e)| - sqrt(2/3) (sigma_y + H e_p), Pa: negative inside the elastic range.
pub fn yield_function(b_e: &Mat3, shear_pa: f64, law: &YieldLaw, plastic_strain: f64) -> f64 {
    (deviator(b_e) * shear_pa).norm() - ROOT_TWO_THIRDS * law.flow_stress(plastic_strain)
}

/// Return map of the trial isochoric elastic left Cauchy-Green tensor `b_trial` (det 1) with
/// shear modulus `shear_pa` and the point's equivalent plastic strain `plastic_strain`:
/// (b_e, e_p) after the step (module doc). An elastic trial state is returned unchanged.
pub fn return_map(
    b_trial: &Mat3,
    shear_pa: f64,
    law: &YieldLaw,
    plastic_strain: f64,
) -> (Mat3, f64) {
    let s_trial = deviator(b_trial) * shear_pa;
    let norm = s_trial.norm();
    let f_trial = norm - ROOT_TWO_THIRDS * law.flow_stress(plastic_strain);
    if f_trial <= 0.0 || shear_pa <= 0.0 {
        return (*b_trial, plastic_strain);
    }
    let trace_third = b_trial.trace() / 3.0;
    let mu_bar = shear_pa * trace_third;
    let dgamma = f_trial / (2.0 * mu_bar * (1.0 + law.hardening_pa / (3.0 * mu_bar)));
    // s = s_trial (1 - 2 mu_bar dgamma / |s_trial|); the factor is in (0, 1] because
    // 2 mu_bar dgamma <= f_trial < |s_trial| (sigma_y > 0).
    let scale = 1.0 - 2.0 * mu_bar * dgamma / norm;
    let a = s_trial * (scale / shear_pa); // dev(b_e) = s / G
    let b = a + Mat3::identity() * unit_determinant_shift(&a, trace_third);
    (b, plastic_strain + ROOT_TWO_THIRDS * dgamma)
}

/// The x with det(A + x I) = 1 for a traceless A, found by Newton from `start` (the trial's
/// tr/3, so x = 1 + O(|A|^2)): det(A + x I) = x^3 - |A|^2 x / 2 + det A for tr A = 0.
fn unit_determinant_shift(a: &Mat3, start: f64) -> f64 {
    let half_norm2 = 0.5 * a.norm_squared();
    let det_a = a.determinant();
    let mut x = start;
    for _ in 0..20 {
        let g = x * x * x - half_norm2 * x + det_a - 1.0;
        let dg = 3.0 * x * x - half_norm2;
        let step = g / dg;
        x -= step;
        if step.abs() <= 1e-16 * x.abs() {
            break;
        }
    }
    x
}

/// Melting erases the plastic history as it erases `b_e` (`phase_model`): the equivalent
/// plastic strain relaxes by the melted fraction (alpha_new - alpha_old) / (1 - alpha_old),
/// and a fully molten point holds e_p = 0.
pub fn relax_plastic_strain(plastic_strain: f64, alpha_old: f64, alpha_new: f64) -> f64 {
    if alpha_new >= 1.0 {
        0.0
    } else if alpha_new > alpha_old {
        plastic_strain * (1.0 - (alpha_new - alpha_old) / (1.0 - alpha_old))
    } else {
        plastic_strain
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 80e9;

    fn law(h: f64) -> YieldLaw {
        YieldLaw {
            yield_stress_pa: 300e6,
            hardening_pa: h,
        }
    }

    /// An isochoric trial state far outside the yield surface: a finite simple shear of
    /// gamma = 0.05 composed with a stretch, normalised to det 1.
    fn trial() -> Mat3 {
        let f = Mat3::new(1.01, 0.05, 0.0, 0.0, 0.995, 0.02, 0.0, 0.0, 1.0);
        let b = f * f.transpose();
        b * b.determinant().powf(-1.0 / 3.0)
    }

    /// Consistency (Simo & Hughes box 9.1): after the return f = 0 to round-off, det b_e = 1,
    /// the deviator keeps the trial's direction (radial return), and e_p grows by
    /// sqrt(2/3) dgamma with the closed-form dgamma.
    #[test]
    fn return_lands_on_the_yield_surface_with_unit_determinant() {
        for h in [0.0, 2e10] {
            let b_trial = trial();
            let e_p0 = 0.01;
            let (b, e_p) = return_map(&b_trial, G, &law(h), e_p0);
            let f = yield_function(&b, G, &law(h), e_p);
            let scale = ROOT_TWO_THIRDS * law(h).flow_stress(e_p);
            assert!(f.abs() <= 1e-13 * scale, "f = {f} Pa");
            assert!(
                (b.determinant() - 1.0).abs() <= 1e-14,
                "det {}",
                b.determinant()
            );
            let n_trial = deviator(&b_trial).normalize();
            let n = deviator(&b).normalize();
            assert!((n - n_trial).norm() <= 1e-13);
            // Closed form: dgamma = f_trial / (2 mu_bar + 2/3 H).
            let f_trial = yield_function(&b_trial, G, &law(h), e_p0);
            let mu_bar = G * b_trial.trace() / 3.0;
            let dgamma = f_trial / (2.0 * mu_bar + 2.0 / 3.0 * h);
            assert!((e_p - e_p0 - ROOT_TWO_THIRDS * dgamma).abs() <= 1e-15);
            assert!(e_p > e_p0);
        }
    }

    #[test]
    fn elastic_trial_states_are_unchanged() {
        let f = Mat3::new(1.0, 1e-4, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        let b = f * f.transpose();
        let b = b * b.determinant().powf(-1.0 / 3.0);
        assert!(yield_function(&b, G, &law(0.0), 0.0) < 0.0);
        let (out, e_p) = return_map(&b, G, &law(0.0), 0.0);
        assert_eq!(out, b);
        assert_eq!(e_p, 0.0);
    }

    /// Small-strain simple shear, perfectly plastic: the shear stress G dev(b_e)_xy plateaus
    /// at tau_y = sigma_y / sqrt(3) (von Mises: sqrt(3/2) |s| = sigma_y with s_xy = s_yx the
    /// only components in the small-strain limit; the finite-strain normal deviators are
    /// O(gamma^2) and lower tau by a relative O(1e-6) here). With hardening the slope beyond
    /// yield is G H / (3 G + H) (the small-strain J2 shear tangent), within 1 %.
    #[test]
    fn simple_shear_plateaus_at_the_shear_yield_stress() {
        let steps = 4000;
        let dgamma = 1e-6; // total shear 4e-3, yield at sigma_y / (sqrt 3 G) = 2.2e-3
        for h in [0.0, 2e10] {
            let mut b = Mat3::identity();
            let mut e_p = 0.0;
            let mut history = Vec::new();
            for _ in 0..steps {
                let f_inc = Mat3::new(1.0, dgamma, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
                let b_trial = f_inc * b * f_inc.transpose();
                (b, e_p) = return_map(&b_trial, G, &law(h), e_p);
                history.push(G * b[(0, 1)]);
            }
            let tau_y = 300e6 / 3f64.sqrt();
            if h == 0.0 {
                let last = *history.last().unwrap();
                assert!((last - tau_y).abs() <= 1e-5 * tau_y, "{last} vs {tau_y}");
            } else {
                let (i, j) = (3000, 3999);
                let slope = (history[j] - history[i]) / ((j - i) as f64 * dgamma);
                let expected = G * h / (3.0 * G + h);
                assert!(
                    (slope - expected).abs() <= 0.01 * expected,
                    "{slope} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn melting_resets_the_plastic_strain() {
        assert_eq!(relax_plastic_strain(0.02, 0.0, 1.0), 0.0);
        assert!((relax_plastic_strain(0.02, 0.0, 0.25) - 0.015).abs() < 1e-15);
        assert_eq!(relax_plastic_strain(0.02, 0.5, 0.3), 0.02);
    }
}
