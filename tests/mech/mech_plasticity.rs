//! J2 plasticity of the solid (`kernel::mechanics::plasticity`) against analytic references:
//! * one material point in uniaxial stress (the lateral stretch solved so sigma_yy = sigma_zz
//!   = 0), perfectly plastic: the Kirchhoff axial stress J_e sigma_xx plateaus at sigma_y to
//!   1e-6 (the lateral solve's tolerance); with linear hardening H the slope beyond yield is
//!   the small-strain elastoplastic tangent E H / (E + H) within 1 % (finite-strain
//!   corrections are of the order of the strain, 1e-2);
//! * consistency: on every plastic step f = |G dev b_e| - sqrt(2/3)(sigma_y + H e_p) = 0 to
//!   1e-12 sigma_y and det b_e = 1 to 1e-13;
//! * unloading is elastic: slope E within 1 %, e_p unchanged;
//! * heating at fixed strain lowers sigma_y(T) and the stress follows it to 1e-6;
//! * a block held by rollers on its sides and bottom (free top: biaxial stress,
//!   sigma_xx = sigma_yy, sigma_zz = 0) heated by dT and cooled back: elastic stress
//!   -E a dT / (1 - nu) (small strain, e.g. Timoshenko & Goodier, Theory of Elasticity, ch. 13,
//!   the thin-film/plate thermal stress); with a yield stress below it the heated stress is
//!   capped at -sigma_y (von Mises of a biaxial state = |sigma_xx|) and after cooling a tensile
//!   residual E a dT / (1 - nu) - sigma_y remains (elastic unloading from -sigma_y; no reverse
//!   yield since it stays below sigma_y), each within 1 % (dynamic relaxation, J_e of 1e-3).

use crate::mech_common;

use glam::DVec3;
use hotm::kernel::mechanics::phase_model::PhaseModel;
use hotm::kernel::mechanics::plasticity::yield_function;
use hotm::kernel::mechanics::points::PointState;
use hotm::kernel::mechanics::tensor::Mat3;
use hotm::kernel::mechanics::MechanicsSettings;
use hotm::plan::MechanicalFace::{Free, Roller};
use hotm::plan::{Material, Table};
use mech_common::*;

const E: f64 = 200e9;
const NU: f64 = 0.3;
const RHO: f64 = 8000.0;
const T0: f64 = 300.0;

fn plastic_material(yield_stress: Table, hardening_pa: f64, expansion_per_k: f64) -> Material {
    let mut m = elastic_material(E, NU, expansion_per_k, RHO);
    m.solid.yield_stress_pa = Some(yield_stress);
    m.solid.hardening_pa = Some(Table::constant(hardening_pa));
    m
}

/// Apply the increment `f_inc` to a point through a synthetic support row: three "nodes"
/// with gradients e_1, e_2, e_3 and displacement increments the columns of f_inc - I give
/// exactly dF = f_inc (`PointState::advance`).
fn apply(point: &mut PointState, model: &PhaseModel, f_inc: &Mat3) {
    let node = [0u32, 1, 2];
    let value = [0.0; 3];
    let gradient = [DVec3::X, DVec3::Y, DVec3::Z];
    let mut du = [DVec3::ZERO; 3];
    for (k, u) in du.iter_mut().enumerate() {
        for i in 0..3 {
            u[i] = f_inc[(i, k)] - if i == k { 1.0 } else { 0.0 };
        }
    }
    point
        .advance(&node, &value, &gradient, &du, 1e-6, model)
        .expect("point update");
}

/// One uniaxial-stress increment: axial stretch increment `axial`, the lateral one found by
/// the secant method so the lateral Cauchy stress vanishes (|sigma_yy| < 1 Pa).
fn uniaxial_step(point: &mut PointState, model: &PhaseModel, axial: f64) {
    let lateral_stress = |l: f64| {
        let mut trial = point.clone();
        apply(
            &mut trial,
            model,
            &Mat3::from_diagonal(&[axial, l, l].into()),
        );
        (trial.stress_pa[(1, 1)], trial)
    };
    // Secant start: no lateral change and the elastic (Poisson) guess, kept apart so the
    // first secant is defined when the axial increment is zero.
    let (mut l0, mut l1) = (1.0, 1.0 - NU * (axial - 1.0) - 1e-9);
    let (mut g0, _) = lateral_stress(l0);
    for _ in 0..50 {
        let (g1, trial) = lateral_stress(l1);
        if g1.abs() < 1.0 {
            *point = trial;
            return;
        }
        let l2 = l1 - g1 * (l1 - l0) / (g1 - g0);
        (l0, g0, l1) = (l1, g1, l2);
    }
    panic!("the lateral stretch did not converge");
}

