//! Round ticks and equal-scale plot axes for lengths (labels in um or mm), and a scale bar.

use super::{text_width, Canvas, Rgb};

/// Round tick positions covering [lo, hi]: steps of 1, 2 or 5 times a power of ten, about
/// `target` of them.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !lo.is_finite() || !hi.is_finite() || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Ticks of a colour bar over [lo, hi]: 4 to 7 round values (steps of 1, 2, 2.5 or 5 times a
/// power of ten), with both ends among them when a step allows it, else as many ends as
/// possible, then the count nearest 5. `nice_ticks(lo, hi, 5)` alone can leave 2 or 3 ticks
/// (0..120 gives 0, 50, 100).
pub fn bar_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !lo.is_finite() || !hi.is_finite() || hi <= lo {
        return vec![lo];
    }
    let top = 10f64.powf(((hi - lo) / 3.0).log10().floor());
    let mut best: Option<(usize, usize, Vec<f64>)> = None;
    for power in [top / 10.0, top] {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let step = m * power;
            let first = (lo / step - 1e-9).ceil() as i64;
            let last = (hi / step + 1e-9).floor() as i64;
            let count = (last - first + 1).max(0) as usize;
            if !(4..=7).contains(&count) {
                continue;
            }
            let on_end = |v: f64| ((v / step).round() - v / step).abs() < 1e-9;
            let ends_missed = 2 - on_end(lo) as usize - on_end(hi) as usize;
            let score = (ends_missed, count.abs_diff(5));
            if best.as_ref().is_none_or(|b| score < (b.0, b.1)) {
                let ticks = (first..=last).map(|k| k as f64 * step).collect();
                best = Some((score.0, score.1, ticks));
            }
        }
    }
    best.map_or_else(|| nice_ticks(lo, hi, 5), |b| b.2)
}

/// A tick label: as few decimals as the step needs (0.25 needs two, 0.5 one).
pub fn tick_label(value: f64, step: f64) -> String {
    // The decimals of a 1-2-5 step, one more for a 2.5 step (never more).
    let least = if step >= 1.0 {
        0
    } else {
        (-step.log10()).ceil().max(0.0) as i32
    };
    let exact = |d: i32| {
        let scaled = step * 10f64.powi(d);
        (scaled - scaled.round()).abs() <= 1e-6 * scaled.abs()
    };
    let decimals = if exact(least) || !exact(least + 1) {
        least
    } else {
        least + 1
    } as usize;
    let v = if value.abs() < step * 1e-6 {
        0.0
    } else {
        value
    };
    format!("{v:.decimals$}")
}

/// Length unit of plot axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisUnit {
    Micrometre,
    Millimetre,
}

impl AxisUnit {
    /// mm for extents of 2 mm and more, um below.
    pub fn for_extent_m(extent_m: f64) -> Self {
        if extent_m >= 2e-3 {
            AxisUnit::Millimetre
        } else {
            AxisUnit::Micrometre
        }
    }

    pub fn metres(self) -> f64 {
        match self {
            AxisUnit::Micrometre => 1e-6,
            AxisUnit::Millimetre => 1e-3,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            AxisUnit::Micrometre => "µm",
            AxisUnit::Millimetre => "mm",
        }
    }
}

/// A plot area on a canvas mapping lengths in metres to pixels, with equal scales on both
/// axes (pictures of scan paths and sections must not distort shapes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axes {
    /// Plot area in pixels: left, top, right, bottom.
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
    /// Data range shown, m.
    pub x_range_m: (f64, f64),
    pub y_range_m: (f64, f64),
    pub unit: AxisUnit,
}

/// The layout of a page with one equal-scale plot: canvas width, plot width, the range of
/// plot heights (from the data's aspect ratio, clamped) and the margins, px.
#[derive(Clone, Copy, Debug)]
pub struct PlotPage {
    pub width_px: u32,
    pub plot_width_px: f64,
    pub plot_height_px: (f64, f64),
    pub left_px: f64,
    pub top_px: f64,
    pub bottom_px: f64,
}

impl PlotPage {
    /// A white canvas sized for the data box, its fitted equal-scale axes, and the plot area
    /// filled with `plot_background`.
    pub fn canvas(
        &self,
        x_range_m: (f64, f64),
        y_range_m: (f64, f64),
        plot_background: Rgb,
    ) -> (Canvas, Axes) {
        let aspect = (y_range_m.1 - y_range_m.0) / (x_range_m.1 - x_range_m.0);
        let plot_height =
            (self.plot_width_px * aspect).clamp(self.plot_height_px.0, self.plot_height_px.1);
        let height_px = (self.top_px + plot_height + self.bottom_px).round() as u32;
        let mut canvas = Canvas::new(self.width_px, height_px, Rgb::WHITE);
        let plot_box = [
            self.left_px,
            self.top_px,
            self.left_px + self.plot_width_px,
            self.top_px + plot_height,
        ];
        let axes = Axes::fit(plot_box, x_range_m, y_range_m);
        canvas.fill_rect(
            axes.left as i64,
            axes.top as i64,
            axes.right as i64 + 1,
            axes.bottom as i64 + 1,
            plot_background,
        );
        (canvas, axes)
    }
}

