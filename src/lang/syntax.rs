//! The syntax tree of a `.amr` file, built from the pest grammar (`grammar/amr.pest`), with a
//! span on every node that can be blamed. Nothing here knows what a key means: that is
//! `lower`'s job. `parse` fails only on text the grammar rejects, with one `amr::syntax`
//! diagnostic at the first offending token.

// Diagnostics are large but rare; boxing every `Err` would add noise to every caller.
#![allow(clippy::result_large_err)]

use crate::diagnostic::span::{FileId, Span};
use crate::diagnostic::{Code, Diagnostic};
use pest::iterators::Pair;
use pest::pratt_parser::{Assoc, Op, PrattParser};
use pest::Parser;

mod errors;

use errors::{guard_nesting, syntax_error};
pub use errors::{MAX_NESTING, MAX_OPERATORS, MAX_SIGNS};

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/amr.pest"]
struct AmrParser;

/// A name with its place.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct File {
    pub items: Vec<Item>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// `use materials/in625`
    Use { path: String, span: Span },
    /// `let name = expr`
    Let { name: Ident, value: Expr },
    /// `material name { ... }`, or `material name = base { changes }`
    Material {
        name: Ident,
        base: Option<Ident>,
        body: Block,
    },
    /// `scan name = expr`, or `scan name(params) = expr`
    Scan {
        name: Ident,
        params: Option<Vec<Param>>,
        value: Expr,
    },
    /// `scene name { ... }`
    Scene { name: Ident, body: Block },
}

/// A parameter of a scan definition, with its default value if it has one.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: Ident,
    pub default: Option<Expr>,
}

/// `{ entry entry ... }`
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub entries: Vec<Entry>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Entry {
    /// `key = value [source "..."]`
    Assign {
        key: Ident,
        value: Expr,
        source: Option<(String, Span)>,
    },
    /// `key [label] { ... }`, e.g. `solid { }`, `boundary top { }`
    Block {
        key: Ident,
        label: Option<Ident>,
        body: Block,
    },
    /// A bare expression, e.g. `melt_pool(isotherm = 1563 K)` in `output`.
    Bare(Expr),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
}

impl BinaryOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number with an optional unit; `text` is the number as written.
    Number {
        value: f64,
        text: String,
        unit: Option<UnitExpr>,
    },
    Str(String),
    Name(String),
    Member {
        base: Box<Expr>,
        member: Ident,
    },
    Neg(Box<Expr>),
    Binary {
        op: BinaryOp,
        left: Box<Expr>,
        right: Box<Expr>,
    },
    /// `(a)` is just `a`; `(a, b)` is a tuple.
    Tuple(Vec<Expr>),
    List(Vec<Expr>),
    Table(Vec<(Expr, Expr)>),
    Call {
        name: Ident,
        args: Vec<Arg>,
    },
}

/// A call argument, named (`speed = v`) or positional.
#[derive(Clone, Debug, PartialEq)]
pub struct Arg {
    pub name: Option<Ident>,
    pub value: Expr,
}

/// A unit as written: numerator factors, denominator factors.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitExpr {
    pub numerator: Vec<UnitFactor>,
    pub denominator: Vec<UnitFactor>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct UnitFactor {
    pub name: String,
    pub power: i8,
    pub span: Span,
}

/// Parse a whole file.
pub fn parse(file: FileId, text: &str) -> Result<File, Diagnostic> {
    guard_nesting(file, text)?;
    let mut pairs = AmrParser::parse(Rule::file, text).map_err(|e| syntax_error(file, text, e))?;
    let Some(root) = pairs.next() else {
        return Ok(File { items: Vec::new() });
    };
    let builder = Builder {
        file,
        pratt: pratt(),
        operators: std::cell::Cell::new(0),
    };
    let mut items = Vec::new();
    for pair in root.into_inner() {
        if pair.as_rule() == Rule::EOI {
            continue;
        }
        items.push(builder.item(pair)?);
    }
    Ok(File { items })
}

