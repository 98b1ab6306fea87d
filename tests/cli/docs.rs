//! Every ```amr code block of `docs/language.md` passes `hotm check` (blocks are checked as
//! whole files with the tree's stdlib; a block whose first line is `// fragment` is only
//! parsed as part of a scene, and `// error: amr::CODE` blocks must report that code).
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
        if let Some(code) = first.strip_prefix("// error: ") {
            let checked = hotm::check_text(&world, "docs/language.md", block);
            if !checked
                .diagnostics
                .iter()
                .any(|d| d.code.as_str() == code.trim())
            {
                failures.push(format!(
                    "block at line {line}: expected {code}\n{}",
                    checked.render(false)
                ));
            }
            continue;
        }
        let text = if first == "// fragment" {
            format!("scene fragment {{\n{block}\n}}\n")
        } else {
            block.clone()
        };
        let checked = hotm::check_text(&world, "docs/language.md", &text);
        let fragment_only_misses_keys = first == "// fragment"
            && checked
                .diagnostics
                .iter()
                .filter(|d| d.is_error())
                .all(|d| d.code == hotm::Code::MissingKey);
        if checked.has_errors() && !fragment_only_misses_keys {
            failures.push(format!("block at line {line}:\n{}", checked.render(false)));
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
