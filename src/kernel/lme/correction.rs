//! Variationally consistent correction of the shape function gradients at the material points,
//! so that the point quadrature passes the linear patch test exactly on graded octrees.
//! It needs supports wider than a leaf's own nodes: with the default gamma 10 its node system
//! is singular and the build stops with "conjugate gradients did not converge"
//! (tests/heat/lme_properties.rs builds it with gamma 1.8).
//! Off by default: docs/decisions/0005-gradient-correction-off.md.
//!
//! Why: Galerkin conduction with LME functions reproduces linear temperature fields only if
//! the quadrature satisfies the discrete divergence theorem for every node,
//! `sum_p v_p grad N_a(x_p) = int_boundary N_a n dA` (Chen, Hillman & Rueter, IJNME 95, 2013,
//! "variationally consistent integration"). Gauss points in octree transition leaves miss it
//! by a few percent (`tests/heat/lme_conduction.rs`), which puts a floor under the conduction
//! error there that refinement does not lower.
//!
//! The correction, per point p with offsets d_a = x_a - x_p and C_p = sum_a N_a d_a d_a^T:
//!
//! ```text
//! grad N~_a(x_p) = grad N_a(x_p) + N_a(x_p) (xi_a - xi_bar_p - G_p d_a)
//! xi_bar_p = sum_b N_b xi_b,   G_p = (sum_b N_b xi_b (x) d_b) C_p^-1
//! ```
//!
//! subtracts from a nodal vector field xi its N-weighted linear fit at p, so every point keeps
//! `sum_a grad N~_a = 0` and `sum_a x_a (x) grad N~_a = I` exactly (linear consistency). The
//! nodal field xi solves, for every node a,
//! `sum_p v_p N_a (xi_a - xi_bar_p - G_p d_a) = B_a - sum_p v_p grad N_a(x_p)` with
//! `B_a = sum_s A_s N_a(x_s) n_s` over the surface points. The operator is symmetric positive
//! semi-definite (its quadratic form is the N-weighted residual of a linear fit), its null
//! space is the linear fields, and the right-hand side is orthogonal to them when the volume
//! and surface quadratures are exact for linear functions (they are), so Jacobi-preconditioned
//! conjugate gradients from zero solve it. The corrected gradients are not the gradients of
//! the values any more (they differ by O(patch-test error)); the conduction matrix built from
//! them stays symmetric.

use crate::kernel::discretization::{Discretization, FaceId};
use crate::kernel::parallel::Parallelism;
use glam::DVec3;
use rayon::prelude::*;

/// How the correction went.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CorrectionReport {
    pub iterations: usize,
    /// max_a |B_a - sum_p v_p grad N_a| before and after, m^2.
    pub defect_before_m2: f64,
    pub defect_after_m2: f64,
}

/// Number of fixed chunks the point loops are split into; fixed so that the serial and
/// parallel sums are identical.
const CHUNKS: usize = 16;

fn outward_normal(face: FaceId) -> DVec3 {
    match face {
        FaceId::XMin => DVec3::NEG_X,
        FaceId::XMax => DVec3::X,
        FaceId::YMin => DVec3::NEG_Y,
        FaceId::YMax => DVec3::Y,
        FaceId::ZMin => DVec3::NEG_Z,
        FaceId::ZMax => DVec3::Z,
    }
}

struct Operator<'a> {
    disc: &'a Discretization,
    /// C_p^-1 per point, row-major, 1/m^2.
    c_inverse: Vec<[f64; 9]>,
    parallelism: Parallelism,
}

