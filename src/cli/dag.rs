//! `swimopt dag`.

use super::common;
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

pub fn run(g: &GlobalArgs, a: DagArgs) -> anyhow::Result<i32> {
    let session = match common::open(g, a.profile.as_deref()) {
        Ok(s) => s,
        Err(e) => return Ok(common::fail(&e)),
    };
    let d = &session.dag;
    out!(
        "{}",
        match a.format {
            Format::Text => d.render_text(),
            Format::Dot => d.render_dot(),
            Format::Mermaid => d.render_mermaid(),
        }
    );
    Ok(0)
}
