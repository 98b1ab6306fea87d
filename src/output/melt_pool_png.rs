//! Melt-pool pictures (PNG): the cross-section (peak temperature on a plane x = const, the
//! isotherm contour, the measured width and depth marked in um) and the top view (final
//! temperature on the surface with the isotherm contour). Pure: the caller samples the field
//! on a grid ([`sample_grid`]) with whatever evaluator it has; colour bars in K, axes in um
//! or mm.

use super::picture::{
    contour_segments, draw_colour_bar, draw_field, text_width, Axes, Canvas, ColourMap, Field2d,
    PictureError, PlotPage, Rgb, SCALE_BAR_BELOW_PX,
};
use glam::DVec2;
use std::path::Path;

/// Picture width, pixels; the height follows the aspect ratio of the field.
pub const WIDTH_PX: u32 = 960;
const PLOT_WIDTH_PX: f64 = 640.0;
const PLOT_HEIGHT_PX: (f64, f64) = (200.0, 640.0);
const TOP_PX: f64 = 60.0;
const BOTTOM_PX: f64 = 120.0;
const LEFT_PX: f64 = 120.0;
const PAGE: PlotPage = PlotPage {
    width_px: WIDTH_PX,
    plot_width_px: PLOT_WIDTH_PX,
    plot_height_px: PLOT_HEIGHT_PX,
    left_px: LEFT_PX,
    top_px: TOP_PX,
    bottom_px: BOTTOM_PX,
};

/// Sample `value_at(p)` (p in m, NaN where there is no value) on an `nx` x `ny` grid over
/// the box `lo`..`hi`, m.
pub fn sample_grid(
    lo_m: [f64; 2],
    hi_m: [f64; 2],
    nx: usize,
    ny: usize,
    mut value_at: impl FnMut([f64; 2]) -> f64,
) -> Result<Field2d, PictureError> {
    if nx < 2 || ny < 2 || !(hi_m[0] > lo_m[0] && hi_m[1] > lo_m[1]) {
        return Err(PictureError::Invalid(format!(
            "cannot sample a {nx} x {ny} grid over ({:.3e}, {:.3e})..({:.3e}, {:.3e}) m",
            lo_m[0], lo_m[1], hi_m[0], hi_m[1]
        )));
    }
    let spacing = [
        (hi_m[0] - lo_m[0]) / (nx - 1) as f64,
        (hi_m[1] - lo_m[1]) / (ny - 1) as f64,
    ];
    let mut values = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            values.push(value_at([
                lo_m[0] + i as f64 * spacing[0],
                lo_m[1] + j as f64 * spacing[1],
            ]));
        }
    }
    Field2d::new(lo_m, spacing, nx, ny, values)
}

/// The measured pool size to mark on a cross-section: full width at the surface and depth
/// below it, m, around the section's centre `centre_m` = (y, z of the surface).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionMarks {
    pub centre_m: [f64; 2],
    pub width_m: f64,
    pub depth_m: f64,
}

/// Cross-section picture: `field` has coordinates (y, z), values peak temperature in K.
pub fn draw_section(
    field: &Field2d,
    isotherm_k: f64,
    marks: Option<SectionMarks>,
    title: &str,
) -> Result<Canvas, PictureError> {
    let (mut canvas, axes) = draw_map(
        field,
        isotherm_k,
        title,
        ("y", "z"),
        "peak T (K)",
        ColourMap::Inferno,
    )?;
    if let Some(m) = marks {
        let colour = Rgb(40, 170, 255);
        let [y0, z0] = m.centre_m;
        // Width: a bar just above the surface with end ticks.
        let a = axes.to_px([y0 - 0.5 * m.width_m, z0]);
        let b = axes.to_px([y0 + 0.5 * m.width_m, z0]);
        let y_bar = a[1] - 12.0;
        canvas.line([a[0], y_bar], [b[0], y_bar], 2.0, colour);
        for x in [a[0], b[0]] {
            canvas.line([x, y_bar - 6.0], [x, a[1]], 2.0, colour);
        }
        let label = format!("W = {:.1} µm", m.width_m * 1e6);
        let lx = ((a[0] + b[0]) / 2.0) as i64 - text_width(&label, 2) / 2;
        canvas.text(lx, (y_bar - 24.0) as i64, &label, 2, Rgb::BLACK);
        // Depth: a vertical bar on the centre line, from the surface down to z0 - D.
        let top = axes.to_px([y0, z0]);
        let bottom = axes.to_px([y0, z0 - m.depth_m]);
        canvas.line(top, bottom, 2.0, colour);
        for y in [top[1], bottom[1]] {
            canvas.line([top[0] - 6.0, y], [top[0] + 6.0, y], 2.0, colour);
        }
        let label = format!("D = {:.1} µm", m.depth_m * 1e6);
        // Below the pool's bottom, right of the bar, on a light box: clear of the contour.
        let ly = bottom[1] as i64 + 8;
        let lx = top[0] as i64 + 12;
        canvas.fill_rect(
            lx - 3,
            ly - 3,
            lx + text_width(&label, 2) + 3,
            ly + 19,
            Rgb::WHITE,
        );
        canvas.text(lx, ly, &label, 2, Rgb::BLACK);
    }
    Ok(canvas)
}

