//! `swimopt show ID [ARTEFACT]`: list a stored instance's artefacts, or print one
//! (`swimopt::audit::show`). Exit status (`exit`): 0 ok, 2 an unknown instance, run or artefact
//! or a format the artefact cannot have, 1 a stored file that cannot be read or fails its hash.

use super::audit::open_run;
use super::exit::{Outcome, Usage};
use super::GlobalArgs;
use clap::{Args, ValueEnum};
use std::io::Write;
use swimopt::audit::show::{self, ArtefactKind};

/// How to print an artefact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ShowFormat {
    /// Comma-separated values with a header line (tables only).
    Csv,
    /// A table as an array of row objects; a JSON document as itself.
    Json,
}

#[derive(Args, Debug)]
pub struct ShowArgs {
    /// The instance: its id (`front[m=1]`, `allometry`), a stage kind with a single instance,
    /// or at least 8 hex digits of its fingerprint.
    pub id: String,
    /// The artefact to print (`front`, `summary`, `figures/fig2.png`; as listed without it).
    /// Without it, the instance's artefacts are listed: name, kind, rows, columns, bytes,
    /// SHA-256.
    pub artefact: Option<String>,
    /// The run whose instance to show: `latest` (default), `latest~N`, a run id (or unique
    /// prefix), or a git revision whose commit a run record holds.
    #[arg(long, value_name = "RUN", default_value = "latest")]
    pub run: String,
    /// Output format of the artefact [default: csv for a table, json for a JSON document].
    /// A published file (a figure) is copied to stdout as it is.
    #[arg(long, value_enum)]
    pub format: Option<ShowFormat>,
    /// Print the stored file's path instead of its contents (e.g. for `pl.read_parquet(...)`);
    /// without ARTEFACT, the instance's directory in the store.
    #[arg(long)]
    pub path: bool,
}

pub fn run(g: &GlobalArgs, a: ShowArgs) -> anyhow::Result<Outcome> {
    let (store, record) = open_run(g, &a.run)?;
    let record = &record;
    let located = show::locate(&store, record, &a.id)?;
    let out = std::io::stdout();
    let mut out = std::io::BufWriter::new(out.lock());
    let Some(name) = &a.artefact else {
        if a.path {
            writeln!(
                out,
                "{}",
                store.object_dir(&located.manifest.fingerprint).display()
            )?;
        } else {
            let items = show::artefacts(&store, &located.manifest);
            write!(out, "{}", show::listing(&located, record, &items))?;
        }
        out.flush()?;
        return Ok(Outcome::Success);
    };
    let art = show::find_artefact(&store, &located.manifest, name)?;
    if a.path {
        writeln!(out, "{}", art.path.display())?;
        out.flush()?;
        return Ok(Outcome::Success);
    }
    let bad_format = |what: &str| -> anyhow::Result<Outcome> {
        Err(Usage(format!(
            "{} is {what}; --format {:?} does not apply (use --path for the file)",
            art.name,
            a.format.expect("a format was given")
        ))
        .into())
    };
    match (art.kind, a.format) {
        (ArtefactKind::Table, f) => {
            let df = show::read_table(&art)?;
            if f == Some(ShowFormat::Json) {
                show::write_json_records(&df, &mut out)?;
            } else {
                show::write_csv(&df, &mut out)?;
            }
        }
        (ArtefactKind::Json, None | Some(ShowFormat::Json)) => {
            let bytes = show::read_checked(&art)?;
            let v: serde_json::Value = serde_json::from_slice(&bytes)?;
            serde_json::to_writer_pretty(&mut out, &v)?;
            writeln!(out)?;
        }
        (ArtefactKind::Json, Some(_)) => return bad_format("a JSON document"),
        (ArtefactKind::File, None) => {
            let bytes = show::read_checked(&art)?;
            out.write_all(&bytes)?;
        }
        (ArtefactKind::File, Some(_)) => return bad_format("a published file"),
    }
    out.flush()?;
    Ok(Outcome::Success)
}
