//! The checks every plan passes before the kernel sees it, however it was made: compiled from
//! a recipe (the compiler runs them on what it compiled, so `hotm check` refuses what
//! `hotm run` would), read from JSON (`hotm run PLAN.json`), or built in code (the kernel runs
//! them at its entry).
//!
//! One function per concern, each listed once in [`CHECKS`]; adding a check is one function
//! and one entry. A plan has no source text, so a diagnostic here has no span and names the
//! plan fields at fault in its message (`refusal`). Checks never index past what they have
//! checked and never panic, whatever the plan holds.

// Negated comparisons (`!(x > 0.0)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{FieldVar, Operator, Plan};
use crate::diagnostic::{Code, Diagnostic};

/// One concern: push what it finds wrong with the plan.
type Check = fn(&Plan, &mut Vec<Diagnostic>);

/// Every check, in the order their diagnostics are reported (the kernel refuses a plan with
/// the first error).
const CHECKS: &[Check] = &[
    domain_has_volume,
    domain_material_exists,
    end_time_is_positive,
    laser_radius_is_positive,
    absorptivity_is_a_fraction,
    travel_per_step_is_positive,
    fixed_step_is_positive_and_reaches_the_end,
    step_bounds_are_positive,
    symmetric_box_starts_at_y0,
    melt_pool_is_resolved,
    segments_run_forward_with_power,
    probe_names_are_columns,
    surface_height_has_mechanics,
    mechanical_fields_have_mechanics,
    super::validate_evaporation::evaporation_data_is_complete,
];

/// Most steps a forced time step may take to reach the end time.
const MAX_FORCED_STEPS: f64 = 5e7;

/// Check the plan: every problem found, errors and warnings (empty for a plan the kernel can
/// run as given).
pub fn validate(plan: &Plan) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for check in CHECKS {
        check(plan, &mut out);
    }
    out
}

/// An error about the plan `fields`, which the message names after `what`.
fn refusal(code: Code, fields: &[&str], what: impl Into<String>, help: &str) -> Diagnostic {
    let names: Vec<String> = fields.iter().map(|f| format!("`{f}`")).collect();
    let noun = if fields.len() == 1 { "field" } else { "fields" };
    Diagnostic::detached(
        code,
        format!("{} (plan {noun} {})", what.into(), names.join(", ")),
    )
    .with_help(help)
}

fn domain_has_volume(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let (lo, hi) = plan.domain.shape.bounds();
    if (0..3).any(|d| !(hi[d] > lo[d]) || !lo[d].is_finite() || !hi[d].is_finite()) {
        out.push(refusal(
            Code::EmptyRegion,
            &["domain.shape"],
            "domain box has no volume",
            "give the box a positive size along x, y and z",
        ));
    }
}

fn domain_material_exists(plan: &Plan, out: &mut Vec<Diagnostic>) {
    if plan.domain.material >= plan.materials.len() {
        out.push(refusal(
            Code::OutOfRange,
            &["domain.material", "materials"],
            "domain material index out of range",
            "name a material the plan defines",
        ));
    }
}

fn end_time_is_positive(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let end_s = plan.time.end_s;
    if !(end_s.is_finite() && end_s > 0.0) {
        out.push(refusal(
            Code::NonPositive,
            &["time.end_s"],
            format!("end time {end_s} s must be positive"),
            "set a positive end time",
        ));
    }
}

fn laser_radius_is_positive(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let radius_m = plan.laser.radius_m;
    if !(radius_m > 0.0 && radius_m.is_finite()) {
        out.push(refusal(
            Code::NonPositive,
            &["laser.radius_m"],
            "laser radius must be positive",
            "set the spot radius (1/e^2), e.g. 50 um",
        ));
    }
}

fn absorptivity_is_a_fraction(plan: &Plan, out: &mut Vec<Diagnostic>) {
    if !(0.0..=1.0).contains(&plan.laser.absorptivity) {
        out.push(refusal(
            Code::OutOfRange,
            &["laser.absorptivity"],
            "absorptivity must lie in [0, 1]",
            "set absorptivity between 0 and 1",
        ));
    }
}

fn travel_per_step_is_positive(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let t = &plan.time;
    if !(t.max_travel_per_step_radii > 0.0) && t.fixed_step_s.is_none() {
        out.push(refusal(
            Code::NonPositive,
            &["time.max_travel_per_step_radii"],
            "max travel per step must be positive",
            "use e.g. 0.25 spot radii per step",
        ));
    }
}

