//! The top surface's height change at the end of a mechanics run (`output { surface_height() }`):
//! the vertical displacement u_z of the top face sampled on two lines, along the measurement
//! track's centreline and across it at 75 % of its length (the melt-pool section's station),
//! and the CSV files that hold them.
//!
//! ```text
//! u_z(X) = sum_a N_a(X) u_z,a      (m)   X on the top face, reference configuration
//! ```
//!
//! N_a are the run's shape functions at the reference position X (`ShapeEvaluator::values_at`),
//! u_a the nodal displacements: u_z(X) is the height change of the material surface point that
//! started at X (a Lagrangian profile), positive upwards. X lies exactly on the top face, where
//! only the face's nodes support it (LME face restriction): the profile interpolates the
//! top-face nodes with non-negative weights summing to one, so it never exceeds their largest
//! rise (the summary's `max_surface_rise_m`). The lines are clipped to the body's
//! top face; a symmetric plan (y >= 0 only) is sampled on its mirror image for y < 0. Without
//! a moving laser-on segment (a dwell) the "track" is the spot: both lines pass through it,
//! along x and along y.
//!
//! CSV layout (`\n` line ends, numbers that read back to the same f64):
//! `surface-height.csv`: `distance_m,x_m,y_m,height_change_m` (distance along the track from
//! its start, negative before it); `surface-height-across.csv`: `offset_m,x_m,y_m,
//! height_change_m` (offset from the centreline along the track's left normal).

use super::csv::{push_number, CsvError};
use crate::kernel::discretization::ShapeEvaluator;
use crate::measure::melt_pool::measurement_track;
use crate::plan::Plan;
use glam::{DVec2, DVec3};
use std::path::Path;

/// File names in the output folder.
pub const ALONG_CSV: &str = "surface-height.csv";
pub const ACROSS_CSV: &str = "surface-height-across.csv";
pub const PICTURE_PNG: &str = "surface-height.png";

/// Fraction of the track's length where the across profile is taken (as the melt-pool
/// section, `measure::melt_pool`), 1.
pub const ACROSS_STATION_FRACTION: f64 = 0.75;

/// Largest number of samples on one line (the step grows beyond it).
pub const MAX_SAMPLES: usize = 4001;

/// A straight line on the top face: points `origin_m + s direction` for s in [from_m, to_m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileLine {
    /// Origin (x, y, z of the top face), m.
    pub origin_m: DVec3,
    /// Unit direction in the x-y plane.
    pub direction: DVec3,
    pub from_m: f64,
    pub to_m: f64,
}

impl ProfileLine {
    pub fn at(&self, s_m: f64) -> DVec3 {
        (self.origin_m + s_m * self.direction).with_z(self.origin_m.z)
    }
}

/// One sample of a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightSample {
    /// Distance along the line from its origin, m.
    pub distance_m: f64,
    pub x_m: f64,
    pub y_m: f64,
    /// u_z, m (positive: the surface rose).
    pub height_change_m: f64,
}

/// The samples on one line (points where the shape functions gave no value are left out).
#[derive(Clone, Debug, PartialEq)]
pub struct HeightProfile {
    pub line: ProfileLine,
    pub samples: Vec<HeightSample>,
}

/// Both profiles at one time.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceHeight {
    /// Along the track; distance 0 is the track's start.
    pub along: HeightProfile,
    /// Across the track; offset 0 is the centreline.
    pub across: HeightProfile,
    /// Length of the track (0 for a dwell), m; the track runs from distance 0 to this.
    pub track_length_m: f64,
    /// Distance along the track of the across profile, m.
    pub across_station_m: f64,
    /// Simulated time of the displacements, s.
    pub time_s: f64,
}

