//! The rayon path against the serial reference path (bit-identical: fixed-chunk reductions),
//! and the assembled CSR conduction operator against the matrix-free one, on the lossy scene
//! (latent heat, k(T), convection, radiation, fixed face) and the Eagar-Tsai scene.

use crate::common;
use hotm::kernel::heat::conduction::ConductionMode;
use hotm::kernel::heat::newton::ConductivityUpdate;
use hotm::kernel::parallel::Parallelism;
use hotm::kernel::run::{run, NoObserver, RunOptions, RunResults};

fn run_with(
    plan: &hotm::plan::Plan,
    parallelism: Parallelism,
    conduction: ConductionMode,
    threads: Option<usize>,
) -> RunResults {
    let mut options = RunOptions {
        parallelism,
        conduction,
        threads,
        ..common::fixture_options()
    };
    options.newton.conductivity = ConductivityUpdate::Predicted;
    run(plan, &options, &mut NoObserver).unwrap()
}

#[test]
fn parallel_path_is_bit_identical_to_serial() {
    let mut plan = common::lossy_plan(40e-6);
    plan.time.end_s *= 0.5;
    let serial = run_with(&plan, Parallelism::Serial, ConductionMode::Auto, None);
    let parallel = run_with(&plan, Parallelism::Rayon, ConductionMode::Auto, Some(2));
    assert!(serial.counts.steps > 10);
    assert_eq!(serial.counts, parallel.counts);
    assert_eq!(serial.temperature_k, parallel.temperature_k);
    assert_eq!(serial.energy, parallel.energy);
}

#[test]
fn assembled_and_matrix_free_conduction_agree() {
    let mut plan = common::lossy_plan(40e-6);
    plan.time.end_s *= 0.5;
    let free = run_with(&plan, Parallelism::Rayon, ConductionMode::MatrixFree, None);
    let assembled = run_with(&plan, Parallelism::Rayon, ConductionMode::Assembled, None);
    assert!(assembled.counts.matrix_entries > 0 && free.counts.matrix_entries == 0);
    let worst = free
        .temperature_k
        .iter()
        .zip(&assembled.temperature_k)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // Same equations, different summation order: agreement to the Newton tolerance.
    assert!(worst < 1e-4, "max difference {worst} K");
    assert_eq!(free.counts.steps, assembled.counts.steps);
}

/// Cost of the conduction modes (matrix-free vs assembled CSR, 1 and 2 threads) on the Q1
/// fixture at h = 20 um; `HOTM_LONG=1`. Columns: mode, threads, nodes, steps, CG iterations,
/// wall s, us per node per step, stored entries per node.
#[test]
fn conduction_mode_cost_table() {
    if std::env::var("HOTM_LONG").is_err() {
        return;
    }
    use hotm::kernel::grid_fixture;
    use hotm::kernel::run::run_on;
    let plan = common::eagar_tsai_plan(20e-6, 0.5);
    let spec = grid_fixture::spec_for_plan(&plan, 1.3, 2, 2).unwrap();
    let (disc, grid) = grid_fixture::build(&spec);
    for (mode, par, threads) in [
        (ConductionMode::MatrixFree, Parallelism::Serial, 1),
        (ConductionMode::Assembled, Parallelism::Serial, 1),
        (ConductionMode::MatrixFree, Parallelism::Rayon, 2),
        (ConductionMode::Assembled, Parallelism::Rayon, 2),
    ] {
        let options = RunOptions {
            conduction: mode,
            parallelism: par,
            threads: Some(threads),
            ..common::fixture_options()
        };
        let start = std::time::Instant::now();
        let r = run_on(&plan, &disc, &grid, &options, &mut NoObserver).unwrap();
        let wall = start.elapsed().as_secs_f64();
        eprintln!(
            "| {mode:?} | {par:?} {threads} | {} | {} | {} | {:.2} | {:.2} | {:.1} |",
            r.counts.nodes,
            r.counts.steps,
            r.counts.cg_iterations,
            wall,
            r.timings.steps_s / (r.counts.nodes * r.counts.steps) as f64 * 1e6,
            r.counts.matrix_entries as f64 / r.counts.nodes as f64,
        );
    }
}
