//! Lowering and compiling: unit conversion, defaults, `until`, symmetry, faces, the physics
//! rule, the mapping of hatching strategies onto `scan::ScanSpec`, imports, `--set` and ORNL
//! event files, each checked on a small recipe held in memory.

use hotm::plan::{FieldVar, MechanicalFace, Operator, Plan};
use hotm::scan::{IslandOrder, Region, ScanSpec, Strategy};
use hotm::{MemoryWorld, Override};

const MATERIAL: &str = r#"
material alloy {
  name = "Alloy"  source = "test"
  solidus = 1500 K  liquidus = 1600 K  latent_heat = LATENT
  solid {
    density = 8 g/cm^3
    conductivity = table { 300 K: 10 W/(m K), 1226.85 degC: 30 W/(m K) }
    heat_capacity = 500 J/(kg K)
    expansion = 1.3e-5 1/K  young = 7 GPa  poisson = 0.3
  }
  liquid { density = 7500 kg/m^3  conductivity = 30 W/(m K)  heat_capacity = 700 J/(kg K)
           viscosity = 7 mPa s  tait = (7e7 Pa, 7) }
}
"#;

fn recipe(scene_body: &str, latent: &str) -> String {
    format!(
        "{}\nlet power = 150 W\nlet speed = 0.5 m/s\nscene s {{\n  domain {{ shape = box(4 mm, 4 mm, 1 mm)  material = alloy  temperature = 20 degC }}\n  resolution {{ finest = 20 um  coarsest = 160 um  refine_within = 100 um }}\n  laser {{ power = power  d4sigma = 100 um  absorptivity = 0.4 }}\n{scene_body}\n}}\n",
        MATERIAL.replace("LATENT", latent)
    )
}

const TRACK: &str = "  scan = track(from = (-1 mm, 0 mm), to = (1 mm, 0 mm), speed = speed)\n  until = scan_end + 0.5 ms";

fn plan_of(text: &str, overrides: &[Override]) -> Plan {
    let world = MemoryWorld::new();
    let loaded = hotm::load_text(&world, "t.amr", text, overrides);
    let (plan, diagnostics) = hotm::compile(&loaded, None);
    let mut all = loaded.diagnostics.clone();
    all.extend(diagnostics);
    plan.unwrap_or_else(|| panic!("{}", hotm::render(&all, &loaded.sources, false)))
}

#[test]
fn units_convert_to_si() {
    let plan = plan_of(&recipe(TRACK, "2.5e5 J/kg"), &[]);
    assert_eq!(plan.domain.initial_temperature_k, 293.15, "20 degC");
    assert_eq!(plan.laser.radius_m, 5e-5, "d4sigma / 2");
    let m = &plan.materials[0];
    assert_eq!(m.solid.density_kg_per_m3.values, vec![8000.0], "8 g/cm^3");
    assert_eq!(
        m.solid.conductivity_w_per_m_k.temperatures_k,
        vec![300.0, 1500.0]
    );
    assert_eq!(
        m.solid.young_pa.as_ref().map(|t| t.values.clone()),
        Some(vec![7e9])
    );
    assert_eq!(
        m.liquid.viscosity_pa_s.as_ref().map(|t| t.values.clone()),
        Some(vec![7e-3])
    );
    assert_eq!(m.liquid.tait.map(|t| (t.c_pa, t.gamma)), Some((7e7, 7.0)));
    let (min, max) = plan.domain.shape.bounds();
    assert_eq!((min, max), ([-2e-3, -2e-3, -1e-3], [2e-3, 2e-3, 0.0]));
}

#[test]
fn scan_times_defaults_and_until() {
    let plan = plan_of(&recipe(TRACK, "2.5e5 J/kg"), &[]);
    assert_eq!(plan.scan.segments.len(), 1);
    let s = &plan.scan.segments[0];
    assert_eq!(s.power_w, 150.0, "segment power defaults to the laser's");
    assert!((plan.scan.end_s - 2e-3 / 0.5).abs() < 1e-15);
    assert!((plan.time.end_s - (plan.scan.end_s + 0.5e-3)).abs() < 1e-15);
    assert_eq!(plan.time.max_travel_per_step_radii, 0.25);
    assert_eq!(plan.time.min_step_s, 1e-12);
    assert_eq!(plan.time.max_temperature_change_k, 500.0);
    let affine = TRACK.replace(
        "until = scan_end + 0.5 ms",
        "until = (scan_end + 0.1 ms) * 2\n  step { dt = 1 us  max_dT = 100 K }",
    );
    let plan = plan_of(&recipe(&affine, "2.5e5 J/kg"), &[]);
    assert!((plan.time.end_s - 2.0 * (plan.scan.end_s + 1e-4)).abs() < 1e-15);
    assert_eq!(plan.time.fixed_step_s, Some(1e-6));
    assert_eq!(plan.time.max_temperature_change_k, 100.0);
}

