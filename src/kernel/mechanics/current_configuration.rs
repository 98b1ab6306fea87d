//! The current configuration of the moved body for the heat solver (two-way coupling,
//! `heat::configuration`): material point positions x_p, volumes v_p = J_p V_p and the point
//! supports with current gradients come straight from the mechanics; the surface points,
//! which the mechanics does not carry, are moved here with the nodes:
//!
//! ```text
//! x_s = X_s + sum_a N_a(X_s) u_a                                   position, m
//! t_i = e_i + sum_a u_a dN_a/dX_i(X_s),  i = the face's two axes   tangents (F e_i)
//! a_s = sign (t_1 x t_2) A_s                                        Nanson: J F^-T N A, m^2
//! ```
//!
//! `sign` makes `e_1 x e_2` the outward normal N. The in-face derivatives of the surface
//! functions (face-restricted LME, values only in the build) are the constant-locality LME
//! gradient `dN_a/dX = -N_a H^-1 (d_a - dbar)`, `d_a = X_s - X_a` on the face's axes,
//! `dbar = sum_b N_b d_b`, `H = sum_b N_b (d_b - dbar)(d_b - dbar)^T` (Arroyo & Ortiz, IJNME 65,
//! 2006, eq 25 with the centred moment): it reproduces linear fields to round-off
//! (`sum_a dN_a/dX = 0`, `sum_a X_a (x) dN_a/dX = I`), so a rigid motion keeps every area and
//! a homogeneous deformation gives its exact Nanson area; the spacing-gradient term of the full
//! LME derivative (`lme::gradients`) is dropped (it only changes how non-linear motions are
//! followed, at O(h grad h) relative). Read-only on `Mechanics`.

use super::Mechanics;
use crate::kernel::discretization::{Discretization, FaceId};
use crate::kernel::heat::configuration::Configuration;

/// The surface geometry of the reference body and the current configuration's buffers.
#[derive(Clone, Debug)]
pub struct CurrentConfiguration {
    /// In-face derivative of each surface support entry along the face's two axes, 1/m.
    tangent_gradient: Vec<[f64; 2]>,
    /// Per surface point: the face's two axes and the sign making e_1 x e_2 outward.
    face_axes: Vec<([usize; 2], f64)>,
    pub point_position_m: Vec<[f64; 3]>,
    pub point_volume_m3: Vec<f64>,
    pub surface_position_m: Vec<[f64; 3]>,
    pub surface_area_m2: Vec<f64>,
    pub surface_projected_area_m2: Vec<f64>,
}

