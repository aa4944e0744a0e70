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

use super::plan::{self, State, StatusLine};
use super::record::new_run_id;
use super::registry::StudyConfig;
use super::session::{PipelineError, Session};
use super::store::{write_atomic, StoreError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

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

/// Slurm's `--array` list of `indices` (ascending) with runs folded into ranges, and the
/// `%limit` of tasks running at once (0 = none): `[0, 1, 2, 5, 7, 8]`, 2 → `0-2,5,7-8%2`.
pub fn array_spec(indices: &[usize], limit: usize) -> String {
    let mut out = String::new();
    let mut k = 0;
    while k < indices.len() {
        let start = indices[k];
        let mut end = start;
        while k + 1 < indices.len() && indices[k + 1] == end + 1 {
            k += 1;
            end = indices[k];
        }
        if !out.is_empty() {
            out.push(',');
        }
        if end == start {
            let _ = write!(out, "{start}");
        } else {
            let _ = write!(out, "{start}-{end}");
        }
        k += 1;
    }
    if limit > 0 {
        let _ = write!(out, "%{limit}");
    }
    out
}

/// The inverse of [`array_spec`] (the `%limit` ignored): `0-2,5` → `[0, 1, 2, 5]`. `None` for
/// anything else.
pub fn parse_array_spec(spec: &str) -> Option<Vec<usize>> {
    let list = spec.split('%').next()?;
    let mut out = Vec::new();
    for part in list.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (usize, usize) = (a.parse().ok()?, b.parse().ok()?);
                if b < a {
                    return None;
                }
                out.extend(a..=b);
            }
            None => out.push(part.parse().ok()?),
        }
    }
    Some(out)
}

