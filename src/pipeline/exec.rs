//! Execution: instances whose inputs are done run in parallel on `jobs` worker threads. The
//! scheduler always dispatches the ready instance that comes first in the DAG's topological
//! order; since every instance is a pure function of its fingerprint's parts, the artefacts do
//! not depend on `jobs` or on timing. Each worker verifies, locks, re-verifies (another run may
//! have just stored it), loads the inputs, runs the stage and commits atomically.

use super::code::CodeFingerprints;
use super::fingerprint::{sha256_hex, DirtyReason, FingerprintParts};
use super::graph::Dag;
use super::host::thread_cpu_seconds;
use super::plan::{parts_for, reasons};
use super::progress::Reporter;
use super::record::{unix_now, InstanceStatus, RecordEntry};
use super::registry::Registry;
use super::stage::{Ctx, Inputs, LineageEntry, StageError};
use super::store::{BuildInfo, Lookup, Manifest, Store};
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Options of one execution.
pub struct ExecOptions {
    /// Parallel instances (≥ 1).
    pub jobs: usize,
    /// Selected nodes (see [`Dag::select`]).
    pub selected: Vec<bool>,
    /// Nodes that must already be in the store (not computed): for `run-instance`.
    pub reuse_only: Vec<bool>,
    /// Set by Ctrl-C.
    pub cancel: Arc<AtomicBool>,
    /// Code fingerprints.
    pub code: CodeFingerprints,
    /// Where published files go.
    pub project_root: PathBuf,
    /// git commit for manifests.
    pub git_commit: Option<String>,
    /// Host name for manifests.
    pub host: String,
}

struct Job {
    index: usize,
    parts: FingerprintParts,
    inputs: Vec<Manifest>,
    lineage: Vec<LineageEntry>,
    reasons: Vec<DirtyReason>,
}

enum Outcome {
    Fresh(Box<Manifest>),
    Executed(Box<Manifest>, Vec<DirtyReason>),
    Failed(String),
    Cancelled,
}

/// What a worker reports back: the node, its parts, the outcome, wall and CPU time \[s\] and
/// evaluations.
type Done = (usize, FingerprintParts, Outcome, f64, f64, u64);

/// Run the selected nodes; one entry per selected node, in topological order.
pub fn execute<C>(
    dag: &Dag,
    registry: &Registry<C>,
    store: &Store,
    previous: &BTreeMap<String, FingerprintParts>,
    opts: &ExecOptions,
    reporter: &Reporter,
) -> Vec<RecordEntry> {
    let n = dag.nodes.len();
    let jobs = opts.jobs.max(1);
    let mut manifests: Vec<Option<Manifest>> = vec![None; n];
    let mut entries: Vec<Option<RecordEntry>> = vec![None; n];
    let mut failed = vec![false; n];
    let (job_tx, job_rx) = mpsc::channel::<Job>();
    let job_rx = Arc::new(Mutex::new(job_rx));
    let (res_tx, res_rx) = mpsc::channel::<Done>();

    std::thread::scope(|s| {
        let mut started = 0;
        for k in 0..jobs {
            let job_rx = Arc::clone(&job_rx);
            let res_tx = res_tx.clone();
            // A thread the system refuses ends the pool there (at least one is needed); the
            // CLI caps `jobs` at config::limits::MAX_JOBS, so this is a last resort.
            let spawned = std::thread::Builder::new().spawn_scoped(s, move || loop {
                let job = {
                    let rx = job_rx.lock().expect("job queue");
                    rx.recv()
                };
                let Ok(job) = job else { break };
                let (i, parts) = (job.index, job.parts.clone());
                let (outcome, wall, cpu, evals) = work(dag, registry, store, opts, reporter, job);
                if res_tx.send((i, parts, outcome, wall, cpu, evals)).is_err() {
                    break;
                }
            });
            match spawned {
                Ok(_) => started += 1,
                Err(e) if k > 0 => {
                    reporter.warn(&format!(
                        "only {started} of {jobs} worker threads could be started: {e}"
                    ));
                    break;
                }
                Err(e) => panic!("cannot start a worker thread: {e}"),
            }
        }
        let jobs = started;
        drop(res_tx);

        // Always dispatch the ready node that comes first in topological order.
        let mut ready: BTreeSet<usize> = (0..n)
            .filter(|&i| opts.selected[i] && dag.nodes[i].inputs.is_empty())
            .collect();
        let mut running = 0usize;
        loop {
            while running < jobs && !opts.cancel.load(Ordering::Relaxed) {
                let Some(i) = ready.pop_first() else { break };
                let job = prepare(dag, registry, previous, opts, &manifests, i);
                job_tx.send(job).expect("workers are alive");
                running += 1;
            }
            if running == 0 {
                break;
            }
            let Ok((i, parts, outcome, wall, cpu, evals)) = res_rx.recv() else {
                break;
            };
            running -= 1;
            let entry = entry_of(dag, i, parts, outcome, (wall, cpu, evals), &mut manifests);
            failed[i] = entry.status == InstanceStatus::Failed;
            reporter.finished(&entry);
            entries[i] = Some(entry);
            if manifests[i].is_some() {
                for &d in &dag.nodes[i].dependants {
                    let inputs_done = dag.nodes[d].inputs.iter().all(|&j| manifests[j].is_some());
                    if opts.selected[d] && entries[d].is_none() && inputs_done {
                        ready.insert(d);
                    }
                }
            }
        }
        drop(job_tx);
    });
    finish_entries(dag, opts, entries, &failed, reporter)
}

