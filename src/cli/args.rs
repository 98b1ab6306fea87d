//! The argument groups several commands share, declared once and flattened into each
//! command's `Args`: the overrides (`--set`), the recipe input (a file, `--set`, `--scene`),
//! the memory limit (`--max-memory`), the resource limits (`--max-memory`, `--threads`), the
//! result outputs (`--json`, `--out`) and the progress interval (`--progress-every`); with the
//! one reading of each, bounded values checked as the arguments are parsed.

use super::report::{Failed, Problem};
use clap::Args;
use hotm::compile::memory;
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

/// `--max-memory SIZE`.
#[derive(Args, Clone, Debug, Default)]
pub struct MemoryLimit {
    /// Refuse what is estimated to need more memory than this (`16GB`, `800MiB`, bytes);
    /// default: 80 % of the machine's memory.
    #[arg(long, value_name = "SIZE")]
    pub max_memory: Option<String>,
}

impl MemoryLimit {
    /// The limit in bytes: the flag's size, else the machine's default (None where the
    /// machine's memory is unknown); the failure when the flag is not a size.
    pub fn bytes(&self) -> Result<Option<u64>, Failed> {
        match &self.max_memory {
            Some(text) => match memory::parse_size(text) {
                Some(bytes) => Ok(Some(bytes)),
                None => Err(Problem::new(
                    Code::FlagValue,
                    format!(
                        "`--max-memory {text}`: expected a size such as `16GB`, `800MiB` or a number of bytes"
                    ),
                )
                .report()),
            },
            None => Ok(memory::default_limit_bytes()),
        }
    }
}

/// `--max-memory` and `--threads`: what a run may use.
#[derive(Args, Clone, Debug, Default)]
pub struct ResourceLimits {
    #[command(flatten)]
    pub memory: MemoryLimit,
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
