//! hotm: a hot optimal transportation meshfree (HOTM) simulator for laser additive
//! manufacturing of metals.
//!
//! # Embedding hotm
//!
//! The names re-exported here are the library's surface; start with them. A recipe (`.amr`)
//! is loaded and checked ([`load`], [`load_text`], [`check`]), compiled to a [`Plan`]
//! ([`compile()`], [`compile_file`]; a plan read from JSON is checked with [`validate()`]), then
//! run: [`run`] returns the results, [`run_to_folder`] also writes every output the plan asks
//! for (field snapshots, probes, solidification, surface height, pictures, `summary.json`,
//! `plan.json` and the folder's `manifest.json`), exactly what `hotm run --out DIR` writes.
//! [`RunSettings`] says how to run (the kernel's [`RunOptions`]: threads, profile; a memory
//! limit); an [`Observer`] of your own (progress, say) sees the run's state ([`StepView`]) at
//! the start and after every accepted step. A [`RunReport`] holds the [`Simulation`] (the
//! kernel's [`RunResults`] with the [`MeltPool`], cooling rate and peak temperatures), the
//! [`Summary`] and the [`Manifest`] of what was written; a [`RunError`] says where a run
//! stopped. The writers are also usable alone: [`OutputFolder`] (a folder checked first, with
//! its manifest), [`RunWriters`] (an observer writing fields, probes and solidification).
//!
//! ```no_run
//! let recipe = r#"
//! use materials/in625
//! scene demo {
//!   domain { shape = box(1 mm, 0.5 mm, 0.25 mm)  material = in625  temperature = 293 K }
//!   resolution { finest = 20 um  coarsest = 160 um  refine_within = 100 um }
//!   laser { power = 150 W  radius = 60 um  absorptivity = 0.35 }
//!   scan = track(from = (-0.25 mm, 0 mm), to = (0.25 mm, 0 mm), speed = 0.8 m/s)
//!   until = scan_end
//!   output { melt_pool(isotherm = in625.solidus) }
//! }
//! "#;
//! let loaded = hotm::load_text(&hotm::FsWorld::default(), "demo.amr", recipe, &[]);
//! let (plan, diagnostics) = hotm::compile(&loaded, None);
//! let Some(plan) = plan else {
//!     panic!("{}", hotm::render(&diagnostics, &loaded.sources, false));
//! };
//! let settings = hotm::RunSettings::default();
//! let out = std::env::temp_dir().join("hotm-demo");
//! let report = hotm::run_to_folder(&plan, &settings, &mut hotm::NoObserver, &out).unwrap();
//! if let Some(pool) = &report.simulation.melt_pool {
//!     println!("melt pool length {:.1} um", pool.length_m * 1e6);
//! }
//! println!("wrote {:?}", report.manifest.map(|m| m.files));
//! ```
//!
//! # The modules
//!
//! The pipeline, one stage a module: `lang` parses, lowers and checks a `.amr` recipe;
//! `compile` compiles it to a [`plan::Plan`] in SI units (the seam), which `plan::validate`
//! checks; `scan` turns scan strategies into time-ordered segments; `kernel` runs the HOTM
//! method on a plan (and keeps the energy ledger); `measure` observes a run for melt pool
//! dimensions, cooling rates and peak temperatures (`measure::simulate` runs a plan with
//! them); `output` writes files (`output::run`: a run with all its outputs). `diagnostic` is
//! what every stage that refuses an input returns. Only the command-line program
//! (`src/main.rs`) prints. The modules stay public for the tests and tools of this
//! repository; an embedder needs only the names above.

pub mod compile;
pub mod diagnostic;
pub mod kernel;
pub mod lang;
pub mod measure;
pub mod output;
pub mod plan;
pub mod scan;
pub mod study;

// The public surface, in one place (the crate doc above). Recipes: where sources come from,
// what loading returns, the diagnostics (`load`, `load_text`, `check`, `compile`,
// `compile_file` and `render` are defined below).
pub use diagnostic::{Code, Diagnostic, Severity, Sources};
pub use lang::lower::{LoadError, Loaded, Override};
pub use lang::world::{FsWorld, MemoryWorld, World};
// The plan and its validation.
pub use plan::{validate, Plan};
// Running: the one call with its settings, the kernel's options and observer trait.
pub use kernel::run::{KernelError, NoObserver, Observer, RunOptions, StepView};
pub use output::run::{run, run_to_folder, RunError, RunReport, RunSettings};
// The results.
pub use kernel::run::RunResults;
pub use measure::melt_pool::MeltPool;
pub use measure::Simulation;
pub use output::summary::Summary;
// The writers.
pub use output::folder::{FolderError, Manifest, OutputFolder};
pub use output::run::RunWriters;

use std::path::Path;

/// Parse, lower and check the recipe at `path` (everything but compiling). The result holds
/// the sources, the typed recipe and every diagnostic; `Err` only when the file itself cannot
/// be read.
///
/// ```no_run
/// let loaded = hotm::load(&hotm::FsWorld::default(), "recipes/amb2018-02/case-a.amr", &[]).unwrap();
/// println!("{}", hotm::render(&loaded.diagnostics, &loaded.sources, false));
/// ```
pub fn load(
    world: &dyn World,
    path: impl AsRef<Path>,
    overrides: &[Override],
) -> Result<Loaded, LoadError> {
    let mut loaded = lang::lower::load(world, path.as_ref(), overrides)?;
    let checks = lang::check::check(&loaded.recipe);
    loaded.diagnostics.extend(checks);
    sort_diagnostics(&mut loaded.diagnostics);
    Ok(loaded)
}