/// The job of node `i`, whose inputs are done: its fingerprint parts, inputs, lineage and the
/// reasons it may have to be computed.
fn prepare<C>(
    dag: &Dag,
    registry: &Registry<C>,
    previous: &BTreeMap<String, FingerprintParts>,
    opts: &ExecOptions,
    manifests: &[Option<Manifest>],
    i: usize,
) -> Job {
    let inputs: Vec<Manifest> = dag.nodes[i]
        .inputs
        .iter()
        .map(|&j| manifests[j].clone().expect("inputs are done"))
        .collect();
    let refs: Vec<&Manifest> = inputs.iter().collect();
    let parts = parts_for(dag, registry, &opts.code, &opts.project_root, i, &refs);
    let lineage = dag
        .ancestors(i)
        .into_iter()
        .filter_map(|j| manifests[j].as_ref())
        .map(|m| LineageEntry {
            id: m.spec.id.clone(),
            kind: m.spec.kind.clone(),
            fingerprint: m.fingerprint.clone(),
            params: m.spec.params.clone(),
            seed: m.spec.seed,
            artefacts: m.content_hashes(),
            data: m.parts.data.clone(),
        })
        .collect();
    let reasons = reasons(previous, &dag.nodes[i].spec.id, &parts);
    Job {
        index: i,
        parts,
        inputs,
        lineage,
        reasons,
    }
}

/// The record entry of a node a worker finished; a stored result becomes its manifest.
fn entry_of(
    dag: &Dag,
    i: usize,
    parts: FingerprintParts,
    outcome: Outcome,
    (wall, cpu, evals): (f64, f64, u64),
    manifests: &mut [Option<Manifest>],
) -> RecordEntry {
    let spec = &dag.nodes[i].spec;
    let mut entry = RecordEntry {
        id: spec.id.clone(),
        kind: spec.kind.clone(),
        status: InstanceStatus::Fresh,
        fingerprint: Some(parts.hash()),
        parts: Some(parts),
        artefacts: BTreeMap::new(),
        reasons: Vec::new(),
        error: None,
        wall_s: wall,
        cpu_s: cpu,
        evaluations: evals,
    };
    match outcome {
        Outcome::Fresh(m) => {
            entry.artefacts = m.artefacts.clone();
            manifests[i] = Some(*m);
        }
        Outcome::Executed(m, reasons) => {
            entry.status = InstanceStatus::Executed;
            entry.reasons = reasons;
            entry.artefacts = m.artefacts.clone();
            manifests[i] = Some(*m);
        }
        Outcome::Failed(e) => {
            entry.status = InstanceStatus::Failed;
            entry.error = Some(e);
        }
        Outcome::Cancelled => entry.status = InstanceStatus::Cancelled,
    }
    entry
}

/// One entry per selected node in topological order; what did not run is *skipped* (an input
/// failed) or *cancelled*.
fn finish_entries(
    dag: &Dag,
    opts: &ExecOptions,
    mut entries: Vec<Option<RecordEntry>>,
    failed: &[bool],
    reporter: &Reporter,
) -> Vec<RecordEntry> {
    let cancelled = opts.cancel.load(Ordering::Relaxed);
    let mut upstream_failed = failed.to_vec();
    for i in 0..dag.nodes.len() {
        if dag.nodes[i].inputs.iter().any(|&j| upstream_failed[j]) {
            upstream_failed[i] = true;
        }
    }
    let mut out = Vec::new();
    for (i, slot) in entries.iter_mut().enumerate() {
        if !opts.selected[i] {
            continue;
        }
        let e = slot.take().unwrap_or_else(|| {
            let spec = &dag.nodes[i].spec;
            let status = if upstream_failed[i] && !cancelled {
                InstanceStatus::Skipped
            } else {
                InstanceStatus::Cancelled
            };
            let e = RecordEntry {
                id: spec.id.clone(),
                kind: spec.kind.clone(),
                status,
                fingerprint: None,
                parts: None,
                artefacts: BTreeMap::new(),
                reasons: Vec::new(),
                error: None,
                wall_s: 0.0,
                cpu_s: 0.0,
                evaluations: 0,
            };
            reporter.finished(&e);
            e
        });
        out.push(e);
    }
    out
}

