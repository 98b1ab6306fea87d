//! `hotm lib` (also `hotm stdlib`): what every folder of the library path and the embedded
//! standard library provide, file by file: each `let`, material and scan with its parameters
//! (and defaults) and the doc comment above it; the materials with their sources; and the
//! built-in functions of the language from their table (`hotm::lang::builtins()`: name, what
//! each makes, parameters with their kinds, doc line); as text or `--json`.

use super::report::{self, Outcome};
use clap::Args;
use hotm::diagnostic::span::{FileId, Span};
use hotm::lang::syntax::{self, Item};
use hotm::lang::{Builtin, Makes};
use hotm::World;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Arguments of `hotm lib`.
#[derive(Args)]
pub struct LibArgs {
    /// As JSON.
    #[arg(long)]
    pub json: bool,
}

/// One library file: how a recipe uses it, where it is, and its text.
struct LibraryFile {
    use_path: String,
    path: String,
    text: String,
}

/// List the folders of the library path, the standard library and the functions.
pub fn lib(args: &LibArgs) -> Outcome {
    let world = super::world();
    let mut folders = Vec::new();
    let mut materials = Vec::new();
    let mut had_errors = false;
    let mut sets: Vec<(String, Vec<LibraryFile>)> = world
        .lib_path()
        .iter()
        .map(|dir| (dir.display().to_string(), folder_files(dir)))
        .collect();
    let stdlib = world
        .stdlib_files()
        .into_iter()
        .map(|(path, text)| LibraryFile {
            use_path: path.trim_end_matches(".amr").to_string(),
            path: format!("stdlib:{path}"),
            text,
        })
        .collect();
    sets.push(("stdlib".to_string(), stdlib));
    for (folder, files) in &sets {
        let mut listed = Vec::new();
        for file in files {
            let name = if file.path.starts_with("stdlib:") {
                format!("stdlib/{}.amr", file.use_path)
            } else {
                file.path.clone()
            };
            let loaded = hotm::load_text(&world, &name, &file.text, &[]);
            had_errors |= hotm::diagnostic::has_errors(&loaded.diagnostics);
            let use_line = format!("use {}", file.use_path);
            for m in &loaded.recipe.materials {
                if m.id.span.file == loaded.main {
                    materials.push(json!({
                        "use": use_line, "id": m.id.value, "name": m.name, "source": m.source,
                    }));
                }
            }
            listed.push(json!({
                "use": use_line,
                "path": file.path,
                "definitions": definitions(&file.text),
            }));
        }
        folders.push(json!({ "folder": folder, "files": listed }));
    }
    let functions: Vec<Value> = hotm::lang::builtins().iter().map(function).collect();
    if args.json {
        let value = json!({ "folders": folders, "materials": materials, "functions": functions });
        let text = serde_json::to_string_pretty(&value).unwrap_or_default();
        report::print_stdout(&format!("{text}\n"))?;
    } else {
        report::print_stdout(&text(&folders, &materials, hotm::lang::builtins()))?;
    }
    if had_errors {
        eprintln!("warning: some library files have errors; run `hotm check` on them");
    }
    Ok(())
}

/// Every `.amr` file under `dir` (sorted), with the `use` path that reaches it from a recipe
/// whose library path holds `dir`.
fn folder_files(dir: &Path) -> Vec<LibraryFile> {
    let mut paths = Vec::new();
    collect_amr(dir, &mut paths, 0);
    paths.sort();
    paths
        .into_iter()
        .filter_map(|path| {
            let text = std::fs::read_to_string(&path).ok()?;
            let relative = path.strip_prefix(dir).ok()?.with_extension("");
            let use_path = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy().to_string())
                .collect::<Vec<_>>()
                .join("/");
            Some(LibraryFile {
                use_path,
                path: path.display().to_string(),
                text,
            })
        })
        .collect()
}

/// Deepest folder nesting listed under a library folder (a guard against link loops).
const MAX_FOLDER_DEPTH: usize = 8;

fn collect_amr(dir: &Path, out: &mut Vec<PathBuf>, depth: usize) {
    if depth > MAX_FOLDER_DEPTH {
        return;
    }
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let path = entry.path();
        if path.is_dir() {
            collect_amr(&path, out, depth + 1);
        } else if path.extension().is_some_and(|e| e == "amr") {
            out.push(path);
        }
    }
}

