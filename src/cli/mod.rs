//! Subcommands. Exit codes follow ripgrep's convention: 0 ok, 1 a failure of the work itself
//! (a bad input line, a failed stage), 2 a usage or configuration error.

use clap::{Parser, Subcommand};

mod eval;
pub mod optimise;

/// Optimal shape and motion of undulatory swimmers (Tokić & Yue 2012), end to end.
#[derive(Parser, Debug)]
#[command(name = "swimopt", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Evaluate swimmers: JSON lines {"m": kg, "xi": [9 variables]} in, one JSON object out per line.
    Eval(eval::EvalArgs),
    /// Run an optimiser (mo-cma-es, nsga2, cma-es) on a problem; write the final front as CSV.
    Optimise(optimise::OptimiseArgs),
}

pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        Command::Eval(args) => eval::run(args),
        Command::Optimise(args) => optimise::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("swimopt: error: {e:#}");
            2
        }
    }
}
