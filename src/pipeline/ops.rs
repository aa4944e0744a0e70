//! The operations behind the subcommands: each CLI verb builds options and calls one of these.

use super::code::CodeFingerprints;
use super::exec::{execute, parts_for, ExecOptions};
use super::fingerprint::{canonical_json, sha256_hex, DirtyReason};
use super::graph::{Dag, GraphError};
use super::progress::{Mode, Reporter};
use super::record::{
    git_info, host_name, new_run_id, previous_builds, read_records, referenced, write_record,
    InstanceStatus, RunRecord, RECORD_FORMAT,
};
use super::registry::Registry;
use super::store::{Lookup, Manifest, Store, StoreError};
use crate::config::{self, ConfigError, ResolvedConfig};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

/// An error of a pipeline operation.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The config is invalid (exit status 2).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The stage declarations do not form a DAG (exit status 2).
    #[error(transparent)]
    Graph(#[from] GraphError),
    /// `--only` or `run-instance` names nothing (exit status 2).
    #[error("no stage kind, instance id or fingerprint `{name}`{}", .suggestion.as_ref().map(|s| format!("; did you mean `{s}`?")).unwrap_or_default())]
    UnknownSelection {
        name: String,
        suggestion: Option<String>,
    },
    /// `run-instance` names a stage kind, not one instance (exit status 2).
    #[error("`{kind}` is a stage kind; run-instance computes one instance: give its id (e.g. `{example}`) or fingerprint")]
    KindNotInstance { kind: String, example: String },
    /// The store path is not a directory (exit status 2).
    #[error("the store {path}: {why}")]
    BadStore { path: String, why: String },
    /// `gc` found run records it cannot read: what they refer to is unknown (exit status 1).
    #[error("cannot read the run record(s) {}: gc would remove what they refer to; repair or remove them, or run `swimopt gc --ignore-unreadable-records`", .0.join("; "))]
    UnreadableRecords(Vec<String>),
    /// The store failed (exit status 1).
    #[error(transparent)]
    Store(#[from] StoreError),
}

impl PipelineError {
    /// The process exit status for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            PipelineError::Store(_) | PipelineError::UnreadableRecords(_) => 1,
            _ => 2,
        }
    }
}

/// A loaded project: the config, its DAG, the registry and the store.
pub struct Session {
    /// The resolved config.
    pub cfg: ResolvedConfig,
    /// The instance DAG.
    pub dag: Dag,
    /// The stage kinds.
    pub registry: Registry,
    /// The store.
    pub store: Store,
    /// The config file as given.
    pub config_file: PathBuf,
    /// The project root (the config file's directory): published files go below it.
    pub project_root: PathBuf,
    /// Code fingerprints in force.
    pub code: CodeFingerprints,
}

/// Where the session's files are.
pub struct SessionOptions<'a> {
    /// The config file.
    pub config: &'a Path,
    /// The store directory (`<project root>/.swimopt` when `None`).
    pub store: Option<&'a Path>,
    /// The profile.
    pub profile: Option<&'a str>,
    /// Code fingerprints (normally [`CodeFingerprints::builtin`]).
    pub code: CodeFingerprints,
}

/// A store path must be a directory or not exist yet (then the first run creates it); a file
/// or a dangling symlink there is a usage error, found before any work.
pub fn check_store_path(path: &Path) -> Result<(), PipelineError> {
    let bad = |why: &str| {
        Err(PipelineError::BadStore {
            path: path.display().to_string(),
            why: why.to_string(),
        })
    };
    match (std::fs::symlink_metadata(path), std::fs::metadata(path)) {
        (Err(_), _) => Ok(()),
        (Ok(l), Err(_)) if l.file_type().is_symlink() => {
            bad("a symbolic link to nothing (create its target or give another --store)")
        }
        (Ok(_), Ok(m)) if !m.is_dir() => bad("not a directory"),
        (Ok(_), Err(e)) => bad(&e.to_string()),
        _ => Ok(()),
    }
}

/// Load the config and build the DAG; open the store.
pub fn open(o: SessionOptions) -> Result<Session, PipelineError> {
    let registry = Registry::standard();
    let kinds = registry.kinds();
    let cfg = config::load(o.config, o.profile, &kinds)?;
    let dag = Dag::build(&cfg, &registry)?;
    let project_root = match o.config.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let store_dir = o
        .store
        .map(Path::to_path_buf)
        .unwrap_or_else(|| project_root.join(".swimopt"));
    check_store_path(&store_dir)?;
    // Created by the first run: `dag` and `status` leave no trace.
    let store = Store::at(&store_dir);
    Ok(Session {
        cfg,
        dag,
        registry,
        store,
        config_file: o.config.to_path_buf(),
        project_root,
        code: o.code,
    })
}

/// Options of `run`.
pub struct RunOptions {
    /// Parallel instances; 0 = the config's `executor.jobs`, then the number of cores.
    pub jobs: usize,
    /// Stage kinds or instance ids to run (with their upstream); empty = all.
    pub only: Vec<String>,
    /// Set by Ctrl-C.
    pub cancel: Arc<AtomicBool>,
    /// Progress display.
    pub mode: Mode,
}

