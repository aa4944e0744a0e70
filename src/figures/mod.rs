//! Figures of the paper and its ESM, rendered with plotters to PNG and SVG (issue 6).
//!
//! Layering (STYLE.md principle 10): each figure module has a **pure data-extraction function**
//! (inputs in, plain series out, tested) and a separate **renderer** that turns those series into
//! a drawing. Files are named after the paper's figure numbers (`figs4.rs` is ESM Fig. S4).
//!
//! * [`style`]: the shared look (sizes at print quality, the paper's colours, the embedded font,
//!   decade-ticked log axes, legends that avoid the data, multi-panel grids with (a)…(f) tags).
//! * [`output`]: [`FigureOutput`] renders one [`Figure`] to an in-memory RGB bitmap (PNG with
//!   provenance text chunks) and to SVG (with a `<metadata>` element), and writes both plus a
//!   `<name>.provenance.json` sidecar atomically. Provenance is *supplied by the caller* (the
//!   pipeline); nothing here computes it.
//! * [`figs4`], [`figs9`]: the two figures that need only the model library.
//!
//! Text is drawn with DejaVu Sans compiled into the binary ([`style::register_fonts`]): no
//! fontconfig, freetype or system font is used, so rendering works on a bare machine.
//!
//! `docs/figures.md` records the decisions (provenance keys, markup for subscripts, sizes,
//! legend policy) and what a new figure module has to follow.

pub mod diff;
pub mod empirical;
pub mod fig2;
pub mod fig3;
pub mod fig4;
pub mod fig5;
pub mod figs12;
pub mod figs4;
pub mod figs6;
pub mod figs8;
pub mod figs9;
pub mod figs_convergence;
pub mod output;
pub mod readme;
pub mod stage;
pub mod style;

pub use output::{render_png, render_svg, FigureOutput, ProvenanceStamp, WrittenFigure};

use crate::pipeline::registry::Registry;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend};
use std::path::{Path, PathBuf};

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

/// Write the figures that need only the model library, ESM Fig. S4 and Fig. S9 (without
/// optimal organisms), into `dir` with the paper's default settings.
///
/// `provenance` is embedded in both figures and written as their sidecars; it must hold the
/// string fields `instance` and `fingerprint` ([`ProvenanceStamp::from_value`]). Returns the paths
/// written (PNG, SVG, sidecar for each figure).
pub fn render_model_figures(
    dir: &Path,
    provenance: &serde_json::Value,
) -> Result<Vec<PathBuf>, FigureError> {
    let out = FigureOutput::new(dir);
    let s4 = figs4::FigS4::new(figs4::s4_data(&figs4::S4Params::default())?);
    let s9 = figs9::FigS9::new(figs9::s9_data(&figs9::S9Params::default(), &[])?);
    let mut paths = Vec::new();
    for written in [out.write(&s4, provenance)?, out.write(&s9, provenance)?] {
        paths.extend([written.png, written.svg, written.provenance]);
    }
    Ok(paths)
}

/// Register the figure stages (one kind per figure, each a thin adapter over its module).
pub fn register(r: &mut Registry) {
    r.register(fig2::Fig2);
    r.register(figs12::FigS12);
    r.register(fig3::Fig3Stage);
    r.register(fig4::Fig4Stage);
    r.register(fig5::Fig5Stage);
    r.register(figs4::FigS4Stage);
    r.register(figs6::FigS6Stage);
    r.register(figs8::FigS8Stage);
    r.register(readme::FiguresReadme);
    r.register(figs9::FigS9Stage);
    r.register(figs_convergence::FigConvergenceStage);
}
