//! Surface-height picture (PNG, `surface-height.png`): the top surface's height change u_z
//! (nm, µm or mm by its size) at the end of the run, in two panels on one height scale:
//! along the track's centreline (the track's start and end and the across station as dashed
//! vertical lines) and across the track at the station (the centreline dashed). Zero is a
//! dashed grey line; each panel has a legend. Pure: takes the sampled profiles
//! (`output::surface_height`), returns a canvas.

use super::picture::{draw_legend, text_width, AxisUnit, Canvas, Chart, PictureError, Rgb};
use super::surface_height::{HeightProfile, SurfaceHeight};

/// Picture height, pixels (the width grows with the legend).
pub const HEIGHT_PX: u32 = 900;
pub const MIN_WIDTH_PX: u32 = 1100;
/// Plot areas (left, top, right, bottom), pixels: along the track above, across below.
pub const ALONG_BOX_PX: [f64; 4] = [130.0, 80.0, 780.0, 400.0];
pub const ACROSS_BOX_PX: [f64; 4] = [130.0, 520.0, 780.0, 840.0];

pub const ALONG_COLOUR: Rgb = Rgb(0, 114, 178);
pub const ACROSS_COLOUR: Rgb = Rgb(213, 94, 0);
pub const MARK_COLOUR: Rgb = Rgb(90, 90, 90);

/// Display unit of a height: (metres per unit, name).
fn height_unit(largest_m: f64) -> (f64, &'static str) {
    if largest_m < 1e-7 {
        (1e-9, "nm")
    } else if largest_m < 1e-3 {
        (1e-6, "µm")
    } else {
        (1e-3, "mm")
    }
}

/// The two-panel chart of `height`, titled `title`.
pub fn draw_surface_height(height: &SurfaceHeight, title: &str) -> Result<Canvas, PictureError> {
    let all = || {
        height
            .along
            .samples
            .iter()
            .chain(&height.across.samples)
            .map(|s| s.height_change_m)
    };
    if height.along.samples.len() < 2 || height.across.samples.len() < 2 {
        return Err(PictureError::Invalid(format!(
            "a height profile needs at least two samples, got {} along and {} across",
            height.along.samples.len(),
            height.across.samples.len()
        )));
    }
    if all().any(|u| !u.is_finite()) {
        return Err(PictureError::Invalid(
            "a height change is not finite".into(),
        ));
    }
    let largest = all().fold(0.0, |m: f64, u| m.max(u.abs()));
    let (unit_m, unit_name) = height_unit(largest);
    // One height scale for both panels (zero included, 8 % padding), so they compare.
    let lo = all().fold(0.0, f64::min) / unit_m;
    let hi = all().fold(0.0, f64::max) / unit_m;
    let pad = 0.08 * (hi - lo).max(1e-12);
    let y_range = (lo - pad, hi + pad);

    let station_label = format!(
        "across station, {:.0} % (dashed)",
        100.0 * super::surface_height::ACROSS_STATION_FRACTION
    );
    let along_entries = [
        (ALONG_COLOUR, "u_z on the track centreline"),
        (MARK_COLOUR, "track start, end (dashed)"),
    ];
    let across_title = "u_z across the track";
    let across_entries = [
        (ACROSS_COLOUR, across_title),
        (MARK_COLOUR, "centreline (dashed)"),
    ];
    let widest = along_entries
        .iter()
        .chain(&across_entries)
        .map(|(_, l)| text_width(l, 2))
        .chain([text_width(&station_label, 2)])
        .max()
        .unwrap_or(0)
        + 52;
    let legend_x = ALONG_BOX_PX[2] as i64 + 24;
    let width = (MIN_WIDTH_PX as i64).max(legend_x + widest + 12) as u32;
    let mut canvas = Canvas::new(width, HEIGHT_PX, Rgb::WHITE);
    canvas.centred_title(title);
    let y_title = format!("height change u_z ({unit_name})");

    // Along the track.
    let along_chart = panel(
        &mut canvas,
        &height.along,
        ALONG_BOX_PX,
        y_range,
        unit_m,
        "distance along the track from its start",
        &y_title,
        ALONG_COLOUR,
    );
    if height.track_length_m > 0.0 {
        for s in [0.0, height.track_length_m] {
            vertical_mark(
                &mut canvas,
                &along_chart.0,
                s / along_chart.1.metres(),
                MARK_COLOUR,
            );
        }
    }
    vertical_mark(
        &mut canvas,
        &along_chart.0,
        height.across_station_m / along_chart.1.metres(),
        ACROSS_COLOUR,
    );
    let mut entries: Vec<(Rgb, &str)> = along_entries.to_vec();
    if height.track_length_m <= 0.0 {
        entries.pop();
    }
    entries.push((ACROSS_COLOUR, station_label.as_str()));
    draw_legend(&mut canvas, legend_x, ALONG_BOX_PX[1] as i64, &entries);
    canvas.text(
        ALONG_BOX_PX[0] as i64,
        ALONG_BOX_PX[1] as i64 - 26,
        "along the track (centreline)",
        2,
        Rgb::BLACK,
    );

    // Across the track.
    let across_chart = panel(
        &mut canvas,
        &height.across,
        ACROSS_BOX_PX,
        y_range,
        unit_m,
        "offset from the track centreline",
        &y_title,
        ACROSS_COLOUR,
    );
    vertical_mark(&mut canvas, &across_chart.0, 0.0, MARK_COLOUR);
    draw_legend(
        &mut canvas,
        legend_x,
        ACROSS_BOX_PX[1] as i64,
        &across_entries,
    );
    let unit = across_chart.1;
    let station = height.across.line.at(0.0).map(|c| c / unit.metres());
    let across_heading = format!(
        "across the track at x = {:.0} {}, y = {:.0} {}",
        station[0],
        unit.name(),
        station[1],
        unit.name()
    );
    canvas.text(
        ACROSS_BOX_PX[0] as i64,
        ACROSS_BOX_PX[1] as i64 - 26,
        &across_heading,
        2,
        Rgb::BLACK,
    );
    Ok(canvas)
}

