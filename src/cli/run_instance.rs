//! `swimopt run-instance`: one instance, for cluster executors (a Slurm array task runs
//! `swimopt run-instance <fingerprint>` against a shared store).

use super::common;
use super::exit::Outcome;
use super::run::cancel_flag;
use super::GlobalArgs;
use clap::Args;
use swimopt::pipeline::ops::{self, RunOptions};
use swimopt::pipeline::progress::Mode;

#[derive(Args, Debug)]
pub struct RunInstanceArgs {
    /// Instance id (e.g. `sweep[m=0.1,seed=3]`) or fingerprint (at least 8 leading hex digits).
    pub instance: String,
    /// Profile of the config to apply.
    #[arg(long, value_name = "P")]
    pub profile: Option<String>,
}

pub fn run(g: &GlobalArgs, a: RunInstanceArgs) -> anyhow::Result<Outcome> {
    let session = common::open(g, a.profile.as_deref())?;
    let cancel = cancel_flag();
    let opts = RunOptions {
        jobs: 1,
        only: Vec::new(),
        cancel: std::sync::Arc::clone(&cancel.flag),
        mode: Mode::Plain,
    };
    let report = ops::run_instance(&session, &a.instance, &opts)?;
    Ok(cancel.outcome(&report))
}
