//! The moved body handed to the heat solver by the two-way thermo-mechanical coupling
//! (`mechanics::coupling`, docs/method.md section 6): after the mechanics has marched a
//! thermal step, heat runs on the current configuration with frozen positions. Updated
//! Lagrangian: with x the current and X the reference position, F = dx/dX, J = det F,
//!
//! ```text
//! E_a(T) = sum_p N_a(X_p) m_p H_p(T),   m_p = rho_0 V_p (kg, constant)                J
//! F_a(T) = sum_p v_p k(T_p) grad_x N_a(x_p) . grad_x T(x_p),   v_p = J_p V_p (m^3)
//!        + sum_s N_a(x_s) a_s q_s(T_s),   a_s n_s = J F^-T N_s A_s (Nanson, m^2)         W
//! ```
//!
//! with the current gradients grad_x N_a (the mechanics' pushed-forward rows,
//! grad_x N = F^-T grad_X N, or re-solved at the moved points) and the current surface
//! positions (where the laser hits) and areas. Between LME re-solves this equals the
//! total-Lagrangian form with the pulled-back conductivity K_0 = J F^-1 k F^-T on reference
//! gradients exactly (v k F^-T g_a . F^-T g_b = V g_a . J F^-1 k F^-T g_b); the updated form
//! also takes the re-solved functions, which the pulled-back one cannot.
//!
//! The capacity keeps the reference lumping `w_a = sum_p N_a(X_p) m_p` (kg): a node is a
//! material particle carrying a fixed mass, so the stored enthalpy `sum_a E_a(T_a)` never jumps
//! when the configuration changes and the energy ledger stays exact (conduction still sums to
//! zero, `sum_a grad_x N_a = 0` holds for pushed-forward and re-solved rows alike). Between
//! re-solves the pushed-forward values equal the reference ones, so this is the lumping of the
//! current functions too; a re-solve changes the values by O(h^2) and would move enthalpy
//! between nodes without a physical cause. Units: m, m^2, m^3.

use crate::kernel::discretization::Supports;
use glam::DVec3;

/// The current configuration, borrowed from whoever moves the body.
#[derive(Clone, Copy, Debug)]
pub struct Configuration<'c> {
    /// Current node positions x_a, m.
    pub node_position_m: &'c [DVec3],
    /// Current material point positions x_p, m.
    pub point_position_m: &'c [DVec3],
    /// Current point volumes v_p = J_p V_p, m^3.
    pub point_volume_m3: &'c [f64],
    /// Shape function values and current gradients grad_x N_a(x_p) at the points (1/m).
    pub point_supports: &'c Supports,
    /// Current surface point positions x_s, m.
    pub surface_position_m: &'c [DVec3],
    /// Current surface areas |a_s|, m^2 (convection and radiation act on them).
    pub surface_area_m2: &'c [f64],
    /// Current surface areas projected on the x-y plane, a_s . e_z, m^2 (the laser, shining
    /// along -z, delivers q(x, y) times this).
    pub surface_projected_area_m2: &'c [f64],
}

/// What a configuration update did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConfigurationUpdate {
    /// The point supports changed (re-solved points): the node-to-point index and the
    /// matrix pattern were rebuilt.
    pub pattern_rebuilt: bool,
    /// Wall time of the update (copies, index, conductances; the matrix is re-assembled on
    /// its next use), s.
    pub wall_s: f64,
}