#[test]
fn set_overrides_flow_into_derived_lets() {
    let body = TRACK.replace("speed = speed)", "speed = 2 * speed)");
    let plan = plan_of(
        &recipe(&body, "2.5e5 J/kg"),
        &[Override {
            name: "speed".into(),
            value: "1 m/s".into(),
        }],
    );
    assert!((plan.scan.end_s - 2e-3 / 2.0).abs() < 1e-15);
}

#[test]
fn physics_auto_rule() {
    // No convection, no emissivity, no outputs, latent heat: conduction, laser, latent heat,
    // phase tracking (implied by latent heat).
    let plan = plan_of(&recipe(TRACK, "2.5e5 J/kg"), &[]);
    assert_eq!(
        plan.physics.on,
        vec![
            Operator::Conduction,
            Operator::Laser,
            Operator::LatentHeat,
            Operator::PhaseTracking
        ]
    );
    let left: Vec<Operator> = plan.physics.left_out.iter().map(|l| l.operator).collect();
    assert_eq!(
        left,
        vec![
            Operator::Convection,
            Operator::Radiation,
            Operator::Mechanics,
            Operator::Evaporation
        ]
    );
    assert!(plan.physics.left_out.iter().all(|l| !l.reason.is_empty()));
    let evaporation = &plan.physics.left_out[3].reason;
    assert!(evaporation.contains("no boiling point"), "{evaporation}");

    // Zero latent heat, no melt output: neither latent heat nor phase tracking.
    let plan = plan_of(&recipe(TRACK, "0 J/kg"), &[]);
    assert!(!plan.physics.has(Operator::LatentHeat) && !plan.physics.has(Operator::PhaseTracking));
    // ... but a melt pool output needs the phase.
    let with_output = format!("{TRACK}\n  output {{ melt_pool() }}");
    let plan = plan_of(&recipe(&with_output, "0 J/kg"), &[]);
    assert!(plan.physics.has(Operator::PhaseTracking) && !plan.physics.has(Operator::LatentHeat));
    assert_eq!(
        plan.outputs.melt_pool.as_ref().map(|m| m.isotherm_k),
        Some(1500.0),
        "solidus by default"
    );

    // Faces: convection and radiation on; bottom fixed; a mechanical condition asks for mechanics.
    let faces = format!(
        "{TRACK}\n  boundary top {{ convection = 10 W/(m^2 K)  emissivity = 0.5 }}\n  boundary bottom {{ temperature = 300 K  mechanics = fixed }}"
    );
    let plan = plan_of(&recipe(&faces, "2.5e5 J/kg"), &[]);
    for op in [
        Operator::Convection,
        Operator::Radiation,
        Operator::Mechanics,
    ] {
        assert!(plan.physics.has(op), "{op:?}");
    }
    assert_eq!(plan.boundaries.z_max.thermal.convection_w_per_m2_k, 10.0);
    assert_eq!(
        plan.boundaries.z_max.thermal.ambient_k, 293.15,
        "ambient defaults to the initial temperature"
    );
    assert_eq!(
        plan.boundaries.z_min.thermal.fixed_temperature_k,
        Some(300.0)
    );
    assert_eq!(plan.boundaries.z_min.mechanical, MechanicalFace::Fixed);

    // A mechanical field output asks for mechanics; forcing wins both ways.
    let fields =
        format!("{TRACK}\n  output {{ fields(every = 0.1 ms, vars = [temperature, stress]) }}");
    let plan = plan_of(&recipe(&fields, "2.5e5 J/kg"), &[]);
    assert!(plan.physics.has(Operator::Mechanics));
    assert_eq!(
        plan.outputs.fields.as_ref().map(|f| f.vars.clone()),
        Some(vec![FieldVar::Temperature, FieldVar::Stress])
    );
    // Forcing wins both ways; mechanics off leaves a fixed face unused...
    let forced = format!(
        "{TRACK}\n  boundary bottom {{ mechanics = fixed }}\n  physics {{ mechanics = off  radiation = on }}"
    );
    let plan = plan_of(&recipe(&forced, "2.5e5 J/kg"), &[]);
    assert!(!plan.physics.has(Operator::Mechanics) && plan.physics.has(Operator::Radiation));
    assert!(plan
        .physics
        .left_out
        .iter()
        .any(|l| l.operator == Operator::Mechanics && l.reason.contains("turned off")));
    // ... but a mechanical output with mechanics off is an error, not a silent omission.
    let refused = format!("{fields}\n  physics {{ mechanics = off }}");
    let loaded = hotm::load_text(
        &MemoryWorld::new(),
        "t.amr",
        &recipe(&refused, "2.5e5 J/kg"),
        &[],
    );
    let (plan, diagnostics) = hotm::compile(&loaded, None);
    assert!(plan.is_none());
    let codes: Vec<hotm::Code> = loaded
        .diagnostics
        .iter()
        .chain(&diagnostics)
        .map(|d| d.code)
        .collect();
    assert_eq!(codes, vec![hotm::Code::PhysicsConflict]);
}

