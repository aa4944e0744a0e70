//! Provenance sidecars of published figures: `<dir>/<name>.provenance.json` next to
//! `<name>.png` and `<name>.svg`, written after a run (provenance contract, part 2).
//!
//! A figure instance stores the provenance it embedded in its images as its `provenance` JSON
//! artefact (instance, fingerprint, swimopt version, code fingerprint, lineage: deterministic,
//! no run-specific field). The sidecar adds what may change from run to run: the run id, the
//! published files' SHA-256, git commit and dirtiness, Cargo.lock's hash, the profile, the
//! config hash, and each lineage entry's wall and CPU time (from its manifest's build record:
//! the run that computed it, which for a fresh instance is an earlier run). Sidecars are not
//! store artefacts, so they never enter a fingerprint.

use crate::pipeline::code::CARGO_LOCK_SHA256;
use crate::pipeline::record::RunRecord;
use crate::pipeline::registry::AfterRun;
use crate::pipeline::store::{write_atomic, Store};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// The run observer that writes the sidecars ([`write_sidecars`]).
pub const SIDECARS_OBSERVER: AfterRun = AfterRun {
    name: "figure provenance sidecars",
    write: |store, record, root| write_sidecars(store, record, root).map(|_| ()),
};

/// Write the sidecar of every figure (an instance that published a `<name>.png` and a
/// `<name>.svg` and has a `provenance` JSON artefact) of `record` that is in the store.
/// Returns the sidecar paths (relative to `project_root`).
pub fn write_sidecars(
    store: &Store,
    record: &RunRecord,
    project_root: &Path,
) -> Result<Vec<String>, String> {
    let mut written = Vec::new();
    for entry in &record.instances {
        let Some(fp) = &entry.fingerprint else {
            continue;
        };
        if !entry.artefacts.contains_key("provenance.json") {
            continue;
        }
        let Ok(manifest) = store.read_manifest(fp) else {
            continue;
        };
        // <dir>/<name>.png and <dir>/<name>.svg published by the same instance.
        let published: BTreeMap<&str, &str> = manifest
            .artefacts
            .values()
            .filter_map(|a| a.publish_to.as_deref().map(|p| (p, a.sha256.as_str())))
            .collect();
        let path = store.object_dir(fp).join("provenance.json");
        let embedded: Value = std::fs::read(&path)
            .map_err(|e| format!("{}: {e}", path.display()))
            .and_then(|b| {
                serde_json::from_slice(&b).map_err(|e| format!("{}: {e}", path.display()))
            })?;
        for (png, png_sha) in &published {
            let Some(stem) = png.strip_suffix(".png") else {
                continue;
            };
            let svg = format!("{stem}.svg");
            let Some(svg_sha) = published.get(svg.as_str()) else {
                continue;
            };
            let mut sidecar = sidecar_json(
                store, record, &entry.id, stem, &embedded, png, png_sha, &svg, svg_sha,
            );
            if let Some(obj) = sidecar.as_object_mut() {
                obj.insert("wall_s".into(), json!(manifest.build.wall_s));
                obj.insert("cpu_s".into(), json!(manifest.build.cpu_s));
            }
            let rel = format!("{stem}.provenance.json");
            let mut text = serde_json::to_string_pretty(&sidecar).map_err(|e| e.to_string())?;
            text.push('\n');
            write_atomic(&project_root.join(&rel), text.as_bytes()).map_err(|e| e.to_string())?;
            written.push(rel);
        }
    }
    Ok(written)
}

#[allow(clippy::too_many_arguments)]
fn sidecar_json(
    store: &Store,
    record: &RunRecord,
    instance: &str,
    stem: &str,
    embedded: &Value,
    png: &str,
    png_sha: &str,
    svg: &str,
    svg_sha: &str,
) -> Value {
    let file_name = |p: &str| p.rsplit('/').next().unwrap_or(p).to_string();
    let figure = file_name(stem);
    let mut files = Map::new();
    files.insert(file_name(png), json!(png_sha));
    files.insert(file_name(svg), json!(svg_sha));
    let lineage: Vec<Value> = embedded
        .get("lineage")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default()
        .into_iter()
        .map(|mut e| {
            let timing = e
                .get("fingerprint")
                .and_then(Value::as_str)
                .and_then(|fp| store.read_manifest(fp).ok())
                .map(|m| (m.build.wall_s, m.build.cpu_s));
            if let (Some((wall, cpu)), Some(obj)) = (timing, e.as_object_mut()) {
                obj.insert("wall_s".into(), json!(wall));
                obj.insert("cpu_s".into(), json!(cpu));
            }
            e
        })
        .collect();
    let mut out = Map::new();
    out.insert("run_id".into(), json!(record.id));
    out.insert("figure".into(), json!(figure));
    out.insert("instance".into(), json!(instance));
    for key in [
        "fingerprint",
        "swimopt_version",
        "code_fingerprint",
        "params",
        "data",
    ] {
        if let Some(v) = embedded.get(key) {
            out.insert(key.into(), v.clone());
        }
    }
    out.insert("files".into(), Value::Object(files));
    out.insert("git_commit".into(), json!(record.git_commit));
    out.insert("git_dirty".into(), json!(record.git_dirty));
    out.insert("cargo_lock_sha256".into(), json!(CARGO_LOCK_SHA256));
    out.insert("profile".into(), json!(record.profile));
    out.insert("config_hash".into(), json!(record.config_hash));
    out.insert("lineage".into(), Value::Array(lineage));
    Value::Object(out)
}
