//! Parameter sweeps (process maps): `--vary NAME=LO..HI:N` axes resolved through the front
//! end's `--set` machinery (every grid point is the recipe compiled with `--set NAME=VALUE`
//! overrides, so any top-level `let` can be varied and units are checked as in source text),
//! the grid of cases (one independent plan each), running them in parallel on the kernel
//! (octree + LME, as `hotm run` does), and the results per case with regime flags. Data only:
//! the command line prints and writes the files.
//!
//! Regime criteria (flags, not modelled physics): lack of fusion when the melt-pool depth is
//! below the layer thickness; keyhole risk when depth / width > 0.5 (the pool deeper than its
//! half width, the usual conduction-to-keyhole criterion, e.g. King et al. 2014, J. Mater.
//! Process. Technol. 214, 2915) or when the peak temperature exceeds the material's boiling
//! point; conduction mode when there is a melt pool and no keyhole risk. The kernel models no
//! evaporation, recoil or melt flow, so the depth of a keyhole-risk case is the conduction
//! model's, not a keyhole's.

use crate::compile::memory::format_bytes;
use crate::compile::Limits;
use crate::diagnostic::{did_you_mean, has_errors, Diagnostic};
use crate::kernel::build::{estimate_counts, BuildOptions};
use crate::kernel::run::{DiscretizationChoice, NoObserver, RunOptions};
use crate::lang::recipe::ScanValue;
use crate::lang::units::{format_si, Dim, Quantity};
use crate::measure::simulate;
use crate::output::summary::Summary;
use crate::{LoadError, Override, Plan, Sources, World};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Largest number of cases a sweep accepts (refused before compiling anything).
pub const MAX_CASES: usize = 10_000;

/// Depth / width above which a pool is flagged as keyhole risk.
pub const KEYHOLE_DEPTH_TO_WIDTH: f64 = 0.5;

/// Layer thickness for the lack-of-fusion flag when neither the user nor the recipe gives
/// one, m.
pub const DEFAULT_LAYER_THICKNESS_M: f64 = 50e-6;

/// One `--vary NAME=LO..HI:N` as written: the bounds are still text (units are read by the
/// front end).
#[derive(Clone, Debug, PartialEq)]
pub struct VarySpec {
    pub name: String,
    pub lo: String,
    pub hi: String,
    pub count: usize,
}

/// Why a sweep cannot be set up.
#[derive(Debug)]
pub enum SweepError {
    /// A malformed or impossible `--vary` (or flag combination): message and what to do.
    Vary { message: String, help: String },
    /// The recipe file cannot be read.
    Load(LoadError),
    /// The recipe (or a case of it) has errors; `case` is the case index when one case's
    /// overrides caused them.
    Recipe {
        case: Option<usize>,
        overrides: Vec<Override>,
        diagnostics: Vec<Diagnostic>,
        sources: Sources,
    },
}

fn vary_error(message: impl Into<String>, help: impl Into<String>) -> SweepError {
    SweepError::Vary {
        message: message.into(),
        help: help.into(),
    }
}

impl From<LoadError> for SweepError {
    fn from(e: LoadError) -> Self {
        SweepError::Load(e)
    }
}

