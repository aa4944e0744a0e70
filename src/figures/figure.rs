//! What every figure is: a drawing on any plotters backend ([`Figure`]) and the figure layer's
//! errors ([`FigureError`]).

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend};
use std::path::PathBuf;

/// Errors of the figure layer.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The embedded font could not be registered with plotters.
    #[error("the embedded DejaVu Sans font could not be registered")]
    Font,
    /// A figure's input data are unusable (the message says which and why).
    #[error("invalid figure input: {0}")]
    InvalidInput(String),
    /// The provenance value lacks a field the embedded stamp needs, or has a bad one.
    #[error("provenance: {0}")]
    Provenance(String),
    /// plotters failed while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(#[from] png::EncodingError),
    /// JSON serialisation of the provenance failed.
    #[error("provenance JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// Writing an output file failed.
    #[error("writing {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for FigureError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        FigureError::Draw(e.to_string())
    }
}

/// A figure that can be drawn on any plotters backend (bitmap and SVG alike).
///
/// Implementors hold the already extracted data; `draw` must not read files or compute
/// anything but layout, so the PNG and the SVG show the same thing.
pub trait Figure {
    /// File stem, e.g. `"figs4"` → `figs4.png`, `figs4.svg`, `figs4.provenance.json`.
    fn name(&self) -> &str;
    /// Canvas size in pixels (width, height); PNGs are tagged as 300 dpi.
    fn size(&self) -> (u32, u32);
    /// Draw onto `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError>;
}
