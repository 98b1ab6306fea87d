//! Studies on top of the kernel: analytic references (Eagar-Tsai), convergence of error
//! against run time, and sweeps (`sweep`: process maps over varied `let`s).

pub mod convergence;
pub mod eagar_tsai;
pub mod sweep;
