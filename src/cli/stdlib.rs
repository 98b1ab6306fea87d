//! `hotm stdlib`: what the embedded standard library offers: its materials (with their
//! sources), its named scans, and the built-in functions of the language from their table
//! (`hotm::lang::builtins()`: name, what each makes, parameters with their kinds, doc line);
//! as text or `--json`.

use super::report::{self, Outcome};
use clap::Args;
use hotm::lang::recipe::ScanValue;
use hotm::lang::{Builtin, Makes};
use hotm::{FsWorld, World};
use serde_json::{json, Value};

/// Arguments of `hotm stdlib`.
#[derive(Args)]
pub struct StdlibArgs {
    /// As JSON.
    #[arg(long)]
    pub json: bool,
}

/// List the materials, scans and functions.
pub fn stdlib(args: &StdlibArgs) -> Outcome {
    let world = FsWorld::default();
    let mut materials = Vec::new();
    let mut scans = Vec::new();
    let mut had_errors = false;
    for (path, text) in world.stdlib_files() {
        let loaded = hotm::load_text(&world, format!("stdlib/{path}"), &text, &[]);
        had_errors |= hotm::diagnostic::has_errors(&loaded.diagnostics);
        let main = loaded.main;
        let use_line = format!("use {}", path.trim_end_matches(".amr"));
        for m in &loaded.recipe.materials {
            if m.id.span.file == main {
                materials.push(json!({
                    "use": use_line, "id": m.id.value, "name": m.name, "source": m.source,
                }));
            }
        }
        for (name, scan) in &loaded.recipe.scans {
            if name.span.file == main {
                scans.push(json!({
                    "use": use_line, "name": name.value, "strategy": strategy(scan),
                }));
            }
        }
    }
    let functions: Vec<Value> = hotm::lang::builtins().iter().map(function).collect();
    if args.json {
        let value = json!({ "materials": materials, "scans": scans, "functions": functions });
        let text = serde_json::to_string_pretty(&value).unwrap_or_default();
        report::print_stdout(&format!("{text}\n"))?;
    } else {
        report::print_stdout(&text(&materials, &scans, hotm::lang::builtins()))?;
    }
    if had_errors {
        eprintln!("warning: some stdlib files have errors; run `hotm check` on them");
    }
    Ok(())
}

/// The strategy of a named scan, in one word.
fn strategy(scan: &ScanValue) -> String {
    match scan {
        ScanValue::Path { .. } => "path".to_string(),
        ScanValue::Segments(..) => "event file".to_string(),
        ScanValue::Hatch(h) => format!("{:?}", h.strategy)
            .split([' ', '{'])
            .next()
            .unwrap_or("")
            .to_lowercase(),
        ScanValue::Sequence(..) => "sequence".to_string(),
    }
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
fn text(materials: &[Value], scans: &[Value], builtins: &[Builtin]) -> String {
    use std::fmt::Write;
    let field = |v: &Value, key: &str| v[key].as_str().unwrap_or("").to_string();
    let mut s = String::new();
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
    let _ = writeln!(s, "scans:");
    for scan in scans {
        let _ = writeln!(
            s,
            "  {:<16} {:<10} ({})",
            field(scan, "name"),
            field(scan, "strategy"),
            field(scan, "use")
        );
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
