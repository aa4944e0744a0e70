//! `merge[m]`: the union of the final sweep populations of every seed of one mass (ESM 1.3.1),
//! rows in seed order, with the sweep's `seed` column telling where each row came from. With
//! `stages.merge.dedupe`, a row whose nine optimiser-coordinate variables are bit-identical to
//! an earlier row's is dropped (first occurrence kept).

use super::common::{f64s, fail, variable_columns};
use crate::config::ResolvedConfig;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::ids::{per_mass, sweep_id};
use polars_core::prelude::*;
use std::collections::HashSet;

/// The merge stage.
pub struct Merge;

impl Stage<ResolvedConfig> for Merge {
    crate::stage_kind!("merge");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        cfg.masses
            .iter()
            .map(|&m| {
                let mut s = per_mass("merge", m).param(cfg, "stages.merge");
                for &seed in &cfg.seeds {
                    s = s.input(sweep_id(m, seed));
                }
                s
            })
            .collect()
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let dedupe: bool = ctx.param("stages.merge.dedupe")?;
        let frames: Vec<&DataFrame> = inputs
            .of_kind("sweep")
            .map(|a| a.frame("population"))
            .collect::<Result<_, _>>()?;
        let population = merge_frames(&frames, dedupe)?;
        Ok(Outputs::default().frame("population", population))
    }
}

/// Stacks `frames` in order; with `dedupe`, keeps only the first row of each distinct vector of
/// optimiser-coordinate variables (compared bit for bit).
pub fn merge_frames(frames: &[&DataFrame], dedupe: bool) -> Result<DataFrame, StageError> {
    let mut out: Option<DataFrame> = None;
    for df in frames {
        out = Some(match out {
            None => (*df).clone(),
            Some(acc) => acc.vstack(df)?,
        });
    }
    let mut df = out.ok_or_else(|| fail("merge has no sweep inputs"))?;
    if dedupe {
        let cols: Vec<Vec<f64>> = variable_columns()
            .iter()
            .map(|c| f64s(&df, c))
            .collect::<Result<_, _>>()?;
        let mut seen = HashSet::new();
        let keep: Vec<bool> = (0..df.height())
            .map(|i| seen.insert(cols.iter().map(|c| c[i].to_bits()).collect::<Vec<u64>>()))
            .collect();
        let mask = BooleanChunked::from_slice("keep".into(), &keep);
        df = df.filter(&mask)?;
    }
    df.rechunk_mut();
    Ok(df)
}
