//! `output::surface_height` on the LME discretization: the top face's u_z sampled through the
//! shape functions. LME functions reproduce linear fields exactly (first-order consistency,
//! HOTM.md section 2), so a nodal displacement u_z = a + b x + c y must read back as
//! a + b x + c y at every sample, on both lines; a symmetric plan (y >= 0 held) reads
//! a + b x + c |y| on its mirrored half. Also the lines' geometry (along the track clipped to
//! the body, across at 75 % of it) and a refused displacement array of the wrong length.

use crate::mech_common;

use glam::DVec3;
use hotm::output::surface_height::{profile_lines, sample_surface_height, ACROSS_STATION_FRACTION};
use hotm::plan::MechanicalFace::{Fixed, Free};
use hotm::plan::*;
use mech_common::*;

/// A 0.6 x 0.3 x 0.2 mm block, 50 um spacing, one track along x.
fn plate(symmetric: bool) -> Plan {
    let y_min = if symmetric { 0.0 } else { -0.15e-3 };
    let mut plan = box_plan(
        [0.0, y_min, -0.2e-3],
        [0.6e-3, 0.15e-3, 0.0],
        50e-6,
        elastic_material(200e9, 0.3, 1.5e-5, 8000.0),
        faces([Free, Free, Free, Free, Fixed, Free]),
    );
    plan.domain.symmetric_about_y0 = symmetric;
    plan.laser.radius_m = 30e-6;
    plan.laser.power_w = 50.0;
    plan.scan = Scan {
        segments: vec![Segment {
            from: [0.2e-3, 0.0, 0.0],
            to: [0.4e-3, 0.0, 0.0],
            start_s: 0.0,
            end_s: 2e-4,
            power_w: 50.0,
            laser_on: true,
        }],
        end_s: 2e-4,
        laser_on_length_m: 0.2e-3,
        region_outlines_m: vec![],
    };
    plan
}

fn linear(x: DVec3) -> f64 {
    1.0e-6 + 2.0e-3 * x.x - 3.0e-3 * x.y
}

#[test]
fn a_linear_height_field_reads_back_exactly_on_both_lines() {
    let plan = plate(false);
    let (disc, eval) = discretize(&plan);
    let displacement: Vec<DVec3> = disc
        .nodes
        .position
        .iter()
        .map(|&x| DVec3::new(0.0, 0.0, linear(x)))
        .collect();
    let height =
        sample_surface_height(&plan, &eval, disc.nodes.position.len(), &displacement, 1e-4)
            .expect("sampled");
    // Along: from 150 um before the track (5 spot radii, more than half its length) to 150 um
    // after it, on y = 0, at a quarter of the spacing: 500 um / 12.5 um = 40 intervals.
    assert_eq!(height.track_length_m, 0.2e-3);
    let along = &height.along.samples;
    assert_eq!(along.len(), 41);
    assert!((along[0].distance_m + 1.5e-4).abs() < 1e-12);
    assert!((along[40].distance_m - 3.5e-4).abs() < 1e-12);
    // Across: at 75 % of the track (x = 0.35 mm), +-150 um clipped to the body's y in
    // (-0.15, 0.15) mm less 1 nm.
    assert!((height.across_station_m - ACROSS_STATION_FRACTION * 0.2e-3).abs() < 1e-15);
    let across = &height.across.samples;
    assert!((across[0].distance_m + 0.15e-3).abs() < 2e-9);
    assert!((across[across.len() - 1].distance_m - 0.15e-3).abs() < 2e-9);
    let mut worst = 0.0f64;
    for s in along.iter().chain(across) {
        let expected = linear(DVec3::new(s.x_m, s.y_m, 0.0));
        worst = worst.max((s.height_change_m - expected).abs());
    }
    for s in along {
        assert!((s.y_m).abs() < 1e-15 && (s.x_m - (0.2e-3 + s.distance_m)).abs() < 1e-12);
    }
    for s in across {
        assert!((s.x_m - 0.35e-3).abs() < 1e-12 && (s.y_m - s.distance_m).abs() < 1e-12);
    }
    println!("linear field: largest error {worst:.3e} m on heights of about 1.5e-6 m");
    assert!(worst < 1e-15, "largest error {worst:e} m");
}

#[test]
fn a_symmetric_plan_reads_its_mirror_image_for_negative_y() {
    let plan = plate(true);
    let (disc, eval) = discretize(&plan);
    let displacement: Vec<DVec3> = disc
        .nodes
        .position
        .iter()
        .map(|&x| DVec3::new(0.0, 0.0, linear(x)))
        .collect();
    let height =
        sample_surface_height(&plan, &eval, disc.nodes.position.len(), &displacement, 1e-4)
            .expect("sampled");
    let across = &height.across.samples;
    // The mirrored body spans y in (-0.15, 0.15) mm: the profile goes across the whole track.
    assert!(across.first().unwrap().y_m < -0.09e-3 && across.last().unwrap().y_m > 0.09e-3);
    for s in across {
        let expected = linear(DVec3::new(s.x_m, s.y_m.abs(), 0.0));
        assert!(
            (s.height_change_m - expected).abs() < 1e-15,
            "y = {:e} m: {:e} against {expected:e}",
            s.y_m,
            s.height_change_m
        );
    }
}

#[test]
fn lines_follow_the_track_and_a_wrong_displacement_array_is_refused() {
    let plan = plate(false);
    let (along, across, length, station) = profile_lines(&plan);
    assert_eq!(along.direction, DVec3::X);
    assert_eq!(across.direction, DVec3::new(-0.0, 1.0, 0.0));
    assert!((length - 0.2e-3).abs() < 1e-15 && (station - 0.15e-3).abs() < 1e-15);
    assert_eq!(along.origin_m, DVec3::new(0.2e-3, 0.0, 0.0));
    let (disc, eval) = discretize(&plan);
    let err = sample_surface_height(&plan, &eval, disc.nodes.position.len(), &[], 0.0)
        .expect_err("no displacements");
    assert!(err.to_string().contains("was mechanics on"), "{err}");
}