/// Parse `NAME=LO..HI:N` (values may be quoted: `power="100 W".."300 W":5`).
pub fn parse_vary(text: &str) -> Result<VarySpec, SweepError> {
    let example = "write `--vary NAME=LO..HI:N`, e.g. `--vary power=100W..300W:5`";
    let Some((name, rest)) = text.split_once('=') else {
        return Err(vary_error(
            format!("`--vary {text}`: expected NAME=LO..HI:N"),
            example,
        ));
    };
    let name = name.trim();
    if name.is_empty() {
        return Err(vary_error(format!("`--vary {text}`: no name"), example));
    }
    let Some((range, count)) = rest.rsplit_once(':') else {
        return Err(vary_error(
            format!("`--vary {text}`: missing the number of values `:N`"),
            example,
        ));
    };
    let count: usize = count.trim().parse().map_err(|_| {
        vary_error(
            format!(
                "`--vary {text}`: `{}` is not a number of values",
                count.trim()
            ),
            "N is a whole number of at least 1, e.g. `:5`",
        )
    })?;
    if count == 0 {
        return Err(vary_error(
            format!("`--vary {text}`: N = 0 gives no values"),
            "N is the number of values from LO to HI inclusive: at least 2 for a range, 1 for LO..LO",
        ));
    }
    let Some((lo, hi)) = range.split_once("..") else {
        return Err(vary_error(
            format!("`--vary {text}`: expected a range LO..HI before `:{count}`"),
            example,
        ));
    };
    let unquote = |s: &str| {
        let s = s.trim();
        s.strip_prefix('"')
            .and_then(|v| v.strip_suffix('"'))
            .unwrap_or(s)
            .to_string()
    };
    let (lo, hi) = (unquote(lo), unquote(hi));
    if lo.is_empty() || hi.is_empty() {
        return Err(vary_error(
            format!("`--vary {text}`: a bound of the range is empty"),
            example,
        ));
    }
    Ok(VarySpec {
        name: name.to_string(),
        lo,
        hi,
        count,
    })
}

/// One varied quantity: its values in SI and the text each is set with.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Axis {
    pub name: String,
    /// SI unit of the values, e.g. `W`, `m/s` (`no unit` for pure numbers).
    pub unit: String,
    #[serde(skip)]
    pub dim: Dim,
    /// Values from LO to HI inclusive, SI.
    pub values_si: Vec<f64>,
    /// The recipe's own value of the `let`, SI.
    pub recipe_value_si: f64,
}

impl Axis {
    /// A column name with the unit: `power_W`, `speed_m_per_s`, `absorptivity`.
    pub fn column(&self) -> String {
        column_name(&self.name, self.dim)
    }

    /// The `--set` text of value `k`, e.g. `150 W`.
    pub fn set_text(&self, k: usize) -> String {
        format_si(Quantity::new(self.values_si[k], self.dim))
    }
}

/// `name_unit` with the SI unit made identifier-like (`/` -> `_per_`, `^` dropped).
pub fn column_name(name: &str, dim: Dim) -> String {
    if dim == Dim::NONE {
        return name.to_string();
    }
    let unit = dim
        .si_unit()
        .replace('/', "_per_")
        .replace(['(', ')', '^'], "")
        .replace(' ', "_");
    format!("{name}_{unit}")
}

/// `value` rounded to 12 significant digits, so grid values print as written (0.48, not
/// 0.48000000000000004) and the `--set` text is exactly the reported value.
fn snap(value: f64) -> f64 {
    format!("{value:.11e}").parse().unwrap_or(value)
}

/// The let `name`'s quantity in a loaded recipe.
fn let_quantity(loaded: &crate::Loaded, name: &str) -> Option<Quantity> {
    loaded
        .recipe
        .lets
        .iter()
        .find(|l| l.name.value == name)
        .and_then(|l| l.quantity)
}

