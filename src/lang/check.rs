//! Semantic checks on a lowered recipe: ordered phase temperatures, strictly increasing
//! table temperatures, positive physical values, fractions in [0, 1], non-empty scan regions
//! and positive hatch spacing; and warnings for legal but suspicious input (absorptivity above
//! 0.9, a spot larger than a quarter of the domain, finest spacing coarser than the spot, a
//! scan that leaves the domain); and mechanical outputs (`fields` displacement, stress,
//! pressure, young; `surface_height()`) refused when `physics { mechanics = off }`. Every
//! check reports; none stops the others. These checks point at the recipe text; the checks
//! every plan must pass (compiled or read from JSON) are `plan::validate`, which the compiler
//! runs on what it compiled.

use super::recipe::*;
use crate::diagnostic::{Code, Diagnostic, Span};
use crate::scan::Region;

/// Run every check on the recipe.
pub fn check(recipe: &Recipe) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for material in &recipe.materials {
        check_material(material, &mut out);
    }
    for (_, scan) in &recipe.scans {
        check_scan(scan, &mut out);
    }
    for scene in &recipe.scenes {
        check_scene(scene, &mut out);
    }
    out
}

fn positive(value: Option<Spanned<f64>>, what: &str, out: &mut Vec<Diagnostic>) {
    if let Some(v) = value {
        if v.value <= 0.0 {
            out.push(
                Diagnostic::error(
                    Code::NonPositive,
                    format!("{what} must be positive"),
                    v.span,
                    format!("{} is not positive", fmt(v.value)),
                )
                .with_help(format!("give {what} a value above zero")),
            );
        }
    }
}

fn non_negative(value: Option<Spanned<f64>>, what: &str, out: &mut Vec<Diagnostic>) {
    if let Some(v) = value {
        if v.value < 0.0 {
            out.push(Diagnostic::error(
                Code::NonPositive,
                format!("{what} must not be negative"),
                v.span,
                format!("{} is negative", fmt(v.value)),
            ));
        }
    }
}

fn fraction(value: Option<Spanned<f64>>, what: &str, out: &mut Vec<Diagnostic>) -> bool {
    if let Some(v) = value {
        if !(0.0..=1.0).contains(&v.value) {
            out.push(
                Diagnostic::error(
                    Code::OutOfRange,
                    format!("{what} must be between 0 and 1"),
                    v.span,
                    format!("{} is outside [0, 1]", fmt(v.value)),
                )
                .with_help(format!("{what} is a fraction: 0.35 means 35 %")),
            );
            return false;
        }
    }
    true
}

fn fmt(v: f64) -> String {
    format!("{v}")
}

fn check_material(m: &Material, out: &mut Vec<Diagnostic>) {
    let name = &m.id.value;
    positive(m.solidus_k, "the solidus temperature", out);
    positive(m.liquidus_k, "the liquidus temperature", out);
    positive(m.boiling_k, "the boiling temperature", out);
    non_negative(m.latent_heat, "the latent heat", out);
    non_negative(
        m.latent_heat_vaporization,
        "the latent heat of vaporization",
        out,
    );
    positive(m.molar_mass, "the molar mass", out);
    if let Some(r) = m.recondensation {
        if !(0.0..1.0).contains(&r.value) {
            out.push(
                Diagnostic::error(
                    Code::OutOfRange,
                    format!("the recondensed fraction of material `{name}` must be in [0, 1)"),
                    r.span,
                    format!("{} is outside [0, 1)", fmt(r.value)),
                )
                .with_help("the fraction of the evaporated flux that returns to the surface: 0.18 for sonic outflow (Anisimov 1968)"),
            );
        }
    }
    if let (Some(s), Some(l)) = (m.solidus_k, m.liquidus_k) {
        if s.value >= l.value {
            out.push(
                Diagnostic::error(
                    Code::TemperatureOrder,
                    format!("solidus must be below liquidus in material `{name}`"),
                    l.span,
                    format!("liquidus {} K", fmt(l.value)),
                )
                .with_label(s.span, format!("solidus {} K", fmt(s.value)))
                .with_help("the alloy melts between solidus and liquidus; for a pure metal, spread them by 1 K"),
            );
        }
    }
    if let (Some(l), Some(b)) = (m.liquidus_k, m.boiling_k) {
        if l.value >= b.value {
            out.push(
                Diagnostic::error(
                    Code::TemperatureOrder,
                    format!("liquidus must be below boiling in material `{name}`"),
                    b.span,
                    format!("boiling {} K", fmt(b.value)),
                )
                .with_label(l.span, format!("liquidus {} K", fmt(l.value))),
            );
        }
    }
    for phase in [&m.solid, &m.liquid, &m.gas].into_iter().flatten() {
        let props: [(&Option<Property>, &str, Sign); 9] = [
            (&phase.density, "density", Sign::Positive),
            (&phase.conductivity, "conductivity", Sign::Positive),
            (&phase.heat_capacity, "heat capacity", Sign::Positive),
            (&phase.expansion, "expansion coefficient", Sign::Any),
            (&phase.young, "Young's modulus", Sign::Positive),
            (&phase.poisson, "Poisson's ratio", Sign::Poisson),
            (&phase.viscosity, "viscosity", Sign::Positive),
            (&phase.yield_stress, "yield stress", Sign::Positive),
            (&phase.hardening, "hardening modulus", Sign::NonNegative),
        ];
        for (property, what, sign) in props {
            if let Some(p) = property {
                check_property(p, what, sign, out);
            }
        }
        if let Some((c, gamma)) = phase.tait {
            positive(Some(c), "the Tait constant C", out);
            positive(Some(gamma), "the Tait exponent gamma", out);
        }
    }
    check_plasticity_keys(m, out);
}

