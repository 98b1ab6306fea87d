//! Why a sweep cannot be set up: a bad `--vary`, an unreadable recipe, or recipe errors.

use crate::diagnostic::Diagnostic;
use crate::{LoadError, Override, Sources};

/// Why a sweep cannot be set up.
#[derive(Debug)]
pub enum SweepError {
    /// A malformed or impossible `--vary` (or flag combination): message and what to do.
    Vary { message: String, help: String },
    /// The recipe file cannot be read.
    Load(LoadError),
    /// The recipe (or a case of it) has errors; `case` is the case index when one case's
    /// overrides caused them.
    Recipe {
        case: Option<usize>,
        overrides: Vec<Override>,
        diagnostics: Vec<Diagnostic>,
        sources: Sources,
    },
}

pub(super) fn vary_error(message: impl Into<String>, help: impl Into<String>) -> SweepError {
    SweepError::Vary {
        message: message.into(),
        help: help.into(),
    }
}

impl From<LoadError> for SweepError {
    fn from(e: LoadError) -> Self {
        SweepError::Load(e)
    }
}
