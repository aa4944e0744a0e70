//! Reading a run's figures, report and DAG from the store for `index.html`, and writing it.

use super::index::{render_index, ClaimsInfo, DagNode, FigureInfo, IndexData, RunInfo};
use super::{inline_svg, relative_href, HtmlError};
use crate::figures::readme::FIGURE_KINDS;
use crate::figures::stage::Caption;
use crate::pipeline::record::{InstanceStatus, RecordEntry, RunRecord};
use crate::pipeline::registry::AfterRun;
use crate::pipeline::store::{write_atomic, Manifest, Store};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The file name of the page.
pub const INDEX_HTML: &str = "index.html";

fn done(e: &RecordEntry) -> bool {
    matches!(e.status, InstanceStatus::Executed | InstanceStatus::Fresh)
}

fn status_name(s: InstanceStatus) -> &'static str {
    match s {
        InstanceStatus::Executed => "executed",
        InstanceStatus::Fresh => "fresh",
        InstanceStatus::Failed => "failed",
        InstanceStatus::Skipped => "skipped",
        InstanceStatus::Cancelled => "cancelled",
    }
}

/// A stored JSON artefact of an instance.
fn json_artefact(store: &Store, m: &Manifest, name: &str) -> Result<Option<Value>, HtmlError> {
    if !m.artefacts.contains_key(name) {
        return Ok(None);
    }
    let p = store.object_dir(&m.fingerprint).join(name);
    let bytes =
        std::fs::read(&p).map_err(|e| HtmlError::Invalid(format!("{}: {e}", p.display())))?;
    serde_json::from_slice(&bytes)
        .map(Some)
        .map_err(|e| HtmlError::Invalid(format!("{}: {e}", p.display())))
}

/// A published file of an instance: (its path relative to the project root, the stored file).
fn published<'a>(store: &Store, m: &'a Manifest, suffix: &str) -> Option<(&'a str, PathBuf)> {
    m.artefacts.iter().find_map(|(key, a)| {
        let to = a.publish_to.as_deref()?;
        to.ends_with(suffix)
            .then(|| (to, store.object_dir(&m.fingerprint).join(key)))
    })
}

/// The directory of the figures' `README.md` published by the run's `figures_readme`
/// instance (relative to the project root), if the run has one.
fn readme_dir(store: &Store, record: &RunRecord) -> Option<(PathBuf, String)> {
    let e = record
        .instances
        .iter()
        .find(|e| e.kind == "figures_readme" && done(e))?;
    let m = store.read_manifest(e.fingerprint.as_deref()?).ok()?;
    let (to, _) = published(store, &m, "README.md")?;
    let p = Path::new(to);
    Some((
        p.parent().unwrap_or(Path::new("")).to_path_buf(),
        to.to_string(),
    ))
}

fn figure_info(
    store: &Store,
    m: &Manifest,
    page_dir: &Path,
) -> Result<Option<FigureInfo>, HtmlError> {
    let (Some((png_to, _)), Some((svg_to, svg_file))) =
        (published(store, m, ".png"), published(store, m, ".svg"))
    else {
        return Ok(None);
    };
    let name = Path::new(png_to)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| m.spec.id.clone());
    let svg_text = std::fs::read_to_string(&svg_file)
        .map_err(|e| HtmlError::Invalid(format!("{}: {e}", svg_file.display())))?;
    let caption: Option<Caption> = json_artefact(store, m, "caption.json")?
        .map(serde_json::from_value)
        .transpose()
        .map_err(|e| HtmlError::Invalid(format!("{}: caption: {e}", m.spec.id)))?;
    let prov = json_artefact(store, m, "provenance.json")?.unwrap_or(Value::Null);
    let lineage = prov
        .get("lineage")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    let seeds: BTreeSet<u64> = lineage
        .iter()
        .filter_map(|e| e.get("seed").and_then(Value::as_u64))
        .collect();
    let mut data: BTreeMap<String, String> = BTreeMap::new();
    for e in lineage.iter().chain(std::iter::once(&prov)) {
        if let Some(d) = e.get("data").and_then(Value::as_object) {
            for (k, v) in d {
                data.insert(k.clone(), v.as_str().unwrap_or("").to_string());
            }
        }
    }
    let label = caption
        .as_ref()
        .map(|c| c.title.clone())
        .unwrap_or_else(|| name.clone());
    let svg = inline_svg(
        &svg_text,
        &format!(
            "class=\"figure\" role=\"img\" aria-label=\"{}\"",
            super::attr(&label)
        ),
    )?;
    let sidecar = Path::new(png_to).with_file_name(format!("{name}.provenance.json"));
    Ok(Some(FigureInfo {
        name,
        instance: m.spec.id.clone(),
        fingerprint: m.fingerprint.clone(),
        caption,
        svg,
        png_href: relative_href(page_dir, Path::new(png_to)),
        svg_href: relative_href(page_dir, Path::new(svg_to)),
        sidecar_href: relative_href(page_dir, &sidecar),
        params: serde_json::to_value(&m.spec.params).unwrap_or(Value::Null),
        seeds: seeds.into_iter().collect(),
        data,
        lineage: lineage.len(),
        code_fingerprint: prov
            .get("code_fingerprint")
            .and_then(Value::as_str)
            .map(str::to_string),
    }))
}

