//! Checks of a scan: moves with positive speeds and non-negative powers and dwells, hatchings
//! with a positive spacing over a region with area (a polygon that crosses itself is named as
//! such, with the crossing), and the warning for a scan that leaves the domain.

use super::{fmt, non_negative, positive};
use crate::diagnostic::{Code, Diagnostic, Span};
use crate::lang::recipe::*;
use crate::scan::Region;

pub(super) fn check_scan(scan: &ScanValue, out: &mut Vec<Diagnostic>) {
    if !matches!(scan, ScanValue::Sequence(..)) {
        super::magnitudes::scan(scan, out);
    }
    match scan {
        ScanValue::Path { moves, span, .. } => {
            if moves.is_empty() {
                out.push(Diagnostic::error(
                    Code::EmptyRegion,
                    "the path has no moves",
                    *span,
                    "empty path",
                ));
            }
            for m in moves {
                match m {
                    MoveValue::Line {
                        speed_m_per_s,
                        power_w,
                        ..
                    } => {
                        positive(Some(*speed_m_per_s), "the speed", out);
                        non_negative(*power_w, "the power", out);
                    }
                    MoveValue::Jump { speed_m_per_s, .. } => {
                        positive(Some(*speed_m_per_s), "the jump speed", out)
                    }
                    MoveValue::Dwell {
                        duration_s,
                        power_w,
                    } => {
                        non_negative(Some(*duration_s), "the dwell time", out);
                        non_negative(*power_w, "the power", out);
                    }
                }
            }
        }
        ScanValue::Hatch(h) => {
            if h.hatch_m.value <= 0.0 {
                out.push(
                    Diagnostic::error(
                        Code::HatchSpacing,
                        "hatch spacing must be positive",
                        h.hatch_m.span,
                        format!("{} m", fmt(h.hatch_m.value)),
                    )
                    .with_help("the hatch is the distance between neighbouring lines, typically 50 um to 150 um"),
                );
            }
            positive(Some(h.speed_m_per_s), "the speed", out);
            non_negative(h.power_w, "the power", out);
            positive(h.jump_speed_m_per_s, "the jump speed", out);

            for size in &h.sizes {
                positive(Some(*size), "the stripe or island size", out);
            }
            let crossing = match &h.region.value {
                Region::Polygon { vertices_m } => crate::scan::self_crossing(vertices_m),
                Region::Rect { .. } => None,
            };
            if let Some((i, j, at)) = crossing {
                // Checked before the area: a bow tie's signed areas cancel to zero.
                let mm = |x: f64| (x * 1e6).round() / 1e3;
                out.push(
                    Diagnostic::error(
                        Code::EmptyRegion,
                        "the scan region's polygon crosses itself",
                        h.region.span,
                        format!(
                            "edges {} and {} cross at ({} mm, {} mm)",
                            i + 1,
                            j + 1,
                            mm(at[0]),
                            mm(at[1])
                        ),
                    )
                    .with_help("list the vertices in order around the outline (edge k runs from vertex k to vertex k + 1), so that no two edges cross"),
                );
            } else if let Some(reason) = empty_region(&h.region.value) {
                out.push(
                    Diagnostic::error(
                        Code::EmptyRegion,
                        "scan region is empty",
                        h.region.span,
                        reason,
                    )
                    .with_help(
                        "give the region a positive width and height, e.g. `rect(5 mm, 5 mm)`",
                    ),
                );
            }
        }
        // Segments from an event file were checked by the file reader.
        ScanValue::Segments(..) => {}
        ScanValue::Sequence(parts, span) => {
            if parts.is_empty() {
                out.push(Diagnostic::error(
                    Code::EmptyRegion,
                    "the sequence has no scans",
                    *span,
                    "empty sequence",
                ));
            }
            for p in parts {
                check_scan(p, out);
            }
        }
    }
}