/// Top-view picture: `field` has coordinates (x, y), values temperature in K.
pub fn draw_top(field: &Field2d, isotherm_k: f64, title: &str) -> Result<Canvas, PictureError> {
    draw_top_marked(field, isotherm_k, None, title)
}

/// The measured pool size to mark on a top view, m: the centreline length from its rear to
/// its front end on the surface (in situ, at the picture's time), and the width measured on
/// the cross-section, drawn across the pool where its contour on this view is widest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TopMarks {
    /// Rear and front ends of the measured length on the surface, (x, y), m.
    pub rear_m: [f64; 2],
    pub front_m: [f64; 2],
    pub length_m: f64,
    pub width_m: f64,
    /// Surface point of the cross-section the width was measured on, (x, y), m.
    pub section_m: [f64; 2],
}

/// Top view with the measured length (a bar beside the pool, parallel to the track, with
/// dotted lines to the rear and front ends) and width (a bar across the pool) marked.
pub fn draw_top_marked(
    field: &Field2d,
    isotherm_k: f64,
    marks: Option<TopMarks>,
    title: &str,
) -> Result<Canvas, PictureError> {
    let (mut canvas, axes) = draw_map(
        field,
        isotherm_k,
        title,
        ("x", "y"),
        "T (K)",
        ColourMap::Inferno,
    )?;
    let Some(m) = marks else {
        return Ok(canvas);
    };
    // Say where each mark comes from: they are measurements, not read off this picture.
    let note = format!(
        "measured: L in situ, W on the section at ({}, {}) µm",
        (m.section_m[0] * 1e6).round(),
        (m.section_m[1] * 1e6).round()
    );
    let note_scale = if text_width(&note, 2) <= canvas.width as i64 - 8 {
        2
    } else {
        1
    };
    let note_x = (canvas.width as i64 - text_width(&note, note_scale)) / 2;
    canvas.text(note_x.max(4), 46, &note, note_scale, Rgb::BLACK);
    let colour = MARK_COLOUR;
    let d = DVec2::from(m.front_m) - DVec2::from(m.rear_m);
    let span = d.length();
    if !(span > 0.0 && span.is_finite()) {
        return Ok(canvas);
    }
    let along = d / span;
    // In-plane normal pointing to -y for a track along +x (the bar sits below the pool).
    let normal = DVec2::new(along.y, -along.x);
    let offset = 0.5 * m.width_m + 0.25 * m.width_m.max(20e-6);
    let shift = |p: [f64; 2], by: f64| (DVec2::from(p) + by * normal).to_array();
    let rear = axes.to_px(m.rear_m);
    let front = axes.to_px(m.front_m);
    let bar_rear = axes.to_px(shift(m.rear_m, offset));
    let bar_front = axes.to_px(shift(m.front_m, offset));
    canvas.line(bar_rear, bar_front, 2.0, colour);
    for (end, bar) in [(rear, bar_rear), (front, bar_front)] {
        canvas.dashed_line(end, bar, 1.5, 4.0, 3.0, colour);
        let (bar, tick) = (DVec2::from(bar), DVec2::from(bar) - DVec2::from(end));
        let t = 6.0 * tick / tick.length().max(1e-9);
        canvas.line((bar - t).to_array(), (bar + t).to_array(), 2.0, colour);
    }
    let label = format!("L = {:.1} µm", m.length_m * 1e6);
    let mid = [
        0.5 * (bar_rear[0] + bar_front[0]),
        0.5 * (bar_rear[1] + bar_front[1]),
    ];
    label_on_white(
        &mut canvas,
        mid[0] as i64 - text_width(&label, 2) / 2,
        mid[1] as i64 + 8,
        &label,
    );
    // Width: across the pool where this view's contour is widest (on the track's side of
    // the picture); the value is the section's, from the peak temperatures.
    if let Some(at) = widest_along(field, isotherm_k, m.rear_m, along, span) {
        let half = 0.5 * m.width_m;
        let a = axes.to_px(shift(at, half));
        let b = axes.to_px(shift(at, -half));
        canvas.line(a, b, 2.0, colour);
        for p in [a, b] {
            canvas.line(
                [p[0] - 6.0 * along[0], p[1] + 6.0 * along[1]],
                [p[0] + 6.0 * along[0], p[1] - 6.0 * along[1]],
                2.0,
                colour,
            );
        }
        let label = format!("W = {:.1} µm", m.width_m * 1e6);
        let top = if a[1] < b[1] { a } else { b };
        label_on_white(
            &mut canvas,
            top[0] as i64 - text_width(&label, 2) / 2,
            top[1] as i64 - 26,
            &label,
        );
    }
    Ok(canvas)
}