/// Resolve `--vary` specs against the recipe at `path` with the `--set` overrides `base`:
/// each name must be a top-level `let` holding a quantity; LO and HI are read by the front
/// end (units as in source text) and must have the let's dimension, LO <= HI.
pub fn resolve_axes(
    world: &dyn World,
    path: &Path,
    base: &[Override],
    specs: &[VarySpec],
) -> Result<Vec<Axis>, SweepError> {
    if specs.is_empty() {
        return Err(vary_error(
            "nothing to sweep: no `--vary`",
            "add `--vary NAME=LO..HI:N`, e.g. `--vary power=100W..300W:5`",
        ));
    }
    for (k, s) in specs.iter().enumerate() {
        if specs[..k].iter().any(|o| o.name == s.name) {
            return Err(vary_error(
                format!("`--vary {}` is given twice", s.name),
                "vary each name once",
            ));
        }
        if base.iter().any(|o| o.name == s.name) {
            return Err(vary_error(
                format!("`{}` is both varied and set with `--set`", s.name),
                "drop one of them",
            ));
        }
    }
    let n_cases = specs
        .iter()
        .try_fold(1usize, |acc, s| acc.checked_mul(s.count));
    if n_cases.is_none_or(|n| n > MAX_CASES) {
        return Err(vary_error(
            format!("the grid has more than {MAX_CASES} cases"),
            "use fewer values per `--vary`",
        ));
    }
    let loaded = crate::load(world, path, base)?;
    if has_errors(&loaded.diagnostics) {
        return Err(SweepError::Recipe {
            case: None,
            overrides: base.to_vec(),
            diagnostics: loaded.diagnostics,
            sources: loaded.sources,
        });
    }
    let settable: Vec<&str> = loaded
        .recipe
        .lets
        .iter()
        .filter(|l| l.quantity.is_some())
        .map(|l| l.name.value.as_str())
        .collect();
    let mut axes = Vec::new();
    for spec in specs {
        let Some(recipe_value) = let_quantity(&loaded, &spec.name) else {
            let is_let = loaded.recipe.lets.iter().any(|l| l.name.value == spec.name);
            let list = if settable.is_empty() {
                "the recipe has no top-level `let` holding a quantity".to_string()
            } else {
                format!("names that can be varied: {}", settable.join(", "))
            };
            let help = match did_you_mean(&spec.name, settable.iter().copied()) {
                Some(s) if !is_let => format!("did you mean `{s}`? {list}"),
                _ => list,
            };
            let message = if is_let {
                format!(
                    "`--vary {}`: `let {}` is not a quantity",
                    spec.name, spec.name
                )
            } else {
                format!(
                    "`--vary {}`: no top-level `let {}` in the recipe",
                    spec.name, spec.name
                )
            };
            return Err(vary_error(message, help));
        };
        let mut bounds = [0.0; 2];
        for (slot, text) in bounds.iter_mut().zip([&spec.lo, &spec.hi]) {
            let mut overrides = base.to_vec();
            overrides.push(Override {
                name: spec.name.clone(),
                value: text.clone(),
            });
            let with = crate::load(world, path, &overrides)?;
            let Some(q) = let_quantity(&with, &spec.name) else {
                // The text itself did not evaluate (syntax, unknown unit): the front end's
                // diagnostics say why.
                return Err(SweepError::Recipe {
                    case: None,
                    overrides,
                    diagnostics: with.diagnostics,
                    sources: with.sources,
                });
            };
            if q.dim != recipe_value.dim {
                return Err(vary_error(
                    format!(
                        "`--vary {}`: `{text}` is {}, but `{}` is {} in the recipe",
                        spec.name,
                        q.dim.describe(),
                        spec.name,
                        recipe_value.dim.describe()
                    ),
                    format!(
                        "give both bounds in units of {}, e.g. `{}`",
                        recipe_value.dim.si_unit(),
                        format_si(recipe_value)
                    ),
                ));
            }
            if !q.value.is_finite() {
                return Err(vary_error(
                    format!("`--vary {}`: `{text}` is not a finite number", spec.name),
                    "give finite bounds",
                ));
            }
            *slot = q.value;
        }
        let [lo, hi] = bounds;
        if lo > hi {
            return Err(vary_error(
                format!(
                    "`--vary {}={}..{}:{}`: LO is above HI ({} > {})",
                    spec.name,
                    spec.lo,
                    spec.hi,
                    spec.count,
                    format_si(Quantity::new(lo, recipe_value.dim)),
                    format_si(Quantity::new(hi, recipe_value.dim))
                ),
                format!(
                    "write the range from low to high: `{}={}..{}:{}`",
                    spec.name, spec.hi, spec.lo, spec.count
                ),
            ));
        }
        if spec.count == 1 && lo != hi {
            return Err(vary_error(
                format!("`--vary {}`: one value (N = 1) but LO != HI", spec.name),
                "use N >= 2 for a range, or `--set` for one value",
            ));
        }
        if spec.count > 1 && lo == hi {
            return Err(vary_error(
                format!(
                    "`--vary {}`: LO = HI gives the same value {} times",
                    spec.name, spec.count
                ),
                "widen the range or use `--set`",
            ));
        }
        let values_si = (0..spec.count)
            .map(|k| {
                if spec.count == 1 {
                    lo
                } else {
                    snap(lo + (hi - lo) * k as f64 / (spec.count - 1) as f64)
                }
            })
            .collect();
        axes.push(Axis {
            name: spec.name.clone(),
            unit: recipe_value.dim.si_unit(),
            dim: recipe_value.dim,
            values_si,
            recipe_value_si: recipe_value.value,
        });
    }
    Ok(axes)
}

