//! Every case of the grid compiled to its plan before anything runs, with the recipe's
//! hatching layer thickness. A case whose recipe or plan has errors (its varied value out of
//! range, a plan `plan::validate` refuses) is set aside as refused and the others go on; only
//! a sweep in which no case compiles stops here.

use super::error::SweepError;
use super::grid::CaseSpec;
use crate::compile::Limits;
use crate::diagnostic::{has_errors, Code, Diagnostic};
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

/// A case the compiler refused: not run, reported with its first error.
#[derive(Clone, Debug)]
pub struct RefusedCase {
    pub spec: CaseSpec,
    /// The first error's code (`amr::out_of_range`, `amr::coarse_resolution`, ...).
    pub code: Code,
    /// The first error's message and what to try.
    pub diagnostic: String,
}

/// Every case compiled or refused, and the first compiled case's warnings (the others repeat
/// them).
#[derive(Debug)]
pub struct CompiledSweep {
    pub cases: Vec<CompiledCase>,
    /// The cases whose recipe or plan has errors, in case order.
    pub refused: Vec<RefusedCase>,
    pub warnings: Vec<Diagnostic>,
    pub sources: Sources,
}

/// Compile every case up front. A case with errors is refused (its first error kept) and the
/// others compile; when no case compiles, the first case's diagnostics stop the sweep
/// (`SweepError::Recipe`), since then the recipe itself, not one varied value, is at fault.
/// Each case is held to the step and disk limits of [`Limits::default`].
pub fn compile_cases(
    world: &dyn World,
    path: &Path,
    scene: Option<&str>,
    specs: Vec<CaseSpec>,
) -> Result<CompiledSweep, SweepError> {
    compile_cases_with(world, path, scene, specs, &Limits::default())
}

/// [`compile_cases`] with each case held to `limits` (`--max-steps`, `--max-disk`): a case
/// over a limit is refused with its code like a case with a recipe error.
pub fn compile_cases_with(
    world: &dyn World,
    path: &Path,
    scene: Option<&str>,
    specs: Vec<CaseSpec>,
    limits: &Limits,
) -> Result<CompiledSweep, SweepError> {
    let mut cases = Vec::with_capacity(specs.len());
    let mut refused = Vec::new();
    let mut first: Option<(Vec<Diagnostic>, Sources)> = None;
    let mut first_refusal: Option<SweepError> = None;
    for spec in specs {
        let loaded = crate::load(world, path, &spec.overrides)?;
        let (plan, found) = crate::compile_with(&loaded, scene, limits);
        let mut diagnostics = loaded.diagnostics.clone();
        diagnostics.extend(found);
        crate::sort_diagnostics(&mut diagnostics);
        let Some(plan) = plan.filter(|_| !has_errors(&diagnostics)) else {
            refused.push(refusal(&spec, &diagnostics));
            if first_refusal.is_none() {
                first_refusal = Some(SweepError::Recipe {
                    case: Some(spec.index),
                    overrides: spec.overrides,
                    diagnostics,
                    sources: loaded.sources,
                });
            }
            continue;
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
    if cases.is_empty() {
        if let Some(error) = first_refusal {
            return Err(error);
        }
    }
    let (warnings, sources) = first.unwrap_or_default();
    Ok(CompiledSweep {
        cases,
        refused,
        warnings,
        sources,
    })
}

/// A refused case with its first error: the message, the label at fault in parentheses
/// (`1.4 is outside [0, 1]`), then the help after `; `.
fn refusal(spec: &CaseSpec, diagnostics: &[Diagnostic]) -> RefusedCase {
    let first = diagnostics.iter().find(|d| d.is_error());
    let diagnostic = match first {
        Some(d) => {
            let mut text = d.message.clone();
            if let Some(label) = d.primary.as_ref().filter(|l| !l.text.is_empty()) {
                text.push_str(&format!(" ({})", label.text));
            }
            if let Some(help) = &d.help {
                text.push_str(&format!("; {help}"));
            }
            text
        }
        None => "the case does not compile".to_string(),
    };
    RefusedCase {
        spec: spec.clone(),
        code: first.map_or(Code::Syntax, |d| d.code),
        diagnostic,
    }
}

/// The layer thickness of the first hatching in a scan, m (a thickness of 0 means none given).
fn hatch_layer_thickness(scan: &ScanValue) -> Option<f64> {
    match scan {
        ScanValue::Hatch(h) => (h.layer_thickness_m > 0.0).then_some(h.layer_thickness_m),
        ScanValue::Sequence(parts, _) => parts.iter().find_map(hatch_layer_thickness),
        ScanValue::Path { .. } | ScanValue::Segments(..) => None,
    }
}