/// Parse one expression (a `--set` value).
pub fn parse_expr(file: FileId, text: &str) -> Result<Expr, Diagnostic> {
    guard_nesting(file, text)?;
    let mut pairs =
        AmrParser::parse(Rule::lone_expr, text).map_err(|e| syntax_error(file, text, e))?;
    let builder = Builder {
        file,
        pratt: pratt(),
        operators: std::cell::Cell::new(0),
    };
    let root = pairs.next().ok_or_else(|| empty_error(file))?;
    let expr = root.into_inner().next().ok_or_else(|| empty_error(file))?;
    builder.expr(expr)
}

fn empty_error(file: FileId) -> Diagnostic {
    Diagnostic::error(
        Code::Syntax,
        "expected an expression",
        Span::new(file, 0, 0),
        "here",
    )
}

fn pratt() -> PrattParser<Rule> {
    PrattParser::new()
        .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
        .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
        .op(Op::prefix(Rule::neg))
        .op(Op::postfix(Rule::member))
}

struct Builder {
    file: FileId,
    pratt: PrattParser<Rule>,
    /// Operators seen in the expression being built (see [`MAX_OPERATORS`]).
    operators: std::cell::Cell<usize>,
}

/// Recursion depth guard lives in pest (its stack guard); the tree walk below recurses no
/// deeper than the parse did.
impl Builder {
    fn span(&self, pair: &Pair<Rule>) -> Span {
        let s = pair.as_span();
        Span::new(self.file, s.start(), s.end())
    }

    fn ident(&self, pair: Pair<Rule>) -> Ident {
        Ident {
            name: pair.as_str().to_string(),
            span: self.span(&pair),
        }
    }

    fn item(&self, pair: Pair<Rule>) -> Result<Item, Diagnostic> {
        self.operators.set(0);
        let rule = pair.as_rule();
        let span = self.span(&pair);
        let mut inner = pair.into_inner().filter(|p| !is_keyword_rule(p.as_rule()));
        let mut next = || inner.next().ok_or_else(|| internal(span));
        Ok(match rule {
            Rule::use_item => {
                let path = next()?;
                Item::Use {
                    path: path.as_str().to_string(),
                    span: self.span(&path),
                }
            }
            Rule::let_item => {
                let name = self.ident(next()?);
                Item::Let {
                    name,
                    value: self.expr(next()?)?,
                }
            }
            Rule::scan_item => {
                let name = self.ident(next()?);
                let mut part = next()?;
                let mut params = None;
                if part.as_rule() == Rule::params {
                    params = Some(self.params(part)?);
                    part = next()?;
                }
                Item::Scan {
                    name,
                    params,
                    value: self.expr(part)?,
                }
            }
            Rule::material_item => {
                let name = self.ident(next()?);
                let mut part = next()?;
                let mut base = None;
                if part.as_rule() == Rule::material_base {
                    let dotted = part.into_inner().next().ok_or_else(|| internal(span))?;
                    base = Some(self.ident(dotted));
                    part = next()?;
                }
                Item::Material {
                    name,
                    base,
                    body: self.block(part)?,
                }
            }
            Rule::scene_item => {
                let name = self.ident(next()?);
                Item::Scene {
                    name,
                    body: self.block(next()?)?,
                }
            }
            _ => return Err(internal(span)),
        })
    }

    fn params(&self, pair: Pair<Rule>) -> Result<Vec<Param>, Diagnostic> {
        let mut out = Vec::new();
        for param in pair.into_inner() {
            let span = self.span(&param);
            let mut inner = param.into_inner();
            let name = self.ident(inner.next().ok_or_else(|| internal(span))?);
            let default = match inner.next() {
                Some(e) => Some(self.expr(e)?),
                None => None,
            };
            out.push(Param { name, default });
        }
        Ok(out)
    }

