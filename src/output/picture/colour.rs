//! Perceptual colour maps (viridis, inferno) and a vertical colour bar with a titled scale.

use super::{bar_ticks, text_width, tick_label, Canvas, Rgb};

/// Perceptual colour maps (matplotlib's, by their published key colours at tenths).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColourMap {
    Viridis,
    Inferno,
}

const VIRIDIS: [u32; 11] = [
    0x440154, 0x482475, 0x414487, 0x355f8d, 0x2a788e, 0x21918c, 0x22a884, 0x44bf70, 0x7ad151,
    0xbddf26, 0xfde725,
];
const INFERNO: [u32; 11] = [
    0x000004, 0x160b39, 0x420a68, 0x6a176e, 0x932667, 0xbc3754, 0xdd513a, 0xf37819, 0xfca50a,
    0xf6d746, 0xfcffa4,
];

impl ColourMap {
    /// Colour at `t` in [0, 1] (clamped; NaN gives the low end), linear between key colours.
    pub fn at(self, t: f64) -> Rgb {
        let keys = match self {
            ColourMap::Viridis => &VIRIDIS,
            ColourMap::Inferno => &INFERNO,
        };
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let x = t * (keys.len() - 1) as f64;
        let i = (x.floor() as usize).min(keys.len() - 2);
        let w = x - i as f64;
        let channel = |c: u32, shift: u32| ((c >> shift) & 0xff) as f64;
        let mix = |shift: u32| {
            (channel(keys[i], shift) * (1.0 - w) + channel(keys[i + 1], shift) * w).round() as u8
        };
        Rgb(mix(16), mix(8), mix(0))
    }
}

/// A vertical colour bar in the pixel box [left, top, right, bottom]: `lo` at the bottom,
/// `hi` at the top, ticks and labels to the right, `title` (with units, e.g. "time (ms)")
/// above.
pub fn draw_colour_bar(
    canvas: &mut Canvas,
    pixel_box: [i64; 4],
    map: ColourMap,
    lo: f64,
    hi: f64,
    title: &str,
) {
    let [left, top, right, bottom] = pixel_box;
    let height = (bottom - top).max(1);
    for y in top..bottom {
        let t = (bottom - 1 - y) as f64 / (height - 1).max(1) as f64;
        canvas.fill_rect(left, y, right, y + 1, map.at(t));
    }
    canvas.stroke_rect(left - 1, top - 1, right + 1, bottom + 1, Rgb::BLACK);
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
    let ticks = bar_ticks(lo, hi);
    let step = if ticks.len() > 1 {
        ticks[1] - ticks[0]
    } else {
        hi - lo
    };
    for v in ticks {
        let y = bottom - 1 - ((v - lo) / (hi - lo) * (height - 1) as f64).round() as i64;
        canvas.fill_rect(right, y, right + 6, y + 2, Rgb::BLACK);
        canvas.text(right + 10, y - 7, &tick_label(v, step), 2, Rgb::BLACK);
    }
    // From the bar's left edge, moved left only as far as the canvas edge needs: a title
    // wider than the bar must not reach into the plot on its left.
    let title_x = left.min(canvas.width as i64 - 6 - text_width(title, 2));
    canvas.text(title_x.max(0), top - 26, title, 2, Rgb::BLACK);
}
