//! A loaded project: a study's resolved config, its registry and DAG, and the store.

use super::code::CodeFingerprints;
use super::graph::{Dag, GraphError};
use super::registry::{Registry, StudyConfig};
use super::store::{Store, StoreError};
use super::suggest::closest;
use std::path::{Path, PathBuf};

/// An error of a pipeline operation.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The stage declarations do not form a DAG (a usage error).
    #[error(transparent)]
    Graph(#[from] GraphError),
    /// `--only` or `run-instance` names nothing (a usage error).
    #[error("no stage kind, instance id or fingerprint `{name}`{}", .suggestion.as_ref().map(|s| format!("; did you mean `{s}`?")).unwrap_or_default())]
    UnknownSelection {
        name: String,
        suggestion: Option<String>,
    },
    /// `run-instance` names a stage kind, not one instance (a usage error).
    #[error("`{kind}` is a stage kind; run-instance computes one instance: give its id (e.g. `{example}`) or fingerprint")]
    KindNotInstance { kind: String, example: String },
    /// The store path is not a directory (a usage error).
    #[error("the store {path}: {why}")]
    BadStore { path: String, why: String },
    /// `gc` found run records it cannot read: what they refer to is unknown (a failure).
    #[error("cannot read the run record(s) {}: gc would remove what they refer to; repair or remove them, or run `swimopt gc --ignore-unreadable-records`", .0.join("; "))]
    UnreadableRecords(Vec<String>),
    /// The store failed (a failure of the work).
    #[error(transparent)]
    Store(#[from] StoreError),
}

impl PipelineError {
    /// Whether the error is in the request (a bad name, a bad store path, a bad DAG) rather
    /// than in the work.
    pub fn is_usage(&self) -> bool {
        !matches!(
            self,
            PipelineError::Store(_) | PipelineError::UnreadableRecords(_)
        )
    }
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

/// A loaded project over the study config `C`.
pub struct Session<C> {
    /// The resolved config.
    pub cfg: C,
    /// The instance DAG.
    pub dag: Dag,
    /// The stage kinds and run observers.
    pub registry: Registry<C>,
    /// The store.
    pub store: Store,
    /// The config file as given.
    pub config_file: PathBuf,
    /// The project root (the config file's directory): published files go below it.
    pub project_root: PathBuf,
    /// Code fingerprints in force.
    pub code: CodeFingerprints,
}

impl<C: StudyConfig> Session<C> {
    /// Build the DAG of `cfg` over `registry`; the store is `store` or `.swimopt/` beside the
    /// config file. Nothing is created on disk (the first run creates the store).
    pub fn new(
        cfg: C,
        registry: Registry<C>,
        config_file: &Path,
        store: Option<&Path>,
        code: CodeFingerprints,
    ) -> Result<Session<C>, PipelineError> {
        let dag = Dag::build(&cfg, &registry)?;
        let project_root = match config_file.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let store_dir = store
            .map(Path::to_path_buf)
            .unwrap_or_else(|| project_root.join(".swimopt"));
        check_store_path(&store_dir)?;
        Ok(Session {
            cfg,
            dag,
            registry,
            store: Store::at(&store_dir),
            config_file: config_file.to_path_buf(),
            project_root,
            code,
        })
    }

    /// The error for a selection naming nothing, with the closest id or kind.
    pub fn unknown_selection(&self, name: &str) -> PipelineError {
        let ids: Vec<&str> = self
            .dag
            .nodes
            .iter()
            .map(|n| n.spec.id.as_str())
            .chain(self.registry.kinds())
            .collect();
        PipelineError::UnknownSelection {
            name: name.to_string(),
            suggestion: closest(name, ids),
        }
    }

    /// Parallel instances: `jobs`, else the config's default, else the number of cores.
    pub fn jobs(&self, jobs: usize) -> usize {
        if jobs > 0 {
            jobs
        } else if self.cfg.default_jobs() > 0 {
            self.cfg.default_jobs()
        } else {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        }
    }
}
