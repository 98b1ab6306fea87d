//! Solidification velocity from the motion of the solidus isotherm: `V = 1 / |grad t_s|`
//! (m/s), where `t_s(x)` is the time the point at `x` fell below the solidus, with the
//! gradient fitted by least squares over neighbouring material points.
//!
//! # Why
//!
//! The arrival-time field of a level set satisfies `T(x, t_s(x)) = T_s`, so
//! `grad T + (dT/dt) grad t_s = 0` and `|grad t_s| = |grad T| / |dT/dt|`: `1 / |grad t_s|` is
//! the isotherm's normal speed, the same `V = |dT/dt| / G` as
//! [`super::solidification::SolidificationEvent::velocity_m_per_s`], for any moving isotherm
//! (Sethian, *Level Set Methods and Fast Marching Methods*, 1999, the arrival-time form). The
//! point-wise `|dT/dt| / G` needs the cooling rate at the crossing from the point's own
//! history, which a run with a few steps per pool length samples poorly: it can exceed the
//! scan speed, impossible on a steady pool where `V = v cos(theta) <= v`. The crossing times
//! themselves are much better determined, and a neighbour fit of their gradient uses many of
//! them (tests/cli/cli_run.rs checks it on the Eagar-Tsai recipe).
//! Chosen by measurement: docs/decisions/0026-solidification-velocity-isotherm-fit.md.
//!
//! # How
//!
//! For each solidified point, the neighbours within `radius_m` that were molten during an
//! overlapping interval (`[melt_time, solidification_time]` intersect: the same passage of the
//! pool, not a neighbouring track solidified long before) are fitted with
//! `t_s = c + b . (x - x_mean)` by least squares. When fewer than [`MIN_NEIGHBOURS`] points
//! or a flat (nearly coplanar) neighbourhood are found, the radius grows by 1.5x up to
//! [`MAX_GROWTH`] times. If the neighbourhood still spans fewer than three dimensions (points
//! on a line or a plane), the gradient within their span is used (the minimum-norm solution),
//! which can only make `|b|` smaller, so `V` is then an upper bound. A plan symmetric about
//! y = 0 also uses the neighbours' mirror images (`mirror_y0`), so points next to the plane
//! get a two-sided fit. `V` is `None` for a point that did not solidify, whose fitted
//! gradient is zero, or that has a still-molten point within the fit's radius at the end of
//! the record (the isotherm has not passed all its neighbours yet, so the fit would be
//! one-sided in time and overestimate V).
//!
//! Cost: one kd-tree query and a 3x3 eigen-decomposition per solidified point.

use super::solidification::SolidificationRecorder;
use crate::kernel::search::KdTree;
use glam::DVec3;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Fewest neighbours (the point included) for a fit.
pub const MIN_NEIGHBOURS: usize = 6;
/// The search radius grows by 1.5x until a full-rank fit is found, up to this factor.
pub const MAX_GROWTH: f64 = 3.5;
/// A neighbourhood is flat when its smallest spread (standard deviation along an axis of the
/// covariance) is below this fraction of the search radius.
const FLAT_FRACTION: f64 = 0.05;

/// Isotherm velocity per point (indexed like the recorder's points), m/s.
pub fn isotherm_velocities(
    positions_m: &[DVec3],
    recorder: &SolidificationRecorder,
    radius_m: f64,
    mirror_y0: bool,
) -> Vec<Option<f64>> {
    let mut velocities = vec![None; recorder.n_points()];
    if positions_m.len() != recorder.n_points() || !(radius_m > 0.0 && radius_m.is_finite()) {
        return velocities;
    }
    // Solidified points (and their mirror images): position, melt time, solidification time.
    let mirror = |p: DVec3| DVec3::new(p.x, -p.y, p.z);
    let mut cloud: Vec<(DVec3, f64, f64)> = Vec::with_capacity(recorder.n_solidified());
    for (point_idx, event) in recorder.solidified() {
        let times = (event.melt_time_s, event.solidification_time_s);
        let p = positions_m[point_idx];
        cloud.push((p, times.0, times.1));
        if mirror_y0 && p.y != 0.0 {
            cloud.push((mirror(p), times.0, times.1));
        }
    }
    let tree = KdTree::new(&cloud.iter().map(|c| c.0).collect::<Vec<_>>());
    let mut molten: Vec<DVec3> = Vec::with_capacity(recorder.n_still_molten());
    for (point_idx, &p) in positions_m.iter().enumerate() {
        if recorder.is_still_molten(point_idx) {
            molten.push(p);
            if mirror_y0 && p.y != 0.0 {
                molten.push(mirror(p));
            }
        }
    }
    let molten_tree = KdTree::new(&molten);
    let (mut found, mut stack, mut same_pass) = (Vec::new(), Vec::new(), Vec::new());
    for (point_idx, event) in recorder.solidified() {
        let centre = positions_m[point_idx];
        let (melt_s, solid_s) = (event.melt_time_s, event.solidification_time_s);
        let mut radius = radius_m;
        loop {
            tree.within(centre, radius, &mut found, &mut stack);
            same_pass.clear();
            same_pass.extend(found.iter().map(|&k| cloud[k as usize]).filter(
                |&(_, other_melt_s, other_solid_s)| {
                    other_melt_s <= solid_s && melt_s <= other_solid_s
                },
            ));
            let last_try = radius >= radius_m * MAX_GROWTH;
            if same_pass.len() >= MIN_NEIGHBOURS || last_try {
                if let Some((gradient, full_rank)) = arrival_time_gradient(&same_pass, radius) {
                    if full_rank || last_try {
                        molten_tree.within(centre, radius, &mut found, &mut stack);
                        let norm = gradient.norm();
                        velocities[point_idx] =
                            (norm > 0.0 && found.is_empty()).then(|| 1.0 / norm);
                        break;
                    }
                }
            }
            if last_try {
                break;
            }
            radius *= 1.5;
        }
    }
    velocities
}

/// Least-squares gradient of the solidification times (s/m) over `points` (position, melt
/// time, solidification time), and whether the points span three dimensions. None with fewer
/// than two distinct points.
fn arrival_time_gradient(
    points: &[(DVec3, f64, f64)],
    radius_m: f64,
) -> Option<(Vector3<f64>, bool)> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let mean_x = points
        .iter()
        .fold(Vector3::zeros(), |acc: Vector3<f64>, p| {
            acc + Vector3::from(p.0.to_array())
        })
        / n;
    let mean_t = points.iter().map(|p| p.2).sum::<f64>() / n;
    let mut covariance = Matrix3::zeros();
    let mut cross = Vector3::zeros();
    for (x, _, t) in points {
        let d = Vector3::from(x.to_array()) - mean_x;
        covariance += d * d.transpose();
        cross += d * (t - mean_t);
    }
    covariance /= n;
    cross /= n;
    // Minimum-norm solution through the eigen-decomposition: directions with (almost) no
    // spread carry no information about the gradient and are dropped.
    let eigen = SymmetricEigen::new(covariance);
    let cut = (FLAT_FRACTION * radius_m).powi(2);
    let mut gradient = Vector3::zeros();
    let mut rank = 0;
    for k in 0..3 {
        let lambda = eigen.eigenvalues[k];
        if lambda > cut {
            let axis = eigen.eigenvectors.column(k);
            gradient += axis * (axis.dot(&cross) / lambda);
            rank += 1;
        }
    }
    if rank == 0 {
        return None;
    }
    gradient
        .iter()
        .all(|c| c.is_finite())
        .then_some((gradient, rank == 3))
}
