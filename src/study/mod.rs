//! Studies on top of the kernel: analytic references (Eagar-Tsai), convergence of error
//! against run time, and sweeps.

pub mod convergence;
pub mod eagar_tsai;
