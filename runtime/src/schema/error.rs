use thiserror::Error;

/// A file that cannot be read as the schema it claims.
#[derive(Debug, Error)]
pub enum SchemaError {
    /// The file could not be read.
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
    /// The extension is neither `.json` nor `.ron`.
    #[error("unknown file extension (expected .json or .ron)")]
    UnknownExtension,
    /// Malformed JSON (with line and column).
    #[error("malformed JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// Malformed RON (with line and column).
    #[error("malformed RON: {0}")]
    Ron(#[from] ron::error::SpannedError),
    /// A valid tube set file whose certificate or tightened sets fail the check of
    /// [`crate::certificate`]: names the field and the inequality.
    #[error("certificate check failed: {0}")]
    Certificate(#[from] crate::certificate::CertificateError),
    /// Well-formed but not a valid file of this schema: names the field.
    #[error("{field}: {problem}")]
    Invalid {
        /// The offending field, e.g. `h.a[3]`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}

impl SchemaError {
    pub(crate) fn invalid(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Self::Invalid {
            field: field.into(),
            problem: problem.into(),
        }
    }
}
