//! Audits over the artefact store (issue 7): where a figure came from (`provenance`), whether
//! its lineage is intact (`verify`), what moved between two runs (`diff`), and a standard
//! export of a run (Workflow Run RO-Crate).
//!
//! Everything here reads the store as the ground truth: `objects/<fingerprint>/manifest.json`
//! names an instance's parameters, seed, data files, code fingerprints and artefact hashes, and
//! its inputs by id with their artefacts' *content* hashes; the run records in `runs/` name
//! which fingerprint each id had in a run. An input of a manifest is resolved to the stored
//! instance with that id and exactly those content hashes (the run records are searched first,
//! then every manifest in the store), so a lineage is found for any stored instance, including
//! one computed by an earlier run or by `run-instance` on a cluster.
//!
//! * [`runs`]: naming runs (`latest`, `latest~1`, an id or its prefix, a git revision);
//! * [`figure`]: the fingerprint embedded in a PNG (`tEXt swimopt:fingerprint`) or an SVG
//!   (`<swimopt:provenance fingerprint="…">`);
//! * [`lineage`]: the upstream tree of an instance;
//! * [`verify`], [`diff`] (and its HTML page, [`diff_page`]), [`metrics`], [`noise`],
//!   [`rocrate`]: the audits;
//! * [`show`], [`export`]: reading results: one instance's artefacts, and a run as a tidy
//!   dataset (Parquet + Frictionless `datapackage.json`).

pub mod diff;
pub mod diff_page;
pub mod export;
pub mod figure;
pub mod lineage;
pub mod metrics;
pub mod noise;
pub mod provenance;
pub mod rocrate;
pub mod runs;
pub mod show;
pub mod verify;

use crate::pipeline::store::StoreError;
use std::path::PathBuf;

pub use crate::pipeline::code::CARGO_LOCK_SHA256;

/// An audit error: the question could not be answered (a bad name is a usage error, a missing
/// or unreadable store entry a failure).
#[derive(Debug, thiserror::Error)]
pub enum AuditError {
    /// The store failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The store has no run record.
    #[error("no run record in {0}/runs: run `swimopt run` first")]
    NoRuns(String),
    /// A run name matches no record.
    #[error("no run `{name}`: {hint}")]
    UnknownRun { name: String, hint: String },
    /// A figure file cannot be read or carries no fingerprint.
    #[error("{path}: {message}")]
    Figure { path: String, message: String },
    /// A figure name matches no instance of the latest run.
    #[error("no figure `{name}` in run {run}: give a figure file, an instance id, a stage kind or a published file's name{}", .suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    UnknownFigure {
        name: String,
        run: String,
        suggestion: Option<String>,
    },
    /// An instance of a lineage is not in the store.
    #[error("{0}")]
    Lineage(String),
    /// A file operation failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Something else (message says what).
    #[error("{0}")]
    Other(String),
    /// A name (an instance, a stage kind, a fingerprint prefix, an artefact) that matches
    /// nothing, or more than one thing, where one is needed.
    #[error("{0}")]
    Unknown(String),
}

pub(crate) fn io_err(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> AuditError + '_ {
    move |source| AuditError::Io {
        path: path.to_path_buf(),
        source,
    }
}