    fn block(&self, pair: Pair<Rule>) -> Result<Block, Diagnostic> {
        let span = self.span(&pair);
        let mut entries = Vec::new();
        for entry in pair.into_inner() {
            self.operators.set(0);
            let entry_span = self.span(&entry);
            match entry.as_rule() {
                Rule::assign => {
                    let mut inner = entry.into_inner();
                    let key = self.ident(inner.next().ok_or_else(|| internal(entry_span))?);
                    let value = self.expr(inner.next().ok_or_else(|| internal(entry_span))?)?;
                    let source = match inner.next() {
                        Some(note) => {
                            let string = note
                                .into_inner()
                                .find(|p| p.as_rule() == Rule::string)
                                .ok_or_else(|| internal(entry_span))?;
                            Some((unescape(string.as_str()), self.span(&string)))
                        }
                        None => None,
                    };
                    entries.push(Entry::Assign { key, value, source });
                }
                Rule::sub_block => {
                    let parts: Vec<Pair<Rule>> = entry.into_inner().collect();
                    let (key, label, body) = match parts.len() {
                        2 => (
                            self.ident(parts[0].clone()),
                            None,
                            self.block(parts[1].clone())?,
                        ),
                        3 => (
                            self.ident(parts[0].clone()),
                            Some(self.ident(parts[1].clone())),
                            self.block(parts[2].clone())?,
                        ),
                        _ => return Err(internal(entry_span)),
                    };
                    entries.push(Entry::Block { key, label, body });
                }
                Rule::bare_entry => {
                    let expr = entry
                        .into_inner()
                        .next()
                        .ok_or_else(|| internal(entry_span))?;
                    entries.push(Entry::Bare(self.expr(expr)?));
                }
                _ => return Err(internal(entry_span)),
            }
        }
        Ok(Block { entries, span })
    }

    fn expr(&self, pair: Pair<Rule>) -> Result<Expr, Diagnostic> {
        let n_operators = pair
            .clone()
            .into_inner()
            .filter(|p| {
                matches!(
                    p.as_rule(),
                    Rule::add | Rule::sub | Rule::mul | Rule::div | Rule::neg | Rule::member
                )
            })
            .count();
        self.operators.set(self.operators.get() + n_operators);
        if self.operators.get() > MAX_OPERATORS {
            return Err(Diagnostic::error(
                Code::Syntax,
                format!("expression has more than {MAX_OPERATORS} operators"),
                self.span(&pair),
                "too long",
            )
            .with_help("split it into several `let`s"));
        }
        self.pratt
            .map_primary(|primary| self.primary(primary))
            .map_prefix(|op, operand| {
                let operand = operand?;
                let span = self.span(&op).to(operand.span);
                Ok(Expr {
                    kind: ExprKind::Neg(Box::new(operand)),
                    span,
                })
            })
            .map_postfix(|operand, op| {
                let operand = operand?;
                let span = operand.span.to(self.span(&op));
                let member_pair = op.into_inner().next().ok_or_else(|| internal(span))?;
                let member = self.ident(member_pair);
                Ok(Expr {
                    kind: ExprKind::Member {
                        base: Box::new(operand),
                        member,
                    },
                    span,
                })
            })
            .map_infix(|left, op, right| {
                let (left, right) = (left?, right?);
                let op = match op.as_rule() {
                    Rule::add => BinaryOp::Add,
                    Rule::sub => BinaryOp::Sub,
                    Rule::mul => BinaryOp::Mul,
                    _ => BinaryOp::Div,
                };
                let span = left.span.to(right.span);
                Ok(Expr {
                    kind: ExprKind::Binary {
                        op,
                        left: Box::new(left),
                        right: Box::new(right),
                    },
                    span,
                })
            })
            .parse(pair.into_inner())
    }

