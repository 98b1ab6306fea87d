//! Regions a hatching fills: vertices, area, containment and validation, in metres in the
//! plane z = const.

use super::{Region, ScanError};

impl Region {
    /// The boundary as polygon vertices, m (a rectangle gives its four corners,
    /// counter-clockwise from the lower left).
    pub fn vertices_m(&self) -> Vec<[f64; 2]> {
        match self {
            Region::Rect { center_m, size_m } => {
                let (hx, hy) = (0.5 * size_m[0], 0.5 * size_m[1]);
                let (cx, cy) = (center_m[0], center_m[1]);
                vec![
                    [cx - hx, cy - hy],
                    [cx + hx, cy - hy],
                    [cx + hx, cy + hy],
                    [cx - hx, cy + hy],
                ]
            }
            Region::Polygon { vertices_m } => vertices_m.clone(),
        }
    }

    /// Enclosed area, m^2 (shoelace formula; the polygon must be simple).
    pub fn area_m2(&self) -> f64 {
        polygon_area_m2(&self.vertices_m())
    }

    /// Lower-left and upper-right corners of the bounding box, m.
    pub fn bounds_m(&self) -> ([f64; 2], [f64; 2]) {
        bounds_of(&self.vertices_m())
    }

    /// True when `point_m` lies inside the region or within `tolerance_m` of its boundary.
    pub fn contains(&self, point_m: [f64; 2], tolerance_m: f64) -> bool {
        let vertices = self.vertices_m();
        point_in_polygon(&vertices, point_m)
            || distance_to_boundary_m(&vertices, point_m) <= tolerance_m
    }

    /// Refuse regions a hatching cannot fill: empty or degenerate, non-finite, or a polygon
    /// whose edges cross.
    pub fn validate(&self) -> Result<(), ScanError> {
        let vertices = self.vertices_m();
        if vertices.iter().flatten().any(|c| !c.is_finite()) {
            return Err(ScanError::Invalid(
                "region coordinates must be finite numbers".into(),
            ));
        }
        if let Region::Rect { size_m, .. } = self {
            if !(size_m[0] > 0.0 && size_m[1] > 0.0) {
                return Err(ScanError::EmptyRegion);
            }
        }
        if vertices.len() < 3 {
            return Err(ScanError::EmptyRegion);
        }
        // Crossing first: a bow tie's signed areas cancel and would look empty.
        if let Some((i, j)) = first_crossing(&vertices) {
            return Err(ScanError::Invalid(format!(
                "polygon edges {} and {} cross; a region must be a simple polygon",
                i + 1,
                j + 1
            )));
        }
        let (lo, hi) = bounds_of(&vertices);
        let scale = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        // An area that is round-off of the bounding box is a collapsed polygon.
        if scale <= 0.0 || polygon_area_m2(&vertices) <= 1e-12 * scale * scale {
            return Err(ScanError::EmptyRegion);
        }
        Ok(())
    }
}

pub(crate) fn polygon_area_m2(vertices: &[[f64; 2]]) -> f64 {
    let n = vertices.len();
    let mut twice_area = 0.0;
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        twice_area += a[0] * b[1] - b[0] * a[1];
    }
    0.5 * twice_area.abs()
}

pub(crate) fn bounds_of(vertices: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for v in vertices {
        for k in 0..2 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    (lo, hi)
}

/// Even-odd rule by ray casting along +x.
pub(crate) fn point_in_polygon(vertices: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = vertices.len();
    let mut inside = false;
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x_cross = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x_cross {
                inside = !inside;
            }
        }
    }
    inside
}

pub(crate) fn distance_to_boundary_m(vertices: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = vertices.len();
    (0..n)
        .map(|i| distance_to_segment(p, vertices[i], vertices[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// Distance from `p` to the segment `a`-`b` in the plane, m (also used to draw lines).
pub fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let ap = [p[0] - a[0], p[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let w = if len2 > 0.0 {
        ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = [ap[0] - w * ab[0], ap[1] - w * ab[1]];
    (d[0] * d[0] + d[1] * d[1]).sqrt()
}

/// The first pair of non-adjacent edges that cross and where: (edge i, edge j, the crossing
/// point, m), edge k running from vertex k to vertex k + 1 (0-based). None for a simple polygon.
pub fn self_crossing(vertices: &[[f64; 2]]) -> Option<(usize, usize, [f64; 2])> {
    let (i, j) = first_crossing(vertices)?;
    let n = vertices.len();
    let (a, b) = (vertices[i], vertices[(i + 1) % n]);
    let (c, d) = (vertices[j], vertices[(j + 1) % n]);
    // a + t (b - a) = c + u (d - c): t from the cross products (the edges are not parallel,
    // else they would not cross).
    let ab = [b[0] - a[0], b[1] - a[1]];
    let cd = [d[0] - c[0], d[1] - c[1]];
    let ac = [c[0] - a[0], c[1] - a[1]];
    let t = (ac[0] * cd[1] - ac[1] * cd[0]) / (ab[0] * cd[1] - ab[1] * cd[0]);
    Some((i, j, [a[0] + t * ab[0], a[1] + t * ab[1]]))
}

/// First pair of non-adjacent edges that intersect (edge i runs from vertex i to i + 1).
/// Quadratic in the number of vertices: regions are drawn by hand and have few.
fn first_crossing(vertices: &[[f64; 2]]) -> Option<(usize, usize)> {
    let n = vertices.len();
    for i in 0..n {
        for j in (i + 1)..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            let (c, d) = (vertices[j], vertices[(j + 1) % n]);
            if segments_intersect(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let d1 = cross(c, d, a);
    let d2 = cross(c, d, b);
    let d3 = cross(a, b, c);
    let d4 = cross(a, b, d);
    ((d1 > 0.0) != (d2 > 0.0) && d1 != 0.0 && d2 != 0.0)
        && ((d3 > 0.0) != (d4 > 0.0) && d3 != 0.0 && d4 != 0.0)
}
