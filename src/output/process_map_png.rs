//! Process-map pictures (PNG) of a sweep: a value (melt-pool depth or width) over two varied
//! quantities as a grid of coloured cells (viridis, colour bar with units, the value printed
//! in each cell when it fits), with lack-of-fusion cells hatched, transition cells outlined in
//! purple, keyhole-risk cells outlined in red, failed or refused cells grey, and a legend; over one varied quantity, a line plot
//! with the same flags as marker colours. Pure drawing: the caller gives values in display
//! units (e.g. W, m/s, um) and the flags per cell.

use super::picture::{
    draw_colour_bar, draw_legend, text_width, Canvas, Chart, ColourMap, PictureError, Rgb,
};

/// Picture size, pixels.
pub const WIDTH_PX: u32 = 960;
pub const HEIGHT_PX: u32 = 760;
/// Height of the one-axis line plot, pixels (width [`WIDTH_PX`]).
pub const LINE_HEIGHT_PX: u32 = 640;

const PLOT: [i64; 4] = [150, 90, 770, 560]; // left, top, right, bottom
const KEYHOLE: Rgb = Rgb(220, 20, 20);
const TRANSITION: Rgb = Rgb(160, 60, 210);
const FAILED: Rgb = Rgb(170, 170, 170);

/// One axis of a map: its title with the unit ("power (W)") and its values in those units.
#[derive(Clone, Debug, PartialEq)]
pub struct MapAxis {
    pub title: String,
    pub values: Vec<f64>,
}

/// One grid point: the value in display units (None when the case failed or has no value)
/// and its flags.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MapCell {
    pub value: Option<f64>,
    pub lack_of_fusion: bool,
    /// Between conduction and keyhole (the surface boils).
    pub transition: bool,
    pub keyhole_risk: bool,
    /// The case did not run to the end (failed or refused).
    pub failed: bool,
}

/// A process map: `cells[j * nx + i]` is at x value `i` and y value `j`.
#[derive(Clone, Debug, PartialEq)]
pub struct ProcessMap {
    pub title: String,
    /// A second line under the title (the criteria).
    pub subtitle: String,
    pub x: MapAxis,
    pub y: MapAxis,
    /// The mapped value with its unit, e.g. "depth (µm)".
    pub value_title: String,
    pub cells: Vec<MapCell>,
    /// Legend text of the lack-of-fusion, transition and keyhole flags (with their
    /// thresholds).
    pub lack_of_fusion_label: String,
    pub transition_label: String,
    pub keyhole_label: String,
}