/// `yield_stress` and `hardening` belong to the solid (the fluids carry no shear memory), and
/// `hardening` means nothing without a yield stress.
fn check_plasticity_keys(m: &Material, out: &mut Vec<Diagnostic>) {
    for (phase, block) in [(&m.liquid, "liquid"), (&m.gas, "gas")] {
        let Some(phase) = phase else { continue };
        for (property, key) in [
            (&phase.yield_stress, "yield_stress"),
            (&phase.hardening, "hardening"),
        ] {
            if let Some(p) = property {
                out.push(
                    Diagnostic::error(
                        Code::UnknownKey,
                        format!("`{key}` is a solid property, not a {block} one"),
                        p.span,
                        format!("`{key}` in the {block} block"),
                    )
                    .with_help(
                        "move it into the `solid` block: only the solid yields (J2 plasticity)",
                    ),
                );
            }
        }
    }
    if let Some(solid) = &m.solid {
        if let (Some(h), None) = (&solid.hardening, &solid.yield_stress) {
            out.push(
                Diagnostic::error(
                    Code::MissingProperty,
                    "`hardening` needs a `yield_stress` in the same solid block",
                    h.span,
                    "hardening without a yield stress",
                )
                .with_help("add `yield_stress = table { ... }` (Pa), or remove `hardening` to keep the solid elastic"),
            );
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Sign {
    Positive,
    Any,
    /// Zero or more (a hardening modulus).
    NonNegative,
    /// Poisson's ratio lies in (-1, 0.5).
    Poisson,
}

fn check_property(p: &Property, what: &str, sign: Sign, out: &mut Vec<Diagnostic>) {
    let mut previous: Option<Spanned<f64>> = None;
    for (t, v) in &p.rows {
        if let Some(t) = t {
            if t.value <= 0.0 {
                out.push(Diagnostic::error(
                    Code::NonPositive,
                    "table temperatures must be positive (absolute)",
                    t.span,
                    format!("{} K", fmt(t.value)),
                ));
            }
            if let Some(prev) = previous {
                if t.value <= prev.value {
                    out.push(
                        Diagnostic::error(
                            Code::TableOrder,
                            format!("{what} table temperatures must be strictly increasing"),
                            t.span,
                            format!("{} K is not above {} K", fmt(t.value), fmt(prev.value)),
                        )
                        .with_label(prev.span, "previous row")
                        .with_help("sort the rows by temperature and remove repeated temperatures"),
                    );
                }
            }
            previous = Some(*t);
        }
        match sign {
            Sign::Positive if v.value <= 0.0 => out.push(Diagnostic::error(
                Code::NonPositive,
                format!("{what} must be positive"),
                v.span,
                format!("{} is not positive", fmt(v.value)),
            )),
            Sign::NonNegative if v.value < 0.0 => out.push(Diagnostic::error(
                Code::NonPositive,
                format!("{what} must not be negative"),
                v.span,
                format!("{} is negative", fmt(v.value)),
            )),
            Sign::Poisson if !(v.value > -1.0 && v.value < 0.5) => out.push(
                Diagnostic::error(
                    Code::OutOfRange,
                    "Poisson's ratio must lie between -1 and 0.5",
                    v.span,
                    format!("{} is outside (-1, 0.5)", fmt(v.value)),
                )
                .with_help("metals have about 0.3"),
            ),
            _ => {}
        }
    }
}

fn check_scan(scan: &ScanValue, out: &mut Vec<Diagnostic>) {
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
            if let Some(reason) = empty_region(&h.region.value) {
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

fn check_scene(scene: &Scene, out: &mut Vec<Diagnostic>) {
    let parts = SceneParts {
        domain: Some(&scene.domain),
        resolution: Some(&scene.resolution),
        laser: Some(&scene.laser),
        scan: Some(&scene.scan),
        boundaries: &scene.boundaries,
        step: &scene.step,
        outputs: &scene.outputs,
        mechanics_off: scene.mechanics_off,
    };
    check_scene_parts(&parts, out);
}

/// The parts of a scene that lowered, so a scene with one broken part still has the others
/// checked.
pub struct SceneParts<'a> {
    pub domain: Option<&'a DomainValue>,
    pub resolution: Option<&'a ResolutionValue>,
    pub laser: Option<&'a LaserValue>,
    pub scan: Option<&'a ScanValue>,
    pub boundaries: &'a [BoundaryValue],
    pub step: &'a StepValue,
    pub outputs: &'a [Spanned<OutputValue>],
    /// The `off` of `physics { mechanics = off }`, when written.
    pub mechanics_off: Option<Span>,
}

/// Check whatever parts of a scene are there.
pub fn check_scene_parts(p: &SceneParts, out: &mut Vec<Diagnostic>) {
    if let Some(d) = p.domain {
        for axis in 0..3 {
            if d.min_m[axis] >= d.max_m[axis] {
                out.push(
                    Diagnostic::error(
                        Code::EmptyRegion,
                        "the domain box is empty",
                        d.shape_span,
                        format!("{} min is not below max", ["x", "y", "z"][axis]),
                    )
                    .with_help("`min` must be below `max` in x, y and z"),
                );
                break;
            }
        }
        positive(Some(d.temperature_k), "the initial temperature", out);
    }
    if let Some(r) = p.resolution {
        positive(Some(r.finest_m), "the finest spacing", out);
        positive(Some(r.coarsest_m), "the coarsest spacing", out);
        non_negative(Some(r.refine_within_m), "the refined band width", out);
        positive(r.lme_gamma, "gamma", out);
        if r.finest_m.value > r.coarsest_m.value {
            out.push(
            Diagnostic::error(
                Code::ResolutionOrder,
                "finest spacing is coarser than coarsest",
                r.finest_m.span,
                "finest",
            )
            .with_label(r.coarsest_m.span, "coarsest")
            .with_help(
                "`finest` is the small spacing near the path, `coarsest` the large one far from it",
            ),
        );
        }
    }
    if let Some(l) = p.laser {
        check_laser_values(Some(l.power_w), Some(l.radius_m), Some(l.absorptivity), out);
    }
    if let (Some(d), Some(l), Some(r)) = (p.domain, p.laser, p.resolution) {
        let size_x = d.max_m[0] - d.min_m[0];
        let size_y = (d.max_m[1] - d.min_m[1])
            * if d.symmetric_about_y0.is_some() {
                2.0
            } else {
                1.0
            };
        let smallest = size_x.min(size_y);
        if l.radius_m.value > 0.25 * smallest && smallest > 0.0 {
            out.push(
            Diagnostic::warning(
                Code::LargeSpot,
                "spot radius is larger than a quarter of the domain",
                l.radius_m.span,
                format!("{} m", fmt(l.radius_m.value)),
            )
            .with_label(d.shape_span, format!("domain {} m across", fmt(smallest)))
            .with_help("check the unit of the radius, or enlarge the domain so its sides do not shape the pool"),
        );
        }
        if r.finest_m.value > l.radius_m.value && l.radius_m.value > 0.0 {
            out.push(
            Diagnostic::warning(
                Code::CoarseResolution,
                "finest spacing is coarser than the spot radius",
                r.finest_m.span,
                format!("{} m", fmt(r.finest_m.value)),
            )
            .with_label(l.radius_m.span, "spot radius")
            .with_help("the beam falls between nodes; use a finest spacing of a fifth of the radius or less"),
        );
        }
    }
    if let Some(scan) = p.scan {
        check_scan(scan, out);
        if let Some(d) = p.domain {
            check_scan_in_domain(scan, d, out);
        }
    }
    for b in p.boundaries {
        non_negative(b.convection, "the convection coefficient", out);
        fraction(b.emissivity, "emissivity", out);
        positive(b.ambient_k, "the ambient temperature", out);
        positive(b.temperature_k, "the fixed temperature", out);
    }
    let s = p.step;
    positive(s.max_travel, "`max_travel`", out);
    positive(s.dt_s, "the time step", out);
    positive(s.max_dt_s, "the largest time step", out);
    positive(s.min_dt_s, "the smallest time step", out);
    positive(s.max_dtemp_k, "the largest temperature change", out);
    for o in p.outputs {
        match &o.value {
            OutputValue::Fields { every_s, .. } => {
                positive(Some(*every_s), "the snapshot interval", out)
            }
            OutputValue::CoolingRate { from_k, to_k } if from_k.value <= to_k.value => {
                out.push(
                    Diagnostic::error(
                        Code::TemperatureOrder,
                        "cooling runs from a higher to a lower temperature",
                        to_k.span,
                        "not below `from`",
                    )
                    .with_label(from_k.span, "from")
                    .with_help("write `cooling_rate(from = 1563 K, to = 1273 K)`"),
                );
            }
            OutputValue::MeltPool { isotherm_k } => positive(*isotherm_k, "the isotherm", out),
            _ => {}
        }
    }
    if let Some(off) = p.mechanics_off {
        check_mechanical_outputs(p.outputs, off, out);
        warn_ignored_mechanical_faces(p.boundaries, off, out);
    }
}

/// With `physics { mechanics = off }`, a `fixed` or `roller` face has no effect: a warning (the
/// thermal run is still well defined), pointing at the condition and at the `off`.
fn warn_ignored_mechanical_faces(
    boundaries: &[BoundaryValue],
    off: Span,
    out: &mut Vec<Diagnostic>,
) {
    for b in boundaries {
        if let Some(face) = &b.mechanics {
            if face.value == crate::plan::MechanicalFace::Free {
                continue;
            }
            out.push(
                Diagnostic::warning(
                    Code::PhysicsConflict,
                    "this mechanical condition is ignored: the recipe turns mechanics off",
                    face.span,
                    "no effect without mechanics",
                )
                .with_label(off, "mechanics turned off here")
                .with_help(
                    "remove the condition, or let mechanics run (`physics { mechanics = auto }`)",
                ),
            );
        }
    }
}

/// `fields` variables computed by the mechanics (the others come from the heat).
pub const MECHANICAL_FIELD_VARS: &[&str] = &[
    "displacement",
    "stress",
    "pressure",
    "young",
    "plastic_strain",
];

/// With `physics { mechanics = off }` (at `off`), every mechanical output is an error: the
/// run would have nothing to write (`fields` vars in `MECHANICAL_FIELD_VARS`,
/// `surface_height()`).
fn check_mechanical_outputs(
    outputs: &[Spanned<OutputValue>],
    off: Span,
    out: &mut Vec<Diagnostic>,
) {
    let refuse = |span: Span, what: String, label: &str| {
        Diagnostic::error(
            Code::PhysicsConflict,
            format!("{what} needs mechanics, which the recipe turns off"),
            span,
            label,
        )
        .with_label(off, "mechanics turned off here")
        .with_help(
            "remove the mechanical output, or let mechanics run (`physics { mechanics = auto }`)",
        )
    };
    for o in outputs {
        match &o.value {
            OutputValue::Fields { vars, .. } => {
                for v in vars {
                    if MECHANICAL_FIELD_VARS.contains(&v.value.as_str()) {
                        out.push(refuse(
                            v.span,
                            format!("the field `{}`", v.value),
                            "a mechanical field",
                        ));
                    }
                }
            }
            OutputValue::SurfaceHeight => out.push(refuse(
                o.span,
                "`surface_height()`".into(),
                "a mechanical output",
            )),
            _ => {}
        }
    }
}

/// Checks of the laser's values, also used on a laser block that did not lower whole.
pub fn check_laser_values(
    power: Option<Spanned<f64>>,
    radius: Option<Spanned<f64>>,
    absorptivity: Option<Spanned<f64>>,
    out: &mut Vec<Diagnostic>,
) {
    positive(power, "the laser power", out);
    positive(radius, "the spot radius", out);
    if let Some(a) = absorptivity {
        if fraction(Some(a), "absorptivity", out) && a.value > 0.9 {
            out.push(
                Diagnostic::warning(
                    Code::HighAbsorptivity,
                    "absorptivity above 0.9 is unusual for metals",
                    a.span,
                    format!("{}", a.value),
                )
                .with_help("bare metal plates absorb 0.3 to 0.5; keyhole welding reaches 0.8"),
            );
        }
    }
}

/// Warn once when the scan's points or region leave the top face of the domain.
fn check_scan_in_domain(scan: &ScanValue, d: &DomainValue, out: &mut Vec<Diagnostic>) {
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