fn work<C>(
    dag: &Dag,
    registry: &Registry<C>,
    store: &Store,
    opts: &ExecOptions,
    reporter: &Reporter,
    job: Job,
) -> (Outcome, f64, f64, u64) {
    let i = job.index;
    let spec = &dag.nodes[i].spec;
    let fp = job.parts.hash();
    let mut reasons = job.reasons;
    let publish = |m: &Manifest| {
        store
            .publish(m, &opts.project_root)
            .map_err(|e| e.to_string())
    };
    match store.lookup(&fp) {
        Lookup::Valid(m) => {
            return match publish(&m) {
                Ok(_) => (Outcome::Fresh(m), 0.0, 0.0, 0),
                Err(e) => (Outcome::Failed(e), 0.0, 0.0, 0),
            }
        }
        Lookup::Corrupt(problems) => {
            reporter.warn(&format!(
                "{}: stored artefacts are corrupt ({}); recomputing",
                spec.id,
                problems.join("; ")
            ));
            reasons = vec![DirtyReason::Corrupt { problems }];
        }
        Lookup::Missing => {}
    }
    if opts.reuse_only[i] {
        return (
            Outcome::Failed(format!(
                "input {} is not in the store (fingerprint {fp}); run its stage first",
                spec.id
            )),
            0.0,
            0.0,
            0,
        );
    }
    let lock = match store.lock_instance(&fp, &opts.cancel) {
        Ok(Some(l)) => l,
        Ok(None) => return (Outcome::Cancelled, 0.0, 0.0, 0),
        Err(e) => return (Outcome::Failed(e.to_string()), 0.0, 0.0, 0),
    };
    // Another run may have stored it while we waited for the lock.
    if let Lookup::Valid(m) = store.lookup(&fp) {
        return match publish(&m) {
            Ok(_) => (Outcome::Fresh(m), 0.0, 0.0, 0),
            Err(e) => (Outcome::Failed(e), 0.0, 0.0, 0),
        };
    }
    let mut loaded = Vec::with_capacity(job.inputs.len());
    for m in &job.inputs {
        match store.load(m) {
            Ok(a) => loaded.push(a),
            Err(e) => return (Outcome::Failed(e.to_string()), 0.0, 0.0, 0),
        }
    }
    let mut data = BTreeMap::new();
    for (rel, hash) in &job.parts.data {
        let bytes = match std::fs::read(opts.project_root.join(rel)) {
            Ok(b) => b,
            Err(e) => {
                return (
                    Outcome::Failed(format!("data file {rel}: {e}")),
                    0.0,
                    0.0,
                    0,
                )
            }
        };
        if sha256_hex(&bytes) != *hash {
            return (
                Outcome::Failed(format!("data file {rel} changed during the run")),
                0.0,
                0.0,
                0,
            );
        }
        data.insert(rel.clone(), bytes);
    }
    let Some(stage) = registry.get(&spec.kind) else {
        return (
            Outcome::Failed(format!("stage kind {} is not registered", spec.kind)),
            0.0,
            0.0,
            0,
        );
    };
    reporter.started(&spec.id);
    let ctx = Ctx::new(spec, &fp, &job.lineage, &data, reporter, &opts.cancel);
    let inputs = Inputs::new(loaded);
    let (t0, c0) = (Instant::now(), thread_cpu_seconds());
    // A panicking stage fails its instance, not the run.
    let result =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| stage.run(&ctx, &inputs)))
            .unwrap_or_else(|p| {
                let msg = p
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| p.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "(no message)".into());
                Err(StageError::Failed(format!("stage panicked: {msg}")))
            });
    let (wall, cpu) = (t0.elapsed().as_secs_f64(), thread_cpu_seconds() - c0);
    let evals = ctx.evaluations();
    let outputs = match result {
        Ok(o) => o,
        Err(StageError::Cancelled) => return (Outcome::Cancelled, wall, cpu, evals),
        Err(e) => return (Outcome::Failed(e.to_string()), wall, cpu, evals),
    };
    let build = BuildInfo {
        swimopt_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: opts.git_commit.clone(),
        wall_s: wall,
        cpu_s: cpu,
        evaluations: evals,
        host: opts.host.clone(),
        created_unix: unix_now(),
    };
    let m = match store.commit(&lock, spec, &job.parts, &outputs, build) {
        Ok(m) => m,
        Err(e) => return (Outcome::Failed(e.to_string()), wall, cpu, evals),
    };
    drop(lock);
    if let Err(e) = publish(&m) {
        return (Outcome::Failed(e), wall, cpu, evals);
    }
    (Outcome::Executed(Box::new(m), reasons), wall, cpu, evals)
}
