//! X-y charts with independent linear scales (temperature histories at probes and the like):
//! frame, round ticks on both axes, titles with units, polylines, reference lines, a legend.

use super::{nice_ticks, text_width, tick_label, Canvas, Rgb};

/// A plot area in pixels mapping (x, y) values in display units (e.g. ms and K) to pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chart {
    /// Plot area in pixels.
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
}

impl Chart {
    /// A chart over `pixel_box` = [left, top, right, bottom]. An empty or non-finite range
    /// is widened to a unit range around its value, so drawing never divides by zero.
    pub fn new(pixel_box: [f64; 4], x_range: (f64, f64), y_range: (f64, f64)) -> Self {
        let [left, top, right, bottom] = pixel_box;
        Chart {
            left,
            top,
            right,
            bottom,
            x_range: usable(x_range),
            y_range: usable(y_range),
        }
    }

    /// Pixel position of a value pair (y up in data, down in pixels).
    pub fn to_px(&self, p: [f64; 2]) -> [f64; 2] {
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        [
            self.left + (p[0] - x0) / (x1 - x0) * (self.right - self.left),
            self.bottom - (p[1] - y0) / (y1 - y0) * (self.bottom - self.top),
        ]
    }

    /// Frame, ticks with labels, and the axis titles (which carry their units, e.g.
    /// "time (ms)", "temperature (K)"). Leave about 130 px left of the plot area for the
    /// y labels and title, and 50 px below it.
    pub fn draw(&self, canvas: &mut Canvas, x_title: &str, y_title: &str) {
        let (l, t, r, b) = (
            self.left.round() as i64,
            self.top.round() as i64,
            self.right.round() as i64,
            self.bottom.round() as i64,
        );
        canvas.stroke_rect(l - 1, t - 1, r + 2, b + 2, Rgb::BLACK);
        let scale = 2;
        let tick = 6;
        let xs = nice_ticks(self.x_range.0, self.x_range.1, 6);
        let x_step = step_of(&xs);
        for &v in &xs {
            let px = self.to_px([v, self.y_range.0])[0].round() as i64;
            canvas.fill_rect(px, b + 1, px + 2, b + 1 + tick, Rgb::BLACK);
            canvas.fill_rect(px, t, px + 1, b, Rgb::LIGHT_GREY);
            let label = tick_label(v, x_step);
            canvas.text(
                px - text_width(&label, scale) / 2,
                b + tick + 4,
                &label,
                scale,
                Rgb::BLACK,
            );
        }
        let ys = nice_ticks(self.y_range.0, self.y_range.1, 6);
        let y_step = step_of(&ys);
        let mut widest = 0;
        for &v in &ys {
            let py = self.to_px([self.x_range.0, v])[1].round() as i64;
            canvas.fill_rect(l - 1 - tick, py, l - 1, py + 2, Rgb::BLACK);
            canvas.fill_rect(l, py, r, py + 1, Rgb::LIGHT_GREY);
            let label = tick_label(v, y_step);
            let w = text_width(&label, scale);
            widest = widest.max(w);
            canvas.text(l - tick - 6 - w, py - 7, &label, scale, Rgb::BLACK);
        }
        let x_title_x = (l + r) / 2 - text_width(x_title, scale) / 2;
        canvas.text(x_title_x, b + tick + 26, x_title, scale, Rgb::BLACK);
        let y_len = text_width(y_title, scale);
        canvas.text_upwards(
            (l - tick - 30 - widest).max(2),
            (t + b) / 2 - y_len / 2,
            y_title,
            scale,
            Rgb::BLACK,
        );
    }

    /// A polyline through value pairs; a non-finite point breaks the line. Nothing is drawn
    /// outside the plot area's rows and columns beyond the line width.
    pub fn polyline(&self, canvas: &mut Canvas, points: &[[f64; 2]], width_px: f64, colour: Rgb) {
        for pair in points.windows(2) {
            if pair.iter().flatten().all(|v| v.is_finite()) {
                let a = self.clamp_px(self.to_px(pair[0]));
                let b = self.clamp_px(self.to_px(pair[1]));
                canvas.line(a, b, width_px, colour);
            }
        }
    }

    /// A dashed horizontal reference line at `y` (e.g. the solidus), labelled at its right end
    /// inside the plot area.
    pub fn reference_line(&self, canvas: &mut Canvas, y: f64, label: &str, colour: Rgb) {
        self.reference_line_at(canvas, y, label, colour, LabelPlace::default());
    }

    /// As [`Chart::reference_line`], with the label where `place` says: at the left end
    /// (where a history is still at ambient) and/or below the line (for the lower of two close
    /// lines, so their labels do not overlap). The label sits on a white box.
    pub fn reference_line_at(
        &self,
        canvas: &mut Canvas,
        y: f64,
        label: &str,
        colour: Rgb,
        place: LabelPlace,
    ) {
        if !(y.is_finite() && y >= self.y_range.0 && y <= self.y_range.1) {
            return;
        }
        let py = self.to_px([self.x_range.0, y])[1];
        canvas.dashed_line([self.left, py], [self.right, py], 2.0, 10.0, 6.0, colour);
        let x = if place.left {
            self.left as i64 + 8
        } else {
            self.right as i64 - 6 - text_width(label, 2)
        };
        let y_text = if place.below {
            py as i64 + 6
        } else {
            py as i64 - 20
        };
        // On a white box so the label reads over the grid and the curves.
        canvas.fill_rect(
            x - 2,
            y_text - 2,
            x + text_width(label, 2) + 2,
            y_text + 17,
            Rgb::WHITE,
        );
        canvas.text(x, y_text, label, 2, colour);
    }

    /// Keep far-away points from making very long lines to rasterise: clamp to a band of
    /// one plot size around the plot area (the line's visible part is unchanged for points
    /// inside it; outside, the picture is clipped by the frame anyway).
    fn clamp_px(&self, p: [f64; 2]) -> [f64; 2] {
        let w = self.right - self.left;
        let h = self.bottom - self.top;
        [
            p[0].clamp(self.left - w, self.right + w),
            p[1].clamp(self.top - h, self.bottom + h),
        ]
    }
}

/// Where a reference line's label goes: the right end above the line by default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LabelPlace {
    pub left: bool,
    pub below: bool,
}

/// A legend box at (x, y) (top-left corner): a short line in each colour and its label.
pub fn draw_legend(canvas: &mut Canvas, x: i64, y: i64, entries: &[(Rgb, &str)]) {
    let widest = entries
        .iter()
        .map(|(_, l)| text_width(l, 2))
        .max()
        .unwrap_or(0);
    let height = entries.len() as i64 * 22 + 8;
    canvas.fill_rect(x, y, x + widest + 52, y + height, Rgb::WHITE);
    canvas.stroke_rect(x, y, x + widest + 52, y + height, Rgb::GREY);
    for (k, (colour, label)) in entries.iter().enumerate() {
        let row = y + 8 + k as i64 * 22;
        canvas.line(
            [x as f64 + 8.0, row as f64 + 8.0],
            [x as f64 + 36.0, row as f64 + 8.0],
            3.0,
            *colour,
        );
        canvas.text(x + 44, row, label, 2, Rgb::BLACK);
    }
}

fn step_of(ticks: &[f64]) -> f64 {
    if ticks.len() > 1 {
        ticks[1] - ticks[0]
    } else {
        1.0
    }
}

fn usable(range: (f64, f64)) -> (f64, f64) {
    let (lo, hi) = range;
    if lo.is_finite() && hi.is_finite() && hi > lo {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 0.5, lo + 0.5)
    } else {
        (0.0, 1.0)
    }
}
