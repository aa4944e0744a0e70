//! `swimopt dag`.

use super::common;
use super::exit::Outcome;
use super::GlobalArgs;
use clap::{Args, ValueEnum};

#[derive(Args, Debug)]
pub struct DagArgs {
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Profile of the config to apply.
    #[arg(long, value_name = "P")]
    pub profile: Option<String>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Format {
    /// A tree from each final instance down to its inputs.
    Text,
    /// Graphviz DOT.
    Dot,
    /// Mermaid flowchart.
    Mermaid,
}

pub fn run(g: &GlobalArgs, a: DagArgs) -> anyhow::Result<Outcome> {
    let session = common::open(g, a.profile.as_deref())?;
    let d = &session.dag;
    out!(
        "{}",
        match a.format {
            Format::Text => d.render_text(),
            Format::Dot => d.render_dot(),
            Format::Mermaid => d.render_mermaid(),
        }
    );
    Ok(Outcome::Success)
}
