//! `hotm sweep` end to end on the Eagar-Tsai verification recipe coarsened with
//! `--set finest=40um` (about a second per case): CSV and JSON shape and values, physical
//! trends (a deeper and wider pool with more power, a shallower one with more speed), the
//! process-map PNGs, regime flags on a crafted material with a boiling point, `--emit-plans`
//! with `hotm run` of an emitted plan, memory refusal, refused and failing cases recorded with
//! their codes beside the cases that run (and the exit code of the worst), and clear errors
//! for bad `--vary`.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common;
use common::cli::{assert_success, csv_rows, decode_png_file, hotm};

const RECIPE: &str = "recipes/verify/eagar-tsai.amr";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hotm-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sweep(args: &[&str]) -> Output {
    hotm().arg("sweep").args(args).output().unwrap()
}

/// Width and height of a PNG file.
fn png_size(path: &Path) -> (u32, u32) {
    let (width, height, _) = decode_png_file(path);
    (width, height)
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

#[test]
fn two_by_two_sweep_writes_csv_json_and_maps_with_physical_trends() {
    let dir = scratch("grid");
    let out = sweep(&[
        RECIPE,
        "--vary",
        "power=100W..200W:2",
        "--vary",
        "speed=400mm/s..0.8m/s:2",
        "--set",
        "finest=40um",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_success(&out);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains("power (W)") && table.contains("speed (m/s)"),
        "{table}"
    );
    assert_eq!(table.lines().count(), 1 + 4 + 1, "{table}");

    // JSON: four cases, first axis slowest, values in SI.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    let axes = json["axes"].as_array().unwrap();
    assert_eq!(axes.len(), 2);
    assert_eq!(axes[0]["name"], "power");
    assert_eq!(axes[0]["unit"], "W");
    assert_eq!(axes[1]["unit"], "m/s");
    assert_eq!(axes[1]["values_si"], serde_json::json!([0.4, 0.8]));
    assert_eq!(json["criteria"]["layer_thickness_source"], "default");
    assert_eq!(num(&json["criteria"], "layer_thickness_m"), 50e-6);
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    let expected = [(100.0, 0.4), (100.0, 0.8), (200.0, 0.4), (200.0, 0.8)];
    for (c, (p, v)) in cases.iter().zip(expected) {
        assert_eq!(c["status"], "ok", "{c}");
        assert_eq!(num(&c["values"], "power"), p);
        assert_eq!(num(&c["values"], "speed"), v);
        assert!(num(c, "balance_error").abs() < 1e-4, "{c}");
        assert!(num(c, "wall_time_s") > 0.0);
        assert!(
            num(c, "peak_temperature_K") > 1563.0,
            "every case melts: {c}"
        );
        // Flags follow the stated criteria from the reported numbers: no boiling point in
        // the verification material, so no King regime and depth/width decides keyholes.
        let (d, w) = (num(c, "depth_m"), num(c, "width_m"));
        let flags = &c["flags"];
        assert_eq!(flags["lack_of_fusion"], d < 50e-6, "{c}");
        assert_eq!(flags["keyhole_risk"], d / w > 0.5, "{c}");
        assert_eq!(flags["conduction_mode"], d > 0.0 && d / w <= 0.5, "{c}");
        assert_eq!(flags["regime"], serde_json::Value::Null, "{c}");
        assert_eq!(flags["transition"], false, "{c}");
    }
    let depth = |k: usize| num(&cases[k], "depth_m");
    let width = |k: usize| num(&cases[k], "width_m");
    let length = |k: usize| num(&cases[k], "length_m");
    // More power at fixed speed: a deeper, wider, longer pool.
    for (lo, hi) in [(0, 2), (1, 3)] {
        assert!(
            depth(hi) > 1.3 * depth(lo),
            "depth {} vs {}",
            depth(hi),
            depth(lo)
        );
        assert!(width(hi) > width(lo));
        assert!(length(hi) > length(lo));
    }
    // Faster at fixed power: shallower and narrower.
    for (slow, fast) in [(0, 1), (2, 3)] {
        assert!(depth(fast) < depth(slow));
        assert!(width(fast) < width(slow));
    }

    // CSV: header with units and one row per case, the same numbers as the JSON.
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    for column in [
        "power_W",
        "speed_m_per_s",
        "status",
        "length_m",
        "width_m",
        "depth_m",
        "peak_temperature_K",
        "cooling_rate_K_per_s",
        "balance_error",
        "wall_time_s",
        "lack_of_fusion",
        "regime",
        "normalised_enthalpy",
        "conduction_mode",
        "transition",
        "keyhole_risk",
    ] {
        assert!(header.contains(&column), "no {column} in {}", lines[0]);
    }
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (k, line) in lines[1..].iter().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len(), "{line}");
        let d: f64 = cells[col("depth_m")].parse().unwrap();
        assert!((d - depth(k)).abs() <= 1e-12 * depth(k), "{line}");
        assert_eq!(cells[col("power_W")], ["100", "100", "200", "200"][k]);
    }

    for name in ["depth-map.png", "width-map.png"] {
        assert_eq!(
            png_size(&dir.join(name)),
            (
                hotm::output::process_map_png::WIDTH_PX,
                hotm::output::process_map_png::HEIGHT_PX
            ),
            "{name}"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn flags_on_a_crafted_material_with_a_boiling_point() {
    // The verification material given a boiling point of 3000 K and the evaporation data of
    // nickel, and a 30 um layer, at 0.4 m/s: 100 W (a pool about 18 um deep: lack of fusion,
    // conduction), 450 W (transition) and 800 W (keyhole risk). The regime is King et al.
    // 2014's, recomputed here from the recipe's constant properties:
    // N = A P / (T_m sqrt(pi k rho c v sigma^3)), sigma = r / 2, conduction below
    // pi T_b / T_m, keyhole above 30.
    let dir = scratch("flags");
    let recipe = std::fs::read_to_string(RECIPE).unwrap();
    let crafted = recipe.replace(
        "  liquidus = 1623 K\n",
        "  liquidus = 1623 K\n  boiling = 3000 K\n  latent_heat_vaporization = 6.3e6 J/kg\n  molar_mass = 58.7 g/mol\n",
    );
    assert_ne!(crafted, recipe);
    let path = dir.join("boiling.amr");
    std::fs::write(&path, crafted).unwrap();
    let out = sweep(&[
        path.to_str().unwrap(),
        "--vary",
        "power=100W..800W:3",
        "--set",
        "finest=40um",
        "--layer-thickness",
        "30um",
        "--json",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_success(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["criteria"]["boiling_K"], 3000.0);
    assert_eq!(json["criteria"]["layer_thickness_source"], "flag");
    let conduction_below = std::f64::consts::PI * 3000.0 / 1623.0;
    assert!(
        (num(&json["criteria"], "conduction_normalised_enthalpy") - conduction_below).abs() < 1e-12
    );
    assert_eq!(json["criteria"]["keyhole_normalised_enthalpy"], 30.0);
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    let (k, rho, c, t_m, a, v, sigma) = (20.0, 8440.0, 600.0, 1623.0, 0.2, 0.4, 42.5e-6);
    let mut regimes = Vec::new();
    for case in cases {
        assert_eq!(case["status"], "ok", "{case}");
        let p = num(&case["values"], "power");
        let n =
            a * p / (t_m * (std::f64::consts::PI * k * rho * c * v * f64::powi(sigma, 3)).sqrt());
        let flags = &case["flags"];
        assert!(
            (num(flags, "normalised_enthalpy") - n).abs() < 1e-9 * n,
            "{case}"
        );
        let regime = if n < conduction_below {
            "conduction"
        } else if n <= 30.0 {
            "transition"
        } else {
            "keyhole"
        };
        assert_eq!(flags["regime"], regime, "{case}");
        let d = num(case, "depth_m");
        assert_eq!(flags["lack_of_fusion"], d < 30e-6, "{case}");
        assert_eq!(
            flags["conduction_mode"],
            regime == "conduction" && d > 0.0,
            "{case}"
        );
        assert_eq!(flags["transition"], regime == "transition", "{case}");
        assert_eq!(flags["keyhole_risk"], regime == "keyhole", "{case}");
        assert!(num(case, "balance_error").abs() <= 1e-6, "{case}");
        regimes.push(regime);
    }
    // The crafted cases really have all three regimes, and the first lacks fusion.
    assert_eq!(regimes, ["conduction", "transition", "keyhole"]);
    assert_eq!(cases[0]["flags"]["lack_of_fusion"], true);
    assert_eq!(cases[2]["flags"]["lack_of_fusion"], false);
    assert_eq!(
        cases[2]["flags"]["keyhole_reasons"],
        serde_json::json!(["N 31.5 > 30 (King et al. 2014)"])
    );
    let rows = csv_rows(&std::fs::read_to_string(dir.join("out").join("sweep.csv")).unwrap());
    let csv_regimes: Vec<&str> = rows.iter().map(|r| r["regime"].as_str()).collect();
    assert_eq!(csv_regimes, regimes);
    // One varied quantity: line plots.
    for name in ["depth-map.png", "width-map.png"] {
        assert_eq!(
            png_size(&dir.join("out").join(name)),
            (
                hotm::output::process_map_png::WIDTH_PX,
                hotm::output::process_map_png::LINE_HEIGHT_PX
            )
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn emitted_plans_run_with_hotm_run() {
    let dir = scratch("emit");
    let out = sweep(&[
        RECIPE,
        "--vary",
        "power=100W..200W:3",
        "--set",
        "finest=40um",
        "--emit-plans",
        dir.to_str().unwrap(),
    ]);
    assert_success(&out);
    let index = std::fs::read_to_string(dir.join("cases.csv")).unwrap();
    let lines: Vec<&str> = index.lines().collect();
    assert_eq!(lines[0], "file,power_W,estimated_memory_bytes");
    assert_eq!(lines.len(), 4, "{index}");
    for (k, power) in ["100", "150", "200"].iter().enumerate() {
        let file = format!("case-{k:03}.json");
        assert!(
            lines[k + 1].starts_with(&format!("{file},{power},")),
            "{index}"
        );
        let plan: hotm::Plan =
            serde_json::from_str(&std::fs::read_to_string(dir.join(&file)).unwrap()).unwrap();
        assert_eq!(plan.laser.power_w, power.parse::<f64>().unwrap());
        assert_eq!(plan.resolution.finest_m, 40e-6);
    }
    assert!(!dir.join("sweep.csv").exists(), "--emit-plans runs nothing");
    let run = hotm()
        .args(["run", "--json"])
        .arg(dir.join("case-001.json"))
        .output()
        .unwrap();
    assert_success(&run);
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let depth = num(&summary["melt_pool"], "depth_m");
    // Between the 100 W and 200 W depths of the coarse sweep (18 and 40 um).
    assert!(depth > 15e-6 && depth < 45e-6, "depth {depth}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn cases_over_the_memory_limit_are_refused_before_running() {
    let out = sweep(&[
        RECIPE,
        "--vary",
        "power=100W..200W:2",
        "--max-memory",
        "1MB",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for c in json["cases"].as_array().unwrap() {
        assert_eq!(c["status"], "refused", "{c}");
        assert_eq!(c["code"], "amr::memory_limit", "{c}");
        let d = c["diagnostic"].as_str().unwrap();
        assert!(
            d.contains("limit of 1.0 MB") && d.contains("estimated"),
            "{d}"
        );
        assert!(c["depth_m"].is_null());
    }
    // One case over the limit (20 um, an estimated 65 MB), one under it (40 um, 28 MB): the
    // second runs.
    let out = sweep(&[
        RECIPE,
        "--vary",
        "finest=20um..40um:2",
        "--max-memory",
        "50MB",
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("error[amr::memory_limit]: case 0 (finest=20 µm) REFUSED"),
        "{stderr}"
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases[0]["status"], "refused");
    assert_eq!(cases[0]["code"], "amr::memory_limit");
    assert!(cases[0]["estimated_memory_bytes"].as_u64().unwrap() > 50_000_000);
    assert_eq!(cases[1]["status"], "ok", "{}", cases[1]);
    assert!(cases[1]["code"].is_null());
    assert!(num(&cases[1], "depth_m") > 0.0);
}

#[test]
fn bad_vary_gives_a_clear_error() {
    let cases: [(&str, &str); 7] = [
        ("powr=100W..200W:2", "did you mean `power`?"),
        (
            "power=0.1m/s..0.2m/s:2",
            "is a speed (m/s), but `power` is a power (W)",
        ),
        ("power=100W..200W:0", "N = 0 gives no values"),
        ("power=300W..100W:3", "LO is above HI"),
        ("power=100W..200W", "missing the number of values"),
        ("power=100..200W:2", "is a number without unit"),
        ("heat=1..2:2", "names that can be varied: power, speed"),
    ];
    for (vary, expected) in cases {
        let out = sweep(&[RECIPE, "--vary", vary]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{vary}: {stderr}");
        assert!(stderr.contains(expected), "{vary}: {stderr}");
        assert!(!stderr.contains("panicked"), "{vary}: {stderr}");
    }
    for (layer, expected) in [("50W", "is not a length"), ("0um", "must be positive")] {
        let out = sweep(&[
            RECIPE,
            "--vary",
            "power=100W..200W:2",
            "--layer-thickness",
            layer,
        ]);
        assert_eq!(out.status.code(), Some(1), "{layer}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "{layer}: {stderr}");
    }
    // An unknown unit is the front end's diagnostic on the `--set` text.
    let out = sweep(&[RECIPE, "--vary", "power=100Wx..200W:2"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--set power"), "{stderr}");
}

#[test]
fn a_failing_case_is_recorded_and_the_sweep_goes_on() {
    use hotm::study::sweep::{
        compile_cases, grid, parse_vary, resolve_axes, run_cases, CaseStatus, RunSettings,
    };
    let path = Path::new(RECIPE);
    let base = [hotm::Override {
        name: "finest".into(),
        value: "40um".into(),
    }];
    let spec = parse_vary("power=100W..200W:2").unwrap();
    let axes = resolve_axes(&hotm::FsWorld::default(), path, &base, &[spec]).expect("axes");
    let mut compiled =
        compile_cases(&hotm::FsWorld::default(), path, None, grid(&axes, &base)).expect("compile");
    // Break the first case's plan the way a bad plan file could: liquidus below solidus
    // passes the memory check and is refused by the kernel when it sets up the material.
    let material = &mut compiled.cases[0].plan.materials[0];
    material.liquidus_k = material.solidus_k - 10.0;
    let settings = RunSettings {
        jobs: 1,
        threads_per_case: 1,
        memory_limit_bytes: None,
        layer_thickness_m: 50e-6,
    };
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results = run_cases(&compiled.cases, &axes, &settings, &|_| {
        done.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    });
    assert_eq!(done.into_inner(), 2);
    // Refused at the kernel's entry: it never ran.
    assert_eq!(results[0].status, CaseStatus::Refused);
    assert_eq!(results[0].code, Some(hotm::Code::KernelPlan));
    let diagnostic = results[0].diagnostic.as_deref().unwrap_or("");
    assert!(diagnostic.contains("liquidus"), "{diagnostic}");
    assert!(results[0].depth_m.is_none() && results[0].flags.is_none());
    assert_eq!(
        results[1].status,
        CaseStatus::Ok,
        "{:?}",
        results[1].diagnostic
    );
    assert!(results[1].depth_m.is_some_and(|d| d > 30e-6));
    assert_eq!(results[1].code, None);
}

#[test]
fn a_case_the_compiler_refuses_is_recorded_beside_the_one_that_runs() {
    // finest 40 um under a 30 um spot: `plan::validate` refuses the melt-pool outputs
    // (`amr::coarse_resolution`); the 85 um spot runs.
    let dir = scratch("refused");
    let out = sweep(&[
        RECIPE,
        "--vary",
        "radius=30um..85um:2",
        "--set",
        "finest=40um",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("error[amr::coarse_resolution]: case 0 (radius=30 µm) REFUSED"),
        "{stderr}"
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    let (refused, ran) = (&cases[0], &cases[1]);
    assert_eq!(refused["index"], 0);
    assert_eq!(refused["status"], "refused", "{refused}");
    assert_eq!(refused["code"], "amr::coarse_resolution", "{refused}");
    let d = refused["diagnostic"].as_str().unwrap();
    assert!(d.contains("coarser than the spot radius (30.0 um)"), "{d}");
    assert!(refused["depth_m"].is_null() && refused["flags"].is_null());
    assert!(refused["estimated_memory_bytes"].is_null(), "{refused}");
    assert_eq!(num(&refused["values"], "radius"), 30e-6);
    assert_eq!(ran["index"], 1);
    assert_eq!(ran["status"], "ok", "{ran}");
    assert!(
        ran["code"].is_null() && ran["diagnostic"].is_null(),
        "{ran}"
    );
    assert!(num(ran, "depth_m") > 0.0, "{ran}");
    assert_eq!(json, {
        let file = std::fs::read_to_string(dir.join("sweep.json")).unwrap();
        let mut written: serde_json::Value = serde_json::from_str(&file).unwrap();
        written["wall_time_s"] = json["wall_time_s"].clone();
        written
    });
    let rows = csv_rows(&std::fs::read_to_string(dir.join("sweep.csv")).unwrap());
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["index"], "0");
    assert_eq!(rows[0]["status"], "refused");
    assert_eq!(rows[0]["code"], "amr::coarse_resolution");
    assert_eq!(rows[0]["depth_m"], "");
    assert!(rows[0]["diagnostic"].contains("coarser than the spot radius"));
    assert_eq!(rows[1]["status"], "ok");
    assert_eq!(rows[1]["code"], "");
    assert_eq!(rows[1]["diagnostic"], "");
    let depth: f64 = rows[1]["depth_m"].parse().unwrap();
    assert_eq!(depth, num(ran, "depth_m"));
    // The line plot draws the refused case as a grey marker.
    assert!(dir.join("depth-map.png").exists());
    // `--emit-plans`: the plan of the case that compiles, the refusal of the other.
    let plans = dir.join("plans");
    let out = sweep(&[
        RECIPE,
        "--vary",
        "radius=30um..85um:2",
        "--set",
        "finest=40um",
        "--emit-plans",
        plans.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(
            "error[amr::coarse_resolution]: case 0 (radius=30 µm) REFUSED, no plan written"
        ),
        "{stderr}"
    );
    assert!(!plans.join("case-000.json").exists());
    assert!(plans.join("case-001.json").exists());
    let index = std::fs::read_to_string(plans.join("cases.csv")).unwrap();
    assert_eq!(index.lines().count(), 2, "{index}");
    assert!(
        index.lines().nth(1).unwrap().starts_with("case-001.json,"),
        "{index}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_numerical_failure_is_recorded_and_the_sweep_exits_3() {
    // A 20 um spot: 40 W runs; 1 kW passes twice the boiling point within a few steps.
    let dir = scratch("numerical");
    let out = sweep(&[
        "recipes/stress/high-power.amr",
        "--vary",
        "power=40W..1kW:2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("error[kernel::numerical]: case 1 (power=1000 W) FAILED"),
        "{stderr}"
    );
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("FAILED (kernel::numerical)"), "{table}");
    let rows = csv_rows(&std::fs::read_to_string(dir.join("sweep.csv")).unwrap());
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["status"], "ok");
    assert_eq!(rows[0]["code"], "");
    assert!(rows[0]["depth_m"].parse::<f64>().unwrap() > 0.0);
    assert_eq!(rows[1]["status"], "failed");
    assert_eq!(rows[1]["code"], "kernel::numerical");
    assert!(
        rows[1]["diagnostic"].contains("boiling point"),
        "{:?}",
        rows[1]
    );
    assert_eq!(rows[1]["depth_m"], "");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    let codes: Vec<&serde_json::Value> = json["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| &c["code"])
        .collect();
    assert_eq!(
        codes,
        [&serde_json::Value::Null, &"kernel::numerical".into()]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
