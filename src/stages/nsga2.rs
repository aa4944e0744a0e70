//! `nsga2[m]` for the masses of `stages.nsga2.masses`: the NSGA-II cross-check of ESM 1.3.1.
//! NSGA-II (`optim::nsga2`, population `stages.nsga2.population`, SBX with
//! `crossover_prob`/`crossover_eta`, polynomial mutation with `mutation_eta` and p_m = 1/9) on
//! the same problem as the sweep, stream `ChaCha12Rng::from_seed(derived_seed("nsga2", seed, m.to_bits()))`
//! with the first of `seeds`, for `stages.nsga2.generations` generations (the paper's NSGA-II ran
//! 10 000 × 500; the budget of the `paper` profile and why is in docs/report.md). On its way
//! the run is also snapshotted when one more generation would take it past the evaluations of
//! all the MO-CMA-ES runs of that mass together (the runs whose union is Π(m); read from their
//! `generations` logs): NSGA-II at equal evaluations. Splitting the run there does not change
//! it (the driver resumes the same state).
//!
//! Artefacts: `front` (NSGA-II's final feasible non-dominated set, the columns of `front[m]`),
//! `generations` (its per-generation log, columns as the sweep's) and `comparison` (rows
//! `mo-cma-es` (Π(m)), `nsga2_equal` (the snapshot) and `nsga2` (the end of the run):
//! `algorithm`, `evaluations`, `front_size`, `hypervolume`, `reference_0`, `reference_1`,
//! `u_max` [m/s] and `cot_min` of the front). The three hypervolumes use one reference point in
//! (−Ũ, COT~): `fixed` → that point; `nadir_margin` → the nadir of the three fronts together
//! plus `margin` times their joint extent.

use super::common::{
    f64s, fail, front_input, generations_frame, log_reference, population_frame, FrameBuilder,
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
use polars_core::prelude::DataFrame;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

/// The NSGA-II stage.
pub struct Nsga2Run;

/// The largest U and smallest COT of a front (NaN when empty).
fn front_ends(front: &DataFrame) -> Result<(f64, f64), StageError> {
    let u = f64s(front, "U")?;
    let c = f64s(front, "COT")?;
    Ok((
        u.iter().copied().fold(f64::NAN, f64::max),
        c.iter().copied().fold(f64::NAN, f64::min),
    ))
}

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
            if log.last().map(|l| l.generation) != Some(r.generation) {
                log.push(r.clone());
            }
            reporter.report(r, r.generation as u64, total)
        };
        // First up to MO-CMA-ES's evaluations (the snapshot), then on to the full budget.
        let mut budget = Budget {
            max_evaluations: if mo_evaluations > 0 {
                mo_evaluations as usize
            } else {
                usize::MAX
            },
            max_generations: Some(s.generations),
        };
        driver::run(&mut es, &problem, budget, &mut observer).map_err(fail)?;
        let snapshot = (es.evaluations() as u64, es.population());
        budget.max_evaluations = usize::MAX;
        driver::run(&mut es, &problem, budget, &mut observer).map_err(fail)?;
        if reporter.cancelled {
            return Err(StageError::Cancelled);
        }
        let nsga_front = |members: &[crate::optim::constraints::Member]| {
            let pop = population_frame(&problem, members, ctx.seed())?;
            Ok::<_, StageError>(pareto_front(&pop, 0.0, &reference)?.0)
        };
        let front = nsga_front(&es.population())?;
        let equal = nsga_front(&snapshot.1)?;

        let mo_front = front_input(inputs, "nsga2")?;
        let fronts = [mo_front, &equal, &front];
        let pts: Vec<Vec<[f64; 2]>> = fronts
            .iter()
            .map(|f| normalised(f))
            .collect::<Result<_, _>>()?;
        let both: Vec<[f64; 2]> = pts.iter().flatten().copied().collect();
        let r = if both.is_empty() {
            [f64::NAN; 2]
        } else {
            reference_point(&both, &reference)
        };
        let hv = |p: &[[f64; 2]]| {
            if p.is_empty() {
                0.0
            } else {
                pareto::hypervolume_2d(p, r)
            }
        };
        let ends: Vec<(f64, f64)> = fronts
            .iter()
            .map(|f| front_ends(f))
            .collect::<Result<_, _>>()?;
        let comparison = FrameBuilder::new()
            .str(
                "algorithm",
                vec!["mo-cma-es".into(), "nsga2_equal".into(), "nsga2".into()],
            )
            .u64(
                "evaluations",
                vec![mo_evaluations, snapshot.0, es.evaluations() as u64],
            )
            .column_of("front_size", &pts, |p| p.len() as u64)
            .column_of("hypervolume", &pts, |p| hv(p))
            .f64("reference_0", vec![r[0]; 3])
            .f64("reference_1", vec![r[1]; 3])
            .column_of("u_max", &ends, |e| e.0)
            .column_of("cot_min", &ends, |e| e.1)
            .build()?;
        let generations = generations_frame(&log)?;
        Ok(Outputs::default()
            .frame("front", front)
            .frame("generations", generations)
            .frame("comparison", comparison))
    }
}