/// Like [`load`] for a recipe held in memory; `path` places it (imports resolve from its
/// folder, diagnostics name it).
pub fn load_text(
    world: &dyn World,
    path: impl AsRef<Path>,
    text: &str,
    overrides: &[Override],
) -> Loaded {
    let mut loaded = lang::lower::load_text(world, path.as_ref(), text.to_string(), overrides);
    let checks = lang::check::check(&loaded.recipe);
    loaded.diagnostics.extend(checks);
    sort_diagnostics(&mut loaded.diagnostics);
    loaded
}

/// Compile one scene of a loaded recipe into a plan (`scene`: its name; None: the only one).
/// Refuses (None, no new diagnostics) when the recipe already has errors.
pub fn compile(loaded: &Loaded, scene: Option<&str>) -> (Option<Plan>, Vec<Diagnostic>) {
    compile_with(loaded, scene, &compile::Limits::default())
}

/// [`compile`] with the run's size held to `limits` (the command line's `--max-steps` and
/// `--max-disk`).
pub fn compile_with(
    loaded: &Loaded,
    scene: Option<&str>,
    limits: &compile::Limits,
) -> (Option<Plan>, Vec<Diagnostic>) {
    if diagnostic::has_errors(&loaded.diagnostics) {
        return (None, Vec::new());
    }
    compile::compile_with(&loaded.recipe, scene, limits)
}

/// Load and compile the recipe at `path` in one call (what `hotm plan` and `hotm run` do):
/// the plan when there are no errors, and every diagnostic found.
pub fn compile_file(
    world: &dyn World,
    path: impl AsRef<Path>,
    overrides: &[Override],
    scene: Option<&str>,
) -> Result<Compiled, LoadError> {
    compile_file_with(world, path, overrides, scene, &compile::Limits::default())
}

/// [`compile_file`] with the run's size held to `limits`.
pub fn compile_file_with(
    world: &dyn World,
    path: impl AsRef<Path>,
    overrides: &[Override],
    scene: Option<&str>,
    limits: &compile::Limits,
) -> Result<Compiled, LoadError> {
    let loaded = load(world, path, overrides)?;
    let (plan, found) = compile_with(&loaded, scene, limits);
    let mut diagnostics = loaded.diagnostics;
    diagnostics.extend(found);
    sort_diagnostics(&mut diagnostics);
    Ok(Compiled {
        sources: loaded.sources,
        plan,
        diagnostics,
    })
}

/// The outcome of [`compile_file`].
#[derive(Clone, Debug)]
pub struct Compiled {
    pub sources: Sources,
    /// None when the recipe has errors.
    pub plan: Option<Plan>,
    pub diagnostics: Vec<Diagnostic>,
}

/// Everything short of running: load, check, and compile every scene (scan expansion,
/// physics, estimates, and the run's size against the limits `hotm run` applies by default,
/// `compile::Limits::machine()`, memory included). The returned diagnostics are all that was
/// found.
pub fn check(
    world: &dyn World,
    path: impl AsRef<Path>,
    overrides: &[Override],
) -> Result<Checked, LoadError> {
    check_with(world, path, overrides, &compile::Limits::machine())
}

/// [`check`] with the run's size held to `limits` (the command line's `--max-memory`,
/// `--max-steps` and `--max-disk`).
pub fn check_with(
    world: &dyn World,
    path: impl AsRef<Path>,
    overrides: &[Override],
    limits: &compile::Limits,
) -> Result<Checked, LoadError> {
    let loaded = load(world, path, overrides)?;
    Ok(check_loaded(loaded, limits))
}

/// [`check`] for a recipe held in memory.
pub fn check_text(world: &dyn World, path: impl AsRef<Path>, text: &str) -> Checked {
    check_loaded(
        load_text(world, path, text, &[]),
        &compile::Limits::machine(),
    )
}

fn check_loaded(loaded: Loaded, limits: &compile::Limits) -> Checked {
    let mut diagnostics = loaded.diagnostics.clone();
    // Compiling a recipe with errors would mostly repeat them; compile only clean ones.
    if !diagnostic::has_errors(&diagnostics) {
        for scene in &loaded.recipe.scenes {
            let (_, found) = compile::compile_with(&loaded.recipe, Some(&scene.name.value), limits);
            diagnostics.extend(found);
        }
    }
    sort_diagnostics(&mut diagnostics);
    Checked {
        sources: loaded.sources,
        diagnostics,
    }
}

/// Order diagnostics by place: those with no place first, then by file and offset.
pub fn sort_diagnostics(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by_key(|d| d.primary.as_ref().map(|p| (p.span.file, p.span.start)));
}

/// The outcome of [`check`].
#[derive(Clone, Debug)]
pub struct Checked {
    pub sources: Sources,
    pub diagnostics: Vec<Diagnostic>,
}

impl Checked {
    pub fn has_errors(&self) -> bool {
        diagnostic::has_errors(&self.diagnostics)
    }

    /// The diagnostics as miette reports (`color` off: plain text).
    pub fn render(&self, color: bool) -> String {
        render(&self.diagnostics, &self.sources, color)
    }
}

/// Render diagnostics as miette reports.
pub fn render(diagnostics: &[Diagnostic], sources: &Sources, color: bool) -> String {
    diagnostic::render(diagnostics, sources, color)
}
