//! The Slurm executor: hand the cluster the missing work, keep the store's cache semantics.
//!
//! `swimopt run --executor slurm` submits (at most) two jobs against a store on a file system
//! the nodes share:
//!
//! 1. one job array over the selected *source* instances (those without inputs: the
//!    `sweep[m,seed]` runs, the bulk of the work) that are not fresh in the store. The list
//!    file `instances.tsv` maps every source instance of the selection to an array index
//!    (`index<TAB>fingerprint<TAB>id`); the array holds only the indices of the missing ones
//!    and task *i* runs `swimopt run-instance <fingerprint of i>`, which commits atomically
//!    under the instance's lock;
//! 2. a job depending on the array (`--dependency=afterok:<array job>`) that runs a normal
//!    local `swimopt run` of the same selection, which finds the sources in the store and
//!    computes everything downstream (merge, front, allometry, similarity, figures).
//!
//! Each submission is recorded in `<store>/slurm/<id>/` (the scripts, the list file,
//! `submission.json` with the job ids, and the jobs' logs in `logs/`), which `swimopt status`
//! reads to show the state of submitted work from `squeue` and `scontrol` (accounting,
//! `sacct`, may be absent). Resubmitting sends only what is still missing: the plan is made
//! from the store, like a local run's.
//!
//! Nothing here is needed by a local run, and nothing in the model, optimisers or stages knows
//! about Slurm.

//!
//! The job scripts are in [`script`]; the Slurm commands and the queue's state in [`queue`].

pub mod queue;
pub mod script;

pub use queue::{
    job_lines, parse_sbatch, parse_scontrol, parse_squeue, scontrol, squeue, JobLine, JobState,
};
pub use script::{array_script, array_spec, downstream_script, list_file, parse_array_spec};

use super::plan::{self, State, StatusLine};
use super::record::new_run_id;
use super::session::{PipelineError, Session};
use super::store::{write_atomic, StoreError};
use super::study_config::StudyConfig;
use queue::{active_jobs, sbatch};
use serde::{Deserialize, Serialize};
use std::fs;
use std::path::{Path, PathBuf};

/// Version of `submission.json`.
pub const SUBMISSION_FORMAT: u32 = 1;

/// The directory of the store holding the submissions.
pub const SLURM_DIR: &str = "slurm";

/// Stands for the array's job id in a `--dry-run` downstream script.
pub const ARRAY_JOB_PLACEHOLDER: &str = "<array job id>";

/// An error of the Slurm executor.
#[derive(Debug, thiserror::Error)]
pub enum SlurmError {
    /// Planning failed (config, DAG, store).
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    /// The store failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A Slurm command could not be started (not installed, not on PATH).
    #[error("cannot run `{command}` ({source}); is Slurm installed and on PATH?")]
    Spawn {
        command: String,
        #[source]
        source: std::io::Error,
    },
    /// A Slurm command failed.
    #[error("`{command}` failed ({status}): {stderr}")]
    Command {
        command: String,
        status: String,
        stderr: String,
    },
    /// `sbatch --parsable` printed no job id.
    #[error("`{command}` printed no job id: {stdout:?}")]
    NoJobId { command: String, stdout: String },
    /// Jobs of an earlier submission are still queued or running.
    #[error("submission {submission} still has jobs queued or running ({}); wait for them (`swimopt status`) or cancel them (`scancel {}`) before resubmitting", .jobs.join(", "), .jobs.join(" "))]
    Active {
        submission: String,
        jobs: Vec<String>,
    },
    /// A file of a submission could not be read or written.
    #[error("{path}: {message}")]
    File { path: String, message: String },
}

/// The `sbatch` settings of the jobs.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SlurmSettings {
    /// `--partition`; empty = the cluster's default.
    pub partition: String,
    /// Most array tasks running at once; 0 = no limit.
    pub array_limit: usize,
    /// `--time` of each job; empty = the partition's default.
    pub time: String,
    /// `--cpus-per-task` of each job; 0 = the cluster's default.
    pub cpus_per_task: usize,
}

