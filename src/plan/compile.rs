//! Recipe -> plan: the last stage of the front end. Picks a scene, converts the material's
//! properties to SI tables, expands the scan into time-ordered segments (`scan::segments`),
//! resolves `until` against the scan's end, decides the physics (`plan::physics`) and
//! estimates sizes (`estimate`).
//!
//! Defaults the recipe may leave out (documented in the manual):
//! - beam profile: gaussian; segment power: the laser's power;
//! - faces: adiabatic and mechanically free; `ambient`: the domain's initial temperature;
//!   `symmetry = y` makes the y = 0 face adiabatic and a mechanical roller;
//! - time control: `max_travel` 0.25 spot radii per step ([`DEFAULT_MAX_TRAVEL_RADII`]),
//!   smallest step 1e-12 s ([`DEFAULT_MIN_STEP_S`]), largest temperature change per step
//!   500 K ([`DEFAULT_MAX_TEMPERATURE_CHANGE_K`]), no fixed step, no upper step bound;
//! - resolution: `gamma` and `points_per_cell` left to the kernel (None);
//! - melt pool isotherm: the material's solidus;
//! - hatching: angle 0, no rotation, jump speed = hatch speed, no dwells, one layer at z = 0.

mod estimate;
pub mod memory;

pub use estimate::{
    estimate, matrix_entries_per_node, BYTES_PER_MATERIAL_POINT, BYTES_PER_MATRIX_ENTRY,
    BYTES_PER_NODE, DEFAULT_POINTS_PER_CELL_EDGE, FIXED_BYTES, KERNEL_DEFAULT_GAMMA,
};

use super::physics::{decide, SceneFacts};
use super::*;
use crate::lang::diagnostic::{Code, Diagnostic};
use crate::lang::recipe::{self, MoveValue, OutputValue, Property, Recipe, ScanValue, Scene};
use crate::lang::span::Span;
use crate::scan::{self as scan_mod, Hatch, Move, Path, ScanSpec};

/// Largest beam travel per thermal step, in spot radii, unless the recipe sets `max_travel`.
pub const DEFAULT_MAX_TRAVEL_RADII: f64 = 0.25;
/// Smallest thermal step, s, unless the recipe sets `min_dt`.
pub const DEFAULT_MIN_STEP_S: f64 = 1e-12;
/// Largest temperature change of a node in one step, K, unless the recipe sets `max_dT`.
pub const DEFAULT_MAX_TEMPERATURE_CHANGE_K: f64 = 500.0;

/// Compile one scene of a checked recipe. `scene` names it; None takes the only scene.
/// Returns the plan (None on errors) and the diagnostics found on the way.
pub fn compile(recipe: &Recipe, scene: Option<&str>) -> (Option<Plan>, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let scene = match pick_scene(recipe, scene, &mut diagnostics) {
        Some(s) => s,
        None => return (None, diagnostics),
    };
    let plan = compile_scene(recipe, scene, &mut diagnostics);
    (plan, diagnostics)
}

fn pick_scene<'r>(
    recipe: &'r Recipe,
    name: Option<&str>,
    out: &mut Vec<Diagnostic>,
) -> Option<&'r Scene> {
    match name {
        Some(name) => {
            let found = recipe.scenes.iter().find(|s| s.name.value == name);
            if found.is_none() {
                let names: Vec<&str> = recipe
                    .scenes
                    .iter()
                    .map(|s| s.name.value.as_str())
                    .collect();
                let help = crate::lang::diagnostic::did_you_mean_help(name, names.iter().copied())
                    .unwrap_or_else(|| format!("the recipe's scenes: {}", names.join(", ")));
                out.push(
                    Diagnostic::detached(Code::NoScene, format!("no scene `{name}` in the recipe"))
                        .with_help(help),
                );
            }
            found
        }
        None => match recipe.scenes.len() {
            0 => {
                out.push(Diagnostic::detached(Code::NoScene, "the recipe has no scene to compile").with_help(
                    "a plan needs `scene NAME { domain {...} resolution {...} laser {...} scan = ... until = ... }`",
                ));
                None
            }
            1 => recipe.scenes.first(),
            _ => {
                let names: Vec<&str> = recipe
                    .scenes
                    .iter()
                    .map(|s| s.name.value.as_str())
                    .collect();
                out.push(
                    Diagnostic::error(
                        Code::SeveralScenes,
                        "the recipe has several scenes",
                        recipe.scenes[1].name.span,
                        "second scene",
                    )
                    .with_label(recipe.scenes[0].name.span, "first scene")
                    .with_help(format!(
                        "pick one with `--scene NAME` ({})",
                        names.join(", ")
                    )),
                );
                None
            }
        },
    }
}

