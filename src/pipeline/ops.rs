//! The operations behind the subcommands: each CLI verb builds options and calls one of these.

use super::exec::{execute, ExecOptions};
use super::fingerprint::{canonical_json, sha256_hex};
use super::host::host_name;
pub use super::plan::{State, StatusLine};
use super::progress::{Mode, Reporter};
use super::record::{
    git_info, new_run_id, previous_builds, read_records, referenced, write_record, InstanceStatus,
    RunRecord, RECORD_FORMAT,
};
use super::registry::StudyConfig;
pub use super::session::check_store_path;
pub use super::session::{PipelineError, Session};
use super::store::Store;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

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

/// `swimopt run`: bring the selected instances up to date, write a run record.
pub fn run<C: StudyConfig>(
    session: &Session<C>,
    o: &RunOptions,
) -> Result<RunReport, PipelineError> {
    let selected = session
        .dag
        .select(&o.only)
        .map_err(|name| session.unknown_selection(&name))?;
    let reuse_only = vec![false; selected.len()];
    run_selection(
        session,
        "run",
        selected,
        reuse_only,
        session.jobs(o.jobs),
        o,
    )
}

/// `swimopt run-instance`: compute one instance (by id or fingerprint prefix) whose inputs are
/// already in the store; for cluster executors.
pub fn run_instance<C: StudyConfig>(
    session: &Session<C>,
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
                    return Err(session.unknown_selection(selector));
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

fn run_selection<C: StudyConfig>(
    session: &Session<C>,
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
        profile: session.cfg.profile().map(str::to_string),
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
    // What carries the run id (e.g. figure sidecars) is written per run, outside the store.
    for observer in session.registry.observers() {
        if let Err(e) = observer.after_run(&session.store, &record, &session.project_root) {
            reporter.warn(&format!("{}: {e}", observer.name()));
        }
    }
    let record_path = write_record(&session.store, &record)?;
    Ok(RunReport {
        record,
        record_path,
    })
}

/// SHA-256 of the resolved config's canonical JSON.
pub fn config_hash(cfg: &impl StudyConfig) -> String {
    sha256_hex(canonical_json(&cfg.to_json()).as_bytes())
}

/// `swimopt status`: what is fresh, stale, missing, and why; one line per DAG node.
pub fn status<C: StudyConfig>(session: &Session<C>) -> Result<Vec<StatusLine>, PipelineError> {
    super::plan::status(session)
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
