//! The bounds of `plan::bounds` on every value of a recipe, at the value: a coordinate beyond
//! 1 km, a spacing below an atom, a duration beyond a day, a temperature beyond 1e6 K, a power
//! beyond 1 MW or a speed beyond 1 km/s is a slip of a unit or an exponent (`coarsest = 1e308
//! m` hung `hotm check`, `until = 1e300 s` hung `hotm run`). Signs are the other checks' job
//! (`positive`, `non_negative`): this one reports only what they pass.

use crate::diagnostic::{Code, Diagnostic, Span};
use crate::lang::recipe::*;
use crate::plan::bounds::{
    coordinate_problem, power_problem, size_problem, speed_problem, temperature_problem,
    time_problem,
};
use crate::scan::Region;

/// What a value is, for its bounds.
#[derive(Clone, Copy)]
enum Kind {
    /// A position: |x| at most 1 km.
    Coordinate,
    /// A positive length (spacing, radius, hatch, size): at least 1 angstrom, at most 1 km.
    Size,
    /// A time or duration: at most a day either side of zero.
    Time,
    Temperature,
    Power,
    Speed,
}

/// The problem with `value` of `kind`, in words, if any (a sign the other checks report is
/// no problem here).
fn problem(value: f64, kind: Kind) -> Option<String> {
    match kind {
        Kind::Coordinate => coordinate_problem(value),
        Kind::Size if value > 0.0 => size_problem(value),
        Kind::Time => time_problem(value.abs()),
        Kind::Temperature if value > 0.0 => temperature_problem(value),
        Kind::Power if value >= 0.0 => power_problem(value),
        Kind::Speed if value > 0.0 => speed_problem(value),
        _ => None,
    }
}

fn help(kind: Kind) -> &'static str {
    match kind {
        Kind::Coordinate | Kind::Size => {
            "lengths in a recipe are micrometres to metres: check the unit and the exponent"
        }
        Kind::Time => "check the unit and the exponent: a track lasts milliseconds, a build hours",
        Kind::Temperature => "check the unit and the exponent of the temperature",
        Kind::Power => "check the unit: `W`, `kW` (kilowatt), `MW` (megawatt)",
        Kind::Speed => "scan speeds are mm/s to m/s: check the unit and the exponent",
    }
}

fn report(value: f64, span: Span, what: &str, kind: Kind, out: &mut Vec<Diagnostic>) {
    if let Some(problem) = problem(value, kind) {
        out.push(
            Diagnostic::error(
                Code::OutOfRange,
                format!("{what} is out of range: {problem}"),
                span,
                "out of range",
            )
            .with_help(help(kind)),
        );
    }
}

fn value(v: Option<Spanned<f64>>, what: &str, kind: Kind, out: &mut Vec<Diagnostic>) {
    if let Some(v) = v {
        report(v.value, v.span, what, kind, out);
    }
}

/// The first out-of-range coordinate of a point, reported once.
fn point(p: &[f64], span: Span, what: &str, out: &mut Vec<Diagnostic>) {
    if let Some(&c) = p.iter().find(|c| problem(**c, Kind::Coordinate).is_some()) {
        report(c, span, what, Kind::Coordinate, out);
    }
}

/// Phase temperatures and table temperatures of a material.
pub(super) fn material(m: &Material, out: &mut Vec<Diagnostic>) {
    for (v, what) in [
        (m.solidus_k, "the solidus temperature"),
        (m.liquidus_k, "the liquidus temperature"),
        (m.boiling_k, "the boiling temperature"),
    ] {
        value(v, what, Kind::Temperature, out);
    }
    for phase in [&m.solid, &m.liquid, &m.gas].into_iter().flatten() {
        let properties = [
            &phase.density,
            &phase.conductivity,
            &phase.heat_capacity,
            &phase.expansion,
            &phase.young,
            &phase.poisson,
            &phase.viscosity,
            &phase.yield_stress,
            &phase.hardening,
        ];
        for p in properties.into_iter().flatten() {
            if let Some(t) = p
                .rows
                .iter()
                .filter_map(|(t, _)| *t)
                .find(|t| problem(t.value, Kind::Temperature).is_some())
            {
                report(
                    t.value,
                    t.span,
                    "a table temperature",
                    Kind::Temperature,
                    out,
                );
            }
        }
    }
}

