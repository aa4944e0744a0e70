//! Subcommands. Each returns an [`exit::Outcome`] or an error; [`exit`] alone turns them into
//! exit statuses (0 ok, 1 the work failed — a stage, a bad input line, output that cannot be
//! written —, 2 usage or configuration, 128 + the signal for an interrupted run).

use clap::parser::ValueSource;
use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use std::path::PathBuf;

#[macro_use]
mod output;
mod audit;
mod common;
mod dag;
mod diff_html;
mod eval;
mod exit;
mod export;
mod gc;
pub mod optimise;
mod run;
mod run_instance;
mod show;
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
    /// List a stored instance's artefacts (by id or fingerprint prefix), or print one as CSV or
    /// JSON.
    Show(show::ShowArgs),
    /// Write a run's results as a tidy dataset: Parquet tables, datapackage.json, README.md.
    Export(export::ExportArgs),
}

pub fn main() -> i32 {
    let parsed = Cli::command()
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m).map(|c| (c, m)));
    let (cli, matches) = match parsed {
        Ok(x) => x,
        Err(e) => {
            // `--help > /dev/full` is a failed write too.
            return match (e.print(), e.use_stderr()) {
                (Err(_), _) => exit::FAILURE,
                (Ok(()), true) => exit::USAGE,
                (Ok(()), false) => exit::OK,
            };
        }
    };
    // Was a global option typed (not its default)? `eval` and `optimise` take `--config` only
    // when given.
    let given = |id: &str| {
        let typed = |m: &clap::ArgMatches| m.value_source(id) == Some(ValueSource::CommandLine);
        typed(&matches) || matches.subcommand().is_some_and(|(_, m)| typed(m))
    };
    let g = cli.global;
    let config = given("config").then(|| g.config.clone());
    let result = match cli.command {
        _ if given("store") && matches!(cli.command, Command::Eval(_) | Command::Optimise(_)) => {
            Err(exit::Usage(
                "--store is for the pipeline commands; eval and optimise use no store".into(),
            )
            .into())
        }
        Command::Eval(args) => eval::run(args, config.as_deref()),
        Command::Optimise(args) => optimise::run(args, config.as_deref()),
        Command::Run(args) => run::run(&g, args),
        Command::Status(args) => status::run(&g, args),
        Command::Dag(args) => dag::run(&g, args),
        Command::Gc(args) => gc::run(&g, args),
        Command::RunInstance(args) => run_instance::run(&g, args),
        Command::Provenance(args) => audit::provenance_cmd(&g, args),
        Command::Verify(args) => audit::verify_cmd(&g, args),
        Command::Diff(args) => audit::diff_cmd(&g, args),
        Command::Show(args) => show::run(&g, args),
        Command::Export(args) => export::run(&g, args),
    };
    if let Err(e) = &result {
        eprintln!("swimopt: error: {e:#}");
    }
    let code = exit::code(&result);
    // A failed write to stdout is reported once, here, and fails the command.
    match output::finish() {
        Ok(()) => code,
        Err(e) => {
            eprintln!("swimopt: error: {e}");
            code.max(exit::FAILURE)
        }
    }
}
