//! The heat kernel on the grid fixture against the quasi-steady Eagar-Tsai solution
//! (`hotm::study::eagar_tsai`, itself checked against the FE peers' reference
//! L = 186.918, W = 129.543, D = 28.980 um): the verification scene of `shared/peers/fem`
//! (half domain with symmetry, adiabatic faces, band 0.1 mm around the track, growth 1.3 to
//! 120 um). Length from the instantaneous field at the end of the scan, width and depth from
//! the peak temperatures of the interpolated field on the section at 75 % of the track.
//! `HOTM_LONG=1` prints the convergence table; `HOTM_CASE=...` runs chosen cases.
//!
//! Measured 2026-12-14 (Q1 fixture, default options: Crank-Nicolson, assembled CSR, rayon on
//! 2 cores shared with other jobs, load average 5-8, so wall times are pessimistic by up to
//! 2x; run() wall time, discretization included), spacing and step refined together:
//!
//! | h [um] | travel/step [r] | nodes | steps | err L % | err W % | err D % | max % | order | wall [s] |
//! |---|---|---|---|---|---|---|---|---|---|
//! | 40 | 1.000 | 4212 | 18 | +5.18 | +0.31 | -4.53 | 5.18 | - | 0.17 |
//! | 28 | 0.700 | 7920 | 26 | -1.30 | -0.46 | -1.90 | 1.90 | 2.81 | 0.22 |
//! | 20 | 0.500 | 15288 | 36 | -0.21 | +1.12 | +0.63 | 1.12 | 1.56 | 0.55 |
//! | 14 | 0.350 | 32640 | 51 | -0.08 | +0.67 | -0.59 | 0.67 | 1.44 | 2.13 |
//! | 10 | 0.250 | 71060 | 71 | -0.06 | +0.09 | -0.23 | 0.23 | 3.20 | 6.40 |
//! | 7 | 0.175 | 157200 | 101 | -0.14 | +0.10 | +0.08 | 0.14 | 1.40 | 31.03 |
//!
//! Backward Euler (theta = 1) at the same spacing needs far smaller steps: h = 20 um gives
//! D -12.8 / -7.7 / -4.0 % at 0.5 / 0.25 / 0.1 r per step, h = 10 um at 0.25 r D -6.7 %.
//! Every run's energy balance error was below 1e-10.

use crate::common;
use hotm::kernel::heat::conduction::ConductionMode;
use hotm::kernel::parallel::Parallelism;
use hotm::kernel::run::{NoObserver, RunOptions};
use hotm::measure::simulate;
use hotm::study::eagar_tsai::EagarTsai;

struct Row {
    h_um: f64,
    errors: [f64; 3],
    wall_s: f64,
    steps: usize,
    nodes: usize,
    balance: f64,
}

fn run_case(h_m: f64, travel_radii: f64, theta: f64) -> Row {
    run_case_with(
        h_m,
        travel_radii,
        RunOptions {
            theta,
            ..common::fixture_options()
        },
    )
}

fn run_case_with(h_m: f64, travel_radii: f64, options: RunOptions) -> Row {
    run_plan(common::eagar_tsai_plan(h_m, travel_radii), options)
}

fn run_plan(plan: hotm::plan::Plan, options: RunOptions) -> Row {
    let theta = options.theta;
    let (h_m, travel_radii) = (
        plan.resolution.finest_m,
        plan.time.max_travel_per_step_radii,
    );
    let reference = EagarTsai::from_plan(&plan)
        .unwrap()
        .solution()
        .unwrap()
        .pool(1563.0)
        .unwrap();
    let options = RunOptions {
        theta,
        ..common::fixture_options()
    };
    let start = std::time::Instant::now();
    let simulation = simulate(&plan, &options, &mut NoObserver).expect("run succeeds");
    let wall_s = start.elapsed().as_secs_f64();
    let pool = simulation.melt_pool.expect("pool measured");
    let results = &simulation.results;
    let errors = [
        pool.length_m / reference.length_m - 1.0,
        pool.width_m / reference.width_m - 1.0,
        pool.depth_m / reference.depth_m - 1.0,
    ];
    eprintln!(
        "h {:5.1} um travel {:.2} r theta {:.2}: L {:7.2} W {:7.2} D {:6.2} um | err {:+6.2} {:+6.2} {:+6.2} % | {} steps, {} nodes, {} CG it, wall {:.3} s (steps {:.3} s), balance {:.1e}, deposited {:.6e} J nominal {:.6e} J",
        h_m * 1e6,
        travel_radii,
        theta,
        pool.length_m * 1e6,
        pool.width_m * 1e6,
        pool.depth_m * 1e6,
        errors[0] * 100.0,
        errors[1] * 100.0,
        errors[2] * 100.0,
        results.counts.steps,
        results.counts.nodes,
        results.counts.cg_iterations,
        wall_s,
        results.timings.steps_s,
        results.balance_error,
        results.energy.absorbed_j,
        results.energy.beam_absorbed_nominal_j,
    );
    Row {
        h_um: h_m * 1e6,
        errors,
        wall_s,
        steps: results.counts.steps,
        nodes: results.counts.nodes,
        balance: results.balance_error,
    }
}

#[test]
fn eagar_tsai_pool_within_three_percent_at_modest_resolution() {
    // Default options (Crank-Nicolson), h = 20 um in the band, 0.5 spot radii per step.
    let row = run_case_with(20e-6, 0.5, common::fixture_options());
    for (name, e) in ["length", "width", "depth"].iter().zip(row.errors) {
        assert!(e.abs() < 0.03, "{name} error {:.2} %", e * 100.0);
    }
    assert!(row.balance.abs() < 1e-4, "balance error {}", row.balance);
}