/// Why the surface height cannot be sampled.
#[derive(Debug, thiserror::Error)]
pub enum SurfaceHeightError {
    #[error("{found} nodal displacements for {expected} nodes (was mechanics on?)")]
    Displacements { expected: usize, found: usize },
    #[error("no point of the {which} profile lies on the body's top face")]
    Empty { which: &'static str },
}

/// The along and across lines of `plan`, clipped to the top face, and (track length, across
/// station), m. Both lines reach beyond the track by half its length or five spot radii,
/// whichever is more, so the undisturbed surface around it shows.
pub fn profile_lines(plan: &Plan) -> (ProfileLine, ProfileLine, f64, f64) {
    let (lo, hi) = plan.domain.shape.bounds();
    let top_z = hi[2];
    let reach_of = |length: f64| (0.5 * length).max(5.0 * plan.laser.radius_m);
    let (start, direction, length) = match measurement_track(plan) {
        Some(track) => {
            let length = (track.end_m - track.start_m).truncate().length();
            (track.start_m, track.direction, length)
        }
        None => {
            // A dwell (or no laser-on segment): the spot of the first laser-on segment, or
            // the top face's centre.
            let spot = plan
                .scan
                .segments
                .iter()
                .find(|s| s.laser_on && s.power_w > 0.0)
                .map_or(
                    DVec3::new(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), top_z),
                    |s| DVec3::from(s.from),
                );
            (spot, DVec3::X, 0.0)
        }
    };
    let reach = reach_of(length);
    let station = ACROSS_STATION_FRACTION * length;
    let y_low = if plan.domain.symmetric_about_y0 {
        -hi[1]
    } else {
        lo[1]
    };
    let (low, high) = (DVec2::new(lo[0], y_low), DVec2::new(hi[0], hi[1]));
    let clip = |origin: DVec3, dir: DVec3, from: f64, to: f64| {
        let (from, to) = clip_to_rectangle(origin, dir, (from, to), low, high);
        ProfileLine {
            origin_m: origin.with_z(top_z),
            direction: dir,
            from_m: from,
            to_m: to,
        }
    };
    let along = clip(start, direction, -reach, length + reach);
    let centre = (start + station * direction).with_z(top_z);
    let normal = DVec3::new(-direction.y, direction.x, 0.0);
    let across = clip(centre, normal, -reach, reach);
    (along, across, length, station)
}

/// The parameter interval of `origin + s dir` (s in `range`) inside the rectangle
/// [low, high] in x and y, pulled in by 1 nm so samples stay strictly inside the body. An
/// empty result has from > to.
fn clip_to_rectangle(
    origin: DVec3,
    dir: DVec3,
    range: (f64, f64),
    low: DVec2,
    high: DVec2,
) -> (f64, f64) {
    let inset = 1e-9;
    let (mut from, mut to) = range;
    for d in 0..2 {
        let (a, b) = (low[d] + inset, high[d] - inset);
        if dir[d].abs() < 1e-12 {
            if origin[d] < a || origin[d] > b {
                return (1.0, 0.0);
            }
            continue;
        }
        let (s0, s1) = ((a - origin[d]) / dir[d], (b - origin[d]) / dir[d]);
        from = from.max(s0.min(s1));
        to = to.min(s0.max(s1));
    }
    (from, to)
}

/// Sample u_z on both lines of `plan` from the nodal displacements `displacement_m` (m, one per
/// node) through `shapes`, at a step of a quarter of the finest spacing (at most
/// [`MAX_SAMPLES`] per line). `time_s` is recorded with the result.
pub fn sample_surface_height(
    plan: &Plan,
    shapes: &dyn ShapeEvaluator,
    n_nodes: usize,
    displacement_m: &[DVec3],
    time_s: f64,
) -> Result<SurfaceHeight, SurfaceHeightError> {
    if displacement_m.len() != n_nodes {
        return Err(SurfaceHeightError::Displacements {
            expected: n_nodes,
            found: displacement_m.len(),
        });
    }
    let (along, across, track_length_m, across_station_m) = profile_lines(plan);
    let step = 0.25 * plan.resolution.finest_m;
    let symmetric = plan.domain.symmetric_about_y0;
    let mut scratch = Vec::new();
    let mut sample_line = |line: ProfileLine, which: &'static str| {
        let span = line.to_m - line.from_m;
        let mut samples = Vec::new();
        if span >= 0.0 && span.is_finite() {
            let intervals = ((span / step).ceil() as usize).clamp(1, MAX_SAMPLES - 1);
            for k in 0..=intervals {
                let s = line.from_m + span * k as f64 / intervals as f64;
                let x = line.at(s);
                let mut at = x;
                if symmetric {
                    at.y = at.y.abs();
                }
                // Exactly on the top face: the face's nodes alone support the point (LME
                // face restriction, `kernel::lme`), so u_z interpolates the surface nodes.
                if shapes.values_at(at, &mut scratch).is_err() || scratch.is_empty() {
                    continue;
                }
                let u_z: f64 = scratch
                    .iter()
                    .map(|&(a, n)| n * displacement_m[a as usize].z)
                    .sum();
                if u_z.is_finite() {
                    samples.push(HeightSample {
                        distance_m: s,
                        x_m: x.x,
                        y_m: x.y,
                        height_change_m: u_z,
                    });
                }
            }
        }
        if samples.is_empty() {
            Err(SurfaceHeightError::Empty { which })
        } else {
            Ok(HeightProfile { line, samples })
        }
    };
    Ok(SurfaceHeight {
        along: sample_line(along, "along-track")?,
        across: sample_line(across, "across-track")?,
        track_length_m,
        across_station_m,
        time_s,
    })
}

