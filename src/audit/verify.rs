//! `swimopt verify`: re-hash every artefact of a lineage against its manifest, the published
//! files against their recorded hashes and the data files against the hashes their readers'
//! fingerprints hold; optionally re-run randomly chosen instances in a temporary project and
//! check that they reproduce bit for bit.

use super::lineage::Lineage;
use super::{io_err, AuditError};
use crate::pipeline::code::CodeFingerprints;
use crate::pipeline::fingerprint::sha256_hex;
use crate::pipeline::ops::{self, RunOptions};
use crate::pipeline::plan::MISSING_DATA;
use crate::pipeline::progress::Mode;
use crate::pipeline::record::InstanceStatus;
use crate::pipeline::store::{ArtefactFormat, Store};
use crate::study::{self, SessionOptions};
use rand::seq::index::sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// One mismatch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The file (a path) or instance concerned.
    pub file: String,
    /// What is wrong.
    pub message: String,
}

/// What was checked.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Instances whose manifests were checked.
    pub instances: usize,
    /// Files hashed.
    pub files: usize,
    /// Mismatches.
    pub problems: Vec<Problem>,
}

fn hash_file(p: &Path) -> Result<String, String> {
    fs::read(p)
        .map(|b| sha256_hex(&b))
        .map_err(|e| e.to_string())
}

/// Check every instance of `lin`: the manifest's fingerprint against its parts and directory,
/// each stored artefact, each data file (in `project_root`) and each published file. A
/// published file is checked at `project_root/<publish_to>`, unless one of `given` (figure files
/// named on the command line) has its file name, in which case that file is checked instead.
pub fn check(store: &Store, project_root: &Path, lin: &Lineage, given: &[PathBuf]) -> Report {
    let mut r = Report::default();
    let mut problem = |file: String, message: String| r.problems.push(Problem { file, message });
    let mut files = 0;
    for n in &lin.nodes {
        let m = &n.manifest;
        let dir = store.object_dir(&m.fingerprint);
        if m.parts.hash() != m.fingerprint {
            problem(
                dir.join("manifest.json").display().to_string(),
                format!("{}: its fingerprint does not match its parts", m.spec.id),
            );
        }
        for (name, a) in &m.artefacts {
            let p = dir.join(name);
            files += 1;
            match hash_file(&p) {
                Ok(h) if h == a.sha256 => {}
                Ok(h) => problem(
                    p.display().to_string(),
                    format!("{}: sha256 {h}, manifest says {}", m.spec.id, a.sha256),
                ),
                Err(e) => problem(p.display().to_string(), format!("{}: {e}", m.spec.id)),
            }
            if a.format != ArtefactFormat::Published {
                continue;
            }
            let Some(rel) = &a.publish_to else { continue };
            let file_name = rel.rsplit('/').next().unwrap_or(rel);
            let target = given
                .iter()
                .find(|g| {
                    g.file_name()
                        .is_some_and(|f| f.to_string_lossy() == file_name)
                })
                .cloned()
                .unwrap_or_else(|| project_root.join(rel));
            files += 1;
            match hash_file(&target) {
                Ok(h) if h == a.sha256 => {}
                Ok(h) => problem(
                    target.display().to_string(),
                    format!(
                        "published file of {}: sha256 {h}, recorded {} (edited or from another run)",
                        m.spec.id, a.sha256
                    ),
                ),
                Err(e) => problem(
                    target.display().to_string(),
                    format!("published file of {}: {e}", m.spec.id),
                ),
            }
        }
    }
    for (rel, h) in lin.data_files() {
        if h == MISSING_DATA {
            continue;
        }
        let p = project_root.join(&rel);
        files += 1;
        match hash_file(&p) {
            Ok(now) if now == h => {}
            Ok(now) => problem(
                p.display().to_string(),
                format!("data file: sha256 {now}, the lineage read {h} (changed since)"),
            ),
            Err(e) => problem(p.display().to_string(), format!("data file: {e}")),
        }
    }
    r.instances = lin.nodes.len();
    r.files = files;
    r
}

/// The result of recomputing one instance.
#[derive(Debug, Clone)]
pub struct Recomputed {
    /// Instance id.
    pub id: String,
    /// Its recorded fingerprint.
    pub fingerprint: String,
    /// Artefacts compared.
    pub artefacts: usize,
    /// `Ok` when every artefact is bit-identical; else what differs or why it could not run.
    pub outcome: Result<(), String>,
}

/// Which `k` nodes of `lin` to recompute: chosen at random (seeded) among the nodes upstream
/// of the roots, or among all nodes when the roots have no upstream.
pub fn choose(lin: &Lineage, k: usize, seed: u64) -> Vec<usize> {
    let upstream: Vec<usize> = (0..lin.nodes.len())
        .filter(|i| !lin.roots.contains(i))
        .collect();
    let pool = if upstream.is_empty() {
        (0..lin.nodes.len()).collect()
    } else {
        upstream
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut picked: Vec<usize> = sample(&mut rng, pool.len(), k.min(pool.len()))
        .into_iter()
        .map(|i| pool[i])
        .collect();
    picked.sort();
    picked
}

/// Where to recompute: the config and profile of the run, the code fingerprints in force.
pub struct RecomputeSetup<'a> {
    /// The config file.
    pub config: &'a Path,
    /// Its profile.
    pub profile: Option<&'a str>,
    /// Code fingerprints (normally the binary's).
    pub code: CodeFingerprints,
    /// The project root (data files are read from it).
    pub project_root: &'a Path,
}