/// Points, speeds, powers, durations and sizes of a scan.
pub(super) fn scan(s: &ScanValue, out: &mut Vec<Diagnostic>) {
    match s {
        ScanValue::Path {
            start_m,
            start_span,
            moves,
            ..
        } => {
            point(start_m, *start_span, "the start point", out);
            for m in moves {
                match m {
                    MoveValue::Line {
                        to_m,
                        to_span,
                        speed_m_per_s,
                        power_w,
                    } => {
                        point(to_m, *to_span, "the end point", out);
                        value(Some(*speed_m_per_s), "the speed", Kind::Speed, out);
                        value(*power_w, "the power", Kind::Power, out);
                    }
                    MoveValue::Jump {
                        to_m,
                        to_span,
                        speed_m_per_s,
                    } => {
                        point(to_m, *to_span, "the end point", out);
                        value(Some(*speed_m_per_s), "the jump speed", Kind::Speed, out);
                    }
                    MoveValue::Dwell {
                        duration_s,
                        power_w,
                    } => {
                        value(Some(*duration_s), "the dwell time", Kind::Time, out);
                        value(*power_w, "the power", Kind::Power, out);
                    }
                }
            }
        }
        ScanValue::Hatch(h) => {
            let region = &h.region;
            match &region.value {
                Region::Rect { center_m, size_m } => {
                    point(center_m, region.span, "the region's centre", out);
                    if let Some(&side) = size_m.iter().find(|&&x| problem(x, Kind::Size).is_some())
                    {
                        report(side, region.span, "the region's size", Kind::Size, out);
                    }
                }
                Region::Polygon { vertices_m } => {
                    let coordinates: Vec<f64> = vertices_m.iter().flatten().copied().collect();
                    point(&coordinates, region.span, "a polygon vertex", out);
                }
            }
            value(Some(h.hatch_m), "the hatch spacing", Kind::Size, out);
            value(Some(h.speed_m_per_s), "the speed", Kind::Speed, out);
            value(h.power_w, "the power", Kind::Power, out);
            value(h.jump_speed_m_per_s, "the jump speed", Kind::Speed, out);
            for size in &h.sizes {
                value(Some(*size), "the stripe or island size", Kind::Size, out);
            }
        }
        ScanValue::Sequence(parts, _) => {
            for p in parts {
                scan(p, out);
            }
        }
        // Event files are bounded by their reader (`scan::ornl`), with the line.
        ScanValue::Segments(..) => {}
    }
}

/// Whatever parts of a scene lowered (the scan is checked by [`scan`] with the other scans).
pub(super) fn scene(p: &super::SceneParts, out: &mut Vec<Diagnostic>) {
    if let Some(d) = p.domain {
        let corners: Vec<f64> = d.min_m.iter().chain(&d.max_m).copied().collect();
        point(&corners, d.shape_span, "a corner of the domain box", out);
        value(
            Some(d.temperature_k),
            "the initial temperature",
            Kind::Temperature,
            out,
        );
    }
    if let Some(r) = p.resolution {
        value(Some(r.finest_m), "the finest spacing", Kind::Size, out);
        value(Some(r.coarsest_m), "the coarsest spacing", Kind::Size, out);
        value(
            Some(r.refine_within_m),
            "the refined band width",
            Kind::Coordinate,
            out,
        );
    }
    if let Some(l) = p.laser {
        value(Some(l.power_w), "the laser power", Kind::Power, out);
        value(Some(l.radius_m), "the spot radius", Kind::Size, out);
    }
    for b in p.boundaries {
        value(
            b.ambient_k,
            "the ambient temperature",
            Kind::Temperature,
            out,
        );
        value(
            b.temperature_k,
            "the fixed temperature",
            Kind::Temperature,
            out,
        );
    }
    if let Some(u) = p.until {
        report(u.offset_s, u.span, "the end time", Kind::Time, out);
    }
    let s = p.step;
    for (v, what) in [
        (s.dt_s, "the time step"),
        (s.max_dt_s, "the largest time step"),
        (s.min_dt_s, "the smallest time step"),
    ] {
        value(v, what, Kind::Time, out);
    }
    value(
        s.max_dtemp_k,
        "the largest temperature change",
        Kind::Temperature,
        out,
    );
    for o in p.outputs {
        match &o.value {
            OutputValue::MeltPool { isotherm_k } => {
                value(*isotherm_k, "the isotherm", Kind::Temperature, out)
            }
            OutputValue::CoolingRate { from_k, to_k } => {
                value(Some(*from_k), "`from`", Kind::Temperature, out);
                value(Some(*to_k), "`to`", Kind::Temperature, out);
            }
            OutputValue::Probe {
                position_m, span, ..
            } => point(position_m, *span, "the probe position", out),
            OutputValue::Fields { every_s, .. } => {
                value(Some(*every_s), "the snapshot interval", Kind::Time, out)
            }
            _ => {}
        }
    }
}