/// A number for an axis tick or a cell: up to 4 significant digits, no trailing zeros.
pub fn short_number(v: f64) -> String {
    if !v.is_finite() {
        return "?".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&magnitude) {
        return format!("{v:.2e}");
    }
    let decimals = (3 - magnitude).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `v` with `digits` significant digits (at least the units digit): 39.5, 4.38, 156.
pub fn significant(v: f64, digits: i32) -> String {
    if !v.is_finite() {
        return "?".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let magnitude = v.abs().log10().floor() as i32;
    let decimals = (digits - 1 - magnitude).max(0) as usize;
    format!("{v:.decimals$}")
}

/// The subtitle in the font at scale 1, broken into lines at "; " to fit `width_px`.
fn subtitle_lines(text: &str, width_px: i64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for part in text.split("; ") {
        match lines.last_mut() {
            Some(last) if text_width(&format!("{last}; {part}"), 1) <= width_px => {
                last.push_str("; ");
                last.push_str(part);
            }
            _ => lines.push(part.to_string()),
        }
    }
    lines
}

fn draw_subtitle(canvas: &mut Canvas, text: &str) {
    for (k, line) in subtitle_lines(text, canvas.width as i64 - 40)
        .iter()
        .take(3)
        .enumerate()
    {
        canvas.text(20, 42 + 12 * k as i64, line, 1, Rgb::BLACK);
    }
}

/// Draw a two-axis process map.
pub fn draw_process_map(map: &ProcessMap) -> Result<Canvas, PictureError> {
    let (nx, ny) = (map.x.values.len(), map.y.values.len());
    if nx == 0 || ny == 0 || map.cells.len() != nx * ny {
        return Err(PictureError::Invalid(format!(
            "a {nx} x {ny} map given {} cells",
            map.cells.len()
        )));
    }
    let mut canvas = Canvas::new(WIDTH_PX, HEIGHT_PX, Rgb::WHITE);
    canvas.text(20, 16, &map.title, 2, Rgb::BLACK);
    draw_subtitle(&mut canvas, &map.subtitle);
    let [left, top, right, bottom] = PLOT;
    let values: Vec<f64> = map.cells.iter().filter_map(|c| c.value).collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0))
    };
    let cell_w = (right - left) as f64 / nx as f64;
    let cell_h = (bottom - top) as f64 / ny as f64;
    for j in 0..ny {
        for i in 0..nx {
            let cell = map.cells[j * nx + i];
            // y grows upwards: row j = 0 at the bottom.
            let x0 = left + (i as f64 * cell_w).round() as i64;
            let x1 = left + ((i + 1) as f64 * cell_w).round() as i64;
            let y1 = bottom - (j as f64 * cell_h).round() as i64;
            let y0 = bottom - ((j + 1) as f64 * cell_h).round() as i64;
            let colour = match cell.value {
                Some(v) if !cell.failed => ColourMap::Viridis.at((v - lo) / (hi - lo)),
                _ => FAILED,
            };
            canvas.fill_rect(x0, y0, x1, y1, colour);
            decorate(&mut canvas, [x0, y0, x1, y1], &cell);
            canvas.stroke_rect(x0, y0, x1 + 1, y1 + 1, Rgb::WHITE);
            let label = match (cell.failed, cell.value) {
                (true, _) | (false, None) => "failed".to_string(),
                (false, Some(v)) => significant(v, 3),
            };
            cell_label(&mut canvas, [x0, y0, x1, y1], &label, colour);
        }
    }
    canvas.stroke_rect(left - 1, top - 1, right + 2, bottom + 2, Rgb::BLACK);
    // Ticks at cell centres, labelled with the grid values (every k-th when crowded).
    let every_x = label_stride(&map.x.values, cell_w);
    for (i, v) in map.x.values.iter().enumerate() {
        let px = left + ((i as f64 + 0.5) * cell_w).round() as i64;
        canvas.fill_rect(px, bottom + 2, px + 2, bottom + 8, Rgb::BLACK);
        if i % every_x == 0 {
            let label = short_number(*v);
            canvas.text(
                px - text_width(&label, 2) / 2,
                bottom + 12,
                &label,
                2,
                Rgb::BLACK,
            );
        }
    }
    let every_y = label_stride(&map.y.values, cell_h * 8.0).max(if cell_h < 20.0 { 2 } else { 1 });
    let mut widest = 0;
    for (j, v) in map.y.values.iter().enumerate() {
        let py = bottom - ((j as f64 + 0.5) * cell_h).round() as i64;
        canvas.fill_rect(left - 8, py, left - 2, py + 2, Rgb::BLACK);
        if j % every_y == 0 {
            let label = short_number(*v);
            let w = text_width(&label, 2);
            widest = widest.max(w);
            canvas.text(left - 12 - w, py - 7, &label, 2, Rgb::BLACK);
        }
    }
    let x_title_x = (left + right) / 2 - text_width(&map.x.title, 2) / 2;
    canvas.text(x_title_x, bottom + 36, &map.x.title, 2, Rgb::BLACK);
    let y_len = text_width(&map.y.title, 2);
    canvas.text_upwards(
        (left - 34 - widest).max(2),
        (top + bottom) / 2 - y_len / 2,
        &map.y.title,
        2,
        Rgb::BLACK,
    );
    draw_colour_bar(
        &mut canvas,
        [right + 40, top + 20, right + 64, bottom],
        ColourMap::Viridis,
        lo,
        hi,
        &map.value_title,
    );
    legend(&mut canvas, 150, bottom + 72, map);
    Ok(canvas)
}