    fn primary(&self, pair: Pair<Rule>) -> Result<Expr, Diagnostic> {
        let span = self.span(&pair);
        let kind = match pair.as_rule() {
            Rule::quantity => {
                let mut inner = pair.into_inner();
                let number = inner.next().ok_or_else(|| internal(span))?;
                let text = number.as_str().to_string();
                let value: f64 = text.parse().map_err(|_| {
                    Diagnostic::error(
                        Code::InvalidNumber,
                        "invalid number",
                        self.span(&number),
                        "not a number",
                    )
                })?;
                if !value.is_finite() {
                    return Err(Diagnostic::error(
                        Code::InvalidNumber,
                        "number too large",
                        self.span(&number),
                        "outside the range of a 64-bit float",
                    ));
                }
                if let Some(problem) = underflow(value, &text) {
                    return Err(Diagnostic::error(
                        Code::InvalidNumber,
                        "number too small",
                        self.span(&number),
                        problem,
                    )
                    .with_help("write the number with a unit that suits it (`1 nm`, not `1e-9 mm`) or as 0"));
                }
                let unit = match inner.next() {
                    Some(unit) => Some(self.unit(unit)?),
                    None => None,
                };
                ExprKind::Number { value, text, unit }
            }
            Rule::string => ExprKind::Str(unescape(pair.as_str())),
            Rule::ident => ExprKind::Name(pair.as_str().to_string()),
            Rule::expr => return self.expr(pair),
            Rule::paren => {
                let mut items = Vec::new();
                for p in pair.into_inner() {
                    items.push(self.expr(p)?);
                }
                if items.len() == 1 {
                    // A parenthesised expression keeps the span of its parentheses.
                    let mut only = items.remove(0);
                    only.span = span;
                    return Ok(only);
                }
                ExprKind::Tuple(items)
            }
            Rule::list => {
                let mut items = Vec::new();
                for p in pair.into_inner() {
                    items.push(self.expr(p)?);
                }
                ExprKind::List(items)
            }
            Rule::table => {
                let mut rows = Vec::new();
                for row in pair.into_inner().filter(|p| p.as_rule() == Rule::table_row) {
                    let row_span = self.span(&row);
                    let mut inner = row.into_inner();
                    let key = self.expr(inner.next().ok_or_else(|| internal(row_span))?)?;
                    let value = self.expr(inner.next().ok_or_else(|| internal(row_span))?)?;
                    rows.push((key, value));
                }
                ExprKind::Table(rows)
            }
            Rule::call => {
                let mut inner = pair.into_inner();
                let name = self.ident(inner.next().ok_or_else(|| internal(span))?);
                let mut args = Vec::new();
                for arg in inner {
                    if arg.as_rule() == Rule::named_arg {
                        let arg_span = self.span(&arg);
                        let mut parts = arg.into_inner();
                        let arg_name = self.ident(parts.next().ok_or_else(|| internal(arg_span))?);
                        let value = self.expr(parts.next().ok_or_else(|| internal(arg_span))?)?;
                        args.push(Arg {
                            name: Some(arg_name),
                            value,
                        });
                    } else {
                        args.push(Arg {
                            name: None,
                            value: self.expr(arg)?,
                        });
                    }
                }
                ExprKind::Call { name, args }
            }
            _ => return Err(internal(span)),
        };
        Ok(Expr { kind, span })
    }

    fn unit(&self, pair: Pair<Rule>) -> Result<UnitExpr, Diagnostic> {
        let span = self.span(&pair);
        let mut numerator = Vec::new();
        let mut denominator = Vec::new();
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::unit_one => {}
                Rule::unit_num => {
                    for f in part.into_inner() {
                        numerator.push(self.unit_factor(f)?);
                    }
                }
                Rule::unit_den => {
                    for f in part.into_inner() {
                        denominator.push(self.unit_factor(f)?);
                    }
                }
                _ => return Err(internal(span)),
            }
        }
        Ok(UnitExpr {
            numerator,
            denominator,
            span,
        })
    }

    fn unit_factor(&self, pair: Pair<Rule>) -> Result<UnitFactor, Diagnostic> {
        let span = self.span(&pair);
        let mut inner = pair.into_inner();
        let name = inner.next().ok_or_else(|| internal(span))?;
        let power = match inner.next() {
            Some(p) => p.as_str().parse::<i8>().map_err(|_| {
                Diagnostic::error(
                    Code::InvalidNumber,
                    "unit power out of range",
                    self.span(&p),
                    "too large",
                )
            })?,
            None => 1,
        };
        Ok(UnitFactor {
            name: name.as_str().to_string(),
            power,
            span,
        })
    }
}

/// Why a nonzero number as written cannot be used: it underflows to zero or to a subnormal
/// float (`1e-400` read as 0 silently, `1e-313` with 15 fewer significant digits).
pub(crate) fn underflow(value: f64, text: &str) -> Option<String> {
    let mantissa = text.split(['e', 'E']).next().unwrap_or("");
    let nonzero = mantissa.chars().any(|c| c.is_ascii_digit() && c != '0');
    if nonzero && value == 0.0 {
        Some("below the smallest 64-bit float: it would be read as 0".into())
    } else if value != 0.0 && value.abs() < f64::MIN_POSITIVE {
        Some("below the smallest normal 64-bit float (2.2e-308): it would lose its digits".into())
    } else {
        None
    }
}

