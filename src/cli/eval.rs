//! `swimopt eval`: placeholder until the model lands.
use clap::Args;

#[derive(Args, Debug)]
pub struct EvalArgs {}

pub fn run(_args: EvalArgs) -> anyhow::Result<i32> {
    anyhow::bail!("swimopt eval is not built yet")
}
