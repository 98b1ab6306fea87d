//! Why a study cannot be made or run, with what to try.

use crate::kernel::run::KernelError;

/// Why a study cannot be made or run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{what}")]
    Settings { what: String, help: String },
    #[error("level {level}: {source}")]
    Kernel {
        level: usize,
        #[source]
        source: KernelError,
    },
    #[error("level {level}: cannot count the octree: {what}")]
    Estimate { level: usize, what: String },
    #[error("the analytic reference cannot be computed: {0}")]
    Reference(String),
}

impl StudyError {
    /// What to try.
    pub fn help(&self) -> String {
        match self {
            StudyError::Settings { help, .. } => help.clone(),
            StudyError::Kernel { source, .. } => source.help().to_string(),
            StudyError::Estimate { .. } => {
                "check the resolution against the domain size, or use fewer or coarser levels"
                    .into()
            }
            StudyError::Reference(_) => {
                "the Eagar-Tsai reference needs a moving laser-on segment and positive properties"
                    .into()
            }
        }
    }
}

pub(super) fn settings_error(what: impl Into<String>, help: impl Into<String>) -> StudyError {
    StudyError::Settings {
        what: what.into(),
        help: help.into(),
    }
}
