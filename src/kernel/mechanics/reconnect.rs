//! Reconnection (docs/method.md sections 1 and 3, step 5): as the points move, search each
//! material point's supporting nodes again around its current position and re-solve its LME
//! functions there (`kernel::lme`, `kernel::search` through `lme::ShapeFunctions`).
//!
//! A point is re-solved when its support has deformed by more than a fraction of its spacing
//! since its last solve: `|dF_since - I| R > fraction h` (R the support radius), i.e. the
//! farthest support node has moved by that much relative to the point. Between re-solves the
//! gradients are pushed forward (`points`). The current spacing of a point is its reference
//! spacing carried by the motion: `h = J^(1/3) h_0(X)`, `grad h = J^(1/3) F^-T grad_X h_0`,
//! reach scaled alike, so an undeformed body re-solves to exactly the functions of the build.
//! The nodes of the point's original octree leaf (the build's hull box, which keeps the point
//! inside its nodes' hull) stay in its support whatever their distance.

use super::points::PointState;
use super::tensor::{distance_from_identity, mat_vec};
use crate::kernel::discretization::{Discretization, Supports};
use crate::kernel::lme::{
    support_radius, LmeFailure, LmeParams, LocalSpacing, Scratch, ShapeFunctions, Want,
};
use crate::kernel::parallel::Parallelism;
use glam::DVec3;
use rayon::prelude::*;

/// What reconnection needs to know about the reference configuration.
#[derive(Clone, Debug)]
pub struct Reconnection {
    pub params: LmeParams,
    /// The build's spacing at each reference point.
    reference_spacing: Vec<LocalSpacing>,
    /// Per point, the nodes of its build hull box (CSR).
    hull_offsets: Vec<u32>,
    hull_nodes: Vec<u32>,
    /// Support radius R of each point's reference spacing, m (`needs`).
    resolve_radius_m: Vec<f64>,
    /// See the module doc.
    pub fraction: f64,
}

type Row = (Vec<u32>, Vec<f64>, Vec<DVec3>);

impl Reconnection {
    /// From the built discretization (reference configuration) and the spacing function the
    /// build used (`build::LmeEvaluator::local_spacing_at`).
    pub fn new(
        disc: &Discretization,
        spacing: &(dyn Fn(DVec3) -> LocalSpacing + Sync),
        params: LmeParams,
        fraction: f64,
    ) -> Reconnection {
        let reference_spacing: Vec<LocalSpacing> =
            disc.points.position.iter().map(|&x| spacing(x)).collect();
        let s = &disc.point_supports;
        let mut hull_offsets = vec![0u32];
        let mut hull_nodes = Vec::new();
        for (p, sp) in reference_spacing.iter().enumerate() {
            if let Some((lo, hi)) = sp.hull_box_m {
                let slack = 1e-9 * (hi - lo);
                for k in s.row(p) {
                    let x = disc.nodes.position[s.node[k] as usize];
                    if x.cmpge(lo - slack).all() && x.cmple(hi + slack).all() {
                        hull_nodes.push(s.node[k]);
                    }
                }
            }
            hull_offsets.push(hull_nodes.len() as u32);
        }
        let resolve_radius_m = reference_spacing
            .iter()
            .map(|sp| support_radius(sp.reach_m.max(sp.h_m), params.gamma, params.tolerance))
            .collect();
        Reconnection {
            params,
            resolve_radius_m,
            reference_spacing,
            hull_offsets,
            hull_nodes,
            fraction,
        }
    }

    /// Reference spacing h_0 of point p, m.
    pub fn reference_spacing_m(&self, p: usize) -> f64 {
        self.reference_spacing[p].h_m
    }

    /// Whether point p's support deformed enough to re-solve.
    pub fn needs(&self, p: usize, point: &PointState) -> bool {
        distance_from_identity(&point.since_solve) * self.resolve_radius_m[p]
            > self.fraction * self.reference_spacing[p].h_m
    }

    /// The current spacing of point p (module doc).
    pub fn current_spacing(&self, p: usize, point: &PointState) -> LocalSpacing {
        let sp = &self.reference_spacing[p];
        let s = point.jacobian.cbrt();
        let f_inv_t = point
            .deformation
            .try_inverse()
            .map(|m| m.transpose())
            .unwrap_or_else(super::tensor::Mat3::identity);
        LocalSpacing {
            h_m: s * sp.h_m,
            gradient: s * mat_vec(&f_inv_t, sp.gradient),
            reach_m: s * sp.reach_m,
            hull_box_m: None,
        }
    }

