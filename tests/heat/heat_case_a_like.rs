//! Behaviour and cost on an AM-Bench case A-like track with latent heat and k(T)
//! (`common::case_a_like_plan`): the pool against a small-step backward-Euler reference,
//! for backward Euler and Crank-Nicolson at the default travel rule, with wall times, counts
//! and the ledger. The default run is a reduced one (coarse); `HOTM_LONG=1` prints the table.

use crate::common;
use hotm::kernel::run::{run, RunOptions};
use hotm::measure::peaks::PeakSampling;
use hotm::measure::{Simulation, Trackers};

fn run_case(h_m: f64, travel_radii: f64, theta: f64, peak: PeakSampling) -> (Simulation, f64) {
    let plan = common::case_a_like_plan(h_m, travel_radii);
    let options = RunOptions {
        theta,
        ..common::fixture_options()
    };
    let start = std::time::Instant::now();
    let mut trackers = Trackers::for_plan(&plan, &options, peak);
    let results = run(&plan, &options, &mut trackers).expect("run succeeds");
    let r = trackers.finish(results).expect("finite peaks");
    let wall = start.elapsed().as_secs_f64();
    let p = r.melt_pool.unwrap();
    eprintln!(
        "h {:4.1} um travel {:.3} r theta {:.2} {:?}: L {:6.1} W {:6.1} D {:5.1} um, cooling {:.3e} K/s, peak {:.0} K | {} nodes {} steps ({} rejected) {} Newton {} CG | wall {:.2} s ({:.2} us/node/step) | balance {:.1e}",
        h_m * 1e6, travel_radii, theta, peak, p.length_m * 1e6, p.width_m * 1e6, p.depth_m * 1e6,
        r.cooling_rate_k_per_s.unwrap_or(f64::NAN), r.peak_temperature_k,
        r.results.counts.nodes, r.results.counts.steps, r.results.counts.rejected_steps, r.results.counts.newton_iterations, r.results.counts.cg_iterations,
        wall, wall / (r.results.counts.nodes * r.results.counts.steps) as f64 * 1e6, r.results.balance_error
    );
    (r, wall)
}

#[test]
fn case_a_like_track_melts_and_balances() {
    let (r, _) = run_case(40e-6, 0.5, 0.5, PeakSampling::Quadratic);
    let p = r.melt_pool.unwrap();
    assert!(
        r.results.balance_error.abs() < 1e-4,
        "balance {}",
        r.results.balance_error
    );
    assert!(p.length_m > 0.0 && p.width_m > 0.0 && p.depth_m > 0.0);
    assert!(
        r.peak_temperature_k > 1623.0 && r.peak_temperature_k.is_finite(),
        "peak {}",
        r.peak_temperature_k
    );
    assert!(r.cooling_rate_k_per_s.is_some_and(|c| c > 0.0));
}

#[test]
fn case_a_like_time_scheme_table() {
    if std::env::var("HOTM_LONG").is_err() {
        return;
    }
    let h = std::env::var("HOTM_H_UM")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap_or(15.0)
        * 1e-6;
    run_case(h, 0.05, 1.0, PeakSampling::Quadratic);
    for (travel, theta) in [(0.25, 1.0), (0.5, 1.0), (0.25, 0.5), (0.5, 0.5), (1.0, 0.5)] {
        run_case(h, travel, theta, PeakSampling::Quadratic);
    }
}
