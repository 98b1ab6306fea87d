//! Regions to hatch (`rect`, `polygon`) and the domain's shape (`box`).

use super::calls::Call;
use super::Lowerer;
use crate::diagnostic::{Code, Diagnostic};
use crate::lang::value::Value;
use crate::scan::Region;

/// `rect(width, height, center?)`.
pub(super) fn rect(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let w = l.quantity_argument(call, "width").value();
    let h = l.quantity_argument(call, "height").value();
    let center = l
        .point_argument(call, "center")
        .optional()
        .map(|c| c.map_or([0.0, 0.0], |p| [p.value[0], p.value[1]]));
    Some(Value::Region(Region::Rect {
        center_m: center?,
        size_m: [w?.value, h?.value],
    }))
}

/// `polygon(points)`: the vertices' x and y.
pub(super) fn polygon(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let points = l.list_argument(call, "points").value()?;
    let mut vertices = Vec::new();
    let mut ok = true;
    for p in points.value {
        match l.want_point(call.scope, Some(p)) {
            Some(p) => vertices.push([p[0], p[1]]),
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    Some(Value::Region(Region::Polygon {
        vertices_m: vertices,
    }))
}

/// `box(x, y, z)` (sizes: centred in x and y, top face at z = 0) or `box(min, max)`.
pub(super) fn box_shape(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    if call.has("min") || call.has("max") {
        l.report_if_missing(call, "min");
        let min = l.point_argument(call, "min").value();
        l.report_if_missing(call, "max");
        let max = l.point_argument(call, "max").value();
        if call.has("x") || call.has("y") || call.has("z") {
            l.error(
                Diagnostic::error(
                    Code::UnknownArgument,
                    "give either sizes or `min` and `max`, not both",
                    call.span,
                    "both given",
                )
                .with_help("`box(10 mm, 10 mm, 3.2 mm)` or `box(min = (..), max = (..))`"),
            );
            return None;
        }
        return Some(Value::Box {
            min_m: min?.value,
            max_m: max?.value,
        });
    }
    l.report_if_missing(call, "x");
    let x = l.quantity_argument(call, "x").value();
    l.report_if_missing(call, "y");
    let y = l.quantity_argument(call, "y").value();
    l.report_if_missing(call, "z");
    let z = l.quantity_argument(call, "z").value();
    let (x, y, z) = (x?, y?, z?);
    for size in [x, y, z] {
        if size.value <= 0.0 {
            l.error(Diagnostic::error(
                Code::NonPositive,
                "box size must be positive",
                size.span,
                "not positive",
            ));
            return None;
        }
    }
    Some(Value::Box {
        min_m: [-x.value / 2.0, -y.value / 2.0, -z.value],
        max_m: [x.value / 2.0, y.value / 2.0, 0.0],
    })
}
