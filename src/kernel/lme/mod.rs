//! Local maximum-entropy (LME) shape functions (Arroyo & Ortiz, IJNME 65, 2006;
//! docs/method.md section 2), with the box boundary handled through the weak Kronecker-delta property.
//!
//! For an evaluation point x with spacing h and neighbour nodes x_a (all nodes within the
//! support radius R = h sqrt(-ln tol / gamma)), in scaled coordinates d_a = (x - x_a) / h:
//!
//! ```text
//! N_a = exp(-gamma |d_a|^2 + lambda . d_a) / Z,   lambda = argmin log Z(lambda)
//! r = sum_a N_a d_a  (= grad log Z, zero at the solution)
//! J = sum_a N_a d_a (x) d_a - r (x) r            (Hessian of log Z, SPD in the hull)
//! grad N_a = -(N_a / h) J^-1 d_a                  (one beta = gamma / h^2 per point)
//!            - (N_a / h) 2 gamma (c . J^-1 d_a - |d_a|^2 + m) grad h
//! ```
//!
//! The second gradient term (m = sum N |d|^2, c = sum N d (|d|^2 - m)) is the derivative
//! through beta(x) = gamma / h(x)^2 when the spacing h varies continuously in space
//! (`points::spacing`); it vanishes for constant h. One beta per evaluation point, never per
//! node (docs/method.md section 2: a per-node beta breaks the simple formula).
//!
//! Newton on lambda (dimensionless, lambda h in the unscaled form): start at 0, subtract the
//! largest exponent before `exp`, stop at |r| <= 1e-12 (i.e. 1e-12 h), backtracking line search
//! on log Z while |r| > 1e-4, regularise J + |r| I when its Cholesky fails, and report failure
//! when |lambda| > 100 (see `LAMBDA_LIMIT`) or after `MAX_NEWTON_ITERATIONS` (a point outside its nodes' hull has no
//! solution). No NaN leaves this module: non-finite input is a failure.
//!
//! Boundary: LME is singular for points exactly on the hull of the nodes (the box faces). The
//! 3D functions tend, as x approaches a face, to the LME of the nodes on that face plane (all
//! other N_a -> 0: the weak Kronecker-delta property). So a point on a face is evaluated with
//! the face's nodes only and 2D LME in the face; on an edge 1D LME along it; at a corner the
//! corner node alone (N = 1). This is the exact limit, and it is what the boundary fluxes and
//! fixed temperatures need. Gradients are computed for interior (3D) points only.
//!
//! Defaults: docs/decisions/0001-lme-gamma.md, docs/decisions/0002-lme-support-tolerance.md.

pub mod correction;

use crate::kernel::search::KdTree;
use glam::DVec3;
use nalgebra::{SMatrix, SVector};

/// Default locality parameter gamma (beta = gamma / h^2), dimensionless. At 10 (with the
/// support floor of `LmeParams::for_gamma`) a point's support is its own leaf's nodes.
/// Wider supports smear the steep gradient under the beam (the depth error grows with the
/// support), so 10 is both the most accurate and the cheapest on the melt pool; smooth fields
/// have the larger H1 error.
/// Chosen by measurement: docs/decisions/0001-lme-gamma.md.
pub const DEFAULT_GAMMA: f64 = 10.0;
/// Default support tolerance: nodes whose Gaussian prior weight exp(-gamma |d|^2) would be
/// below this are left out (R = h sqrt(-ln tol / gamma)). `LmeParams::for_gamma` lowers it
/// to exp(-gamma) above gamma = ln 1e4 = 9.2, so at the default gamma 10 the tolerance in
/// effect is exp(-10) = 4.5e-5 (R = 1 h).
/// Chosen by measurement: docs/decisions/0002-lme-support-tolerance.md.
pub const DEFAULT_TOLERANCE: f64 = 1e-4;

