//! `alternatives[m]`: single-objective CMA-ES runs per mass (Fig. 2's C_P^M and C_P^T lines,
//! and the CMA-ES cross-check of ESM 1.3.1): minimise C_P^M = P_mech/P0 (`C_P_M`), minimise
//! C_P^T = P_musc/P0 (`C_P_T`), maximise Ũ (`U`) and minimise COT~ (`COT`). Per objective:
//!
//! * the **polish**: one run from Π(m)'s best member for the objective with σ0 = `warm_sigma0`,
//!   λ = `population` (0 = 4 + ⌊3 ln 9⌋ = 10), `generations` generations (does local search
//!   improve on the MO-CMA-ES result?);
//! * the **independent** runs (the paper's check, "running it separately for COT and U
//!   optimisation"): CMA-ES from feasible uniform random starts with IPOP or BIPOP restarts
//!   (`restart_rule`, `optim::restarts`), σ0 = `sigma0`, first λ = `population`, until `budget`
//!   evaluations are spent or `restarts` restarts are made, each run at most `generations`.
//!
//! Every run's result is the best *feasible* point it evaluated, its start included
//! (`CmaEs::result`; the least penalised point only when none was feasible). Streams:
//! `derived_seed("alternatives/<o>/0", seed, m.to_bits())` for the polish and
//! `derived_seed("alternatives/<o>/independent/<r>", seed, m.to_bits())` for independent run r.
//!
//! Artefacts: `optima` (one row per objective: the better of the polish and the independent
//! result, with the population columns of `sweep`, `objective`, `generations` and `evaluations`
//! summed over all runs, `stop` of the run that found it and `start`, `front` or `random`),
//! `check` (docs/stages.md: Π(m)'s ends against the two kinds of runs, for `U` and `COT`) and
//! `runs` (one row per CMA-ES run).

use super::common::{bools, GenerationReporter};
use super::common::{f64s, fail, front_input, population_frame, variable_columns, FrameBuilder};
use crate::config::schema::AlternativesStage;
use crate::config::ResolvedConfig;
use crate::optim::cmaes::{CmaEs, CmaEsParams, CmaEsStop};
use crate::optim::constraints::{ConstraintParams, InitParams, Member};
use crate::optim::driver::{self, Budget, GenerationRecord, StopReason};
use crate::optim::restarts::{self, better, RestartOutcome, RestartParams};
use crate::pipeline::stage::{derived_seed, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::ids::over_front;
use crate::swimmer_problem::{SwimmerObjective, SwimmerProblem};
use polars_core::prelude::*;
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

/// One CMA-ES run as reported in the `runs` frame.
#[derive(Clone)]
struct RunRow {
    kind: &'static str,
    regime: &'static str,
    lambda: usize,
    sigma0: f64,
    generations: usize,
    evaluations: usize,
    stop: StopReason,
    best: Option<Member>,
}

/// What the runs of one objective found.
struct ObjectiveResult {
    polish: Option<RunRow>,
    independent: RestartOutcome,
}

impl ObjectiveResult {
    fn polish_best(&self) -> Option<&Member> {
        self.polish.as_ref().and_then(|p| p.best.as_ref())
    }
    /// The better result of the polish and the independent runs, with where it began and the
    /// stop reason of its run.
    fn best(&self) -> Option<(&Member, &'static str, String)> {
        let ind = self.independent.best_run.map(|i| &self.independent.runs[i]);
        let ind = ind.and_then(|r| Some((r.best.as_ref()?, "random", format!("{:?}", r.stop))));
        let pol = self
            .polish
            .as_ref()
            .and_then(|r| Some((r.best.as_ref()?, "front", format!("{:?}", r.stop))));
        match (pol, ind) {
            (Some(p), Some(i)) => Some(if better(i.0, p.0) { i } else { p }),
            (p, i) => p.or(i),
        }
    }
    fn rows(&self) -> Vec<RunRow> {
        let mut v: Vec<RunRow> = self.polish.iter().cloned().collect();
        v.extend(self.independent.runs.iter().map(|r| RunRow {
            kind: "independent",
            regime: r.regime.name(),
            lambda: r.lambda,
            sigma0: r.sigma0,
            generations: r.generations,
            evaluations: r.evaluations,
            stop: r.stop.clone(),
            best: r.best.clone(),
        }));
        v
    }
}

impl Stage<ResolvedConfig> for Alternatives {
    crate::stage_kind!("alternatives");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        cfg.masses
            .iter()
            .map(|&m| over_front("alternatives", m, cfg))
            .collect()
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let m: f64 = ctx.param("m")?;
        let s: AlternativesStage = ctx.param("stages.alternatives")?;
        let front = front_input(inputs, "alternatives")?;
        let mut progress = Progress {
            done: 0,
            total: (s.objectives.len() * (s.generations * lambda0(&s) + s.budget)) as u64,
        };
        let mut optima: Option<DataFrame> = None;
        let mut runs: Option<DataFrame> = None;
        let mut check_rows: Vec<CheckRow> = Vec::new();
        for name in &s.objectives {
            let obj = objective(name)
                .ok_or_else(|| fail(format!("stages.alternatives.objectives: unknown `{name}`")))?;
            let problem = super::common::problem(ctx, m, obj)?;
            let result = optimise(ctx, &s, &problem, name, front, &mut progress)?;
            let row = optimum_row(&problem, ctx.seed(), name, &result)?;
            stack(&mut optima, row);
            stack(&mut runs, runs_frame(&problem, name, &result.rows())?);
            if matches!(name.as_str(), "U" | "COT") {
                check_rows.push(check_row(&problem, name, front, &result)?);
            }
        }
        let optima = optima.ok_or_else(|| fail("stages.alternatives.objectives is empty"))?;
        let runs = runs.ok_or_else(|| fail("stages.alternatives.objectives is empty"))?;
        Ok(Outputs::default()
            .frame("optima", optima)
            .frame("check", check_frame(&check_rows)?)
            .frame("runs", runs))
    }
}

