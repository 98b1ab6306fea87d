//! The plan a command works on: a plan JSON (as `hotm plan --json` writes), validated like a
//! compiled one, or a recipe compiled with its overrides; diagnostics are printed. Shared by
//! `hotm run` and `hotm study`.

use super::args::RecipeInput;
use super::report::{self, cannot_read, load_error, Failed, Problem};
use hotm::plan::Plan;
use hotm::{Code, FsWorld, Override};

/// The plan of `input` (its overrides already parsed), or the failure reported.
pub fn load_plan(input: &RecipeInput, overrides: &[Override], color: bool) -> Result<Plan, Failed> {
    let file = input.file.as_path();
    if file.extension().is_some_and(|e| e == "json") {
        let text = std::fs::read_to_string(file).map_err(|e| cannot_read(file, e).report())?;
        if !overrides.is_empty() {
            return Err(Problem::new(
                Code::Usage,
                "`--set` applies to recipes; a plan file has no `let`s to override",
            )
            .report());
        }
        let plan = serde_json::from_str::<Plan>(&text).map_err(|e| {
            Problem::new(
                Code::PlanFile,
                format!("{} is not a hotm plan: {e}", file.display()),
            )
            .report()
        })?;
        // A plan file is input like a recipe: the checks the compiler runs on what it compiled.
        let found = hotm::plan::validate(&plan);
        report::print_diagnostics(&found, &hotm::Sources::default(), color);
        if hotm::diagnostic::has_errors(&found) {
            return Err(report::refused(&found));
        }
        return Ok(plan);
    }
    let compiled = hotm::compile_file(&FsWorld, file, overrides, input.scene.as_deref())
        .map_err(|e| load_error(&e).report())?;
    report::print_diagnostics(&compiled.diagnostics, &compiled.sources, color);
    compiled
        .plan
        .ok_or_else(|| report::refused(&compiled.diagnostics))
}
