//! Every case of the grid compiled to its plan before anything runs, with the recipe's
//! hatching layer thickness.

use super::error::SweepError;
use super::grid::CaseSpec;
use crate::diagnostic::{has_errors, Diagnostic};
use crate::lang::recipe::ScanValue;
use crate::{Plan, Sources, World};
use std::path::Path;

/// A case compiled to its plan.
#[derive(Clone, Debug)]
pub struct CompiledCase {
    pub spec: CaseSpec,
    pub plan: Plan,
    /// Layer thickness of the recipe's hatching, m (None for tracks and paths).
    pub recipe_layer_thickness_m: Option<f64>,
}

/// Every case compiled, and the first case's warnings (the others repeat them).
#[derive(Debug)]
pub struct CompiledSweep {
    pub cases: Vec<CompiledCase>,
    pub warnings: Vec<Diagnostic>,
    pub sources: Sources,
}

/// Compile every case up front (a recipe error in any case stops the sweep before it runs).
pub fn compile_cases(
    world: &dyn World,
    path: &Path,
    scene: Option<&str>,
    specs: Vec<CaseSpec>,
) -> Result<CompiledSweep, SweepError> {
    let mut cases = Vec::with_capacity(specs.len());
    let mut first: Option<(Vec<Diagnostic>, Sources)> = None;
    for spec in specs {
        let loaded = crate::load(world, path, &spec.overrides)?;
        let (plan, found) = crate::compile(&loaded, scene);
        let mut diagnostics = loaded.diagnostics.clone();
        diagnostics.extend(found);
        crate::sort_diagnostics(&mut diagnostics);
        let Some(plan) = plan.filter(|_| !has_errors(&diagnostics)) else {
            return Err(SweepError::Recipe {
                case: Some(spec.index),
                overrides: spec.overrides,
                diagnostics,
                sources: loaded.sources,
            });
        };
        let recipe_layer_thickness_m = loaded
            .recipe
            .scenes
            .iter()
            .find(|s| s.name.value == plan.scene)
            .and_then(|s| hatch_layer_thickness(&s.scan));
        if first.is_none() {
            first = Some((diagnostics, loaded.sources));
        }
        cases.push(CompiledCase {
            spec,
            plan,
            recipe_layer_thickness_m,
        });
    }
    let (warnings, sources) = first.unwrap_or_default();
    Ok(CompiledSweep {
        cases,
        warnings,
        sources,
    })
}

/// The layer thickness of the first hatching in a scan, m (a thickness of 0 means none given).
fn hatch_layer_thickness(scan: &ScanValue) -> Option<f64> {
    match scan {
        ScanValue::Hatch(h) => (h.layer_thickness_m > 0.0).then_some(h.layer_thickness_m),
        ScanValue::Sequence(parts, _) => parts.iter().find_map(hatch_layer_thickness),
        ScanValue::Path { .. } | ScanValue::Segments(..) => None,
    }
}
