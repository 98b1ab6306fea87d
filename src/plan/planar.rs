//! Plane geometry of segments and rectangles (m), shared by the kernel's octree refinement
//! rule and the compiler's size estimate, which must agree to the last bit: it lives in
//! `plan` because the kernel may depend on the plan and the compiler may not depend on the
//! kernel.

pub fn point_rectangle_distance(p: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let dx = (lo[0] - p[0]).max(0.0).max(p[0] - hi[0]);
    let dy = (lo[1] - p[1]).max(0.0).max(p[1] - hi[1]);
    (dx * dx + dy * dy).sqrt()
}

pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * ab[0] - p[0], a[1] + t * ab[1] - p[1]];
    (q[0] * q[0] + q[1] * q[1]).sqrt()
}

/// Does the segment a-b cross the rectangle (Liang-Barsky clipping)?
pub fn segment_meets_rectangle(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> bool {
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for axis in 0..2 {
        let d = b[axis] - a[axis];
        if d == 0.0 {
            if a[axis] < lo[axis] || a[axis] > hi[axis] {
                return false;
            }
        } else {
            let mut ta = (lo[axis] - a[axis]) / d;
            let mut tb = (hi[axis] - a[axis]) / d;
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta);
            t1 = t1.min(tb);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Exact distance between a segment and a rectangle in the plane: zero when they meet,
/// otherwise the smallest of the endpoint-to-rectangle and corner-to-segment distances (the
/// closest pair of two disjoint convex sets has a vertex of one of them).
pub fn segment_rectangle_distance(s: [f64; 4], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let a = [s[0], s[1]];
    let b = [s[2], s[3]];
    if segment_meets_rectangle(a, b, lo, hi) {
        return 0.0;
    }
    let mut d = point_rectangle_distance(a, lo, hi).min(point_rectangle_distance(b, lo, hi));
    for corner in [
        [lo[0], lo[1]],
        [hi[0], lo[1]],
        [lo[0], hi[1]],
        [hi[0], hi[1]],
    ] {
        d = d.min(point_segment_distance(corner, a, b));
    }
    d
}
