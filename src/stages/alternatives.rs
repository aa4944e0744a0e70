//! `alternatives[m]`: single-objective CMA-ES runs per mass (Fig. 2's C_P^M and C_P^T lines,
//! and the CMA-ES cross-checks of ESM 1.3.1): minimise C_P^M = P_mech/P0 (`C_P_M`), minimise
//! C_P^T = P_musc/P0 (`C_P_T`), maximise Ũ (`U`) and minimise COT~ (`COT`). Per objective,
//! `1 + restarts` runs of `generations` each: run 0 from Π(m)'s best member for the objective
//! (σ0 = `warm_sigma0`; does local search improve on MO-CMA-ES?), runs 1..=`restarts` from
//! feasible uniform random points (σ0 = `sigma0`) with λ = `population` (0 = 4 + ⌊3 ln 9⌋ = 10)
//! doubled each time (IPOP). One CMA-ES run with λ = 10 from a random point (5 000 evaluations)
//! stalled far from Π's extremes at every mass: most of the box is infeasible. Stream of run r:
//! `ChaCha12Rng::from_seed(derived_seed("alternatives/<o>/<r>", seed, m.to_bits()))`. The result is the
//! best member seen over the runs (penalised fitness, so feasible whenever any feasible point
//! was found).
//!
//! Artefacts: `optima` (one row per objective: the population columns of `sweep`, plus
//! `objective`, `generations` and `evaluations` summed over the runs, `stop` of the best run and
//! `start`, `front` or `random`, where the best run began) and `comparison` (the CMA-ES U- and
//! COT-extremes against Π(m)'s U-optimal and COT-optimal organisms).