/// One grid point: its values (SI, in axis order) and the overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseSpec {
    pub index: usize,
    /// Index into each axis's values.
    pub grid_index: Vec<usize>,
    pub values_si: Vec<f64>,
    /// The base `--set`s followed by one override per axis.
    pub overrides: Vec<Override>,
}

/// The cartesian grid of the axes, the first axis varying slowest.
pub fn grid(axes: &[Axis], base: &[Override]) -> Vec<CaseSpec> {
    let total: usize = axes.iter().map(|a| a.values_si.len()).product();
    (0..total)
        .map(|index| {
            let mut rest = index;
            let mut grid_index = vec![0; axes.len()];
            for (a, axis) in axes.iter().enumerate().rev() {
                let n = axis.values_si.len();
                grid_index[a] = rest % n;
                rest /= n;
            }
            let values_si = axes
                .iter()
                .zip(&grid_index)
                .map(|(axis, &k)| axis.values_si[k])
                .collect();
            let mut overrides = base.to_vec();
            for (axis, &k) in axes.iter().zip(&grid_index) {
                overrides.push(Override {
                    name: axis.name.clone(),
                    value: axis.set_text(k),
                });
            }
            CaseSpec {
                index,
                grid_index,
                values_si,
                overrides,
            }
        })
        .collect()
}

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

/// Compile every case up front (a recipe error in any case stops the sweep before it runs),
/// each held to the step and disk limits of [`Limits::default`].
pub fn compile_cases(
    world: &dyn World,
    path: &Path,
    scene: Option<&str>,
    specs: Vec<CaseSpec>,
) -> Result<CompiledSweep, SweepError> {
    compile_cases_with(world, path, scene, specs, &Limits::default())
}

/// [`compile_cases`] with each case held to `limits` (`--max-steps`, `--max-disk`).
pub fn compile_cases_with(
    world: &dyn World,
    path: &Path,
    scene: Option<&str>,
    specs: Vec<CaseSpec>,
    limits: &Limits,
) -> Result<CompiledSweep, SweepError> {
    let mut cases = Vec::with_capacity(specs.len());
    let mut first: Option<(Vec<Diagnostic>, Sources)> = None;
    for spec in specs {
        let loaded = crate::load(world, path, &spec.overrides)?;
        let (plan, found) = crate::compile_with(&loaded, scene, limits);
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

/// Where the lack-of-fusion layer thickness came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LayerThicknessSource {
    /// `--layer-thickness`.
    Flag,
    /// The recipe's hatching (`layer_thickness = ...`).
    Recipe,
    /// Neither gave one: [`DEFAULT_LAYER_THICKNESS_M`].
    Default,
}

/// The layer thickness to flag lack of fusion with: the flag's, else the recipe's, else 50 um.
pub fn layer_thickness(flag_m: Option<f64>, cases: &[CompiledCase]) -> (f64, LayerThicknessSource) {
    if let Some(t) = flag_m {
        return (t, LayerThicknessSource::Flag);
    }
    match cases.iter().find_map(|c| c.recipe_layer_thickness_m) {
        Some(t) => (t, LayerThicknessSource::Recipe),
        None => (DEFAULT_LAYER_THICKNESS_M, LayerThicknessSource::Default),
    }
}

/// Process regime of one case.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RegimeFlags {
    /// Depth below the layer thickness (or no melt pool at all).
    pub lack_of_fusion: bool,
    /// A melt pool without keyhole risk.
    pub conduction_mode: bool,
    pub keyhole_risk: bool,
    /// Why keyhole risk is flagged: `depth/width > 0.5`, `peak temperature above boiling`.
    pub keyhole_reasons: Vec<String>,
}

