//! `nsga2[m]` for the masses of `stages.nsga2.masses`: the NSGA-II cross-check of ESM 1.3.1.
//! NSGA-II (`optim::nsga2`, population `stages.nsga2.population`, SBX with
//! `crossover_prob`/`crossover_eta`, polynomial mutation with `mutation_eta` and p_m = 1/9) on
//! the same problem as the sweep, stream `ChaCha12Rng::from_seed(derived_seed("nsga2", seed, m.to_bits()))`
//! with the first of `seeds`. Equal evaluations: the run stops after `stages.nsga2.generations`
//! or before a generation would take it past the evaluations of all the MO-CMA-ES runs of that
//! mass together (the runs whose union is Π(m); read from their `generations` logs), whichever
//! comes first; both counts are reported.
//!
//! Artefacts: `front` (NSGA-II's final feasible non-dominated set, the columns of `front[m]`),
//! `generations` (its per-generation log, columns as the sweep's) and `comparison` (one row per
//! algorithm: `algorithm`, `evaluations`, `front_size`, `hypervolume`, `reference_0`,
//! `reference_1`). Both hypervolumes use one reference point in (−Ũ, COT~): `fixed` → that
//! point; `nadir_margin` → the nadir of the two fronts together plus `margin` times their joint
//! extent.

use super::common::{
    f64s, fail, generations_frame, log_reference, population_frame, FrameBuilder,
    GenerationReporter,
};
use super::front::{pareto_front, reference_point};
use crate::config::schema::{Nsga2Stage, Optimiser, ReferencePoint};
use crate::config::ResolvedConfig;
use crate::optim::driver::{self, Budget, GenerationRecord, Optimiser as _};
use crate::optim::nsga2::{Nsga2, Nsga2Params};
use crate::optim::pareto;
use crate::pipeline::stage::{derived_seed, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::ids::{per_mass, per_mass_id, sweep_id};
use crate::swimmer_problem::SwimmerObjective;
use polars::prelude::DataFrame;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

/// The NSGA-II stage.
pub struct Nsga2Run;

fn normalised(front: &DataFrame) -> Result<Vec<[f64; 2]>, StageError> {
    let u = f64s(front, "U_norm")?;
    let c = f64s(front, "COT_norm")?;
    Ok(u.iter().zip(&c).map(|(u, c)| [-u, *c]).collect())
}

impl Stage<ResolvedConfig> for Nsga2Run {
    crate::stage_kind!("nsga2");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        cfg.stages
            .nsga2
            .masses
            .iter()
            .map(|&m| {
                let mut s = per_mass("nsga2", m)
                    .param(cfg, "model")
                    .param(cfg, "bounds")
                    .param(cfg, "stages.nsga2")
                    .param(cfg, "optimiser")
                    .input(per_mass_id("front", m))
                    .seed(cfg.seeds[0]);
                for &seed in &cfg.seeds {
                    s = s.input(sweep_id(m, seed));
                }
                s
            })
            .collect()
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let m: f64 = ctx.param("m")?;
        let s: Nsga2Stage = ctx.param("stages.nsga2")?;
        let opt: Optimiser = ctx.param("optimiser")?;
        let reference: ReferencePoint = opt.reference_point.clone();
        let mut mo_evaluations = 0u64;
        for a in inputs.of_kind("sweep") {
            let g = a.frame("generations")?;
            let e = g.column("evaluations")?.u64()?;
            mo_evaluations += e.get(e.len().saturating_sub(1)).unwrap_or(0);
        }
        let problem = super::common::problem(ctx, m, SwimmerObjective::SpeedAndCost)?;
        let mut p = Nsga2Params::new(s.population);
        p.p_c = s.crossover_prob;
        p.eta_c = s.crossover_eta;
        p.eta_m = s.mutation_eta;
        p.log_reference = log_reference(&opt);
        let rng = ChaCha12Rng::from_seed(derived_seed("nsga2", ctx.seed(), m.to_bits()));
        let mut es = Nsga2::new(&problem, p, rng).map_err(fail)?;
        let mut log: Vec<GenerationRecord> = Vec::new();
        let mut reporter = GenerationReporter::new(ctx);
        let total = s.generations as u64;
        let mut observer = |r: &GenerationRecord| {
            log.push(r.clone());
            reporter.report(r, r.generation as u64, total)
        };
        let budget = Budget {
            max_evaluations: if mo_evaluations > 0 {
                mo_evaluations as usize
            } else {
                usize::MAX
            },
            max_generations: Some(s.generations),
        };
        driver::run(&mut es, &problem, budget, &mut observer).map_err(fail)?;
        if reporter.cancelled {
            return Err(StageError::Cancelled);
        }
        let pop = population_frame(&problem, &es.population(), ctx.seed())?;
        let (front, _) = pareto_front(&pop, 0.0, &reference)?;

        let mo_front = inputs
            .of_kind("front")
            .next()
            .ok_or_else(|| fail("nsga2 has no front input"))?
            .frame("front")?;
        let a = normalised(mo_front)?;
        let b = normalised(&front)?;
        let both: Vec<[f64; 2]> = a.iter().chain(&b).copied().collect();
        let r = if both.is_empty() {
            [f64::NAN; 2]
        } else {
            reference_point(&both, &reference)
        };
        let hv = |pts: &[[f64; 2]]| {
            if pts.is_empty() {
                0.0
            } else {
                pareto::hypervolume_2d(pts, r)
            }
        };
        let comparison = FrameBuilder::new()
            .str("algorithm", vec!["mo-cma-es".into(), "nsga2".into()])
            .u64("evaluations", vec![mo_evaluations, es.evaluations() as u64])
            .u64("front_size", vec![a.len() as u64, b.len() as u64])
            .f64("hypervolume", vec![hv(&a), hv(&b)])
            .f64("reference_0", vec![r[0]; 2])
            .f64("reference_1", vec![r[1]; 2])
            .build()?;
        let generations = generations_frame(&log)?;
        Ok(Outputs::default()
            .frame("front", front)
            .frame("generations", generations)
            .frame("comparison", comparison))
    }
}