/// Kirchhoff axial stress J_e sigma_xx (no thermal expansion here: J_e = J).
fn kirchhoff_axial(point: &PointState) -> f64 {
    point.jacobian * point.stress_pa[(0, 0)]
}

fn log_axial_strain(point: &PointState) -> f64 {
    point.deformation[(0, 0)].ln()
}

fn new_point(model: &PhaseModel, temperature_k: f64) -> PointState {
    let mut p = PointState::new(DVec3::ZERO, 1e-12, RHO, 0);
    p.temperature_k = temperature_k;
    p.refresh_stress(model).expect("initial stress");
    p
}

/// Load in uniaxial stress to a log strain of 1 % in 1e-4 steps; returns the strain-stress
/// history (log strain, Kirchhoff axial stress, Pa) and checks consistency on every step.
fn load(point: &mut PointState, model: &PhaseModel, steps: usize) -> Vec<(f64, f64)> {
    let law = model
        .at(point.temperature_k)
        .yield_law
        .expect("a yield law");
    let g = model.at(point.temperature_k).shear_pa;
    let mut history = Vec::new();
    for _ in 0..steps {
        let e_p_before = point.plastic_strain;
        uniaxial_step(point, model, 1e-4f64.exp());
        history.push((log_axial_strain(point), kirchhoff_axial(point)));
        if point.plastic_strain > e_p_before {
            let f = yield_function(&point.elastic, g, &law, point.plastic_strain);
            assert!(f.abs() <= 1e-12 * law.yield_stress_pa, "f = {f:e} Pa");
            let det = point.elastic.determinant();
            assert!((det - 1.0).abs() <= 1e-13, "det b_e = {det}");
        }
    }
    history
}

#[test]
fn uniaxial_stress_plateaus_at_the_yield_stress() {
    let sigma_y = 400e6;
    let model = PhaseModel::new(&plastic_material(Table::constant(sigma_y), 0.0, 0.0), T0).unwrap();
    let mut point = new_point(&model, T0);
    let history = load(&mut point, &model, 100);
    // Elastic range (yield at 2e-3): the slope is E.
    let slope_elastic = (history[9].1 - history[4].1) / (history[9].0 - history[4].0);
    let (strain, stress) = *history.last().unwrap();
    println!(
        "perfect plasticity: elastic slope {slope_elastic:.4e} Pa (E {E:.4e}); at log strain {strain:.4e}: tau_xx {stress:.6e} Pa vs sigma_y {sigma_y:.6e}, e_p {:.4e}",
        point.plastic_strain
    );
    assert!((slope_elastic - E).abs() <= 0.01 * E);
    assert!((stress - sigma_y).abs() <= 1e-6 * sigma_y);
    // The plateau holds over the whole plastic range.
    for &(_, s) in &history[30..] {
        assert!((s - sigma_y).abs() <= 1e-6 * sigma_y);
    }
    // Plastic strain: e_p = strain - sigma_y / E up to the elastic strain's finite-strain part.
    let expected = strain - sigma_y / E;
    assert!((point.plastic_strain - expected).abs() <= 0.01 * expected);
}

#[test]
fn linear_hardening_follows_the_elastoplastic_tangent() {
    let h = 20e9;
    let model = PhaseModel::new(&plastic_material(Table::constant(400e6), h, 0.0), T0).unwrap();
    let mut point = new_point(&model, T0);
    let history = load(&mut point, &model, 100);
    let (a, b) = (history[49], history[99]);
    let slope = (b.1 - a.1) / (b.0 - a.0);
    let expected = E * h / (E + h);
    println!(
        "hardening H {h:.3e} Pa: slope {slope:.5e} Pa vs E H/(E + H) = {expected:.5e} Pa ({:.3} %)",
        100.0 * (slope - expected) / expected
    );
    assert!((slope - expected).abs() <= 0.01 * expected);
}

#[test]
fn unloading_is_elastic() {
    let model = PhaseModel::new(&plastic_material(Table::constant(400e6), 0.0, 0.0), T0).unwrap();
    let mut point = new_point(&model, T0);
    load(&mut point, &model, 100);
    let law = model.at(T0).yield_law.unwrap();
    let g = model.at(T0).shear_pa;
    let e_p = point.plastic_strain;
    let (strain0, stress0) = (log_axial_strain(&point), kirchhoff_axial(&point));
    for _ in 0..10 {
        uniaxial_step(&mut point, &model, (-1e-4f64).exp());
        assert!(yield_function(&point.elastic, g, &law, point.plastic_strain) < 0.0);
    }
    let slope = (kirchhoff_axial(&point) - stress0) / (log_axial_strain(&point) - strain0);
    println!(
        "unloading by 1e-3: slope {slope:.4e} Pa (E {E:.4e}), e_p {e_p:.6e} -> {:.6e}",
        point.plastic_strain
    );
    assert!((slope - E).abs() <= 0.01 * E);
    assert_eq!(point.plastic_strain, e_p);
}

