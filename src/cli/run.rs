//! `swimopt run`.

use super::common;
use super::exit::{Outcome, Usage};
use super::GlobalArgs;
use clap::Args;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::Arc;
use swimopt::config::limits::MAX_JOBS;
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

/// What stops a run: Ctrl-C (SIGINT), SIGTERM or SIGHUP set the flag: no new instance starts,
/// running ones stop at their next check, nothing half-written is left (commits are atomic),
/// and the run record says `cancelled`. A second signal exits at once. The exit status is
/// 128 + the signal's number (130, 143, 129), as a shell reports a process the signal killed.
pub struct Cancel {
    /// Set by the first signal.
    pub flag: Arc<AtomicBool>,
    /// The first signal's number (0: none).
    signal: Arc<AtomicI32>,
}

impl Cancel {
    /// What a run came to: success, a failed (or skipped) instance, or the signal that stopped
    /// it.
    pub fn outcome(&self, report: &RunReport) -> Outcome {
        match report.record.status.as_str() {
            "ok" => Outcome::Success,
            "cancelled" => Outcome::Interrupted {
                signal: match self.signal.load(Ordering::SeqCst) {
                    0 => signal_hook::consts::SIGINT,
                    s => s,
                },
            },
            _ => Outcome::Failure,
        }
    }
}

/// Install the signal handling (see [`Cancel`]).
pub fn cancel_flag() -> Cancel {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let flag = Arc::new(AtomicBool::new(false));
    let signal = Arc::new(AtomicI32::new(0));
    match signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
        Ok(mut signals) => {
            let (f, s) = (Arc::clone(&flag), Arc::clone(&signal));
            std::thread::spawn(move || {
                for sig in signals.forever() {
                    if f.swap(true, Ordering::SeqCst) {
                        eprintln!("swimopt: interrupted again; exiting");
                        std::process::exit(super::exit::interrupted(sig));
                    }
                    s.store(sig, Ordering::SeqCst);
                    let name = match sig {
                        SIGTERM => "terminated (SIGTERM)",
                        SIGHUP => "hung up (SIGHUP)",
                        _ => "interrupted",
                    };
                    eprintln!("swimopt: {name}; finishing what is safe, storing nothing half-done");
                }
            });
        }
        Err(e) => eprintln!("swimopt: warning: cannot handle Ctrl-C, SIGTERM and SIGHUP: {e}"),
    }
    Cancel { flag, signal }
}

pub fn run(g: &GlobalArgs, a: RunArgs) -> anyhow::Result<Outcome> {
    if a.jobs > MAX_JOBS {
        return Err(Usage(format!(
            "--jobs {}: must be at most {MAX_JOBS} (README, \"Limits\")",
            a.jobs
        ))
        .into());
    }
    let session = common::open(g, a.profile.as_deref())?;
    if let Some(outcome) = super::slurm::dispatch(g, &a.slurm, &a.only, a.jobs, &session)? {
        return Ok(outcome);
    }
    let cancel = cancel_flag();
    let opts = RunOptions {
        jobs: a.jobs,
        only: a.only,
        cancel: Arc::clone(&cancel.flag),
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
    Ok(cancel.outcome(&report))
}
