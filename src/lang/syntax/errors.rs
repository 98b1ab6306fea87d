//! The parser's errors: the nesting guard run before pest (the parser recurses per bracket,
//! sign and operator, so deep text would overflow the stack) and the turning of a pest error
//! into one `amr::syntax` diagnostic at the first offending token, with what was expected and a
//! hint where a common slip is recognised.

use super::{is_not_finite_word, Rule};
use crate::diagnostic::span::{FileId, Span};
use crate::diagnostic::{Code, Diagnostic};

/// Deepest bracket nesting accepted (the parser recurses per level).
pub const MAX_NESTING: usize = 64;
/// Longest run of `-` signs accepted (each is a recursion of the expression parser).
pub const MAX_SIGNS: usize = 16;
/// Most operators in one expression (the evaluator and the tree's drop recurse per level).
pub const MAX_OPERATORS: usize = 256;

/// Refuse text whose nesting would make the recursive parser overflow its stack.
pub(super) fn guard_nesting(file: FileId, text: &str) -> Result<(), Diagnostic> {
    let mut depth = 0usize;
    let mut signs = 0usize;
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match c {
            '/' if chars.peek().map(|p| p.1) == Some('/') => {
                for (_, c) in chars.by_ref() {
                    if c == '\n' {
                        break;
                    }
                }
            }
            '"' => {
                while let Some((_, c)) = chars.next() {
                    if c == '\\' {
                        chars.next();
                    } else if c == '"' {
                        break;
                    }
                }
                signs = 0;
            }
            '{' | '(' | '[' => {
                depth += 1;
                signs = 0;
                if depth > MAX_NESTING {
                    return Err(Diagnostic::error(
                        Code::Syntax,
                        format!("brackets nest deeper than {MAX_NESTING} levels"),
                        Span::new(file, i, i + 1),
                        "too deep",
                    ));
                }
            }
            '}' | ')' | ']' => {
                depth = depth.saturating_sub(1);
                signs = 0;
            }
            '-' => {
                signs += 1;
                if signs > MAX_SIGNS {
                    return Err(Diagnostic::error(
                        Code::Syntax,
                        format!("more than {MAX_SIGNS} signs in a row"),
                        Span::new(file, i, i + 1),
                        "too many `-`",
                    ));
                }
            }
            c if c.is_whitespace() => {}
            _ => signs = 0,
        }
    }
    Ok(())
}

/// `NaN`, `inf` or `infinity` ending just before `offset` (whitespace skipped), with its start.
fn not_finite_before(text: &str, offset: usize) -> Option<(usize, &str)> {
    let before = text.get(..offset)?.trim_end();
    let start = before
        .char_indices()
        .rev()
        .take_while(|(_, c)| c.is_ascii_alphabetic())
        .last()
        .map(|(i, _)| i)?;
    let word = &before[start..];
    // Only in the place of a value: after `=`, an operator, a bracket or a separator.
    let in_value_place = before[..start]
        .trim_end()
        .ends_with(['=', '(', '[', ',', ':', '+', '-', '*', '/']);
    (is_not_finite_word(word) && in_value_place).then_some((start, word))
}

/// Turn a pest error into one diagnostic at the first offending token.
pub(super) fn syntax_error(
    file: FileId,
    text: &str,
    error: pest::error::Error<Rule>,
) -> Diagnostic {
    use pest::error::{ErrorVariant, InputLocation};
    let offset = match error.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let offset = offset.min(text.len());
    let token = token_at(text, offset);
    let not_finite = if is_not_finite_word(token) {
        Some((offset, token))
    } else {
        not_finite_before(text, offset)
    };
    if let Some((start, word)) = not_finite {
        return Diagnostic::error(
            Code::InvalidNumber,
            "a number must be finite",
            Span::new(file, start, start + word.len()),
            format!("`{word}` is not a finite number"),
        )
        .with_help("write a finite number, e.g. `150 W`: hotm reads no NaN or infinity");
    }
    if token.is_empty() {
        if let Some((open, bracket)) = unclosed_bracket(text) {
            let close = match bracket {
                '{' => '}',
                '(' => ')',
                _ => ']',
            };
            return Diagnostic::error(
                Code::Syntax,
                format!("`{bracket}` is never closed"),
                Span::new(file, open, open + 1),
                "opened here",
            )
            .with_help(format!("add the missing `{close}`"));
        }
    }
    if token == "\"" {
        return Diagnostic::error(
            Code::Syntax,
            "unterminated string",
            Span::new(file, offset, offset + 1),
            "opened here",
        )
        .with_help("add the closing `\"`");
    }
    let span = Span::new(file, offset, offset + token.len());
    let found = if token.is_empty() {
        "end of file".to_string()
    } else {
        format!("`{token}`")
    };
    let expected = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => describe_expected(positives),
        ErrorVariant::CustomError { message } => message.clone(),
    };
    let mut diagnostic = Diagnostic::error(
        Code::Syntax,
        format!("expected {expected}, found {found}"),
        span,
        format!("expected {expected}"),
    );
    if let Some(help) = syntax_help(text, offset, token) {
        diagnostic = diagnostic.with_help(help);
    }
    diagnostic
}

