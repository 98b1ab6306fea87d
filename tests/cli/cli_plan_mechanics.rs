//! `hotm plan` says whether mechanics is on and why (`compile::physics::mechanics_reason`), or
//! why it is left out: for a recipe asking mechanical fields and fixing faces, for one asking
//! the surface height, for one that turns it on by hand, for one that turns it off, and for a
//! thermal-only recipe; and `hotm check`/`hotm plan` refuse mechanical outputs with mechanics
//! turned off.

use std::process::Command;

fn plan_text(recipe: &std::path::Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_hotm"))
        .arg("plan")
        .arg(recipe)
        .output()
        .expect("hotm runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}:\n{text}\n{}",
        recipe.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

fn mechanics_lines(text: &str) -> Vec<&str> {
    text.lines()
        .filter(|l| l.contains("mechanics") && !l.trim_start().starts_with("physics"))
        .map(str::trim)
        .collect()
}

/// The Tait stress recipe without its six `boundary` lines, with `extra` after `until`, and
/// without its output block when `keep_output` is false.
fn variant(name: &str, extra: &str, keep_output: bool) -> std::path::PathBuf {
    let text = std::fs::read_to_string("recipes/stress/tait-compression.amr").unwrap();
    let body: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("boundary"))
        .filter(|l| keep_output || !l.trim_start().starts_with("output {"))
        .map(|l| {
            if l.trim() == "until = scan_end" {
                format!("{l}\n  {extra}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let path =
        std::env::temp_dir().join(format!("hotm-plan-mech-{name}-{}.amr", std::process::id()));
    std::fs::write(&path, body).unwrap();
    path
}

#[test]
fn plan_says_mechanics_is_on_for_mechanical_fields_and_fixed_faces() {
    let text = plan_text(std::path::Path::new("recipes/stress/tait-compression.amr"));
    assert_eq!(
        mechanics_lines(&text),
        ["mechanics  on: the fields ask for pressure, displacement; mechanical conditions: left fixed, right fixed, front fixed, back fixed, bottom fixed, top fixed"],
        "{text}"
    );
}

#[test]
fn plan_says_mechanics_is_turned_on_or_off_in_the_recipe() {
    let on = variant("on", "physics { mechanics = on }", false);
    let text = plan_text(&on);
    assert_eq!(
        mechanics_lines(&text),
        ["mechanics  on: turned on in the recipe (`physics { mechanics = on }`)"],
        "{text}"
    );
    let off = variant("off", "physics { mechanics = off }", false);
    let text = plan_text(&off);
    assert_eq!(
        mechanics_lines(&text),
        ["left out   mechanics: turned off in the recipe"],
        "{text}"
    );
    let _ = std::fs::remove_file(on);
    let _ = std::fs::remove_file(off);
}

#[test]
fn plan_says_mechanics_is_on_for_the_surface_height() {
    let path = variant("surface-height", "output { surface_height() }", false);
    let text = plan_text(&path);
    assert_eq!(
        mechanics_lines(&text),
        ["mechanics  on: the surface height output (`surface_height()`)"],
        "{text}"
    );
    let _ = std::fs::remove_file(path);
}

#[test]
fn plan_says_why_a_thermal_recipe_leaves_mechanics_out() {
    let text = plan_text(std::path::Path::new("recipes/amb2018-02/case-a.amr"));
    assert!(
        text.contains("  physics    ") && !text.contains("mechanics  on"),
        "{text}"
    );
    assert_eq!(
        mechanics_lines(&text),
        ["left out   mechanics: no mechanical output (displacement, stress, pressure, young, surface_height) or mechanical boundary condition asked"],
        "{text}"
    );
}

/// `hotm check` (and so `hotm plan` and `hotm run`) refuses mechanical outputs while the
/// recipe turns mechanics off: exit 1, one `amr::physics_conflict` per mechanical field var
/// (the Tait recipe asks for pressure and displacement), pointing at the var.
#[test]
fn check_refuses_mechanical_fields_with_mechanics_off() {
    let off = variant("off-fields", "physics { mechanics = off }", true);
    for command in ["check", "plan"] {
        let out = Command::new(env!("CARGO_BIN_EXE_hotm"))
            .arg(command)
            .arg(&off)
            .output()
            .expect("hotm runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "hotm {command}:\n{stderr}");
        assert_eq!(
            stderr.matches("amr::physics_conflict").count(),
            2,
            "hotm {command}:\n{stderr}"
        );
        for var in ["pressure", "displacement"] {
            assert!(
                stderr.contains(&format!("the field `{var}` needs mechanics")),
                "{stderr}"
            );
        }
        assert!(stderr.contains("mechanics turned off here"), "{stderr}");
    }
    let _ = std::fs::remove_file(off);
}
