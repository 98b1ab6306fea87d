//! `hotm fmt`: the canonical layout of a recipe. Line structure and comments are kept (a unit
//! must stay on its number's line); each line is re-indented by two spaces per open `{`
//! (continuation lines inside `(` and `[` keep their alignment, moved with their first line),
//! trailing whitespace goes, runs of blank lines shrink to one, the file ends with one
//! newline. Text that does not parse is refused with its syntax diagnostic, and the result is
//! checked to parse to the same tree.

// Diagnostics are large but rare; boxing every `Err` would add noise to every caller.
#![allow(clippy::result_large_err)]

use crate::diagnostic::span::{FileId, Span};
use crate::diagnostic::{Code, Diagnostic};

/// Format a recipe's text.
pub fn format(text: &str) -> Result<String, Diagnostic> {
    let before = super::syntax::parse(FileId(0), text)?;
    let mut out = String::with_capacity(text.len());
    // Open brackets, each with the indentation shift of the line that opened it.
    let mut open: Vec<(char, isize)> = Vec::new();
    let mut blank_run = 0;
    let mut in_string = false;
    for raw in text.lines() {
        if in_string {
            // A line inside a multi-line string is kept as written.
            out.push_str(raw.trim_end());
            out.push('\n');
            in_string = scan_line(raw, &mut open, 0, true);
            continue;
        }
        let line = raw.trim();
        if line.is_empty() {
            blank_run += 1;
            continue;
        }
        if blank_run > 0 && !out.is_empty() {
            out.push('\n');
        }
        blank_run = 0;
        let old_indent = (raw.len() - raw.trim_start().len()) as isize;
        let inside_parens = open.iter().any(|(c, _)| *c != '{');
        let new_indent = if inside_parens {
            // A continuation line keeps its alignment, moved with the line that opened it.
            let shift = open
                .iter()
                .rev()
                .find(|(c, _)| *c != '{')
                .map_or(0, |(_, s)| *s);
            (old_indent + shift).max(0)
        } else {
            // A line that starts by closing braces is indented at the closed level.
            let leading_closes = line.chars().take_while(|c| *c == '}').count();
            // A `source` note or an operator starting a line continues the entry above.
            let continues = line.starts_with("source \"")
                || line.starts_with(['+', '*'])
                || (line.starts_with('/') && !line.starts_with("//"));
            2 * open.len().saturating_sub(leading_closes) as isize + if continues { 2 } else { 0 }
        };
        for _ in 0..new_indent {
            out.push(' ');
        }
        out.push_str(line);
        out.push('\n');
        in_string = scan_line(line, &mut open, new_indent - old_indent, false);
    }
    let after = super::syntax::parse(FileId(0), &out).map_err(|_| changed(text))?;
    if !same_tree(&before, &after) {
        return Err(changed(text));
    }
    Ok(out)
}

fn changed(text: &str) -> Diagnostic {
    Diagnostic::error(
        Code::Syntax,
        "formatting would change the recipe's meaning (a bug in hotm fmt)",
        Span::new(FileId(0), 0, text.len().min(1)),
        "this file",
    )
}

/// Update the open brackets with `line` (comments and strings skipped); true when a string
/// is left open at its end.
fn scan_line(
    line: &str,
    open: &mut Vec<(char, isize)>,
    shift: isize,
    starts_in_string: bool,
) -> bool {
    let mut in_string = starts_in_string;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        if in_string {
            match c {
                '\\' => {
                    chars.next();
                }
                '"' => in_string = false,
                _ => {}
            }
            continue;
        }
        match c {
            '/' if chars.peek() == Some(&'/') => break,
            '"' => in_string = true,
            '{' | '(' | '[' => open.push((c, shift)),
            '}' | ')' | ']' => {
                open.pop();
            }
            _ => {}
        }
    }
    in_string
}

/// Trees equal up to spans: compared through their debug form with spans removed.
fn same_tree(a: &super::syntax::File, b: &super::syntax::File) -> bool {
    strip_spans(&format!("{a:?}")) == strip_spans(&format!("{b:?}"))
}

fn strip_spans(debug: &str) -> String {
    let mut out = String::with_capacity(debug.len());
    let mut rest = debug;
    while let Some(i) = rest.find("Span {") {
        out.push_str(&rest[..i]);
        let after = &rest[i..];
        let end = after.find('}').map_or(after.len(), |e| e + 1);
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reindents_and_is_idempotent() {
        let messy = "let a = 5 mm   \n\n\n\nscene s {\ndomain {\n      shape = box(1 mm, 1 mm, 1 mm) // c { \n}\n    }\n";
        let formatted = format(messy).unwrap_or_else(|d| panic!("{}", d.message));
        assert_eq!(
            formatted,
            "let a = 5 mm\n\nscene s {\n  domain {\n    shape = box(1 mm, 1 mm, 1 mm) // c {\n  }\n}\n"
        );
        assert_eq!(format(&formatted).ok(), Some(formatted.clone()));
    }

    #[test]
    fn refuses_text_that_does_not_parse() {
        assert!(format("scene {").is_err());
    }
}
