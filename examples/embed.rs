//! Using hotm as a library: compile a recipe held in a string, run it on the kernel with an
//! observer of our own, read the melt pool from the results, and write every output the
//! recipe asks for into a folder (what `hotm run --out DIR` does, with its manifest).
//!
//! Run: `cargo run --release --example embed [OUT_DIR]` (default: `hotm-embed` in the system's
//! temporary folder); a few seconds. `tests/cli/api.rs` runs [`embed`] and checks what it returns.

use hotm::{MemoryWorld, Observer, RunReport, RunSettings, StepView};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// A single short track on a small plate of a made-up steel, coarse enough to run in
/// seconds; `power` is overridden below.
pub const RECIPE: &str = r#"
material steel {
  name = "A made-up steel"  source = "example values"
  solidus = 1700 K  liquidus = 1750 K  latent_heat = 2.7e5 J/kg
  solid  { density = 7900 kg/m^3  conductivity = 25 W/(m K)  heat_capacity = 500 J/(kg K) }
  liquid { density = 7300 kg/m^3  conductivity = 30 W/(m K)  heat_capacity = 800 J/(kg K) }
}
let power = 200 W
scene demo {
  domain { shape = box(1.4 mm, 0.8 mm, 0.4 mm)  material = steel  temperature = 20 degC }
  resolution { finest = 20 um  coarsest = 160 um  refine_within = 80 um }
  laser { power = power  d4sigma = 100 um  absorptivity = 0.35 }
  scan = track(from = (-0.4 mm, 0 mm), to = (0.4 mm, 0 mm), speed = 1 m/s)
  until = scan_end + 0.1 ms
  output {
    melt_pool(isotherm = steel.solidus)
    probe(name = "centre", at = (0 mm, 0 mm, 0 mm))
    pictures()
  }
}
"#;

/// An observer of our own: the accepted steps and the hottest node seen.
#[derive(Default)]
pub struct StepCounter {
    pub steps: usize,
    pub hottest_k: f64,
}

impl Observer for StepCounter {
    fn on_step(&mut self, view: &StepView) {
        self.steps += 1;
        let hottest = view.temperature_k.iter().copied().fold(0.0, f64::max);
        self.hottest_k = self.hottest_k.max(hottest);
    }
}

/// Compile [`RECIPE`] at 120 W, run it and write its outputs into `out`: the run's report and
/// what the observer counted, or the diagnostics and errors as text.
pub fn embed(out: &Path) -> Result<(RunReport, StepCounter), String> {
    // Load and check: sources come through a World (here: memory; `FsWorld` reads files and
    // the embedded standard library).
    let overrides = [hotm::Override {
        name: "power".into(),
        value: "120 W".into(),
    }];
    let loaded = hotm::load_text(&MemoryWorld::new(), "demo.amr", RECIPE, &overrides);
    // Compile the (only) scene to a plan in SI units; it has passed `hotm::validate`.
    let (plan, diagnostics) = hotm::compile(&loaded, None);
    let Some(plan) = plan else {
        let mut all = loaded.diagnostics.clone();
        all.extend(diagnostics);
        return Err(hotm::render(&all, &loaded.sources, false));
    };
    // Run with the default settings (every core, no memory limit) and write the outputs.
    let mut counter = StepCounter::default();
    let report = hotm::run_to_folder(&plan, &RunSettings::default(), &mut counter, out)
        .map_err(|e| e.to_string())?;
    Ok((report, counter))
}

fn main() -> ExitCode {
    let out = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("hotm-embed"));
    let (report, counter) = match embed(&out) {
        Ok(done) => done,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let simulation = &report.simulation;
    let counts = &simulation.results.counts;
    println!(
        "ran `{}`: {} nodes, {} material points, {} steps (our observer saw {}, hottest node {:.0} K)",
        report.summary.scene,
        counts.nodes,
        counts.material_points,
        counts.steps,
        counter.steps,
        counter.hottest_k
    );
    if let Some(pool) = &simulation.melt_pool {
        println!(
            "melt pool at {:.0} K: length {:.1} um, width {:.1} um, depth {:.1} um",
            pool.isotherm_k,
            pool.length_m * 1e6,
            pool.width_m * 1e6,
            pool.depth_m * 1e6
        );
    }
    println!(
        "peak temperature {:.0} K, energy balance error {:.1e}",
        simulation.peak_temperature_k, simulation.results.balance_error
    );
    if let Some(manifest) = &report.manifest {
        println!(
            "wrote into {}: {}",
            out.display(),
            manifest.files.join(", ")
        );
    }
    ExitCode::SUCCESS
}
