//! `swimopt gc`.

use super::exit::Outcome;
use super::GlobalArgs;
use clap::Args;
use std::path::PathBuf;
use swimopt::pipeline::ops;

#[derive(Args, Debug)]
pub struct GcArgs {
    /// List what would be removed, remove nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Go on when a run record cannot be read, as if it did not exist: what only it refers
    /// to is removed. Without it, gc stops at such a record (exit 1) and removes nothing.
    #[arg(long)]
    pub ignore_unreadable_records: bool,
}

pub fn run(g: &GlobalArgs, a: GcArgs) -> anyhow::Result<Outcome> {
    let store = g.store.clone().unwrap_or_else(|| {
        match g.config.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        }
        .join(".swimopt")
    });
    let r = ops::gc(&store, a.dry_run, a.ignore_unreadable_records)?;
    let verb = if a.dry_run { "would remove" } else { "removed" };
    for (fp, bytes) in &r.removed {
        outln!("{verb} {fp} ({bytes} bytes)");
    }
    let total: u64 = r.removed.iter().map(|(_, b)| b).sum();
    eprintln!(
        "swimopt: gc {verb} {} instances ({total} bytes), kept {}",
        r.removed.len(),
        r.kept
    );
    Ok(Outcome::Success)
}