/// Flag a case from its melt pool (m), peak temperature (K), the layer thickness (m) and
/// the material's boiling point (K, when the recipe gives one).
pub fn classify(
    depth_m: f64,
    width_m: f64,
    peak_temperature_k: f64,
    layer_thickness_m: f64,
    boiling_k: Option<f64>,
) -> RegimeFlags {
    let mut reasons = Vec::new();
    if width_m > 0.0 && depth_m / width_m > KEYHOLE_DEPTH_TO_WIDTH {
        reasons.push(format!("depth/width > {KEYHOLE_DEPTH_TO_WIDTH}"));
    }
    if let Some(b) = boiling_k {
        if peak_temperature_k > b {
            reasons.push("peak temperature above boiling".to_string());
        }
    }
    let melted = depth_m > 0.0 && width_m > 0.0;
    RegimeFlags {
        lack_of_fusion: depth_m < layer_thickness_m,
        conduction_mode: melted && reasons.is_empty(),
        keyhole_risk: !reasons.is_empty(),
        keyhole_reasons: reasons,
    }
}

/// How a case ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseStatus {
    Ok,
    /// The kernel stopped with a numerical error (or non-finite results).
    Failed,
    /// Not run: its estimated memory exceeds the limit.
    Refused,
}

/// The outcome of one case, SI units (absent values are `null` in JSON, empty in CSV).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseResult {
    pub index: usize,
    /// The varied values by name, SI.
    pub values: BTreeMap<String, f64>,
    /// The same in axis order.
    #[serde(skip)]
    pub values_si: Vec<f64>,
    #[serde(skip)]
    pub grid_index: Vec<usize>,
    pub status: CaseStatus,
    /// What went wrong and what to try (failed and refused cases).
    pub diagnostic: Option<String>,
    pub length_m: Option<f64>,
    pub width_m: Option<f64>,
    pub depth_m: Option<f64>,
    #[serde(rename = "peak_temperature_K")]
    pub peak_temperature_k: Option<f64>,
    #[serde(rename = "cooling_rate_K_per_s")]
    pub cooling_rate_k_per_s: Option<f64>,
    /// Energy balance error relative to the absorbed energy.
    pub balance_error: Option<f64>,
    pub wall_time_s: f64,
    pub nodes: Option<usize>,
    pub steps: Option<usize>,
    /// The larger of the compiler's and the octree count's memory estimates, bytes.
    pub estimated_memory_bytes: u64,
    /// None when the case did not run or has no melt-pool measurement.
    pub flags: Option<RegimeFlags>,
}

impl CaseResult {
    fn new(case: &CompiledCase, axes: &[Axis]) -> CaseResult {
        CaseResult {
            index: case.spec.index,
            values: axes
                .iter()
                .zip(&case.spec.values_si)
                .map(|(a, &v)| (a.name.clone(), v))
                .collect(),
            values_si: case.spec.values_si.clone(),
            grid_index: case.spec.grid_index.clone(),
            status: CaseStatus::Ok,
            diagnostic: None,
            length_m: None,
            width_m: None,
            depth_m: None,
            peak_temperature_k: None,
            cooling_rate_k_per_s: None,
            balance_error: None,
            wall_time_s: 0.0,
            nodes: None,
            steps: None,
            estimated_memory_bytes: case.plan.estimate.memory_bytes,
            flags: None,
        }
    }
}

/// How to run the cases.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSettings {
    /// Cases run at once.
    pub jobs: usize,
    /// Rayon threads of each case's kernel.
    pub threads_per_case: usize,
    /// Refuse cases whose estimated memory exceeds this, bytes.
    pub memory_limit_bytes: Option<u64>,
    /// Lack-of-fusion threshold, m.
    pub layer_thickness_m: f64,
}