/// The result of a run.
pub struct RunReport {
    /// The record written.
    pub record: RunRecord,
    /// Where.
    pub record_path: PathBuf,
}

impl RunReport {
    /// 0 ok, 1 a stage failed, 130 cancelled.
    pub fn exit_code(&self) -> i32 {
        match self.record.status.as_str() {
            "ok" => 0,
            "cancelled" => 130,
            _ => 1,
        }
    }
}

/// The error for a selection naming nothing, with the closest id or kind.
pub fn unknown_selection(session: &Session, name: &str) -> PipelineError {
    let ids: Vec<&str> = session
        .dag
        .nodes
        .iter()
        .map(|n| n.spec.id.as_str())
        .chain(session.registry.kinds())
        .collect();
    PipelineError::UnknownSelection {
        name: name.to_string(),
        suggestion: config::error::closest(name, ids),
    }
}

fn jobs_for(session: &Session, jobs: usize) -> usize {
    if jobs > 0 {
        jobs
    } else if session.cfg.executor.jobs > 0 {
        session.cfg.executor.jobs
    } else {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    }
}

/// `swimopt run`: bring the selected instances up to date, write a run record.
pub fn run(session: &Session, o: &RunOptions) -> Result<RunReport, PipelineError> {
    let selected = session
        .dag
        .select(&o.only)
        .map_err(|name| unknown_selection(session, &name))?;
    let reuse_only = vec![false; selected.len()];
    run_selection(
        session,
        "run",
        selected,
        reuse_only,
        jobs_for(session, o.jobs),
        o,
    )
}

/// `swimopt run-instance`: compute one instance (by id or fingerprint prefix) whose inputs are
/// already in the store; for cluster executors.
pub fn run_instance(
    session: &Session,
    selector: &str,
    o: &RunOptions,
) -> Result<RunReport, PipelineError> {
    let target = match session.dag.find(selector) {
        Some(i) => i,
        None => {
            let st = status(session)?;
            let hits: Vec<usize> = st
                .iter()
                .enumerate()
                .filter(|(_, s)| {
                    selector.len() >= 8
                        && s.fingerprint
                            .as_deref()
                            .is_some_and(|f| f.starts_with(selector))
                })
                .map(|(i, _)| i)
                .collect();
            match hits.as_slice() {
                [i] => *i,
                _ => {
                    if let Some(n) = session.dag.nodes.iter().find(|n| n.spec.kind == selector) {
                        return Err(PipelineError::KindNotInstance {
                            kind: selector.to_string(),
                            example: n.spec.id.clone(),
                        });
                    }
                    return Err(unknown_selection(session, selector));
                }
            }
        }
    };
    let n = session.dag.nodes.len();
    let mut selected = vec![false; n];
    let mut reuse_only = vec![false; n];
    selected[target] = true;
    for j in session.dag.ancestors(target) {
        selected[j] = true;
        reuse_only[j] = true;
    }
    run_selection(session, "run-instance", selected, reuse_only, 1, o)
}

fn run_selection(
    session: &Session,
    command: &str,
    selected: Vec<bool>,
    reuse_only: Vec<bool>,
    jobs: usize,
    o: &RunOptions,
) -> Result<RunReport, PipelineError> {
    let t0 = Instant::now();
    let (run_id, started) = new_run_id();
    session.store.create()?;
    let _store_lock = session.store.lock_store(false)?;
    session.store.clean_stale()?;
    let (records, warnings) = read_records(&session.store);
    let previous = previous_builds(&records);
    let total = selected.iter().filter(|&&s| s).count();
    let reporter = Reporter::new(o.mode, total);
    for w in warnings {
        reporter.warn(&format!("unreadable run record skipped: {w}"));
    }
    let (git_commit, git_dirty) = git_info(&session.project_root);
    let host = host_name();
    let exec = ExecOptions {
        jobs,
        selected,
        reuse_only,
        cancel: Arc::clone(&o.cancel),
        code: session.code.clone(),
        project_root: session.project_root.clone(),
        git_commit: git_commit.clone(),
        host: host.clone(),
    };
    let entries = execute(
        &session.dag,
        &session.registry,
        &session.store,
        &previous,
        &exec,
        &reporter,
    );
    reporter.finish();
    session.store.clean_stale()?;
    let status = if entries
        .iter()
        .any(|e| e.status == InstanceStatus::Cancelled)
    {
        "cancelled"
    } else if entries
        .iter()
        .any(|e| matches!(e.status, InstanceStatus::Failed | InstanceStatus::Skipped))
    {
        "failed"
    } else {
        "ok"
    };
    let record = RunRecord {
        format: RECORD_FORMAT,
        id: run_id,
        command: command.to_string(),
        started_utc: started,
        wall_s: t0.elapsed().as_secs_f64(),
        status: status.to_string(),
        profile: session.cfg.profile.clone(),
        config_file: session.config_file.display().to_string(),
        config_hash: config_hash(&session.cfg),
        code_fingerprints: session.code.all().clone(),
        swimopt_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit,
        git_dirty,
        host,
        jobs,
        instances: entries,
    };
    // Figure sidecars carry the run id, so they are written per run, outside the store.
    if let Err(e) = super::sidecar::write_sidecars(&session.store, &record, &session.project_root) {
        reporter.warn(&format!("figure provenance sidecars: {e}"));
    }
    let record_path = write_record(&session.store, &record)?;
    Ok(RunReport {
        record,
        record_path,
    })
}

