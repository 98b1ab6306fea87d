//! The argument groups several commands share, declared once and flattened into each
//! command's `Args`: the overrides (`--set`), the recipe input (a file, `--set`, `--scene`),
//! the size limits (`--max-memory`, `--max-steps`, `--max-disk`), the resource limits (the size
//! limits and `--threads`), the result outputs (`--json`, `--out`) and the progress interval
//! (`--progress-every`); with the one reading of each, bounded values checked as the arguments
//! are parsed.

use super::report::{Failed, Problem};
use clap::Args;
use hotm::compile::{memory, Limits};
use hotm::{Code, Override};
use std::path::PathBuf;

/// `--set NAME=VALUE`, repeatable.
#[derive(Args, Clone, Debug, Default)]
pub struct Overrides {
    /// Override a top-level `let`: `--set power=200W` or `--set power="200 W"` (units checked
    /// like source text).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
}

impl Overrides {
    /// The overrides, or the failure (reported) of the first that is not `NAME=VALUE`.
    pub fn parse(&self) -> Result<Vec<Override>, Failed> {
        self.read().map_err(Problem::report)
    }

    /// The overrides, or the problem of the first that is not `NAME=VALUE`, unreported.
    pub fn read(&self) -> Result<Vec<Override>, Problem> {
        self.set
            .iter()
            .map(|text| {
                Override::parse(text).ok_or_else(|| {
                    Problem::new(
                        Code::SetSyntax,
                        format!("`--set {text}`: expected NAME=VALUE, e.g. `--set power=200W`"),
                    )
                })
            })
            .collect()
    }
}

/// A recipe (or, where the command says so, a plan JSON) with its overrides and scene.
#[derive(Args, Clone, Debug)]
pub struct RecipeInput {
    /// The recipe (`.amr`).
    pub file: PathBuf,
    #[command(flatten)]
    pub overrides: Overrides,
    /// The scene when the recipe has several.
    #[arg(long)]
    pub scene: Option<String>,
}

/// `--max-memory SIZE`, `--max-steps N` and `--max-disk SIZE`: the sizes a run may reach,
/// refused from the plan's estimates before anything runs (`compile::limits`).
#[derive(Args, Clone, Debug, Default)]
pub struct SizeLimits {
    /// Refuse what is estimated to need more memory than this (`16GB`, `800MiB`, bytes);
    /// default: 80 % of the machine's memory.
    #[arg(long, value_name = "SIZE")]
    pub max_memory: Option<String>,
    /// Refuse a run estimated to take more thermal time steps than this (a whole number,
    /// `2e6` allowed); default: 1000000.
    #[arg(long, value_name = "N")]
    pub max_steps: Option<String>,
    /// Refuse a run whose field snapshots are estimated to take more disk than this (`50GB`,
    /// `800MiB`, bytes); default: 50GB.
    #[arg(long, value_name = "SIZE")]
    pub max_disk: Option<String>,
}

impl SizeLimits {
    /// The memory limit in bytes: the flag's size, else the machine's default (None where the
    /// machine's memory is unknown); the failure when the flag is not a size.
    pub fn bytes(&self) -> Result<Option<u64>, Failed> {
        match &self.max_memory {
            Some(text) => size_flag("--max-memory", text)
                .map(Some)
                .map_err(Problem::report),
            None => Ok(memory::default_limit_bytes()),
        }
    }

    /// The step and disk limits (memory left out: the commands that run check it themselves,
    /// on the compiler's estimate and then the octree's count).
    pub fn run_limits(&self) -> Result<Limits, Failed> {
        self.read_run_limits().map_err(Problem::report)
    }

    fn read_run_limits(&self) -> Result<Limits, Problem> {
        let mut limits = Limits::default();
        if let Some(text) = &self.max_steps {
            limits.time_steps = Some(step_count(text)?);
        }
        if let Some(text) = &self.max_disk {
            limits.disk_bytes = Some(size_flag("--max-disk", text)?);
        }
        Ok(limits)
    }

