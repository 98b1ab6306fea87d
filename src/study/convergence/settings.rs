//! How the levels of a study are made (`Settings`: how many, the ratio between them, how many
//! finer than the recipe, what they refine, runs per level) and the checks on them.

use super::error::{settings_error, StudyError};
use serde::Serialize;

/// Most levels a study may ask for.
pub const MAX_LEVELS: usize = 10;

/// Which refinement parameters a level scales.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Vary {
    /// Spacing and step together.
    Both,
    /// The finest spacing (and the band when scaled) only.
    Spacing,
    /// The thermal step only.
    Step,
}

/// Whether the refined band scales with the finest spacing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Band {
    /// `refine_within_m` scales with the finest spacing (geometrically similar levels).
    Scaled,
    /// `refine_within_m` stays as the recipe has it.
    Fixed,
}

/// How the levels are made.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Settings {
    /// Number of levels, 2..=`MAX_LEVELS`.
    pub levels: usize,
    /// Refinement factor between consecutive levels, > 1 (default sqrt 2).
    pub ratio: f64,
    /// How many of the levels are finer than the recipe (0: the recipe is the finest level).
    pub finer: usize,
    pub vary: Vary,
    pub band: Band,
    /// Runs per level; the wall time reported is their median.
    pub repeat: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            levels: 3,
            ratio: std::f64::consts::SQRT_2,
            finer: 0,
            vary: Vary::Both,
            band: Band::Fixed,
            repeat: 1,
        }
    }
}

/// Check the settings.
pub fn check_settings(settings: &Settings) -> Result<(), StudyError> {
    if settings.levels < 2 || settings.levels > MAX_LEVELS {
        return Err(settings_error(
            format!(
                "--levels {}: a convergence study needs 2 to {MAX_LEVELS} levels",
                settings.levels
            ),
            "use e.g. `--levels 3`",
        ));
    }
    if !(settings.ratio.is_finite() && settings.ratio > 1.0 && settings.ratio <= 4.0) {
        return Err(settings_error(
            format!(
                "--ratio {}: the refinement factor between levels must be in (1, 4]",
                settings.ratio
            ),
            "use 1.414 (sqrt 2, the default) or 2",
        ));
    }
    if settings.finer >= settings.levels {
        return Err(settings_error(
            format!(
                "--finer {}: at most {} of {} levels can be finer than the recipe",
                settings.finer,
                settings.levels - 1,
                settings.levels
            ),
            "the coarsest level is at least the recipe's resolution times the ratio",
        ));
    }
    if settings.repeat == 0 || settings.repeat > 20 {
        return Err(settings_error(
            format!("--repeat {}: use 1 to 20 runs per level", settings.repeat),
            "use `--repeat 3` for a median of three",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_are_refused() {
        for s in [
            Settings {
                levels: 0,
                ..Settings::default()
            },
            Settings {
                ratio: 1.0,
                ..Settings::default()
            },
            Settings {
                finer: 3,
                ..Settings::default()
            },
            Settings {
                repeat: 0,
                ..Settings::default()
            },
        ] {
            assert!(check_settings(&s).is_err(), "{s:?}");
        }
        assert!(check_settings(&Settings::default()).is_ok());
    }
}
