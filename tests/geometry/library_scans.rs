//! Library definitions end to end through the compiler: the stdlib's parameterised scans
//! give the same segments as the built-in calls written out by hand, for other regions,
//! powers and overridden parameters (a property test); library names reach lets,
//! materials and scans; a derived material is its base with the changed values.

use hotm::MemoryWorld;
use proptest::prelude::*;

/// A scene around `scan` on a constant-property material, as a complete recipe after `head`.
fn recipe(head: &str, scan: &str) -> String {
    format!(
        "{head}
material plain {{
  solidus = 1500 K  liquidus = 1600 K  latent_heat = 2.5e5 J/kg
  solid {{ density = 8000 kg/m^3  conductivity = 20 W/(m K)  heat_capacity = 500 J/(kg K) }}
  liquid {{ density = 7500 kg/m^3  conductivity = 30 W/(m K)  heat_capacity = 700 J/(kg K) }}
}}
scene s {{
  domain {{ shape = box(6 mm, 6 mm, 1 mm)  material = plain  temperature = 293 K }}
  resolution {{ finest = 50 um  coarsest = 800 um  refine_within = 100 um }}
  laser {{ power = 400 W  radius = 100 um  absorptivity = 0.4 }}
  scan = {scan}
  until = scan_end
}}
"
    )
}

/// The plan's segments of a recipe (panics with the diagnostics when it does not compile).
fn segments(world: &MemoryWorld, text: &str) -> Vec<hotm::plan::Segment> {
    let loaded = hotm::load_text(world, "t.amr", text, &[]);
    let (plan, found) = hotm::compile(&loaded, None);
    let mut all = loaded.diagnostics.clone();
    all.extend(found);
    let plan = plan.unwrap_or_else(|| panic!("{}", hotm::render(&all, &loaded.sources, false)));
    plan.scan.segments
}

fn stdlib() -> MemoryWorld {
    MemoryWorld::new().with_embedded_stdlib()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// `islands`, `meanders` and `stripes` of the stdlib called with a region and a power
    /// (and sometimes a hatch and a rotation) give exactly the segments of the built-in
    /// call with the stdlib's documented values written out.
    #[test]
    fn stdlib_scans_equal_their_hand_written_calls(
        width_mm in 0.6f64..5.0,
        height_mm in 0.6f64..5.0,
        power_w in 50.0f64..400.0,
        hatch_um in prop::option::of(60.0f64..200.0),
        rotation_deg in prop::option::of(0.0f64..90.0),
        which in 0usize..3,
    ) {
        let region = format!("rect({width_mm} mm, {height_mm} mm)");
        let hatch = hatch_um.map_or("100 um".to_string(), |h| format!("{h} um"));
        let rotation = rotation_deg.map_or("67 deg".to_string(), |r| format!("{r} deg"));
        let mut extra = String::new();
        if let Some(h) = hatch_um {
            extra.push_str(&format!(", hatch = {h} um"));
        }
        if let Some(r) = rotation_deg {
            extra.push_str(&format!(", rotation = {r} deg"));
        }
        let (library, call, by_hand) = match which {
            0 => (
                "scans/island",
                format!("islands(region = {region}, power = {power_w} W{extra})"),
                format!(
                    "island(region = {region}, island = 2 mm, shift = 0.5 mm, order = checkerboard, \
                     hatch = {hatch}, angle = 45 deg, rotate_per_layer = {rotation}, speed = 1 m/s, \
                     power = {power_w} W, jump_speed = 5 m/s, layers = 3, layer_thickness = 40 um, \
                     layer_dwell = 1 s)"
                ),
            ),
            1 => (
                "scans/meander",
                format!("meanders(region = {region}, power = {power_w} W{extra})"),
                format!(
                    "meander(region = {region}, hatch = {hatch}, angle = 45 deg, speed = 1 m/s, \
                     power = {power_w} W, jump_speed = 5 m/s, rotate_per_layer = {rotation}, \
                     layers = 3, layer_thickness = 40 um, layer_dwell = 1 s)"
                ),
            ),
            _ => (
                "scans/stripe",
                format!("stripes(region = {region}, power = {power_w} W{extra})"),
                format!(
                    "stripe(region = {region}, width = 2 mm, overlap = 0.1 mm, hatch = {hatch}, \
                     angle = 45 deg, speed = 1 m/s, power = {power_w} W, jump_speed = 5 m/s, \
                     rotate_per_layer = {rotation}, layers = 3, layer_thickness = 40 um, \
                     dwell = 0 s, layer_dwell = 1 s)"
                ),
            ),
        };
        let world = stdlib();
        let from_library = segments(&world, &recipe(&format!("use {library}"), &call));
        let written = segments(&world, &recipe("", &by_hand));
        prop_assert!(!written.is_empty());
        prop_assert_eq!(from_library, written);
    }
}