#[test]
fn heating_at_fixed_strain_lowers_the_stress_with_the_yield_stress() {
    // sigma_y 400 MPa at 300 K to 200 MPa at 800 K; E, nu constant, no expansion.
    let yield_table = Table {
        temperatures_k: vec![300.0, 800.0],
        values: vec![400e6, 200e6],
    };
    let model = PhaseModel::new(&plastic_material(yield_table, 0.0, 0.0), T0).unwrap();
    let mut point = new_point(&model, T0);
    load(&mut point, &model, 100);
    let e_p_cold = point.plastic_strain;
    let mut previous = kirchhoff_axial(&point);
    for t in [400.0, 550.0, 700.0] {
        point.temperature_k = t;
        point.refresh_stress(&model).unwrap();
        // The return at the new temperature alone lands on the new surface...
        let law = model.at(t).yield_law.unwrap();
        let g = model.at(t).shear_pa;
        let f = yield_function(&point.elastic, g, &law, point.plastic_strain);
        assert!(f.abs() <= 1e-12 * law.yield_stress_pa);
        // ...and with the lateral stress released again (axial strain held) the axial
        // Kirchhoff stress equals sigma_y(T).
        uniaxial_step(&mut point, &model, 1.0);
        let stress = kirchhoff_axial(&point);
        let sigma_y = law.yield_stress_pa;
        println!(
            "T {t} K: tau_xx {stress:.6e} Pa vs sigma_y(T) {sigma_y:.6e} Pa, e_p {:.5e}",
            point.plastic_strain
        );
        assert!((stress - sigma_y).abs() <= 1e-6 * sigma_y);
        assert!(stress < previous);
        previous = stress;
    }
    assert!(point.plastic_strain > e_p_cold);
}

/// Mean sigma_xx and sigma_zz over the points (Pa) after heating or cooling the block to
/// `temperatures_k` in order, relaxing after each step.
fn biaxial_cycle(material: Material, temperatures_k: &[f64]) -> Vec<(f64, f64, f64)> {
    let plan = box_plan(
        [0.0, 0.0, -0.5e-3],
        [1e-3, 1e-3, 0.0],
        0.25e-3,
        material,
        faces([Roller, Roller, Roller, Roller, Roller, Free]),
    );
    let (disc, eval) = discretize(&plan);
    let k = E / (3.0 * (1.0 - 2.0 * NU));
    let g = E / (2.0 * (1.0 + NU));
    let c = ((k + 4.0 / 3.0 * g) / RHO).sqrt();
    // The block's slowest mode here is the quarter-wave thickness mode (fixed bottom, free
    // top): omega = pi c / (2 H); damp it about critically.
    let height = 0.5e-3;
    let omega = std::f64::consts::PI * c / (2.0 * height);
    let mut mech = mechanics(
        &plan,
        &disc,
        &eval,
        MechanicsSettings {
            damping_per_s: 2.0 * omega,
            ..Default::default()
        },
    );
    let period = 2.0 * std::f64::consts::PI / omega;
    let mut out = Vec::new();
    for &t in temperatures_k {
        mech.set_point_temperatures(&vec![t; disc.points.position.len()])
            .unwrap();
        mech.advance(8.0 * period).unwrap();
        let v: f64 = mech.points.iter().map(|p| p.volume_m3).sum();
        let mean = |i: usize| {
            mech.points
                .iter()
                .map(|p| p.stress_pa[(i, i)] * p.volume_m3)
                .sum::<f64>()
                / v
        };
        let e_p = mech
            .points
            .iter()
            .map(|p| p.plastic_strain)
            .fold(0.0, f64::max);
        out.push((mean(0), mean(2), e_p));
    }
    out
}