fn fixed_step_is_positive_and_reaches_the_end(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let t = &plan.time;
    let Some(f) = t.fixed_step_s else { return };
    if !(f > 0.0 && f.is_finite()) {
        out.push(refusal(
            Code::NonPositive,
            &["time.fixed_step_s"],
            "forced time step must be positive",
            "remove the forced step or make it positive",
        ));
    } else if t.end_s / f > MAX_FORCED_STEPS {
        out.push(refusal(
            Code::OutOfRange,
            &["time.fixed_step_s", "time.end_s"],
            format!(
                "forced step {f:e} s needs {:.1e} steps to reach {:e} s",
                t.end_s / f,
                t.end_s
            ),
            "use a larger step or let the kernel choose (travel per step)",
        ));
    }
}

fn step_bounds_are_positive(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let t = &plan.time;
    if !(t.min_step_s > 0.0) || !(t.max_temperature_change_k > 0.0) {
        out.push(refusal(
            Code::NonPositive,
            &["time.min_step_s", "time.max_temperature_change_k"],
            "min step and max temperature change must be positive",
            "use e.g. 1e-9 s and 200 K",
        ));
    }
}

fn symmetric_box_starts_at_y0(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let (lo, hi) = plan.domain.shape.bounds();
    if plan.domain.symmetric_about_y0 && lo[1].abs() > 1e-12 * (hi[1] - lo[1]) {
        out.push(refusal(
            Code::OutOfRange,
            &["domain.shape", "domain.symmetric_about_y0"],
            "a symmetric plan's box must start at y = 0",
            "set the box's y minimum to 0",
        ));
    }
}

/// A melt pool smaller than one cell cannot be located by the shape functions: with the
/// finest spacing above the spot radius the isotherm search reports a zero or cell-sized pool
/// (finest 100 um under a 25 um spot: "length 0.0 um" where the pool is real,
/// `recipes/stress/coarse-spacing.amr`). A plan that asks for melt-pool outputs is refused;
/// a thermal-only plan goes ahead (`lang::check` warns, `amr::coarse_resolution`).
fn melt_pool_is_resolved(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let o = &plan.outputs;
    let pool_outputs = o.melt_pool.is_some() || o.cooling_rate.is_some() || o.solidification;
    if pool_outputs && plan.resolution.finest_m > plan.laser.radius_m {
        out.push(refusal(
            Code::CoarseResolution,
            &["resolution.finest_m", "laser.radius_m"],
            format!(
                "the finest spacing ({:.1} um) is coarser than the spot radius ({:.1} um): the melt pool, cooling rate and solidification outputs cannot be resolved",
                plan.resolution.finest_m * 1e6,
                plan.laser.radius_m * 1e6
            ),
            "set `finest` to a fifth of the spot radius or less, or drop the melt-pool outputs for a far-field thermal run",
        ));
    }
}

/// The first segment that runs backwards in time or has a negative or non-finite power.
fn segments_run_forward_with_power(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let bad = plan.scan.segments.iter().position(|seg| {
        !(seg.end_s >= seg.start_s) || !seg.power_w.is_finite() || seg.power_w < 0.0
    });
    if let Some(index) = bad {
        out.push(refusal(
            Code::OutOfRange,
            &[&format!("scan.segments[{index}]")],
            "scan segment with negative duration or power",
            "check the scan",
        ));
    }
}

/// Probe names become CSV column names (`output::csv::ProbeHistory`, whose rule this is):
/// letters, digits, `_`, `-` or `.`, and each name once.
fn probe_names_are_columns(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let probes = &plan.outputs.probes;
    for (index, probe) in probes.iter().enumerate() {
        let name = probe.name.as_str();
        let safe = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.');
        let repeated = probes[..index].iter().any(|p| p.name == name);
        if !safe || repeated {
            out.push(refusal(
                Code::ProbeName,
                &[&format!("outputs.probes[{index}].name")],
                format!("probe name `{name}` is empty, repeated or contains a character other than letters, digits, `_`, `-`, `.`"),
                "name probes with letters, digits, `_`, `-` or `.`, each name once",
            ));
        }
    }
}

/// The surface height samples the mechanics' displacement: without mechanics there is none.
/// (A recipe cannot ask for it with mechanics off: `lang::check` refuses that with a span.)
fn surface_height_has_mechanics(plan: &Plan, out: &mut Vec<Diagnostic>) {
    if plan.outputs.surface_height && !plan.physics.has(Operator::Mechanics) {
        out.push(refusal(
            Code::PhysicsConflict,
            &["outputs.surface_height", "physics.on"],
            "the plan asks for the surface height but its physics leaves mechanics out",
            "use `physics = auto` or list `mechanics`, or drop `surface_height()`",
        ));
    }
}

