//! Probe-history picture (PNG): temperature (K) against time (ms) at every named probe, one
//! coloured line each with a legend beside the plot, and the solidus and liquidus as dashed
//! horizontal lines with their labels. Pure: takes the recorded history, returns a canvas.

use super::csv::ProbeHistory;
use super::picture::{draw_legend, text_width, Canvas, Chart, LabelPlace, PictureError, Rgb};

/// Picture size, pixels (the width grows with long probe names so the legend fits).
pub const WIDTH_PX: u32 = 960;
pub const HEIGHT_PX: u32 = 600;
/// Plot area: left, top, right, bottom, pixels.
pub const PLOT_BOX_PX: [f64; 4] = [130.0, 60.0, 700.0, 500.0];

/// Line colours, one per probe in order (Okabe and Ito's colour-blind-safe set, then repeated
/// darker); the reference lines use grey-blue and grey-red, which no probe line uses.
pub const PROBE_COLOURS: [Rgb; 7] = [
    Rgb(0, 114, 178),
    Rgb(213, 94, 0),
    Rgb(0, 158, 115),
    Rgb(204, 121, 167),
    Rgb(230, 159, 0),
    Rgb(86, 180, 233),
    Rgb(0, 0, 0),
];
const SOLIDUS_COLOUR: Rgb = Rgb(70, 90, 140);
const LIQUIDUS_COLOUR: Rgb = Rgb(160, 60, 60);

/// Melting range shown as reference lines, K.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeltRange {
    pub solidus_k: f64,
    pub liquidus_k: f64,
}

/// The probe-history chart. Values that are not finite (a probe outside the body) break the
/// line; a probe without any finite value is listed in the legend as outside the body.
pub fn draw_probe_history(
    history: &ProbeHistory,
    melt: MeltRange,
    title: &str,
) -> Result<Canvas, PictureError> {
    let times_s = history.times_s();
    if times_s.len() < 2 {
        return Err(PictureError::Invalid(format!(
            "a probe history needs at least two recorded times, got {}",
            times_s.len()
        )));
    }
    let n_probes = history.names().len();
    let chart = probe_chart(history, melt).ok_or_else(|| {
        PictureError::Invalid("no probe has a finite temperature (all outside the body?)".into())
    })?;
    let labels: Vec<String> = history
        .names()
        .iter()
        .enumerate()
        .map(|(probe_idx, name)| {
            if history.temperatures_k(probe_idx).any(|t| t.is_finite()) {
                name.clone()
            } else {
                format!("{name} (outside the body)")
            }
        })
        .collect();
    let legend_width = labels.iter().map(|l| text_width(l, 2)).max().unwrap_or(0) + 52;
    let legend_x = PLOT_BOX_PX[2] as i64 + 24;
    let width = (WIDTH_PX as i64).max(legend_x + legend_width + 12) as u32;
    let mut canvas = Canvas::new(width, HEIGHT_PX, Rgb::WHITE);
    chart.draw(&mut canvas, "time (ms)", "temperature (K)");

    let mut entries = Vec::with_capacity(n_probes);
    for (probe_idx, label) in labels.iter().enumerate() {
        let colour = PROBE_COLOURS[probe_idx % PROBE_COLOURS.len()];
        let points: Vec<[f64; 2]> = times_s
            .iter()
            .zip(history.temperatures_k(probe_idx))
            .map(|(t, temperature)| [t * 1e3, temperature])
            .collect();
        chart.polyline(&mut canvas, &points, 2.5, colour);
        entries.push((colour, label.as_str()));
    }
    // The melting range after the probe lines, so its labels (on white) stay readable.
    // Labels at the left end, where a history is still at ambient; the liquidus's above its
    // line, the solidus's below its own, so close lines keep their labels apart.
    let pure = (melt.liquidus_k - melt.solidus_k).abs() < 1e-9;
    let above = LabelPlace {
        left: true,
        below: false,
    };
    let below = LabelPlace {
        left: true,
        below: true,
    };
    if pure {
        let label = format!("melting point {:.0} K", melt.solidus_k);
        chart.reference_line_at(&mut canvas, melt.solidus_k, &label, SOLIDUS_COLOUR, above);
    } else {
        let label = format!("liquidus {:.0} K", melt.liquidus_k);
        chart.reference_line_at(&mut canvas, melt.liquidus_k, &label, LIQUIDUS_COLOUR, above);
        let label = format!("solidus {:.0} K", melt.solidus_k);
        chart.reference_line_at(&mut canvas, melt.solidus_k, &label, SOLIDUS_COLOUR, below);
    }
    draw_legend(&mut canvas, legend_x, PLOT_BOX_PX[1] as i64, &entries);
    let title_scale = if text_width(title, 2) <= width as i64 - 8 {
        2
    } else {
        1
    };
    let title_x = (width as i64 - text_width(title, title_scale)) / 2;
    canvas.text(title_x.max(4), 20, title, title_scale, Rgb::BLACK);
    Ok(canvas)
}

/// The chart the picture draws in: time in ms over the recorded span, temperature in K over
/// the probes' range and the melting range, 5 % padding. None when no value is finite or
/// fewer than two times are recorded.
pub fn probe_chart(history: &ProbeHistory, melt: MeltRange) -> Option<Chart> {
    let times_s = history.times_s();
    if times_s.len() < 2 {
        return None;
    }
    let n_probes = history.names().len();
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for probe_idx in 0..n_probes {
        for t in history.temperatures_k(probe_idx).filter(|t| t.is_finite()) {
            lo = lo.min(t);
            hi = hi.max(t);
        }
    }
    if !lo.is_finite() {
        return None;
    }
    // Show the melting range even when the probes stay below it, with a little room above.
    for t in [melt.solidus_k, melt.liquidus_k] {
        if t.is_finite() {
            hi = hi.max(t);
            lo = lo.min(t);
        }
    }
    let pad = 0.05 * (hi - lo).max(1.0);
    let y_range = ((lo - pad).max(0.0), hi + pad);
    let x_range = (times_s[0] * 1e3, times_s[times_s.len() - 1] * 1e3);

    Some(Chart::new(PLOT_BOX_PX, x_range, y_range))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_history_with_fewer_than_two_rows_or_no_finite_value_is_an_error() {
        let mut history = ProbeHistory::new(&["a"]).unwrap();
        let melt = MeltRange {
            solidus_k: 1600.0,
            liquidus_k: 1650.0,
        };
        assert!(draw_probe_history(&history, melt, "t").is_err());
        history.record(0.0, &[f64::NAN]).unwrap();
        history.record(1e-3, &[f64::NAN]).unwrap();
        assert!(draw_probe_history(&history, melt, "t").is_err());
    }
}