fn table(p: &Property) -> Table {
    if p.rows.len() == 1 && p.rows[0].0.is_none() {
        return Table::constant(p.rows[0].1.value);
    }
    Table {
        temperatures_k: p
            .rows
            .iter()
            .map(|(t, _)| t.map_or(0.0, |t| t.value))
            .collect(),
        values: p.rows.iter().map(|(_, v)| v.value).collect(),
    }
}

fn phase(p: &recipe::PhaseValue) -> Option<PhaseProperties> {
    Some(PhaseProperties {
        density_kg_per_m3: table(p.density.as_ref()?),
        conductivity_w_per_m_k: table(p.conductivity.as_ref()?),
        heat_capacity_j_per_kg_k: table(p.heat_capacity.as_ref()?),
        expansion_per_k: p.expansion.as_ref().map(table),
        young_pa: p.young.as_ref().map(table),
        poisson: p.poisson.as_ref().map(table),
        viscosity_pa_s: p.viscosity.as_ref().map(table),
        tait: p.tait.map(|(c, g)| Tait {
            c_pa: c.value,
            gamma: g.value,
        }),
        yield_stress_pa: p.yield_stress.as_ref().map(table),
        hardening_pa: p.hardening.as_ref().map(table),
    })
}

/// A recipe material as a plan material; None when required parts are missing (already
/// reported by `lower`).
pub fn material(m: &recipe::Material) -> Option<Material> {
    Some(Material {
        id: m.id.value.clone(),
        name: m.name.clone(),
        source: m.source.clone(),
        solidus_k: m.solidus_k?.value,
        liquidus_k: m.liquidus_k?.value,
        boiling_k: m.boiling_k.map(|b| b.value),
        latent_heat_fusion_j_per_kg: m.latent_heat?.value,
        latent_heat_vaporization_j_per_kg: m.latent_heat_vaporization.map(|l| l.value),
        solid: phase(m.solid.as_ref()?)?,
        liquid: phase(m.liquid.as_ref()?)?,
        gas: m.gas.as_ref().and_then(phase),
    })
}

/// The recipe's scan as a `scan::ScanSpec`, powers defaulting to `laser_power_w`.
pub fn scan_spec(scan: &ScanValue, laser_power_w: f64) -> ScanSpec {
    match scan {
        ScanValue::Path { start_m, moves, .. } => ScanSpec::Path(Path {
            start_m: *start_m,
            moves: moves
                .iter()
                .map(|m| match m {
                    MoveValue::Line {
                        to_m,
                        speed_m_per_s,
                        power_w,
                        ..
                    } => Move::Line {
                        to_m: *to_m,
                        speed_m_per_s: speed_m_per_s.value,
                        power_w: power_w.map_or(laser_power_w, |p| p.value),
                    },
                    MoveValue::Jump {
                        to_m,
                        speed_m_per_s,
                        ..
                    } => Move::Jump {
                        to_m: *to_m,
                        speed_m_per_s: speed_m_per_s.value,
                    },
                    MoveValue::Dwell {
                        duration_s,
                        power_w,
                    } => Move::Dwell {
                        duration_s: duration_s.value,
                        // A dwell is a pause unless it names a power.
                        power_w: power_w.map_or(0.0, |p| p.value),
                    },
                })
                .collect(),
        }),
        ScanValue::Hatch(h) => ScanSpec::Hatch(Hatch {
            region: h.region.value.clone(),
            strategy: h.strategy.clone(),
            hatch_m: h.hatch_m.value,
            angle_rad: h.angle_rad,
            rotate_per_layer_rad: h.rotate_per_layer_rad,
            speed_m_per_s: h.speed_m_per_s.value,
            power_w: h.power_w.map_or(laser_power_w, |p| p.value),
            jump_speed_m_per_s: h
                .jump_speed_m_per_s
                .map_or(h.speed_m_per_s.value, |j| j.value),
            dwell_after_vector_s: h.dwell_after_vector_s,
            layers: h.layers,
            layer_thickness_m: h.layer_thickness_m,
            dwell_between_layers_s: h.dwell_between_layers_s,
            z0_m: h.z0_m,
        }),
        ScanValue::Sequence(parts, _) => {
            ScanSpec::Sequence(parts.iter().map(|p| scan_spec(p, laser_power_w)).collect())
        }
        ScanValue::Segments(segments, _) => ScanSpec::Segments(segments.clone()),
    }
}