/// How the jobs call `swimopt`: every path absolute, since jobs start elsewhere.
#[derive(Debug, Clone)]
pub struct Invocation {
    /// The `swimopt` binary (on a file system the nodes share).
    pub exe: PathBuf,
    /// The config file.
    pub config: PathBuf,
    /// The store.
    pub store: PathBuf,
    /// The jobs' working directory (the project root).
    pub workdir: PathBuf,
    /// `--profile`.
    pub profile: Option<String>,
    /// `--only` of the downstream run.
    pub only: Vec<String>,
    /// `--jobs` of the downstream run; 0 = its default.
    pub jobs: usize,
}

/// One source instance and its array index.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ArrayTask {
    /// The array index (`SLURM_ARRAY_TASK_ID`).
    pub index: usize,
    /// The instance's fingerprint.
    pub fingerprint: String,
    /// The instance id.
    pub id: String,
}

/// What a submission would send.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Every selected source instance, indexed in DAG order (the list file).
    pub sources: Vec<ArrayTask>,
    /// Indices (into `sources`) of those not fresh in the store: the array.
    pub missing: Vec<usize>,
    /// Ids of the selected non-source instances not fresh in the store: the downstream job's.
    pub downstream: Vec<String>,
}

impl Plan {
    /// Nothing to submit: the selection is up to date.
    pub fn is_empty(&self) -> bool {
        self.missing.is_empty() && self.downstream.is_empty()
    }
}

/// Plan a submission of the selection `only` (empty = everything) from the store's state.
pub fn plan<C: StudyConfig>(session: &Session<C>, only: &[String]) -> Result<Plan, PipelineError> {
    let selected = session
        .dag
        .select(only)
        .map_err(|name| session.unknown_selection(&name))?;
    let lines = plan::status(session)?;
    Ok(plan_from(&session.dag, &selected, &lines))
}

fn plan_from(dag: &super::graph::Dag, selected: &[bool], lines: &[StatusLine]) -> Plan {
    let mut sources = Vec::new();
    let mut missing = Vec::new();
    let mut downstream = Vec::new();
    for (i, node) in dag.nodes.iter().enumerate() {
        if !selected[i] {
            continue;
        }
        let line = &lines[i];
        if node.inputs.is_empty() {
            let index = sources.len();
            sources.push(ArrayTask {
                index,
                // A source's fingerprint depends on nothing stored: always known.
                fingerprint: line.fingerprint.clone().unwrap_or_default(),
                id: node.spec.id.clone(),
            });
            if line.state != State::Fresh {
                missing.push(index);
            }
        } else if line.state != State::Fresh {
            downstream.push(node.spec.id.clone());
        }
    }
    Plan {
        sources,
        missing,
        downstream,
    }
}

/// The directory of submission `id`.
pub fn submission_dir(store: &Path, id: &str) -> PathBuf {
    store.join(SLURM_DIR).join(id)
}

/// A submission as recorded in `<store>/slurm/<id>/submission.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Submission {
    /// [`SUBMISSION_FORMAT`].
    pub format: u32,
    /// Its id (sortable by time).
    pub id: String,
    /// When, ISO 8601 UTC.
    pub submitted_utc: String,
    /// The profile.
    pub profile: Option<String>,
    /// The selection (`--only`).
    pub only: Vec<String>,
    /// The array's job id, if an array was submitted.
    pub array_job: Option<String>,
    /// The array's tasks (the missing sources).
    pub tasks: Vec<ArrayTask>,
    /// The downstream job's id, if one was submitted.
    pub downstream_job: Option<String>,
    /// Instances the downstream job brings up to date.
    pub downstream: Vec<String>,
}

impl Submission {
    /// The job ids of the submission.
    pub fn jobs(&self) -> Vec<String> {
        self.array_job
            .iter()
            .chain(self.downstream_job.iter())
            .cloned()
            .collect()
    }
}

