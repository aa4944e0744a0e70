//! The CLI side of the Slurm executor: `swimopt run --executor slurm …` and the submitted-work
//! section of `swimopt status` (the work itself is in `swimopt::pipeline::slurm`).

use super::exit::{Outcome, Usage};
use super::GlobalArgs;
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};
use swimopt::config::schema::ExecutorKind;
use swimopt::config::validate::{slurm_partition, slurm_time};
use swimopt::config::ResolvedConfig;
use swimopt::pipeline::ops::{Session, StatusLine};
use swimopt::pipeline::slurm::{self, Invocation, SlurmSettings};

/// `--executor`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExecutorArg {
    /// On this machine.
    Local,
    /// Submit to Slurm: a job array of the missing sweep-level instances, then a dependent job
    /// for the downstream stages.
    Slurm,
}

/// The executor options of `swimopt run`.
#[derive(Args, Debug, Default)]
pub struct SlurmArgs {
    /// Where to run [default: `executor.kind`, else local].
    #[arg(long, value_enum, value_name = "KIND")]
    pub executor: Option<ExecutorArg>,
    /// Slurm partition [default: `executor.partition`, else the cluster's default].
    #[arg(long, value_name = "P")]
    pub partition: Option<String>,
    /// Most array tasks running at once; 0 = no limit [default: `executor.array_limit`].
    #[arg(long, value_name = "N")]
    pub array_limit: Option<usize>,
    /// Wall-time limit of each Slurm job, HH:MM:SS or D-HH:MM:SS [default: `executor.time`].
    #[arg(long, value_name = "HH:MM:SS")]
    pub time: Option<String>,
    /// Print the job scripts (and the instance list) instead of submitting them.
    #[arg(long)]
    pub dry_run: bool,
}

fn usage(msg: &str) -> anyhow::Result<Option<Outcome>> {
    Err(Usage(msg.to_string()).into())
}

fn absolute(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| std::path::absolute(p).unwrap_or(p.to_path_buf()))
}

/// `Some(outcome)` when the run went to Slurm; `None` for a local run. `only` and `jobs` are
/// `swimopt run`'s.
pub fn dispatch(
    g: &GlobalArgs,
    s: &SlurmArgs,
    only: &[String],
    jobs: usize,
    session: &Session<ResolvedConfig>,
) -> anyhow::Result<Option<Outcome>> {
    let cfg = &session.cfg.executor;
    let kind = match s.executor {
        Some(ExecutorArg::Local) => ExecutorKind::Local,
        Some(ExecutorArg::Slurm) => ExecutorKind::Slurm,
        None => cfg.kind,
    };
    if kind == ExecutorKind::Local {
        let slurm_only = s.partition.is_some() || s.array_limit.is_some() || s.time.is_some();
        if s.dry_run || slurm_only {
            return usage(
                "--dry-run, --partition, --array-limit and --time need the Slurm executor \
                 (--executor slurm or `executor.kind: slurm`)",
            );
        }
        return Ok(None);
    }
    let mut settings = SlurmSettings {
        partition: cfg.partition.clone(),
        array_limit: cfg.array_limit,
        time: cfg.time.clone(),
        cpus_per_task: cfg.cpus_per_task,
    };
    if let Some(p) = &s.partition {
        if let Err(m) = slurm_partition(p) {
            return usage(&format!("--partition {p:?}: {m}"));
        }
        settings.partition = p.clone();
    }
    if let Some(t) = &s.time {
        if let Err(m) = slurm_time(t) {
            return usage(&format!("--time {t:?}: {m}"));
        }
        settings.time = t.clone();
    }
    if let Some(n) = s.array_limit {
        settings.array_limit = n;
    }
    let exe = std::env::current_exe()?;
    let inv = Invocation {
        exe,
        config: absolute(&g.config),
        store: absolute(session.store.root()),
        workdir: absolute(&session.project_root),
        profile: session.cfg.profile.clone(),
        only: only.to_vec(),
        jobs,
    };
    let done = slurm::submit(session, &inv, &settings, s.dry_run)?;
    let sub = &done.submission;
    if sub.tasks.is_empty() && sub.downstream.is_empty() {
        eprintln!("swimopt: nothing to submit: the selection is fresh in the store");
        return Ok(Some(Outcome::Success));
    }
    if s.dry_run {
        outln!("# {}", done.dir.join("instances.tsv").display());
        out!("{}", done.list);
        if let Some(text) = &done.array_script {
            outln!("# {}", done.dir.join("array.sbatch").display());
            out!("{text}");
        }
        if let Some(text) = &done.downstream_script {
            outln!("# {}", done.dir.join("downstream.sbatch").display());
            out!("{text}");
        }
        eprintln!(
            "swimopt: dry run: would submit {} array task(s){}",
            sub.tasks.len(),
            if sub.downstream.is_empty() {
                String::new()
            } else {
                format!(
                    " and a job for {} downstream instance(s)",
                    sub.downstream.len()
                )
            }
        );
        return Ok(Some(Outcome::Success));
    }
    if let Some(j) = &sub.array_job {
        eprintln!(
            "swimopt: submitted array job {j} ({} task(s): the missing source instances)",
            sub.tasks.len()
        );
    }
    if let Some(j) = &sub.downstream_job {
        let after = sub
            .array_job
            .as_ref()
            .map(|a| format!(", after {a}"))
            .unwrap_or_default();
        eprintln!(
            "swimopt: submitted job {j} ({} downstream instance(s){after})",
            sub.downstream.len()
        );
    }
    eprintln!(
        "swimopt: submission {} recorded in {}; `swimopt status` shows its progress",
        sub.id,
        done.dir.display()
    );
    Ok(Some(Outcome::Success))
}

/// After the instance lines of `swimopt status`: the latest Slurm submission, if any.
pub fn print_status(session: &Session<ResolvedConfig>, lines: &[StatusLine]) {
    let Ok(Some(sub)) = slurm::latest(session.store.root()) else {
        return;
    };
    let (jobs, error) = slurm::job_lines(&sub, lines);
    outln!();
    outln!(
        "slurm submission {} ({}){}",
        sub.id,
        sub.submitted_utc,
        sub.profile
            .as_ref()
            .map(|p| format!(", profile {p}"))
            .unwrap_or_default()
    );
    let wj = jobs.iter().map(|j| j.job.len()).max().unwrap_or(0);
    let ww = jobs.iter().map(|j| j.what.len()).max().unwrap_or(0);
    let ws = jobs.iter().map(|j| j.slurm.len()).max().unwrap_or(0);
    for j in &jobs {
        let store = j
            .store
            .map(|s| format!("  store: {}", s.name()))
            .unwrap_or_default();
        let line = format!("  {:<wj$}  {:<ww$}  {:<ws$}{store}", j.job, j.what, j.slurm);
        outln!("{}", line.trim_end());
    }
    if let Some(e) = error {
        eprintln!("swimopt: warning: cannot ask Slurm about the jobs: {e}");
    }
}
