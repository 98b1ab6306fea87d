//! Face conditions: a convection coefficient of zero or more (the kernel used to turn a
//! negative one into 0 without a word), an emissivity in [0, 1] (one of 5 was used as given),
//! and absolute ambient and fixed temperatures.

use super::refusal;
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::bounds::temperature_problem;
use crate::plan::Plan;

/// Face names in the order of `Boundaries::faces`, as the plan's fields spell them.
const FACES: [&str; 6] = ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"];

pub(super) fn faces_are_physical(plan: &Plan, out: &mut Vec<Diagnostic>) {
    for (face, name) in plan.boundaries.faces().iter().zip(FACES) {
        let th = &face.thermal;
        let field = |what: &str| format!("boundaries.{name}.thermal.{what}");
        let h = th.convection_w_per_m2_k;
        if !(h.is_finite() && h >= 0.0) {
            out.push(refusal(
                Code::NonPositive,
                &[&field("convection_w_per_m2_k")],
                format!(
                    "face {name}: convection coefficient {h} W/(m^2 K) must be zero or positive"
                ),
                "use 0 for no convection; still air gives about 10 W/(m^2 K)",
            ));
        }
        let e = th.emissivity;
        if !(0.0..=1.0).contains(&e) {
            out.push(refusal(
                Code::OutOfRange,
                &[&field("emissivity")],
                format!("face {name}: emissivity {e} must lie in [0, 1]"),
                "emissivity is a fraction: 0 for none, 0.3 to 0.5 for bare metal",
            ));
        }
        let temperatures = [
            ("ambient_k", Some(th.ambient_k)),
            ("fixed_temperature_k", th.fixed_temperature_k),
        ];
        for (what, value) in temperatures {
            if let Some(problem) = value.and_then(temperature_problem) {
                out.push(refusal(
                    Code::NonPositive,
                    &[&field(what)],
                    format!("face {name}: {what} out of range: {problem}"),
                    "give temperatures in kelvin, e.g. 293 K",
                ));
            }
        }
    }
}
