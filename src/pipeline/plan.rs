//! What the store says about each instance before any work: its fingerprint parts (when its
//! inputs are stored), whether it is fresh, stale, missing, corrupt or pending, and why. The
//! local executor, the Slurm executor and `status` all read this, and dirty reasons are derived
//! here only ([`reasons`]).

use super::code::CodeFingerprints;
use super::fingerprint::{flatten, sha256_hex, DirtyReason, FingerprintParts, ENGINE_FORMAT};
use super::graph::Dag;
use super::record::{previous_builds, read_records};
use super::registry::{Registry, StudyConfig};
use super::session::{PipelineError, Session};
use super::store::{Lookup, Manifest};
use std::collections::BTreeMap;
use std::path::Path;

/// Marks a declared data file that does not exist.
pub const MISSING_DATA: &str = "missing";

/// The fingerprint parts of node `i` given its inputs' manifests; data files are hashed from
/// `project_root`, the code part is the import closure of the stage's module.
pub fn parts_for<C>(
    dag: &Dag,
    registry: &Registry<C>,
    code: &CodeFingerprints,
    project_root: &Path,
    i: usize,
    inputs: &[&Manifest],
) -> FingerprintParts {
    let spec = &dag.nodes[i].spec;
    let mut params = BTreeMap::new();
    for (k, v) in &spec.params {
        flatten(k, v, &mut params);
    }
    FingerprintParts {
        engine: ENGINE_FORMAT,
        kind: spec.kind.clone(),
        params,
        seed: spec.seed,
        inputs: inputs
            .iter()
            .map(|m| (m.spec.id.clone(), m.content_hashes()))
            .collect(),
        code: registry
            .get(&spec.kind)
            .map(|s| code.closure(s.code_module()))
            .unwrap_or_default(),
        data: spec
            .data
            .iter()
            .map(|rel| {
                let h = std::fs::read(project_root.join(rel))
                    .map(|b| sha256_hex(&b))
                    .unwrap_or_else(|_| MISSING_DATA.to_string());
                (rel.clone(), h)
            })
            .collect(),
    }
}

/// Why instance `id` with `parts` must be computed, given the parts of its last recorded build
/// (`previous`, from the run records): what changed, or that it was never built, or that its
/// artefacts are gone although nothing changed.
pub fn reasons(
    previous: &BTreeMap<String, FingerprintParts>,
    id: &str,
    parts: &FingerprintParts,
) -> Vec<DirtyReason> {
    match previous.get(id) {
        Some(old) => {
            let r = parts.dirty_reasons(old);
            if r.is_empty() {
                vec![DirtyReason::NotInStore]
            } else {
                r
            }
        }
        None => vec![DirtyReason::NeverBuilt],
    }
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

/// The state of every DAG node, in DAG order.
pub fn status<C: StudyConfig>(session: &Session<C>) -> Result<Vec<StatusLine>, PipelineError> {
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
        let (state, why) = match session.store.lookup(&fp) {
            Lookup::Valid(m) => {
                manifests[i] = Some(*m);
                (State::Fresh, Vec::new())
            }
            Lookup::Corrupt(p) => (State::Corrupt, vec![DirtyReason::Corrupt { problems: p }]),
            Lookup::Missing => {
                let r = reasons(&previous, &node.spec.id, &parts);
                let state = if r == [DirtyReason::NeverBuilt] {
                    State::Missing
                } else {
                    State::Stale
                };
                (state, r)
            }
        };
        out.push(StatusLine {
            id: node.spec.id.clone(),
            state,
            fingerprint: Some(fp),
            reasons: why.iter().map(|r| r.to_string()).collect(),
        });
    }
    Ok(out)
}