/// Hatching (lack of fusion) and an inset outline, purple (transition) or red (keyhole risk),
/// clipped to the cell.
fn decorate(canvas: &mut Canvas, [x0, y0, x1, y1]: [i64; 4], cell: &MapCell) {
    if cell.lack_of_fusion {
        for y in y0..y1 {
            for x in x0..x1 {
                if (x - y).rem_euclid(10) < 2 {
                    canvas.blend(x, y, Rgb::WHITE, 0.75);
                }
            }
        }
    }
    let outline = if cell.keyhole_risk {
        Some(KEYHOLE)
    } else if cell.transition {
        Some(TRANSITION)
    } else {
        None
    };
    if let Some(colour) = outline {
        for inset in 2..6 {
            canvas.stroke_rect(x0 + inset, y0 + inset, x1 - inset, y1 - inset, colour);
        }
    }
}

/// The value in the middle of a cell, on a box of the cell's colour so hatching does not
/// cross it; skipped when it does not fit.
fn cell_label(canvas: &mut Canvas, [x0, y0, x1, y1]: [i64; 4], label: &str, colour: Rgb) {
    let (w, h) = (x1 - x0, y1 - y0);
    let scale = if text_width(label, 2) + 16 <= w && h >= 30 {
        2
    } else if text_width(label, 1) + 12 <= w && h >= 18 {
        1
    } else {
        return;
    };
    let tw = text_width(label, scale);
    let th = 8 * scale as i64;
    let (cx, cy) = ((x0 + x1) / 2, (y0 + y1) / 2);
    let luminance = 0.299 * colour.0 as f64 + 0.587 * colour.1 as f64 + 0.114 * colour.2 as f64;
    let ink = if luminance > 140.0 {
        Rgb::BLACK
    } else {
        Rgb::WHITE
    };
    canvas.fill_rect(
        cx - tw / 2 - 3,
        cy - th / 2 - 3,
        cx + tw / 2 + 3,
        cy + th / 2 + 3,
        colour,
    );
    canvas.text(cx - tw / 2, cy - th / 2, label, scale, ink);
}

/// Label every k-th tick so that labels of about 5 characters do not overlap.
fn label_stride(values: &[f64], cell_px: f64) -> usize {
    let widest = values
        .iter()
        .map(|v| text_width(&short_number(*v), 2))
        .max()
        .unwrap_or(0) as f64;
    ((widest + 10.0) / cell_px.max(1.0)).ceil().max(1.0) as usize
}

fn legend(canvas: &mut Canvas, x: i64, y: i64, map: &ProcessMap) {
    let entries: [(MapCell, Rgb, &str); 5] = [
        (
            MapCell::default(),
            ColourMap::Viridis.at(0.6),
            "conduction mode (no flag)",
        ),
        (
            MapCell {
                lack_of_fusion: true,
                ..MapCell::default()
            },
            ColourMap::Viridis.at(0.6),
            map.lack_of_fusion_label.as_str(),
        ),
        (
            MapCell {
                transition: true,
                ..MapCell::default()
            },
            ColourMap::Viridis.at(0.6),
            map.transition_label.as_str(),
        ),
        (
            MapCell {
                keyhole_risk: true,
                ..MapCell::default()
            },
            ColourMap::Viridis.at(0.6),
            map.keyhole_label.as_str(),
        ),
        (
            MapCell {
                failed: true,
                ..MapCell::default()
            },
            FAILED,
            "failed or refused (no value)",
        ),
    ];
    for (k, (cell, colour, label)) in entries.iter().enumerate() {
        let row = y + k as i64 * 26;
        let swatch = [x, row, x + 40, row + 22];
        canvas.fill_rect(swatch[0], swatch[1], swatch[2], swatch[3], *colour);
        decorate(canvas, swatch, cell);
        canvas.stroke_rect(x - 1, row - 1, x + 41, row + 23, Rgb::GREY);
        canvas.text(x + 52, row + 4, label, 2, Rgb::BLACK);
    }
}

