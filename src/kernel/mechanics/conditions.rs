//! Mechanical boundary conditions and dead loads on the nodes (docs/method.md section 3;
//! paper eq 16).
//!
//! * Per face of the box (`plan::MechanicalFace`): `Fixed` holds every velocity (and so
//!   displacement increment) component of the face's nodes at zero, `Roller` the normal one.
//!   A symmetric half body (`symmetric_about_y0`) always gets a roller on y = 0. Face nodes
//!   are found by exact comparison of their reference coordinate with the face (the octree
//!   puts them exactly there: `build::nodes_on_face`).
//! * External forces, N: `f_a = sum_p N_a(X_p) m_p g + sum_s N_a(X_s) A_s t_face`, a body
//!   acceleration g (m/s^2) and a nominal traction per face t (Pa, force per reference area),
//!   both dead loads evaluated once in the reference configuration.

use crate::kernel::build::nodes_on_face;
use crate::kernel::discretization::{Discretization, FaceId};
use crate::plan::{MechanicalFace, Plan};
use glam::DVec3;

const FACES: [FaceId; 6] = [
    FaceId::XMin,
    FaceId::XMax,
    FaceId::YMin,
    FaceId::YMax,
    FaceId::ZMin,
    FaceId::ZMax,
];

/// Dead loads.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExternalLoads {
    /// Body acceleration (gravity), m/s^2.
    pub body_acceleration_m_per_s2: DVec3,
    /// Nominal traction per face (order of `FaceId`), Pa.
    pub face_traction_pa: [DVec3; 6],
}

/// Which velocity components of each node are held at zero, from the plan's faces.
pub fn constraints(plan: &Plan, disc: &Discretization) -> Vec<[bool; 3]> {
    let (lo, hi) = plan.domain.shape.bounds();
    let (lo, hi) = (DVec3::from(lo), DVec3::from(hi));
    let faces = plan.boundaries.faces();
    let mut out = vec![[false; 3]; disc.nodes.position.len()];
    for face in FACES {
        let mut kind = faces[face as usize].mechanical;
        if face == FaceId::YMin && plan.domain.symmetric_about_y0 {
            kind = match kind {
                MechanicalFace::Fixed => MechanicalFace::Fixed,
                _ => MechanicalFace::Roller,
            };
        }
        let axis = face as usize / 2;
        let held: [bool; 3] = match kind {
            MechanicalFace::Free => continue,
            MechanicalFace::Fixed => [true; 3],
            MechanicalFace::Roller => [0, 1, 2].map(|a| a == axis),
        };
        for a in nodes_on_face(&disc.nodes.position, lo, hi, face) {
            for d in 0..3 {
                out[a as usize][d] |= held[d];
            }
        }
    }
    out
}

/// External nodal forces of the dead loads, N.
pub fn external_forces(
    disc: &Discretization,
    point_mass_kg: &[f64],
    loads: &ExternalLoads,
) -> Vec<DVec3> {
    let mut f = vec![DVec3::ZERO; disc.nodes.position.len()];
    let g = loads.body_acceleration_m_per_s2;
    if g != DVec3::ZERO {
        let s = &disc.point_supports;
        for (p, m) in point_mass_kg.iter().enumerate() {
            for k in s.row(p) {
                f[s.node[k] as usize] += s.value[k] * m * g;
            }
        }
    }
    if loads.face_traction_pa.iter().any(|t| *t != DVec3::ZERO) {
        let s = &disc.surface_supports;
        for i in 0..disc.surface.position.len() {
            let t = loads.face_traction_pa[disc.surface.face[i] as usize];
            let area = disc.surface.area[i];
            for k in s.row(i) {
                f[s.node[k] as usize] += s.value[k] * area * t;
            }
        }
    }
    f
}
