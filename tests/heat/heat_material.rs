//! Phase-aware enthalpy (`kernel::material`): H is the integral of the apparent capacity
//! dH/dT (checked by independent fine trapezoid quadrature and central differences), the
//! latent heat appears in full across the mushy range, properties blend smoothly, and bad
//! tables are rejected with an error rather than a panic.

use crate::common;
use hotm::kernel::material::ThermalMaterial;
use hotm::plan::Table;

fn in625_like() -> hotm::plan::Material {
    let mut m = common::constant_material(10.0, 400.0, 8440.0, 1563.0, 1623.0, 2.9e5);
    m.solid.heat_capacity_j_per_kg_k = Table {
        temperatures_k: vec![300.0, 800.0, 1400.0],
        values: vec![410.0, 520.0, 620.0],
    };
    m.solid.conductivity_w_per_m_k = Table {
        temperatures_k: vec![300.0, 1400.0],
        values: vec![9.8, 25.0],
    };
    m.liquid.heat_capacity_j_per_kg_k = Table::constant(730.0);
    m.liquid.conductivity_w_per_m_k = Table::constant(30.0);
    m.boiling_k = Some(3000.0);
    let mut gas = m.liquid.clone();
    gas.heat_capacity_j_per_kg_k = Table::constant(900.0);
    m.gas = Some(gas);
    m
}

#[test]
fn enthalpy_is_the_integral_of_its_derivative() {
    let mat = ThermalMaterial::new(&in625_like(), 293.0).unwrap();
    // Independent: trapezoid rule on dH/dT from 200 K to T with 1e-3 K steps.
    let mut t = 200.0;
    let mut integral = mat.enthalpy(200.0).0;
    let dt = 1e-3;
    let mut checked = 0;
    while t < 3500.0 {
        let (_, d0) = mat.enthalpy(t);
        let (_, d1) = mat.enthalpy(t + dt);
        integral += 0.5 * dt * (d0 + d1);
        t += dt;
        if (t.round() - t).abs() < 0.5 * dt && (t.round() as i64) % 50 == 0 {
            let h = mat.enthalpy(t).0;
            assert!(
                (h - integral).abs() <= 1e-6 * h.abs(),
                "H({t}) = {h}, integral {integral}"
            );
            checked += 1;
        }
    }
    assert!(checked > 50);
}

#[test]
fn tangent_matches_central_differences() {
    let mat = ThermalMaterial::new(&in625_like(), 293.0).unwrap();
    for &t in &[
        250.0, 600.0, 1000.0, 1570.0, 1593.0, 1610.0, 2000.0, 2999.0, 3100.0,
    ] {
        let e = 1e-4;
        let fd = (mat.enthalpy(t + e).0 - mat.enthalpy(t - e).0) / (2.0 * e);
        let (_, d) = mat.enthalpy(t);
        assert!(
            (fd - d).abs() <= 1e-5 * d,
            "T {t}: dH/dT {d}, central difference {fd}"
        );
    }
}

#[test]
fn latent_heat_appears_in_full_over_the_mushy_range() {
    let with = ThermalMaterial::new(&in625_like(), 293.0).unwrap();
    let mut plain = in625_like();
    plain.latent_heat_fusion_j_per_kg = 0.0;
    let without = ThermalMaterial::new(&plain, 293.0).unwrap();
    let jump = |m: &ThermalMaterial| m.enthalpy(1700.0).0 - m.enthalpy(1500.0).0;
    assert!((jump(&with) - jump(&without) - 2.9e5).abs() < 1e-6);
    // alpha is 0 at the solidus, 1/2 at the midpoint, 1 at the liquidus.
    assert_eq!(with.melt_fraction(1563.0).0, 0.0);
    assert!((with.melt_fraction(1593.0).0 - 0.5).abs() < 1e-15);
    assert_eq!(with.melt_fraction(1623.0).0, 1.0);
    // Conductivity blends from solid to liquid.
    assert!((with.conductivity(1500.0) - 25.0).abs() < 1e-12);
    assert!((with.conductivity(1593.0) - 27.5).abs() < 1e-12);
    assert!((with.conductivity(1700.0) - 30.0).abs() < 1e-12);
    // Gas above boiling switches the capacity.
    assert!((with.heat_capacity(3100.0) - 900.0).abs() < 1e-12);
}

#[test]
fn bad_tables_are_errors() {
    let mut m = in625_like();
    m.liquidus_k = 1500.0;
    assert!(ThermalMaterial::new(&m, 293.0).is_err());
    let mut m = in625_like();
    m.solid.heat_capacity_j_per_kg_k = Table {
        temperatures_k: vec![300.0, 300.0],
        values: vec![1.0, 2.0],
    };
    assert!(ThermalMaterial::new(&m, 293.0).is_err());
    let mut m = in625_like();
    m.solid.conductivity_w_per_m_k = Table {
        temperatures_k: vec![300.0],
        values: vec![f64::NAN],
    };
    assert!(ThermalMaterial::new(&m, 293.0).is_err());
    let mut m = in625_like();
    m.liquid.heat_capacity_j_per_kg_k = Table::constant(-1.0);
    let err = ThermalMaterial::new(&m, 293.0).unwrap_err();
    assert!(err.to_string().contains("liquid heat capacity"), "{err}");
}
