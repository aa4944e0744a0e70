//! Render the figures that need only the model library (ESM Figs. S4 and S9) into a directory
//! (default `figures/`), with a placeholder provenance: `cargo run --release --example
//! model_figures -- <dir>`. The pipeline writes the real figures with their lineage.
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "figures".into()));
    let provenance = serde_json::json!({
        "instance": "example",
        "fingerprint": "none",
        "note": "rendered by examples/model_figures.rs, not by the pipeline",
        "swimopt_version": env!("CARGO_PKG_VERSION"),
    });
    for path in swimopt::figures::model_figures::render_model_figures(&dir, &provenance)? {
        println!("{}", path.display());
    }
    Ok(())
}
