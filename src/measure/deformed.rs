//! Melt-pool extents on the current (deformed) configuration when the body moves
//! (mechanics on). The isotherm is located in the reference configuration, where the shape
//! functions and the section probes are defined (`line`, `melt_pool`); the points bounding
//! each extent are then carried to the current configuration by the motion,
//! `x = X + sum_a N_a(X) u_a` (u the nodal displacements, m), and the extent is measured
//! between the moved points: length along the track direction, width along the section's
//! normal, depth vertically from the moved surface point above the deepest point. The pool
//! boundary is a material surface at the instant it is measured (length: the instantaneous
//! field; width and depth: the peak-temperature envelope, read on the body as it is at the end
//! of the run), so this is its current size; the extreme points are those of the reference
//! search (their shift under a smooth motion changes the extent at second order). Metres.

use super::melt_pool::SectionExtent;
use crate::kernel::discretization::ShapeEvaluator;
use glam::DVec3;

/// Carries reference points to the current configuration.
pub struct Motion<'a> {
    pub shapes: &'a dyn ShapeEvaluator,
    /// Nodal displacements u_a, m.
    pub displacement_m: &'a [DVec3],
    scratch: Vec<(u32, f64)>,
}

impl<'a> Motion<'a> {
    pub fn new(shapes: &'a dyn ShapeEvaluator, displacement_m: &'a [DVec3]) -> Self {
        Motion {
            shapes,
            displacement_m,
            scratch: Vec::new(),
        }
    }

    /// `X + sum_a N_a(X) u_a`, or X itself where the shape functions cannot be evaluated
    /// (outside the body: nothing there moves with it).
    pub fn current(&mut self, x_m: DVec3) -> DVec3 {
        let mut x = x_m;
        if self.shapes.values_at(x_m, &mut self.scratch).is_ok() {
            for &(a, n) in &self.scratch {
                x += n * self.displacement_m[a as usize];
            }
        }
        x
    }

    /// The centreline length between the reference points `rear_m` and `front_m`, measured
    /// along `direction` (unit, in the x-y plane) after the motion, m.
    pub fn length_m(&mut self, rear_m: DVec3, front_m: DVec3, direction: DVec3) -> f64 {
        let (r, f) = (self.current(rear_m), self.current(front_m));
        (f - r).dot(direction)
    }

    /// Width (along `normal`, twice the one-sided extent when `symmetric`) and depth
    /// (vertical) of a reference section extent after the motion, m. An empty extent stays
    /// empty.
    pub fn section_m(
        &mut self,
        extent: &SectionExtent,
        normal: DVec3,
        symmetric: bool,
    ) -> (f64, f64) {
        let width = if extent.width_m > 0.0 {
            let [a, b] = extent.width_ends_m.map(|x| self.current(x));
            let span = (b - a).dot(normal);
            if symmetric {
                2.0 * span
            } else {
                span
            }
        } else {
            0.0
        };
        let depth = if extent.depth_m > 0.0 {
            let [top, bottom] = extent.depth_ends_m.map(|x| self.current(x));
            top.z - bottom.z
        } else {
            0.0
        };
        (width, depth)
    }
}
