//! The cartesian grid of cases over the axes, each with the `--set` overrides that make it.

use super::axes::Axis;
use crate::Override;

/// One grid point: its values (SI, in axis order) and the overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseSpec {
    pub index: usize,
    /// Index into each axis's values.
    pub grid_index: Vec<usize>,
    pub values_si: Vec<f64>,
    /// The base `--set`s followed by one override per axis.
    pub overrides: Vec<Override>,
}

/// The cartesian grid of the axes, the first axis varying slowest.
pub fn grid(axes: &[Axis], base: &[Override]) -> Vec<CaseSpec> {
    let total: usize = axes.iter().map(|a| a.values_si.len()).product();
    (0..total)
        .map(|index| {
            let mut rest = index;
            let mut grid_index = vec![0; axes.len()];
            for (a, axis) in axes.iter().enumerate().rev() {
                let n = axis.values_si.len();
                grid_index[a] = rest % n;
                rest /= n;
            }
            let values_si = axes
                .iter()
                .zip(&grid_index)
                .map(|(axis, &k)| axis.values_si[k])
                .collect();
            let mut overrides = base.to_vec();
            for (axis, &k) in axes.iter().zip(&grid_index) {
                overrides.push(Override {
                    name: axis.name.clone(),
                    value: axis.set_text(k),
                });
            }
            CaseSpec {
                index,
                grid_index,
                values_si,
                overrides,
            }
        })
        .collect()
}