/// Colour of the measured-size marks (light blue, apart from the inferno map and the cyan
/// contour).
pub const MARK_COLOUR: Rgb = Rgb(40, 170, 255);

fn label_on_white(canvas: &mut Canvas, x: i64, y: i64, label: &str) {
    canvas.fill_rect(
        x - 3,
        y - 3,
        x + text_width(label, 2) + 3,
        y + 19,
        Rgb::WHITE,
    );
    canvas.text(x, y, label, 2, Rgb::BLACK);
}

/// The point on the centreline segment from `rear_m` (direction `along`, length `span_m`)
/// where the region at or above the isotherm is widest across it, m; None when the field
/// does not reach the isotherm there.
fn widest_along(
    field: &Field2d,
    isotherm_k: f64,
    rear_m: [f64; 2],
    along: DVec2,
    span_m: f64,
) -> Option<[f64; 2]> {
    let step = field.spacing_m[0].min(field.spacing_m[1]);
    let n_along = (span_m / step).ceil().max(1.0) as usize;
    let normal = DVec2::new(-along.y, along.x);
    let mut best: Option<(f64, [f64; 2])> = None;
    for i in 0..=n_along {
        let s = span_m * i as f64 / n_along as f64;
        let c = DVec2::from(rear_m) + s * along;
        // Walk out along the normal (one side: symmetric plans are mirrored anyway), then
        // bisect the last step for the crossing, so neighbouring samples rarely tie.
        let at = |r: f64| field.sample((c + r * normal).to_array());
        if !at(0.0).is_some_and(|v| v >= isotherm_k) {
            continue;
        }
        let mut inside = 0.0;
        while at(inside + step).is_some_and(|v| v >= isotherm_k) {
            inside += step;
        }
        let mut reach = inside;
        if at(inside + step).is_some() {
            let mut outside = inside + step;
            for _ in 0..30 {
                let mid = 0.5 * (reach + outside);
                if at(mid).is_some_and(|v| v >= isotherm_k) {
                    reach = mid;
                } else {
                    outside = mid;
                }
            }
        }
        if best.is_none_or(|(r, _)| reach > r) {
            best = Some((reach, c.to_array()));
        }
    }
    best.map(|(_, c)| c)
}

/// Write a canvas atomically as PNG.
pub fn write(canvas: &Canvas, path: &Path) -> Result<(), PictureError> {
    canvas.write_png(path)
}