impl Axes {
    /// Fit the data box `[x_lo, x_hi] x [y_lo, y_hi]` (m) into the pixel box with equal scales,
    /// centring the shorter direction.
    pub fn fit(pixel_box: [f64; 4], x_range_m: (f64, f64), y_range_m: (f64, f64)) -> Self {
        let [left, top, right, bottom] = pixel_box;
        let dx = (x_range_m.1 - x_range_m.0).max(1e-12);
        let dy = (y_range_m.1 - y_range_m.0).max(1e-12);
        let scale = ((right - left) / dx).min((bottom - top) / dy);
        let width = dx * scale;
        let height = dy * scale;
        let l = left + 0.5 * ((right - left) - width);
        let t = top + 0.5 * ((bottom - top) - height);
        Axes {
            left: l,
            top: t,
            right: l + width,
            bottom: t + height,
            x_range_m,
            y_range_m,
            unit: AxisUnit::for_extent_m(dx.max(dy)),
        }
    }

    /// Pixels per metre.
    pub fn scale_px_per_m(&self) -> f64 {
        (self.right - self.left) / (self.x_range_m.1 - self.x_range_m.0)
    }

    /// Pixel position of a point in metres (y up in data, down in pixels).
    pub fn to_px(&self, p_m: [f64; 2]) -> [f64; 2] {
        let s = self.scale_px_per_m();
        [
            self.left + (p_m[0] - self.x_range_m.0) * s,
            self.bottom - (p_m[1] - self.y_range_m.0) * s,
        ]
    }

    /// Frame, ticks with labels in the axis unit, and axis titles such as "x (mm)".
    pub fn draw(&self, canvas: &mut Canvas, x_name: &str, y_name: &str) {
        let (l, t, r, b) = (
            self.left.round() as i64,
            self.top.round() as i64,
            self.right.round() as i64,
            self.bottom.round() as i64,
        );
        canvas.stroke_rect(l - 1, t - 1, r + 2, b + 2, Rgb::BLACK);
        let u = self.unit.metres();
        let label_scale = 2;
        let tick_len = 6;
        let xs = nice_ticks(self.x_range_m.0 / u, self.x_range_m.1 / u, 6);
        let x_step = if xs.len() > 1 { xs[1] - xs[0] } else { 1.0 };
        for v in &xs {
            let px = self.to_px([v * u, self.y_range_m.0])[0].round() as i64;
            canvas.fill_rect(px, b + 1, px + 2, b + 1 + tick_len, Rgb::BLACK);
            let label = tick_label(*v, x_step);
            canvas.text(
                px - text_width(&label, label_scale) / 2,
                b + tick_len + 4,
                &label,
                label_scale,
                Rgb::BLACK,
            );
        }
        let ys = nice_ticks(self.y_range_m.0 / u, self.y_range_m.1 / u, 6);
        let y_step = if ys.len() > 1 { ys[1] - ys[0] } else { 1.0 };
        let mut widest = 0;
        for v in &ys {
            let py = self.to_px([self.x_range_m.0, v * u])[1].round() as i64;
            canvas.fill_rect(l - 1 - tick_len, py, l - 1, py + 2, Rgb::BLACK);
            let label = tick_label(*v, y_step);
            let w = text_width(&label, label_scale);
            widest = widest.max(w);
            canvas.text(
                l - tick_len - 6 - w,
                py - 7,
                &label,
                label_scale,
                Rgb::BLACK,
            );
        }
        let x_title = format!("{x_name} ({})", self.unit.name());
        canvas.text(
            (l + r) / 2 - text_width(&x_title, label_scale) / 2,
            b + tick_len + 26,
            &x_title,
            label_scale,
            Rgb::BLACK,
        );
        let y_title = format!("{y_name} ({})", self.unit.name());
        let y_title_len = text_width(&y_title, label_scale);
        canvas.text_upwards(
            l - tick_len - 14 - widest - 16,
            (t + b) / 2 - y_title_len / 2,
            &y_title,
            label_scale,
            Rgb::BLACK,
        );
    }

    /// A scale bar of a round length (about a fifth of the plot width) below the plot area at
    /// its right end, under the tick labels and level with nothing else, labelled with its
    /// length.
    pub fn draw_scale_bar(&self, canvas: &mut Canvas) {
        let width_m = self.x_range_m.1 - self.x_range_m.0;
        let target = 0.2 * width_m;
        let magnitude = 10f64.powf(target.log10().floor());
        let length_m = [5.0, 2.0, 1.0]
            .into_iter()
            .map(|m| m * magnitude)
            .find(|&v| v <= target)
            .unwrap_or(magnitude);
        let length_px = (length_m * self.scale_px_per_m()).round() as i64;
        let label = length_label(length_m);
        let right = self.right.round() as i64;
        let y = self.bottom.round() as i64 + SCALE_BAR_BELOW_PX;
        canvas.fill_rect(right - length_px, y, right, y + 5, Rgb::BLACK);
        canvas.fill_rect(
            right - length_px,
            y - 4,
            right - length_px + 2,
            y + 9,
            Rgb::BLACK,
        );
        canvas.fill_rect(right - 2, y - 4, right, y + 9, Rgb::BLACK);
        canvas.text(
            right - length_px - 12 - text_width(&label, 2),
            y - 5,
            &label,
            2,
            Rgb::BLACK,
        );
    }
}

/// Distance from the bottom of the plot area to the scale bar, pixels (below the tick labels
/// and the axis title).
pub const SCALE_BAR_BELOW_PX: i64 = 64;

/// "500 µm", "2 mm", "1.5 mm": a length for a label, in the unit that reads best.
pub fn length_label(length_m: f64) -> String {
    let (value, unit) = if length_m >= 1e-3 {
        (length_m * 1e3, "mm")
    } else {
        (length_m * 1e6, "µm")
    };
    let rounded = (value * 1000.0).round() / 1000.0;
    format!("{rounded} {unit}")
}
