//! Surface losses on the faces with convection (paper eq 20) or radiation (eq 21; docs/method.md
//! sections 5.2, 5.3), and evaporation from the top face (section 13): the residual
//! contribution `sum_s N_a A_s q_s(T_s)`, the tangent coefficient `A_s dq/dT` per surface point
//! (the matrix `S_ab = sum_s N_a c_s N_b`), and the convected, radiated and evaporated power
//! (and the evaporated mass rate) for the ledger, W and kg/s. Faces with a fixed temperature and
//! the symmetry plane y = 0 of a symmetric plan lose nothing; convection, radiation and
//! evaporation run only when the plan's physics lists them. Evaporation acts on the top face
//! only, the face the laser heats: hotm's other faces are cuts through a larger part or its
//! substrate and stay far below boiling.

use super::index::InverseIndex;
use crate::kernel::discretization::{Discretization, FaceId};
use crate::kernel::flux::evaporation::Evaporation;
use crate::kernel::flux::{convection, radiation};
use crate::kernel::parallel::{self, Parallelism};
use crate::plan::{Operator, Plan};

/// The surface points that lose heat, with their face coefficients.
#[derive(Clone, Debug, Default)]
pub struct SurfaceLosses {
    /// Surface point indices (rows of `surface_supports`).
    pub points: Vec<u32>,
    pub convection_w_per_m2_k: Vec<f64>,
    pub emissivity: Vec<f64>,
    pub ambient_k: Vec<f64>,
    pub index: InverseIndex,
    pub any_radiation: bool,
    /// The evaporation law of the domain material, when the plan's physics lists evaporation.
    pub evaporation: Option<Evaporation>,
    /// Per loss point: on the top face, so it evaporates (all false without evaporation).
    pub evaporates: Vec<bool>,
}

/// Per-evaluation results of the losses.
#[derive(Clone, Debug, Default)]
pub struct LossState {
    /// Temperature at each loss point, K.
    pub temperature_k: Vec<f64>,
    /// `A_s q_s`, W (convection + radiation).
    pub power_w: Vec<f64>,
    /// `A_s dq/dT`, W/K.
    pub tangent_w_per_k: Vec<f64>,
    pub convected_w: f64,
    pub radiated_w: f64,
    /// Evaporated power `sum_s A_s L_v m_dot_s`, W, and mass rate `sum_s A_s m_dot_s`, kg/s.
    pub evaporated_w: f64,
    pub evaporated_kg_per_s: f64,
    /// The hottest evaporating loss point, K (0 without evaporation).
    pub hottest_evaporating_k: f64,
}

/// Surface powers at one temperature field, W (and kg/s for the mass rate).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LossPowers {
    pub convected_w: f64,
    pub radiated_w: f64,
    pub evaporated_w: f64,
    pub evaporated_kg_per_s: f64,
}

impl LossState {
    /// The powers of this evaluation.
    pub fn powers(&self) -> LossPowers {
        LossPowers {
            convected_w: self.convected_w,
            radiated_w: self.radiated_w,
            evaporated_w: self.evaporated_w,
            evaporated_kg_per_s: self.evaporated_kg_per_s,
        }
    }
}

