//! The Neumann two-phase Stefan problem (Carslaw & Jaeger section 11.2; equal phase
//! properties): a semi-infinite solid at T_i, its face held at T_w > T_m from t = 0, melts
//! with the front at `X(t) = 2 lambda sqrt(a t)`, lambda the root of
//! `St_l / (exp(l^2) erf(l)) - St_s / (exp(l^2) erfc(l)) = l sqrt(pi)`,
//! `St_l = c (T_w - T_m) / L`, `St_s = c (T_m - T_i) / L`. The kernel melts over a 1 K mushy
//! range around T_m (front: T = T_m); latent heat 2.9e5 J/kg, k 20, cp 600, rho 8440.

use crate::common;
use hotm::kernel::flux::erf::{erf, erfc};
use hotm::kernel::grid_fixture;
use hotm::kernel::run::{run_on, NoObserver, RunOptions};

fn neumann_lambda(st_l: f64, st_s: f64) -> f64 {
    let f = |l: f64| {
        st_l / ((l * l).exp() * erf(l))
            - st_s / ((l * l).exp() * erfc(l))
            - l * std::f64::consts::PI.sqrt()
    };
    let (mut lo, mut hi) = (1e-6, 5.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn front_error(h_m: f64, step_s: f64, theta: f64) -> (f64, f64, f64) {
    let (ti, tw, tm, latent, end) = (293.0, 2500.0, 1600.0, 2.9e5, 2e-3);
    let plan = common::stefan_plan(h_m, 1.5e-3, step_s, end, ti, tw, tm - 0.5, tm + 0.5, latent);
    let spec = grid_fixture::spec_for_plan(&plan, 1.3, 2, 2).unwrap();
    let (disc, grid) = grid_fixture::build(&spec);
    let options = RunOptions {
        theta,
        ..common::fixture_options()
    };
    let r = run_on(&plan, &disc, &grid, &options, &mut NoObserver).unwrap();
    // Front: where the nodal temperature crosses T_m along the column (x = y = 0 nodes).
    let mut column: Vec<(f64, f64)> = disc
        .nodes
        .position
        .iter()
        .zip(&r.temperature_k)
        .filter(|(x, _)| x[0] == 0.0 && x[1] == 0.0)
        .map(|(x, t)| (-x[2], *t))
        .collect();
    column.sort_by(|a, b| a.0.total_cmp(&b.0));
    let i = column
        .iter()
        .position(|&(_, t)| t < tm)
        .expect("front inside the column");
    let (z0, t0) = column[i - 1];
    let (z1, t1) = column[i];
    let front = z0 + (t0 - tm) / (t0 - t1) * (z1 - z0);
    let a = 20.0 / (8440.0 * 600.0);
    let lambda = neumann_lambda(600.0 * (tw - tm) / latent, 600.0 * (tm - ti) / latent);
    let exact = 2.0 * lambda * (a * end).sqrt();
    ((front - exact) / exact, front, r.balance_error)
}

#[test]
fn melting_front_follows_the_neumann_solution() {
    for theta in [1.0, 0.5] {
        check(theta);
    }
}

fn check(theta: f64) {
    let (coarse, f1, b1) = front_error(4e-6, 4e-6, theta);
    let (fine, f2, b2) = front_error(2e-6, 2e-6, theta);
    eprintln!("theta {theta}: front error {:+.3} % (h 4 um, front {:.2} um), {:+.3} % (h 2 um, front {:.2} um); balance {b1:.1e} {b2:.1e}", coarse * 100.0, f1 * 1e6, fine * 100.0, f2 * 1e6);
    assert!(b1.abs() < 1e-4 && b2.abs() < 1e-4);
    assert!(fine.abs() < 0.01, "front error {:.2} %", fine * 100.0);
    assert!(fine.abs() < coarse.abs(), "no convergence");
}