/// Newton stops at |r| <= this (times h).
pub const RESIDUAL_TOLERANCE: f64 = 1e-12;
/// Line search is used while |r| > this (times h).
const LINE_SEARCH_ABOVE: f64 = 1e-4;
/// |lambda| h beyond this means the point is outside its nodes' hull. The design note gives
/// 50 for nodes at spacing h (docs/method.md section 2); next to a finer leaf (2:1 balance, near-cube cells) the closest node
/// layer can sit at h / 3, and a point within 1e-9 h of a face then needs |lambda| h up to
/// about 3 ln(3e9) = 65, so the limit is 100. A point outside the hull still fails within a
/// dozen iterations (each step moves lambda h by up to `MAX_STEP`).
pub const LAMBDA_LIMIT: f64 = 100.0;
/// Longest Newton step in lambda h.
const MAX_STEP: f64 = 10.0;
/// Newton iterations before giving up.
pub const MAX_NEWTON_ITERATIONS: usize = 40;

/// Why LME failed at a point.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LmeFailure {
    #[error("no nodes within the support radius")]
    NoNodes,
    #[error("non-finite coordinates or spacing")]
    NonFinite,
    #[error("the point lies outside its nodes' convex hull (|lambda| h = {lambda_h:.1})")]
    OutsideHull { lambda_h: f64 },
    #[error("Newton did not converge in {iterations} iterations (|r| / h = {residual:.2e})")]
    NotConverged { iterations: usize, residual: f64 },
    #[error("the LME Hessian is singular (nodes on a lower-dimensional set)")]
    Singular,
}

/// Result of one LME solve in D dimensions.
#[derive(Clone, Copy, Debug)]
pub struct Solution<const D: usize> {
    pub iterations: usize,
    /// Scaled multiplier lambda h at the solution.
    pub lambda: [f64; D],
    /// Inverse of the scaled Hessian J at the solution (for gradients).
    pub hessian_inverse: SMatrix<f64, D, D>,
}

/// Solve the LME problem for scaled offsets `d` (d_a = (x - x_a) / h), writing N_a into
/// `value` (same length as `d`). `gamma` is dimensionless.
pub fn solve<const D: usize>(
    d: &[[f64; D]],
    gamma: f64,
    value: &mut [f64],
) -> Result<Solution<D>, LmeFailure> {
    if d.is_empty() {
        return Err(LmeFailure::NoNodes);
    }
    if d.iter().flatten().any(|c| !c.is_finite()) || !gamma.is_finite() {
        return Err(LmeFailure::NonFinite);
    }
    let mut lambda = SVector::<f64, D>::zeros();
    let mut iterations = 0;
    let mut polish = 0;
    // `value` always holds N at `lambda`, with (log Z, r) alongside: an accepted line-search
    // trial is reused as the next iterate, so each Newton step costs one pass of `exp`.
    let (mut log_z, mut r) = weights(d, gamma, &lambda, value);
    loop {
        let r_norm = r.norm();
        let hessian = hessian(d, value, &r);
        if r_norm <= RESIDUAL_TOLERANCE {
            let inverse = match hessian.cholesky() {
                Some(c) => c.inverse(),
                None => return Err(LmeFailure::Singular),
            };
            // The gradient consistency error is sum_a grad N_a = -J^-1 r / h, which near a
            // face (J nearly singular across it) can be much larger than |r|: polish with up to
            // two more full Newton steps while J^-1 r is not negligible.
            let correction = -(inverse * r);
            if correction.norm() > RESIDUAL_TOLERANCE && polish < 2 {
                polish += 1;
                lambda += correction;
                (log_z, r) = weights(d, gamma, &lambda, value);
                continue;
            }
            return Ok(Solution {
                iterations,
                lambda: std::array::from_fn(|i| lambda[i]),
                hessian_inverse: inverse,
            });
        }
        if iterations >= MAX_NEWTON_ITERATIONS {
            return Err(LmeFailure::NotConverged {
                iterations,
                residual: r_norm,
            });
        }
        iterations += 1;
        let cholesky = hessian
            .cholesky()
            .or_else(|| (hessian + SMatrix::<f64, D, D>::identity() * r_norm).cholesky());
        let mut step = match cholesky {
            Some(c) => -c.solve(&r),
            None => return Err(LmeFailure::Singular),
        };
        // Near a face J is nearly singular across it and a full Newton step can fly far past
        // the solution: cap its length so the iterates (not only the values of log Z) stay
        // tame, and |lambda| > LAMBDA_LIMIT keeps meaning "no solution".
        let step_norm = step.norm();
        if step_norm > MAX_STEP {
            step *= MAX_STEP / step_norm;
        }
        if r_norm > LINE_SEARCH_ABOVE {
            // Armijo backtracking on the convex log Z.
            let slope = r.dot(&step);
            let mut t = 1.0;
            loop {
                let trial = lambda + step * t;
                let (trial_log_z, trial_r) = weights(d, gamma, &trial, value);
                if trial_log_z <= log_z + 1e-4 * t * slope || t < 1e-8 {
                    lambda = trial;
                    log_z = trial_log_z;
                    r = trial_r;
                    break;
                }
                t *= 0.5;
            }
        } else {
            lambda += step;
            (log_z, r) = weights(d, gamma, &lambda, value);
        }
        let lambda_norm = lambda.norm();
        // Written negated on purpose: a NaN norm must fail too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(lambda_norm <= LAMBDA_LIMIT) {
            return Err(LmeFailure::OutsideHull {
                lambda_h: lambda_norm,
            });
        }
    }
}