#[test]
fn cooling_rate_matches_eagar_tsai() {
    // Paper eq 24 on the surface centreline, 1563 K -> 1273 K, from the kernel's field at the
    // end of the scan against the same construction on the Eagar-Tsai solution.
    let plan = common::eagar_tsai_plan(20e-6, 0.5);
    let reference = EagarTsai::from_plan(&plan)
        .unwrap()
        .solution()
        .unwrap()
        .cooling_rate(1563.0, 1273.0)
        .unwrap();
    let r = simulate(&plan, &common::fixture_options(), &mut NoObserver).unwrap();
    let rate = r.cooling_rate_k_per_s.expect("cooling rate measured");
    let rel = rate / reference - 1.0;
    eprintln!(
        "cooling rate {rate:.4e} K/s, Eagar-Tsai {reference:.4e} K/s, error {:+.2} %",
        rel * 100.0
    );
    assert!(rel.abs() < 0.03, "cooling rate error {:.2} %", rel * 100.0);
}

/// Other inputs (power, speed, spot, properties), spacing r/4 and 0.5 r of travel per step,
/// default options: each dimension within 3 % of its own Eagar-Tsai reference.
#[test]
fn eagar_tsai_other_inputs_within_three_percent() {
    // (power W, speed m/s, radius m, k W/(m K), cp J/(kg K))
    let sets = [
        (200.0, 0.8, 60e-6, 20.0, 600.0),
        (100.0, 0.25, 100e-6, 15.0, 600.0),
        (137.9, 0.4, 85e-6, 30.0, 500.0),
    ];
    for (power, speed, radius, k, cp) in sets {
        let mut plan = common::eagar_tsai_plan(radius / 4.0, 0.5);
        plan.laser.radius_m = radius;
        plan.laser.power_w = power;
        plan.scan = common::track([0.0, 0.0, 0.0], [1.5e-3, 0.0, 0.0], speed, power);
        plan.time.end_s = plan.scan.end_s;
        let m = &mut plan.materials[0];
        for phase in [&mut m.solid, &mut m.liquid] {
            phase.conductivity_w_per_m_k = hotm::plan::Table::constant(k);
            phase.heat_capacity_j_per_kg_k = hotm::plan::Table::constant(cp);
        }
        let row = run_plan(plan, common::fixture_options());
        for (name, e) in ["length", "width", "depth"].iter().zip(row.errors) {
            assert!(
                e.abs() < 0.03,
                "P {power} v {speed} r {radius} k {k} cp {cp}: {name} error {:.2} %",
                e * 100.0
            );
        }
        assert!(row.balance.abs() < 1e-4);
    }
}

/// `HOTM_CASE="h_um,travel_radii,theta[,parallel 0|1[,conduction 0 auto|1 matrix-free|2 assembled]]"`
/// (cases separated by `;`) runs each case and prints its line.
#[test]
fn eagar_tsai_single_case_from_env() {
    let Ok(case) = std::env::var("HOTM_CASE") else {
        return;
    };
    for c in case.split(';') {
        let v: Vec<f64> = c
            .split(',')
            .map(|x| x.trim().parse().expect("number"))
            .collect();
        let mut options = RunOptions {
            theta: v[2],
            ..common::fixture_options()
        };
        if v.len() > 3 {
            options.parallelism = if v[3] == 0.0 {
                Parallelism::Serial
            } else {
                Parallelism::Rayon
            };
        }
        if v.len() > 4 {
            options.conduction = match v[4] as i32 {
                1 => ConductionMode::MatrixFree,
                2 => ConductionMode::Assembled,
                _ => ConductionMode::Auto,
            };
        }
        if v.len() > 5 {
            options.threads = Some(v[5] as usize);
        }
        run_case_with(v[0] * 1e-6, v[1], options);
    }
}

/// Spacing and step refined together (travel per step 0.5 r at h = 20 um, proportional to h),
/// default options (Crank-Nicolson); errors against the Eagar-Tsai reference, observed order
/// of the largest error between successive levels.
#[test]
fn eagar_tsai_convergence_table() {
    if std::env::var("HOTM_LONG").is_err() {
        return;
    }
    let mut rows = Vec::new();
    for h_um in [40.0, 28.0, 20.0, 14.0, 10.0, 7.0] {
        rows.push(run_case(h_um * 1e-6, 0.5 * h_um / 20.0, 0.5));
    }
    eprintln!("| h [um] | travel/step [r] | nodes | steps | err L % | err W % | err D % | max % | order | wall [s] | balance |");
    eprintln!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (i, r) in rows.iter().enumerate() {
        let max = r.errors.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        let order = if i > 0 {
            let prev = &rows[i - 1];
            let pmax = prev.errors.iter().fold(0.0f64, |m, e| m.max(e.abs()));
            format!("{:.2}", (pmax / max).ln() / (prev.h_um / r.h_um).ln())
        } else {
            "-".into()
        };
        eprintln!(
            "| {:.0} | {:.3} | {} | {} | {:+.2} | {:+.2} | {:+.2} | {:.2} | {} | {:.2} | {:.1e} |",
            r.h_um,
            0.5 * r.h_um / 20.0,
            r.nodes,
            r.steps,
            r.errors[0] * 100.0,
            r.errors[1] * 100.0,
            r.errors[2] * 100.0,
            max * 100.0,
            order,
            r.wall_s,
            r.balance
        );
    }
}