/// Cases run at once: `requested`, no more than there are cases, and lowered so that that
/// many of the largest case (the compiler's estimate) fit in the memory limit together.
pub fn concurrent_jobs(requested: usize, cases: &[CompiledCase], limit: Option<u64>) -> usize {
    let mut jobs = requested.max(1).min(cases.len().max(1));
    if let Some(limit) = limit {
        let largest = cases
            .iter()
            .map(|c| c.plan.estimate.memory_bytes)
            .filter(|&b| b <= limit)
            .max()
            .unwrap_or(0);
        if let Some(fit) = limit.checked_div(largest) {
            jobs = jobs.min(fit.max(1) as usize);
        }
    }
    jobs
}

/// Run every case, `settings.jobs` at a time, each on its own rayon pool of
/// `threads_per_case` threads; `on_done` is called (from worker threads) as each finishes.
/// Results are in case order. A failing or refused case is recorded and the others go on.
pub fn run_cases(
    cases: &[CompiledCase],
    axes: &[Axis],
    settings: &RunSettings,
    on_done: &(dyn Fn(&CaseResult) + Sync),
) -> Vec<CaseResult> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<CaseResult>>> = Mutex::new(vec![None; cases.len()]);
    // Plain threads for the jobs, not a rayon pool: a rayon worker that `install`s work into
    // another pool steals its own pool's jobs while it waits, which would run more cases at
    // once (and hold more memory) than `--jobs` allows.
    std::thread::scope(|scope| {
        for _ in 0..settings.jobs.max(1).min(cases.len()) {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(settings.threads_per_case.max(1))
                    .build();
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(case) = cases.get(k) else { break };
                    let result = match &pool {
                        Ok(pool) => pool.install(|| run_case(case, axes, settings)),
                        Err(e) => {
                            let mut r = CaseResult::new(case, axes);
                            r.status = CaseStatus::Failed;
                            r.diagnostic = Some(format!("cannot start the thread pool: {e}"));
                            r
                        }
                    };
                    on_done(&result);
                    if let Ok(mut all) = results.lock() {
                        all[k] = Some(result);
                    }
                }
            });
        }
    });
    let all = results.into_inner().unwrap_or_else(|e| e.into_inner());
    all.into_iter()
        .zip(cases)
        .map(|(r, case)| {
            r.unwrap_or_else(|| {
                let mut r = CaseResult::new(case, axes);
                r.status = CaseStatus::Failed;
                r.diagnostic = Some("the case's worker stopped before finishing it".into());
                r
            })
        })
        .collect()
}