/// The spellings of a number that is not finite, which the grammar reads as a name.
pub(crate) fn is_not_finite_word(word: &str) -> bool {
    matches!(
        word.to_ascii_lowercase().as_str(),
        "nan" | "inf" | "infinity"
    )
}

fn is_keyword_rule(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::kw_use
            | Rule::kw_let
            | Rule::kw_material
            | Rule::kw_scan
            | Rule::kw_scene
            | Rule::kw_source
            | Rule::kw_table
    )
}

/// A tree shape the grammar cannot produce; reported rather than panicking.
fn internal(span: Span) -> Diagnostic {
    Diagnostic::error(
        Code::Syntax,
        "unexpected syntax tree shape (a bug in hotm)",
        span,
        "here",
    )
}

/// Remove the quotes and resolve `\"` and `\\` (other escapes are kept as written).
fn unescape(quoted: &str) -> String {
    let inner = quoted
        .strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .unwrap_or(quoted);
    let mut out = String::with_capacity(inner.len());
    let mut chars = inner.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            match chars.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some(other) => out.push(other),
                None => out.push('\\'),
            }
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_ok(text: &str) -> File {
        match parse(FileId(0), text) {
            Ok(f) => f,
            Err(d) => panic!("parse failed: {} at {:?}", d.message, d.primary),
        }
    }

    #[test]
    fn units_stop_before_the_next_entry() {
        let file = parse_ok(
            "scene s { resolution { finest = 10 um  coarsest = 320 um refine_within = 1 mm } }",
        );
        let Item::Scene { body, .. } = &file.items[0] else {
            panic!("not a scene")
        };
        let Entry::Block { body, .. } = &body.entries[0] else {
            panic!("not a block")
        };
        assert_eq!(body.entries.len(), 3);
    }

    #[test]
    fn compound_units_parse() {
        for text in [
            "20 W/(m K)",
            "8440 kg/m^3",
            "1.2e-5 1/K",
            "7e-3 Pa s",
            "10 W/(m^2 K)",
            "0.4 m/s",
            "1290 degC",
            "5 m^-1",
            "85 µm",
            "3 %",
        ] {
            let expr =
                parse_expr(FileId(0), text).unwrap_or_else(|d| panic!("{text}: {}", d.message));
            assert!(
                matches!(expr.kind, ExprKind::Number { unit: Some(_), .. }),
                "{text}"
            );
        }
    }

    #[test]
    fn source_notes_and_tables() {
        let file = parse_ok(
            "material m { solid { conductivity = table { 293 K: 9.8 W/(m K), 1255 K: 25.2 W/(m K) } source \"x\" poisson = 0.28 } }",
        );
        let Item::Material { body, .. } = &file.items[0] else {
            panic!()
        };
        let Entry::Block { body, .. } = &body.entries[0] else {
            panic!()
        };
        assert_eq!(body.entries.len(), 2);
        let Entry::Assign { source, value, .. } = &body.entries[0] else {
            panic!()
        };
        assert_eq!(source.as_ref().map(|s| s.0.as_str()), Some("x"));
        assert!(matches!(&value.kind, ExprKind::Table(rows) if rows.len() == 2));
    }

    #[test]
    fn precedence_and_members() {
        let e = parse_expr(FileId(0), "scan_end + 2 * 0.5 ms - in625.solidus")
            .unwrap_or_else(|d| panic!("{}", d.message));
        let ExprKind::Binary {
            op: BinaryOp::Sub,
            left,
            right,
        } = e.kind
        else {
            panic!()
        };
        assert!(matches!(right.kind, ExprKind::Member { .. }));
        assert!(matches!(
            left.kind,
            ExprKind::Binary {
                op: BinaryOp::Add,
                ..
            }
        ));
    }

    #[test]
    fn syntax_errors_point_at_the_token() {
        let text = "let a = 5 mm\nlet = 3";
        let d = parse(FileId(0), text)
            .err()
            .map(|d| d.primary.map(|p| (p.span.start, p.span.end)));
        assert_eq!(d, Some(Some((17, 18))));
    }
}
