use thiserror::Error;

/// A figure that cannot be drawn.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlotError {
    /// Nothing to draw, or non-finite data.
    #[error("{0}")]
    Data(String),
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Backend(String),
}