/// The CSV text of a profile; `distance_name` is the first column's name (`distance_m` or
/// `offset_m`).
pub fn profile_csv(profile: &HeightProfile, distance_name: &str) -> String {
    let mut text = String::with_capacity(32 + 80 * profile.samples.len());
    text.push_str(distance_name);
    text.push_str(",x_m,y_m,height_change_m\n");
    for s in &profile.samples {
        for (k, v) in [s.distance_m, s.x_m, s.y_m, s.height_change_m]
            .into_iter()
            .enumerate()
        {
            if k > 0 {
                text.push(',');
            }
            push_number(&mut text, v);
        }
        text.push('\n');
    }
    text
}

/// Write `surface-height.csv` and `surface-height-across.csv` into `folder`, atomically.
pub fn write_surface_height_csv(folder: &Path, height: &SurfaceHeight) -> Result<(), CsvError> {
    for (name, profile, column) in [
        (ALONG_CSV, &height.along, "distance_m"),
        (ACROSS_CSV, &height.across, "offset_m"),
    ] {
        let path = folder.join(name);
        super::atomic::write_atomic(&path, profile_csv(profile, column).as_bytes()).map_err(
            |source| CsvError::Io {
                path: path.display().to_string(),
                source,
            },
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_clipped_to_the_rectangle_and_a_parallel_line_outside_is_empty() {
        let (from, to) = clip_to_rectangle(
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            (-5.0, 5.0),
            DVec2::new(-1.0, -1.0),
            DVec2::new(2.0, 1.0),
        );
        assert!((from + 1.0).abs() < 1e-8 && (to - 2.0).abs() < 1e-8);
        let (from, to) = clip_to_rectangle(
            DVec3::new(0.0, 3.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            (-5.0, 5.0),
            DVec2::new(-1.0, -1.0),
            DVec2::new(2.0, 1.0),
        );
        assert!(from > to);
        // A diagonal through the corner region.
        let d = std::f64::consts::FRAC_1_SQRT_2;
        let (from, to) = clip_to_rectangle(
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(d, d, 0.0),
            (-9.0, 9.0),
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, 1.0),
        );
        assert!((to - 2f64.sqrt()).abs() < 1e-8 && (from + 2f64.sqrt()).abs() < 1e-8);
    }

    #[test]
    fn the_csv_has_its_header_and_reads_back() {
        let profile = HeightProfile {
            line: ProfileLine {
                origin_m: DVec3::ZERO,
                direction: DVec3::X,
                from_m: 0.0,
                to_m: 1e-4,
            },
            samples: vec![
                HeightSample {
                    distance_m: 0.0,
                    x_m: 0.0,
                    y_m: 0.0,
                    height_change_m: 1.25e-7,
                },
                HeightSample {
                    distance_m: 1e-4,
                    x_m: 1e-4,
                    y_m: 0.0,
                    height_change_m: -3e-9,
                },
            ],
        };
        let text = profile_csv(&profile, "distance_m");
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("distance_m,x_m,y_m,height_change_m"));
        let row: Vec<f64> = lines
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(row, vec![1e-4, 1e-4, 0.0, -3e-9]);
    }
}