/// What `submit` did or, with `dry_run`, would do.
#[derive(Debug, Clone)]
pub struct Submitted {
    /// The record (job ids empty for a dry run).
    pub submission: Submission,
    /// The list file's text.
    pub list: String,
    /// The array script, if any.
    pub array_script: Option<String>,
    /// The downstream script, if any.
    pub downstream_script: Option<String>,
    /// Where the files are (written unless `dry_run`).
    pub dir: PathBuf,
}

fn file_err(path: &Path) -> impl Fn(std::io::Error) -> SlurmError + '_ {
    move |e| SlurmError::File {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Plan, write the scripts and submit (or with `dry_run` only plan and render, writing and
/// submitting nothing). Refuses while jobs of the latest submission are still queued.
pub fn submit<C: StudyConfig>(
    session: &Session<C>,
    inv: &Invocation,
    settings: &SlurmSettings,
    dry_run: bool,
) -> Result<Submitted, SlurmError> {
    let plan = plan(session, &inv.only)?;
    let (id, submitted_utc) = new_run_id();
    let dir = submission_dir(&inv.store, &id);
    let list = list_file(&plan);
    let mut submission = Submission {
        format: SUBMISSION_FORMAT,
        id,
        submitted_utc,
        profile: inv.profile.clone(),
        only: inv.only.clone(),
        array_job: None,
        tasks: plan
            .missing
            .iter()
            .map(|&i| plan.sources[i].clone())
            .collect(),
        downstream_job: None,
        downstream: plan.downstream.clone(),
    };
    let array = array_script(&plan, inv, settings, &dir);
    if dry_run || plan.is_empty() {
        let placeholder = array.as_ref().map(|_| ARRAY_JOB_PLACEHOLDER);
        return Ok(Submitted {
            downstream_script: downstream_script(&plan, inv, settings, &dir, placeholder),
            submission,
            list,
            array_script: array,
            dir,
        });
    }
    if let Some(prev) = latest(&inv.store)? {
        let active = active_jobs(&prev)?;
        if !active.is_empty() {
            return Err(SlurmError::Active {
                submission: prev.id,
                jobs: active,
            });
        }
    }
    session.store.create()?;
    let logs = dir.join("logs");
    fs::create_dir_all(&logs).map_err(file_err(&logs))?;
    write_atomic(&dir.join("instances.tsv"), list.as_bytes())?;
    let record = |s: &Submission| -> Result<(), SlurmError> {
        let json = serde_json::to_string_pretty(s).expect("a submission serialises");
        write_atomic(&dir.join("submission.json"), json.as_bytes())?;
        Ok(())
    };
    record(&submission)?;
    if let Some(text) = &array {
        let p = dir.join("array.sbatch");
        write_atomic(&p, text.as_bytes())?;
        submission.array_job = Some(sbatch(&p)?);
        record(&submission)?;
    }
    let downstream = downstream_script(&plan, inv, settings, &dir, submission.array_job.as_deref());
    if let Some(text) = &downstream {
        let p = dir.join("downstream.sbatch");
        write_atomic(&p, text.as_bytes())?;
        submission.downstream_job = Some(sbatch(&p)?);
        record(&submission)?;
    }
    Ok(Submitted {
        submission,
        list,
        array_script: array,
        downstream_script: downstream,
        dir,
    })
}

/// Every recorded submission, oldest first (unreadable ones skipped).
pub fn submissions(store: &Path) -> Vec<Submission> {
    let root = store.join(SLURM_DIR);
    let Ok(rd) = fs::read_dir(&root) else {
        return Vec::new();
    };
    let mut names: Vec<PathBuf> = rd
        .flatten()
        .map(|e| e.path().join("submission.json"))
        .filter(|p| p.is_file())
        .collect();
    names.sort();
    names
        .iter()
        .filter_map(|p| serde_json::from_str(&fs::read_to_string(p).ok()?).ok())
        .collect()
}

/// The latest submission that submitted a job.
pub fn latest(store: &Path) -> Result<Option<Submission>, SlurmError> {
    Ok(submissions(store)
        .into_iter()
        .rev()
        .find(|s| !s.jobs().is_empty()))
}
