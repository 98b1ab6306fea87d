//! A nodal field evaluated between points with the shape functions, `f(x) = sum_a N_a(x) f_a`,
//! and isotherm crossings along straight lines located by bisection to a small fraction of
//! the sampling step (the field is continuous along the line for Q1 and LME alike).

use crate::kernel::discretization::ShapeEvaluator;
use glam::DVec3;

/// A nodal field and the shape functions to evaluate it anywhere in the body.
pub struct FieldProbe<'a> {
    pub shapes: &'a dyn ShapeEvaluator,
    pub values: &'a [f64],
    scratch: Vec<(u32, f64)>,
    /// Evaluations done (for cost reports).
    pub evaluations: usize,
}

impl<'a> FieldProbe<'a> {
    pub fn new(shapes: &'a dyn ShapeEvaluator, values: &'a [f64]) -> Self {
        FieldProbe {
            shapes,
            values,
            scratch: Vec::new(),
            evaluations: 0,
        }
    }

    /// Field value at `x`, or None outside the body (or where shapes cannot be evaluated).
    pub fn at(&mut self, x: DVec3) -> Option<f64> {
        self.evaluations += 1;
        self.shapes.values_at(x, &mut self.scratch).ok()?;
        Some(
            self.scratch
                .iter()
                .map(|&(a, n)| n * self.values[a as usize])
                .sum(),
        )
    }

    /// Value along the ray `origin + s dir` (None outside).
    pub fn on_ray(&mut self, origin: DVec3, dir: DVec3, s: f64) -> Option<f64> {
        self.at(origin + s * dir)
    }

    /// Walking from `s0` (where the field is >= `level`) in steps of `step` (signed), the first
    /// parameter where the field drops below `level` (or leaves the body), refined by bisection
    /// to `step * 1e-5`. Returns the last parameter at or above the level; stops after
    /// `max_steps`.
    pub fn crossing(
        &mut self,
        origin: DVec3,
        dir: DVec3,
        s0: f64,
        step: f64,
        level: f64,
        max_steps: usize,
    ) -> f64 {
        let above = |p: &mut Self, s: f64| p.on_ray(origin, dir, s).is_some_and(|v| v >= level);
        let mut inside = s0;
        let mut outside = None;
        for i in 1..=max_steps {
            let s = s0 + step * i as f64;
            if above(self, s) {
                inside = s;
            } else {
                outside = Some(s);
                break;
            }
        }
        let Some(mut out) = outside else {
            return inside;
        };
        let mut inn = inside;
        while (out - inn).abs() > step.abs() * 1e-5 {
            let mid = 0.5 * (inn + out);
            if above(self, mid) {
                inn = mid;
            } else {
                out = mid;
            }
        }
        // Linear interpolation within the final bracket.
        match (self.on_ray(origin, dir, inn), self.on_ray(origin, dir, out)) {
            (Some(a), Some(b)) if a > b => inn + (a - level) / (a - b) * (out - inn),
            _ => inn,
        }
    }
}
