//! Jacobi-preconditioned conjugate gradients for the SPD Newton tangent. The operator is a
//! closure `apply(x, y)` (y = J x); held (fixed-temperature) rows are the caller's: identity
//! rows with a zero right-hand side keep their corrections zero. Stops when `||r||_2 <= tolerance` (absolute, in the residual's units,
//! W) or after `max_iterations`. Serial and parallel paths agree bit for bit (see `parallel`).

// Negated comparisons (`!(x > 0.0)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::kernel::parallel::{self, Parallelism};

/// Scratch vectors, reused across solves (no allocation inside the time loop).
#[derive(Clone, Debug, Default)]
pub struct CgWorkspace {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

/// What a solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CgOutcome {
    pub iterations: usize,
    pub residual_norm: f64,
    pub converged: bool,
}

/// Solve `J x = b` from the initial `x`.
#[allow(clippy::too_many_arguments)]
pub fn solve<A: FnMut(&[f64], &mut [f64])>(
    par: Parallelism,
    mut apply: A,
    inverse_diagonal: &[f64],
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
    ws: &mut CgWorkspace,
) -> CgOutcome {
    let n = b.len();
    for v in [&mut ws.r, &mut ws.z, &mut ws.p, &mut ws.q] {
        v.resize(n, 0.0);
    }
    apply(x, &mut ws.q);
    {
        let q = &ws.q;
        parallel::fill(par, &mut ws.r, |i| b[i] - q[i]);
    }
    let mut r_norm = parallel::dot(par, &ws.r, &ws.r).sqrt();
    if !r_norm.is_finite() {
        return CgOutcome {
            iterations: 0,
            residual_norm: r_norm,
            converged: false,
        };
    }
    if r_norm <= tolerance {
        return CgOutcome {
            iterations: 0,
            residual_norm: r_norm,
            converged: true,
        };
    }
    {
        let r = &ws.r;
        parallel::fill(par, &mut ws.z, |i| inverse_diagonal[i] * r[i]);
    }
    ws.p.copy_from_slice(&ws.z);
    let mut rz = parallel::dot(par, &ws.r, &ws.z);
    for it in 1..=max_iterations {
        apply(&ws.p, &mut ws.q);
        let pq = parallel::dot(par, &ws.p, &ws.q);
        if !(pq > 0.0) {
            return CgOutcome {
                iterations: it,
                residual_norm: r_norm,
                converged: false,
            };
        }
        let alpha = rz / pq;
        {
            let p = &ws.p;
            axpy(par, x, alpha, p);
            let q = &ws.q;
            axpy(par, &mut ws.r, -alpha, q);
        }
        r_norm = parallel::dot(par, &ws.r, &ws.r).sqrt();
        if !r_norm.is_finite() {
            return CgOutcome {
                iterations: it,
                residual_norm: r_norm,
                converged: false,
            };
        }
        if r_norm <= tolerance {
            return CgOutcome {
                iterations: it,
                residual_norm: r_norm,
                converged: true,
            };
        }
        {
            let r = &ws.r;
            parallel::fill(par, &mut ws.z, |i| inverse_diagonal[i] * r[i]);
        }
        let rz_new = parallel::dot(par, &ws.r, &ws.z);
        let beta = rz_new / rz;
        rz = rz_new;
        {
            let z = &ws.z;
            let p = &mut ws.p;
            match par {
                Parallelism::Serial => p
                    .iter_mut()
                    .zip(z)
                    .for_each(|(pi, zi)| *pi = zi + beta * *pi),
                Parallelism::Rayon => {
                    use rayon::prelude::*;
                    p.par_iter_mut()
                        .with_min_len(2048)
                        .zip(z)
                        .for_each(|(pi, zi)| *pi = zi + beta * *pi)
                }
            }
        }
    }
    CgOutcome {
        iterations: max_iterations,
        residual_norm: r_norm,
        converged: false,
    }
}

fn axpy(par: Parallelism, y: &mut [f64], a: f64, x: &[f64]) {
    match par {
        Parallelism::Serial => y.iter_mut().zip(x).for_each(|(yi, xi)| *yi += a * xi),
        Parallelism::Rayon => {
            use rayon::prelude::*;
            y.par_iter_mut()
                .with_min_len(2048)
                .zip(x)
                .for_each(|(yi, xi)| *yi += a * xi)
        }
    }
}