/// Progress of the stage in evaluations (the polish counted at its full budget).
struct Progress {
    done: u64,
    total: u64,
}

/// The constraint handling of every run: C19's, with the box penalty α = `box_penalty`.
fn constraints(s: &AlternativesStage) -> ConstraintParams {
    ConstraintParams {
        alpha: s.box_penalty,
        ..ConstraintParams::default()
    }
}

fn lambda0(s: &AlternativesStage) -> usize {
    if s.population == 0 {
        CmaEsParams::new(9).lambda
    } else {
        s.population
    }
}

fn stack(acc: &mut Option<DataFrame>, df: DataFrame) {
    *acc = Some(match acc.take() {
        None => df,
        Some(a) => a.vstack(&df).expect("same schema"),
    });
}

/// The polish and the independent runs of objective `name`.
fn optimise(
    ctx: &Ctx,
    s: &AlternativesStage,
    problem: &SwimmerProblem,
    name: &str,
    front: &DataFrame,
    progress: &mut Progress,
) -> Result<ObjectiveResult, StageError> {
    let m = problem.mass;
    let lambda = lambda0(s);
    let polish = match best_front_member(front, name)? {
        None => None,
        Some(x0) => {
            let mut p = CmaEsParams::with_lambda(9, lambda);
            p.sigma0 = s.warm_sigma0;
            p.x0 = Some(x0);
            p.constraints = constraints(s);
            let rng = ChaCha12Rng::from_seed(derived_seed(
                &format!("alternatives/{name}/0"),
                ctx.seed(),
                m.to_bits(),
            ));
            let mut es = CmaEs::new(problem, p, rng).map_err(fail)?;
            let mut reporter = GenerationReporter::new(ctx);
            let (base, total) = (progress.done, progress.total);
            let mut observer = |r: &GenerationRecord| {
                reporter.report_in(r, base + r.evaluations as u64, total, "evaluation")
            };
            let budget = Budget {
                max_evaluations: usize::MAX,
                max_generations: Some(s.generations),
            };
            let outcome = driver::run(&mut es, problem, budget, &mut observer).map_err(fail)?;
            if reporter.cancelled {
                return Err(StageError::Cancelled);
            }
            progress.done += (s.generations * lambda) as u64;
            Some(RunRow {
                kind: "polish",
                regime: "polish",
                lambda,
                sigma0: s.warm_sigma0,
                generations: outcome.generations,
                evaluations: outcome.evaluations,
                stop: outcome.stop,
                best: es.result().cloned(),
            })
        }
    };
    let params = RestartParams {
        rule: s.restart_rule,
        lambda0: lambda,
        sigma0: s.sigma0,
        budget: s.budget,
        max_restarts: s.restarts,
        max_generations: s.generations,
        stop: CmaEsStop::default(),
        constraints: constraints(s),
        init: InitParams {
            attempts_per_point: s.start_attempts,
            ..InitParams::default()
        },
    };
    let mut rng_of = |r: usize| {
        ChaCha12Rng::from_seed(derived_seed(
            &format!("alternatives/{name}/independent/{r}"),
            ctx.seed(),
            m.to_bits(),
        ))
    };
    let (mut reporter, mut current) = (GenerationReporter::new(ctx), 0usize);
    let (mut base, mut last, total) = (progress.done, 0u64, progress.total);
    let mut cancelled = false;
    let mut observer = |r: usize, rec: &GenerationRecord| {
        if r != current {
            current = r;
            reporter = GenerationReporter::new(ctx);
            base += last;
        }
        last = rec.evaluations as u64;
        let c = reporter.report_in(rec, base + last, total, "evaluation");
        cancelled |= reporter.cancelled;
        c
    };
    let independent = restarts::run(problem, &params, &mut rng_of, &mut observer).map_err(fail)?;
    if cancelled {
        return Err(StageError::Cancelled);
    }
    progress.done += s.budget as u64;
    Ok(ObjectiveResult {
        polish,
        independent,
    })
}

