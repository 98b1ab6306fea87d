//! Small 3x3 tensor helpers for the mechanics (nalgebra `Matrix3`, SI units as the caller's).

use glam::DVec3;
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

/// Frobenius norm of A - I. Written out (it runs for every point every substep) in the order
/// of nalgebra's `norm()`: column sums (x^2 + y^2) + z^2 added to 0 column by column, so the
/// value is the same to the bit.
pub fn distance_from_identity(a: &Mat3) -> f64 {
    let mut sum = 0.0;
    for j in 0..3 {
        let identity = |i: usize| if i == j { 1.0 } else { 0.0 };
        let x = a[(0, j)] - identity(0);
        let y = a[(1, j)] - identity(1);
        let z = a[(2, j)] - identity(2);
        sum += x * x + y * y + z * z;
    }
    sum.sqrt()
}

/// A v, rows summed left to right, written out for the substep's per-entry loops
/// (docs/decisions/0027-hand-written-hot-loop-helpers.md).
#[inline]
pub fn mat_vec(a: &Mat3, v: DVec3) -> DVec3 {
    DVec3::new(
        a[(0, 0)] * v.x + a[(0, 1)] * v.y + a[(0, 2)] * v.z,
        a[(1, 0)] * v.x + a[(1, 1)] * v.y + a[(1, 2)] * v.z,
        a[(2, 0)] * v.x + a[(2, 1)] * v.y + a[(2, 2)] * v.z,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_from_identity_is_nalgebras_norm_to_the_bit() {
        let mut x = 0.123_f64;
        for _ in 0..1000 {
            let a = Mat3::from_fn(|_, _| {
                x = (x * 7.31 + 0.377).fract();
                1.0 + 1e-3 * (x - 0.5)
            });
            assert_eq!(
                distance_from_identity(&a).to_bits(),
                (a - Mat3::identity()).norm().to_bits()
            );
        }
    }
}
