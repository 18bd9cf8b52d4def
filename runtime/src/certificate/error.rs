use thiserror::Error;

/// Why a set file failed its check. The message is one line: the field, then the failed
/// relation with the numbers, e.g.
/// `tightened.input.b[2]: Ū exceeds U ⊖ KZ by 1.69e-1 (stored 0.508, U ⊖ KZ allows 0.339)`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum CertificateError {
    /// A record disagrees with what the file's own vehicle record implies (the model, W_d,
    /// the envelope and inputs, the bounds of the nonlinearity, the block structure).
    #[error("{field}: {problem}")]
    Record {
        /// The offending field, e.g. `model.ad[0][2]`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
    /// An inequality of the certificate or of the tightening fails.
    #[error("{field}: {problem}")]
    Inequality {
        /// The offending field, e.g. `tube.blocks[0].alpha`.
        field: String,
        /// The inequality and by how much it fails.
        problem: String,
    },
    /// The data cannot be checked: a flat W̃, a size beyond the check's limits.
    #[error("{field}: {problem}")]
    Unusable {
        /// The offending field.
        field: String,
        /// Why it cannot be checked.
        problem: String,
    },
}

impl CertificateError {
    pub(crate) fn record(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Self::Record {
            field: field.into(),
            problem: problem.into(),
        }
    }

    pub(crate) fn inequality(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Self::Inequality {
            field: field.into(),
            problem: problem.into(),
        }
    }

    pub(crate) fn unusable(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Self::Unusable {
            field: field.into(),
            problem: problem.into(),
        }
    }

    /// The field the failure is about.
    pub fn field(&self) -> &str {
        match self {
            Self::Record { field, .. }
            | Self::Inequality { field, .. }
            | Self::Unusable { field, .. } => field,
        }
    }

    /// What failed, without the field.
    pub fn problem(&self) -> &str {
        match self {
            Self::Record { problem, .. }
            | Self::Inequality { problem, .. }
            | Self::Unusable { problem, .. } => problem,
        }
    }
}