fn compile_scene(recipe: &Recipe, scene: &Scene, out: &mut Vec<Diagnostic>) -> Option<Plan> {
    let source_material = recipe.materials.get(scene.domain.material)?;
    let plan_material = material(source_material)?;
    let d = &scene.domain;
    let domain = Domain {
        shape: Shape::Box {
            min_m: d.min_m,
            max_m: d.max_m,
        },
        material: 0,
        initial_temperature_k: d.temperature_k.value,
        symmetric_about_y0: d.symmetric_about_y0.is_some(),
    };
    let laser = Laser {
        power_w: scene.laser.power_w.value,
        radius_m: scene.laser.radius_m.value,
        absorptivity: scene.laser.absorptivity.value,
        profile: scene.laser.profile,
    };
    let spec = scan_spec(&scene.scan, laser.power_w);
    let expected = expected_segments(&spec);
    if expected > scan_mod::MAX_SEGMENTS as f64 {
        out.push(
            Diagnostic::error(
                Code::ScanExpansion,
                format!(
                    "the scan would make about {expected:.1e} segments, more than the limit of {}",
                    scan_mod::MAX_SEGMENTS
                ),
                scene.scan.span(),
                "this scan",
            )
            .with_help("check the units of the hatch spacing and the region (a `1 nm` hatch is a common slip)"),
        );
        return None;
    }
    let segments = match scan_mod::segments(&spec, 0.0) {
        Ok(s) => s,
        Err(e) => {
            out.push(
                Diagnostic::error(
                    Code::ScanExpansion,
                    format!("cannot expand the scan: {e}"),
                    scene.scan.span(),
                    "this scan",
                )
                .with_help("check the scan's region, hatch spacing and speeds"),
            );
            return None;
        }
    };
    if segments.is_empty() {
        out.push(Diagnostic::error(
            Code::EmptyRegion,
            "the scan has no segments",
            scene.scan.span(),
            "empty scan",
        ));
        return None;
    }
    let end_s = segments.last().map_or(0.0, |s| s.end_s);
    let laser_on_length_m = segments
        .iter()
        .filter(|s| s.laser_on)
        .map(Segment::length_m)
        .sum();
    let scan = Scan {
        segments,
        end_s,
        laser_on_length_m,
        region_outlines_m: scan_mod::outlines(&spec),
    };

    let ambient = d.temperature_k.value;
    let free = || Face {
        thermal: ThermalFace::adiabatic(ambient),
        mechanical: MechanicalFace::Free,
    };
    let mut faces = [free(), free(), free(), free(), free(), free()];
    let mut mechanical_condition_asked = false;
    for b in &scene.boundaries {
        let face = &mut faces[b.face];
        if let Some(h) = b.convection {
            face.thermal.convection_w_per_m2_k = h.value;
        }
        if let Some(e) = b.emissivity {
            face.thermal.emissivity = e.value;
        }
        if let Some(a) = b.ambient_k {
            face.thermal.ambient_k = a.value;
        }
        if let Some(t) = b.temperature_k {
            face.thermal.fixed_temperature_k = Some(t.value);
        }
        if let Some(m) = b.mechanics {
            face.mechanical = m.value;
            mechanical_condition_asked |= m.value != MechanicalFace::Free;
        }
    }
    if let Some(sym_span) = d.symmetric_about_y0 {
        let y_min = &mut faces[2];
        if y_min.thermal.convection_w_per_m2_k > 0.0
            || y_min.thermal.emissivity > 0.0
            || y_min.thermal.fixed_temperature_k.is_some()
        {
            out.push(
                Diagnostic::error(
                    Code::OutOfRange,
                    "the symmetry plane y = 0 cannot have a thermal condition",
                    sym_span,
                    "symmetry here",
                )
                .with_help(
                    "remove the `boundary front` (y_min) block: the mirror plane is adiabatic",
                ),
            );
        }
        y_min.thermal = ThermalFace::adiabatic(ambient);
        y_min.mechanical = MechanicalFace::Roller;
    }
    let [x_min, x_max, y_min, y_max, z_min, z_max] = faces;
    let boundaries = Boundaries {
        x_min,
        x_max,
        y_min,
        y_max,
        z_min,
        z_max,
    };

    let r = &scene.resolution;
    let resolution = Resolution {
        finest_m: r.finest_m.value,
        coarsest_m: r.coarsest_m.value,
        refine_within_m: r.refine_within_m.value,
        lme_gamma: r.lme_gamma.map(|g| g.value),
        points_per_cell_edge: r.points_per_cell_edge.map(|p| p.value),
    };

    let mut outputs = Outputs::default();
    for o in &scene.outputs {
        match &o.value {
            OutputValue::MeltPool { isotherm_k } => {
                outputs.melt_pool = Some(MeltPoolOutput {
                    isotherm_k: isotherm_k.map_or(plan_material.solidus_k, |t| t.value),
                })
            }
            OutputValue::CoolingRate { from_k, to_k } => {
                outputs.cooling_rate = Some(CoolingRateOutput {
                    from_k: from_k.value,
                    to_k: to_k.value,
                })
            }
            OutputValue::Probe {
                name, position_m, ..
            } => outputs.probes.push(Probe {
                name: name.clone(),
                position_m: *position_m,
            }),
            OutputValue::Fields { every_s, vars } => {
                let vars = vars
                    .iter()
                    .filter_map(|v| match v.value.as_str() {
                        "temperature" => Some(FieldVar::Temperature),
                        "peak_temperature" => Some(FieldVar::PeakTemperature),
                        "phase" => Some(FieldVar::Phase),
                        "melt_pool" => Some(FieldVar::MeltPool),
                        "displacement" => Some(FieldVar::Displacement),
                        "stress" => Some(FieldVar::Stress),
                        "pressure" => Some(FieldVar::Pressure),
                        "young" => Some(FieldVar::Young),
                        "plastic_strain" => Some(FieldVar::PlasticStrain),
                        _ => None,
                    })
                    .collect::<Vec<_>>();
                let vars = if vars.is_empty() {
                    vec![FieldVar::Temperature]
                } else {
                    vars
                };
                outputs.fields = Some(FieldsOutput {
                    every_s: every_s.value,
                    vars,
                });
            }
            OutputValue::Solidification => outputs.solidification = true,
            OutputValue::Pictures => outputs.pictures = true,
            OutputValue::SurfaceHeight => outputs.surface_height = true,
        }
    }

    let materials = vec![plan_material];
    let physics = decide(
        &scene.physics,
        &SceneFacts {
            boundaries: &boundaries,
            materials: &materials,
            outputs: &outputs,
            mechanical_condition_asked,
        },
    );
    if physics.has(Operator::Mechanics) {
        check_mechanical_properties(source_material, scene.domain.material_span, out);
    }

    let until = scene.until.scan_end_factor * scan.end_s + scene.until.offset_s;
    if !(until > 0.0 && until.is_finite()) {
        out.push(
            Diagnostic::error(
                Code::NonPositive,
                "the end time must be positive",
                scene.until.span,
                format!("{until} s"),
            )
            .with_help("write `until = scan_end + 0.5 ms`"),
        );
        return None;
    }
    let s = &scene.step;
    let time = TimeControl {
        end_s: until,
        max_travel_per_step_radii: s.max_travel.map_or(DEFAULT_MAX_TRAVEL_RADII, |v| v.value),
        fixed_step_s: s.dt_s.map(|v| v.value),
        max_step_s: s.max_dt_s.map(|v| v.value),
        min_step_s: s.min_dt_s.map_or(DEFAULT_MIN_STEP_S, |v| v.value),
        max_temperature_change_k: s
            .max_dtemp_k
            .map_or(DEFAULT_MAX_TEMPERATURE_CHANGE_K, |v| v.value),
    };
    let estimate = estimate(&domain, &resolution, &scan.segments);
    let plan = Plan {
        version: PLAN_VERSION,
        scene: scene.name.value.clone(),
        domain,
        materials,
        laser,
        scan,
        boundaries,
        resolution,
        physics,
        time,
        outputs,
        reference: scene.reference.clone(),
        estimate,
    };
    if out.iter().any(Diagnostic::is_error) {
        return None;
    }
    Some(plan)
}