/// N_a at `lambda` into `value`; returns (log Z, r).
fn weights<const D: usize>(
    d: &[[f64; D]],
    gamma: f64,
    lambda: &SVector<f64, D>,
    value: &mut [f64],
) -> (f64, SVector<f64, D>) {
    let mut largest = f64::NEG_INFINITY;
    for (a, da) in d.iter().enumerate() {
        let e = exponent(da, gamma, lambda);
        value[a] = e;
        largest = largest.max(e);
    }
    let mut z = 0.0;
    for v in value.iter_mut().take(d.len()) {
        *v = (*v - largest).exp();
        z += *v;
    }
    let mut r = SVector::<f64, D>::zeros();
    for (a, da) in d.iter().enumerate() {
        value[a] /= z;
        for i in 0..D {
            r[i] += value[a] * da[i];
        }
    }
    (largest + z.ln(), r)
}

#[inline]
fn exponent<const D: usize>(da: &[f64; D], gamma: f64, lambda: &SVector<f64, D>) -> f64 {
    let mut e = 0.0;
    for i in 0..D {
        e += da[i] * (lambda[i] - gamma * da[i]);
    }
    e
}

fn hessian<const D: usize>(
    d: &[[f64; D]],
    value: &[f64],
    r: &SVector<f64, D>,
) -> SMatrix<f64, D, D> {
    let mut j = SMatrix::<f64, D, D>::zeros();
    for (a, da) in d.iter().enumerate() {
        for p in 0..D {
            for q in p..D {
                j[(p, q)] += value[a] * da[p] * da[q];
            }
        }
    }
    for p in 0..D {
        for q in p..D {
            j[(p, q)] -= r[p] * r[q];
            j[(q, p)] = j[(p, q)];
        }
    }
    j
}

/// Support radius R = h sqrt(-ln tol / gamma), m.
pub fn support_radius(h_m: f64, gamma: f64, tolerance: f64) -> f64 {
    h_m * (-tolerance.ln() / gamma).sqrt()
}

/// The spacing an evaluation point uses: h sets beta = gamma / h^2, its gradient enters
/// grad N, and `reach_m` (>= h) sets the support radius R = reach sqrt(-ln tol / gamma).
/// Nodes inside `hull_box_m` (the point's octree leaf) are in the support whatever their
/// distance, so the point is always inside its nodes' hull.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalSpacing {
    /// h, m.
    pub h_m: f64,
    /// grad h, dimensionless.
    pub gradient: DVec3,
    /// Spacing the support radius is computed from, m.
    pub reach_m: f64,
    /// (min, max) corners of a box whose nodes always join the support, m.
    pub hull_box_m: Option<(DVec3, DVec3)>,
}

impl LocalSpacing {
    /// A constant spacing h (no gradient, reach h).
    pub fn uniform(h_m: f64) -> LocalSpacing {
        LocalSpacing {
            h_m,
            gradient: DVec3::ZERO,
            reach_m: h_m,
            hull_box_m: None,
        }
    }
}

/// LME parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LmeParams {
    /// Locality gamma (beta = gamma / h^2), dimensionless.
    pub gamma: f64,
    /// Support tolerance (see `DEFAULT_TOLERANCE`).
    pub tolerance: f64,
}

