//! `swimopt run`.

use super::common;
use super::exit::Outcome;
use super::GlobalArgs;
use clap::Args;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use swimopt::pipeline::ops::{self, RunOptions, RunReport};
use swimopt::pipeline::progress::Mode;
use swimopt::pipeline::record::InstanceStatus;

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Profile of the config to apply (e.g. paper, quick, test) [default: the base config].
    #[arg(long, value_name = "P")]
    pub profile: Option<String>,
    /// Parallel stage instances [default: `executor.jobs`, else the number of cores].
    #[arg(long, short = 'j', value_name = "N", default_value_t = 0)]
    pub jobs: usize,
    /// Run only these stage kinds or instance ids (and what they need).
    #[arg(long, value_name = "STAGE", num_args = 1..)]
    pub only: Vec<String>,
    /// No progress output.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    #[command(flatten)]
    pub slurm: super::slurm::SlurmArgs,
}

/// Ctrl-C sets the flag: no new instance starts, running ones stop at their next check,
/// nothing half-written is left (commits are atomic).
pub fn cancel_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = Arc::clone(&flag);
    let _ = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            eprintln!("swimopt: interrupted again; exiting");
            std::process::exit(super::exit::INTERRUPTED);
        }
        eprintln!("swimopt: interrupted; finishing what is safe, storing nothing half-done");
    });
    flag
}

pub fn run(g: &GlobalArgs, a: RunArgs) -> anyhow::Result<Outcome> {
    let session = common::open(g, a.profile.as_deref())?;
    if let Some(outcome) = super::slurm::dispatch(g, &a.slurm, &a.only, a.jobs, &session)? {
        return Ok(outcome);
    }
    let opts = RunOptions {
        jobs: a.jobs,
        only: a.only,
        cancel: cancel_flag(),
        mode: if a.quiet { Mode::Quiet } else { Mode::auto() },
    };
    let report = ops::run(&session, &opts)?;
    if !a.quiet {
        let r = &report.record;
        let executed = r.executed().len();
        eprintln!(
            "swimopt: run {} {}: {executed} executed, {} fresh of {} instances in {:.2} s (record {})",
            r.id,
            r.status,
            r.instances
                .iter()
                .filter(|e| e.status == InstanceStatus::Fresh)
                .count(),
            r.instances.len(),
            r.wall_s,
            report.record_path.display()
        );
    }
    Ok(outcome(&report))
}

/// What a run came to: success, a failed (or skipped) instance, or Ctrl-C.
pub fn outcome(report: &RunReport) -> Outcome {
    match report.record.status.as_str() {
        "ok" => Outcome::Success,
        "cancelled" => Outcome::Interrupted,
        _ => Outcome::Failure,
    }
}
