//! Every ```amr code block of `docs/language.md` is a whole file that passes `hotm check` (with
//! the tree's stdlib), as the manual says, or, when its first line is `// error: amr::CODE`, a
//! whole file that `hotm check` refuses with that code and no other. There is no fragment
//! form: a block that only parsed inside a made-up scene, and an error block that reported its
//! code among others, used to pass although `hotm check` of the block as written failed (the
//! manual's `// fragment` block and its error example).
//! `HOTM_CONTENT_ROOT=DIR` checks another tree. The manual is written in the content work; in
//! a tree without it there is nothing to check (the test says so on stderr).

use hotm::MemoryWorld;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    std::env::var_os("HOTM_CONTENT_ROOT")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")))
}

fn stdlib_world(root: &Path) -> MemoryWorld {
    let mut world = MemoryWorld::new();
    for sub in ["materials", "scans"] {
        for entry in std::fs::read_dir(root.join("stdlib").join(sub))
            .into_iter()
            .flatten()
            .flatten()
        {
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "amr") {
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default();
                world = world.with_stdlib_file(
                    format!("{sub}/{name}"),
                    std::fs::read_to_string(&path).unwrap_or_default(),
                );
            }
        }
    }
    world
}

/// (line of the opening fence, block text) of every ```amr block.
fn amr_blocks(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        let fence = line.trim_start();
        match &mut current {
            None if fence.starts_with("```amr") => current = Some((i + 1, String::new())),
            Some(_) if fence.starts_with("```") => out.extend(current.take()),
            Some((_, block)) => {
                block.push_str(line);
                block.push('\n');
            }
            None => {}
        }
    }
    out
}

#[test]
fn manual_code_blocks_check() {
    let root = root();
    let Ok(manual) = std::fs::read_to_string(root.join("docs/language.md")) else {
        eprintln!(
            "no docs/language.md under {}: nothing to check",
            root.display()
        );
        return;
    };
    let world = stdlib_world(&root);
    let blocks = amr_blocks(&manual);
    assert!(!blocks.is_empty(), "docs/language.md has no ```amr blocks");
    let mut failures = Vec::new();
    for (line, block) in &blocks {
        let first = block.lines().next().unwrap_or("").trim();
        let checked = hotm::check_text(&world, "docs/language.md", block);
        let errors: Vec<&str> = checked
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.code.as_str())
            .collect();
        match first.strip_prefix("// error: ") {
            Some(code) => {
                let code = code.trim();
                if errors.is_empty() || errors.iter().any(|e| *e != code) {
                    failures.push(format!(
                        "block at line {line}: expected only {code}, found {errors:?}\n{}",
                        checked.render(false)
                    ));
                }
            }
            None if !errors.is_empty() => {
                failures.push(format!("block at line {line}:\n{}", checked.render(false)));
            }
            None => {}
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} blocks fail:\n{}",
        failures.len(),
        blocks.len(),
        failures.join("\n")
    );
}

#[test]
fn readme_code_blocks_check() {
    let root = root();
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md exists");
    let world = stdlib_world(&root);
    let blocks = amr_blocks(&readme);
    assert!(
        !blocks.is_empty(),
        "README.md shows a first recipe in an ```amr block"
    );
    for (line, block) in &blocks {
        let checked = hotm::check_text(&world, "README.md", block);
        assert!(
            !checked.has_errors(),
            "README block at line {line}:\n{}",
            checked.render(false)
        );
    }
}
