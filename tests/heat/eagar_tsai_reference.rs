//! The Eagar-Tsai integrator (`hotm::study::eagar_tsai`) against the FE peers' independent
//! integration `shared/peers/fem/et_ref.py` (tau = s^2, composite Gauss-Legendre, scipy
//! brentq): L = 186.918 um, W = 129.543 um, D = 28.980 um (printed to 1 nm), and against the
//! Rosenthal point source far from the beam.

use crate::common;
use hotm::study::eagar_tsai::EagarTsai;

fn default_inputs() -> EagarTsai {
    EagarTsai {
        power_w: 137.9,
        absorptivity: 0.2,
        radius_m: 85e-6,
        speed_m_per_s: 0.4,
        conductivity_w_per_m_k: 20.0,
        heat_capacity_j_per_kg_k: 600.0,
        density_kg_per_m3: 8440.0,
        initial_temperature_k: 293.0,
    }
}

#[test]
fn reproduces_the_peer_reference_pool() {
    let pool = default_inputs().solution().unwrap().pool(1563.0).unwrap();
    let (l, w, d) = (pool.length_m * 1e6, pool.width_m * 1e6, pool.depth_m * 1e6);
    eprintln!("Eagar-Tsai L = {l:.4} um, W = {w:.4} um, D = {d:.4} um");
    // et_ref.py prints 3 decimals: agree within 1 nm plus rounding.
    assert!((l - 186.918).abs() < 1.5e-3, "L = {l}");
    assert!((w - 129.543).abs() < 1.5e-3, "W = {w}");
    assert!((d - 28.980).abs() < 1.5e-3, "D = {d}");
}

#[test]
fn from_plan_reads_the_verification_inputs() {
    let plan = common::eagar_tsai_plan(20e-6, 0.25);
    assert_eq!(EagarTsai::from_plan(&plan).unwrap(), default_inputs());
}

#[test]
fn approaches_rosenthal_far_from_the_source() {
    // In the limit r -> 0 the Gaussian source is a point: T - T0 -> A P / (2 pi k R)
    // exp(-v (xi + R) / (2 a)) (Rosenthal 1946). With r = 0.5 um the relative correction is of
    // order 2 s^2 / (4 a t) < 1e-3 at these points.
    let inputs = EagarTsai {
        radius_m: 0.5e-6,
        ..default_inputs()
    };
    let sol = inputs.solution().unwrap();
    let a = 20.0 / (8440.0 * 600.0);
    for (xi, y, z) in [
        (-1.0e-3f64, 0.0f64, 0.0f64),
        (0.0, 0.15e-3, 0.0),
        (0.1e-3, 0.0, -0.1e-3),
        (-0.5e-3, 0.1e-3, -0.1e-3),
    ] {
        let r = (xi * xi + y * y + z * z).sqrt();
        let rosenthal = 0.2 * 137.9 / (2.0 * std::f64::consts::PI * 20.0 * r)
            * (-0.4 * (xi + r) / (2.0 * a)).exp();
        let et = sol.rise(xi, y, z);
        let rel = (et - rosenthal).abs() / rosenthal;
        eprintln!(
            "({xi:e}, {y:e}, {z:e}): ET {et:.6e} K, Rosenthal {rosenthal:.6e} K, rel {rel:.2e}"
        );
        assert!(rel < 1e-3, "relative difference {rel}");
    }
}
