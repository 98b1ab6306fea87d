//! adamantine's `segment` scan path files: read.
//!
//! The layout, as adamantine's `ScanPath::load_segment_scan_path` reads it: line 1 is skipped,
//! line 2 holds the number of segments N, line 3 (a column header) is skipped, and the next N
//! lines are segments `mode x y z power_modifier parameter`, separated by spaces:
//! - mode 1, a point: the segment ends `parameter` seconds after the previous one, at (x, y, z);
//! - mode 0, a line: it ends at (x, y, z) after the distance from the previous segment's end
//!   over the speed `parameter`; the first segment must be a point.
//!
//! adamantine moves the beam linearly from the previous segment's end point to this one's over
//! the segment's time (`ScanPath::value`), so a point segment at a new position is a move
//! lasting `parameter` seconds, not a jump; the first point's beam stands still from t = 0.
//! The power is `power_modifier` times the beam's `max_power`, so the segments' `power_w` hold
//! the fractions ([`PowerIn::FractionOfLaser`]). adamantine's default units are SI (m, m/s);
//! the caller states the length unit, and speeds are read in that unit per second.
//!
//! Stricter than adamantine, so a mistake is named at its line instead of read wrong: lines
//! beyond the N segments (adamantine ignores them) and fewer than N segments are refused, as
//! are a negative or zero speed (adamantine takes the absolute value of the time) and fractions
//! outside [0, 1]. `#` comments and blank lines are skipped. Values are held to `plan::bounds`.

use crate::plan::bounds::{coordinate_problem, speed_problem, time_problem};
use crate::plan::Segment;

use super::ornl::OrnlError;
use super::LengthUnit;
#[cfg(doc)]
use super::PowerIn;

/// Read an adamantine `segment` file whose lengths are in `unit` into segments starting at
/// t = 0 s, their `power_w` the fractions of the beam's power.
pub fn read_adamantine_segments(text: &str, unit: LengthUnit) -> Result<Vec<Segment>, OrnlError> {
    let scale = unit.metres();
    let lines: Vec<&str> = text.lines().collect();
    let error = |line: usize, message: String| OrnlError { line, message };
    let count_line = lines.get(1).map(|l| l.trim()).unwrap_or("");
    let n_segments: usize = count_line.parse().map_err(|_| {
        error(
            2,
            format!(
                "the second line must hold the number of segments, found `{count_line}` (an adamantine segment file has a first line, the count, a column header, then the segments)"
            ),
        )
    })?;
    if n_segments == 0 {
        return Err(error(2, "the file declares 0 segments".into()));
    }
    let mut out: Vec<Segment> = Vec::new();
    let mut position: Option<[f64; 3]> = None;
    let mut time_s = 0.0;
    let mut read = 0usize;
    for (index, raw) in lines.iter().enumerate().skip(3) {
        let line = index + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        if read == n_segments {
            return Err(error(
                line,
                format!(
                    "the second line declares {n_segments} segments, but another follows here; adamantine reads only the first {n_segments}: correct the count or remove the extra lines"
                ),
            ));
        }
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() < 6 {
            return Err(error(
                line,
                format!(
                    "expected 6 columns `mode x y z power_modifier parameter`, found {}",
                    fields.len()
                ),
            ));
        }
        let mut numbers = [0.0; 6];
        for (k, field) in fields.iter().take(6).enumerate() {
            numbers[k] = field
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    error(
                        line,
                        format!("column {} is `{field}`, not a finite number", k + 1),
                    )
                })?;
        }
        let [mode, x, y, z, fraction, parameter] = numbers;
        let point = [x * scale, y * scale, z * scale];
        if let Some(problem) = point.iter().find_map(|&c| coordinate_problem(c)) {
            return Err(error(
                line,
                format!(
                    "a coordinate is out of range: {problem} (the file is read in {}; is that its unit?)",
                    unit_name(unit)
                ),
            ));
        }
        if !(0.0..=1.0).contains(&fraction) {
            return Err(error(
                line,
                format!(
                    "the power modifier is {fraction}; it must be between 0 and 1 (a fraction of the laser's `power`, the most hotm's beam delivers)"
                ),
            ));
        }
        let duration_s = if mode == 1.0 {
            if parameter < 0.0 {
                return Err(error(
                    line,
                    format!("a point (mode 1) needs a non-negative time, found {parameter} s"),
                ));
            }
            parameter
        } else if mode == 0.0 {
            let Some(from) = position else {
                return Err(error(
                    line,
                    "the first segment is a line (mode 0); adamantine requires a point (mode 1) first, where the beam starts".into(),
                ));
            };
            if parameter <= 0.0 {
                return Err(error(
                    line,
                    format!("a line (mode 0) needs a positive speed, found {parameter}"),
                ));
            }
            let speed_m_per_s = parameter * scale;
            if let Some(problem) = speed_problem(speed_m_per_s) {
                return Err(error(
                    line,
                    format!(
                        "the speed is out of range: {problem} (speeds are in the file's length unit per second, {}/s here)",
                        unit_name(unit)
                    ),
                ));
            }
            distance(from, point) / speed_m_per_s
        } else {
            return Err(error(
                line,
                format!("mode is `{}`; it must be 0 (line) or 1 (point)", fields[0]),
            ));
        };
        if let Some(problem) = time_problem(duration_s) {
            return Err(error(
                line,
                format!("the segment time is out of range: {problem}"),
            ));
        }
        let from = position.unwrap_or(point);
        // A segment of no time cannot deposit energy: it is a laser-off jump.
        let laser_on = fraction > 0.0 && duration_s > 0.0;
        if duration_s > 0.0 || from != point {
            out.push(Segment {
                from,
                to: point,
                start_s: time_s,
                end_s: time_s + duration_s,
                power_w: if laser_on { fraction } else { 0.0 },
                laser_on,
            });
        }
        time_s += duration_s;
        if let Some(problem) = time_problem(time_s) {
            return Err(error(
                line,
                format!("the segments up to this line last too long: {problem}"),
            ));
        }
        position = Some(point);
        read += 1;
    }
    if read < n_segments {
        return Err(error(
            lines.len().max(1),
            format!("the second line declares {n_segments} segments, but the file holds {read}"),
        ));
    }
    Ok(out)
}

