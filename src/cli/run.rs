//! `hotm run`: compile a recipe (or read a plan JSON and validate it, `plan::validate`), refuse
//! a scene that would not fit in memory before allocating it, run the kernel with a progress
//! bar on stderr, then write the summary (and, with `--out`, the plan, field snapshots, probe
//! histories, the solidification record, the surface height and the pictures) atomically.

use super::args::{ProgressArgs, RecipeInput, ResourceLimits, ResultOutput};
use super::load::load_plan;
use super::output_folder::OutputFolder;
use super::report::{self, cannot_write, kernel_error, Failed, Outcome, Problem};
use super::run_observer::RunObserver;
use super::run_pictures::{write_melt_pool_pictures, write_surface_height};
use clap::Args;
use hotm::compile::memory::format_bytes;
use hotm::kernel::build::{build, estimate_counts};
use hotm::kernel::run::{DiscretizationChoice, RunOptions};
use hotm::measure::simulate_on;
use hotm::output::atomic::write_atomic;
use hotm::output::summary::Summary;
use hotm::plan::Plan;
use hotm::Code;
use std::time::Instant;

/// Arguments of `hotm run`.
#[derive(Args)]
#[command(mut_arg("file", |a| a.help("The recipe (`.amr`), or a plan JSON written by `hotm plan --json`")))]
#[command(mut_arg("json", |a| a.help("Print the summary as JSON on stdout")))]
#[command(mut_arg("out", |a| a.help(
    "Folder for the summary, the plan, field snapshots, probe histories and pictures"
)))]
pub struct RunArgs {
    #[command(flatten)]
    pub input: RecipeInput,
    #[command(flatten)]
    pub output: ResultOutput,
    #[command(flatten)]
    pub limits: ResourceLimits,
    /// Print the run's profile and debug data on stderr after the run: the mechanics per
    /// thermal step with its substep phase timings, the melt pool on the moved and the
    /// reference body, the coupling and conduction assembly costs.
    #[arg(long)]
    pub profile: bool,
    #[command(flatten)]
    pub progress: ProgressArgs,
}

/// Run one recipe or plan.
pub fn run(args: &RunArgs, color: bool) -> Outcome {
    let wall = Instant::now();
    let overrides = args.input.overrides.parse()?;
    let limit = args.limits.memory.bytes()?;
    let run_limits = args.limits.memory.run_limits()?;
    let plan = load_plan(&args.input, &overrides, &run_limits, color)?;
    let out = args.output.out.as_deref();
    // The compiler's analytic estimate first: it needs no octree, so even `finest = 5 nm` on a
    // plate is refused at once with the estimate and the limit.
    let e = &plan.estimate;
    refuse_over_limit(&plan, e.memory_bytes, e.nodes, e.material_points, limit)?;
    // The pool below is the run's one pool, sized by `--threads`: the kernel's own
    // `RunOptions::threads` stays unset so it makes none.
    let run_options = RunOptions {
        profile: args.profile,
        discretization: DiscretizationChoice::Lme,
        ..RunOptions::default()
    };
    let options = run_options.build_options(&plan);
    // Then count the octree (cheap) so a typo such as `finest = 5 nm` is refused before any
    // large allocation.
    let counts = estimate_counts(&plan).map_err(|e| {
        Problem::new(Code::Discretization, format!("cannot sample the body: {e}"))
            .help("check the resolution (finest, coarsest, refine_within) against the domain size")
            .report()
    })?;
    let estimate_bytes = hotm::kernel::estimated_run_bytes(&counts, &options);
    let (nodes, points) = (counts.nodes as u64, counts.material_points as u64);
    refuse_over_limit(&plan, estimate_bytes, nodes, points, limit)?;

    // The output folder before the build: one that cannot be written is refused now, not
    // after the run.
    let folder = match out {
        Some(out) => Some(OutputFolder::prepare(out, "run").map_err(Problem::report)?),
        None => None,
    };
    let pool = args.limits.thread_pool()?;
    let build_start = Instant::now();
    let (disc, shapes) = pool.install(|| build(&plan, &options)).map_err(|e| {
        Problem::new(
            Code::Discretization,
            format!("cannot build the shape functions: {e}"),
        )
        .help("check the resolution and the LME gamma; a point outside its nodes' hull needs a wider support (smaller gamma)")
        .report()
    })?;
    let discretize_s = build_start.elapsed().as_secs_f64();

    let mut observer = RunObserver::new(
        &plan,
        out,
        &disc,
        run_options.parallelism,
        args.progress.interval(),
    )
    .map_err(|e| Problem::new(Code::WriteFile, format!("cannot prepare outputs: {e}")).report())?;
    let simulation =
        pool.install(|| simulate_on(&plan, &disc, &shapes, &run_options, &mut observer));
    observer.progress.finish();
    let mut simulation = simulation.map_err(|e| {
        let mut problem = kernel_error(&e);
        if let Some(out) = out {
            problem = problem.note(format!(
                "outputs written so far in {} stay valid",
                out.display()
            ));
        }
        problem.report()
    })?;
    simulation.results.timings.discretize_s = discretize_s;
    if let Some(profile) = simulation.results.profile.as_mut() {
        profile.correction = shapes.correction_report().cloned();
    }
    if args.profile {
        super::profile::print_profile(&simulation);
    }
    observer.finish().map_err(|e| {
        Problem::new(Code::WriteFile, format!("cannot write outputs: {e}")).report()
    })?;
    let summary = Summary::new(&plan, &simulation, wall.elapsed().as_secs_f64());
    let bad = summary.non_finite_fields();
    if !bad.is_empty() {
        return Err(Problem::new(
            Code::Numerical,
            format!("the run produced non-finite values in {}", bad.join(", ")),
        )
        .help("this is a kernel bug or an unstable scene; rerun with smaller steps (`step { max_travel = 0.1 }`) and report it")
        .report());
    }
    let summary_json = serde_json::to_string_pretty(&summary).map_err(|e| {
        Problem::new(Code::WriteFile, format!("cannot write the summary: {e}")).report()
    })?;
    if let (true, Some(out)) = (plan.outputs.surface_height, out) {
        write_surface_height(&plan, &simulation.results, &disc, &shapes, out).map_err(|e| {
            Problem::new(
                Code::WriteFile,
                format!("cannot write the surface height: {e}"),
            )
            .report()
        })?;
    }
    if let (true, Some(out)) = (plan.outputs.pictures, out) {
        write_melt_pool_pictures(&plan, &simulation, &shapes, out).map_err(|e| {
            Problem::new(
                Code::WriteFile,
                format!("cannot write the melt-pool pictures: {e}"),
            )
            .report()
        })?;
    }
    if let Some(out) = out {
        let plan_json = serde_json::to_string_pretty(&plan).unwrap_or_default();
        for (name, text) in [("summary.json", &summary_json), ("plan.json", &plan_json)] {
            let path = out.join(name);
            write_atomic(&path, text.as_bytes()).map_err(|e| cannot_write(&path, e).report())?;
        }
    }
    if let Some(folder) = folder {
        folder.finish()?;
    }
    if args.output.json {
        report::print_stdout(&format!("{summary_json}\n"))?;
    } else {
        report::print_stdout(&human_summary(&summary))?;
    }
    Ok(())
}