/// One panel: frame, ticks, the zero line and the profile. Returns the chart and its x unit.
#[allow(clippy::too_many_arguments)]
fn panel(
    canvas: &mut Canvas,
    profile: &HeightProfile,
    pixel_box: [f64; 4],
    y_range: (f64, f64),
    unit_m: f64,
    x_name: &str,
    y_title: &str,
    colour: Rgb,
) -> (Chart, AxisUnit) {
    let (from, to) = (profile.line.from_m, profile.line.to_m);
    let x_unit = AxisUnit::for_extent_m((to - from).abs());
    let xm = x_unit.metres();
    let chart = Chart::new(pixel_box, (from / xm, to / xm), y_range);
    chart.draw(canvas, &format!("{x_name} ({})", x_unit.name()), y_title);
    let zero = chart.to_px([0.0, 0.0])[1];
    if zero >= chart.top && zero <= chart.bottom {
        canvas.dashed_line(
            [chart.left, zero],
            [chart.right, zero],
            1.5,
            6.0,
            6.0,
            Rgb::GREY,
        );
    }
    let points: Vec<[f64; 2]> = profile
        .samples
        .iter()
        .map(|s| [s.distance_m / xm, s.height_change_m / unit_m])
        .collect();
    chart.polyline(canvas, &points, 2.5, colour);
    (chart, x_unit)
}

/// A dashed vertical line at `x` (display units) across the plot area, if inside it.
fn vertical_mark(canvas: &mut Canvas, chart: &Chart, x: f64, colour: Rgb) {
    if !(x.is_finite() && x >= chart.x_range.0 && x <= chart.x_range.1) {
        return;
    }
    let px = chart.to_px([x, chart.y_range.0])[0];
    canvas.dashed_line([px, chart.top], [px, chart.bottom], 2.0, 8.0, 6.0, colour);
}