/// A mechanical field var needs mechanics: refuse rather than write a series without the
/// asked arrays.
fn mechanical_fields_have_mechanics(plan: &Plan, out: &mut Vec<Diagnostic>) {
    let Some(fields) = &plan.outputs.fields else {
        return;
    };
    let mechanical: Vec<&str> = fields
        .vars
        .iter()
        .filter_map(|v| match v {
            FieldVar::Displacement => Some("displacement"),
            FieldVar::Stress => Some("stress"),
            FieldVar::Pressure => Some("pressure"),
            FieldVar::Young => Some("young"),
            FieldVar::PlasticStrain => Some("plastic_strain"),
            _ => None,
        })
        .collect();
    if !mechanical.is_empty() && !plan.physics.has(Operator::Mechanics) {
        out.push(refusal(
            Code::PhysicsConflict,
            &["outputs.fields.vars", "physics.on"],
            format!(
                "fields(vars = ...) asks for {} but the plan's physics leaves mechanics out",
                mechanical.join(", ")
            ),
            "use `physics = auto` or list `mechanics`",
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::*;

    /// A small plan every check passes: a 1 x 0.5 x 0.5 mm box, one track, a melt pool.
    fn good_plan() -> Plan {
        let table = Table::constant;
        let phase = PhaseProperties {
            density_kg_per_m3: table(8000.0),
            conductivity_w_per_m_k: table(20.0),
            heat_capacity_j_per_kg_k: table(500.0),
            expansion_per_k: None,
            young_pa: None,
            poisson: None,
            viscosity_pa_s: None,
            tait: None,
            yield_stress_pa: None,
            hardening_pa: None,
        };
        let face = || Face {
            thermal: ThermalFace::adiabatic(293.0),
            mechanical: MechanicalFace::Free,
        };
        Plan {
            version: PLAN_VERSION,
            scene: "s".into(),
            domain: Domain {
                shape: Shape::Box {
                    min_m: [-0.5e-3, 0.0, -0.5e-3],
                    max_m: [0.5e-3, 0.5e-3, 0.0],
                },
                material: 0,
                initial_temperature_k: 293.0,
                symmetric_about_y0: true,
            },
            materials: vec![Material {
                id: "m".into(),
                name: "m".into(),
                source: String::new(),
                solidus_k: 1500.0,
                liquidus_k: 1600.0,
                boiling_k: None,
                latent_heat_fusion_j_per_kg: 0.0,
                latent_heat_vaporization_j_per_kg: None,
                molar_mass_kg_per_mol: None,
                recondensation: crate::plan::DEFAULT_RECONDENSATION,
                solid: phase.clone(),
                liquid: phase,
                gas: None,
            }],
            laser: Laser {
                power_w: 100.0,
                radius_m: 50e-6,
                absorptivity: 0.4,
                profile: Profile::Gaussian,
            },
            scan: Scan {
                segments: vec![Segment {
                    from: [-0.2e-3, 0.0, 0.0],
                    to: [0.2e-3, 0.0, 0.0],
                    start_s: 0.0,
                    end_s: 1e-3,
                    power_w: 100.0,
                    laser_on: true,
                }],
                end_s: 1e-3,
                laser_on_length_m: 0.4e-3,
                region_outlines_m: Vec::new(),
            },
            boundaries: Boundaries {
                x_min: face(),
                x_max: face(),
                y_min: face(),
                y_max: face(),
                z_min: face(),
                z_max: face(),
            },
            resolution: Resolution {
                finest_m: 10e-6,
                coarsest_m: 80e-6,
                refine_within_m: 50e-6,
                lme_gamma: None,
                points_per_cell_edge: None,
            },
            physics: Physics {
                on: vec![Operator::Conduction, Operator::Laser],
                left_out: Vec::new(),
            },
            time: TimeControl {
                end_s: 1.2e-3,
                max_travel_per_step_radii: 0.25,
                fixed_step_s: None,
                max_step_s: None,
                min_step_s: 1e-12,
                max_temperature_change_k: 500.0,
            },
            outputs: Outputs {
                melt_pool: Some(MeltPoolOutput { isotherm_k: 1500.0 }),
                probes: vec![Probe {
                    name: "centre".into(),
                    position_m: [0.0, 0.0, 0.0],
                }],
                ..Outputs::default()
            },
            reference: None,
            estimate: Estimate::default(),
        }
    }

    #[test]
    fn a_good_plan_passes() {
        assert_eq!(validate(&good_plan()), Vec::new());
    }

    /// Each concern refuses its own fault, with its code and the plan field in the message.
    #[test]
    fn each_check_refuses_its_fault() {
        type Fault = fn(&mut Plan);
        let faults: &[(Fault, Code, &str)] = &[
            (
                |p| {
                    p.domain.shape = Shape::Box {
                        min_m: [0.0; 3],
                        max_m: [1e-3, 1e-3, f64::NAN],
                    }
                },
                Code::EmptyRegion,
                "`domain.shape`",
            ),
            (
                |p| p.domain.material = 5,
                Code::OutOfRange,
                "`domain.material`",
            ),
            (|p| p.materials.clear(), Code::OutOfRange, "`materials`"),
            (|p| p.time.end_s = -1.0, Code::NonPositive, "`time.end_s`"),
            (
                |p| p.laser.radius_m = f64::NAN,
                Code::NonPositive,
                "`laser.radius_m`",
            ),
            (
                |p| p.laser.absorptivity = 5.0,
                Code::OutOfRange,
                "`laser.absorptivity`",
            ),
            (
                |p| p.time.max_travel_per_step_radii = 0.0,
                Code::NonPositive,
                "`time.max_travel_per_step_radii`",
            ),
            (
                |p| p.time.fixed_step_s = Some(0.0),
                Code::NonPositive,
                "`time.fixed_step_s`",
            ),
            (
                |p| p.time.fixed_step_s = Some(1e-15),
                Code::OutOfRange,
                "`time.end_s`",
            ),
            (
                |p| p.time.min_step_s = 0.0,
                Code::NonPositive,
                "`time.min_step_s`",
            ),
            (
                |p| p.time.max_temperature_change_k = f64::NAN,
                Code::NonPositive,
                "`time.max_temperature_change_k`",
            ),
            (
                |p| {
                    p.domain.shape = Shape::Box {
                        min_m: [-1e-3; 3],
                        max_m: [1e-3, 1e-3, 0.0],
                    }
                },
                Code::OutOfRange,
                "`domain.symmetric_about_y0`",
            ),
            (
                |p| p.resolution.finest_m = 60e-6,
                Code::CoarseResolution,
                "`resolution.finest_m`",
            ),
            (
                |p| p.scan.segments[0].power_w = -1.0,
                Code::OutOfRange,
                "`scan.segments[0]`",
            ),
            (
                |p| p.scan.segments[0].end_s = -1.0,
                Code::OutOfRange,
                "`scan.segments[0]`",
            ),
            (
                |p| p.outputs.probes[0].name = "side 50um".into(),
                Code::ProbeName,
                "`outputs.probes[0].name`",
            ),
            (
                |p| p.outputs.probes.push(p.outputs.probes[0].clone()),
                Code::ProbeName,
                "`outputs.probes[1].name`",
            ),
            (
                |p| p.outputs.surface_height = true,
                Code::PhysicsConflict,
                "`outputs.surface_height`",
            ),
            (
                |p| {
                    p.outputs.fields = Some(FieldsOutput {
                        every_s: 1e-4,
                        vars: vec![FieldVar::Temperature, FieldVar::Stress],
                    })
                },
                Code::PhysicsConflict,
                "`outputs.fields.vars`",
            ),
        ];
        for (index, (fault, code, field)) in faults.iter().enumerate() {
            let mut plan = good_plan();
            fault(&mut plan);
            let found = validate(&plan);
            assert!(
                found.iter().any(|d| d.is_error()
                    && d.code == *code
                    && d.primary.is_none()
                    && d.message.contains(field)
                    && d.help.is_some()),
                "fault {index}: expected {code} naming {field}, found {found:#?}"
            );
        }
    }

    /// Mechanics on lifts the mechanical-output refusals; a thermal-only plan may be coarse.
    #[test]
    fn refusals_lift_with_what_they_ask_for() {
        let mut plan = good_plan();
        plan.physics.on.push(Operator::Mechanics);
        plan.outputs.surface_height = true;
        plan.outputs.fields = Some(FieldsOutput {
            every_s: 1e-4,
            vars: vec![FieldVar::Displacement, FieldVar::Stress],
        });
        assert_eq!(validate(&plan), Vec::new());
        let mut thermal = good_plan();
        thermal.outputs.melt_pool = None;
        thermal.resolution.finest_m = 60e-6;
        assert_eq!(validate(&thermal), Vec::new());
    }

    /// Whatever the numbers, validation reports and never panics.
    #[test]
    fn absurd_plans_are_reported_not_panics() {
        let mut plan = good_plan();
        plan.materials.clear();
        plan.domain.material = usize::MAX;
        plan.domain.shape = Shape::Box {
            min_m: [f64::INFINITY; 3],
            max_m: [f64::NEG_INFINITY; 3],
        };
        plan.laser.radius_m = f64::NAN;
        plan.laser.absorptivity = f64::NAN;
        plan.time = TimeControl {
            end_s: f64::NAN,
            max_travel_per_step_radii: f64::NAN,
            fixed_step_s: Some(f64::INFINITY),
            max_step_s: None,
            min_step_s: f64::NAN,
            max_temperature_change_k: -1.0,
        };
        plan.scan.segments.clear();
        plan.outputs.probes.clear();
        let found = validate(&plan);
        assert!(
            found.len() >= 7 && found.iter().all(Diagnostic::is_error),
            "{found:#?}"
        );
    }
}