/// A word quoted for the shell.
fn sh(word: &str) -> String {
    if !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-=+:,@%".contains(c))
    {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

fn swimopt_words(inv: &Invocation) -> Vec<String> {
    vec![
        inv.exe.display().to_string(),
        "--config".into(),
        inv.config.display().to_string(),
        "--store".into(),
        inv.store.display().to_string(),
    ]
}

fn header(
    out: &mut String,
    name: &str,
    settings: &SlurmSettings,
    inv: &Invocation,
    log: &Path,
    extra: &[String],
) {
    out.push_str("#!/bin/bash\n");
    let mut directive = |d: String| {
        let _ = writeln!(out, "#SBATCH {d}");
    };
    directive(format!("--job-name={name}"));
    for e in extra {
        directive(e.clone());
    }
    if !settings.partition.is_empty() {
        directive(format!("--partition={}", settings.partition));
    }
    if !settings.time.is_empty() {
        directive(format!("--time={}", settings.time));
    }
    if settings.cpus_per_task > 0 {
        directive(format!("--cpus-per-task={}", settings.cpus_per_task));
    }
    // #SBATCH lines are not shell: sbatch takes the rest of the line as the value.
    directive(format!("--chdir={}", inv.workdir.display()));
    directive(format!("--output={}", log.display()));
}

/// The directory of submission `id`.
pub fn submission_dir(store: &Path, id: &str) -> PathBuf {
    store.join(SLURM_DIR).join(id)
}

/// The list file's text: `index<TAB>fingerprint<TAB>id` per source instance.
pub fn list_file(plan: &Plan) -> String {
    let mut s = String::new();
    for t in &plan.sources {
        let _ = writeln!(s, "{}\t{}\t{}", t.index, t.fingerprint, t.id);
    }
    s
}

/// The job-array script of `plan` for submission directory `dir`; `None` when no source is
/// missing.
pub fn array_script(
    plan: &Plan,
    inv: &Invocation,
    settings: &SlurmSettings,
    dir: &Path,
) -> Option<String> {
    if plan.missing.is_empty() {
        return None;
    }
    let mut s = String::new();
    let array = format!(
        "--array={}",
        array_spec(&plan.missing, settings.array_limit)
    );
    header(
        &mut s,
        "swimopt-sources",
        settings,
        inv,
        &dir.join("logs").join("%A_%a.out"),
        &[array],
    );
    let list = dir.join("instances.tsv");
    let _ = writeln!(
        s,
        "# swimopt: {} of the {} source instances of the selection are missing from the store;\n\
         # array task i runs `swimopt run-instance` on the fingerprint of line `i` of the list.",
        plan.missing.len(),
        plan.sources.len()
    );
    s.push_str("set -euo pipefail\n");
    let _ = writeln!(
        s,
        "fp=$(awk -F '\\t' -v i=\"$SLURM_ARRAY_TASK_ID\" '$1 == i {{ print $2 }}' {})",
        sh(&list.display().to_string())
    );
    s.push_str(
        "if [ -z \"$fp\" ]; then\n  echo \"swimopt: no instance for array task $SLURM_ARRAY_TASK_ID\" >&2\n  exit 2\nfi\n",
    );
    let mut words = swimopt_words(inv);
    words.push("run-instance".into());
    if let Some(p) = &inv.profile {
        words.extend(["--profile".into(), p.clone()]);
    }
    let words: Vec<String> = words.iter().map(|w| sh(w)).collect();
    let _ = writeln!(s, "exec {} \"$fp\"", words.join(" "));
    Some(s)
}

/// The downstream job's script: a local `swimopt run` of the selection after the array
/// (`array_job`; `None` when there is no array). `None` when nothing downstream is missing.
pub fn downstream_script(
    plan: &Plan,
    inv: &Invocation,
    settings: &SlurmSettings,
    dir: &Path,
    array_job: Option<&str>,
) -> Option<String> {
    if plan.downstream.is_empty() {
        return None;
    }
    let mut extra = Vec::new();
    if let Some(id) = array_job {
        extra.push(format!("--dependency=afterok:{id}"));
        // A failed array task makes the dependency unsatisfiable: drop the job instead of
        // leaving it pending forever.
        extra.push("--kill-on-invalid-dep=yes".into());
    }
    let mut s = String::new();
    header(
        &mut s,
        "swimopt-downstream",
        settings,
        inv,
        &dir.join("logs").join("downstream-%j.out"),
        &extra,
    );
    let _ = writeln!(
        s,
        "# swimopt: the {} instances downstream of the sources, run locally on one node.",
        plan.downstream.len()
    );
    s.push_str("set -euo pipefail\n");
    let mut words = swimopt_words(inv);
    words.extend(["run".into(), "--executor".into(), "local".into()]);
    if let Some(p) = &inv.profile {
        words.extend(["--profile".into(), p.clone()]);
    }
    if inv.jobs > 0 {
        words.extend(["--jobs".into(), inv.jobs.to_string()]);
    }
    if !inv.only.is_empty() {
        words.push("--only".into());
        words.extend(inv.only.iter().cloned());
    }
    let words: Vec<String> = words.iter().map(|w| sh(w)).collect();
    let _ = writeln!(s, "exec {}", words.join(" "));
    Some(s)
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

fn run_command(program: &str, args: &[String]) -> Result<std::process::Output, SlurmError> {
    let command = std::iter::once(program.to_string())
        .chain(args.iter().cloned())
        .collect::<Vec<_>>()
        .join(" ");
    Command::new(program)
        .args(args)
        .output()
        .map_err(|source| SlurmError::Spawn { command, source })
}

fn checked(program: &str, args: &[String]) -> Result<String, SlurmError> {
    let out = run_command(program, args)?;
    if !out.status.success() {
        return Err(SlurmError::Command {
            command: std::iter::once(program.to_string())
                .chain(args.iter().cloned())
                .collect::<Vec<_>>()
                .join(" "),
            status: out.status.to_string(),
            stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The job id printed by `sbatch --parsable` (`<id>` or `<id>;<cluster>`).
pub fn parse_sbatch(stdout: &str) -> Option<String> {
    let first = stdout.lines().find(|l| !l.trim().is_empty())?.trim();
    let id = first.split(';').next()?.trim();
    (!id.is_empty() && id.chars().all(|c| c.is_ascii_digit())).then(|| id.to_string())
}

fn sbatch(script: &Path) -> Result<String, SlurmError> {
    let args = vec!["--parsable".to_string(), script.display().to_string()];
    let stdout = checked("sbatch", &args)?;
    parse_sbatch(&stdout).ok_or_else(|| SlurmError::NoJobId {
        command: format!("sbatch {}", args.join(" ")),
        stdout,
    })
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

/// A job's (or array task's) state as Slurm reports it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JobState {
    /// The job id (the array's for array tasks).
    pub job: String,
    /// The array index, for an array task.
    pub task: Option<usize>,
    /// `PENDING`, `RUNNING`, `COMPLETED`, `FAILED`, …
    pub state: String,
    /// Slurm's reason (`Dependency`, `Resources`, `None`, …).
    pub reason: String,
}

/// Parse `squeue -h -r -o '%i|%T|%r'` lines (`123_4|RUNNING|None`, `124|PENDING|Dependency`;
/// a pending array not yet split shows as `123_[5-9%2]`).
pub fn parse_squeue(text: &str) -> Vec<JobState> {
    let mut out = Vec::new();
    for line in text.lines() {
        let f: Vec<&str> = line.trim().split('|').collect();
        let [id, state, reason] = f.as_slice() else {
            continue;
        };
        let (job, tasks) = match id.split_once('_') {
            Some((job, t)) => {
                let t = t.trim_start_matches('[').trim_end_matches(']');
                match parse_array_spec(t) {
                    Some(v) => (job, v.into_iter().map(Some).collect()),
                    None => continue,
                }
            }
            None => (*id, vec![None]),
        };
        for task in tasks {
            out.push(JobState {
                job: job.to_string(),
                task,
                state: state.to_string(),
                reason: reason.to_string(),
            });
        }
    }
    out
}

/// Parse `scontrol -o show job <id>` records (one line of `Key=Value` words each); array tasks
/// carry `ArrayJobId` and `ArrayTaskId` (a list such as `3-5%2` for unsplit pending tasks).
pub fn parse_scontrol(text: &str) -> Vec<JobState> {
    let mut out = Vec::new();
    for line in text.lines() {
        let kv: BTreeMap<&str, &str> = line
            .split_whitespace()
            .filter_map(|w| w.split_once('='))
            .collect();
        let (Some(state), Some(job_id)) = (kv.get("JobState"), kv.get("JobId")) else {
            continue;
        };
        let reason = kv.get("Reason").copied().unwrap_or("").to_string();
        match (kv.get("ArrayJobId"), kv.get("ArrayTaskId")) {
            (Some(array), Some(tasks)) => {
                for t in parse_array_spec(tasks).unwrap_or_default() {
                    out.push(JobState {
                        job: array.to_string(),
                        task: Some(t),
                        state: state.to_string(),
                        reason: reason.clone(),
                    });
                }
            }
            _ => out.push(JobState {
                job: job_id.to_string(),
                task: None,
                state: state.to_string(),
                reason,
            }),
        }
    }
    out
}

/// `squeue` on `jobs`: what is still queued or running. A job unknown to Slurm (finished and
/// purged) is simply absent.
pub fn squeue(jobs: &[String]) -> Result<Vec<JobState>, SlurmError> {
    let args = vec![
        "-h".to_string(),
        "-r".into(),
        "-j".into(),
        jobs.join(","),
        "-o".into(),
        "%i|%T|%r".into(),
    ];
    let out = run_command("squeue", &args)?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && !stderr.contains("Invalid job id") {
        return Err(SlurmError::Command {
            command: format!("squeue {}", args.join(" ")),
            status: out.status.to_string(),
            stderr: stderr.trim().to_string(),
        });
    }
    Ok(parse_squeue(&stdout))
}

/// `scontrol show job` on `job`: also knows jobs that ended recently (`MinJobAge`); empty when
/// Slurm has forgotten the job.
pub fn scontrol(job: &str) -> Result<Vec<JobState>, SlurmError> {
    let args = vec!["-o".to_string(), "show".into(), "job".into(), job.into()];
    let out = run_command("scontrol", &args)?;
    if !out.status.success() {
        return Ok(Vec::new());
    }
    Ok(parse_scontrol(&String::from_utf8_lossy(&out.stdout)))
}

fn active_jobs(sub: &Submission) -> Result<Vec<String>, SlurmError> {
    let mut active: Vec<String> = squeue(&sub.jobs())?
        .into_iter()
        .filter(|j| !is_final(&j.state))
        .map(|j| match j.task {
            Some(t) => format!("{}_{t}", j.job),
            None => j.job,
        })
        .collect();
    active.dedup();
    Ok(active)
}

fn is_final(state: &str) -> bool {
    matches!(
        state,
        "COMPLETED"
            | "FAILED"
            | "CANCELLED"
            | "TIMEOUT"
            | "OUT_OF_MEMORY"
            | "NODE_FAIL"
            | "BOOT_FAIL"
            | "DEADLINE"
            | "PREEMPTED"
    )
}

/// One job of a submission, for `swimopt status`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JobLine {
    /// `123_4` for an array task, `124` for the downstream job.
    pub job: String,
    /// The instance id (or `downstream (N instances)`).
    pub what: String,
    /// Slurm's state (with the reason when it says something), or `unknown to Slurm`.
    pub slurm: String,
    /// The instance's state in the store (for array tasks).
    pub store: Option<State>,
}

/// The state of submission `sub`: Slurm's view (`squeue`, then `scontrol` for jobs that left
/// the queue) next to the store's (`lines`, from [`plan::status`]). `Err` when Slurm cannot be
/// asked; the caller can still show the store's side.
pub fn job_lines(sub: &Submission, lines: &[StatusLine]) -> (Vec<JobLine>, Option<SlurmError>) {
    let mut known: BTreeMap<(String, Option<usize>), JobState> = BTreeMap::new();
    let mut error = None;
    match squeue(&sub.jobs()) {
        Ok(v) => {
            for j in v {
                known.insert((j.job.clone(), j.task), j);
            }
            for job in sub.jobs() {
                match scontrol(&job) {
                    Ok(v) => {
                        for j in v {
                            known.entry((j.job.clone(), j.task)).or_insert(j);
                        }
                    }
                    Err(e) => error = Some(e),
                }
            }
        }
        Err(e) => error = Some(e),
    }
    let describe = |j: Option<&JobState>| match j {
        Some(j) if j.reason.is_empty() || j.reason == "None" => j.state.clone(),
        Some(j) => format!("{} ({})", j.state, j.reason),
        None if error.is_some() => "?".into(),
        None => "unknown to Slurm (ended)".into(),
    };
    let by_fp: BTreeMap<&str, State> = lines
        .iter()
        .filter_map(|l| l.fingerprint.as_deref().map(|f| (f, l.state)))
        .collect();
    let mut out = Vec::new();
    if let Some(a) = &sub.array_job {
        for t in &sub.tasks {
            out.push(JobLine {
                job: format!("{a}_{}", t.index),
                what: t.id.clone(),
                slurm: describe(known.get(&(a.clone(), Some(t.index)))),
                // Not in today's DAG (config changed since): it counts as not stored.
                store: Some(
                    by_fp
                        .get(t.fingerprint.as_str())
                        .copied()
                        .unwrap_or(State::Missing),
                ),
            });
        }
    }
    if let Some(d) = &sub.downstream_job {
        out.push(JobLine {
            job: d.clone(),
            what: format!("downstream ({} instances)", sub.downstream.len()),
            slurm: describe(known.get(&(d.clone(), None))),
            store: None,
        });
    }
    (out, error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_specs_fold_runs_and_parse_back() {
        assert_eq!(array_spec(&[0, 1, 2, 5, 7, 8], 2), "0-2,5,7-8%2");
        assert_eq!(array_spec(&[3], 0), "3");
        for v in [
            vec![0, 1, 2, 5, 7, 8],
            vec![3],
            vec![0, 2, 4],
            (0..100).collect(),
        ] {
            assert_eq!(parse_array_spec(&array_spec(&v, 7)), Some(v));
        }
        assert_eq!(parse_array_spec("5-3"), None);
        assert_eq!(parse_array_spec("x"), None);
    }

    #[test]
    fn sbatch_output_gives_the_job_id() {
        assert_eq!(parse_sbatch("4242\n").as_deref(), Some("4242"));
        assert_eq!(parse_sbatch("4242;cluster\n").as_deref(), Some("4242"));
        assert_eq!(parse_sbatch("Submitted batch job 4242\n"), None);
        assert_eq!(parse_sbatch(""), None);
    }

    #[test]
    fn squeue_and_scontrol_lines_are_parsed_per_task() {
        let q = parse_squeue(
            "12_0|RUNNING|None\n12_[2-3%1]|PENDING|JobArrayTaskLimit\n13|PENDING|Dependency\n",
        );
        let got: Vec<(String, Option<usize>, &str)> = q
            .iter()
            .map(|j| (j.job.clone(), j.task, j.state.as_str()))
            .collect();
        assert_eq!(
            got,
            vec![
                ("12".into(), Some(0), "RUNNING"),
                ("12".into(), Some(2), "PENDING"),
                ("12".into(), Some(3), "PENDING"),
                ("13".into(), None, "PENDING"),
            ]
        );
        assert_eq!(q[3].reason, "Dependency");
        let c = parse_scontrol(
            "JobId=14 ArrayJobId=12 ArrayTaskId=0 JobName=swimopt-sources JobState=COMPLETED Reason=None\n\
             JobId=15 ArrayJobId=12 ArrayTaskId=2 JobState=FAILED Reason=NonZeroExitCode\n\
             JobId=13 JobName=swimopt-downstream JobState=CANCELLED Reason=DependencyNeverSatisfied\n",
        );
        assert_eq!(c.len(), 3);
        assert_eq!((c[0].job.as_str(), c[0].task), ("12", Some(0)));
        assert_eq!(
            (c[1].state.as_str(), c[1].reason.as_str()),
            ("FAILED", "NonZeroExitCode")
        );
        assert_eq!((c[2].job.as_str(), c[2].task), ("13", None));
    }

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(sh("/a/b-c.yaml"), "/a/b-c.yaml");
        assert_eq!(sh("a b"), "'a b'");
        assert_eq!(sh("it's"), r"'it'\''s'");
        assert_eq!(sh("sweep[m=1,seed=1]"), "'sweep[m=1,seed=1]'");
    }
}
