//! `alternatives[m]`: single-objective CMA-ES runs per mass (Fig. 2's C_P^M and C_P^T lines,
//! and the CMA-ES cross-checks of ESM 1.3.1): minimise C_P^M = P_mech/P0 (`C_P_M`), minimise
//! C_P^T = P_musc/P0 (`C_P_T`), maximise Ũ (`U`) and minimise COT~ (`COT`), each with the
//! settings of `stages.alternatives` (λ = `population`, 0 = 4 + ⌊3 ln 9⌋ = 10; `generations`;
//! `sigma0`). Stream of objective o: `ChaCha12Rng::from_seed(derived_seed("alternatives/<o>",
//! seed, m))`. The result of a run is the best member seen (penalised fitness, so feasible
//! whenever any feasible point was found).
//!
//! Artefacts: `optima` (one row per objective: the population columns of `sweep`, plus
//! `objective`, `generations`, `evaluations`, `stop`) and `comparison` (the CMA-ES U- and
//! COT-extremes against Π(m)'s U-optimal and COT-optimal organisms).

use super::common::{bools, f64s, fail, population_frame, FrameBuilder, GenerationReporter};
use crate::config::schema::AlternativesStage;
use crate::config::ResolvedConfig;
use crate::optim::cmaes::{CmaEs, CmaEsParams};
use crate::optim::driver::{self, Budget, GenerationRecord};
use crate::pipeline::stage::{derived_seed, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::pipeline::study::{per_mass, per_mass_id};
use crate::swimmer_problem::SwimmerObjective;
use polars::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

/// The swimmer objective of a `stages.alternatives.objectives` name.
pub fn objective(name: &str) -> Option<SwimmerObjective> {
    match name {
        "C_P_M" => Some(SwimmerObjective::PowerCoefficientMech),
        "C_P_T" => Some(SwimmerObjective::PowerCoefficientMusc),
        "U" => Some(SwimmerObjective::Speed),
        "COT" => Some(SwimmerObjective::Cost),
        _ => None,
    }
}

/// The alternatives stage.
pub struct Alternatives;

impl Stage for Alternatives {
    fn kind(&self) -> &'static str {
        "alternatives"
    }
    fn code_deps(&self) -> &'static [&'static str] {
        &[
            "model",
            "optim",
            "swimmer_problem",
            "stages/common",
            "stages/alternatives",
        ]
    }
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        cfg.masses
            .iter()
            .map(|&m| {
                per_mass("alternatives", m)
                    .param(cfg, "model")
                    .param(cfg, "bounds")
                    .param(cfg, "stages.alternatives")
                    .input(per_mass_id("front", m))
                    .seed(cfg.seeds[0])
            })
            .collect()
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let m: f64 = ctx.param("m")?;
        let s: AlternativesStage = ctx.param("stages.alternatives")?;
        let total = (s.generations * s.objectives.len()) as u64;
        let mut frames: Vec<DataFrame> = Vec::new();
        let (mut names, mut gens, mut evals, mut stops) = (vec![], vec![], vec![], vec![]);
        for (k, name) in s.objectives.iter().enumerate() {
            let obj = objective(name)
                .ok_or_else(|| fail(format!("stages.alternatives.objectives: unknown `{name}`")))?;
            let problem = super::common::problem(ctx, m, obj)?;
            let mut p = if s.population == 0 {
                CmaEsParams::new(9)
            } else {
                CmaEsParams::with_lambda(9, s.population)
            };
            p.sigma0 = s.sigma0;
            let rng = ChaCha12Rng::from_seed(derived_seed(
                &format!("alternatives/{name}"),
                ctx.seed(),
                m,
            ));
            let mut es = CmaEs::new(&problem, p, rng).map_err(fail)?;
            let mut reporter = GenerationReporter::new(ctx);
            let mut observer = |r: &GenerationRecord| {
                reporter.report(r, (k * s.generations + r.generation) as u64, total)
            };
            let budget = Budget {
                max_evaluations: usize::MAX,
                max_generations: Some(s.generations),
            };
            let outcome = driver::run(&mut es, &problem, budget, &mut observer).map_err(fail)?;
            if reporter.cancelled {
                return Err(StageError::Cancelled);
            }
            let best = es
                .best()
                .cloned()
                .ok_or_else(|| fail(format!("CMA-ES on {name}: no member evaluated")))?;
            frames.push(population_frame(&problem, &[best], ctx.seed())?);
            names.push(name.clone());
            gens.push(outcome.generations as u64);
            evals.push(outcome.evaluations as u64);
            stops.push(format!("{:?}", outcome.stop));
        }
        let mut optima = frames
            .into_iter()
            .reduce(|a, b| a.vstack(&b).expect("same schema"))
            .ok_or_else(|| fail("stages.alternatives.objectives is empty"))?;
        optima.with_column(Column::new("objective".into(), names.clone()))?;
        optima.with_column(Column::new("generations".into(), gens))?;
        optima.with_column(Column::new("evaluations".into(), evals))?;
        optima.with_column(Column::new("stop".into(), stops))?;
        optima.rechunk_mut();

        let front = inputs
            .of_kind("front")
            .next()
            .ok_or_else(|| fail("alternatives has no front input"))?
            .frame("front")?;
        let comparison = compare(&optima, front)?;
        Ok(Outputs::default()
            .frame("optima", optima)
            .frame("comparison", comparison))
    }
}

/// The CMA-ES extremes against Π's: rows `U` (CMA-ES `U` run vs Π's `u_opt`) and `COT`
/// (`COT` run vs `cot_opt`), for the objectives that were run.
pub fn compare(optima: &DataFrame, front: &DataFrame) -> Result<DataFrame, StageError> {
    let objectives: Vec<String> = optima
        .column("objective")?
        .str()?
        .iter()
        .map(|s| s.unwrap_or("").to_string())
        .collect();
    let ou = f64s(optima, "U")?;
    let oc = f64s(optima, "COT")?;
    let ofeas = bools(optima, "feasible")?;
    let fu = f64s(front, "U")?;
    let fc = f64s(front, "COT")?;
    let u_opt = bools(front, "u_opt")?.iter().position(|&b| b);
    let cot_opt = bools(front, "cot_opt")?.iter().position(|&b| b);
    let (mut q, mut cm, mut pi, mut rel, mut better, mut feas) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for (quantity, vals, front_vals, at, maximise) in [
        ("U", &ou, &fu, u_opt, true),
        ("COT", &oc, &fc, cot_opt, false),
    ] {
        let Some(i) = objectives.iter().position(|o| o == quantity) else {
            continue;
        };
        let c = vals[i];
        let f = at.map_or(f64::NAN, |k| front_vals[k]);
        q.push(quantity.to_string());
        cm.push(c);
        pi.push(f);
        rel.push((c - f) / f);
        better.push(if maximise { c > f } else { c < f });
        feas.push(ofeas[i]);
    }
    FrameBuilder::new()
        .str("quantity", q)
        .f64("cmaes", cm)
        .f64("front", pi)
        .f64("relative_difference", rel)
        .bool("cmaes_better", better)
        .bool("cmaes_feasible", feas)
        .build()
}
