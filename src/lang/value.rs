//! Values of evaluated expressions, and the arithmetic on them (unit-checked).

// Diagnostics are large but rare; boxing every `Err` would add noise to every caller.
#![allow(clippy::result_large_err)]

use super::recipe::{MoveValue, ScanValue};
use super::units::{Dim, Quantity};
use crate::diagnostic::span::Span;
use crate::diagnostic::{Code, Diagnostic};
use crate::scan::Region;

/// An evaluated value with the span of the text that produced it, and (for names) the span
/// of the definition it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct SpannedValue {
    pub value: Value,
    pub span: Span,
    pub origin: Option<Span>,
}

impl SpannedValue {
    pub fn new(value: Value, span: Span) -> Self {
        SpannedValue {
            value,
            span,
            origin: None,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Quantity(Quantity),
    Str(String),
    /// A bare word that is no name in scope: an option such as `gaussian`, or a typo.
    Word(String),
    Tuple(Vec<SpannedValue>),
    List(Vec<SpannedValue>),
    Table(Vec<(SpannedValue, SpannedValue)>),
    /// A reference to a material by name.
    Material(String),
    Scan(ScanValue),
    Region(Region),
    /// `box(...)`: corners in metres.
    Box {
        min_m: [f64; 3],
        max_m: [f64; 3],
    },
    Move(MoveValue),
}

impl Value {
    /// What kind of value this is, for messages ("a string", "a list").
    pub fn kind(&self) -> String {
        match self {
            Value::Quantity(q) => q.dim.describe(),
            Value::Str(_) => "a string".into(),
            Value::Word(w) => format!("the word `{w}`"),
            Value::Tuple(_) => "a tuple".into(),
            Value::List(_) => "a list".into(),
            Value::Table(_) => "a table".into(),
            Value::Material(_) => "a material".into(),
            Value::Scan(_) => "a scan".into(),
            Value::Region(_) => "a region".into(),
            Value::Box { .. } => "a box".into(),
            Value::Move(_) => "a path move".into(),
        }
    }
}

/// Apply a binary operator to two quantities, checking dimensions.
pub fn binary(
    op: super::syntax::BinaryOp,
    left: &SpannedValue,
    right: &SpannedValue,
    span: Span,
) -> Result<Value, Diagnostic> {
    use super::syntax::BinaryOp;
    let (a, b) = match (&left.value, &right.value) {
        (Value::Quantity(a), Value::Quantity(b)) => (*a, *b),
        (Value::Quantity(_), other) => return Err(not_a_number(right, other, op)),
        (other, _) => return Err(not_a_number(left, other, op)),
    };
    let result = match op {
        BinaryOp::Add | BinaryOp::Sub => {
            if a.dim != b.dim {
                let verb = if op == BinaryOp::Add {
                    "add"
                } else {
                    "subtract"
                };
                return Err(Diagnostic::error(
                    Code::UnitMismatch,
                    format!(
                        "cannot {verb} {} and {}",
                        a.dim.describe(),
                        b.dim.describe()
                    ),
                    right.span,
                    format!("this is {}", b.dim.describe()),
                )
                .with_label(left.span, format!("this is {}", a.dim.describe()))
                .with_help("both sides of `+` and `-` need the same dimension"));
            }
            let v = if op == BinaryOp::Add {
                a.value + b.value
            } else {
                a.value - b.value
            };
            Quantity::new(v, a.dim)
        }
        BinaryOp::Mul => Quantity::new(a.value * b.value, a.dim.times(b.dim)),
        BinaryOp::Div => {
            if b.value == 0.0 {
                return Err(Diagnostic::error(
                    Code::BadArithmetic,
                    "division by zero",
                    right.span,
                    "this is zero",
                ));
            }
            Quantity::new(a.value / b.value, a.dim.per(b.dim))
        }
    };
    if !result.value.is_finite() {
        return Err(Diagnostic::error(
            Code::BadArithmetic,
            "result is not a finite number",
            span,
            "overflows",
        ));
    }
    Ok(Value::Quantity(result))
}

fn not_a_number(sv: &SpannedValue, value: &Value, op: super::syntax::BinaryOp) -> Diagnostic {
    if let Value::Word(w) = value {
        return Diagnostic::error(
            Code::UnknownName,
            format!("unknown name `{w}`"),
            sv.span,
            "not defined",
        );
    }
    Diagnostic::error(
        Code::TypeMismatch,
        format!("`{}` needs numbers, found {}", op.symbol(), value.kind()),
        sv.span,
        format!("this is {}", value.kind()),
    )
}

/// The SI value of a number with a unit as written.
pub fn quantity_of(
    value: f64,
    unit: Option<&super::syntax::UnitExpr>,
    number_span: Span,
) -> Result<Quantity, Diagnostic> {
    use super::units::{all_unit_names, case_variants, lookup, unit_hint};
    let Some(unit) = unit else {
        return Ok(Quantity::number(value));
    };
    let n_factors = unit.numerator.len() + unit.denominator.len();
    let mut decimal_exponent: i32 = 0;
    let mut other_factors = 1.0;
    let mut dim = Dim::NONE;
    for (factors, sign) in [(&unit.numerator, 1i8), (&unit.denominator, -1i8)] {
        for factor in factors {
            let Some(info) = lookup(&factor.name) else {
                let names = all_unit_names();
                let suggestion =
                    crate::diagnostic::did_you_mean(&factor.name, names.iter().map(String::as_str));
                let variants: Vec<String> = case_variants(&factor.name)
                    .into_iter()
                    .map(|(name, meaning)| format!("`{name}` ({meaning})"))
                    .collect();
                let help = unit_hint(&factor.name)
                    .map(str::to_string)
                    .or_else(|| {
                        (!variants.is_empty()).then(|| {
                            format!(
                                "units are case-sensitive: did you mean {}?",
                                variants.join(" or ")
                            )
                        })
                    })
                    .or_else(|| suggestion.map(|s| format!("did you mean `{s}`?")));
                let d = Diagnostic::error(
                    Code::UnknownUnit,
                    format!("unknown unit `{}`", factor.name),
                    Span::new(
                        factor.span.file,
                        factor.span.start,
                        factor.span.start + factor.name.len(),
                    ),
                    "not a unit",
                );
                return Err(d.with_maybe_help(help));
            };
            if info.is_celsius {
                if n_factors != 1 || factor.power != 1 || sign != 1 {
                    return Err(Diagnostic::error(
                        Code::TemperatureUnit,
                        "`degC` cannot be part of a compound unit",
                        factor.span,
                        "absolute temperature",
                    )
                    .with_help("`degC` is an absolute temperature; use `K` in compound units, e.g. `W/(m K)`"));
                }
                let _ = number_span;
                return Ok(Quantity::new(value + 273.15, Dim::TEMPERATURE));
            }
            let power = factor.power.saturating_mul(sign);
            let exponent = info.scale.log10().round();
            if (10f64.powf(exponent) - info.scale).abs() <= 1e-12 * info.scale {
                decimal_exponent += exponent as i32 * i32::from(power);
            } else {
                other_factors *= info.scale.powi(i32::from(power));
            }
            dim = dim.times(info.dim.pow(power));
        }
    }
    // Powers of ten are applied last, as one exact multiplication or division
    // (100 um = 100 / 1e6 m exactly; 8 g/cm^3 = 8 * 1e3 kg/m^3 exactly), where chained
    // products of 1e-6 and friends would round (100 * 1e-6 = 9.999999999999999e-5).
    let mut si = value * other_factors;
    if decimal_exponent >= 0 {
        si *= 10f64.powi(decimal_exponent);
    } else {
        si /= 10f64.powi(-decimal_exponent);
    }
    if !si.is_finite() {
        return Err(Diagnostic::error(
            Code::InvalidNumber,
            "number too large",
            number_span,
            "overflows in SI units",
        ));
    }
    if value != 0.0 && (si == 0.0 || si.abs() < f64::MIN_POSITIVE) {
        return Err(Diagnostic::error(
            Code::InvalidNumber,
            "number too small",
            number_span,
            "underflows in SI units",
        )
        .with_help("below 2.2e-308 in SI units a number loses its digits or becomes 0: check the unit and the exponent"));
    }
    Ok(Quantity::new(si, dim))
}
