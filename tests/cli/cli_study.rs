//! `hotm study convergence` end to end: a reduced Eagar-Tsai convergence (three levels, the
//! recipe's 20 um the finest, coarsest 40 um; about 5 s on one thread) whose melt-pool errors
//! against the analytic reference must fall from level to level; the JSON document's shape;
//! the files in `--out` (the PNG decoded); a recipe without a reference measured against its
//! finest level; bad settings exit 1 before anything runs; levels refused for memory or a
//! spacing coarser than the spot, and a level that fails, are recorded with their codes, the
//! ladder runs the consecutive levels that can, and the exit code is the worst level's; the
//! levels' plans scale what `--vary` and `--band` say.

use crate::common::cli::csv_rows;
use std::path::{Path, PathBuf};
use std::process::Command;

fn hotm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hotm"))
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hotm-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn eagar_tsai_errors_fall_with_refinement_and_the_files_are_written() {
    let out_dir = temp_dir("et");
    let out = hotm()
        .args([
            "study",
            "convergence",
            "recipes/verify/eagar-tsai.amr",
            "--levels",
            "3",
            // Factor 2, not the default sqrt 2: factor-2 levels keep the same root grid (only
            // the depth of the tree changes), so the sequence is clean by construction; sqrt-2
            // levels are monotone too since the root grid bounds the finest cells
            // (docs/convergence.md, "Levels by sqrt 2").
            "--ratio",
            "2",
            "--threads",
            "1",
            "--json",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    // One progress line per level on stderr.
    assert_eq!(stderr.matches("level ").count(), 3, "{stderr}");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["reference"]["kind"], "eagar_tsai");
    let levels = doc["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 3);
    for level in levels {
        for key in [
            "spacing_m",
            "step_s",
            "wall_time_s",
            "metrics",
            "errors",
            "max_error",
        ] {
            assert!(level.get(key).is_some(), "level lacks {key}: {level}");
        }
        assert!(f(&level["wall_time_s"]) > 0.0);
        for key in ["nodes", "material_points", "steps"] {
            assert!(level["counts"][key].as_u64().unwrap() > 0, "counts.{key}");
        }
        // max_error is the largest |error| of the level.
        let errors = level["errors"].as_object().unwrap();
        let largest = errors.values().map(|e| f(e).abs()).fold(0.0f64, f64::max);
        assert!((f(&level["max_error"]) - largest).abs() < 1e-15);
    }
    // Coarsest first; spacing and step refined together by 2; the finest level is the
    // recipe's own spacing, radius / 6 = 85/6 um, and step, a beam travel of 1.275 spacings
    // at 0.4 m/s: 1.275 * 85/6 um / 0.4 m/s = 45.16 us.
    let spacing: Vec<f64> = levels.iter().map(|l| f(&l["spacing_m"])).collect();
    let step: Vec<f64> = levels.iter().map(|l| f(&l["step_s"])).collect();
    assert!((spacing[2] - 85e-6 / 6.0).abs() < 1e-12, "{spacing:?}");
    assert!(
        (step[2] - 1.275 * 85e-6 / 6.0 / 0.4).abs() < 1e-9,
        "{step:?}"
    );
    for k in 0..2 {
        let r = spacing[k] / spacing[k + 1];
        assert!((r - 2.0).abs() < 1e-9, "spacing ratio {r}");
        assert!((step[k] / step[k + 1] - r).abs() < 1e-9, "step ratio");
    }
    // The reference is the quasi-steady Eagar-Tsai solution (src/study/eagar_tsai.rs, equal
    // to the FE peers' independent integration, shared/peers/fem/et_ref.py): L 186.918,
    // W 129.543, D 28.980 um.
    let reference = &doc["reference"]["metrics"];
    assert!((f(&reference["length"]["value"]) - 186.918e-6).abs() < 0.01e-6);
    assert!((f(&reference["width"]["value"]) - 129.543e-6).abs() < 0.01e-6);
    assert!((f(&reference["depth"]["value"]) - 28.980e-6).abs() < 0.01e-6);
    // The largest melt-pool error (length, width, depth) falls strictly from each level to
    // the next finer one, and the finest is within the 3 % verification goal.
    let pool_error: Vec<f64> = levels
        .iter()
        .map(|l| {
            ["length", "width", "depth"]
                .iter()
                .map(|m| f(&l["errors"][m]).abs())
                .fold(0.0f64, f64::max)
        })
        .collect();
    assert!(
        pool_error[0] > pool_error[1] && pool_error[1] > pool_error[2],
        "melt-pool errors do not fall: {pool_error:?}"
    );
    assert!(pool_error[2] < 0.03, "{pool_error:?}");
    // The errors match the metrics: recomputed from the values.
    let length = f(&levels[0]["metrics"]["length_m"]);
    let expected = length / f(&reference["length"]["value"]) - 1.0;
    assert!((f(&levels[0]["errors"]["length"]) - expected).abs() < 1e-12);
    assert!(doc["observed_order"]["length"].is_number());

    // Files.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("convergence.json")).unwrap())
            .unwrap();
    assert_eq!(json, doc);
    let csv = std::fs::read_to_string(out_dir.join("convergence.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4, "{csv}");
    assert!(lines[0].starts_with("level,spacing_m,"), "{}", lines[0]);
    assert!(lines[0].contains("error_length"), "{}", lines[0]);
    assert!(lines[0].ends_with(",max_error,status,code,diagnostic"));
    assert!(lines[1..].iter().all(|l| l.ends_with(",ok,,")), "{csv}");
    assert!(levels
        .iter()
        .all(|l| l["status"] == "ok" && l["code"].is_null()));
    let (width, height) = png_size(&out_dir.join("error-vs-time.png"));
    assert_eq!((width, height), (1200, 760));
    std::fs::remove_dir_all(&out_dir).unwrap();
}

/// Decode a PNG fully and return its size.
fn png_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = decoder.read_info().unwrap();
    let mut buffer = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buffer).unwrap();
    // Not blank: some pixels are not white.
    assert!(buffer[..info.buffer_size()].iter().any(|&b| b < 128));
    (info.width, info.height)
}

/// The verification recipe without its `reference` line and at 40 um (so the levels are
/// 80, 57 and 40 um: fast).
fn recipe_without_reference(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string("recipes/verify/eagar-tsai.amr").unwrap();
    assert!(text.contains("reference = eagar_tsai"));
    assert!(text.contains("finest = radius / 6"));
    let text = text
        .replace("reference = eagar_tsai", "")
        .replace("finest = radius / 6", "finest = radius / 2.125");
    let path = dir.join("no-reference.amr");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn without_a_reference_errors_are_against_the_finest_level() {
    let dir = temp_dir("noref");
    let recipe = recipe_without_reference(&dir);
    let out = hotm()
        .args(["study", "convergence"])
        .arg(&recipe)
        .args(["--levels", "3", "--threads", "1", "--json"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Per metric: the finest level, or its Richardson extrapolation where consistent.
    let kind = doc["reference"]["kind"].as_str().unwrap();
    assert!(
        ["finest_level", "richardson", "richardson_or_finest_level"].contains(&kind),
        "{kind}"
    );
    let levels = doc["levels"].as_array().unwrap();
    let finest = &levels[2];
    for (name, reference) in doc["reference"]["metrics"].as_object().unwrap() {
        let key = reference["key"].as_str().unwrap();
        let value = f(&reference["value"]);
        match reference["source"].as_str().unwrap() {
            // Against the finest level: its value, and no error for the finest level itself.
            "finest_level" => {
                assert_eq!(value, f(&finest["metrics"][key]), "{name}");
                assert!(finest["errors"][name].is_null(), "{name}");
                let coarse = f(&levels[0]["metrics"][key]);
                let expected = (coarse - value)
                    / if name == "peak_temperature" {
                        value - 293.0
                    } else {
                        value
                    };
                assert!(
                    (f(&levels[0]["errors"][name]) - expected).abs() < 1e-12,
                    "{name}"
                );
            }
            // Extrapolated: only with an order in the consistent range.
            "richardson" => {
                let order = f(&reference["order"]);
                assert!((0.5..=4.0).contains(&order), "{name}: {order}");
                assert!(finest["errors"][name].is_number(), "{name}");
            }
            other => panic!("{name}: unexpected reference source {other}"),
        }
    }
    // The same scene as a plan JSON (`hotm plan --json`); the table (no --json) names the
    // reference.
    let plan = hotm()
        .arg("plan")
        .arg(&recipe)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(plan.status.code(), Some(0));
    let plan_path = dir.join("plan.json");
    std::fs::write(&plan_path, &plan.stdout).unwrap();
    let out = hotm()
        .args(["study", "convergence"])
        .arg(&plan_path)
        .args(["--levels", "2", "--threads", "1"])
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{table}");
    assert!(table.contains("the finest level"), "{table}");
    assert!(table.contains("observed order"), "{table}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_levels_and_memory_refusal_exit_1_before_running() {
    let out = hotm()
        .args([
            "study",
            "convergence",
            "recipes/verify/eagar-tsai.amr",
            "--levels",
            "0",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--levels 0"), "{stderr}");
    assert!(stderr.contains("2 to 10 levels"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");

    // A file that is not a plan.
    let dir = temp_dir("bad");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{}").unwrap();
    let out = hotm()
        .args(["study", "convergence"])
        .arg(&bad)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("is not a hotm plan"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();

    let out = hotm()
        .args([
            "study",
            "convergence",
            "recipes/verify/eagar-tsai.amr",
            "--finer",
            "2",
            "--max-memory",
            "20MB",
        ])
        .output()
        .unwrap();
    // Every level over the limit: each refused with its estimate, before anything runs.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("nothing was run"), "{stderr}");
    assert!(!stderr.contains("level 1/3"), "no level ran: {stderr}");
    for k in 0..3 {
        assert!(
            stderr.contains(&format!("error[amr::memory_limit]: level {k} (finest ")),
            "{stderr}"
        );
    }
    let table = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        table.matches("REFUSED (amr::memory_limit)").count(),
        3,
        "{table}"
    );
    assert!(table.contains("no level ran"), "{table}");
}

fn study(args: &[&str]) -> std::process::Output {
    hotm()
        .args(["study", "convergence"])
        .args(args)
        .args(["--threads", "1"])
        .output()
        .unwrap()
}

#[test]
fn the_finest_level_over_the_limit_is_refused_and_the_coarser_ones_run() {
    // finest 28 um, one level finer: 39.6, 28 and 19.8 um, estimated 28, 37 and 65 MB.
    let dir = temp_dir("limit");
    let out = study(&[
        "recipes/verify/eagar-tsai.amr",
        "--set",
        "finest=28um",
        "--finer",
        "1",
        "--max-memory",
        "50MB",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("error[amr::memory_limit]: level 2 (finest 19.8 um) REFUSED: estimated"),
        "{stderr}"
    );
    assert!(stderr.contains("level 2/3:") && !stderr.contains("level 3/3:"));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let levels = doc["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 3);
    assert_eq!(levels[2]["level"], 2);
    assert_eq!(levels[2]["status"], "refused");
    assert_eq!(levels[2]["code"], "amr::memory_limit");
    assert!(levels[2]["diagnostic"]
        .as_str()
        .unwrap()
        .contains("more than the limit of 50.0 MB"));
    assert!((f(&levels[2]["spacing_m"]) - 28e-6 / 2f64.sqrt()).abs() < 1e-12);
    assert!(levels[2].get("metrics").is_none());
    // The two that ran are the study of those two levels alone: same plans, same numbers.
    let alone = study(&[
        "recipes/verify/eagar-tsai.amr",
        "--set",
        "finest=28um",
        "--levels",
        "2",
        "--json",
    ]);
    assert_eq!(alone.status.code(), Some(0));
    let alone: serde_json::Value = serde_json::from_slice(&alone.stdout).unwrap();
    for k in 0..2 {
        assert_eq!(levels[k]["status"], "ok");
        for key in ["metrics", "errors", "counts", "max_error", "spacing_m"] {
            assert_eq!(levels[k][key], alone["levels"][k][key], "level {k} {key}");
        }
    }
    assert_eq!(doc["reference"], alone["reference"]);
    assert_eq!(doc["observed_order"], alone["observed_order"]);
    let rows = csv_rows(&std::fs::read_to_string(dir.join("convergence.csv")).unwrap());
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[0]["status"], "ok");
    assert_eq!(rows[1]["code"], "");
    assert_eq!(rows[2]["level"], "2");
    assert_eq!(rows[2]["status"], "refused");
    assert_eq!(rows[2]["code"], "amr::memory_limit");
    assert_eq!(rows[2]["nodes"], "");
    assert_eq!(rows[2]["max_error"], "");
    assert!(rows[2]["diagnostic"].contains("estimated"));
    assert!(dir.join("error-vs-time.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_coarse_level_too_coarse_for_the_spot_moves_the_ladder_up() {
    // Ratio 2 from 40 um: 320 and 160 um are coarser than the 85 um spot
    // (`amr::coarse_resolution`); 80 and 40 um run.
    let out = study(&[
        "recipes/verify/eagar-tsai.amr",
        "--set",
        "finest=40um",
        "--levels",
        "4",
        "--ratio",
        "2",
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let levels = doc["levels"].as_array().unwrap();
    let status: Vec<(&str, &serde_json::Value)> = levels
        .iter()
        .map(|l| (l["status"].as_str().unwrap(), &l["code"]))
        .collect();
    let coarse = serde_json::Value::from("amr::coarse_resolution");
    let none = serde_json::Value::Null;
    assert_eq!(
        status,
        [
            ("refused", &coarse),
            ("refused", &coarse),
            ("ok", &none),
            ("ok", &none)
        ]
    );
    // The errors are of the two levels that ran, against the analytic reference.
    assert_eq!(doc["reference"]["kind"], "eagar_tsai");
    assert!(levels[2]["errors"]["length"].is_number());
    assert!(doc["observed_order"]["length"].is_number());
}

#[test]
fn a_level_that_fails_stops_the_refinement_and_the_study_exits_3() {
    // The 20 um spot at 1 kW passes twice the boiling point at the coarse level already.
    let dir = temp_dir("fails");
    let out = study(&[
        "recipes/stress/high-power.amr",
        "--levels",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains(
            "error[kernel::numerical]: level 0 (finest 7.1 um) FAILED: temperature reached"
        ),
        "{stderr}"
    );
    assert!(!stderr.contains("level 2/2:"), "{stderr}");
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("FAILED (kernel::numerical)"), "{table}");
    assert!(table.contains("skipped"), "{table}");
    let rows = csv_rows(&std::fs::read_to_string(dir.join("convergence.csv")).unwrap());
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["status"], "failed");
    assert_eq!(rows[0]["code"], "kernel::numerical");
    assert!(rows[0]["diagnostic"].contains("boiling point"));
    assert_eq!(rows[1]["status"], "skipped");
    assert_eq!(rows[1]["code"], "");
    assert!(rows[1]["diagnostic"].contains("finer than level 0, which failed"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("convergence.json")).unwrap())
            .unwrap();
    assert_eq!(json["levels"][0]["status"], "failed");
    assert_eq!(json["levels"][1]["status"], "skipped");
    assert!(json["levels"][1]["code"].is_null());
    // Nothing to draw.
    assert!(!dir.join("error-vs-time.png").exists());
    assert!(
        stderr.contains("error-vs-time.png is not written"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The levels scale what `vary` and `band` say, and nothing else, on the compiled plan.
#[test]
fn levels_scale_the_plan_as_asked() {
    use hotm::study::convergence::{levels, Band, Settings, Vary};
    let compiled = hotm::compile_file(
        &hotm::FsWorld::default(),
        "recipes/verify/eagar-tsai.amr",
        &[],
        None,
    )
    .unwrap();
    let mut base = compiled.plan.unwrap();
    let (h, band, travel) = (
        base.resolution.finest_m,
        base.resolution.refine_within_m,
        base.time.max_travel_per_step_radii,
    );
    let settings = |vary, band, finer| Settings {
        levels: 3,
        ratio: 2.0,
        finer,
        vary,
        band,
        repeat: 1,
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    // Both, band fixed, recipe the finest: 4h, 2h, h; step likewise; band unchanged.
    let l = levels(&base, &settings(Vary::Both, Band::Fixed, 0)).unwrap();
    for (k, factor) in [4.0, 2.0, 1.0].into_iter().enumerate() {
        let p = &l[k].plan;
        assert!(close(p.resolution.finest_m, factor * h), "level {k}");
        assert!(close(p.time.max_travel_per_step_radii, factor * travel));
        assert!(close(p.resolution.refine_within_m, band));
        assert_eq!(p.domain, base.domain);
        assert_eq!(p.scan, base.scan);
    }
    // Each level has its own size estimate: the coarsest the smallest.
    assert!(l[0].plan.estimate.nodes < l[2].plan.estimate.nodes);
    // Spacing alone, band scaled, one level finer than the recipe: 2h, h, h/2.
    let l = levels(&base, &settings(Vary::Spacing, Band::Scaled, 1)).unwrap();
    for (k, factor) in [2.0, 1.0, 0.5].into_iter().enumerate() {
        let p = &l[k].plan;
        assert!(close(p.resolution.finest_m, factor * h));
        assert!(close(p.resolution.refine_within_m, factor * band));
        assert!(close(p.time.max_travel_per_step_radii, travel));
    }
    // Step alone with a forced step: the forced step scales, the spacing does not.
    base.time.fixed_step_s = Some(1e-4);
    let l = levels(&base, &settings(Vary::Step, Band::Fixed, 0)).unwrap();
    for (k, factor) in [4.0, 2.0, 1.0].into_iter().enumerate() {
        let p = &l[k].plan;
        assert!(close(p.time.fixed_step_s.unwrap(), factor * 1e-4));
        assert!(close(p.resolution.finest_m, h));
        assert!(close(l[k].nominal_step_s().unwrap(), factor * 1e-4));
    }
}