/// The `amr::memory_limit` refusal, with the estimate and the limit, when `bytes` exceeds the
/// limit.
fn refuse_over_limit(
    plan: &Plan,
    bytes: u64,
    nodes: u64,
    points: u64,
    limit: Option<u64>,
) -> Result<(), Failed> {
    match limit {
        Some(limit) if bytes > limit => Err(Problem::new(
            Code::MemoryLimit,
            format!(
                "scene `{}` needs an estimated {} ({nodes} nodes, {points} material points), more than the limit of {}",
                plan.scene,
                format_bytes(bytes),
                format_bytes(limit)
            ),
        )
        .help("coarsen `finest`, narrow `refine_within`, or raise the limit with `--max-memory`")
        .report()),
        _ => Ok(()),
    }
}

fn human_summary(s: &Summary) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let c = &s.counts;
    let rejected = if c.rejected_steps == 0 {
        "0 rejected".to_string()
    } else {
        format!(
            "{} rejected: {} Newton, {} temperature change, {} below 0 K",
            c.rejected_steps,
            c.rejected_newton,
            c.rejected_temperature_change,
            c.rejected_negative_temperature
        )
    };
    let _ = writeln!(
        out,
        "scene {}: {} steps ({rejected}), {} nodes, {} material points, wall {:.2} s",
        s.scene, c.steps, c.nodes, c.material_points, s.wall_time_s
    );
    if let Some(m) = &s.melt_pool {
        let _ = writeln!(
            out,
            "  melt pool at {:.0} K: length {:.1} um, width {:.1} um, depth {:.1} um",
            m.isotherm_k,
            m.length_m * 1e6,
            m.width_m * 1e6,
            m.depth_m * 1e6
        );
    }
    if let Some(c) = s.cooling_rate_k_per_s {
        let _ = writeln!(out, "  cooling rate {:.3e} K/s", c);
    }
    let _ = writeln!(out, "  peak temperature {:.0} K", s.peak_temperature_k);
    let e = &s.energy;
    let _ = writeln!(
        out,
        "  energy: absorbed {:.4e} J, stored {:.4e} J, convected {:.3e} J, radiated {:.3e} J, balance error {:.1e}",
        e.absorbed_j, e.stored_j, e.convected_j, e.radiated_j, e.balance_error
    );
    if let Some(m) = &s.mechanics {
        let _ = writeln!(
            out,
            "  mechanics: {} substeps (mass scaling {:.0}), surface rise {:.3} um at the end ({:.3} um peak), von Mises {:.1} MPa at the end ({:.1} MPa peak), kinetic/internal {:.1e}, mass error {:.1e}, wall {:.2} s",
            m.substeps,
            m.mass_scaling_factor,
            m.max_surface_rise_m * 1e6,
            m.peak_surface_rise_m * 1e6,
            m.max_von_mises_pa * 1e-6,
            m.peak_von_mises_pa * 1e-6,
            m.kinetic_to_internal_ratio,
            m.mass_error,
            m.wall_time_s
        );
    }
    for w in &s.warnings {
        let _ = writeln!(out, "  warning: {w}");
    }
    out
}