fn claims_info(
    store: &Store,
    m: &Manifest,
    page_dir: &Path,
) -> Result<Option<ClaimsInfo>, HtmlError> {
    let Some(report) = json_artefact(store, m, "report.json")? else {
        return Ok(None);
    };
    let list = |k: &str| {
        report
            .get(k)
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default()
    };
    let summary = report
        .get("summary")
        .and_then(Value::as_object)
        .map(|o| {
            o.iter()
                .filter_map(|(k, v)| Some((k.clone(), v.as_u64()?)))
                .collect()
        })
        .unwrap_or_default();
    Ok(Some(ClaimsInfo {
        instance: m.spec.id.clone(),
        fingerprint: m.fingerprint.clone(),
        summary,
        claims: list("claims"),
        not_checked: list("not_checked"),
        report_href: published(store, m, "REPORT.md")
            .map(|(to, _)| relative_href(page_dir, Path::new(to))),
    }))
}

/// CPU time (user + system, all threads) of this process so far \[s\].
fn process_cpu_seconds() -> Option<f64> {
    // SAFETY: `getrusage` fills the zero-initialised struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `u` is a valid out-pointer.
    let rc = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    (rc == 0).then(|| tv(u.ru_utime) + tv(u.ru_stime))
}

/// The page's data for `record`, published in `page_dir` (relative to the project root).
pub fn index_data(
    store: &Store,
    record: &RunRecord,
    page_dir: &Path,
    readme: Option<&str>,
) -> Result<IndexData, HtmlError> {
    let mut figures = Vec::new();
    let mut claims = None;
    let mut masses: Vec<f64> = Vec::new();
    let mut run = RunInfo {
        id: record.id.clone(),
        started_utc: record.started_utc.clone(),
        status: record.status.clone(),
        profile: record.profile.clone(),
        config_hash: record.config_hash.clone(),
        git_commit: record.git_commit.clone(),
        git_dirty: record.git_dirty,
        swimopt_version: record.swimopt_version.clone(),
        host: record.host.clone(),
        jobs: record.jobs,
        wall_s: record.wall_s,
        cpu_s: process_cpu_seconds(),
        n_instances: record.instances.len(),
        ..RunInfo::default()
    };
    let mut dag = Vec::new();
    let mut by_kind: BTreeMap<usize, Vec<FigureInfo>> = BTreeMap::new();
    for e in &record.instances {
        dag.push(DagNode {
            id: e.id.clone(),
            kind: e.kind.clone(),
            status: status_name(e.status).to_string(),
            fingerprint: e.fingerprint.clone(),
            inputs: e
                .parts
                .as_ref()
                .map(|p| p.inputs.keys().cloned().collect())
                .unwrap_or_default(),
            wall_s: e.wall_s,
            evaluations: e.evaluations,
        });
        match e.status {
            InstanceStatus::Executed => {
                run.n_executed += 1;
                run.evaluations_run += e.evaluations;
            }
            InstanceStatus::Fresh => run.n_fresh += 1,
            _ => {}
        }
        if !done(e) {
            continue;
        }
        let Some(fp) = &e.fingerprint else { continue };
        let m = store.read_manifest(fp)?;
        run.evaluations_total += m.build.evaluations;
        run.compute_wall_s += m.build.wall_s;
        if let Some(x) = crate::stages::ids::mass_param(&m.spec) {
            if !masses.iter().any(|y| y.to_bits() == x.to_bits()) {
                masses.push(x);
            }
        }
        if let Some(k) = FIGURE_KINDS.iter().position(|k| *k == e.kind) {
            if let Some(f) = figure_info(store, &m, page_dir)? {
                by_kind.entry(k).or_default().push(f);
            }
        } else if e.kind == "report" {
            claims = claims_info(store, &m, page_dir)?;
        }
    }
    for (_, fs) in by_kind {
        figures.extend(fs);
    }
    masses.sort_by(f64::total_cmp);
    run.masses = masses;
    Ok(IndexData {
        run,
        figures,
        claims,
        dag,
        readme_href: readme.map(|r| relative_href(page_dir, Path::new(r))),
    })
}

/// The run observer that writes `index.html` beside the figures' README ([`write_index_html`]);
/// registered after the sidecars, whose provenance it does not read but whose files it links.
pub const INDEX_HTML_OBSERVER: AfterRun = AfterRun {
    name: "figures index.html",
    write: |store, record, root| {
        write_index_html(store, record, root)
            .map(|_| ())
            .map_err(|e| e.to_string())
    },
};

/// Write `index.html` for `record` beside the figures' `README.md` (in the profile's
/// `figures.out_dir` below `project_root`) when the run published one; returns its path
/// relative to the project root, or `None` for a run without `figures_readme` (a partial run,
/// `--only fig2`, leaves the page of the last full run alone).
pub fn write_index_html(
    store: &Store,
    record: &RunRecord,
    project_root: &Path,
) -> Result<Option<PathBuf>, HtmlError> {
    let Some((dir, readme)) = readme_dir(store, record) else {
        return Ok(None);
    };
    let data = index_data(store, record, &dir, Some(&readme))?;
    let rel = dir.join(INDEX_HTML);
    write_atomic(&project_root.join(&rel), render_index(&data).as_bytes())?;
    Ok(Some(rel))
}