impl Default for LmeParams {
    fn default() -> Self {
        LmeParams::for_gamma(DEFAULT_GAMMA)
    }
}

/// Smallest support radius, in units of h, that `for_gamma` allows (the nearest-neighbour
/// distance of the node lattice). The hull is not this radius's job: the nodes of the point's
/// own leaf always join its support (`points::spacing`, `LocalSpacing::hull_box_m`).
/// At gamma >= 10 with this floor the support is the leaf's own nodes: on a uniform leaf LME
/// over its 8 corners is exactly trilinear (the prior and the exponential family both factor over the axes), so
/// the discretization meets Q1 there, and differs from it only at the 2:1 transitions.
/// Chosen by measurement: docs/decisions/0002-lme-support-tolerance.md.
pub const MIN_SUPPORT_REACH: f64 = 1.0;

impl LmeParams {
    /// `DEFAULT_TOLERANCE`, lowered for large gamma so that R >= `MIN_SUPPORT_REACH` h
    /// (gamma 5 -> tol 1e-4, R 1.36 h; gamma 8 -> 1e-4, R 1.07 h; gamma 10 -> 4.5e-5, R 1 h).
    pub fn for_gamma(gamma: f64) -> LmeParams {
        let reach2 = MIN_SUPPORT_REACH * MIN_SUPPORT_REACH;
        let tolerance = DEFAULT_TOLERANCE.min((-gamma * reach2).exp());
        LmeParams { gamma, tolerance }
    }
}

/// Per-thread buffers for [`ShapeFunctions::evaluate`], reused across points so the inner loop
/// does not allocate.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    /// Supporting node indices of the last evaluation (ascending).
    pub node: Vec<u32>,
    /// N_a of the last evaluation, aligned with `node`.
    pub value: Vec<f64>,
    /// grad N_a, 1/m, aligned with `node` (filled only when gradients were asked for).
    pub gradient: Vec<DVec3>,
    /// Newton iterations of the last evaluation.
    pub iterations: usize,
    candidates: Vec<u32>,
    stack: Vec<u32>,
    // Scaled offsets per dimension, as the arrays of the dimension-generic `solve`.
    d3: Vec<[f64; 3]>,
    d2: Vec<[f64; 2]>,
    d1: Vec<[f64; 1]>,
}

/// Whether to compute gradients as well as values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Want {
    Values,
    ValuesAndGradients,
}

/// LME shape functions over a fixed node set inside an axis-aligned box.
#[derive(Clone, Debug)]
pub struct ShapeFunctions {
    pub params: LmeParams,
    pub box_min_m: DVec3,
    pub box_max_m: DVec3,
    position: Vec<DVec3>,
    tree: KdTree,
}

impl ShapeFunctions {
    pub fn new(
        node_position: &[DVec3],
        box_min_m: DVec3,
        box_max_m: DVec3,
        params: LmeParams,
    ) -> ShapeFunctions {
        ShapeFunctions {
            params,
            box_min_m,
            box_max_m,
            position: node_position.to_vec(),
            tree: KdTree::new(node_position),
        }
    }

    pub fn node_positions(&self) -> &[DVec3] {
        &self.position
    }