/// One case on the current rayon pool: memory check (compiler estimate, then the octree
/// count), the kernel with the LME discretization, the measurements and flags.
pub fn run_case(case: &CompiledCase, axes: &[Axis], settings: &RunSettings) -> CaseResult {
    let start = Instant::now();
    let mut result = CaseResult::new(case, axes);
    let plan = &case.plan;
    let refuse = |result: &mut CaseResult, bytes: u64, nodes: u64, points: u64, limit: u64| {
        result.status = CaseStatus::Refused;
        result.diagnostic = Some(format!(
            "needs an estimated {} ({nodes} nodes, {points} material points), more than the limit of {}; coarsen `finest`, narrow `refine_within`, or raise `--max-memory`",
            format_bytes(bytes),
            format_bytes(limit)
        ));
    };
    let e = &plan.estimate;
    if let Some(limit) = settings.memory_limit_bytes {
        if e.memory_bytes > limit {
            refuse(
                &mut result,
                e.memory_bytes,
                e.nodes,
                e.material_points,
                limit,
            );
            return result;
        }
    }
    let counts = match estimate_counts(plan) {
        Ok(c) => c,
        Err(err) => {
            result.status = CaseStatus::Failed;
            result.diagnostic = Some(format!(
                "cannot sample the body: {err}; check the resolution (finest, coarsest, refine_within) against the domain size"
            ));
            return result;
        }
    };
    let bytes = crate::kernel::estimated_run_bytes(&counts, &BuildOptions::for_plan(plan));
    result.estimated_memory_bytes = result.estimated_memory_bytes.max(bytes);
    if let Some(limit) = settings.memory_limit_bytes {
        if bytes > limit {
            let (n, p) = (counts.nodes as u64, counts.material_points as u64);
            refuse(&mut result, bytes, n, p, limit);
            return result;
        }
    }
    let options = RunOptions {
        discretization: DiscretizationChoice::Lme,
        ..RunOptions::default()
    };
    // A kernel panic is a bug, but it must not lose the other cases' results.
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        simulate(plan, &options, &mut NoObserver)
    }));
    result.wall_time_s = start.elapsed().as_secs_f64();
    let results = match outcome {
        Ok(Ok(r)) => r,
        Ok(Err(err)) => {
            result.status = CaseStatus::Failed;
            result.diagnostic = Some(format!("{err}; {}", err.help()));
            return result;
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            result.status = CaseStatus::Failed;
            result.diagnostic = Some(format!("the kernel panicked (a bug; report it): {what}"));
            return result;
        }
    };
    let summary = Summary::new(plan, &results, result.wall_time_s);
    let bad = summary.non_finite_fields();
    if !bad.is_empty() {
        result.status = CaseStatus::Failed;
        result.diagnostic = Some(format!(
            "the run produced non-finite values in {}; rerun with smaller steps",
            bad.join(", ")
        ));
        return result;
    }
    result.nodes = Some(summary.counts.nodes);
    result.steps = Some(summary.counts.steps);
    result.peak_temperature_k = Some(summary.peak_temperature_k);
    result.cooling_rate_k_per_s = summary.cooling_rate_k_per_s;
    result.balance_error = Some(summary.energy.balance_error);
    if let Some(m) = &summary.melt_pool {
        result.length_m = Some(m.length_m);
        result.width_m = Some(m.width_m);
        result.depth_m = Some(m.depth_m);
        let boiling = plan
            .materials
            .get(plan.domain.material)
            .and_then(|m| m.boiling_k);
        result.flags = Some(classify(
            m.depth_m,
            m.width_m,
            summary.peak_temperature_k,
            settings.layer_thickness_m,
            boiling,
        ));
    }
    result
}

/// The machine-readable sweep (`--json`, `sweep.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepReport {
    pub recipe: String,
    pub scene: String,
    /// The melt-pool isotherm, K (None when the recipe measures no melt pool).
    #[serde(rename = "isotherm_K")]
    pub isotherm_k: Option<f64>,
    pub axes: Vec<Axis>,
    pub criteria: Criteria,
    pub jobs: usize,
    pub threads_per_case: usize,
    pub wall_time_s: f64,
    pub cases: Vec<CaseResult>,
}

/// The regime criteria used.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Criteria {
    pub layer_thickness_m: f64,
    pub layer_thickness_source: LayerThicknessSource,
    pub keyhole_depth_to_width: f64,
    /// The material's boiling point, K (None: not given, so only depth/width flags keyholes).
    #[serde(rename = "boiling_K")]
    pub boiling_k: Option<f64>,
}

/// `sweep.csv`: one row per case, SI units in the column names, empty cells for absent values.
pub fn to_csv(axes: &[Axis], results: &[CaseResult]) -> String {
    use std::fmt::Write;
    let mut s = String::from("index");
    for a in axes {
        let _ = write!(s, ",{}", a.column());
    }
    s.push_str(",status,length_m,width_m,depth_m,peak_temperature_K,cooling_rate_K_per_s,balance_error,wall_time_s,nodes,steps,lack_of_fusion,conduction_mode,keyhole_risk,keyhole_reasons,diagnostic\n");
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
    let opt_n = |x: Option<usize>| x.map_or(String::new(), |v| v.to_string());
    for r in results {
        let _ = write!(s, "{}", r.index);
        for v in &r.values_si {
            let _ = write!(s, ",{v}");
        }
        let status = match r.status {
            CaseStatus::Ok => "ok",
            CaseStatus::Failed => "failed",
            CaseStatus::Refused => "refused",
        };
        let flag = |f: fn(&RegimeFlags) -> bool| {
            r.flags.as_ref().map_or(String::new(), |x| f(x).to_string())
        };
        let reasons = r
            .flags
            .as_ref()
            .map_or(String::new(), |x| x.keyhole_reasons.join("; "));
        let _ = writeln!(
            s,
            ",{status},{},{},{},{},{},{},{:.3},{},{},{},{},{},{},{}",
            opt(r.length_m),
            opt(r.width_m),
            opt(r.depth_m),
            opt(r.peak_temperature_k),
            opt(r.cooling_rate_k_per_s),
            opt(r.balance_error),
            r.wall_time_s,
            opt_n(r.nodes),
            opt_n(r.steps),
            flag(|x| x.lack_of_fusion),
            flag(|x| x.conduction_mode),
            flag(|x| x.keyhole_risk),
            csv_field(&reasons),
            csv_field(r.diagnostic.as_deref().unwrap_or(""))
        );
    }
    s
}

