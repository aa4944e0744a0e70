//! `swimopt status`.

use super::common;
use super::exit::Outcome;
use super::GlobalArgs;
use clap::Args;
use swimopt::pipeline::ops::{self, State};

#[derive(Args, Debug)]
pub struct StatusArgs {
    /// Profile of the config to apply.
    #[arg(long, value_name = "P")]
    pub profile: Option<String>,
    /// One JSON array on stdout: {id, state, fingerprint, reasons} per instance.
    #[arg(long)]
    pub json: bool,
}

pub fn run(g: &GlobalArgs, a: StatusArgs) -> anyhow::Result<Outcome> {
    let session = common::open(g, a.profile.as_deref())?;
    let lines = ops::status(&session)?;
    if a.json {
        let v: Vec<serde_json::Value> = lines
            .iter()
            .map(|l| {
                serde_json::json!({
                    "id": l.id,
                    "state": l.state.name(),
                    "fingerprint": l.fingerprint,
                    "reasons": l.reasons,
                })
            })
            .collect();
        outln!("{}", serde_json::Value::Array(v));
        return Ok(Outcome::Success);
    }
    let width = lines.iter().map(|l| l.id.len()).max().unwrap_or(0);
    for l in &lines {
        let why = if l.reasons.is_empty() {
            String::new()
        } else {
            format!("  {}", l.reasons.join("; "))
        };
        let line = format!("{:<8} {:<width$}{why}", l.state.name(), l.id);
        outln!("{}", line.trim_end());
    }
    super::slurm::print_status(&session, &lines);
    let fresh = lines.iter().filter(|l| l.state == State::Fresh).count();
    eprintln!("swimopt: {fresh} of {} instances fresh", lines.len());
    Ok(Outcome::Success)
}