    /// Evaluate at `x_m` (inside the box or exactly on its faces) with the local `spacing`. A
    /// coordinate exactly equal to a face's coordinate puts the point on that face and the face
    /// nodes alone support it (see the module doc). Results go to `scratch.node`, `.value` and,
    /// for interior points with `Want::ValuesAndGradients`, `.gradient`; on a face the
    /// gradients are left empty.
    /// The supporting nodes of `x_m` into `scratch.node` (ascending): all nodes within the
    /// support radius, restricted to the face(s) the point lies exactly on. Returns the face
    /// constraints (the fixed coordinate per axis). `evaluate` calls this first, so the count
    /// it leaves in `scratch.node` is the row length `evaluate` will produce.
    pub fn find_support(
        &self,
        x_m: DVec3,
        spacing: &LocalSpacing,
        scratch: &mut Scratch,
    ) -> Result<[Option<f64>; 3], LmeFailure> {
        let h_m = spacing.h_m;
        let finite = x_m.is_finite()
            && h_m.is_finite()
            && h_m > 0.0
            && spacing.reach_m.is_finite()
            && spacing.gradient.is_finite();
        if !finite {
            return Err(LmeFailure::NonFinite);
        }
        let radius = support_radius(
            spacing.reach_m.max(h_m),
            self.params.gamma,
            self.params.tolerance,
        );
        self.tree
            .within(x_m, radius, &mut scratch.candidates, &mut scratch.stack);
        if let Some((lo, hi)) = spacing.hull_box_m {
            // The box's nodes (found from the ball around its centre, `scratch.node` as the
            // buffer), merged into the ascending candidate list.
            let centre = 0.5 * (lo + hi);
            let slack = 1e-9 * (hi - lo);
            let half_diagonal = (0.5 * (hi - lo) + slack).length();
            self.tree
                .within(centre, half_diagonal, &mut scratch.node, &mut scratch.stack);
            let before = scratch.candidates.len();
            for &n in &scratch.node {
                let p = self.position[n as usize];
                if p.cmpge(lo - slack).all() && p.cmple(hi + slack).all() {
                    scratch.candidates.push(n);
                }
            }
            if scratch.candidates.len() > before {
                scratch.candidates.sort_unstable();
                scratch.candidates.dedup();
            }
        }
        // Axes on which the point sits exactly on a face, and that face's coordinate.
        let fixed = self.face_constraints(x_m);
        scratch.node.clear();
        for &n in &scratch.candidates {
            let p = self.position[n as usize];
            if (0..3).all(|a| fixed[a].is_none_or(|c| p[a] == c)) {
                scratch.node.push(n);
            }
        }
        if scratch.node.is_empty() {
            return Err(LmeFailure::NoNodes);
        }
        Ok(fixed)
    }

    pub fn evaluate(
        &self,
        x_m: DVec3,
        spacing: &LocalSpacing,
        want: Want,
        scratch: &mut Scratch,
    ) -> Result<(), LmeFailure> {
        let fixed = self.find_support(x_m, spacing, scratch)?;
        self.evaluate_on_support(x_m, spacing, fixed, want, scratch)
    }

    /// The face constraints of a point (see `find_support`).
    pub fn face_constraints(&self, x_m: DVec3) -> [Option<f64>; 3] {
        let mut fixed: [Option<f64>; 3] = [None; 3];
        for a in 0..3 {
            if x_m[a] == self.box_min_m[a] {
                fixed[a] = Some(self.box_min_m[a]);
            } else if x_m[a] == self.box_max_m[a] {
                fixed[a] = Some(self.box_max_m[a]);
            }
        }
        fixed
    }

    /// `evaluate` on the support already in `scratch.node` (as left by `find_support` for the
    /// same point and spacing), with that point's face constraints `fixed`.
    pub fn evaluate_on_support(
        &self,
        x_m: DVec3,
        spacing: &LocalSpacing,
        fixed: [Option<f64>; 3],
        want: Want,
        scratch: &mut Scratch,
    ) -> Result<(), LmeFailure> {
        let h_m = spacing.h_m;
        let spacing_gradient = spacing.gradient;
        scratch.value.clear();
        scratch.gradient.clear();
        if scratch.node.is_empty() {
            return Err(LmeFailure::NoNodes);
        }
        let free: FreeAxes = free_axes(&fixed);
        let n = scratch.node.len();
        scratch.value.resize(n, 0.0);
        let inv_h = 1.0 / h_m;
        let gamma = self.params.gamma;
        match free.count {
            3 => {
                scratch.d3.clear();
                for &a in &scratch.node {
                    scratch
                        .d3
                        .push(((x_m - self.position[a as usize]) * inv_h).to_array());
                }
                let solution = solve::<3>(&scratch.d3, gamma, &mut scratch.value)?;
                scratch.iterations = solution.iterations;
                if want == Want::ValuesAndGradients {
                    gradients(
                        &scratch.d3,
                        &scratch.value,
                        &solution.hessian_inverse,
                        gamma,
                        inv_h,
                        spacing_gradient,
                        &mut scratch.gradient,
                    );
                }
            }
            2 => {
                let (u, v) = (free.axes[0], free.axes[1]);
                scratch.d2.clear();
                for &a in &scratch.node {
                    let p = self.position[a as usize];
                    scratch
                        .d2
                        .push([(x_m[u] - p[u]) * inv_h, (x_m[v] - p[v]) * inv_h]);
                }
                scratch.iterations = solve::<2>(&scratch.d2, gamma, &mut scratch.value)?.iterations;
            }
            1 => {
                let u = free.axes[0];
                scratch.d1.clear();
                for &a in &scratch.node {
                    let p = self.position[a as usize];
                    scratch.d1.push([(x_m[u] - p[u]) * inv_h]);
                }
                scratch.iterations = solve::<1>(&scratch.d1, gamma, &mut scratch.value)?.iterations;
            }
            _ => {
                // A corner: the corner node alone (the only node on all three planes).
                if n != 1 {
                    return Err(LmeFailure::Singular);
                }
                scratch.value[0] = 1.0;
                scratch.iterations = 0;
            }
        }
        Ok(())
    }
}

