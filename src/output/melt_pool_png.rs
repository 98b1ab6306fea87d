//! Melt-pool pictures (PNG): the cross-section (peak temperature on a plane x = const, the
//! isotherm contour, the measured width and depth marked in um) and the top view (final
//! temperature on the surface with the isotherm contour). Pure: the caller samples the field
//! on a grid ([`sample_grid`]) with whatever evaluator it has; colour bars in K, axes in um
//! or mm.

use super::picture::{
    contour_segments, draw_colour_bar, draw_field, text_width, Axes, Canvas, ColourMap, Field2d,
    PictureError, PlotPage, Rgb, SCALE_BAR_BELOW_PX,
};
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
        let ly = ((top[1] + bottom[1]) / 2.0) as i64 - 8;
        // On a light box so it reads over the hot colours.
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
    draw_map(
        field,
        isotherm_k,
        title,
        ("x", "y"),
        "T (K)",
        ColourMap::Inferno,
    )
    .map(|(canvas, _)| canvas)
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
    fn empty_field_is_an_error_not_a_panic() {
        let field = sample_grid([0.0, 0.0], [1e-4, 1e-4], 3, 3, |_| f64::NAN).unwrap();
        assert!(draw_top(&field, 1000.0, "t").is_err());
        assert!(sample_grid([0.0, 0.0], [0.0, 1e-4], 3, 3, |_| 0.0).is_err());
    }
}
