//! Shared libraries from the command line: a recipe using a library from a `--lib` folder (or
//! `HOTM_LIB_PATH`) checks and plans the same from any working directory; `hotm lib` lists
//! the folder's definitions with their parameters and doc comments; the plan and the run
//! summary name every library file with its SHA-256; a plan file without the field loads.

use crate::common::cli::{assert_success, hotm};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn sha256(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A fresh empty folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hotm-lib-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `hotm plan --json` of the example recipe run in `cwd` with these arguments.
fn plan_from(cwd: &Path, recipe: &Path, lib: &[&Path], env: Option<&Path>) -> serde_json::Value {
    let mut command = hotm();
    command
        .current_dir(cwd)
        .arg("plan")
        .arg("--json")
        .arg(recipe);
    for dir in lib {
        command.arg("--lib").arg(dir);
    }
    match env {
        Some(dir) => command.env("HOTM_LIB_PATH", dir),
        None => command.env_remove("HOTM_LIB_PATH"),
    };
    let out = command.output().unwrap();
    assert_success(&out);
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_library_from_the_library_path_plans_the_same_from_any_folder() {
    let recipe = repo().join("recipes/libraries/lab-demo.amr");
    let lab = repo().join("recipes/libraries/lab");
    let elsewhere = temp_dir("cwd");
    let reference = plan_from(&repo(), &recipe, &[&lab], None);
    for cwd in [elsewhere.as_path(), lab.as_path(), Path::new("/")] {
        assert_eq!(
            plan_from(cwd, &recipe, &[&lab], None),
            reference,
            "from {cwd:?}"
        );
    }
    // `--lib` relative to the working directory, and the environment variable.
    let relative = plan_from(
        &repo(),
        Path::new("recipes/libraries/lab-demo.amr"),
        &[Path::new("recipes/libraries/lab")],
        None,
    );
    assert_eq!(relative, reference);
    assert_eq!(plan_from(&elsewhere, &recipe, &[], Some(&lab)), reference);
    // The plan names the library file by its resolved path and hash, then the stdlib file.
    let libraries = reference["libraries"].as_array().unwrap();
    let lab_file = lab.join("lab.amr").canonicalize().unwrap();
    assert_eq!(libraries[0]["path"], lab_file.display().to_string());
    assert_eq!(libraries[0]["sha256"], sha256(&lab_file));
    assert_eq!(libraries[1]["path"], "stdlib:materials/in625.amr");
    assert_eq!(
        libraries[1]["sha256"],
        sha256(&repo().join("stdlib/materials/in625.amr"))
    );
    // `hotm check` from another folder, and without the library path: not found, exit 1.
    let out = hotm()
        .current_dir(&elsewhere)
        .args(["check", "--lib"])
        .arg(&lab)
        .arg(&recipe)
        .env_remove("HOTM_LIB_PATH")
        .output()
        .unwrap();
    assert_success(&out);
    let out = hotm()
        .current_dir(&elsewhere)
        .arg("check")
        .arg(&recipe)
        .env_remove("HOTM_LIB_PATH")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("amr::import_not_found"));
    let _ = std::fs::remove_dir_all(&elsewhere);
}

#[test]
fn a_lib_flag_that_is_not_a_folder_is_a_usage_error() {
    let out = hotm()
        .args([
            "check",
            "--lib",
            "/no/such/folder",
            "recipes/verify/eagar-tsai.amr",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--lib /no/such/folder: not a folder"));
}

#[test]
fn hotm_lib_lists_each_definition_with_its_parameters_and_doc() {
    let lab = repo().join("recipes/libraries/lab");
    let out = hotm()
        .args(["lib", "--json", "--lib"])
        .arg(&lab)
        .output()
        .unwrap();
    assert_success(&out);
    let value: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let folders = value["folders"].as_array().unwrap();
    assert_eq!(folders[0]["folder"], lab.display().to_string());
    assert_eq!(folders.last().unwrap()["folder"], "stdlib");
    let file = &folders[0]["files"][0];
    assert_eq!(file["use"], "use lab");
    let definitions = file["definitions"].as_array().unwrap();
    let islands = definitions.iter().find(|d| d["name"] == "islands").unwrap();
    assert_eq!(islands["kind"], "scan");
    let params: Vec<(String, Option<String>)> = islands["params"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().to_string(),
                p["default"].as_str().map(str::to_string),
            )
        })
        .collect();
    assert_eq!(params[0], ("region".to_string(), None));
    assert_eq!(
        params[2],
        ("speed".to_string(), Some("0.8 m/s".to_string()))
    );
    assert!(islands["doc"]
        .as_str()
        .unwrap()
        .starts_with("The group's island strategy"));
    let material = definitions
        .iter()
        .find(|d| d["name"] == "in625_lab")
        .unwrap();
    assert_eq!(material["base"], "in625");
    // The stdlib's scans are listed with their parameters too; the old name still works.
    let old = hotm().args(["stdlib", "--json"]).output().unwrap();
    assert_success(&old);
    let old: serde_json::Value = serde_json::from_slice(&old.stdout).unwrap();
    let stdlib_files = old["folders"].as_array().unwrap().last().unwrap()["files"].clone();
    let island = stdlib_files
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["use"] == "use scans/island")
        .unwrap();
    assert_eq!(island["definitions"][0]["params"][1]["name"], "power");
}