/// The `optima` row of objective `name`.
fn optimum_row(
    problem: &SwimmerProblem,
    seed: u64,
    name: &str,
    r: &ObjectiveResult,
) -> Result<DataFrame, StageError> {
    let (member, start, stop) = r
        .best()
        .ok_or_else(|| fail(format!("CMA-ES on {name}: no member evaluated")))?;
    let rows = r.rows();
    let mut df = population_frame(problem, std::slice::from_ref(member), seed)?;
    let gens: u64 = rows.iter().map(|r| r.generations as u64).sum();
    let evals: u64 = rows.iter().map(|r| r.evaluations as u64).sum();
    df.with_column(Column::new("objective".into(), vec![name.to_string()]))?;
    df.with_column(Column::new("generations".into(), vec![gens]))?;
    df.with_column(Column::new("evaluations".into(), vec![evals]))?;
    df.with_column(Column::new("stop".into(), vec![stop]))?;
    df.with_column(Column::new("start".into(), vec![start.to_string()]))?;
    Ok(df)
}

/// The `runs` rows of objective `name`: `objective`, `kind` (`polish` or `independent`),
/// `regime` (`polish`, `first`, `large` or `small`), `lambda`, `sigma0`, `generations`,
/// `evaluations`, `stop`, `value` (the run's result in the quantity's C20 column: U [m/s], COT,
/// C_P_M or C_P_T; NaN when unevaluable) and `feasible`.
fn runs_frame(
    problem: &SwimmerProblem,
    name: &str,
    rows: &[RunRow],
) -> Result<DataFrame, StageError> {
    let value = |r: &RunRow| -> f64 {
        r.best.as_ref().map_or(f64::NAN, |b| {
            problem
                .outputs(&b.x)
                .ok()
                .and_then(|o| column_value(&o, name))
                .unwrap_or(f64::NAN)
        })
    };
    let n = rows.len();
    FrameBuilder::new()
        .str("objective", vec![name.to_string(); n])
        .column_of("kind", rows, |r| r.kind.to_string())
        .column_of("regime", rows, |r| r.regime.to_string())
        .column_of("lambda", rows, |r| r.lambda as u64)
        .column_of("sigma0", rows, |r| r.sigma0)
        .column_of("generations", rows, |r| r.generations as u64)
        .column_of("evaluations", rows, |r| r.evaluations as u64)
        .column_of("stop", rows, |r| format!("{:?}", r.stop))
        .f64("value", rows.iter().map(value).collect())
        .column_of("feasible", rows, |r| {
            r.best.as_ref().is_some_and(|b| b.evaluation.is_feasible())
        })
        .build()
}

/// The C20 value of objective `name` (its column in the population table).
fn column_value(o: &crate::model::Outputs, name: &str) -> Option<f64> {
    let k = crate::model::OUTPUT_NAMES.iter().position(|&c| c == name)?;
    Some(o.values()[k])
}

/// One row of `check`.
struct CheckRow {
    quantity: String,
    pi: f64,
    independent: f64,
    polish: f64,
    independent_evaluations: u64,
    polish_evaluations: u64,
    independent_feasible: bool,
    polish_feasible: bool,
}