/// One-axis sweep: the value against the varied quantity, markers coloured by flag; an
/// optional dashed reference line (e.g. the layer thickness on a depth plot).
pub struct LinePlot {
    pub title: String,
    pub subtitle: String,
    pub x: MapAxis,
    pub value_title: String,
    pub cells: Vec<MapCell>,
    pub reference: Option<(f64, String)>,
    pub lack_of_fusion_label: String,
    pub transition_label: String,
    pub keyhole_label: String,
}

/// Draw a one-axis line plot.
pub fn draw_line_plot(plot: &LinePlot) -> Result<Canvas, PictureError> {
    let n = plot.x.values.len();
    if n == 0 || plot.cells.len() != n {
        return Err(PictureError::Invalid(format!(
            "a line plot of {n} values given {} points",
            plot.cells.len()
        )));
    }
    let mut canvas = Canvas::new(WIDTH_PX, LINE_HEIGHT_PX, Rgb::WHITE);
    canvas.text(20, 16, &plot.title, 2, Rgb::BLACK);
    draw_subtitle(&mut canvas, &plot.subtitle);
    let x_lo = plot.x.values.iter().copied().fold(f64::INFINITY, f64::min);
    let x_hi = plot
        .x
        .values
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.05 * (x_hi - x_lo).max(x_lo.abs() * 0.1).max(1e-12);
    let ys: Vec<f64> = plot
        .cells
        .iter()
        .filter(|c| !c.failed)
        .filter_map(|c| c.value)
        .chain(plot.reference.as_ref().map(|r| r.0))
        .collect();
    let y_hi = ys.iter().copied().fold(0.0, f64::max);
    let chart = Chart::new(
        [150.0, 80.0, 900.0, 450.0],
        (x_lo - pad, x_hi + pad),
        (0.0, if y_hi > 0.0 { 1.1 * y_hi } else { 1.0 }),
    );
    chart.draw(&mut canvas, &plot.x.title, &plot.value_title);
    let points: Vec<[f64; 2]> = plot
        .x
        .values
        .iter()
        .zip(&plot.cells)
        .map(|(&x, c)| [x, c.value.filter(|_| !c.failed).unwrap_or(f64::NAN)])
        .collect();
    chart.polyline(&mut canvas, &points, 2.0, Rgb(60, 60, 60));
    if let Some((y, label)) = &plot.reference {
        chart.reference_line(&mut canvas, *y, label, Rgb(90, 90, 220));
    }
    let lof = Rgb(240, 150, 20);
    let conduction = ColourMap::Viridis.at(0.3);
    for (&x, c) in plot.x.values.iter().zip(&plot.cells) {
        let (y, colour) = match c.value {
            Some(v) if !c.failed => (
                v,
                if c.keyhole_risk {
                    KEYHOLE
                } else if c.transition {
                    TRANSITION
                } else if c.lack_of_fusion {
                    lof
                } else {
                    conduction
                },
            ),
            _ => (0.0, FAILED),
        };
        let [px, py] = chart.to_px([x, y]);
        let (px, py) = (px.round() as i64, py.round() as i64);
        canvas.fill_rect(px - 6, py - 6, px + 7, py + 7, colour);
        canvas.stroke_rect(px - 7, py - 7, px + 8, py + 8, Rgb::BLACK);
    }
    draw_legend(
        &mut canvas,
        150,
        520,
        &[
            (conduction, "conduction mode, no flag"),
            (lof, plot.lack_of_fusion_label.as_str()),
            (TRANSITION, plot.transition_label.as_str()),
            (KEYHOLE, plot.keyhole_label.as_str()),
            (FAILED, "failed or refused (drawn at 0)"),
        ],
    );
    Ok(canvas)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers_read_well() {
        assert_eq!(short_number(100.0), "100");
        assert_eq!(short_number(0.48), "0.48");
        assert_eq!(short_number(1.6), "1.6");
        assert_eq!(short_number(42.25), "42.25");
        assert_eq!(short_number(137.9), "137.9");
        assert_eq!(short_number(1234567.0), "1.23e6");
        assert_eq!(significant(39.494, 3), "39.5");
        assert_eq!(significant(4.382, 3), "4.38");
        assert_eq!(significant(155.9, 3), "156");
        assert_eq!(significant(1234.0, 3), "1234");
    }

    #[test]
    fn map_marks_flags_and_failures() {
        let cell = |v: f64, lof: bool, key: bool| MapCell {
            value: Some(v),
            lack_of_fusion: lof,
            keyhole_risk: key,
            ..MapCell::default()
        };
        let map = ProcessMap {
            title: "t".into(),
            subtitle: "s".into(),
            x: MapAxis {
                title: "power (W)".into(),
                values: vec![100.0, 200.0],
            },
            y: MapAxis {
                title: "speed (m/s)".into(),
                values: vec![0.2, 0.4],
            },
            value_title: "depth (µm)".into(),
            cells: vec![
                cell(10.0, true, false),
                cell(60.0, false, true),
                MapCell {
                    failed: true,
                    ..MapCell::default()
                },
                cell(30.0, false, false),
            ],
            lack_of_fusion_label: "lof".into(),
            transition_label: "transition".into(),
            keyhole_label: "keyhole".into(),
        };
        let canvas = draw_process_map(&map).unwrap();
        assert_eq!((canvas.width, canvas.height), (WIDTH_PX, HEIGHT_PX));
        // Keyhole cell (x 1, y 0: bottom right) has the red outline 3 px inside its corner.
        let [left, top, right, bottom] = PLOT;
        let mid_x = (left + right) / 2;
        let mid_y = (top + bottom) / 2;
        assert_eq!(canvas.pixel(mid_x + 3, mid_y + 3), Some(KEYHOLE));
        // Failed cell (x 0, y 1: top left) is grey away from its label.
        assert_eq!(canvas.pixel(left + 10, top + 30), Some(FAILED));
        // Lack-of-fusion cell (bottom left) has light hatch pixels; the conduction cell
        // (top right) has none.
        let hatch_in = |x0: i64, y0: i64| {
            (0..60)
                .flat_map(|dy| (0..60).map(move |dx| (dx, dy)))
                .filter(|(dx, dy)| {
                    canvas
                        .pixel(x0 + dx, y0 + dy)
                        .is_some_and(|p| p.0 as u32 + p.1 as u32 + p.2 as u32 > 600)
                })
                .count()
        };
        assert!(hatch_in(left + 10, bottom - 80) > 300);
        assert_eq!(hatch_in(right - 80, top + 10), 0);
        // A transition cell alone: the purple outline 3 px inside its corner.
        let transition = draw_process_map(&ProcessMap {
            x: MapAxis {
                title: "power (W)".into(),
                values: vec![100.0],
            },
            y: MapAxis {
                title: "speed (m/s)".into(),
                values: vec![0.2],
            },
            cells: vec![MapCell {
                value: Some(20.0),
                transition: true,
                ..MapCell::default()
            }],
            ..map.clone()
        })
        .unwrap();
        assert_eq!(transition.pixel(left + 3, top + 3), Some(TRANSITION));
        assert!(draw_process_map(&ProcessMap {
            cells: vec![],
            ..map
        })
        .is_err());
    }
}