#[test]
fn constrained_block_heated_and_cooled_caps_at_yield_and_keeps_a_tensile_residual() {
    let alpha = 1.5e-5;
    let dt_k = 200.0;
    let sigma_y = 500e6;
    let elastic = E * alpha * dt_k / (1.0 - NU); // 857 MPa
    let mut path: Vec<f64> = (1..=10).map(|i| T0 + dt_k * i as f64 / 10.0).collect();
    path.extend((0..10).rev().map(|i| T0 + dt_k * i as f64 / 10.0));

    let reference = biaxial_cycle(elastic_material(E, NU, alpha, RHO), &path[..10]);
    let (hot_elastic, hot_elastic_zz, _) = reference[9];
    println!(
        "elastic, heated by {dt_k} K: sigma_xx {hot_elastic:.5e} Pa vs -E a dT/(1 - nu) = {:.5e} Pa, sigma_zz {hot_elastic_zz:.3e} Pa",
        -elastic
    );
    assert!((hot_elastic + elastic).abs() <= 0.01 * elastic);

    let cycle = biaxial_cycle(
        plastic_material(Table::constant(sigma_y), 0.0, alpha),
        &path,
    );
    for (i, (xx, zz, e_p)) in cycle.iter().enumerate() {
        println!(
            "T {:.0} K: sigma_xx {xx:.5e} Pa, sigma_zz {zz:.3e} Pa, max e_p {e_p:.3e}",
            path[i]
        );
    }
    let (hot, _, e_p_hot) = cycle[9];
    let (cold, cold_zz, e_p_cold) = cycle[19];
    let residual = elastic - sigma_y;
    println!(
        "plastic: heated sigma_xx {hot:.5e} Pa vs -sigma_y {:.5e}; cooled back: {cold:.5e} Pa vs E a dT/(1 - nu) - sigma_y = {residual:.5e} Pa",
        -sigma_y
    );
    assert!((hot + sigma_y).abs() <= 0.01 * sigma_y);
    assert!(e_p_hot > 0.0);
    assert!(cold > 0.0, "the residual stress is tensile");
    assert!((cold - residual).abs() <= 0.01 * residual);
    assert!(cold_zz.abs() <= 0.01 * residual);
    // Cooling unloaded elastically: no further plastic strain.
    assert!((e_p_cold - e_p_hot).abs() <= 1e-3 * e_p_hot);
}

/// `hotm run` on a small elastic-plastic plate (sigma_y 50 MPa, fixed bottom) heated by a
/// 60 W beam for 0.1 ms with `fields(vars = [plastic_strain, stress])`: the material-point
/// file carries the `plastic_strain` array, and the run's largest von Mises stress stays at
/// the yield stress (the elastic plate of `tests/geometry/output_vtu.rs` reaches several hundred MPa;
/// 10 % margin for the artificial viscosity's rate term that `hotm run` adds, kappa 0.1).
#[test]
fn hotm_run_writes_the_plastic_strain_field_and_caps_the_stress() {
    use hotm::plan::*;
    let sigma_y = 50e6;
    let end_s = 0.1e-3;
    let plan = heated_plate(
        plastic_material(Table::constant(sigma_y), 0.0, 1.5e-5),
        end_s,
        vec![FieldVar::PlasticStrain, FieldVar::Stress],
    );
    let folder = std::env::temp_dir().join(format!("hotm-plasticity-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    let plan_path = folder.join("plan.json");
    std::fs::write(&plan_path, serde_json::to_string(&plan).unwrap()).unwrap();
    let out = folder.join("out");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_hotm"))
        .arg("run")
        .arg(&plan_path)
        .arg("--out")
        .arg(&out)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "hotm run failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let von_mises = summary["mechanics"]["max_von_mises_pa"].as_f64().unwrap();
    println!("max von Mises {von_mises:.4e} Pa, sigma_y {sigma_y:.4e} Pa");
    assert!(von_mises > 0.5 * sigma_y && von_mises < 1.1 * sigma_y);
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&out).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        if name.starts_with("fields_") && name.ends_with(".vtu") {
            names.push(name);
        }
    }
    names.sort();
    let last = std::fs::read(out.join(names.last().expect("a fields file"))).unwrap();
    let text = String::from_utf8_lossy(&last);
    assert!(
        text.contains("Name=\"plastic_strain\""),
        "no plastic_strain array"
    );
    assert!(text.contains("Name=\"von_mises_stress_Pa\""));
    let _ = std::fs::remove_dir_all(&folder);
}

/// Plans written before plasticity (no `yield_stress_pa` / `hardening_pa` keys) still load,
/// as an elastic solid (`#[serde(default)]` on the additive fields).
#[test]
fn plans_without_the_yield_fields_load_as_elastic() {
    let mut value = serde_json::to_value(elastic_material(E, NU, 0.0, RHO)).unwrap();
    let solid = value["solid"].as_object_mut().unwrap();
    assert!(solid.remove("yield_stress_pa").is_some());
    assert!(solid.remove("hardening_pa").is_some());
    let material: Material = serde_json::from_value(value).unwrap();
    assert_eq!(material.solid.yield_stress_pa, None);
    let model = PhaseModel::new(&material, T0).unwrap();
    assert_eq!(model.at(T0).yield_law, None);
}