/// A CSV field, quoted when it holds a comma, quote or line break.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// `cases.csv` of `--emit-plans`: plan file, varied values (SI) and the compiler's memory
/// estimate per case.
pub fn cases_index_csv(axes: &[Axis], cases: &[CompiledCase]) -> String {
    use std::fmt::Write;
    let mut s = String::from("file");
    for a in axes {
        let _ = write!(s, ",{}", a.column());
    }
    s.push_str(",estimated_memory_bytes\n");
    for c in cases {
        let _ = write!(s, "{}", plan_file_name(c.spec.index));
        for v in &c.spec.values_si {
            let _ = write!(s, ",{v}");
        }
        let _ = writeln!(s, ",{}", c.plan.estimate.memory_bytes);
    }
    s
}

/// `case-000.json`, `case-001.json`, ... (at least three digits).
pub fn plan_file_name(index: usize) -> String {
    format!("case-{index:03}.json")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vary_parses_and_refuses() {
        let v = parse_vary("power=100W..300W:5").unwrap();
        assert_eq!(
            (v.name.as_str(), v.lo.as_str(), v.hi.as_str(), v.count),
            ("power", "100W", "300W", 5)
        );
        let v = parse_vary("speed=\"0.2 m/s\"..\"1.6 m/s\":6").unwrap();
        assert_eq!((v.lo.as_str(), v.hi.as_str()), ("0.2 m/s", "1.6 m/s"));
        for bad in [
            "power",
            "=1..2:3",
            "power=100W..300W",
            "power=100W..300W:0",
            "power=100W..300W:x",
            "power=100W:3",
            "power=..300W:3",
        ] {
            assert!(parse_vary(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn flags_follow_the_criteria() {
        // 40 um deep, 120 um wide, 50 um layer: lack of fusion, conduction mode.
        let f = classify(40e-6, 120e-6, 2500.0, 50e-6, Some(3186.0));
        assert!(f.lack_of_fusion && f.conduction_mode && !f.keyhole_risk);
        // Deeper than half the width: keyhole risk, not conduction.
        let f = classify(70e-6, 120e-6, 2500.0, 50e-6, Some(3186.0));
        assert!(!f.lack_of_fusion && !f.conduction_mode && f.keyhole_risk);
        assert_eq!(f.keyhole_reasons, vec!["depth/width > 0.5".to_string()]);
        // Shallow but above boiling.
        let f = classify(55e-6, 150e-6, 3500.0, 50e-6, Some(3186.0));
        assert!(f.keyhole_risk && !f.conduction_mode && !f.lack_of_fusion);
        // No boiling point given: only the ratio counts.
        assert!(!classify(55e-6, 150e-6, 9000.0, 50e-6, None).keyhole_risk);
        // No pool.
        let f = classify(0.0, 0.0, 900.0, 50e-6, Some(3186.0));
        assert!(f.lack_of_fusion && !f.conduction_mode && !f.keyhole_risk);
    }

    #[test]
    fn column_names_carry_units() {
        assert_eq!(column_name("power", Dim::POWER), "power_W");
        assert_eq!(column_name("speed", Dim::SPEED), "speed_m_per_s");
        assert_eq!(column_name("absorptivity", Dim::NONE), "absorptivity");
        assert_eq!(column_name("k", Dim::CONDUCTIVITY), "k_W_per_m_K");
        assert_eq!(snap(0.2 + 1.4 * 2.0 / 5.0), 0.76);
    }
}