/// The definitions of a library file as JSON: kind, name, parameters (each with its default
/// as written, if any) and the doc comment (the `//` lines right above the definition).
fn definitions(text: &str) -> Vec<Value> {
    let Ok(file) = syntax::parse(FileId(0), text) else {
        return Vec::new();
    };
    let written = |span: Span| text.get(span.start..span.end).unwrap_or("").to_string();
    file.items
        .iter()
        .filter_map(|item| {
            let (kind, name, params, base) = match item {
                Item::Let { name, .. } => ("let", name, None, None),
                Item::Material { name, base, .. } => ("material", name, None, base.as_ref()),
                Item::Scan { name, params, .. } => ("scan", name, params.as_ref(), None),
                Item::Use { .. } | Item::Scene { .. } => return None,
            };
            let params: Option<Vec<Value>> = params.map(|ps| {
                ps.iter()
                    .map(|p| {
                        json!({
                            "name": p.name.name,
                            "default": p.default.as_ref().map(|d| written(d.span)),
                        })
                    })
                    .collect()
            });
            Some(json!({
                "kind": kind,
                "name": name.name,
                "params": params,
                "base": base.map(|b| b.name.clone()),
                "doc": doc_comment(text, name.span.start),
            }))
        })
        .collect()
}

/// The `//` comment lines directly above the line holding `offset`, without their `//`.
fn doc_comment(text: &str, offset: usize) -> String {
    let line_start = text[..offset.min(text.len())]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let mut lines: Vec<&str> = Vec::new();
    for line in text[..line_start].lines().rev() {
        let Some(comment) = line.trim().strip_prefix("//") else {
            break;
        };
        lines.push(comment.strip_prefix(' ').unwrap_or(comment));
    }
    lines.reverse();
    lines.join("\n")
}

/// What a call of a built-in makes, in words.
fn makes(makes: Makes) -> &'static str {
    match makes {
        Makes::Scan => "scan",
        Makes::Move => "path move",
        Makes::Region => "region",
        Makes::Shape => "shape",
        Makes::Output => "output",
    }
}

/// A built-in as JSON: name, what it makes, doc line, how many arguments may be positional,
/// and its parameters with their kinds.
fn function(builtin: &Builtin) -> Value {
    let params: Vec<Value> = builtin
        .params
        .iter()
        .map(|p| json!({ "name": p.name, "expects": p.expects.describe(), "required": p.required }))
        .collect();
    json!({
        "name": builtin.name,
        "makes": makes(builtin.makes),
        "doc": builtin.doc,
        "positional": builtin.positional,
        "params": params,
    })
}

/// The listing for people.
fn text(folders: &[Value], materials: &[Value], builtins: &[Builtin]) -> String {
    use std::fmt::Write;
    let field = |v: &Value, key: &str| v[key].as_str().unwrap_or("").to_string();
    let mut s = String::new();
    for folder in folders {
        let _ = writeln!(s, "{}:", field(folder, "folder"));
        for file in folder["files"].as_array().into_iter().flatten() {
            let _ = writeln!(s, "  {}  ({})", field(file, "use"), field(file, "path"));
            for d in file["definitions"].as_array().into_iter().flatten() {
                let params = d["params"].as_array().map(|ps| {
                    let ps: Vec<String> = ps
                        .iter()
                        .map(|p| match p["default"].as_str() {
                            Some(default) => format!("{} = {default}", field(p, "name")),
                            None => field(p, "name"),
                        })
                        .collect();
                    format!("({})", ps.join(", "))
                });
                let base = d["base"]
                    .as_str()
                    .map_or(String::new(), |b| format!(" = {b} {{ ... }}"));
                let _ = writeln!(
                    s,
                    "    {} {}{}{base}",
                    field(d, "kind"),
                    field(d, "name"),
                    params.unwrap_or_default()
                );
                for line in field(d, "doc").lines() {
                    let _ = writeln!(s, "        {line}");
                }
            }
        }
    }
    let _ = writeln!(s, "materials:");
    for m in materials {
        let _ = writeln!(
            s,
            "  {:<10} {}  ({})",
            field(m, "id"),
            field(m, "name"),
            field(m, "use")
        );
        let _ = writeln!(s, "             source: {}", field(m, "source"));
    }
    let _ = writeln!(s, "functions (`?`: an optional parameter):");
    for b in builtins {
        let _ = writeln!(s, "  {} ({}): {}", b.name, makes(b.makes), b.doc);
        let params: Vec<String> = b
            .params
            .iter()
            .map(|p| {
                let optional = if p.required { "" } else { "?" };
                format!("{}{optional}: {}", p.name, p.expects.describe())
            })
            .collect();
        for line in wrap(&params, 96 - 6) {
            let _ = writeln!(s, "      {line}");
        }
    }
    s
}

/// `items` joined by `, ` into lines of at most `width` characters (an item longer than
/// `width` has a line of its own).
fn wrap(items: &[String], width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for (k, item) in items.iter().enumerate() {
        let piece = if k + 1 < items.len() {
            format!("{item},")
        } else {
            item.clone()
        };
        if !line.is_empty() && line.chars().count() + 1 + piece.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&piece);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}
