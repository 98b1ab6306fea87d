//! The process-map rules: which regime a case's melt pool is in, and the layer thickness
//! lack of fusion is judged against.
//!
//! Regime criteria (flags, not modelled physics): lack of fusion when the melt-pool depth is
//! below the layer thickness; keyhole risk when depth / width > 0.5 (the pool deeper than its
//! half width, the usual conduction-to-keyhole criterion, e.g. King et al. 2014, J. Mater.
//! Process. Technol. 214, 2915) or when the peak temperature exceeds the material's boiling
//! point; conduction mode when there is a melt pool and no keyhole risk. The kernel models no
//! evaporation, recoil or melt flow, so the depth of a keyhole-risk case is the conduction
//! model's, not a keyhole's.

use super::compiled::CompiledCase;
use serde::Serialize;

/// Depth / width above which a pool is flagged as keyhole risk.
pub const KEYHOLE_DEPTH_TO_WIDTH: f64 = 0.5;

/// Layer thickness for the lack-of-fusion flag when neither the user nor the recipe gives
/// one, m.
pub const DEFAULT_LAYER_THICKNESS_M: f64 = 50e-6;

/// Where the lack-of-fusion layer thickness came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LayerThicknessSource {
    /// `--layer-thickness`.
    Flag,
    /// The recipe's hatching (`layer_thickness = ...`).
    Recipe,
    /// Neither gave one: [`DEFAULT_LAYER_THICKNESS_M`].
    Default,
}

/// The layer thickness to flag lack of fusion with: the flag's, else the recipe's, else 50 um.
pub fn layer_thickness(flag_m: Option<f64>, cases: &[CompiledCase]) -> (f64, LayerThicknessSource) {
    if let Some(t) = flag_m {
        return (t, LayerThicknessSource::Flag);
    }
    match cases.iter().find_map(|c| c.recipe_layer_thickness_m) {
        Some(t) => (t, LayerThicknessSource::Recipe),
        None => (DEFAULT_LAYER_THICKNESS_M, LayerThicknessSource::Default),
    }
}

/// Process regime of one case.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RegimeFlags {
    /// Depth below the layer thickness (or no melt pool at all).
    pub lack_of_fusion: bool,
    /// A melt pool without keyhole risk.
    pub conduction_mode: bool,
    pub keyhole_risk: bool,
    /// Why keyhole risk is flagged: `depth/width > 0.5`, `peak temperature above boiling`.
    pub keyhole_reasons: Vec<String>,
}

/// Flag a case from its melt pool (m), peak temperature (K), the layer thickness (m) and
/// the material's boiling point (K, when the recipe gives one).
pub fn classify(
    depth_m: f64,
    width_m: f64,
    peak_temperature_k: f64,
    layer_thickness_m: f64,
    boiling_k: Option<f64>,
) -> RegimeFlags {
    let mut reasons = Vec::new();
    if width_m > 0.0 && depth_m / width_m > KEYHOLE_DEPTH_TO_WIDTH {
        reasons.push(format!("depth/width > {KEYHOLE_DEPTH_TO_WIDTH}"));
    }
    if let Some(b) = boiling_k {
        if peak_temperature_k > b {
            reasons.push("peak temperature above boiling".to_string());
        }
    }
    let melted = depth_m > 0.0 && width_m > 0.0;
    RegimeFlags {
        lack_of_fusion: depth_m < layer_thickness_m,
        conduction_mode: melted && reasons.is_empty(),
        keyhole_risk: !reasons.is_empty(),
        keyhole_reasons: reasons,
    }
}

/// The regime criteria used.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Criteria {
    pub layer_thickness_m: f64,
    pub layer_thickness_source: LayerThicknessSource,
    pub keyhole_depth_to_width: f64,
    /// The material's boiling point, K (None: not given, so only depth/width flags keyholes).
    #[serde(rename = "boiling_K")]
    pub boiling_k: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_follow_the_criteria() {
        // 40 um deep, 120 um wide, 50 um layer: lack of fusion, conduction mode.
        let f = classify(40e-6, 120e-6, 2500.0, 50e-6, Some(3186.0));
        assert!(f.lack_of_fusion && f.conduction_mode && !f.keyhole_risk);
        // Deeper than half the width: keyhole risk, not conduction.
        let f = classify(70e-6, 120e-6, 2500.0, 50e-6, Some(3186.0));
        assert!(!f.lack_of_fusion && !f.conduction_mode && f.keyhole_risk);
        assert_eq!(f.keyhole_reasons, vec!["depth/width > 0.5".to_string()]);
        // Shallow but above boiling.
        let f = classify(55e-6, 150e-6, 3500.0, 50e-6, Some(3186.0));
        assert!(f.keyhole_risk && !f.conduction_mode && !f.lack_of_fusion);
        // No boiling point given: only the ratio counts.
        assert!(!classify(55e-6, 150e-6, 9000.0, 50e-6, None).keyhole_risk);
        // No pool.
        let f = classify(0.0, 0.0, 900.0, 50e-6, Some(3186.0));
        assert!(f.lack_of_fusion && !f.conduction_mode && !f.keyhole_risk);
    }
}