/// A scene's hatching of several layers scans them all on the same body: warn once per
/// hatching (scenes only, so a library of multi-layer scans is quiet until one is used).
pub(super) fn warn_layers(scan: &ScanValue, out: &mut Vec<Diagnostic>) {
    match scan {
        ScanValue::Hatch(h) if h.layers > 1 => out.push(
            Diagnostic::warning(
                Code::LayersAddNoMaterial,
                format!(
                    "{} layers are scanned, but no material is added between them",
                    h.layers
                ),
                h.span,
                "a hatching of several layers",
            )
            .with_help("hotm has no powder model yet: every layer is scanned on the same body (the beam heats its top face), so this is repeated scanning of one surface, not a build"),
        ),
        ScanValue::Sequence(parts, _) => {
            for p in parts {
                warn_layers(p, out);
            }
        }
        _ => {}
    }
}

/// Why a region has no area, if it has none.
fn empty_region(region: &Region) -> Option<String> {
    match region {
        Region::Rect { size_m, .. } => (size_m[0] <= 0.0 || size_m[1] <= 0.0)
            .then(|| format!("{} m by {} m", fmt(size_m[0]), fmt(size_m[1]))),
        Region::Polygon { vertices_m } => {
            if vertices_m.len() < 3 {
                return Some(format!("{} vertices", vertices_m.len()));
            }
            let mut area2 = 0.0;
            for i in 0..vertices_m.len() {
                let a = vertices_m[i];
                let b = vertices_m[(i + 1) % vertices_m.len()];
                area2 += a[0] * b[1] - b[0] * a[1];
            }
            (area2.abs() <= 0.0).then(|| "zero area".to_string())
        }
    }
}

/// Warn once when the scan's points or region leave the top face of the domain.
pub(super) fn check_scan_in_domain(scan: &ScanValue, d: &DomainValue, out: &mut Vec<Diagnostic>) {
    let mut points: Vec<([f64; 3], Span)> = Vec::new();
    collect_points(scan, &mut points);
    // With symmetry the scene is mirrored: a path at y < 0 lies in the mirrored half.
    let y_min = if d.symmetric_about_y0.is_some() {
        -d.max_m[1]
    } else {
        d.min_m[1]
    };
    let tolerance = 1e-12;
    for (p, span) in points {
        let inside = p[0] >= d.min_m[0] - tolerance
            && p[0] <= d.max_m[0] + tolerance
            && p[1] >= y_min - tolerance
            && p[1] <= d.max_m[1] + tolerance
            && p[2] >= d.min_m[2] - tolerance
            && p[2] <= d.max_m[2] + tolerance;
        if !inside {
            out.push(
                Diagnostic::warning(
                    Code::ScanOutsideDomain,
                    "the scan leaves the domain",
                    span,
                    format!("reaches ({}, {}, {}) m", fmt(p[0]), fmt(p[1]), fmt(p[2])),
                )
                .with_label(d.shape_span, "domain")
                .with_help("the beam heats nothing outside the body; check the coordinates and their units"),
            );
            return;
        }
    }
}

fn collect_points(scan: &ScanValue, points: &mut Vec<([f64; 3], Span)>) {
    match scan {
        ScanValue::Path {
            start_m,
            start_span,
            moves,
            ..
        } => {
            points.push((*start_m, *start_span));
            for m in moves {
                match m {
                    MoveValue::Line { to_m, to_span, .. }
                    | MoveValue::Jump { to_m, to_span, .. } => points.push((*to_m, *to_span)),
                    MoveValue::Dwell { .. } => {}
                }
            }
        }
        ScanValue::Hatch(h) => {
            let z = h.z0_m + h.layer_thickness_m * f64::from(h.layers.saturating_sub(1));
            let _ = z;
            match &h.region.value {
                Region::Rect { center_m, size_m } => {
                    for (sx, sy) in [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)] {
                        points.push((
                            [
                                center_m[0] + sx * size_m[0],
                                center_m[1] + sy * size_m[1],
                                h.z0_m,
                            ],
                            h.region.span,
                        ));
                    }
                }
                Region::Polygon { vertices_m } => {
                    for v in vertices_m {
                        points.push(([v[0], v[1], h.z0_m], h.region.span));
                    }
                }
            }
        }
        ScanValue::Sequence(parts, _) => {
            for p in parts {
                collect_points(p, points);
            }
        }
        ScanValue::Segments(segments, span) => {
            for s in segments {
                points.push((s.from, *span));
                points.push((s.to, *span));
            }
        }
    }
}
