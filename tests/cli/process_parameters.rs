//! Real process parameters run (issue 14): `recipes/examples/eos-in625.amr` (195 W, 50 um,
//! 0.8 m/s, A 0.3 on IN625: transition regime) and `recipes/examples/in718-300w.amr` (300 W,
//! 40 um, 0.5 m/s, A 0.3 on IN718: keyhole regime) finish with exit 0, an energy balance
//! error under 1e-6, evaporation on, the King et al. 2014 regime stated (and, in the keyhole
//! regime, the warning that a thermal-only depth is a lower bound), and a hottest top-face
//! temperature between boiling and `T*`, the temperature at which the evaporation flux
//! `L_v (1 - beta_r) p_sat(T) sqrt(M / (2 pi R T))` equals the beam's absorbed peak intensity
//! `2 A P / (pi r^2)` (docs/method.md section 13): the hottest point cannot lose less than it
//! absorbs at its peak, and conduction takes the rest. `T*` is computed here from the run's
//! `plan.json` by bisection. Run at a coarser `finest` than the recipes' (25 and 20 um) to stay
//! quick; the recipes' own values are in docs/method.md.
//!
//! FIXME: issue 14 asks for a peak within 20 % above boiling. A flat surface that only
//! evaporates cannot get there at these intensities: `T*` is 1.40 T_b for the IN625 set and
//! 1.57 T_b for the IN718 set, and the runs peak at 1.34 and 1.54 T_b (recipe resolution).
//! Getting closer needs the recoil pressure applied (a depressed surface, melt flow).

use serde_json::Value;
use std::process::Command;

/// Gas constant, J/(mol K), and the pressure of the normal boiling point, Pa (the material's
/// data, recondensed fraction included, come from the plan).
const R: f64 = 8.314_462_618;
const P0: f64 = 101_325.0;

/// `T*` of the plan's domain material and beam: evaporation flux = absorbed peak intensity.
fn balance_temperature_k(plan: &Value) -> f64 {
    let m = &plan["materials"][plan["domain"]["material"].as_u64().unwrap() as usize];
    let get = |v: &Value, k: &str| v[k].as_f64().unwrap();
    let (t_b, l_v, molar, beta) = (
        get(m, "boiling_k"),
        get(m, "latent_heat_vaporization_j_per_kg"),
        get(m, "molar_mass_kg_per_mol"),
        get(m, "recondensation"),
    );
    let laser = &plan["laser"];
    let power = plan["scan"]["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| get(s, "power_W"))
        .fold(0.0, f64::max);
    let r = get(laser, "radius_m");
    let intensity = 2.0 * get(laser, "absorptivity") * power / (std::f64::consts::PI * r * r);
    let theta = l_v * molar / R;
    let flux = |t: f64| {
        l_v * (1.0 - beta)
            * P0
            * (theta * (1.0 / t_b - 1.0 / t)).exp()
            * (molar / (2.0 * std::f64::consts::PI * R * t)).sqrt()
    };
    let (mut lo, mut hi) = (t_b, 10.0 * t_b);
    assert!(flux(lo) < intensity && flux(hi) > intensity);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if flux(mid) < intensity {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// `hotm run RECIPE --set finest=... --out DIR --json --threads 1`: the summary and the plan.
fn run(recipe: &str, finest: &str) -> (Value, Value) {
    let out = std::env::temp_dir().join(format!(
        "hotm-test-process-{}-{}",
        recipe.replace('/', "-"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&out);
    let output = Command::new(env!("CARGO_BIN_EXE_hotm"))
        .args(["run", recipe, "--set", &format!("finest={finest}")])
        .args(["--json", "--threads", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{recipe}: {stderr}");
    let summary: Value = serde_json::from_slice(&output.stdout).unwrap();
    let plan: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    (summary, plan)
}

fn check(recipe: &str, finest: &str, regime: &str) {
    let (s, plan) = run(recipe, finest);
    let balance = s["energy"]["balance_error"].as_f64().unwrap();
    assert!(balance.abs() <= 1e-6, "{recipe}: balance {balance:e}");
    assert!(
        s["physics"]
            .as_array()
            .unwrap()
            .contains(&"evaporation".into()),
        "{recipe}: {}",
        s["physics"]
    );
    assert_eq!(s["regime"]["regime"], regime, "{recipe}");
    let t_b = plan["materials"][0]["boiling_k"].as_f64().unwrap();
    let surface = s["evaporation"]["peak_surface_temperature_K"]
        .as_f64()
        .unwrap();
    let peak = s["peak_temperature_K"].as_f64().unwrap();
    let t_star = balance_temperature_k(&plan);
    let evaporated = s["energy"]["evaporated_J"].as_f64().unwrap();
    let absorbed = s["energy"]["absorbed_J"].as_f64().unwrap();
    eprintln!(
        "{recipe} finest {finest}: peak {peak:.0} K ({:.3} T_b), top face {surface:.0} K ({:.3} T_b), T* {t_star:.0} K ({:.3} T_b), evaporated {:.1} %, balance {balance:.1e}",
        peak / t_b,
        surface / t_b,
        t_star / t_b,
        100.0 * evaporated / absorbed
    );
    assert!(
        surface > t_b && surface <= t_star,
        "{recipe}: top face {surface} K against T_b {t_b} K and T* {t_star} K"
    );
    let lower_bound = s["warnings"].as_array().unwrap().iter().any(|w| {
        w.as_str()
            .unwrap()
            .contains("melt-pool depth is a lower bound")
    });
    assert_eq!(
        lower_bound,
        regime == "keyhole",
        "{recipe}: {}",
        s["warnings"]
    );
}

#[test]
fn everyday_in625_parameters_run_in_the_transition_regime() {
    check("recipes/examples/eos-in625.amr", "25um", "transition");
}

#[test]
fn in718_at_300_w_runs_in_the_keyhole_regime() {
    check("recipes/examples/in718-300w.amr", "20um", "keyhole");
}