impl Operator<'_> {
    /// Sum over points of a per-point scatter into a nodal 3-vector array, in fixed chunks.
    fn scatter<F>(&self, per_point: F) -> Vec<DVec3>
    where
        F: Fn(usize, &mut [DVec3]) + Sync,
    {
        let n_nodes = self.disc.nodes.position.len();
        let n_points = self.disc.points.position.len();
        let chunk = n_points.div_ceil(CHUNKS).max(1);
        let work = |c: usize| {
            let mut out = vec![DVec3::ZERO; n_nodes];
            for p in (c * chunk)..((c + 1) * chunk).min(n_points) {
                per_point(p, &mut out);
            }
            out
        };
        let parts: Vec<Vec<DVec3>> = match self.parallelism {
            Parallelism::Serial => (0..CHUNKS).map(work).collect(),
            Parallelism::Rayon => (0..CHUNKS).into_par_iter().map(work).collect(),
        };
        let mut total = vec![DVec3::ZERO; n_nodes];
        for part in parts {
            for (t, v) in total.iter_mut().zip(part) {
                *t += v;
            }
        }
        total
    }

    /// The nodal field minus its linear fit at point p, at every node of p's row:
    /// returns (xi_bar, G) with G[l] the gradient of component l.
    fn fit(&self, p: usize, xi: &[DVec3]) -> (DVec3, [DVec3; 3]) {
        let s = &self.disc.point_supports;
        let x = self.disc.points.position[p];
        let mut mean = DVec3::ZERO;
        let mut moment = [DVec3::ZERO; 3];
        for k in s.row(p) {
            let a = s.node[k] as usize;
            let n = s.value[k];
            let d = self.disc.nodes.position[a] - x;
            mean += n * xi[a];
            for l in 0..3 {
                moment[l] += n * xi[a][l] * d;
            }
        }
        let ci = &self.c_inverse[p];
        let mut g = [DVec3::ZERO; 3];
        for l in 0..3 {
            for i in 0..3 {
                g[l][i] = (0..3).map(|j| moment[l][j] * ci[3 * j + i]).sum();
            }
        }
        (mean, g)
    }

    fn apply(&self, xi: &[DVec3]) -> Vec<DVec3> {
        let s = &self.disc.point_supports;
        self.scatter(|p, out| {
            let (mean, g) = self.fit(p, xi);
            let x = self.disc.points.position[p];
            let v = self.disc.points.volume[p];
            for k in s.row(p) {
                let a = s.node[k] as usize;
                let d = self.disc.nodes.position[a] - x;
                let w = v * s.value[k];
                for l in 0..3 {
                    out[a][l] += w * (xi[a][l] - linear_fit(mean[l], g[l], d));
                }
            }
        })
    }
}

/// xi_bar + G d for one component, added left to right (mean first, then x, y, z: not
/// `mean + G.dot(d)`, which rounds differently).
#[inline]
fn linear_fit(mean: f64, g: DVec3, d: DVec3) -> f64 {
    mean + g.x * d.x + g.y * d.y + g.z * d.z
}

