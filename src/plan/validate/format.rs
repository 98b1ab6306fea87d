//! The plan format: a plan written for another version of the format means other things by
//! its fields.

use super::refusal;
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::{Plan, PLAN_VERSION};

pub(super) fn version_is_known(plan: &Plan, out: &mut Vec<Diagnostic>) {
    if plan.version != PLAN_VERSION {
        out.push(refusal(
            Code::OutOfRange,
            &["version"],
            format!(
                "plan format version {} is not the version this hotm reads ({PLAN_VERSION})",
                plan.version
            ),
            "write the plan again with this hotm (`hotm plan RECIPE --json`)",
        ));
    }
}