fn unit_name(unit: LengthUnit) -> &'static str {
    match unit {
        LengthUnit::Metre => "m",
        LengthUnit::Millimetre => "mm",
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file written by these rules: a point of 0.1 ms at the origin with the laser off, a 1
    /// mm line at 0.5 m/s with modifier 0.8 (2 ms), then a point held 1 ms at the line's end
    /// at full power.
    const FILE: &str = "Coord\n3\nMode X Y Z Power Param\n1 0 0 0 0 0.0001\n0 0.001 0 0 0.8 0.5\n1 0.001 0 0 1 0.001\n";

    #[test]
    fn segments_times_and_fractions() {
        let segments = read_adamantine_segments(FILE, LengthUnit::Metre).unwrap();
        assert_eq!(segments.len(), 3);
        assert!(!segments[0].laser_on);
        assert!((segments[0].end_s - 1e-4).abs() < 1e-15);
        assert!(segments[1].laser_on);
        assert_eq!(segments[1].power_w, 0.8);
        assert!((segments[1].end_s - segments[1].start_s - 2e-3).abs() < 1e-12);
        assert_eq!(segments[2].from, segments[2].to);
        assert!((segments[2].end_s - 3.1e-3).abs() < 1e-12);
        assert_eq!(segments[2].power_w, 1.0);
    }

    #[test]
    fn wrong_counts_and_first_line_are_refused_at_their_line() {
        let short = FILE.replace("\n3\n", "\n4\n");
        assert!(read_adamantine_segments(&short, LengthUnit::Metre)
            .unwrap_err()
            .message
            .contains("declares 4 segments, but the file holds 3"));
        let long = FILE.replace("\n3\n", "\n2\n");
        assert_eq!(
            read_adamantine_segments(&long, LengthUnit::Metre)
                .unwrap_err()
                .line,
            6
        );
        let line_first = "x\n1\nh\n0 0.001 0 0 1 1\n";
        assert_eq!(
            read_adamantine_segments(line_first, LengthUnit::Metre)
                .unwrap_err()
                .line,
            4
        );
        let no_count = "x\nMode X Y Z\n";
        assert_eq!(
            read_adamantine_segments(no_count, LengthUnit::Metre)
                .unwrap_err()
                .line,
            2
        );
    }
}