/// A rough upper count of the segments a scan expands to, computed without expanding it, so a
/// typo such as `hatch = 1 nm` is refused at once.
pub fn expected_segments(spec: &ScanSpec) -> f64 {
    match spec {
        ScanSpec::Path(p) => p.moves.len() as f64,
        ScanSpec::Segments(segments) => segments.len() as f64,
        ScanSpec::Sequence(parts) => {
            parts.iter().map(expected_segments).sum::<f64>() + parts.len() as f64
        }
        ScanSpec::Hatch(h) => {
            let (lo, hi) = match &h.region {
                crate::scan::Region::Rect { center_m, size_m } => (
                    [center_m[0] - size_m[0] / 2.0, center_m[1] - size_m[1] / 2.0],
                    [center_m[0] + size_m[0] / 2.0, center_m[1] + size_m[1] / 2.0],
                ),
                crate::scan::Region::Polygon { vertices_m } => vertices_m.iter().fold(
                    ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
                    |(lo, hi), v| {
                        (
                            [lo[0].min(v[0]), lo[1].min(v[1])],
                            [hi[0].max(v[0]), hi[1].max(v[1])],
                        )
                    },
                ),
            };
            let extent = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt();
            if !(extent.is_finite() && h.hatch_m > 0.0) {
                return 0.0;
            }
            let cell = match h.strategy {
                crate::scan::Strategy::Stripe { width_m, .. } => width_m,
                crate::scan::Strategy::Island { size_m, .. } => size_m,
                _ => extent,
            };
            let pieces = if cell > 0.0 {
                (extent / cell).max(1.0)
            } else {
                1.0
            };
            // Each hatch vector is a line and a jump (and a dwell when asked).
            let per_vector = if h.dwell_after_vector_s > 0.0 {
                3.0
            } else {
                2.0
            };
            f64::from(h.layers) * (extent / h.hatch_m) * pieces * per_vector
        }
    }
}

fn check_mechanical_properties(m: &recipe::Material, used_at: Span, out: &mut Vec<Diagnostic>) {
    let mut missing = Vec::new();
    if let Some(s) = &m.solid {
        for (name, present) in [
            ("young", s.young.is_some()),
            ("poisson", s.poisson.is_some()),
            ("expansion", s.expansion.is_some()),
        ] {
            if !present {
                missing.push(format!("solid.{name}"));
            }
        }
    }
    if let Some(l) = &m.liquid {
        for (name, present) in [
            ("tait", l.tait.is_some()),
            ("viscosity", l.viscosity.is_some()),
        ] {
            if !present {
                missing.push(format!("liquid.{name}"));
            }
        }
    }
    if !missing.is_empty() {
        out.push(
            Diagnostic::error(
                Code::MissingProperty,
                format!("mechanics is on but material `{}` lacks {}", m.id.value, missing.join(", ")),
                used_at,
                "this material",
            )
            .with_label(m.id.span, "material defined here")
            .with_help("add the mechanical properties, or leave mechanics out (`physics { mechanics = off }`)"),
        );
    }
}
