//! `hotm run --out DIR` of a tiny mechanics recipe with `surface_height()` and `pictures()`:
//! the summary's `mechanics` section has every documented field, finite (and the wall time
//! within the run's); `surface-height.csv` and `surface-height-across.csv` read back with
//! their columns in m on the lines they claim; the rise under the beam is positive and never
//! above the summary's `max_surface_rise_m` (the profile interpolates the top-face nodes with
//! non-negative weights, `output::surface_height`); `surface-height.png` decodes and shows
//! both profiles; `--profile` prints the mechanics per thermal step and the costs, and nothing
//! of it without the flag. 1.3-1.6 s a run in release on 2 loaded cores (the mechanics'
//! substeps are 85 %).

use crate::common;
use common::cli::{assert_success, decode_png_file, hotm};
use std::path::Path;

/// A 0.4 x 0.3 x 0.2 mm IN625 block, 50 um spacing, bottom fixed, one 0.1 mm track at 1 m/s.
const RECIPE: &str = r#"use materials/in625

scene tiny_surface_height {
  domain {
    shape = box(min = (0 mm, 0 mm, -0.2 mm), max = (0.4 mm, 0.3 mm, 0 mm))
    material = in625
    temperature = 293 K
  }
  resolution { finest = 50 um  coarsest = 50 um  refine_within = 50 um }
  laser { power = 60 W  radius = 50 um  absorptivity = 0.3 }
  scan = track(from = (0.15 mm, 0.15 mm), to = (0.25 mm, 0.15 mm), speed = 1 m/s)
  boundary bottom { mechanics = fixed }
  until = scan_end
  output {
    surface_height()
    pictures()
  }
}
"#;

/// Rows of a CSV with `header`, every field parsed as a finite f64.
fn read_csv(path: &Path, header: &str) -> Vec<[f64; 4]> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header), "{}", path.display());
    lines
        .map(|line| {
            let values: Vec<f64> = line
                .split(',')
                .map(|v| v.parse::<f64>().unwrap_or(f64::NAN))
                .collect();
            assert_eq!(values.len(), 4, "{line}");
            assert!(values.iter().all(|v| v.is_finite()), "{line}");
            [values[0], values[1], values[2], values[3]]
        })
        .collect()
}