/// A field as a colour map with its isotherm contour (cyan), axes, title and colour bar.
fn draw_map(
    field: &Field2d,
    isotherm_k: f64,
    title: &str,
    names: (&str, &str),
    bar_title: &str,
    map: ColourMap,
) -> Result<(Canvas, Axes), PictureError> {
    let Some((lo, hi)) = field.range() else {
        return Err(PictureError::Invalid(
            "the field has no finite value to draw".into(),
        ));
    };
    let (lo_m, hi_m) = field.bounds_m();
    let x_range = (lo_m[0], hi_m[0]);
    let y_range = (lo_m[1], hi_m[1]);
    // Room above the plot for the width mark and its label.
    let page = PlotPage {
        top_px: TOP_PX + 40.0,
        ..PAGE
    };
    let (mut canvas, axes) = page.canvas(x_range, y_range, Rgb::LIGHT_GREY);
    let hi = if hi > lo { hi } else { lo + 1.0 };
    draw_field(&mut canvas, &axes, field, map, lo, hi);
    let contour_colour = Rgb(0, 220, 255);
    let contour = contour_segments(field, isotherm_k);
    for [a, b] in &contour {
        canvas.line(axes.to_px(*a), axes.to_px(*b), 2.0, contour_colour);
    }
    axes.draw(&mut canvas, names.0, names.1);
    axes.draw_scale_bar(&mut canvas);
    canvas.centred_title(title);
    // Say so when the field never reaches the isotherm (e.g. a top view after cool-down).
    let legend = if contour.is_empty() {
        format!("{isotherm_k:.0} K isotherm (not reached)")
    } else {
        format!("{isotherm_k:.0} K isotherm")
    };
    let legend_y = axes.bottom as i64 + SCALE_BAR_BELOW_PX + 26;
    canvas.fill_rect(
        axes.left as i64,
        legend_y + 6,
        axes.left as i64 + 24,
        legend_y + 9,
        contour_colour,
    );
    canvas.text(axes.left as i64 + 30, legend_y, &legend, 2, Rgb::BLACK);
    let bar_height = (axes.bottom - axes.top).max(120.0);
    let bar = [
        WIDTH_PX as i64 - 150,
        (axes.bottom - bar_height) as i64,
        WIDTH_PX as i64 - 125,
        axes.bottom as i64,
    ];
    draw_colour_bar(&mut canvas, bar, map, lo, hi, bar_title);
    Ok((canvas, axes))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic "pool": T = 300 + 1700 exp(-(y^2/a^2 + z^2/b^2)) with a = 100 um,
    /// b = 40 um; its 1000 K isotherm is the half-ellipse with half-width
    /// a sqrt(ln(1700/700)) and depth b sqrt(ln(1700/700)).
    fn synthetic() -> (Field2d, f64, f64) {
        let (a, b) = (100e-6, 40e-6);
        let field = sample_grid([-200e-6, -100e-6], [200e-6, 0.0], 201, 101, |p| {
            300.0 + 1700.0 * (-(p[0] * p[0] / (a * a) + p[1] * p[1] / (b * b))).exp()
        })
        .unwrap();
        let s = (1700.0f64 / 700.0).ln().sqrt();
        (field, a * s, b * s)
    }

    #[test]
    fn contour_of_the_synthetic_field_is_its_ellipse() {
        let (field, half_width, depth) = synthetic();
        let segments = contour_segments(&field, 1000.0);
        assert!(!segments.is_empty());
        let mut widest: f64 = 0.0;
        let mut deepest: f64 = 0.0;
        for p in segments.iter().flatten() {
            widest = widest.max(p[0].abs());
            deepest = deepest.max(-p[1]);
            // Every contour point lies on the ellipse to within a grid spacing (2 um, 1 um).
            let r = (p[0] / half_width).powi(2) + (p[1] / depth).powi(2);
            assert!((r - 1.0).abs() < 0.05, "point {p:?} off the ellipse: {r}");
        }
        assert!(
            (widest - half_width).abs() < 2e-6,
            "{widest} vs {half_width}"
        );
        assert!((deepest - depth).abs() < 1e-6, "{deepest} vs {depth}");
    }

    #[test]
    fn section_picture_draws_contour_marks_and_decodes() {
        let (field, half_width, depth) = synthetic();
        let marks = SectionMarks {
            centre_m: [0.0, 0.0],
            width_m: 2.0 * half_width,
            depth_m: depth,
        };
        let canvas = draw_section(&field, 1000.0, Some(marks), "synthetic section").unwrap();
        let bytes = canvas.encode_png().unwrap();
        if let Ok(dir) = std::env::var("HOTM_PICTURE_DIR") {
            canvas
                .write_png(&Path::new(&dir).join("synthetic-section.png"))
                .unwrap();
        }
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let reader = decoder.read_info().unwrap();
        assert_eq!(reader.info().width, WIDTH_PX);
        // The contour colour (cyan) appears where the ellipse crosses z = -D/2.
        let axes = Axes::fit(
            [
                LEFT_PX,
                TOP_PX + 40.0,
                LEFT_PX + PLOT_WIDTH_PX,
                TOP_PX + 40.0 + (PLOT_WIDTH_PX * 0.25).clamp(200.0, 640.0),
            ],
            (-200e-6, 200e-6),
            (-100e-6, 0.0),
        );
        // At z = -D/2 the ellipse is at y = a s sqrt(3/4): look there instead.
        // (On the -y side: the depth label sits on the +y side.)
        let edge2 = axes.to_px([-half_width * 0.75f64.sqrt(), -0.5 * depth]);
        let found2 = (-3..=3).any(|dx| {
            (-3..=3).any(|dy| {
                canvas
                    .pixel(edge2[0] as i64 + dx, edge2[1] as i64 + dy)
                    .is_some_and(|c| c.1 > 150 && c.2 > 150 && c.0 < 150)
            })
        });
        assert!(found2, "no contour pixel near the ellipse at z = -D/2");
    }

    #[test]
    fn top_view_marks_the_length_beside_the_pool_and_the_width_across_it() {
        // Top view of an elliptic pool: T = 300 + 1700 exp(-(x^2/a^2 + y^2/b^2)), a = 150 um,
        // b = 60 um; its 1000 K isotherm reaches x = +-a s and y = +-b s, s = sqrt(ln(17/7)).
        let (a, b) = (150e-6, 60e-6);
        let field = sample_grid([-300e-6, -150e-6], [300e-6, 150e-6], 201, 101, |p| {
            300.0 + 1700.0 * (-(p[0] * p[0] / (a * a) + p[1] * p[1] / (b * b))).exp()
        })
        .unwrap();
        let s = (1700.0f64 / 700.0).ln().sqrt();
        let marks = TopMarks {
            rear_m: [-a * s, 0.0],
            front_m: [a * s, 0.0],
            length_m: 2.0 * a * s,
            width_m: 2.0 * b * s,
            section_m: [0.0, 0.0],
        };
        let canvas = draw_top_marked(&field, 1000.0, Some(marks), "synthetic top").unwrap();
        let height = TOP_PX + 40.0 + (PLOT_WIDTH_PX * 0.5).clamp(200.0, 640.0);
        let axes = Axes::fit(
            [LEFT_PX, TOP_PX + 40.0, LEFT_PX + PLOT_WIDTH_PX, height],
            (-300e-6, 300e-6),
            (-150e-6, 150e-6),
        );
        let marked = |p: [f64; 2]| {
            (-2..=2).any(|dx| {
                (-2..=2)
                    .any(|dy| canvas.pixel(p[0] as i64 + dx, p[1] as i64 + dy) == Some(MARK_COLOUR))
            })
        };
        // The length bar runs below the pool (y = -(W/2 + W/4)) from rear to front ...
        let bar_y = -(0.5 * marks.width_m + 0.25 * marks.width_m);
        for f in [0.1, 0.3, 0.7, 0.9] {
            let x = -a * s + f * marks.length_m;
            assert!(marked(axes.to_px([x, bar_y])), "length bar at x = {x}");
        }
        // ... and not beyond its ends.
        assert!(!marked(axes.to_px([a * s + 20e-6, bar_y])));
        assert!(!marked(axes.to_px([-a * s - 20e-6, bar_y])));
        // The width bar crosses the pool at its widest (x = 0) from -W/2 to +W/2.
        for y in [-0.8 * b * s, -0.3 * b * s, 0.3 * b * s, 0.8 * b * s] {
            assert!(marked(axes.to_px([0.0, y])), "width bar at y = {y}");
        }
        assert!(!marked(axes.to_px([40e-6, 0.5 * b * s])));
    }

    #[test]
    fn empty_field_is_an_error_not_a_panic() {
        let field = sample_grid([0.0, 0.0], [1e-4, 1e-4], 3, 3, |_| f64::NAN).unwrap();
        assert!(draw_top(&field, 1000.0, "t").is_err());
        assert!(sample_grid([0.0, 0.0], [0.0, 1e-4], 3, 3, |_| 0.0).is_err());
    }
}
