//! `swimopt diff --format html [--output FILE]`: the diff as one self-contained HTML page
//! (`swimopt::audit::diff_page`).

use std::path::Path;
use swimopt::audit::diff::Diff;
use swimopt::pipeline::store::{write_atomic, Store};

/// Render `d` (with its data overlay stamped with `stamp`) and write the page to `path`.
pub fn write(
    store: &Store,
    d: &Diff,
    stamp: &serde_json::Value,
    path: &Path,
) -> anyhow::Result<()> {
    use anyhow::Context;
    let overlay = match d.overlay() {
        Some(fig) => {
            let stamp = swimopt::figures::ProvenanceStamp::from_value(stamp)?;
            Some(swimopt::figures::render_svg(&fig, &stamp)?)
        }
        None => None,
    };
    let html = swimopt::audit::diff_page::render_diff_html(store, d, overlay.as_deref())
        .context("the diff page")?;
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("{}", dir.display()))?;
    }
    write_atomic(path, html.as_bytes())?;
    Ok(())
}