#[test]
fn surface_height_csv_png_and_mechanics_summary() {
    let folder = std::env::temp_dir().join(format!("hotm-surface-height-{}", std::process::id()));
    let out_dir = folder.join("out");
    std::fs::create_dir_all(&folder).unwrap();
    let recipe = folder.join("tiny.amr");
    std::fs::write(&recipe, RECIPE).unwrap();
    let out = hotm()
        .arg("run")
        .arg(&recipe)
        .arg("--out")
        .arg(&out_dir)
        .arg("--json")
        .output()
        .unwrap();
    assert_success(&out);
    // Without `--profile` nothing of the profile is printed.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("mechanics: step"), "{stderr}");
    assert!(!stderr.contains("conduction assembly"), "{stderr}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mechanics = &summary["mechanics"];
    let number = |key: &str| {
        mechanics[key]
            .as_f64()
            .unwrap_or_else(|| panic!("mechanics.{key} missing or not a number: {mechanics}"))
    };
    for key in [
        "max_surface_rise_m",
        "max_von_mises_pa",
        "peak_surface_rise_m",
        "peak_von_mises_pa",
        "thermal_steps",
        "substeps",
        "smallest_substep_s",
        "mass_scaling_factor",
        "kinetic_to_internal_ratio",
        "kinetic_energy_J",
        "stored_energy_J",
        "resolved_points",
        "mass_error",
        "wall_time_s",
    ] {
        assert!(number(key).is_finite(), "mechanics.{key}");
    }
    let wall = summary["wall_time_s"].as_f64().unwrap();
    let mechanics_wall = number("wall_time_s");
    println!(
        "tiny surface height: {} substeps, rise {:.3e} m, von Mises {:.3e} Pa, mechanics {mechanics_wall:.2} s of {wall:.2} s",
        number("substeps"),
        number("max_surface_rise_m"),
        number("max_von_mises_pa")
    );
    assert!(
        mechanics_wall > 0.0 && mechanics_wall <= wall,
        "{mechanics_wall} of {wall}"
    );
    assert!(number("substeps") >= number("thermal_steps"));
    assert!(number("mass_scaling_factor") >= 1.0);
    let rise = number("max_surface_rise_m");
    assert!(rise > 0.0);
    // The peaks over the run bound the end-of-run values.
    assert!(number("peak_surface_rise_m") >= rise);
    assert!(number("peak_von_mises_pa") >= number("max_von_mises_pa"));

    // Along the centreline y = 0.15 mm: distance from the track's start, x = 0.15 mm + d,
    // reaching 5 spot radii (250 um, clipped to the body's x in [0, 0.4] mm) each way.
    let along = read_csv(
        &out_dir.join("surface-height.csv"),
        "distance_m,x_m,y_m,height_change_m",
    );
    assert!(along.len() > 10);
    for pair in along.windows(2) {
        assert!(pair[1][0] > pair[0][0], "distances increase");
    }
    for [d, x, y, _] in &along {
        assert!((y - 0.15e-3).abs() < 1e-12 && (x - (0.15e-3 + d)).abs() < 1e-12);
    }
    assert!((along[0][1] - 0.0).abs() < 1e-8 && (along[along.len() - 1][1] - 0.4e-3).abs() < 1e-8);
    // Across at 75 % of the track (x = 0.225 mm): offset from the centreline along +y.
    let across = read_csv(
        &out_dir.join("surface-height-across.csv"),
        "offset_m,x_m,y_m,height_change_m",
    );
    assert!(across.len() > 10);
    for [d, x, y, _] in &across {
        assert!((x - 0.225e-3).abs() < 1e-12 && (y - (0.15e-3 + d)).abs() < 1e-12);
    }
    let highest = along
        .iter()
        .chain(&across)
        .map(|r| r[3])
        .fold(f64::NEG_INFINITY, f64::max);
    println!("highest sampled u_z {highest:.3e} m, top-node rise {rise:.3e} m");
    assert!(highest > 0.0, "the heated surface rises");
    assert!(
        highest <= rise * (1.0 + 1e-12),
        "{highest} above the nodes' {rise}"
    );

    let (width, height, rgb) = decode_png_file(&out_dir.join("surface-height.png"));
    assert!(width >= hotm::output::surface_height_png::MIN_WIDTH_PX);
    assert_eq!(height, hotm::output::surface_height_png::HEIGHT_PX);
    for colour in [
        hotm::output::surface_height_png::ALONG_COLOUR,
        hotm::output::surface_height_png::ACROSS_COLOUR,
    ] {
        let count = rgb
            .chunks(3)
            .filter(|p| p == &[colour.0, colour.1, colour.2])
            .count();
        // The legend swatch alone is about 28 x 3 pixels: the curve adds hundreds.
        assert!(count > 300, "colour {colour:?}: {count} pixels");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out_dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    std::fs::remove_dir_all(&folder).unwrap();
}

/// `hotm run --profile` prints, on stderr, per thermal step the substep phase profile, the
/// spread of the stable step limits and the mechanical state, then the coupling and
/// conduction assembly costs; the JSON summary is the one without the flag (no profile key).
#[test]
fn profile_flag_prints_the_mechanics_per_thermal_step_and_the_costs() {
    let folder = std::env::temp_dir().join(format!("hotm-profile-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let recipe = folder.join("tiny.amr");
    std::fs::write(&recipe, RECIPE).unwrap();
    let out = hotm()
        .arg("run")
        .arg(&recipe)
        .args(["--json", "--profile"])
        .output()
        .unwrap();
    assert_success(&out);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(summary.get("profile").is_none(), "{summary}");
    let steps = summary["counts"]["steps"].as_u64().unwrap() as usize;
    let stderr = String::from_utf8_lossy(&out.stderr);
    let count = |prefix: &str| stderr.lines().filter(|l| l.starts_with(prefix)).count();
    assert!(steps > 0);
    assert_eq!(count("mechanics: step "), steps, "{stderr}");
    assert_eq!(count("mechanics profile: "), steps, "{stderr}");
    assert_eq!(count("limit histogram (log2 of limit / min): "), steps);
    assert_eq!(count("coupling: "), 1, "{stderr}");
    assert_eq!(count("conduction assembly: "), 1, "{stderr}");
    let last = stderr
        .lines()
        .rfind(|l| l.starts_with("mechanics: step "))
        .unwrap();
    let substeps = summary["mechanics"]["substeps"].as_u64().unwrap();
    assert!(
        last.contains(&format!("step {steps} ")) && last.contains(&format!("substeps {substeps} ")),
        "{last}"
    );
    std::fs::remove_dir_all(&folder).unwrap();
}

/// A plan file (which `hotm check` never sees) asking for the surface height with mechanics
/// left out is refused by `hotm run` before the build: exit 1, no output files.
#[test]
fn run_refuses_a_plan_asking_the_surface_height_without_mechanics() {
    let folder = std::env::temp_dir().join(format!("hotm-surface-plan-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let recipe = folder.join("thermal.amr");
    // The tiny recipe without mechanics: no fixed face, no mechanical output.
    let thermal = RECIPE
        .replace("  boundary bottom { mechanics = fixed }\n", "")
        .replace("    surface_height()\n", "");
    std::fs::write(&recipe, thermal).unwrap();
    let planned = hotm()
        .arg("plan")
        .arg(&recipe)
        .arg("--json")
        .output()
        .unwrap();
    assert_success(&planned);
    let mut plan: serde_json::Value = serde_json::from_slice(&planned.stdout).unwrap();
    assert!(plan["physics"]["on"]
        .as_array()
        .unwrap()
        .iter()
        .all(|op| op != "mechanics"));
    plan["outputs"]["surface_height"] = serde_json::Value::Bool(true);
    let plan_path = folder.join("plan.json");
    std::fs::write(&plan_path, serde_json::to_vec(&plan).unwrap()).unwrap();
    let out_dir = folder.join("out");
    let out = hotm()
        .arg("run")
        .arg(&plan_path)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("surface height") && stderr.contains("mechanics"),
        "{stderr}"
    );
    assert!(!out_dir.join("summary.json").exists());
    std::fs::remove_dir_all(&folder).unwrap();
}