    /// Every limit, memory included (what `hotm check` refuses), or the problem of the first
    /// flag that is not a value, unreported.
    pub fn read_all(&self) -> Result<Limits, Problem> {
        let memory_bytes = match &self.max_memory {
            Some(text) => Some(size_flag("--max-memory", text)?),
            None => memory::default_limit_bytes(),
        };
        Ok(Limits {
            memory_bytes,
            ..self.read_run_limits()?
        })
    }
}

/// A size flag's bytes, or the problem naming the flag.
fn size_flag(flag: &str, text: &str) -> Result<u64, Problem> {
    memory::parse_size(text).ok_or_else(|| {
        Problem::new(
            Code::FlagValue,
            format!(
                "`{flag} {text}`: expected a size such as `16GB`, `800MiB` or a number of bytes"
            ),
        )
    })
}

/// `--max-steps`: a positive whole number, written plainly or as `2e6`.
fn step_count(text: &str) -> Result<u64, Problem> {
    let n: Option<f64> = text.trim().parse().ok();
    match n {
        Some(n) if n.is_finite() && n >= 1.0 && n.fract() == 0.0 && n < u64::MAX as f64 => {
            Ok(n as u64)
        }
        _ => Err(Problem::new(
            Code::FlagValue,
            format!("`--max-steps {text}`: expected a whole number of time steps, at least 1 (`2000000` or `2e6`)"),
        )),
    }
}

/// `--max-memory`, `--max-steps`, `--max-disk` and `--threads`: what a run may use.
#[derive(Args, Clone, Debug, Default)]
pub struct ResourceLimits {
    #[command(flatten)]
    pub memory: SizeLimits,
    /// Worker threads, 1 to 4 per core (default: all cores).
    #[arg(long, value_name = "N", value_parser = thread_count)]
    pub threads: Option<usize>,
}

/// The most threads a flag may ask for: 4 per core of this machine.
pub fn max_threads() -> usize {
    4 * cores()
}

/// The machine's cores (1 where they cannot be counted).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// A count of threads (or of jobs) from 1 to [`max_threads`]: 0 runs nothing, and far more
/// threads than cores only slow a run down (hundreds take minutes to start, 100000 fail).
pub fn thread_count(text: &str) -> Result<usize, String> {
    let max = max_threads();
    let n: usize = text
        .trim()
        .parse()
        .map_err(|_| format!("expected a whole number from 1 to {max}"))?;
    if n == 0 {
        return Err(format!(
            "0 runs nothing: give 1 to {max}, or leave the flag out for one per core"
        ));
    }
    if n > max {
        return Err(format!(
            "at most {max} (4 per core on this machine's {} cores); leave the flag out for one per core",
            cores()
        ));
    }
    Ok(n)
}

/// `--progress-every SECONDS`: the plain progress lines off a terminal.
#[derive(Args, Clone, Debug)]
pub struct ProgressArgs {
    /// Seconds between progress lines on stderr when it is not a terminal (a terminal shows
    /// a bar).
    #[arg(long, value_name = "SECONDS", default_value_t = 5.0, value_parser = positive_seconds)]
    pub progress_every: f64,
}

impl ProgressArgs {
    pub fn interval(&self) -> std::time::Duration {
        std::time::Duration::from_secs_f64(self.progress_every)
    }
}

/// A positive, finite number of seconds (at most a day).
fn positive_seconds(text: &str) -> Result<f64, String> {
    let s: f64 = text
        .trim()
        .parse()
        .map_err(|_| "expected a number of seconds".to_string())?;
    if s.is_finite() && s > 0.0 && s <= 86400.0 {
        Ok(s)
    } else {
        Err("expected seconds above 0 and at most 86400".into())
    }
}

/// `--json` and `--out DIR`: where the results go.
#[derive(Args, Clone, Debug, Default)]
pub struct ResultOutput {
    /// Print the result as JSON on stdout instead of the table or summary.
    #[arg(long)]
    pub json: bool,
    /// Folder for the files the command writes (`--help` of the command lists them).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

impl ResourceLimits {
    /// The run's one rayon pool, of `--threads` workers (all cores without the flag).
    pub fn thread_pool(&self) -> Result<rayon::ThreadPool, Failed> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads.unwrap_or(0))
            .build()
            .map_err(|e| {
                Problem::new(
                    Code::ThreadPool,
                    format!("cannot start the thread pool: {e}"),
                )
                .report()
            })
    }
}