/// A tiny run of a recipe whose material comes from a library folder given with `--lib`:
/// its summary (stdout and summary.json) names the library file and the stdlib file it
/// derives from, each with the SHA-256 of its bytes.
#[test]
fn the_run_summary_names_each_library_file_and_hash() {
    let dir = temp_dir("run");
    let lib = dir.join("shared");
    std::fs::create_dir_all(&lib).unwrap();
    let library = lib.join("metals.amr");
    std::fs::write(
        &library,
        "use materials/ss316l\n// 316L with a higher conductivity (for the test).\nmaterial steel = ss316l { solid { conductivity = 18 W/(m K) } }\n",
    )
    .unwrap();
    let recipe = dir.join("tiny.amr");
    std::fs::write(
        &recipe,
        "use metals
scene tiny {
  domain { shape = box(1 mm, 1 mm, 0.5 mm)  material = metals.steel  temperature = 300 K }
  resolution { finest = 50 um  coarsest = 400 um  refine_within = 100 um }
  laser { power = 100 W  radius = 60 um  absorptivity = 0.4 }
  scan = track(from = (-0.1 mm, 0 mm), to = (0.1 mm, 0 mm), speed = 1 m/s)
  until = scan_end
}
",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = hotm()
        .current_dir(&dir)
        .args(["run", "--json", "--lib", "shared", "tiny.amr", "--out"])
        .arg(&out_dir)
        .env_remove("HOTM_LIB_PATH")
        .output()
        .unwrap();
    assert_success(&out);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    let expected = serde_json::json!([
        {
            "path": library.canonicalize().unwrap().display().to_string(),
            "sha256": sha256(&library),
        },
        {
            "path": "stdlib:materials/ss316l.amr",
            "sha256": sha256(&repo().join("stdlib/materials/ss316l.amr")),
        },
    ]);
    assert_eq!(summary["libraries"], expected);
    assert_eq!(written["libraries"], expected);
    // The plan written beside it carries them too; without the field a plan file still loads.
    let plan_text = std::fs::read_to_string(out_dir.join("plan.json")).unwrap();
    let mut plan: serde_json::Value = serde_json::from_str(&plan_text).unwrap();
    assert_eq!(plan["libraries"], expected);
    plan.as_object_mut().unwrap().remove("libraries");
    let old = dir.join("old-plan.json");
    std::fs::write(&old, serde_json::to_string(&plan).unwrap()).unwrap();
    let out = hotm()
        .arg("run")
        .arg(&old)
        .arg("--out")
        .arg(dir.join("out-old"))
        .output()
        .unwrap();
    assert_success(&out);
    let parsed: hotm::Plan = serde_json::from_value(plan).unwrap();
    assert!(parsed.libraries.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}