impl SurfaceLosses {
    pub fn build(plan: &Plan, disc: &Discretization) -> Self {
        let faces = plan.boundaries.faces();
        let convection_on = plan.physics.has(Operator::Convection);
        let radiation_on = plan.physics.has(Operator::Radiation);
        let evaporation = if plan.physics.has(Operator::Evaporation) {
            plan.materials
                .get(plan.domain.material)
                .and_then(Evaporation::of_material)
        } else {
            None
        };
        const TOP: usize = FaceId::ZMax as usize;
        let mut out = SurfaceLosses {
            evaporation,
            ..SurfaceLosses::default()
        };
        for s in 0..disc.surface.position.len() {
            let f = disc.surface.face[s] as usize;
            let th = &faces[f].thermal;
            if th.fixed_temperature_k.is_some() || (plan.domain.symmetric_about_y0 && f == 2) {
                continue;
            }
            // Operators the plan leaves out contribute nothing.
            let h_c = if convection_on {
                th.convection_w_per_m2_k.max(0.0)
            } else {
                0.0
            };
            let eps = if radiation_on {
                th.emissivity.max(0.0)
            } else {
                0.0
            };
            let evaporates = evaporation.is_some() && f == TOP;
            if h_c <= 0.0 && eps <= 0.0 && !evaporates {
                continue;
            }
            out.points.push(s as u32);
            out.evaporates.push(evaporates);
            out.convection_w_per_m2_k.push(h_c);
            out.emissivity.push(eps);
            out.ambient_k.push(th.ambient_k);
            out.any_radiation |= eps > 0.0;
        }
        out.index = InverseIndex::build(
            &disc.surface_supports,
            &out.points,
            disc.nodes.position.len(),
        );
        out
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Some loss is nonlinear in T (radiation or evaporation).
    pub fn is_nonlinear(&self) -> bool {
        self.any_radiation || self.evaporation.is_some()
    }

    /// Evaluate temperatures, powers and tangents at the loss points.
    pub fn evaluate(
        &self,
        par: Parallelism,
        disc: &Discretization,
        temperature_k: &[f64],
        st: &mut LossState,
    ) {
        let n = self.points.len();
        st.temperature_k.resize(n, 0.0);
        st.power_w.resize(n, 0.0);
        st.tangent_w_per_k.resize(n, 0.0);
        let sup = &disc.surface_supports;
        parallel::fill(par, &mut st.temperature_k, |i| {
            sup.row(self.points[i] as usize)
                .map(|k| sup.value[k] * temperature_k[sup.node[k] as usize])
                .sum()
        });
        let t_s = &st.temperature_k;
        let area = |i: usize| disc.surface.area[self.points[i] as usize];
        let conv = |i: usize| {
            convection::outward_flux(self.convection_w_per_m2_k[i], t_s[i], self.ambient_k[i])
        };
        let rad = |i: usize| radiation::outward_flux(self.emissivity[i], t_s[i], self.ambient_k[i]);
        let Some(law) = &self.evaporation else {
            parallel::fill(par, &mut st.power_w, |i| area(i) * (conv(i).0 + rad(i).0));
            parallel::fill(par, &mut st.tangent_w_per_k, |i| {
                area(i) * (conv(i).1 + rad(i).1)
            });
            st.convected_w = parallel::sum(par, n, |i| area(i) * conv(i).0);
            st.radiated_w = parallel::sum(par, n, |i| area(i) * rad(i).0);
            return;
        };
        let evaporates = &self.evaporates;
        // Mass flux and its slope, kg/(m^2 s) and kg/(m^2 s K); zero off the top face.
        let mass = |i: usize| {
            if evaporates[i] {
                law.mass_flux(t_s[i])
            } else {
                (0.0, 0.0)
            }
        };
        let l_v = law.latent_heat_j_per_kg;
        parallel::fill(par, &mut st.power_w, |i| {
            area(i) * (conv(i).0 + rad(i).0 + l_v * mass(i).0)
        });
        parallel::fill(par, &mut st.tangent_w_per_k, |i| {
            area(i) * (conv(i).1 + rad(i).1 + l_v * mass(i).1)
        });
        st.convected_w = parallel::sum(par, n, |i| area(i) * conv(i).0);
        st.radiated_w = parallel::sum(par, n, |i| area(i) * rad(i).0);
        st.evaporated_kg_per_s = parallel::sum(par, n, |i| area(i) * mass(i).0);
        st.evaporated_w = parallel::sum(par, n, |i| area(i) * l_v * mass(i).0);
        st.hottest_evaporating_k =
            parallel::max(par, n, |i| if evaporates[i] { t_s[i] } else { 0.0 });
    }

    /// Residual contribution of node `a`: sum_s N_a A_s q_s, W.
    #[inline]
    pub fn node_power(&self, disc: &Discretization, st: &LossState, a: usize) -> f64 {
        let sup = &disc.surface_supports;
        self.index
            .range(a)
            .map(|e| {
                sup.value[self.index.slot[e] as usize] * st.power_w[self.index.row[e] as usize]
            })
            .sum()
    }

    /// `(S x)_a` given per-loss-point `c_s sum_b N_b x_b` in `scratch`.
    #[inline]
    pub fn node_apply(&self, disc: &Discretization, scratch: &[f64], a: usize) -> f64 {
        let sup = &disc.surface_supports;
        self.index
            .range(a)
            .map(|e| sup.value[self.index.slot[e] as usize] * scratch[self.index.row[e] as usize])
            .sum()
    }

    /// Diagonal of S at node `a`.
    #[inline]
    pub fn node_diagonal(&self, disc: &Discretization, st: &LossState, a: usize) -> f64 {
        let sup = &disc.surface_supports;
        self.index
            .range(a)
            .map(|e| {
                sup.value[self.index.slot[e] as usize].powi(2)
                    * st.tangent_w_per_k[self.index.row[e] as usize]
            })
            .sum()
    }

    /// `scratch_i = c_i sum_b N_b x_b` at every loss point.
    pub fn gather(
        &self,
        par: Parallelism,
        disc: &Discretization,
        st: &LossState,
        x: &[f64],
        scratch: &mut Vec<f64>,
    ) {
        scratch.resize(self.points.len(), 0.0);
        let sup = &disc.surface_supports;
        parallel::fill(par, scratch, |i| {
            st.tangent_w_per_k[i]
                * sup
                    .row(self.points[i] as usize)
                    .map(|k| sup.value[k] * x[sup.node[k] as usize])
                    .sum::<f64>()
        });
    }
}
