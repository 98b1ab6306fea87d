//! `recipes/verify/eagar-tsai.amr` run exactly as `hotm run` does (recipe -> plan -> octree/LME
//! discretization -> heat kernel) against this project's quasi-steady Eagar-Tsai integrator
//! (`hotm::study::eagar_tsai`, checked in `tests/heat/eagar_tsai_reference.rs` against the FE peers'
//! reference L = 186.918, W = 129.543, D = 28.980 um from shared/peers/fem/et_ref.py). The
//! contract: every melt-pool dimension within 3 % at the recipe's default resolution, for the
//! default inputs and for other inputs set with `--set`.

use hotm::kernel::build::{build, BuildOptions};
use hotm::kernel::run::{NoObserver, RunOptions};
use hotm::measure::simulate_on;
use hotm::study::eagar_tsai::EagarTsai;
use hotm::{FsWorld, Override};

/// Relative errors (L, W, D) of the recipe run with `sets` against Eagar-Tsai.
fn errors(sets: &[&str]) -> [f64; 3] {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let compiled = hotm::compile_file(
        &FsWorld::default(),
        "recipes/verify/eagar-tsai.amr",
        &overrides,
        None,
    )
    .unwrap();
    let plan = compiled.plan.expect("the verification recipe compiles");
    let reference = EagarTsai::from_plan(&plan)
        .unwrap()
        .solution()
        .unwrap()
        .pool(1563.0)
        .unwrap();
    let (disc, shapes) = build(&plan, &BuildOptions::for_plan(&plan)).unwrap();
    let simulation = simulate_on(
        &plan,
        &disc,
        &shapes,
        &RunOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let results = &simulation.results;
    assert!(
        results.balance_error.abs() < 1e-4,
        "balance {}",
        results.balance_error
    );
    let pool = simulation.melt_pool.expect("pool measured");
    // The tracker keeps where it measured the length: the same length and time as the pool,
    // between its rear and front, with the hottest point inside.
    let centreline = simulation.centreline.as_ref().expect("centreline kept");
    assert_eq!(centreline.length_m, pool.length_m);
    assert_eq!(
        centreline.front_s_m - centreline.rear_s_m,
        centreline.length_m
    );
    assert!(centreline.rear_s_m <= centreline.hottest_s_m);
    assert!(centreline.hottest_s_m <= centreline.front_s_m);
    assert_eq!(centreline.time_s, pool.length_time_s);
    let e = [
        pool.length_m / reference.length_m - 1.0,
        pool.width_m / reference.width_m - 1.0,
        pool.depth_m / reference.depth_m - 1.0,
    ];
    eprintln!(
        "{sets:?}: L {:.2} W {:.2} D {:.2} um vs {:.2} {:.2} {:.2}: {:+.2} {:+.2} {:+.2} %",
        pool.length_m * 1e6,
        pool.width_m * 1e6,
        pool.depth_m * 1e6,
        reference.length_m * 1e6,
        reference.width_m * 1e6,
        reference.depth_m * 1e6,
        e[0] * 100.0,
        e[1] * 100.0,
        e[2] * 100.0
    );
    e
}

fn assert_within_3_percent(sets: &[&str]) {
    let e = errors(sets);
    for (name, x) in ["length", "width", "depth"].iter().zip(e) {
        assert!(
            x.abs() < 0.03,
            "{sets:?}: {name} off by {:+.2} %",
            x * 100.0
        );
    }
}

#[test]
fn default_inputs() {
    assert_within_3_percent(&[]);
}

#[test]
fn faster_and_stronger_smaller_spot() {
    assert_within_3_percent(&["power=200W", "speed=0.8m/s", "radius=60um"]);
}

#[test]
fn case_c_like_fast_scan() {
    assert_within_3_percent(&["power=250W", "speed=1.2m/s"]);
}

#[test]
fn other_spot_and_absorptivity() {
    assert_within_3_percent(&[
        "power=180W",
        "speed=0.6m/s",
        "radius=70um",
        "absorptivity=0.3",
    ]);
}

/// A slow scan with a large spot and low conductivity (a shallow pool, D = 26.6 um): it missed
/// the length by 3.1 % while the finest spacing was radius / 4.25 with 0.6 radii of travel per
/// step; with radius / 6 and the step following h it is within 0.2 %.
#[test]
fn slow_scan_large_spot_low_conductivity() {
    assert_within_3_percent(&[
        "power=100W",
        "speed=0.25m/s",
        "radius=100um",
        "conductivity=15W/(m K)",
    ]);
}

#[test]
fn other_properties() {
    assert_within_3_percent(&[
        "conductivity=30W/(m K)",
        "heat_capacity=500J/(kg K)",
        "density=7800kg/m^3",
    ]);
}