/// A library's let, material and parameterised scan are reached as `library.name`, and a
/// scan named in two libraries is told apart by them.
#[test]
fn library_names_reach_lets_materials_and_scans() {
    let lab = "let hatch = 80 um
scan lines(region, power, angle = 0 deg) = meander(region = region, hatch = hatch, angle = angle,
                                                   speed = 1 m/s, power = power)
material alloy = plain { boiling = 3000 K  solid { conductivity = 25 W/(m K) } }
use base";
    let other =
        "scan lines(region, power) = meander(region = region, hatch = 150 um, speed = 2 m/s,
                                           power = power)";
    let base = "material plain {
  solidus = 1500 K  liquidus = 1600 K  latent_heat = 2.5e5 J/kg
  solid { density = 8000 kg/m^3  conductivity = 20 W/(m K)  heat_capacity = 500 J/(kg K) }
  liquid { density = 7500 kg/m^3  conductivity = 30 W/(m K)  heat_capacity = 700 J/(kg K) }
}";
    let world = MemoryWorld::new()
        .with_file("lib/lab.amr", lab)
        .with_file("lib/other.amr", other)
        .with_file("lib/base.amr", base);
    let text = |scan: &str| {
        format!(
            "use lib/lab
use lib/other
scene s {{
  domain {{ shape = box(4 mm, 4 mm, 1 mm)  material = lab.alloy  temperature = 293 K }}
  resolution {{ finest = 50 um  coarsest = 400 um  refine_within = 100 um }}
  laser {{ power = 200 W  radius = 50 um  absorptivity = 0.4 }}
  scan = {scan}
  until = scan_end
}}
"
        )
    };
    let plan_of = |scan: &str| {
        let loaded = hotm::load_text(&world, "t.amr", &text(scan), &[]);
        let (plan, found) = hotm::compile(&loaded, None);
        let mut all = loaded.diagnostics.clone();
        all.extend(found);
        (plan, all)
    };
    let (lab_plan, found) = plan_of("lab.lines(region = rect(1 mm, 1 mm), power = 120 W)");
    let lab_plan = lab_plan.unwrap_or_else(|| panic!("lab.lines: {found:?}"));
    let (other_plan, _) = plan_of("other.lines(region = rect(1 mm, 1 mm), power = 120 W)");
    let other_plan = other_plan.expect("other.lines compiles");
    let (by_hand, _) = plan_of(
        "meander(region = rect(1 mm, 1 mm), hatch = lab.hatch, speed = 1 m/s, power = 120 W)",
    );
    assert_eq!(
        lab_plan.scan.segments,
        by_hand.expect("by hand").scan.segments
    );
    assert_ne!(lab_plan.scan.segments, other_plan.scan.segments);
    // The bare name is defined by both libraries: refused, never one of them silently.
    let (none, found) = plan_of("lines(region = rect(1 mm, 1 mm), power = 120 W)");
    assert!(none.is_none());
    assert!(found.iter().any(|d| d.code == hotm::Code::AmbiguousName));
    // The derived material: the changed values, everything else from its base.
    let material = &lab_plan.materials[lab_plan.domain.material];
    assert_eq!(material.boiling_k, Some(3000.0));
    assert_eq!(material.solid.conductivity_w_per_m_k.values, vec![25.0]);
    assert_eq!(material.solid.heat_capacity_j_per_kg_k.values, vec![500.0]);
    assert_eq!(material.liquid.conductivity_w_per_m_k.values, vec![30.0]);
    assert_eq!(material.solidus_k, 1500.0);
}
