//! Small 3x3 tensor helpers for the mechanics (nalgebra `Matrix3`, SI units as the caller's).

use nalgebra::Matrix3;

pub type Mat3 = Matrix3<f64>;

/// Deviatoric part A - tr(A)/3 I.
pub fn deviator(a: &Mat3) -> Mat3 {
    a - Mat3::identity() * (a.trace() / 3.0)
}

/// Symmetric part (A + A^T) / 2.
pub fn symmetric(a: &Mat3) -> Mat3 {
    (a + a.transpose()) * 0.5
}

/// von Mises equivalent stress sqrt(3/2 s:s) of a Cauchy stress, Pa.
pub fn von_mises(sigma: &Mat3) -> f64 {
    let s = deviator(sigma);
    (1.5 * s.component_mul(&s).sum()).sqrt()
}

/// The tensor from a row-major array.
pub fn from_rows(a: &[f64; 9]) -> Mat3 {
    Mat3::from_row_slice(a)
}

/// Row-major array of a tensor.
pub fn to_rows(a: &Mat3) -> [f64; 9] {
    [
        a[(0, 0)],
        a[(0, 1)],
        a[(0, 2)],
        a[(1, 0)],
        a[(1, 1)],
        a[(1, 2)],
        a[(2, 0)],
        a[(2, 1)],
        a[(2, 2)],
    ]
}

/// Frobenius norm of A - I.
pub fn distance_from_identity(a: &Mat3) -> f64 {
    (a - Mat3::identity()).norm()
}

/// A v, rows summed left to right (written out: `[0, 1, 2].map` was not inlined in the
/// substep's per-entry loops).
#[inline]
pub fn mat_vec(a: &Mat3, v: &[f64; 3]) -> [f64; 3] {
    [
        a[(0, 0)] * v[0] + a[(0, 1)] * v[1] + a[(0, 2)] * v[2],
        a[(1, 0)] * v[0] + a[(1, 1)] * v[1] + a[(1, 2)] * v[2],
        a[(2, 0)] * v[0] + a[(2, 1)] * v[1] + a[(2, 2)] * v[2],
    ]
}
