//! A semi-infinite body under a constant surface flux q (Carslaw & Jaeger, Conduction of Heat
//! in Solids, 2nd ed., section 2.9): `T - T0 = (2 q sqrt(a t) / k) ierfc(z / (2 sqrt(a t)))`.
//! A 2 mm column (diffusion length at 1 ms: 0.13 mm) on the grid fixture, uniform top-hat flux
//! 5e7 W/m^2, k 20, cp 600, rho 8440. Checks the error against the analysis and its decrease
//! when spacing and step are halved, for backward Euler and Crank-Nicolson.

use crate::common;
use hotm::kernel::flux::erf::ierfc;
use hotm::kernel::grid_fixture;
use hotm::kernel::run::{run_on, NoObserver, RunOptions};

/// Max error over nodes within 0.3 mm of the top, relative to the analytic surface rise.
fn column_error(h_m: f64, step_s: f64, theta: f64) -> (f64, f64) {
    let (q, t_end) = (5e7, 1e-3);
    let plan = common::column_plan(20e-6, 2e-3, h_m, step_s, t_end, q);
    let spec = grid_fixture::spec_for_plan(&plan, 1.3, 2, 2).unwrap();
    let (disc, grid) = grid_fixture::build(&spec);
    let options = RunOptions {
        theta,
        ..common::fixture_options()
    };
    let results = run_on(&plan, &disc, &grid, &options, &mut NoObserver).unwrap();
    let (k, a) = (20.0, 20.0 / (8440.0 * 600.0));
    let scale = 2.0 * q * (a * t_end).sqrt() / k;
    let analytic = |z: f64| 293.0 + scale * ierfc(-z / (2.0 * (a * t_end).sqrt()));
    let mut worst: f64 = 0.0;
    for (x, t) in disc.nodes.position.iter().zip(&results.temperature_k) {
        if x[2] >= -0.3e-3 {
            worst = worst.max((t - analytic(x[2])).abs());
        }
    }
    let surface_rise = scale * ierfc(0.0);
    (worst / surface_rise, results.balance_error)
}

#[test]
fn constant_flux_matches_ierfc_and_converges() {
    for theta in [1.0, 0.5] {
        let (coarse, b1) = column_error(10e-6, 2e-5, theta);
        let (fine, b2) = column_error(5e-6, 1e-5, theta);
        eprintln!("theta {theta}: max error {:.3e} (h 10 um, dt 20 us), {:.3e} (h 5 um, dt 10 us), ratio {:.2}, balance {b1:.1e} {b2:.1e}", coarse, fine, coarse / fine);
        assert!(b1.abs() < 1e-6 && b2.abs() < 1e-6);
        if theta == 1.0 {
            // First order in time: the error halves.
            assert!(fine < 2.5e-3, "backward Euler error {fine}");
            assert!(coarse / fine > 2.0, "ratio {}", coarse / fine);
        } else {
            // Second order in space and time.
            assert!(fine < 6e-4, "Crank-Nicolson error {fine}");
            assert!(coarse / fine > 3.5, "ratio {}", coarse / fine);
        }
    }
}