/// Re-run node `i` of `lin` with the engine's `run-instance` in a temporary project (a copy of
/// the config, of the lineage's data files, and a store holding copies of its upstream
/// instances), then compare every artefact's SHA-256 with the original's.
pub fn recompute(
    store: &Store,
    lin: &Lineage,
    i: usize,
    s: &RecomputeSetup,
) -> Result<Recomputed, AuditError> {
    let node = &lin.nodes[i];
    let m = &node.manifest;
    let tmp = tempfile::tempdir().map_err(io_err(Path::new("(temporary directory)")))?;
    let config_name = s
        .config
        .file_name()
        .unwrap_or_else(|| "pipeline.yaml".as_ref());
    let config = tmp.path().join(config_name);
    fs::copy(s.config, &config).map_err(io_err(s.config))?;
    for rel in lin.data_files().keys() {
        let src = s.project_root.join(rel);
        if src.exists() {
            let dst = tmp.path().join(rel);
            if let Some(p) = dst.parent() {
                fs::create_dir_all(p).map_err(io_err(p))?;
            }
            fs::copy(&src, &dst).map_err(io_err(&src))?;
        }
    }
    let store_dir = tmp.path().join(".swimopt");
    let tmp_store = Store::open(&store_dir)?;
    for j in lin.ancestors(i) {
        let fp = lin.nodes[j].fingerprint();
        copy_dir(&store.object_dir(fp), &tmp_store.object_dir(fp))?;
    }
    let done = |outcome: Result<(), String>, artefacts: usize| {
        Ok(Recomputed {
            id: m.spec.id.clone(),
            fingerprint: m.fingerprint.clone(),
            artefacts,
            outcome,
        })
    };
    let session = match study::open(SessionOptions {
        config: &config,
        store: Some(&store_dir),
        profile: s.profile,
        code: s.code.clone(),
    }) {
        Ok(x) => x,
        Err(e) => return done(Err(format!("cannot load the config: {e}")), 0),
    };
    let opts = RunOptions {
        jobs: 1,
        only: Vec::new(),
        cancel: Arc::new(AtomicBool::new(false)),
        mode: Mode::Quiet,
    };
    let report = match ops::run_instance(&session, &m.spec.id, &opts) {
        Ok(r) => r,
        Err(e) => return done(Err(format!("cannot run it: {e}")), 0),
    };
    let Some(e) = report.record.instances.iter().find(|e| e.id == m.spec.id) else {
        return done(Err("the run did not reach it".into()), 0);
    };
    if e.fingerprint.as_deref() != Some(m.fingerprint.as_str()) {
        let why = e
            .parts
            .as_ref()
            .map(|p| {
                p.dirty_reasons(&m.parts)
                    .iter()
                    .map(|r| r.to_string())
                    .collect::<Vec<_>>()
                    .join("; ")
            })
            .unwrap_or_else(|| e.error.clone().unwrap_or_default());
        return done(
            Err(format!(
                "under this binary, config and profile it has another fingerprint ({why}); \
                 not comparable"
            )),
            0,
        );
    }
    if e.status != InstanceStatus::Executed {
        return done(
            Err(format!(
                "{:?}{}",
                e.status,
                e.error
                    .as_ref()
                    .map(|x| format!(": {x}"))
                    .unwrap_or_default()
            )),
            0,
        );
    }
    let mut diffs = Vec::new();
    for (name, a) in &m.artefacts {
        match e.artefacts.get(name) {
            Some(b) if b.sha256 == a.sha256 => {}
            Some(b) => diffs.push(format!(
                "{name}: sha256 {} ≠ recorded {}",
                b.sha256, a.sha256
            )),
            None => diffs.push(format!("{name}: not produced")),
        }
    }
    for name in e.artefacts.keys().filter(|k| !m.artefacts.contains_key(*k)) {
        diffs.push(format!("{name}: produced but not recorded"));
    }
    done(
        if diffs.is_empty() {
            Ok(())
        } else {
            Err(diffs.join("; "))
        },
        m.artefacts.len(),
    )
}

fn copy_dir(src: &Path, dst: &Path) -> Result<(), AuditError> {
    fs::create_dir_all(dst).map_err(io_err(dst))?;
    for e in fs::read_dir(src).map_err(io_err(src))? {
        let e = e.map_err(io_err(src))?;
        let to = dst.join(e.file_name());
        if e.file_type().map_err(io_err(&e.path()))?.is_dir() {
            copy_dir(&e.path(), &to)?;
        } else {
            fs::copy(e.path(), &to).map_err(io_err(&e.path()))?;
        }
    }
    Ok(())
}
