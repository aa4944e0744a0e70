//! `swimopt export DIR [--run RUN]`: a run's results as a tidy dataset (Parquet tables, a
//! Frictionless `datapackage.json`, a README; `swimopt::audit::export`). Exit status (`exit`):
//! 0 ok, 2 an unknown run, 1 a failure while reading or writing.

use super::audit::open_run;
use super::exit::Outcome;
use super::GlobalArgs;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// The directory to write (created if needed; an earlier export's files are replaced).
    pub dir: PathBuf,
    /// The run to export: `latest` (default), `latest~N`, a run id (or unique prefix), or a git
    /// revision whose commit a run record holds.
    #[arg(long, value_name = "RUN", default_value = "latest")]
    pub run: String,
}

pub fn run(g: &GlobalArgs, a: ExportArgs) -> anyhow::Result<Outcome> {
    let (store, record) = open_run(g, &a.run)?;
    let record = &record;
    let s = swimopt::audit::export::export(&store, record, &a.dir)?;
    for why in &s.skipped {
        eprintln!("swimopt: note: not exported: {why}");
    }
    let tables: Vec<String> = s
        .tables
        .iter()
        .map(|(n, rows)| format!("{n} ({rows} rows)"))
        .collect();
    eprintln!(
        "swimopt: run {} exported to {}: {}; datapackage.json, README.md",
        record.id,
        a.dir.display(),
        tables.join(", ")
    );
    Ok(Outcome::Success)
}
