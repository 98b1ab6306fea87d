//! Kinematics of the mechanics on the LME discretization (`kernel::mechanics`):
//! * patch test: a linear displacement field u = A X gives F = I + A at every material point
//!   to round-off (linear consistency of LME, HOTM.md section 2: sum_a x_a (x) grad N_a = I);
//! * pushed-forward gradients (dF^-T grad N) and LME re-solved at moved points both keep
//!   sum_a x_a (x) grad N_a = I and sum_a grad N_a = 0 to 1e-10 (HOTM.md section 3, step 5);
//! * a re-solve of the undeformed body reproduces the build's shape functions;
//! * mass m_p = rho_p v_p is constant to round-off whatever the motion.

use crate::mech_common;

use glam::DVec3;
use hotm::kernel::mechanics::tensor::Mat3;
use hotm::kernel::mechanics::MechanicsSettings;
use hotm::plan::MechanicalFace;
use mech_common::*;

fn setup() -> (
    hotm::plan::Plan,
    hotm::kernel::discretization::Discretization,
    hotm::kernel::build::LmeEvaluator,
) {
    let plan = box_plan(
        [0.0, 0.0, -1e-3],
        [1e-3, 1e-3, 0.0],
        0.25e-3,
        elastic_material(200e9, 0.3, 1e-5, 8000.0),
        faces([MechanicalFace::Free; 6]),
    );
    let (disc, eval) = discretize(&plan);
    (plan, disc, eval)
}

/// Largest |sum_a x_a (x) grad N_a - I| and |sum_a grad N_a| h over the points.
fn consistency(mech: &hotm::kernel::mechanics::Mechanics, h: f64) -> (f64, f64) {
    let s = &mech.supports;
    let mut worst = (0.0f64, 0.0f64);
    for p in 0..s.n_rows() {
        let mut m = Mat3::zeros();
        let mut g_sum = [0.0; 3];
        for k in s.row(p) {
            let x = mech.node_position_m[s.node[k] as usize];
            let g = s.gradient[k];
            for i in 0..3 {
                g_sum[i] += g[i];
                for j in 0..3 {
                    m[(i, j)] += x[i] * g[j];
                }
            }
        }
        worst.0 = worst.0.max((m - Mat3::identity()).abs().max());
        worst.1 = worst
            .1
            .max(g_sum.iter().map(|v| (v * h).abs()).fold(0.0, f64::max));
    }
    worst
}

#[test]
fn linear_displacement_gives_exact_deformation_gradients() {
    let (plan, disc, eval) = setup();
    let mut mech = mechanics(&plan, &disc, &eval, MechanicsSettings::default());
    let a = Mat3::new(1e-3, -2e-3, 5e-4, 3e-4, -1e-3, 2e-3, -7e-4, 4e-4, 1.5e-3);
    let du: Vec<DVec3> = mech
        .reference_node_m
        .iter()
        .map(|x| {
            let v = a * nalgebra::Vector3::new(x.x, x.y, x.z);
            DVec3::new(v[0], v[1], v[2])
        })
        .collect();
    mech.apply_increments(&du, 1e-6).unwrap();
    let expected = Mat3::identity() + a;
    let mut worst: f64 = 0.0;
    let mut worst_x: f64 = 0.0;
    for (p, point) in mech.points.iter().enumerate() {
        worst = worst.max((point.deformation - expected).abs().max());
        let x0 = disc.points.position[p];
        let v = expected * nalgebra::Vector3::new(x0.x, x0.y, x0.z);
        for i in 0..3 {
            worst_x = worst_x.max((point.position_m[i] - v[i]).abs() / 1e-3);
        }
        assert!((point.jacobian - expected.determinant()).abs() < 1e-12);
    }
    println!(
        "patch test: max |F - (I + A)| = {worst:.2e}, max |x_p - (I + A) X_p| / L = {worst_x:.2e}"
    );
    assert!(worst < 1e-12, "F error {worst:e}");
    assert!(worst_x < 1e-12, "position error {worst_x:e}");
}

