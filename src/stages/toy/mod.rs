//! The engine's demonstration stages, small enough for the test suite to run in seconds while
//! exercising everything the real study needs: per-(mass, seed) instances with a seeded random
//! stream, a merge over seeds, a summary over masses and a "figure" published outside the store.
//! Select them with `pipeline: [toy_sweep, toy_merge, toy_summary, toy_fig]`. The figure is a
//! module of its own ([`fig`]), so that its code can change without the others.

pub mod fig;

use super::ids::{per_mass_id, per_seed_id};
use crate::config::{mass_label, ResolvedConfig};
use crate::model::ModelConstants;
use crate::pipeline::frame::{f64s, fail};
use crate::pipeline::stage::{derived_seed, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use polars_core::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Duration;

fn sweep_id(m: f64, seed: u64) -> String {
    per_seed_id("toy_sweep", m, seed)
}

fn merge_id(m: f64) -> String {
    per_mass_id("toy_merge", m)
}

/// `toy_sweep[m,seed]`: `toy.rows` random rows, y = x · F0/150 kPa · (1 + |log10 m|), in
/// `toy.steps` steps of `toy.sleep_ms` each.
pub struct ToySweep;

impl Stage<ResolvedConfig> for ToySweep {
    crate::stage_kind!("toy_sweep");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let mut v = Vec::new();
        for &m in &cfg.masses {
            for &seed in &cfg.seeds {
                let fails = cfg
                    .toy
                    .fail_masses
                    .iter()
                    .any(|&f| mass_label(f) == mass_label(m));
                v.push(
                    InstanceSpec::new(
                        "toy_sweep",
                        &[("m", mass_label(m)), ("seed", seed.to_string())],
                    )
                    .value("m", m)
                    .param(cfg, "model")
                    .param(cfg, "toy.rows")
                    .param(cfg, "toy.steps")
                    .untracked("sleep_ms", cfg.toy.sleep_ms)
                    .untracked("fail", fails)
                    .untracked(
                        "panic",
                        cfg.toy
                            .panic_masses
                            .iter()
                            .any(|&f| mass_label(f) == mass_label(m)),
                    )
                    .seed(seed),
                );
            }
        }
        v
    }
    fn run(&self, ctx: &Ctx, _inputs: &Inputs) -> Result<Outputs, StageError> {
        let m: f64 = ctx.param("m")?;
        let model: ModelConstants = ctx.param("model")?;
        let rows: usize = ctx.param("toy.rows")?;
        let steps: u64 = ctx.param("toy.steps")?;
        let sleep: u64 = ctx.untracked("sleep_ms", 0);
        if ctx.untracked("fail", false) {
            return Err(StageError::Failed(format!(
                "toy failure requested for m={}",
                mass_label(m)
            )));
        }
        if ctx.untracked("panic", false) {
            panic!("toy panic requested for m={}", mass_label(m));
        }
        let mut rng = ChaCha8Rng::from_seed(derived_seed("toy_sweep", ctx.seed(), m.to_bits()));
        for s in 1..=steps {
            ctx.check_cancelled()?;
            std::thread::sleep(Duration::from_millis(sleep));
            ctx.add_evaluations((rows as u64).div_ceil(steps));
            ctx.progress(s, steps, "step");
        }
        let x: Vec<f64> = (0..rows).map(|_| rng.random::<f64>()).collect();
        let scale = model.f0 / 150e3 * (1.0 + m.log10().abs());
        let y: Vec<f64> = x.iter().map(|x| x * scale).collect();
        let i: Vec<u32> = (0..rows as u32).collect();
        let df = df!(
            "m" => vec![m; rows],
            "seed" => vec![ctx.seed(); rows],
            "i" => i,
            "x" => x,
            "y" => y,
        )?;
        Ok(Outputs::default().frame("population", df))
    }
}

/// `toy_merge[m]`: the union over seeds of the sweep rows with y > `toy.merge_threshold`.
pub struct ToyMerge;

impl Stage<ResolvedConfig> for ToyMerge {
    crate::stage_kind!("toy_merge");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        cfg.masses
            .iter()
            .map(|&m| {
                let mut s = InstanceSpec::new("toy_merge", &[("m", mass_label(m))])
                    .param(cfg, "toy.merge_threshold");
                for &seed in &cfg.seeds {
                    s = s.input(sweep_id(m, seed));
                }
                s
            })
            .collect()
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let threshold: f64 = ctx.param("toy.merge_threshold")?;
        let mut out: Option<DataFrame> = None;
        for a in inputs.of_kind("toy_sweep") {
            let df = a.frame("population")?;
            let mask = df.column("y")?.f64()?.gt(threshold);
            let kept = df.filter(&mask)?;
            out = Some(match out {
                None => kept,
                Some(acc) => acc.vstack(&kept)?,
            });
        }
        let df = out.ok_or_else(|| fail("toy_merge has no inputs"))?;
        Ok(Outputs::default().frame("population", df))
    }
}

/// `toy_summary`: per mass, the number of merged rows and their mean y.
pub struct ToySummary;

impl Stage<ResolvedConfig> for ToySummary {
    crate::stage_kind!("toy_summary");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let mut s = InstanceSpec::new("toy_summary", &[]);
        for &m in &cfg.masses {
            s = s.input(merge_id(m));
        }
        vec![s]
    }
    fn run(&self, _ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let (mut ms, mut ns, mut means) = (Vec::new(), Vec::new(), Vec::new());
        for a in inputs.of_kind("toy_merge") {
            let df = a.frame("population")?;
            let y = f64s(df, "y")?;
            let m = f64s(df, "m")?.first().copied().unwrap_or(f64::NAN);
            ms.push(m);
            ns.push(y.len() as u64);
            means.push(y.iter().sum::<f64>() / y.len().max(1) as f64);
        }
        let df = df!("m" => ms, "n" => ns, "mean_y" => means)?;
        Ok(Outputs::default().frame("summary", df))
    }
}