/// SHA-256 of the resolved config's canonical JSON.
pub fn config_hash(cfg: &ResolvedConfig) -> String {
    sha256_hex(canonical_json(&cfg.to_json()).as_bytes())
}

/// The state of an instance, as `status` reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// In the store and verified.
    Fresh,
    /// Built before with different parts (or gone from the store).
    Stale,
    /// Never built.
    Missing,
    /// In the store but failing verification.
    Corrupt,
    /// Depends on an instance that will be recomputed: its fingerprint is not known until then
    /// (it may stay fresh through early cutoff).
    Pending,
}

impl State {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            State::Fresh => "fresh",
            State::Stale => "stale",
            State::Missing => "missing",
            State::Corrupt => "corrupt",
            State::Pending => "pending",
        }
    }
}

/// One line of `status`.
#[derive(Debug, Clone)]
pub struct StatusLine {
    /// Instance id.
    pub id: String,
    /// Its state.
    pub state: State,
    /// Its fingerprint, when computable now.
    pub fingerprint: Option<String>,
    /// Why it is not fresh.
    pub reasons: Vec<String>,
}

/// `swimopt status`: what is fresh, stale, missing, and why; one line per DAG node.
pub fn status(session: &Session) -> Result<Vec<StatusLine>, PipelineError> {
    let (records, _) = read_records(&session.store);
    let previous = previous_builds(&records);
    let dag = &session.dag;
    let mut manifests: Vec<Option<Manifest>> = vec![None; dag.nodes.len()];
    let mut out: Vec<StatusLine> = Vec::new();
    for i in 0..dag.nodes.len() {
        let node = &dag.nodes[i];
        let waiting: Vec<&str> = node
            .inputs
            .iter()
            .filter(|&&j| manifests[j].is_none())
            .map(|&j| dag.nodes[j].spec.id.as_str())
            .collect();
        if !waiting.is_empty() {
            out.push(StatusLine {
                id: node.spec.id.clone(),
                state: State::Pending,
                fingerprint: None,
                reasons: vec![format!(
                    "waits on {} (may stay fresh by early cutoff)",
                    waiting.join(", ")
                )],
            });
            continue;
        }
        let refs: Vec<&Manifest> = node
            .inputs
            .iter()
            .map(|&j| manifests[j].as_ref().expect("checked"))
            .collect();
        let parts = parts_for(
            dag,
            &session.registry,
            &session.code,
            &session.project_root,
            i,
            &refs,
        );
        let fp = parts.hash();
        let (state, reasons) = match session.store.lookup(&fp) {
            Lookup::Valid(m) => {
                manifests[i] = Some(*m);
                (State::Fresh, Vec::new())
            }
            Lookup::Corrupt(p) => (
                State::Corrupt,
                vec![DirtyReason::Corrupt { problems: p }.to_string()],
            ),
            Lookup::Missing => match previous.get(&node.spec.id) {
                Some(old) => {
                    let r = parts.dirty_reasons(old);
                    let r = if r.is_empty() {
                        vec![DirtyReason::NotInStore]
                    } else {
                        r
                    };
                    (State::Stale, r.iter().map(|r| r.to_string()).collect())
                }
                None => (State::Missing, vec![DirtyReason::NeverBuilt.to_string()]),
            },
        };
        out.push(StatusLine {
            id: node.spec.id.clone(),
            state,
            fingerprint: Some(fp),
            reasons,
        });
    }
    Ok(out)
}

/// What `gc` removed (or would).
pub struct GcReport {
    /// (fingerprint, bytes).
    pub removed: Vec<(String, u64)>,
    /// Stored instances kept.
    pub kept: usize,
}

/// `swimopt gc`: remove stored instances no run record refers to. An unreadable record stops
/// it (what it refers to is unknown) unless `ignore_unreadable`.
pub fn gc(
    store_dir: &Path,
    dry_run: bool,
    ignore_unreadable: bool,
) -> Result<GcReport, PipelineError> {
    check_store_path(store_dir)?;
    let store = Store::open(store_dir)?;
    let _lock = store.lock_store(true)?;
    let (records, unreadable) = read_records(&store);
    if !unreadable.is_empty() && !ignore_unreadable {
        return Err(PipelineError::UnreadableRecords(unreadable));
    }
    let keep = referenced(&records);
    let removed = store.gc(&keep, dry_run)?;
    let kept = store.objects_list()?.len() - if dry_run { removed.len() } else { 0 };
    Ok(GcReport { removed, kept })
}