#[test]
fn symmetry_about_y0() {
    let text = recipe(TRACK, "2.5e5 J/kg").replace(
        "shape = box(4 mm, 4 mm, 1 mm)",
        "shape = box(min = (-2 mm, 0 mm, -1 mm), max = (2 mm, 2 mm, 0 mm))  symmetry = y",
    );
    let plan = plan_of(&text, &[]);
    assert!(plan.domain.symmetric_about_y0);
    assert_eq!(plan.boundaries.y_min.mechanical, MechanicalFace::Roller);
}

#[test]
fn hatching_maps_onto_the_scan_spec() {
    // Hatch expansion belongs to the scan module; here only the mapping is checked.
    let text = format!(
        "{}\nscan squares = island(region = rect(2 mm, 1 mm, center = (0.5 mm, 0 mm)), island = 0.5 mm, shift = 0.1 mm,\n  order = shuffled, seed = 7, hatch = 80 um, angle = 45 deg, rotate_per_layer = 67 deg, speed = 1 m/s,\n  layers = 3, layer_thickness = 40 um, layer_dwell = 1 s)\nscan stripes = stripe(region = polygon([(0 mm, 0 mm), (1 mm, 0 mm), (0 mm, 1 mm)]), width = 0.4 mm, overlap = 20 um, hatch = 0.1 mm, speed = 2 m/s, power = 90 W, jump_speed = 5 m/s)\n",
        MATERIAL.replace("LATENT", "1 J/kg")
    );
    let loaded = hotm::load_text(&MemoryWorld::new(), "t.amr", &text, &[]);
    assert!(
        loaded.diagnostics.is_empty(),
        "{}",
        hotm::render(&loaded.diagnostics, &loaded.sources, false)
    );
    let scan = |name: &str| {
        let (_, value) = loaded
            .recipe
            .scans
            .iter()
            .find(|(n, _)| n.value == name)
            .unwrap_or_else(|| panic!("{name}"));
        hotm::compile::scan_spec(value, 123.0)
    };
    let ScanSpec::Hatch(h) = scan("squares") else {
        panic!("not a hatch")
    };
    assert_eq!(
        h.region,
        Region::Rect {
            center_m: [5e-4, 0.0],
            size_m: [2e-3, 1e-3]
        }
    );
    assert_eq!(
        h.strategy,
        Strategy::Island {
            size_m: 5e-4,
            shift_m: 1e-4,
            overlap_m: 0.0,
            order: IslandOrder::Shuffled { seed: 7 }
        }
    );
    assert_eq!(h.hatch_m, 8e-5);
    assert!((h.angle_rad - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    assert!((h.rotate_per_layer_rad - 67f64.to_radians()).abs() < 1e-15);
    assert_eq!(
        (h.power_w, h.speed_m_per_s, h.jump_speed_m_per_s),
        (123.0, 1.0, 1.0),
        "power from the laser, jumps at hatch speed"
    );
    assert_eq!(
        (h.layers, h.layer_thickness_m, h.dwell_between_layers_s),
        (3, 4e-5, 1.0)
    );
    let ScanSpec::Hatch(h) = scan("stripes") else {
        panic!("not a hatch")
    };
    assert_eq!(
        h.strategy,
        Strategy::Stripe {
            width_m: 4e-4,
            overlap_m: 2e-5
        }
    );
    assert_eq!(
        h.region,
        Region::Polygon {
            vertices_m: vec![[0.0, 0.0], [1e-3, 0.0], [0.0, 1e-3]]
        }
    );
    assert_eq!((h.power_w, h.jump_speed_m_per_s), (90.0, 5.0));
}

#[test]
fn use_prefers_the_recipe_folder_then_the_stdlib() {
    let local = MATERIAL.replace("LATENT", "2.5e5 J/kg");
    let stdlib = local.replace("solidus = 1500 K", "solidus = 1400 K");
    let main = recipe(TRACK, "").replace(&MATERIAL.replace("LATENT", ""), "use materials/alloy\n");
    let world = MemoryWorld::new().with_stdlib_file("materials/alloy.amr", stdlib.clone());
    let from_stdlib = hotm::load_text(&world, "dir/t.amr", &main, &[]);
    let (plan, _) = hotm::compile(&from_stdlib, None);
    assert_eq!(plan.map(|p| p.materials[0].solidus_k), Some(1400.0));
    let world = world.with_file("dir/materials/alloy.amr", local);
    let from_folder = hotm::load_text(&world, "dir/t.amr", &main, &[]);
    let (plan, _) = hotm::compile(&from_folder, None);
    assert_eq!(plan.map(|p| p.materials[0].solidus_k), Some(1500.0));
}

#[test]
fn ornl_event_file_becomes_segments() {
    // Read by `scan::read_ornl` (speeds in the file's length unit per second): a first spot
    // places the beam, a line at 500 mm/s, a laser-off spot of 1 ms (a laser-off move to the
    // spot), a line back at 1000 mm/s with 100 W.
    let events = "Mode X(mm) Y(mm) Z(mm) Power(W) Param\n1 -1 0 0 0 0\n0 1 0 0 200 500\n1 1 0.1 0 0 0.001\n0 -1 0.1 0 100 1000\n";
    let body = "  scan = ornl(\"path.txt\", unit = mm)\n  until = scan_end";
    let world = MemoryWorld::new().with_file("d/path.txt", events);
    // The laser's power bounds the file's (`plan::validate`): 200 W for the 200 W line.
    let text = recipe(body, "2.5e5 J/kg").replace("let power = 150 W", "let power = 200 W");
    let loaded = hotm::load_text(&world, "d/t.amr", &text, &[]);
    let (plan, diagnostics) = hotm::compile(&loaded, None);
    let plan = plan.unwrap_or_else(|| panic!("{:?} {:?}", loaded.diagnostics, diagnostics));
    let s = &plan.scan.segments;
    let on: Vec<_> = s.iter().filter(|x| x.laser_on).collect();
    assert_eq!(on.len(), 2);
    assert_eq!(
        (on[0].from, on[0].to, on[0].power_w),
        ([-1e-3, 0.0, 0.0], [1e-3, 0.0, 0.0], 200.0)
    );
    assert!(
        (on[0].end_s - on[0].start_s - 2e-3 / 0.5).abs() < 1e-12,
        "2 mm at 0.5 m/s"
    );
    assert_eq!((on[1].power_w, on[1].to), (100.0, [-1e-3, 1e-4, 0.0]));
    assert!((plan.scan.laser_on_length_m - 4e-3).abs() < 1e-15);
    assert!(
        (plan.scan.end_s - (4e-3 + 1e-3 + 2e-3)).abs() < 1e-12,
        "end {}",
        plan.scan.end_s
    );
}

#[test]
fn errors_after_parsing_are_all_collected() {
    let text = recipe(TRACK, "2.5e5 J/kg")
        .replace("absorptivity = 0.4", "absorptivity = 1.4")
        .replace("finest = 20 um", "finest = 20 W")
        .replace(
            "heat_capacity = 500 J/(kg K)",
            "heat_capacity = -500 J/(kg K)",
        )
        .replace("let speed = 0.5 m/s", "let speed = 0.5 m/s + 1 K");
    let checked = hotm::check_text(&MemoryWorld::new(), "t.amr", &text);
    let codes: Vec<&str> = checked
        .diagnostics
        .iter()
        .map(|d| d.code.as_str())
        .collect();
    for code in [
        "amr::out_of_range",
        "amr::unit_mismatch",
        "amr::non_positive",
    ] {
        assert!(codes.contains(&code), "{code} missing from {codes:?}");
    }
    assert!(checked.diagnostics.len() >= 4, "{codes:?}");
}

#[test]
fn hatching_compiles_end_to_end() {
    // A meander over a 1 mm x 0.5 mm rectangle at 100 um hatch, lines along x: about
    // 0.5 mm / 100 um = 5 lines of 1 mm (the scan module decides the exact offsets), all
    // inside the rectangle, with the laser's power, contiguous in time.
    let body = "  scan = meander(region = rect(1 mm, 0.5 mm), hatch = 100 um, speed = speed, jump_speed = 2 m/s)\n  until = scan_end";
    let plan = plan_of(&recipe(body, "2.5e5 J/kg"), &[]);
    let s = &plan.scan.segments;
    let on: Vec<_> = s.iter().filter(|x| x.laser_on).collect();
    assert!((4..=6).contains(&on.len()), "{} laser-on vectors", on.len());
    let tolerance = 1e-12;
    for seg in &on {
        for p in [seg.from, seg.to] {
            assert!(
                p[0].abs() <= 5e-4 + tolerance && p[1].abs() <= 2.5e-4 + tolerance,
                "{p:?} outside the region"
            );
        }
        assert_eq!(seg.power_w, 150.0, "power defaults to the laser's");
        let speed = seg.length_m() / (seg.end_s - seg.start_s);
        assert!((speed - 0.5).abs() < 1e-9, "hatch speed {speed}");
    }
    for pair in s.windows(2) {
        assert!(
            (pair[1].start_s - pair[0].end_s).abs() < 1e-15,
            "gap in time"
        );
    }
    let expected = on.len() as f64 * 1e-3;
    assert!(
        (plan.scan.laser_on_length_m - expected).abs() < 1e-9,
        "lines span the width"
    );
}

/// `physics = auto` runs evaporation when the scene can reach boiling: the surface peak
/// estimate at or above 0.65 T_b (`compile::evaporation::EVAPORATION_ONSET_FRACTION`, from
/// measured runs that peak 1.2-1.4 times the estimate). AM-Bench cases A, B and C, conduction
/// tracks by King et al. 2014 whose conduction-only runs peak at 3685, 3471 and 3048 K
/// (IN625 boils at 3186 K), run it; the Eagar-Tsai recipe (no boiling point) and a cold
/// scene (case A at 40 W) do not. The regime is reported apart from the rule.
#[test]
fn evaporation_auto_rule_turns_on_where_boiling_is_reachable() {
    let compiled = |path: &str, overrides: &[Override]| {
        hotm::compile_file(&hotm::FsWorld::default(), path, overrides, None)
            .unwrap()
            .plan
            .unwrap()
    };
    let reason_of = |plan: &Plan| hotm::compile::evaporation::evaporation_reason(plan);
    let left_of = |plan: &Plan| {
        plan.physics
            .left_out
            .iter()
            .find(|l| l.operator == Operator::Evaporation)
            .map(|l| l.reason.clone())
    };
    for case in ["a", "b", "c"] {
        let plan = compiled(&format!("recipes/amb2018-02/case-{case}.amr"), &[]);
        let regime = hotm::plan::regime::track_regime(&plan).unwrap();
        let estimate = hotm::plan::regime::surface_peak_estimate_k(&plan).unwrap();
        eprintln!(
            "case {case}: estimate {estimate:.0} K, N {:.2}",
            regime.normalised_enthalpy
        );
        assert!(plan.physics.has(Operator::Evaporation), "case {case}");
        assert!((0.65 * 3186.0..3186.0).contains(&estimate), "{estimate}");
        assert!(
            regime.normalised_enthalpy < regime.conduction_below,
            "case {case} stays a conduction track"
        );
        let reason = reason_of(&plan).unwrap();
        assert!(
            reason.contains("can reach boiling") && reason.contains("2071 K"),
            "{reason}"
        );
        assert!(left_of(&plan).is_none());
    }
    let et = compiled("recipes/verify/eagar-tsai.amr", &[]);
    assert!(!et.physics.has(Operator::Evaporation));
    assert!(left_of(&et).unwrap().contains("no boiling point"));
    let cold = compiled(
        "recipes/amb2018-02/case-a.amr",
        &[Override::parse("power=40 W").unwrap()],
    );
    let estimate = hotm::plan::regime::surface_peak_estimate_k(&cold).unwrap();
    assert!(estimate < 0.65 * 3186.0, "{estimate}");
    assert!(!cold.physics.has(Operator::Evaporation) && reason_of(&cold).is_none());
    let left = left_of(&cold).unwrap();
    assert!(left.contains("stays clear of boiling"), "{left}");

    let with_boiling = |speed: &str, extra: &str| {
        let text = recipe(TRACK, "2.5e5 J/kg")
            .replace(
                "latent_heat = 2.5e5 J/kg",
                &format!("latent_heat = 2.5e5 J/kg  boiling = 3000 K  latent_heat_vaporization = 6.3e6 J/kg  molar_mass = 58 g/mol{extra}"),
            )
            .replace("let speed = 0.5 m/s", &format!("let speed = {speed}"));
        plan_of(&text, &[])
    };
    // A recipe's recondensed fraction reaches the plan (default 0.18 otherwise).
    assert_eq!(
        with_boiling("0.5 m/s", "").materials[0].recondensation,
        0.18
    );
    let plan = with_boiling("0.5 m/s", "  recondensation = 0.3");
    assert_eq!(plan.materials[0].recondensation, 0.3);
}
