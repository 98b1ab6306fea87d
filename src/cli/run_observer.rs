//! `hotm run`'s observer: the progress on stderr (a bar, or plain lines off a terminal), and with `--out` the field snapshots,
//! probe histories and the solidification record, fed by the time loop after every accepted
//! step and written when the run ends.

use super::progress::Progress;
use hotm::kernel::discretization::Discretization;
use hotm::kernel::parallel::Parallelism;
use hotm::kernel::run::{Observer, StepView};
use hotm::output::csv::write_solidification_csv;
use hotm::output::field_snapshots::FieldSnapshots;
use hotm::output::isotherm_velocity::isotherm_velocities;
use hotm::output::observers::{ProbeRecorder, SolidificationObserver};
use hotm::output::probes_png::{draw_probe_history, MeltRange};
use hotm::output::solidification::SolidificationThresholds;
use hotm::plan::Plan;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Progress bar, field snapshots and probe histories, fed by the time loop.
pub struct RunObserver {
    pub progress: Progress,
    end_s: f64,
    fields: Option<FieldSnapshots>,
    probes: Option<ProbeWriter>,
    solidification: Option<SolidificationWriter>,
    error: Option<String>,
}

/// Melt and solidification record per material point (`output { solidification() }`).
struct SolidificationWriter {
    path: PathBuf,
    observer: SolidificationObserver,
    positions: Vec<glam::DVec3>,
    /// Neighbour radius of the isotherm-velocity fit, m (0.75 finest spacings: about two
    /// material points each way; see `output::isotherm_velocity`).
    velocity_radius_m: f64,
    mirror_y0: bool,
}

struct ProbeWriter {
    path: PathBuf,
    /// `probes.png`, its melting range and title, when the plan asks for pictures.
    picture: Option<(PathBuf, MeltRange, String)>,
    recorder: ProbeRecorder,
}

impl RunObserver {
    pub fn new(
        plan: &Plan,
        out: Option<&Path>,
        disc: &Discretization,
        parallelism: Parallelism,
        progress_every: Duration,
    ) -> Result<RunObserver, String> {
        let progress = Progress::new(
            1000,
            "{spinner} [{elapsed_precise}] {bar:30} {msg} (ETA {eta})",
            "run",
            progress_every,
        );
        let material = &plan.materials[plan.domain.material];
        let fields = match out {
            Some(out) => {
                FieldSnapshots::for_plan(plan, out, disc.points.position.len(), parallelism)?
            }
            None => None,
        };
        let probes = match (plan.outputs.probes.is_empty(), out) {
            (false, Some(out)) => {
                let names: Vec<&str> = plan
                    .outputs
                    .probes
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect();
                let melt = MeltRange {
                    solidus_k: material.solidus_k,
                    liquidus_k: material.liquidus_k,
                };
                let title = format!("{}: temperature at the probes", plan.scene);
                Some(ProbeWriter {
                    path: out.join("probes.csv"),
                    picture: plan
                        .outputs
                        .pictures
                        .then(|| (out.join("probes.png"), melt, title)),
                    recorder: ProbeRecorder::new(
                        &names,
                        plan.outputs
                            .probes
                            .iter()
                            .map(|p| p.position_m.into())
                            .collect(),
                    )
                    .map_err(|e| e.to_string())?,
                })
            }
            _ => None,
        };
        let solidification = match (plan.outputs.solidification, out) {
            (true, Some(out)) => {
                let n = disc.points.position.len();
                let thresholds = SolidificationThresholds {
                    solidus_k: material.solidus_k,
                    liquidus_k: material.liquidus_k,
                };
                Some(SolidificationWriter {
                    path: out.join("solidification.csv"),
                    observer: SolidificationObserver::new(n, thresholds)
                        .map_err(|e| e.to_string())?,
                    positions: disc.points.position.clone(),
                    velocity_radius_m: 0.75 * plan.resolution.finest_m,
                    mirror_y0: plan.domain.symmetric_about_y0,
                })
            }
            _ => None,
        };
        Ok(RunObserver {
            progress,
            end_s: plan.time.end_s,
            fields,
            probes,
            solidification,
            error: None,
        })
    }

    pub fn finish(&mut self) -> Result<(), String> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        if let Some(e) = self.fields.as_ref().and_then(|f| f.error()) {
            return Err(e.to_string());
        }
        if let Some(p) = &self.probes {
            let history = &p.recorder.history;
            history.write_csv(&p.path).map_err(|e| e.to_string())?;
            if let Some((path, melt, title)) = &p.picture {
                draw_probe_history(history, *melt, title)
                    .and_then(|c| c.write_png(path))
                    .map_err(|e| format!("probes.png: {e}"))?;
            }
        }
        if let Some(s) = &self.solidification {
            let recorder = &s.observer.recorder;
            let velocities =
                isotherm_velocities(&s.positions, recorder, s.velocity_radius_m, s.mirror_y0);
            write_solidification_csv(&s.path, &s.positions, recorder, &velocities)
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

impl Observer for RunObserver {
    fn on_start(&mut self, view: &StepView) {
        if self.observe(view) {
            if let Some(f) = &mut self.fields {
                f.on_start(view);
            }
        }
    }

    fn on_step(&mut self, view: &StepView) {
        if self.observe(view) {
            if let Some(f) = &mut self.fields {
                f.on_step(view);
            }
        }
    }
}

impl RunObserver {
    /// Progress, probes and solidification at the start and after every accepted step;
    /// whether the field snapshots go on too (nothing is recorded after the first error).
    fn observe(&mut self, view: &StepView) -> bool {
        let fraction = (view.time_s / self.end_s).clamp(0.0, 1.0);
        let end_s = self.end_s;
        self.progress.update((fraction * 1000.0) as u64, || {
            format!(
                "t = {:.3} ms of {:.3} ms, step {}",
                view.time_s * 1e3,
                end_s * 1e3,
                view.step
            )
        });
        if self.error.is_some() || self.fields.as_ref().is_some_and(|f| f.error().is_some()) {
            return false;
        }
        if let Some(p) = &mut self.probes {
            if let Err(e) = p.recorder.observe(view) {
                self.error = Some(e.to_string());
            }
        }
        if let Some(s) = &mut self.solidification {
            if let Err(e) = s.observer.observe(view) {
                self.error = Some(e.to_string());
            }
        }
        true
    }
}