    fn solve_point(
        &self,
        shape: &ShapeFunctions,
        p: usize,
        point: &PointState,
        scratch: &mut Scratch,
    ) -> Result<Row, LmeFailure> {
        let spacing = self.current_spacing(p, point);
        let x = point.position_m;
        let fixed = shape.find_support(x, &spacing, scratch)?;
        let hull =
            &self.hull_nodes[self.hull_offsets[p] as usize..self.hull_offsets[p + 1] as usize];
        if !hull.is_empty() {
            scratch.node.extend_from_slice(hull);
            scratch.node.sort_unstable();
            scratch.node.dedup();
        }
        shape.evaluate_on_support(x, &spacing, fixed, Want::ValuesAndGradients, scratch)?;
        Ok((
            scratch.node.clone(),
            scratch.value.clone(),
            scratch.gradient.clone(),
        ))
    }

    /// Re-solve the points with `which[p]` at their current positions over the nodes at
    /// `node_position_m`, rebuilding `supports` (other rows kept). Resets their
    /// `since_solve`. Returns the number re-solved, or the first failing point.
    pub fn resolve(
        &self,
        par: Parallelism,
        node_position_m: &[DVec3],
        points: &mut [PointState],
        which: &[bool],
        supports: &mut Supports,
    ) -> Result<usize, (usize, LmeFailure)> {
        // An unbounded box: moved points are never "on a face" (that restriction is for the
        // heat fluxes' surface points).
        let shape = ShapeFunctions::new(
            node_position_m,
            DVec3::NEG_INFINITY,
            DVec3::INFINITY,
            self.params,
        );
        // Only the flagged points are solved (usually one or two per event); the other rows
        // are copied in runs.
        let chosen: Vec<usize> = (0..points.len()).filter(|&p| which[p]).collect();
        let work = |scratch: &mut Scratch, &p: &usize| -> Result<Row, (usize, LmeFailure)> {
            self.solve_point(&shape, p, &points[p], scratch)
                .map_err(|e| (p, e))
        };
        let rows: Vec<Result<Row, (usize, LmeFailure)>> = match par {
            Parallelism::Serial => {
                let mut scratch = Scratch::default();
                chosen.iter().map(|p| work(&mut scratch, p)).collect()
            }
            Parallelism::Rayon => chosen.par_iter().map_init(Scratch::default, work).collect(),
        };
        let mut new = Supports {
            offsets: Vec::with_capacity(supports.offsets.len()),
            node: Vec::with_capacity(supports.node.len()),
            value: Vec::with_capacity(supports.value.len()),
            gradient: Vec::with_capacity(supports.gradient.len()),
        };
        new.offsets.push(0);
        let mut count = 0;
        let mut next = 0;
        for (&p, row) in chosen.iter().zip(rows) {
            let (node, value, gradient) = row?;
            copy_rows(supports, next..p, &mut new);
            new.node.extend_from_slice(&node);
            new.value.extend_from_slice(&value);
            new.gradient.extend_from_slice(&gradient);
            new.offsets.push(new.node.len() as u32);
            points[p].since_solve = super::tensor::Mat3::identity();
            count += 1;
            next = p + 1;
        }
        copy_rows(supports, next..points.len(), &mut new);
        *supports = new;
        Ok(count)
    }
}

/// Append rows `rows` of `from` to `to` unchanged (one copy per array).
fn copy_rows(from: &Supports, rows: std::ops::Range<usize>, to: &mut Supports) {
    if rows.is_empty() {
        return;
    }
    let (first, last) = (from.offsets[rows.start], from.offsets[rows.end]);
    let entries = first as usize..last as usize;
    let base = to.node.len() as u32;
    to.node.extend_from_slice(&from.node[entries.clone()]);
    to.value.extend_from_slice(&from.value[entries.clone()]);
    to.gradient.extend_from_slice(&from.gradient[entries]);
    to.offsets.extend(
        from.offsets[rows.start + 1..=rows.end]
            .iter()
            .map(|&o| base + (o - first)),
    );
}