/// Π(m)'s end for `name` (`U`: largest U [m/s], `COT`: smallest COT) against the two kinds of
/// run. A run's value is NaN when it found no feasible point (or, for the polish, when Π is
/// empty), so that an infeasible value never counts as CMA-ES doing better.
fn check_row(
    problem: &SwimmerProblem,
    name: &str,
    front: &DataFrame,
    r: &ObjectiveResult,
) -> Result<CheckRow, StageError> {
    let flag = if name == "U" { "u_opt" } else { "cot_opt" };
    let at = bools(front, flag)?.iter().position(|&b| b);
    let pi = at.map_or(f64::NAN, |k| {
        f64s(front, name).map(|v| v[k]).unwrap_or(f64::NAN)
    });
    let value = |b: Option<&Member>| -> f64 {
        b.filter(|b| b.evaluation.is_feasible())
            .and_then(|b| problem.outputs(&b.x).ok())
            .and_then(|o| column_value(&o, name))
            .unwrap_or(f64::NAN)
    };
    let feasible = |b: Option<&Member>| b.is_some_and(|b| b.evaluation.is_feasible());
    Ok(CheckRow {
        quantity: name.to_string(),
        pi,
        independent: value(r.independent.best()),
        polish: value(r.polish_best()),
        independent_evaluations: r.independent.evaluations as u64,
        polish_evaluations: r.polish.as_ref().map_or(0, |p| p.evaluations as u64),
        independent_feasible: feasible(r.independent.best()),
        polish_feasible: feasible(r.polish_best()),
    })
}

/// Relative improvement of CMA-ES value `x` over Π's `pi` (positive = CMA-ES better):
/// (x − pi)/pi for `U`, (pi − x)/pi for `COT`.
pub fn gain(quantity: &str, x: f64, pi: f64) -> f64 {
    if quantity == "U" {
        (x - pi) / pi
    } else {
        (pi - x) / pi
    }
}

/// The better of two CMA-ES values of `quantity` (larger U, smaller COT; NaN loses).
fn better_value(quantity: &str, a: f64, b: f64) -> f64 {
    match (a.is_nan(), b.is_nan()) {
        (true, _) => b,
        (_, true) => a,
        _ if quantity == "U" => a.max(b),
        _ => a.min(b),
    }
}

/// The `check` frame (CONTEXT interface 1; docs/stages.md).
fn check_frame(rows: &[CheckRow]) -> Result<DataFrame, StageError> {
    let best: Vec<f64> = rows
        .iter()
        .map(|r| better_value(&r.quantity, r.independent, r.polish))
        .collect();
    let gains = |f: &dyn Fn(&CheckRow, usize) -> f64| -> Vec<f64> {
        rows.iter().enumerate().map(|(i, r)| f(r, i)).collect()
    };
    FrameBuilder::new()
        .column_of("quantity", rows, |r| r.quantity.clone())
        .column_of("pi", rows, |r| r.pi)
        .column_of("independent", rows, |r| r.independent)
        .column_of("polish", rows, |r| r.polish)
        .f64("best", best.clone())
        .f64(
            "gain_independent",
            gains(&|r, _| gain(&r.quantity, r.independent, r.pi)),
        )
        .f64(
            "gain_polish",
            gains(&|r, _| gain(&r.quantity, r.polish, r.pi)),
        )
        .f64("gain_best", gains(&|r, i| gain(&r.quantity, best[i], r.pi)))
        .column_of("independent_evaluations", rows, |r| {
            r.independent_evaluations
        })
        .column_of("polish_evaluations", rows, |r| r.polish_evaluations)
        .column_of("independent_feasible", rows, |r| r.independent_feasible)
        .column_of("polish_feasible", rows, |r| r.polish_feasible)
        .build()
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

    #[test]
    fn gains_are_positive_when_cmaes_is_better() {
        assert!((gain("U", 1.1, 1.0) - 0.1).abs() < 1e-15);
        assert!((gain("COT", 0.9, 1.0) - 0.1).abs() < 1e-15);
        assert!(gain("U", 0.9, 1.0) < 0.0 && gain("COT", 1.1, 1.0) < 0.0);
        assert_eq!(better_value("U", 1.0, 2.0), 2.0);
        assert_eq!(better_value("COT", 1.0, 2.0), 1.0);
        assert_eq!(better_value("COT", f64::NAN, 2.0), 2.0);
        assert!(better_value("U", f64::NAN, f64::NAN).is_nan());
    }

    #[test]
    fn the_check_frame_takes_the_better_end_and_its_gain() {
        let rows = vec![CheckRow {
            quantity: "U".into(),
            pi: 1.0,
            independent: 0.98,
            polish: 1.01,
            independent_evaluations: 40_000,
            polish_evaluations: 5_001,
            independent_feasible: true,
            polish_feasible: true,
        }];
        // The columns (interface 1) are checked on a real run: tests/all/stages.rs.
        let df = check_frame(&rows).unwrap();
        assert_eq!(df.width(), 12);
        assert_eq!(f64s(&df, "best").unwrap(), vec![1.01]);
        let g = f64s(&df, "gain_best").unwrap()[0];
        assert!((g - 0.01).abs() < 1e-12);
    }
}
