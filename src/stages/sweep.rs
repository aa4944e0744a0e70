//! `sweep[m, seed]`: one MO-CMA-ES run on (maximise Ũ, minimise COT~) for one body mass and one
//! seed (ESM 1.3), with the settings of `optimiser:`. The random stream is
//! `ChaCha12Rng::from_seed(derived_seed("sweep", seed, m.to_bits()))`: it depends on (seed, mass) only, and
//! the driver evaluates batches in order-preserving parallel, so the artefacts are bit-identical
//! whatever the scheduling and the thread count.
//!
//! Artefacts (docs/stages.md): `population` (the final population with every C20 output),
//! `generations` (the per-generation log, with `u_max` [m/s] and `cot_min` [-]: the largest U
//! and the smallest COT of the population's feasible members at that generation, NaN if none)
//! and `samples` (the population's objectives at `stages.sweep.sample_generations`, for
//! Fig. S8).

use super::common::{
    fail, generations_frame, mocmaes_params, population_frame, FrameBuilder, GenerationReporter,
};
use crate::config::schema::{Optimiser, SweepStage};
use crate::config::{mass_label, ResolvedConfig};
use crate::optim::driver::{self, Budget, GenerationRecord, Optimiser as _};
use crate::optim::mocmaes::MoCmaEs;
use crate::pipeline::stage::{derived_seed, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::swimmer_problem::SwimmerObjective;
use polars_core::prelude::Column;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

/// The sweep stage.
pub struct Sweep;

/// Rows of the `samples` artefact.
#[derive(Default)]
struct Samples {
    generation: Vec<u64>,
    index: Vec<u32>,
    u: Vec<f64>,
    cot: Vec<f64>,
    u_norm: Vec<f64>,
    cot_norm: Vec<f64>,
    feasible: Vec<bool>,
}

impl Stage<ResolvedConfig> for Sweep {
    crate::stage_kind!("sweep");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let mut v = Vec::new();
        for &m in &cfg.masses {
            for &seed in &cfg.seeds {
                v.push(
                    InstanceSpec::new("sweep", &[("m", mass_label(m)), ("seed", seed.to_string())])
                        .value("m", m)
                        .param(cfg, "model")
                        .param(cfg, "bounds")
                        .param(cfg, "optimiser")
                        .param(cfg, "stages.sweep")
                        .seed(seed),
                );
            }
        }
        v
    }
    fn run(&self, ctx: &Ctx, _inputs: &Inputs) -> Result<Outputs, StageError> {
        let m: f64 = ctx.param("m")?;
        let opt: Optimiser = ctx.param("optimiser")?;
        let settings: SweepStage = ctx.param("stages.sweep")?;
        let problem = super::common::problem(ctx, m, SwimmerObjective::SpeedAndCost)?;
        let rng = ChaCha12Rng::from_seed(derived_seed("sweep", ctx.seed(), m.to_bits()));
        let mut es = MoCmaEs::new(&problem, mocmaes_params(&opt), rng).map_err(fail)?;

        let total = opt.generations as u64;
        let log_every = settings.log_every.max(1);
        let mut log: Vec<GenerationRecord> = Vec::new();
        let mut reporter = GenerationReporter::new(ctx);
        let mut samples = Samples::default();
        // Run the driver up to each sample generation in turn, sampling in between.
        let mut stops: Vec<usize> = settings
            .sample_generations
            .iter()
            .copied()
            .filter(|&g| g <= opt.generations)
            .collect();
        stops.push(opt.generations);
        stops.sort_unstable();
        stops.dedup();
        for stop in stops {
            let mut observer = |r: &GenerationRecord| {
                let logged = log.last().map(|l| l.generation);
                if logged != Some(r.generation)
                    && (r.generation.is_multiple_of(log_every) || r.generation == opt.generations)
                {
                    log.push(r.clone());
                }
                reporter.report(r, r.generation as u64, total)
            };
            let budget = Budget {
                max_evaluations: usize::MAX,
                max_generations: Some(stop),
            };
            driver::run(&mut es, &problem, budget, &mut observer).map_err(fail)?;
            if reporter.cancelled {
                return Err(StageError::Cancelled);
            }
            if settings.sample_generations.contains(&es.generation()) {
                sample(&problem, &es, &mut samples);
            }
        }
        ctx.check_cancelled()?;

        let population = population_frame(&problem, &es.population(), ctx.seed())?;
        let mut generations = generations_frame(&log)?;
        let (u_ref, cot_ref) = normalisations(m);
        // MO-CMA-ES minimises (−Ũ, COT~): the feasible minima are the largest Ũ and least COT~.
        let feasible_best = |k: usize| -> Vec<f64> {
            log.iter()
                .map(|r| r.feasible_best.get(k).copied().unwrap_or(f64::NAN))
                .collect()
        };
        let u_max: Vec<f64> = feasible_best(0).iter().map(|f| -f * u_ref).collect();
        let cot_min: Vec<f64> = feasible_best(1).iter().map(|f| f * cot_ref).collect();
        generations.with_column(Column::new("u_max".into(), u_max))?;
        generations.with_column(Column::new("cot_min".into(), cot_min))?;
        let samples = FrameBuilder::new()
            .u64("generation", samples.generation)
            .u32("index", samples.index)
            .f64("U", samples.u)
            .f64("COT", samples.cot)
            .f64("U_norm", samples.u_norm)
            .f64("COT_norm", samples.cot_norm)
            .bool("feasible", samples.feasible)
            .build()?;
        Ok(Outputs::default()
            .frame("population", population)
            .frame("generations", generations)
            .frame("samples", samples))
    }
}

/// The scales of Ũ and COT~ at mass `m` [kg]: U = Ũ·0.50 m^0.27 [m/s], COT = COT~·0.33 m^−0.24
/// (eq. 10, ESM 1.3).
fn normalisations(m: f64) -> (f64, f64) {
    (0.50 * m.powf(0.27), 0.33 * m.powf(-0.24))
}

/// The objectives of the current population: Ũ = −f1 and COT~ = f2, and U, COT in SI units
/// from the normalisations of eq. 10 ([`normalisations`]).
fn sample(problem: &crate::swimmer_problem::SwimmerProblem, es: &MoCmaEs, s: &mut Samples) {
    let (u_ref, cot_ref) = normalisations(problem.mass);
    for (i, mem) in es.population().iter().enumerate() {
        let f = &mem.evaluation.objectives;
        s.generation.push(es.generation() as u64);
        s.index.push(i as u32);
        s.u_norm.push(-f[0]);
        s.cot_norm.push(f[1]);
        s.u.push(-f[0] * u_ref);
        s.cot.push(f[1] * cot_ref);
        s.feasible.push(mem.evaluation.is_feasible());
    }
}
