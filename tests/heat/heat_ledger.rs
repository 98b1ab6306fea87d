//! The energy ledger closes (`absorbed = stored + convected + radiated + fixed faces`) to the
//! Newton tolerance on a scene with every flux, latent heat and temperature-dependent
//! properties, for backward Euler and Crank-Nicolson; the laser deposits exactly A P t times
//! the fraction of the beam on the body (half on a symmetric half domain, reported doubled;
//! less when the beam runs off an edge).

use crate::common;
use hotm::kernel::flux::erf::erf;
use hotm::kernel::parallel::Parallelism;
use hotm::kernel::run::{run, NoObserver, RunOptions};
use hotm::measure::simulate;

#[test]
fn ledger_balances_with_every_flux() {
    let plan = common::lossy_plan(20e-6);
    for theta in [1.0, 0.5] {
        let parallelism = if std::env::var_os("HOTM_SERIAL").is_some() {
            Parallelism::Serial
        } else {
            Parallelism::Rayon
        };
        let options = RunOptions {
            theta,
            parallelism,
            ..common::fixture_options()
        };
        let start = std::time::Instant::now();
        let simulation = simulate(&plan, &options, &mut NoObserver).unwrap();
        let r = &simulation.results;
        eprintln!(
            "wall {:.3} s, {} nodes",
            start.elapsed().as_secs_f64(),
            r.counts.nodes
        );
        let e = r.energy;
        eprintln!(
            "theta {theta}: absorbed {:.5e} stored {:.5e} convected {:.3e} radiated {:.3e} fixed {:.3e} J, balance {:.2e}, steps {} rejected {}, peak {:.0} K",
            e.absorbed_j, e.stored_j, e.convected_j, e.radiated_j, e.fixed_faces_j, r.balance_error, r.counts.steps, r.counts.rejected_steps, simulation.peak_temperature_k
        );
        assert!(r.balance_error.abs() < 1e-6, "balance {}", r.balance_error);
        assert!(e.convected_j > 0.0 && e.radiated_j > 0.0 && e.fixed_faces_j > 0.0);
        assert!(simulation.peak_temperature_k > 1623.0, "the scene melts");
        // Deposited: the beam runs from x = 0.1 mm to 0.8 mm, the face ends at 0.6 mm; it is
        // centred in y on a 0.4 mm wide face. Exact fraction integrated along the path.
        let (a, p, radius, v) = (0.4, 100.0, 50e-6, 0.8);
        let s = std::f64::consts::SQRT_2 / radius;
        let fy = erf(s * 0.2e-3);
        let n = 20000;
        let mut expected = 0.0;
        for i in 0..n {
            let x = 0.1e-3 + (i as f64 + 0.5) * 0.7e-3 / n as f64;
            let fx = 0.5 * (erf(s * (0.6e-3 - x)) - erf(s * (0.0 - x)));
            expected += a * p * fx * fy * (0.7e-3 / v) / n as f64;
        }
        // Each sub-sample deposits exactly A P dt f(x_mid); over the path that is the midpoint
        // rule of the exact fraction, with sub-samples of <= 0.1 r of travel: relative error
        // ~ (0.1)^2 / 24 near the edge, far less overall.
        let rel = (e.absorbed_j - expected).abs() / expected;
        eprintln!(
            "deposited {} J, exact path integral {} J, relative difference {rel:.2e}",
            e.absorbed_j, expected
        );
        assert!(
            rel < 1e-4,
            "deposited {} J, expected {} J",
            e.absorbed_j,
            expected
        );
        assert!((e.beam_absorbed_nominal_j - a * p * 0.7e-3 / v).abs() < 1e-12);
    }
}

#[test]
fn symmetric_half_domain_reports_full_body_energy() {
    let plan = common::eagar_tsai_plan(40e-6, 0.5);
    let r = run(&plan, &common::fixture_options(), &mut NoObserver).unwrap();
    // The beam stays 0.4 mm from the x ends (erf(s 0.4 mm) = 1 - 1e-30) and on y = 0: the half
    // domain takes half of A P t; reported doubled.
    let nominal = 0.2 * 137.9 * 1.5e-3 / 0.4;
    assert!(
        (r.energy.absorbed_j - nominal).abs() < 1e-9 * nominal,
        "{} vs {}",
        r.energy.absorbed_j,
        nominal
    );
    assert!(r.balance_error.abs() < 1e-6);
}

#[test]
fn operators_left_out_of_the_plan_do_not_run() {
    let mut plan = common::lossy_plan(40e-6);
    plan.time.end_s *= 0.5;
    plan.physics.on = vec![
        hotm::plan::Operator::Conduction,
        hotm::plan::Operator::Laser,
    ];
    let r = run(&plan, &common::fixture_options(), &mut NoObserver).unwrap();
    assert_eq!(r.energy.convected_j, 0.0);
    assert_eq!(r.energy.radiated_j, 0.0);
    assert!(r.balance_error.abs() < 1e-6);
    plan.physics.on = vec![hotm::plan::Operator::Conduction];
    let r = simulate(&plan, &common::fixture_options(), &mut NoObserver).unwrap();
    assert_eq!(r.results.energy.absorbed_j, 0.0);
    assert!(r.peak_temperature_k <= 293.0 + 1e-9);
}
