//! Subcommands. Each returns an [`exit::Outcome`] or an error; [`exit`] alone turns them into
//! exit statuses (0 ok, 1 the work failed, 2 usage or configuration, 130 interrupted).

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

mod audit;
mod common;
mod dag;
mod eval;
mod exit;
mod gc;
pub mod optimise;
mod run;
mod run_instance;
mod slurm;
mod status;

/// Optimal shape and motion of undulatory swimmers (Tokić & Yue 2012), end to end.
#[derive(Parser, Debug)]
#[command(name = "swimopt", version, about, long_about = None)]
pub struct Cli {
    #[command(flatten)]
    pub global: GlobalArgs,
    #[command(subcommand)]
    pub command: Command,
}

/// Options every subcommand accepts.
#[derive(Args, Debug, Clone)]
pub struct GlobalArgs {
    /// The study's config file.
    #[arg(
        long,
        global = true,
        value_name = "FILE",
        default_value = "pipeline.yaml"
    )]
    pub config: PathBuf,
    /// The artefact store [default: .swimopt/ beside the config file].
    #[arg(long, global = true, value_name = "DIR")]
    pub store: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Evaluate swimmers: JSON lines {"m": kg, "xi": [9 variables]} in, one JSON object out per line.
    Eval(eval::EvalArgs),
    /// Run an optimiser (mo-cma-es, nsga2, cma-es) on a problem; write the final front as CSV.
    Optimise(optimise::OptimiseArgs),
    /// Bring the study up to date: run every stage instance that is not fresh in the store.
    Run(run::RunArgs),
    /// Show which instances are fresh, stale, missing or pending, and why.
    Status(status::StatusArgs),
    /// Print the DAG of stage instances (text tree, DOT or Mermaid).
    Dag(dag::DagArgs),
    /// Remove stored artefacts that no run record refers to.
    Gc(gc::GcArgs),
    /// Compute one instance (by id or fingerprint) whose inputs are in the store (for cluster
    /// executors).
    #[command(name = "run-instance")]
    RunInstance(run_instance::RunInstanceArgs),
    /// The lineage of a figure (file or name): every upstream instance, data file and seed.
    Provenance(audit::ProvenanceArgs),
    /// Re-hash a figure's lineage against the manifests (and optionally recompute some of it).
    Verify(audit::VerifyArgs),
    /// What changed between two runs: instances and why, parameters, metrics (exit 1 if any).
    Diff(audit::DiffArgs),
}

pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                exit::USAGE
            } else {
                exit::OK
            };
        }
    };
    let g = cli.global;
    let result = match cli.command {
        Command::Eval(args) => eval::run(args),
        Command::Optimise(args) => optimise::run(args),
        Command::Run(args) => run::run(&g, args),
        Command::Status(args) => status::run(&g, args),
        Command::Dag(args) => dag::run(&g, args),
        Command::Gc(args) => gc::run(&g, args),
        Command::RunInstance(args) => run_instance::run(&g, args),
        Command::Provenance(args) => audit::provenance_cmd(&g, args),
        Command::Verify(args) => audit::verify_cmd(&g, args),
        Command::Diff(args) => audit::diff_cmd(&g, args),
    };
    if let Err(e) = &result {
        eprintln!("swimopt: error: {e:#}");
    }
    exit::code(&result)
}
