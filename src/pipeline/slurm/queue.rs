//! The Slurm commands (`sbatch`, `squeue`, `scontrol`) and the state of submitted jobs, as
//! `swimopt status` shows it ([`super`]).

use super::script::parse_array_spec;
use super::{SlurmError, Submission};
use crate::pipeline::plan::{State, StatusLine};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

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

pub(super) fn sbatch(script: &Path) -> Result<String, SlurmError> {
    let args = vec!["--parsable".to_string(), script.display().to_string()];
    let stdout = checked("sbatch", &args)?;
    parse_sbatch(&stdout).ok_or_else(|| SlurmError::NoJobId {
        command: format!("sbatch {}", args.join(" ")),
        stdout,
    })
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

pub(super) fn active_jobs(sub: &Submission) -> Result<Vec<String>, SlurmError> {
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
}
