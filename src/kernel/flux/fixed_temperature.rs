//! Fixed-temperature faces: nodes lying on a face whose plan condition fixes the temperature are
//! held at that value (Dirichlet). Imposing values on boundary nodes directly is exact for the Q1
//! fixture and relies on the weak Kronecker-delta property of LME on a convex boundary
//! (docs/method.md sections 2 and 5.4). A node counts as on a face within 1e-9 times the box's
//! largest side (octree nodes lie on it exactly). Where two fixed faces meet, the lower face index
//! wins.

use crate::kernel::discretization::Discretization;
use crate::plan::Plan;

/// `(node index, held temperature K)` for every node on a fixed-temperature face, sorted by
/// node index.
pub fn fixed_nodes(plan: &Plan, disc: &Discretization) -> Vec<(u32, f64)> {
    let (lo, hi) = plan.domain.shape.bounds();
    let faces = plan.boundaries.faces();
    let scale = (0..3).map(|d| hi[d] - lo[d]).fold(0.0, f64::max);
    let tol = 1e-9 * scale;
    let mut out = Vec::new();
    for (a, x) in disc.nodes.position.iter().enumerate() {
        for (f, face) in faces.iter().enumerate() {
            let Some(t_fixed) = face.thermal.fixed_temperature_k else {
                continue;
            };
            let d = f / 2;
            let plane = if f % 2 == 0 { lo[d] } else { hi[d] };
            if (x[d] - plane).abs() <= tol {
                out.push((a as u32, t_fixed));
                break;
            }
        }
    }
    out
}