/// The two in-face axes of a face (cyclic, so e_1 x e_2 = +e_normal) and the outward sign.
fn axes_of(face: FaceId) -> ([usize; 2], f64) {
    match face {
        FaceId::XMin => ([1, 2], -1.0),
        FaceId::XMax => ([1, 2], 1.0),
        FaceId::YMin => ([2, 0], -1.0),
        FaceId::YMax => ([2, 0], 1.0),
        FaceId::ZMin => ([0, 1], -1.0),
        FaceId::ZMax => ([0, 1], 1.0),
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl CurrentConfiguration {
    /// From the reference discretization (the one the mechanics started on). Fails when a
    /// surface point's support spans no area of its face (collinear or single nodes).
    pub fn new(reference: &Discretization) -> Result<CurrentConfiguration, String> {
        let sup = &reference.surface_supports;
        let n_surface = reference.surface.position.len();
        let mut tangent_gradient = vec![[0.0; 2]; sup.node.len()];
        let mut face_axes = Vec::with_capacity(n_surface);
        for s in 0..n_surface {
            let (axes, sign) = axes_of(reference.surface.face[s]);
            face_axes.push((axes, sign));
            let x = reference.surface.position[s];
            let d = |k: usize| {
                let xa = reference.nodes.position[sup.node[k] as usize];
                [x[axes[0]] - xa[axes[0]], x[axes[1]] - xa[axes[1]]]
            };
            let mut mean = [0.0; 2];
            for k in sup.row(s) {
                let dk = d(k);
                mean[0] += sup.value[k] * dk[0];
                mean[1] += sup.value[k] * dk[1];
            }
            let mut h = [0.0; 3]; // H_11, H_12, H_22
            for k in sup.row(s) {
                let dk = d(k);
                let c = [dk[0] - mean[0], dk[1] - mean[1]];
                h[0] += sup.value[k] * c[0] * c[0];
                h[1] += sup.value[k] * c[0] * c[1];
                h[2] += sup.value[k] * c[1] * c[1];
            }
            let det = h[0] * h[2] - h[1] * h[1];
            let trace = h[0] + h[2];
            if !(det > 1e-12 * trace * trace && det.is_finite()) {
                return Err(format!(
                    "surface point {s} at ({:.4e}, {:.4e}, {:.4e}) m: its supporting nodes span no area of the face (moment determinant {det:.3e} m^4), so its area cannot follow the motion",
                    x[0], x[1], x[2]
                ));
            }
            let inv = [h[2] / det, -h[1] / det, h[0] / det];
            for k in sup.row(s) {
                let dk = d(k);
                let c = [dk[0] - mean[0], dk[1] - mean[1]];
                let n = sup.value[k];
                tangent_gradient[k] = [
                    -n * (inv[0] * c[0] + inv[1] * c[1]),
                    -n * (inv[1] * c[0] + inv[2] * c[1]),
                ];
            }
        }
        let mut current = CurrentConfiguration {
            tangent_gradient,
            face_axes,
            point_position_m: reference.points.position.clone(),
            point_volume_m3: reference.points.volume.clone(),
            surface_position_m: reference.surface.position.clone(),
            surface_area_m2: reference.surface.area.clone(),
            surface_projected_area_m2: vec![0.0; n_surface],
        };
        // The undeformed body: x_s = X_s, a_s = A_s N.
        current.surface_geometry(reference, &vec![[0.0; 3]; reference.nodes.position.len()]);
        Ok(current)
    }

    /// Take the mechanics' current state (`mech` started on `reference`).
    pub fn update(&mut self, mech: &Mechanics, reference: &Discretization) {
        for (p, point) in mech.points.iter().enumerate() {
            self.point_position_m[p] = point.position_m;
            self.point_volume_m3[p] = point.volume_m3;
        }
        self.surface_geometry(reference, &mech.displacement_m);
    }

    /// Surface positions and areas (module doc) for nodal displacements `u` (m).
    fn surface_geometry(&mut self, reference: &Discretization, u: &[[f64; 3]]) {
        let sup = &reference.surface_supports;
        for s in 0..self.surface_position_m.len() {
            let ([a1, a2], sign) = self.face_axes[s];
            let mut x = reference.surface.position[s];
            let mut t = [[0.0; 3]; 2];
            t[0][a1] = 1.0;
            t[1][a2] = 1.0;
            for k in sup.row(s) {
                let ua = u[sup.node[k] as usize];
                let (n, g) = (sup.value[k], self.tangent_gradient[k]);
                for d in 0..3 {
                    x[d] += n * ua[d];
                    t[0][d] += g[0] * ua[d];
                    t[1][d] += g[1] * ua[d];
                }
            }
            let reference_area = reference.surface.area[s];
            let a = cross(t[0], t[1]).map(|c| sign * c * reference_area);
            self.surface_position_m[s] = x;
            self.surface_area_m2[s] = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            self.surface_projected_area_m2[s] = a[2];
        }
    }

    /// The configuration to hand to `HeatSolver::update_configuration` (after `update`).
    pub fn view<'c>(&'c self, mech: &'c Mechanics) -> Configuration<'c> {
        Configuration {
            node_position_m: &mech.node_position_m,
            point_position_m: &self.point_position_m,
            point_volume_m3: &self.point_volume_m3,
            point_supports: &mech.supports,
            surface_position_m: &self.surface_position_m,
            surface_area_m2: &self.surface_area_m2,
            surface_projected_area_m2: &self.surface_projected_area_m2,
        }
    }
}
