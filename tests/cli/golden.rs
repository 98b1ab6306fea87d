//! Golden diagnostics: every `tests/golden/cases/*.amr` is a broken (or suspicious) recipe
//! whose expected diagnostics are written at its end, one per line:
//!
//! ```text
//! // expect: amr::unit_mismatch 16:14 expected a length (m), found a power (W)
//! ```
//!
//! (code, line:column of the primary span in the case file, or `FILE:line:column` for another
//! file, `-` for none, then the message). The test checks the list exactly, in order.
//! Directives: `// set: NAME=VALUE` adds a `--set`; `// plan` compiles with
//! `hotm::compile(.., None)` (the path of `hotm plan`) instead of `hotm::check`.
//! Cases import `tests/golden/lib/*.amr` and a test stdlib in `tests/golden/stdlib/`, so they
//! do not depend on the real stdlib's numbers. `BLESS=1 cargo test --test cli golden::` rewrites the
//! expectations from what the checker says (review the diff!). Rendered reports of the cases
//! listed in `SNAPSHOTS` are compared with `tests/golden/snapshots/NAME.txt` (colour off).

use hotm::{Code, Diagnostic, MemoryWorld, Override};
use std::path::{Path, PathBuf};

const SNAPSHOTS: &[&str] = &[
    "unit_mismatch_radius",
    "unknown_key_laser",
    "import_cycle",
    "table_order",
    "temperature_order",
    "syntax_unclosed_block",
    "warn_high_absorptivity",
    "set_unit_mismatch",
    "mechanics_off_with_mechanical_output",
    "warn_implausible_scan_file",
    "scan_file_format_3dthesis",
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// All files under `tests/golden` into memory: `lib/` and `cases/` by their path relative to
/// `tests/golden` (so `use ../lib/x` works from a case), `stdlib/` as the stdlib.
fn world() -> MemoryWorld {
    let mut world = MemoryWorld::new();
    for dir in ["cases", "lib"] {
        for entry in std::fs::read_dir(root().join(dir))
            .into_iter()
            .flatten()
            .flatten()
        {
            let path = entry.path();
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            world = world.with_file(format!("{dir}/{name}"), text);
        }
    }
    let stdlib = root().join("stdlib");
    for sub in ["materials", "scans"] {
        for entry in std::fs::read_dir(stdlib.join(sub))
            .into_iter()
            .flatten()
            .flatten()
        {
            let path = entry.path();
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            world = world.with_stdlib_file(format!("{sub}/{name}"), text);
        }
    }
    world
}

struct Outcome {
    lines: Vec<String>,
    codes: Vec<Code>,
    rendered: String,
}

fn run_case(world: &MemoryWorld, name: &str, text: &str) -> Outcome {
    let overrides: Vec<Override> = text
        .lines()
        .filter_map(|l| l.strip_prefix("// set: "))
        .filter_map(|s| Override::parse(s.trim()))
        .collect();
    let plan_mode = text.lines().any(|l| l.trim() == "// plan");
    let path = format!("cases/{name}.amr");
    let (diagnostics, sources) = if plan_mode {
        let loaded = hotm::load_text(world, &path, text, &overrides);
        let (_, found) = hotm::compile(&loaded, None);
        let mut all: Vec<Diagnostic> = loaded.diagnostics.clone();
        all.extend(found);
        hotm::sort_diagnostics(&mut all);
        (all, loaded.sources)
    } else {
        let loaded = hotm::load_text(world, &path, text, &overrides);
        let mut all = loaded.diagnostics.clone();
        if !all.iter().any(Diagnostic::is_error) {
            for scene in &loaded.recipe.scenes {
                let (_, found) = hotm::compile::compile(&loaded.recipe, Some(&scene.name.value));
                all.extend(found);
            }
        }
        hotm::sort_diagnostics(&mut all);
        (all, loaded.sources)
    };
    let mut lines = Vec::new();
    for d in &diagnostics {
        let place = match &d.primary {
            Some(label) => {
                let (line, column) = sources.line_column(label.span.file, label.span.start);
                let file = &sources.get(label.span.file).name;
                if *file == path {
                    format!("{line}:{column}")
                } else {
                    format!("{file}:{line}:{column}")
                }
            }
            None => "-".to_string(),
        };
        lines.push(format!("{} {} {}", d.code, place, d.message));
    }
    Outcome {
        lines,
        codes: diagnostics.iter().map(|d| d.code).collect(),
        rendered: hotm::render(&diagnostics, &sources, false),
    }
}

fn cases() -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = std::fs::read_dir(root().join("cases"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "amr"))
        .map(|p| {
            let name = p
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
            (name, std::fs::read_to_string(&p).unwrap_or_default())
        })
        .collect();
    out.sort();
    out
}

fn expectations(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.strip_prefix("// expect: "))
        .map(|s| s.trim().to_string())
        .collect()
}

fn bless(name: &str, text: &str, lines: &[String]) {
    // Expectations go at the end, so rewriting them never moves the lines they point at.
    let mut body: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("// expect: "))
        .collect();
    while body.last().is_some_and(|l| l.trim().is_empty()) {
        body.pop();
    }
    let mut new = String::new();
    for l in body {
        new.push_str(l);
        new.push('\n');
    }
    new.push('\n');
    for l in lines {
        new.push_str(&format!("// expect: {l}\n"));
    }
    let _ = std::fs::write(root().join("cases").join(format!("{name}.amr")), new);
}

#[test]
fn golden_diagnostics() {
    let world = world();
    let blessing = std::env::var_os("BLESS").is_some();
    let mut failures = Vec::new();
    let cases = cases();
    assert!(cases.len() >= 40, "only {} golden cases", cases.len());
    for (name, text) in &cases {
        let outcome = run_case(&world, name, text);
        let expected = expectations(text);
        if blessing {
            bless(name, text, &outcome.lines);
            continue;
        }
        if expected.is_empty() {
            failures.push(format!("{name}: no `// expect:` lines"));
        }
        if outcome.lines != expected {
            failures.push(format!(
                "{name}:\n  expected:\n    {}\n  found:\n    {}",
                expected.join("\n    "),
                outcome.lines.join("\n    ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} golden case(s) differ:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn every_code_has_a_golden_case() {
    let world = world();
    let mut seen = std::collections::HashSet::new();
    for (name, text) in cases() {
        for code in run_case(&world, &name, &text).codes {
            seen.insert(code);
        }
    }
    // The memory limit is a property of the machine, checked by the command line test.
    let missing: Vec<&str> = Code::ALL
        .iter()
        .filter(|c| !seen.contains(c) && **c != Code::MemoryLimit)
        .map(|c| c.as_str())
        .collect();
    assert!(
        missing.is_empty(),
        "codes without a golden case: {missing:?}"
    );
}

#[test]
fn rendered_reports_match_snapshots() {
    let world = world();
    let blessing = std::env::var_os("BLESS").is_some();
    let mut failures = Vec::new();
    for name in SNAPSHOTS {
        let path = root().join("cases").join(format!("{name}.amr"));
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        let rendered = run_case(&world, name, &text).rendered;
        let snapshot = root().join("snapshots").join(format!("{name}.txt"));
        if blessing {
            let _ = std::fs::write(&snapshot, &rendered);
            continue;
        }
        let expected = std::fs::read_to_string(&snapshot).unwrap_or_default();
        if rendered != expected {
            failures.push(format!(
                "{name}:\n--- expected\n{expected}\n--- found\n{rendered}"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
