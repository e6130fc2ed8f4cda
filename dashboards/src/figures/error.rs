//! Errors of figure rendering.

use std::path::PathBuf;

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error("the embedded font could not be loaded")]
    Font,
    #[error("nothing to draw: {0}")]
    NoData(String),
    #[error("{}: unknown figure format (use .png or .svg)", path.display())]
    UnknownFormat { path: PathBuf },
    #[error("{}: {message}", path.display())]
    Write { path: PathBuf, message: String },
    #[error("drawing failed: {0}")]
    Draw(String),
}

/// Maps any plotters drawing error to [`FigureError::Draw`].
pub(crate) fn draw_err<E: std::error::Error + Send + Sync>(
    e: plotters::drawing::DrawingAreaErrorKind<E>,
) -> FigureError {
    FigureError::Draw(e.to_string())
}