use super::common::{
    bools, f64s, fail, population_frame, variable_columns, FrameBuilder, GenerationReporter,
};
use crate::config::schema::AlternativesStage;
use crate::config::ResolvedConfig;
use crate::optim::cmaes::{CmaEs, CmaEsParams};
use crate::optim::constraints::Member;
use crate::optim::driver::{self, Budget, GenerationRecord};
use crate::pipeline::stage::{derived_seed, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::ids::{per_mass, per_mass_id};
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

impl Stage<ResolvedConfig> for Alternatives {
    crate::stage_kind!("alternatives");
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
        let front = inputs
            .of_kind("front")
            .next()
            .ok_or_else(|| fail("alternatives has no front input"))?
            .frame("front")?;
        let runs_per_objective = s.restarts + 1;
        let total = (s.generations * s.objectives.len() * runs_per_objective) as u64;
        let mut frames: Vec<DataFrame> = Vec::new();
        let (mut names, mut gens, mut evals, mut stops, mut starts) =
            (vec![], vec![], vec![], vec![], vec![]);
        let mut step = 0u64;
        for name in &s.objectives {
            let obj = objective(name)
                .ok_or_else(|| fail(format!("stages.alternatives.objectives: unknown `{name}`")))?;
            let problem = super::common::problem(ctx, m, obj)?;
            let lambda0 = if s.population == 0 {
                CmaEsParams::new(9).lambda
            } else {
                s.population
            };
            // Run 0 starts from Π(m)'s best member for the objective (does local search improve
            // on the MO-CMA-ES result?); runs 1..=restarts from feasible random points with λ
            // doubled each time (IPOP), so the check does not rest on Π alone.
            let warm = best_front_member(front, name)?;
            let mut best: Option<(Member, &'static str, String)> = None;
            let (mut n_gen, mut n_eval) = (0u64, 0u64);
            for run in 0..runs_per_objective {
                let (label, x0, lambda, sigma0) = match (run, &warm) {
                    (0, Some(x)) => ("front", Some(x.clone()), lambda0, s.warm_sigma0),
                    (0, None) => continue,
                    (r, _) => ("random", None, lambda0 << (r - 1), s.sigma0),
                };
                let mut p = CmaEsParams::with_lambda(9, lambda);
                p.sigma0 = sigma0;
                p.x0 = x0;
                p.init.attempts_per_point = s.start_attempts;
                let rng = ChaCha12Rng::from_seed(derived_seed(
                    &format!("alternatives/{name}/{run}"),
                    ctx.seed(),
                    m.to_bits(),
                ));
                let mut es = CmaEs::new(&problem, p, rng).map_err(fail)?;
                let mut reporter = GenerationReporter::new(ctx);
                let base = step;
                let mut observer =
                    |r: &GenerationRecord| reporter.report(r, base + r.generation as u64, total);
                let budget = Budget {
                    max_evaluations: usize::MAX,
                    max_generations: Some(s.generations),
                };
                let outcome =
                    driver::run(&mut es, &problem, budget, &mut observer).map_err(fail)?;
                if reporter.cancelled {
                    return Err(StageError::Cancelled);
                }
                step += s.generations as u64;
                n_gen += outcome.generations as u64;
                n_eval += outcome.evaluations as u64;
                if let Some(b) = es.best() {
                    if best
                        .as_ref()
                        .is_none_or(|(a, ..)| b.fitness[0] < a.fitness[0])
                    {
                        best = Some((b.clone(), label, format!("{:?}", outcome.stop)));
                    }
                }
            }
            let (member, label, stop) =
                best.ok_or_else(|| fail(format!("CMA-ES on {name}: no member evaluated")))?;
            frames.push(population_frame(&problem, &[member], ctx.seed())?);
            names.push(name.clone());
            gens.push(n_gen);
            evals.push(n_eval);
            stops.push(stop);
            starts.push(label.to_string());
        }
        let mut optima = frames
            .into_iter()
            .reduce(|a, b| a.vstack(&b).expect("same schema"))
            .ok_or_else(|| fail("stages.alternatives.objectives is empty"))?;
        optima.with_column(Column::new("objective".into(), names.clone()))?;
        optima.with_column(Column::new("generations".into(), gens))?;
        optima.with_column(Column::new("evaluations".into(), evals))?;
        optima.with_column(Column::new("stop".into(), stops))?;
        optima.with_column(Column::new("start".into(), starts))?;
        optima.rechunk_mut();

        let comparison = compare(&optima, front)?;
        Ok(Outputs::default()
            .frame("optima", optima)
            .frame("comparison", comparison))
    }
}

/// Optimiser coordinates `[log10 Re, ĥ_T/L, R0, R1, D/L, B/L, C0, C1, C2]` of the member of Π(m)
/// best for objective `name` (an `objective` name, which is also its C20 column: largest U,
/// smallest COT, C_P^M or C_P^T), if Π has one with a finite value.
fn best_front_member(front: &DataFrame, name: &str) -> Result<Option<Vec<f64>>, StageError> {
    let maximise = matches!(objective(name), Some(SwimmerObjective::Speed));
    let v = f64s(front, name)?;
    let better = |a: f64, b: f64| if maximise { a > b } else { a < b };
    let mut best: Option<usize> = None;
    for (i, &x) in v.iter().enumerate() {
        if x.is_finite() && best.is_none_or(|b| better(x, v[b])) {
            best = Some(i);
        }
    }
    let Some(i) = best else { return Ok(None) };
    variable_columns()
        .into_iter()
        .map(|c| Ok(f64s(front, c)?[i]))
        .collect::<Result<Vec<f64>, StageError>>()
        .map(Some)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Three front members: row 1 is the fastest, row 2 the cheapest, row 0 has a NaN speed.
    fn front() -> DataFrame {
        let mut fb = FrameBuilder::new()
            .f64("U", vec![f64::NAN, 1.2, 0.4])
            .f64("COT", vec![0.5, 0.3, 0.1]);
        for (k, c) in variable_columns().into_iter().enumerate() {
            fb = fb.f64(c, (0..3).map(|row| (10 * row + k) as f64).collect());
        }
        fb.build().unwrap()
    }

    #[test]
    fn the_warm_start_is_the_front_member_best_for_the_objective() {
        let f = front();
        let row = |r: usize| (0..9).map(|k| (10 * r + k) as f64).collect::<Vec<f64>>();
        // U is maximised and the NaN row is skipped; COT is minimised.
        assert_eq!(best_front_member(&f, "U").unwrap(), Some(row(1)));
        assert_eq!(best_front_member(&f, "COT").unwrap(), Some(row(2)));
        assert!(
            best_front_member(&f, "C_P_M").is_err(),
            "a missing column is an error"
        );
        assert_eq!(best_front_member(&f.head(Some(0)), "U").unwrap(), None);
    }
}
