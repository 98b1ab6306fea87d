//! The kernel's one `Parallelism` choice (set in `run::RunOptions`, used by the build, the LME
//! correction, heat and mechanics alike) and the serial and rayon-parallel loops over nodes
//! and points with deterministic reductions: sums are taken over fixed chunks, then the chunk
//! sums in order, so the serial reference path and the parallel path give bit-identical
//! results on any thread count.

use rayon::prelude::*;

/// How the kernels run their loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Parallelism {
    /// Plain loops on the calling thread: the reference path.
    Serial,
    /// Rayon data parallelism on the current pool.
    #[default]
    Rayon,
}

/// Reduction chunk length (fixed, so results do not depend on the thread count).
pub const CHUNK: usize = 4096;

/// Fill `out[i] = f(i)`.
pub fn fill<F: Fn(usize) -> f64 + Sync>(par: Parallelism, out: &mut [f64], f: F) {
    match par {
        Parallelism::Serial => out.iter_mut().enumerate().for_each(|(i, o)| *o = f(i)),
        Parallelism::Rayon => out
            .par_iter_mut()
            .with_min_len(512)
            .enumerate()
            .for_each(|(i, o)| *o = f(i)),
    }
}

/// Fill `out[i] = f(i)` for any element type.
pub fn fill_with<T: Send, F: Fn(usize) -> T + Sync>(par: Parallelism, out: &mut [T], f: F) {
    match par {
        Parallelism::Serial => out.iter_mut().enumerate().for_each(|(i, o)| *o = f(i)),
        Parallelism::Rayon => out
            .par_iter_mut()
            .with_min_len(512)
            .enumerate()
            .for_each(|(i, o)| *o = f(i)),
    }
}

/// Deterministic sum of `f(i)` for i in 0..n.
pub fn sum<F: Fn(usize) -> f64 + Sync>(par: Parallelism, n: usize, f: F) -> f64 {
    let n_chunks = n.div_ceil(CHUNK);
    let chunk_sum = |c: usize| {
        let mut s = 0.0;
        for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
            s += f(i);
        }
        s
    };
    match par {
        Parallelism::Serial => (0..n_chunks).map(chunk_sum).fold(0.0, |a, b| a + b),
        Parallelism::Rayon => {
            let sums: Vec<f64> = (0..n_chunks).into_par_iter().map(chunk_sum).collect();
            sums.into_iter().fold(0.0, |a, b| a + b)
        }
    }
}

/// Deterministic maximum of `f(i)` (NaN propagates as NaN).
pub fn max<F: Fn(usize) -> f64 + Sync>(par: Parallelism, n: usize, f: F) -> f64 {
    let pick = |a: f64, b: f64| {
        if a.is_nan() || b.is_nan() {
            f64::NAN
        } else {
            a.max(b)
        }
    };
    match par {
        Parallelism::Serial => (0..n).map(&f).fold(f64::NEG_INFINITY, pick),
        Parallelism::Rayon => (0..n)
            .into_par_iter()
            .with_min_len(1024)
            .map(&f)
            .reduce(|| f64::NEG_INFINITY, pick),
    }
}

/// Dot product.
pub fn dot(par: Parallelism, a: &[f64], b: &[f64]) -> f64 {
    sum(par, a.len(), |i| a[i] * b[i])
}

/// Replace `out[i]` by `f(i, out[i])`.
pub fn update<F: Fn(usize, f64) -> f64 + Sync>(par: Parallelism, out: &mut [f64], f: F) {
    match par {
        Parallelism::Serial => out.iter_mut().enumerate().for_each(|(i, o)| *o = f(i, *o)),
        Parallelism::Rayon => out
            .par_iter_mut()
            .with_min_len(512)
            .enumerate()
            .for_each(|(i, o)| *o = f(i, *o)),
    }
}

/// Fill two arrays at once: `(a[i], b[i]) = f(i)`.
pub fn fill_pair<F: Fn(usize) -> (f64, f64) + Sync>(
    par: Parallelism,
    a: &mut [f64],
    b: &mut [f64],
    f: F,
) {
    match par {
        Parallelism::Serial => a
            .iter_mut()
            .zip(b.iter_mut())
            .enumerate()
            .for_each(|(i, (x, y))| (*x, *y) = f(i)),
        Parallelism::Rayon => a
            .par_iter_mut()
            .zip(b.par_iter_mut())
            .with_min_len(512)
            .enumerate()
            .for_each(|(i, (x, y))| (*x, *y) = f(i)),
    }
}
