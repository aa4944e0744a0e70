//! `swimopt provenance FIGURE`: which instance a figure is, and its lineage down to the data
//! files and seeds, as a text tree or JSON.

use super::figure::read_stamp;
use super::lineage::{Lineage, Resolver};
use super::runs::{is_done, Runs};
use super::{AuditError, CARGO_LOCK_SHA256};
use crate::pipeline::fingerprint::sha256_hex;
use crate::pipeline::record::RunRecord;
use crate::pipeline::store::{ArtefactFormat, Store};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// A figure, resolved to its stored instance.
#[derive(Debug, Clone)]
pub struct FigureTarget {
    /// What the user gave.
    pub arg: String,
    /// The figure instance's fingerprint.
    pub fingerprint: String,
    /// The figure file given, if a file was given.
    pub file: Option<PathBuf>,
}

/// Resolve `arg`: a PNG/SVG file (its embedded fingerprint), else the name of an instance of
/// the latest run: its id, its stage kind (when one instance has it) or the file name or stem
/// of a file it published (`fig2`, `fig2.png`, `figures/fig2.svg`).
pub fn resolve_figure(store: &Store, runs: &Runs, arg: &str) -> Result<FigureTarget, AuditError> {
    let p = Path::new(arg);
    if p.is_file() {
        let stamp = read_stamp(p)?;
        if !store
            .object_dir(&stamp.fingerprint)
            .join("manifest.json")
            .exists()
        {
            return Err(AuditError::Figure {
                path: arg.to_string(),
                message: format!(
                    "its instance {}(fingerprint {}) is not in the store {}",
                    stamp.instance.map(|i| format!("{i} ")).unwrap_or_default(),
                    stamp.fingerprint,
                    store.root().display()
                ),
            });
        }
        return Ok(FigureTarget {
            arg: arg.to_string(),
            fingerprint: stamp.fingerprint,
            file: Some(p.to_path_buf()),
        });
    }
    let latest = runs.latest(store)?;
    let done: Vec<_> = latest.instances.iter().filter(|e| is_done(e)).collect();
    let stem = |rel: &str| -> (String, String) {
        let name = rel.rsplit('/').next().unwrap_or(rel).to_string();
        let stem = name.split('.').next().unwrap_or(&name).to_string();
        (name, stem)
    };
    let by_file = |e: &&crate::pipeline::record::RecordEntry| {
        e.artefacts
            .values()
            .filter_map(|a| a.publish_to.as_deref())
            .any(|rel| {
                let (name, st) = stem(rel);
                rel == arg || name == arg || st == arg
            })
    };
    let hits: Vec<_> = match done.iter().find(|e| e.id == arg) {
        Some(e) => vec![*e],
        None => {
            let k: Vec<_> = done.iter().filter(|e| e.kind == arg).copied().collect();
            if k.is_empty() {
                done.iter().filter(|e| by_file(e)).copied().collect()
            } else {
                k
            }
        }
    };
    match hits.as_slice() {
        [e] => Ok(FigureTarget {
            arg: arg.to_string(),
            fingerprint: e
                .fingerprint
                .clone()
                .expect("done entries have fingerprints"),
            file: None,
        }),
        [] => Err(AuditError::UnknownFigure {
            name: arg.to_string(),
            run: latest.id.clone(),
            suggestion: crate::config::error::closest(
                arg,
                done.iter()
                    .filter(|e| e.artefacts.values().any(|a| a.publish_to.is_some()))
                    .map(|e| e.id.as_str()),
            ),
        }),
        many => Err(AuditError::Other(format!(
            "`{arg}` names {} instances of run {}: {}; give one id",
            many.len(),
            latest.id,
            many.iter()
                .map(|e| e.id.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// The provenance of one figure.
pub struct Provenance {
    /// The figure.
    pub target: FigureTarget,
    /// Its lineage (the figure is the root).
    pub lineage: Lineage,
    /// The latest run record in which the figure instance was built or fresh.
    pub record: Option<RunRecord>,
    /// The sidecar `<name>.provenance.json` beside the figure file, if present and parseable.
    pub sidecar: Option<Value>,
}

/// Build the provenance of `target`.
pub fn provenance(
    store: &Store,
    runs: &Runs,
    target: FigureTarget,
) -> Result<Provenance, AuditError> {
    let record = runs.latest_with(&target.fingerprint).cloned();
    let lineage = Resolver::new(store, runs)
        .lineage(std::slice::from_ref(&target.fingerprint), record.as_ref())?;
    let sidecar = target.file.as_ref().and_then(|f| {
        let name = f.file_name()?.to_string_lossy().into_owned();
        let stem = name.split('.').next()?.to_string();
        let text =
            std::fs::read_to_string(f.with_file_name(format!("{stem}.provenance.json"))).ok()?;
        serde_json::from_str::<Value>(&text).ok().filter(|v| {
            v.get("fingerprint").and_then(|x| x.as_str()) == Some(target.fingerprint.as_str())
        })
    });
    Ok(Provenance {
        target,
        lineage,
        record,
        sidecar,
    })
}

impl Provenance {
    /// The figure's node.
    pub fn root(&self) -> &super::lineage::Node {
        &self.lineage.nodes[self.lineage.roots[0]]
    }

    fn cargo_lock(&self) -> (String, &'static str) {
        match self
            .sidecar
            .as_ref()
            .and_then(|s| s.get("cargo_lock_sha256"))
            .and_then(|v| v.as_str())
        {
            Some(h) => (h.to_string(), "sidecar"),
            None => (CARGO_LOCK_SHA256.to_string(), "this binary"),
        }
    }

    /// The machine-readable form (`--json`).
    pub fn to_json(&self) -> Value {
        let root = self.root();
        let run = self.record.as_ref().map(|r| {
            json!({
                "id": r.id, "started_utc": r.started_utc, "profile": r.profile,
                "config_hash": r.config_hash, "git_commit": r.git_commit, "git_dirty": r.git_dirty,
                "swimopt_version": r.swimopt_version, "host": r.host,
            })
        });
        let (lock, lock_source) = self.cargo_lock();
        let nodes: Vec<Value> = self
            .lineage
            .nodes
            .iter()
            .map(|n| {
                let m = &n.manifest;
                let artefacts: BTreeMap<&String, Value> = m
                    .artefacts
                    .iter()
                    .map(|(k, a)| {
                        (k, json!({"sha256": a.sha256, "content_hash": a.content_hash,
                                    "bytes": a.bytes, "publish_to": a.publish_to}))
                    })
                    .collect();
                json!({
                    "id": m.spec.id, "kind": m.spec.kind, "fingerprint": m.fingerprint,
                    "params": m.parts.params, "seed": m.spec.seed,
                    "inputs": n.inputs.iter().map(|&j| self.lineage.nodes[j].id()).collect::<Vec<_>>(),
                    "data": m.parts.data, "code": m.parts.code, "artefacts": artefacts,
                    "wall_s": m.build.wall_s, "cpu_s": m.build.cpu_s,
                    "evaluations": m.build.evaluations, "host": m.build.host,
                    "created_unix": m.build.created_unix,
                    "swimopt_version": m.build.swimopt_version, "git_commit": m.build.git_commit,
                })
            })
            .collect();
        json!({
            "figure": self.target.arg,
            "file": self.target.file.as_ref().map(|f| f.display().to_string()),
            "file_sha256": self.target.file.as_ref().and_then(|f| std::fs::read(f).ok()).map(|b| sha256_hex(&b)),
            "instance": root.id(),
            "fingerprint": root.fingerprint(),
            "code_fingerprint": root.manifest.parts.code,
            "swimopt_version": root.manifest.build.swimopt_version,
            "run": run,
            "cargo_lock_sha256": lock,
            "cargo_lock_source": lock_source,
            "data_files": self.lineage.data_files(),
            "lineage": nodes,
        })
    }

    /// The text tree.
    pub fn to_text(&self) -> String {
        let root = self.root();
        let mut s = String::new();
        let _ = writeln!(s, "figure      {}", self.target.arg);
        let _ = writeln!(s, "instance    {}  {}", root.id(), root.fingerprint());
        let _ = writeln!(s, "swimopt     {}", root.manifest.build.swimopt_version);
        match &self.record {
            Some(r) => {
                let _ = writeln!(
                    s,
                    "run         {} (profile {}, config {})",
                    r.id,
                    r.profile.as_deref().unwrap_or("-"),
                    short(&r.config_hash)
                );
                let _ = writeln!(
                    s,
                    "git         {}{}",
                    r.git_commit.as_deref().unwrap_or("unknown"),
                    match r.git_dirty {
                        Some(true) => " (dirty)",
                        Some(false) => " (clean)",
                        None => "",
                    }
                );
            }
            None => {
                let _ = writeln!(s, "run         (no run record names this instance)");
            }
        }
        let (lock, src) = self.cargo_lock();
        let _ = writeln!(s, "Cargo.lock  sha256 {lock} ({src})");
        let code: Vec<String> = root
            .manifest
            .parts
            .code
            .iter()
            .map(|(g, h)| format!("{g}={}", short(h)))
            .collect();
        let _ = writeln!(s, "code        {}", code.join(" "));
        let _ = writeln!(s, "lineage ({} instances):", self.lineage.nodes.len());
        let mut shown = vec![false; self.lineage.nodes.len()];
        self.tree(self.lineage.roots[0], "", true, &mut shown, &mut s);
        s
    }

    fn tree(&self, i: usize, prefix: &str, last: bool, shown: &mut [bool], s: &mut String) {
        let n = &self.lineage.nodes[i];
        let m = &n.manifest;
        let (branch, cont) = if prefix.is_empty() && i == self.lineage.roots[0] {
            ("", "")
        } else if last {
            ("└── ", "    ")
        } else {
            ("├── ", "│   ")
        };
        let _ = writeln!(
            s,
            "{prefix}{branch}{}  {}",
            m.spec.id,
            short(&m.fingerprint)
        );
        let inner = format!("{prefix}{cont}");
        if shown[i] {
            let _ = writeln!(s, "{inner}    (shown above)");
            return;
        }
        shown[i] = true;
        let bar = if n.inputs.is_empty() {
            "    "
        } else {
            "│   "
        };
        let line = |s: &mut String, text: String| {
            let _ = writeln!(s, "{inner}{bar}{text}");
        };
        line(
            s,
            format!(
                "seed {}  wall {:.3} s  cpu {:.3} s  evaluations {}  built {} on {}",
                m.spec
                    .seed
                    .map(|x| x.to_string())
                    .unwrap_or_else(|| "-".into()),
                m.build.wall_s,
                m.build.cpu_s,
                m.build.evaluations,
                m.build.git_commit.as_deref().map(short).unwrap_or("-"),
                m.build.host
            ),
        );
        for (k, v) in &m.parts.params {
            if !k.starts_with("key.") {
                line(s, format!("param {k} = {v}"));
            }
        }
        for (f, h) in &m.parts.data {
            line(s, format!("data  {f}  sha256 {h}"));
        }
        for (f, a) in &m.artefacts {
            let to = match (&a.format, &a.publish_to) {
                (ArtefactFormat::Published, Some(p)) => format!(" → {p}"),
                _ => String::new(),
            };
            line(s, format!("file  {f}  sha256 {}{to}", a.sha256));
        }
        for (k, &j) in n.inputs.iter().enumerate() {
            self.tree(j, &inner, k + 1 == n.inputs.len(), shown, s);
        }
    }
}

/// The first 12 hex digits.
pub fn short(h: &str) -> &str {
    &h[..h.len().min(12)]
}