#[test]
fn push_forward_and_resolve_keep_linear_consistency() {
    let (plan, disc, eval) = setup();
    let h = 0.25e-3;
    let mut mech = mechanics(
        &plan,
        &disc,
        &eval,
        MechanicsSettings {
            reconnect_fraction: 1e9, // no automatic re-solve: test the push-forward alone
            ..Default::default()
        },
    );
    let (c0, g0) = consistency(&mech, h);
    println!("build: |sum x (x) grad N - I| = {c0:.2e}, |sum grad N| h = {g0:.2e}");
    // A smooth non-linear field (a few percent of strain), in ten increments.
    let field = |x: &DVec3| {
        let (u, v, w) = (x.x / 1e-3, x.y / 1e-3, x.z / 1e-3);
        DVec3::new(
            2e-5 * (u * v + (3.0 * w).sin()),
            -1.5e-5 * (u * u - w),
            1e-5 * (v * w + (2.0 * u).cos()),
        )
    };
    let du: Vec<DVec3> = mech
        .reference_node_m
        .iter()
        .map(|x| field(x) / 10.0)
        .collect();
    for _ in 0..10 {
        mech.apply_increments(&du, 1e-6).unwrap();
    }
    let (c1, g1) = consistency(&mech, h);
    println!("pushed forward: |sum x (x) grad N - I| = {c1:.2e}, |sum grad N| h = {g1:.2e}");
    assert!(c1 < 1e-10 && g1 < 1e-10);
    let resolved = mech.reconnect_all().unwrap();
    assert_eq!(resolved, mech.points.len());
    let (c2, g2) = consistency(&mech, h);
    println!("re-solved: |sum x (x) grad N - I| = {c2:.2e}, |sum grad N| h = {g2:.2e}");
    assert!(c2 < 1e-10 && g2 < 1e-10);
    // Linear reproduction of the re-solved values at the moved points.
    let s = &mech.supports;
    for (p, point) in mech.points.iter().enumerate() {
        let mut x = DVec3::ZERO;
        let mut sum_n = 0.0;
        for k in s.row(p) {
            sum_n += s.value[k];
            x += s.value[k] * mech.node_position_m[s.node[k] as usize];
        }
        assert!((sum_n - 1.0).abs() < 1e-12);
        assert!((x - point.position_m).abs().max_element() < 1e-11 * h);
    }
}

#[test]
fn resolving_the_undeformed_body_reproduces_the_build() {
    let (plan, disc, eval) = setup();
    let mut mech = mechanics(&plan, &disc, &eval, MechanicsSettings::default());
    mech.reconnect_all().unwrap();
    let (a, b) = (&disc.point_supports, &mech.supports);
    assert_eq!(a.offsets, b.offsets);
    assert_eq!(a.node, b.node);
    let h = 0.25e-3;
    for k in 0..a.node.len() {
        assert!((a.value[k] - b.value[k]).abs() < 1e-13);
        for i in 0..3 {
            assert!((a.gradient[k][i] - b.gradient[k][i]).abs() * h < 1e-10);
        }
    }
}

#[test]
fn mass_is_constant_under_motion() {
    let (plan, disc, eval) = setup();
    let mut mech = mechanics(&plan, &disc, &eval, MechanicsSettings::default());
    let m0: f64 = disc.points.volume.iter().map(|v| 8000.0 * v).sum();
    // Heat the points unevenly and let the body move for a while (with re-solves).
    let temps: Vec<f64> = disc
        .points
        .position
        .iter()
        .map(|x| 300.0 + 4e5 * x[0])
        .collect();
    mech.set_point_temperatures(&temps).unwrap();
    mech.advance(2e-7).unwrap();
    let report = mech.finish_report();
    let volume_change: f64 = mech.points.iter().map(|p| p.volume_m3).sum::<f64>()
        / disc.points.volume.iter().sum::<f64>()
        - 1.0;
    println!(
        "substeps {}, volume change {volume_change:.3e}, mass error {:.2e}, m0 {m0:.6e}",
        report.substeps, report.mass_error
    );
    assert!(volume_change > 1e-4, "the body should have expanded");
    assert!(
        report.mass_error < 1e-14,
        "mass error {:e}",
        report.mass_error
    );
    assert!((mech.total_mass() - m0).abs() < 1e-14 * m0);
}
