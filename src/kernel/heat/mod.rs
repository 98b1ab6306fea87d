//! Implicit heat conduction on the discretised body (docs/method.md section 4; paper eqs 4,
//! 6-7, 13, 17-18): the enthalpy residual per node
//!
//! ```text
//! R_a = (E_a(T_a) - E_a(T_a^n)) / dt + theta F_a(T) + (1 - theta) F_a(T^n) - Q_a / dt
//! E_a(T) = sum_p N_a(x_p) m_p H_p(T)            lumped enthalpy of node a, J
//! F_a(T) = sum_p v_p k(T_p) grad N_a(x_p) . grad T(x_p)
//!        + sum_s N_a(x_s) A_s [h_c (T_s - T_amb) + eps sigma (T_s^4 - T_amb^4)]   W
//! Q_a    = laser energy deposited on node a over the step (flux::gaussian_laser), J
//! ```
//!
//! `theta = 1` is backward Euler (the HOTM paper's choice); `theta = 1/2` is Crank-Nicolson (the
//! default, `RunOptions::theta`). Both keep the energy ledger exact: summing R over nodes, the
//! conduction term vanishes (`sum_a grad N_a = 0`) and what remains is stored = absorbed - lost,
//! for any dt. Newton uses the tangent `diag(dE/dT)/dt + theta (K + S)` (dk/dT dropped, so it is
//! SPD) and updates in enthalpy space, falling back to temperature updates with a secant capacity
//! when Newton stalls across the latent-heat kink (`newton`); each linear solve is Jacobi
//! preconditioned conjugate gradients with a rayon-parallel path and a serial reference path that
//! give bit-identical results (fixed-chunk reductions).
//!
//! With mechanics (two-way coupling, `configuration`), `HeatSolver::update_configuration`
//! moves the body between steps: current volumes, gradients and surface areas, the reference
//! lumped capacity.

pub mod capacity;
pub mod cg;
pub mod conduction;
pub mod configuration;
pub mod index;
pub mod losses;
pub mod newton;
