//! Vector scans written point by point: `track`, `polyline`, `path` with its moves (`line`,
//! `jump`, `dwell`), and `sequence` of scans.

use super::calls::Call;
use super::Lowerer;
use crate::diagnostic::span::Span;
use crate::diagnostic::{Code, Diagnostic};
use crate::lang::recipe::{MoveValue, ScanValue};
use crate::lang::value::Value;

/// `track(from, to, speed, power?)`: one laser-on line.
pub(super) fn track(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let from = l.point_argument(call, "from").value();
    let to = l.point_argument(call, "to").value();
    let speed = l.quantity_argument(call, "speed").value();
    let power = l.quantity_argument(call, "power").optional();
    let (from, to, speed, power) = (from?, to?, speed?, power?);
    Some(Value::Scan(ScanValue::Path {
        start_m: from.value,
        start_span: from.span,
        moves: vec![MoveValue::Line {
            to_m: to.value,
            to_span: to.span,
            speed_m_per_s: speed,
            power_w: power,
        }],
        span: call.span,
    }))
}

/// `polyline(points, speed, power?)`: laser-on lines through two or more points.
pub(super) fn polyline(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let points = l.list_argument(call, "points").value();
    let speed = l.quantity_argument(call, "speed").value();
    let power = l.quantity_argument(call, "power").optional();
    let points = points?;
    let list_span = points.span;
    let point_spans: Vec<Span> = points.value.iter().map(|p| p.span).collect();
    let mut coords = Vec::new();
    for p in points.value {
        coords.push(l.want_point(call.scope, Some(p)));
    }
    let (speed, power) = (speed?, power?);
    let coords: Option<Vec<[f64; 3]>> = coords.into_iter().collect();
    let coords = coords?;
    if coords.len() < 2 {
        l.error(Diagnostic::error(
            Code::OutOfRange,
            "a polyline needs at least two points",
            list_span,
            format!("{} point(s)", coords.len()),
        ));
        return None;
    }
    let moves = coords[1..]
        .iter()
        .zip(&point_spans[1..])
        .map(|(&to, &to_span)| MoveValue::Line {
            to_m: to,
            to_span,
            speed_m_per_s: speed,
            power_w: power,
        })
        .collect();
    Some(Value::Scan(ScanValue::Path {
        start_m: coords[0],
        start_span: point_spans[0],
        moves,
        span: call.span,
    }))
}

/// `path(moves, start)`: the moves in order from `start`.
pub(super) fn path(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let moves = l.list_argument(call, "moves").value();
    let start = l.point_argument(call, "start").value();
    let moves = moves?;
    let mut out = Vec::new();
    let mut ok = true;
    for m in moves.value {
        match m.value {
            Value::Move(mv) => out.push(mv),
            other => {
                let kind = other.kind();
                l.error(
                    Diagnostic::error(Code::TypeMismatch, format!("expected a path move, found {kind}"), m.span, format!("this is {kind}"))
                        .with_help("a path move is `line(to = P, speed = V)`, `jump(to = P, speed = V)` or `dwell(time = T)`"),
                );
                ok = false;
            }
        }
    }
    let start = start?;
    if !ok {
        return None;
    }
    Some(Value::Scan(ScanValue::Path {
        start_m: start.value,
        start_span: start.span,
        moves: out,
        span: call.span,
    }))
}

/// `line(to, speed, power?)`: a laser-on move.
pub(super) fn line(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let to = l.point_argument(call, "to").value();
    let speed = l.quantity_argument(call, "speed").value();
    let power = l.quantity_argument(call, "power").optional();
    let to = to?;
    Some(Value::Move(MoveValue::Line {
        to_m: to.value,
        to_span: to.span,
        speed_m_per_s: speed?,
        power_w: power?,
    }))
}

/// `jump(to, speed)`: a laser-off move.
pub(super) fn jump(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let to = l.point_argument(call, "to").value();
    let speed = l.quantity_argument(call, "speed").value();
    let to = to?;
    Some(Value::Move(MoveValue::Jump {
        to_m: to.value,
        to_span: to.span,
        speed_m_per_s: speed?,
    }))
}

/// `dwell(time, power?)`: stay in place.
pub(super) fn dwell(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let time = l.quantity_argument(call, "time").value();
    let power = l.quantity_argument(call, "power").optional();
    Some(Value::Move(MoveValue::Dwell {
        duration_s: time?,
        power_w: power?,
    }))
}

/// `sequence(scans)`: the scans one after the other.
pub(super) fn sequence(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let scans = l.list_argument(call, "scans").value()?;
    let mut out = Vec::new();
    let mut ok = true;
    for s in scans.value {
        match l.want_scan(Some(s)) {
            Some(s) => out.push(s),
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    Some(Value::Scan(ScanValue::Sequence(out, call.span)))
}
