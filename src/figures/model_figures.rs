//! The figures that need only the model library (ESM Figs. S4 and S9 with the paper's default
//! settings), written without the pipeline: `examples/model_figures.rs` and the tests.

use super::output::FigureOutput;
use super::{figs4, figs9, FigureError};
use std::path::{Path, PathBuf};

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