/// Correct `disc.point_supports.gradient` in place (see the module doc). `relative_tolerance`
/// bounds the remaining defect relative to the initial one.
pub fn correct_gradients(
    disc: &mut Discretization,
    parallelism: Parallelism,
    relative_tolerance: f64,
    max_iterations: usize,
) -> Result<CorrectionReport, String> {
    let n_nodes = disc.nodes.position.len();
    let n_points = disc.points.position.len();
    let s = &disc.point_supports;
    if s.gradient.len() != s.node.len() {
        return Err("the material point supports carry no gradients".into());
    }
    // C_p^-1 per point.
    let mut c_inverse = Vec::with_capacity(n_points);
    for p in 0..n_points {
        let x = disc.points.position[p];
        let mut c = nalgebra::Matrix3::<f64>::zeros();
        for k in s.row(p) {
            let d = disc.nodes.position[s.node[k] as usize] - x;
            let d = nalgebra::Vector3::new(d.x, d.y, d.z);
            c += d * d.transpose() * s.value[k];
        }
        let inv = c
            .cholesky()
            .map(|ch| ch.inverse())
            .ok_or_else(|| format!("singular second moment at material point {p}"))?;
        let mut flat = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                flat[3 * i + j] = inv[(i, j)];
            }
        }
        c_inverse.push(flat);
    }
    let op = Operator {
        disc,
        c_inverse,
        parallelism,
    };

    // Right-hand side: boundary term minus the volume quadrature of grad N.
    let volume_term = op.scatter(|p, out| {
        let v = disc.points.volume[p];
        for k in s.row(p) {
            out[s.node[k] as usize] += v * s.gradient[k];
        }
    });
    let mut rhs = vec![DVec3::ZERO; n_nodes];
    let ss = &disc.surface_supports;
    for q in 0..disc.surface.position.len() {
        let normal = outward_normal(disc.surface.face[q]);
        let area = disc.surface.area[q];
        for k in ss.row(q) {
            rhs[ss.node[k] as usize] += area * ss.value[k] * normal;
        }
    }
    for (r, v) in rhs.iter_mut().zip(&volume_term) {
        *r -= *v;
    }
    let defect_before = largest_component(&rhs);

    // Jacobi preconditioner: the operator's diagonal.
    let diagonal = op.scatter(|p, out| {
        let x = disc.points.position[p];
        let v = disc.points.volume[p];
        let ci = &op.c_inverse[p];
        for k in s.row(p) {
            let a = s.node[k] as usize;
            let d = disc.nodes.position[a] - x;
            let mut dcd = 0.0;
            for i in 0..3 {
                for j in 0..3 {
                    dcd += d[i] * ci[3 * i + j] * d[j];
                }
            }
            let n = s.value[k];
            out[a] += DVec3::splat(v * n * (1.0 - n * (1.0 + dcd)));
        }
    });
    let mass = op.scatter(|p, out| {
        for k in s.row(p) {
            out[s.node[k] as usize] += DVec3::splat(disc.points.volume[p] * s.value[k]);
        }
    });
    let precondition: Vec<f64> = diagonal
        .iter()
        .zip(&mass)
        .map(|(d, m)| 1.0 / d.x.max(1e-3 * m.x).max(f64::MIN_POSITIVE))
        .collect();

    // Three independent conjugate gradient solves (one per component), run side by side.
    // Each lane of a DVec3 is one component's solve.
    let dot = |a: &[DVec3], b: &[DVec3]| -> DVec3 {
        let mut out = DVec3::ZERO;
        for (x, y) in a.iter().zip(b) {
            out += *x * *y;
        }
        out
    };
    let mut xi = vec![DVec3::ZERO; n_nodes];
    let mut r = rhs.clone();
    let mut z: Vec<DVec3> = r.iter().zip(&precondition).map(|(r, m)| *r * *m).collect();
    let mut d = z.clone();
    let mut rz = dot(&r, &z);
    let norm0 = dot(&rhs, &rhs).map(f64::sqrt);
    let mut iterations = 0;
    // A component stops for good once converged: the system is singular (linear fields), and
    // iterating on past convergence lets round-off drift back in.
    let mut active = [true; 3];
    while iterations < max_iterations {
        let norm = dot(&r, &r).map(f64::sqrt);
        for i in 0..3 {
            if norm[i] <= relative_tolerance * norm0[i] || norm0[i] == 0.0 {
                active[i] = false;
            }
        }
        if !active.iter().any(|a| *a) {
            break;
        }
        let ad = op.apply(&d);
        let dad = dot(&d, &ad);
        let alpha = DVec3::from_array([0, 1, 2].map(|i| {
            if active[i] && dad[i] > 0.0 {
                rz[i] / dad[i]
            } else {
                0.0
            }
        }));
        for a in 0..n_nodes {
            xi[a] += alpha * d[a];
            r[a] -= alpha * ad[a];
        }
        for a in 0..n_nodes {
            z[a] = r[a] * precondition[a];
        }
        let mut rz_new = dot(&r, &z);
        for i in 0..3 {
            if !active[i] {
                rz_new[i] = rz[i];
            }
        }
        let beta = DVec3::from_array([0, 1, 2].map(|i| {
            if active[i] && rz[i] > 0.0 {
                rz_new[i] / rz[i]
            } else {
                0.0
            }
        }));
        for a in 0..n_nodes {
            d[a] = z[a] + beta * d[a];
        }
        rz = rz_new;
        iterations += 1;
    }
    if active.iter().any(|a| *a) {
        let norm = dot(&r, &r).map(f64::sqrt);
        return Err(format!(
            "conjugate gradients did not converge in {max_iterations} iterations (relative \
             residuals {:.1e}, {:.1e}, {:.1e})",
            norm.x / norm0.x,
            norm.y / norm0.y,
            norm.z / norm0.z
        ));
    }
    if xi.iter().any(|v| !v.is_finite()) {
        return Err("the gradient correction produced a non-finite value".into());
    }

    // Apply the correction.
    let fits: Vec<(DVec3, [DVec3; 3])> = match parallelism {
        Parallelism::Serial => (0..n_points).map(|p| op.fit(p, &xi)).collect(),
        Parallelism::Rayon => (0..n_points)
            .into_par_iter()
            .map(|p| op.fit(p, &xi))
            .collect(),
    };
    drop(op);
    let s = &mut disc.point_supports;
    for (p, (mean, g)) in fits.iter().enumerate() {
        let x = disc.points.position[p];
        for k in s.offsets[p] as usize..s.offsets[p + 1] as usize {
            let a = s.node[k] as usize;
            let d = disc.nodes.position[a] - x;
            let n = s.value[k];
            for l in 0..3 {
                s.gradient[k][l] += n * (xi[a][l] - linear_fit(mean[l], g[l], d));
            }
        }
    }
    let defect_after = largest_component(&r);
    Ok(CorrectionReport {
        iterations,
        defect_before_m2: defect_before,
        defect_after_m2: defect_after,
    })
}

/// The largest |component| of a nodal vector field (components in x, y, z order per node).
fn largest_component(field: &[DVec3]) -> f64 {
    field
        .iter()
        .flat_map(|v| v.to_array())
        .fold(0.0f64, |m, v| m.max(v.abs()))
}