/// The last bracket left open at the end of the text (comments and strings skipped).
fn unclosed_bracket(text: &str) -> Option<(usize, char)> {
    let mut stack: Vec<(usize, char)> = Vec::new();
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match c {
            '/' if chars.peek().map(|p| p.1) == Some('/') => {
                for (_, c) in chars.by_ref() {
                    if c == '\n' {
                        break;
                    }
                }
            }
            '"' => {
                while let Some((_, c)) = chars.next() {
                    if c == '\\' {
                        chars.next();
                    } else if c == '"' {
                        break;
                    }
                }
            }
            '{' | '(' | '[' => stack.push((i, c)),
            '}' | ')' | ']' => {
                stack.pop();
            }
            _ => {}
        }
    }
    stack.pop()
}

/// The token starting at `offset`: a word, a number, or one character.
fn token_at(text: &str, offset: usize) -> &str {
    let rest = text.get(offset..).unwrap_or("");
    let mut chars = rest.char_indices();
    let Some((_, first)) = chars.next() else {
        return "";
    };
    let is_word = |c: char| c.is_alphanumeric() || c == '_' || c == '.';
    if is_word(first) {
        let end = rest
            .char_indices()
            .find(|&(_, c)| !is_word(c))
            .map(|(i, _)| i)
            .unwrap_or(rest.len());
        &rest[..end]
    } else {
        &rest[..first.len_utf8()]
    }
}

fn syntax_help(text: &str, offset: usize, token: &str) -> Option<String> {
    let before = text.get(..offset).unwrap_or("");
    let inside = unclosed_bracket(before).map(|(_, c)| c);
    match token {
        ":" => Some(
            "`:` separates temperature and value inside `table { ... }` only; entries use `=`"
                .into(),
        ),
        ";" => Some("entries are separated by spaces, new lines or `,`; `;` is not used".into()),
        "\"" => Some("a string is not closed: add the closing `\"`".into()),
        _ if token.starts_with('.') && token[1..].starts_with(|c: char| c.is_ascii_digit()) => {
            Some(format!("write a digit before the point: `0{token}`"))
        }
        _ if token.starts_with(|c: char| c.is_alphabetic() || c == '_')
            && matches!(inside, Some('(') | Some('[')) =>
        {
            Some("separate arguments and list items with `,`".into())
        }
        _ => None,
    }
}

/// Words for what the grammar wanted, from pest's list of rules.
fn describe_expected(rules: &[Rule]) -> String {
    let mut words: Vec<&str> = Vec::new();
    for rule in rules {
        let word = match rule {
            Rule::EOI
            | Rule::use_item
            | Rule::let_item
            | Rule::material_item
            | Rule::scan_item
            | Rule::scene_item => "`use`, `let`, `material`, `scan` or `scene`",
            Rule::kw_use | Rule::kw_let | Rule::kw_material | Rule::kw_scan | Rule::kw_scene => {
                "`use`, `let`, `material`, `scan` or `scene`"
            }
            Rule::ident | Rule::dotted => "a name",
            Rule::params | Rule::param => "a parameter",
            Rule::material_base => "`=` and a material",
            Rule::use_path | Rule::path_part => "a library path such as `materials/in625`",
            Rule::block => "`{`",
            Rule::assign | Rule::sub_block | Rule::bare_entry => "an entry",
            Rule::expr
            | Rule::quantity
            | Rule::number
            | Rule::string
            | Rule::table
            | Rule::call
            | Rule::paren
            | Rule::list => "a value",
            Rule::neg => "a value",
            Rule::add | Rule::sub | Rule::mul | Rule::div => "an operator",
            Rule::member => "`.`",
            Rule::unit | Rule::unit_num | Rule::unit_factor | Rule::unit_name | Rule::unit_one => {
                "a unit"
            }
            Rule::unit_den => "a unit after `/`",
            Rule::unit_power => "an integer power",
            Rule::table_row => "a `temperature: value` row",
            Rule::source_note | Rule::kw_source => "`source`",
            Rule::kw_table => "a value",
            Rule::named_arg => "an argument",
            _ => "more input",
        };
        if !words.contains(&word) {
            words.push(word);
        }
    }
    if words.contains(&"a value") {
        words.retain(|w| *w != "a name" && *w != "more input");
    }
    if words.is_empty() {
        return "valid syntax".to_string();
    }
    if words.len() > 3 {
        words.truncate(3);
    }
    words.join(" or ")
}

#[cfg(test)]
mod tests {
    use super::super::*;

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let deep = format!("let a = {}1{}", "(".repeat(10_000), ")".repeat(10_000));
        assert!(parse(FileId(0), &deep).is_err());
        let signs = format!("let a = {}1", "-".repeat(10_000));
        assert!(parse(FileId(0), &signs).is_err());
        let long = format!("let a = 1{}", " + 1".repeat(100_000));
        assert!(parse(FileId(0), &long).is_err());
    }
}