/// grad N_a = -(N_a / h) [J^-1 d_a + 2 gamma (c . J^-1 d_a - |d_a|^2 + m) grad h], scaled
/// d_a = (x - x_a) / h, m = sum N |d|^2, c = sum N d (|d|^2 - m). The first term is the
/// constant-beta gradient of docs/method.md section 2; the second is the d beta / dx term for
/// beta(x) = gamma / h(x)^2 (differentiate N_a = exp(f_a) / Z with f_a = -beta |x - x_a|^2 +
/// lambda . (x - x_a) and the condition r = 0). Both keep sum grad N = 0 and
/// sum x_a (x) grad N_a = I exactly.
fn gradients(
    d: &[[f64; 3]],
    value: &[f64],
    hessian_inverse: &SMatrix<f64, 3, 3>,
    gamma: f64,
    inv_h: f64,
    spacing_gradient: DVec3,
    out: &mut Vec<DVec3>,
) {
    let m_inv = hessian_inverse;
    let mut second_moment = 0.0;
    for (a, da) in d.iter().enumerate() {
        second_moment += value[a] * DVec3::from(*da).length_squared();
    }
    let mut c = DVec3::ZERO;
    for (a, da) in d.iter().enumerate() {
        let da = DVec3::from(*da);
        c += value[a] * (da.length_squared() - second_moment) * da;
    }
    let has_gradient = spacing_gradient != DVec3::ZERO;
    for (a, da) in d.iter().enumerate() {
        let jd = DVec3::from_array(
            [0, 1, 2]
                .map(|i| m_inv[(i, 0)] * da[0] + m_inv[(i, 1)] * da[1] + m_inv[(i, 2)] * da[2]),
        );
        let s = -value[a] * inv_h;
        let mut g = s * jd;
        if has_gradient {
            let bracket = c.dot(jd) - DVec3::from(*da).length_squared() + second_moment;
            g += s * 2.0 * gamma * bracket * spacing_gradient;
        }
        out.push(g);
    }
}

struct FreeAxes {
    count: usize,
    axes: [usize; 3],
}

fn free_axes(fixed: &[Option<f64>; 3]) -> FreeAxes {
    let mut out = FreeAxes {
        count: 0,
        axes: [0; 3],
    };
    for (a, f) in fixed.iter().enumerate() {
        if f.is_none() {
            out.axes[out.count] = a;
            out.count += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_dimensional_midpoint_is_symmetric() {
        let d = [[0.5], [-0.5], [1.5], [-1.5]];
        let mut value = [0.0; 4];
        let s = solve::<1>(&d, 1.8, &mut value).unwrap();
        assert!((value[0] - value[1]).abs() < 1e-15);
        assert!(s.lambda[0].abs() < 1e-12);
    }

    #[test]
    fn point_outside_the_hull_is_reported() {
        // All nodes on one side of the point.
        let d = [[0.5], [1.5], [2.5]];
        let mut value = [0.0; 3];
        let err = solve::<1>(&d, 1.8, &mut value).unwrap_err();
        assert!(matches!(
            err,
            LmeFailure::OutsideHull { .. } | LmeFailure::NotConverged { .. }
        ));
        assert!(value.iter().all(|v| v.is_finite()));
    }
}
