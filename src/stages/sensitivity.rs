//! `sensitivity[m]` for the masses of `stages.sensitivity.masses`: the sensitivity analysis of
//! ESM 1.3.1 ("only some optimisation variables were included in the optimisation … the values
//! of U and COT are slightly sub-optimal"). For each subset of `stages.sensitivity.subsets` and
//! each objective of `objectives` (`U` maximised, `COT` minimised): the variables outside the
//! subset are fixed at Π(m)'s optimum for that objective (the `u_opt` or `cot_opt` row of
//! `front[m]`), and single-objective CMA-ES (`optim::cmaes` on a [`Subspace`] of the problem)
//! optimises the subset from feasible random starts (the least violating point seen when none is
//! found within `start_attempts`): `1 + restarts` runs of `generations`, λ =
//! `population` (0 = 4 + ⌊3 ln n⌋ of the subset's n) doubled each run (IPOP). The result is the
//! best member seen over the runs. Stream of run r: `ChaCha12Rng::from_seed(derived_seed(
//! "sensitivity/<subset>/<objective>/<r>", seed, m.to_bits()))` with the first of `seeds`.
//!
//! Artefact `runs`: one row per (subset, objective), the population columns of `sweep` for the
//! best full point, plus `subset`, `variables` (the subset's columns, comma-separated),
//! `objective`, `pi` (Π(m)'s max U [m/s] or min COT), `value` (the run's U or COT),
//! `shortfall` ((pi − value)/pi for U, (value − pi)/pi for COT; positive = sub-optimal),
//! `variable_shift` (the largest |Δ| of an optimised variable from Π's optimum over its box
//! width), `evaluations` (u64, summed over the runs).

use super::common::{
    bools, f64s, fail, front_input, population_frame, variable_columns, GenerationReporter,
};
use crate::config::schema::SensitivityStage;
use crate::config::ResolvedConfig;
use crate::optim::cmaes::{CmaEs, CmaEsParams};
use crate::optim::constraints::{InitFallback, Member};
use crate::optim::driver::{self, Budget, GenerationRecord};
use crate::optim::error::OptimError;
use crate::optim::problem::{Evaluation, Problem};
use crate::pipeline::stage::{derived_seed, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::ids::over_front;
use crate::swimmer_problem::SwimmerObjective;
use polars_core::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

/// The sensitivity stage.
pub struct Sensitivity;

/// A problem restricted to a subset of its variables, the others fixed: `inner` seen over the
/// variables `free` only; every other variable keeps its value in
/// `fixed` (a full point of `inner`).
pub struct Subspace<'a> {
    inner: &'a dyn Problem,
    free: Vec<usize>,
    fixed: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl<'a> Subspace<'a> {
    /// The subspace of `inner` through `fixed` along the variables `free` (distinct indices,
    /// ascending order not required).
    pub fn new(
        inner: &'a dyn Problem,
        free: Vec<usize>,
        fixed: Vec<f64>,
    ) -> Result<Self, OptimError> {
        let n = inner.dim();
        if fixed.len() != n {
            return Err(OptimError::InvalidParameter {
                name: "fixed",
                reason: format!("has {} values for a problem of dimension {n}", fixed.len()),
            });
        }
        if free.is_empty() || free.iter().any(|&k| k >= n) {
            return Err(OptimError::InvalidParameter {
                name: "free",
                reason: format!("{free:?} must be a non-empty set of indices below {n}"),
            });
        }
        let mut sorted = free.clone();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() != free.len() {
            return Err(OptimError::InvalidParameter {
                name: "free",
                reason: format!("{free:?} lists an index twice"),
            });
        }
        let lower = free.iter().map(|&k| inner.lower()[k]).collect();
        let upper = free.iter().map(|&k| inner.upper()[k]).collect();
        Ok(Self {
            inner,
            free,
            fixed,
            lower,
            upper,
        })
    }

    /// The full point of `inner` for a point `y` of the subspace.
    pub fn full(&self, y: &[f64]) -> Vec<f64> {
        let mut x = self.fixed.clone();
        for (&k, &v) in self.free.iter().zip(y) {
            x[k] = v;
        }
        x
    }
}

impl Problem for Subspace<'_> {
    fn dim(&self) -> usize {
        self.free.len()
    }
    fn n_objectives(&self) -> usize {
        self.inner.n_objectives()
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn evaluate(&self, y: &[f64]) -> Evaluation {
        self.inner.evaluate(&self.full(y))
    }
    fn is_admissible(&self, y: &[f64]) -> bool {
        self.inner.is_admissible(&self.full(y))
    }
}

/// Optimiser coordinates of the front row marked by `marker` (`u_opt`, `cot_opt`) and its
/// value of `q`.
fn marked_member(front: &DataFrame, marker: &str, q: &str) -> Result<(Vec<f64>, f64), StageError> {
    let row = bools(front, marker)?
        .iter()
        .position(|&b| b)
        .ok_or_else(|| {
            fail(format!(
                "sensitivity: Π has no `{marker}` row (empty front)"
            ))
        })?;
    let x = variable_columns()
        .into_iter()
        .map(|c| Ok(f64s(front, c)?[row]))
        .collect::<Result<Vec<f64>, StageError>>()?;
    Ok((x, f64s(front, q)?[row]))
}

/// One (subset, objective) optimisation: the best member over the runs, its evaluations.
struct SubsetRun {
    best: Member,
    evaluations: u64,
}

/// Run CMA-ES with IPOP restarts on `problem` (a subspace), reporting progress from `step`.
fn optimise(
    ctx: &Ctx,
    problem: &Subspace,
    s: &SensitivityStage,
    label: &str,
    step: &mut u64,
    total: u64,
) -> Result<Option<SubsetRun>, StageError> {
    let m: f64 = ctx.param("m")?;
    let n = problem.dim();
    let lambda0 = if s.population == 0 {
        CmaEsParams::new(n).lambda
    } else {
        s.population
    };
    let mut best: Option<Member> = None;
    let mut evaluations = 0u64;
    for run in 0..=s.restarts {
        let mut p = CmaEsParams::with_lambda(n, lambda0 << run);
        p.sigma0 = s.sigma0;
        p.init.attempts_per_point = s.start_attempts;
        // With most variables fixed, a random feasible point of the subspace may not exist
        // nearby: start from the least violating one seen and let the penalty do the rest.
        p.init.fallback = InitFallback::LeastViolating;
        let rng = ChaCha12Rng::from_seed(derived_seed(
            &format!("sensitivity/{label}/{run}"),
            ctx.seed(),
            m.to_bits(),
        ));
        let mut es = CmaEs::new(problem, p, rng).map_err(fail)?;
        let mut reporter = GenerationReporter::new(ctx);
        let base = *step;
        let mut observer =
            |r: &GenerationRecord| reporter.report(r, base + r.generation as u64, total);
        let budget = Budget {
            max_evaluations: usize::MAX,
            max_generations: Some(s.generations),
        };
        let outcome = driver::run(&mut es, problem, budget, &mut observer).map_err(fail)?;
        if reporter.cancelled {
            return Err(StageError::Cancelled);
        }
        *step += s.generations as u64;
        evaluations += outcome.evaluations as u64;
        if let Some(b) = es.best() {
            if best.as_ref().is_none_or(|a| b.fitness[0] < a.fitness[0]) {
                best = Some(b.clone());
            }
        }
    }
    Ok(best.map(|best| SubsetRun { best, evaluations }))
}

impl Stage<ResolvedConfig> for Sensitivity {
    crate::stage_kind!("sensitivity");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        cfg.stages
            .sensitivity
            .masses
            .iter()
            .map(|&m| over_front("sensitivity", m, cfg))
            .collect()
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let m: f64 = ctx.param("m")?;
        let s: SensitivityStage = ctx.param("stages.sensitivity")?;
        let front = front_input(inputs, "sensitivity")?;
        let names = variable_columns();
        let total =
            (s.subsets.len() * s.objectives.len() * (s.restarts + 1) * s.generations) as u64;
        let mut step = 0;
        let mut frames = Vec::new();
        let mut rows = Rows::default();
        for (subset, vars) in &s.subsets {
            let free: Vec<usize> = vars
                .iter()
                .map(|v| {
                    names.iter().position(|n| n == v).ok_or_else(|| {
                        fail(format!(
                            "stages.sensitivity.subsets.{subset}: unknown `{v}`"
                        ))
                    })
                })
                .collect::<Result<_, _>>()?;
            for objective in &s.objectives {
                let (obj, marker) = match objective.as_str() {
                    "U" => (SwimmerObjective::Speed, "u_opt"),
                    "COT" => (SwimmerObjective::Cost, "cot_opt"),
                    o => {
                        return Err(fail(format!(
                            "stages.sensitivity.objectives: unknown `{o}`"
                        )))
                    }
                };
                let problem = super::common::problem(ctx, m, obj)?;
                let (fixed, pi) = marked_member(front, marker, objective)?;
                let sub = Subspace::new(&problem, free.clone(), fixed.clone()).map_err(fail)?;
                let label = format!("{subset}/{objective}");
                let Some(r) = optimise(ctx, &sub, &s, &label, &mut step, total)? else {
                    return Err(fail(format!("sensitivity {label}: no member evaluated")));
                };
                let x = sub.full(&r.best.x);
                let shift = free
                    .iter()
                    .map(|&k| (x[k] - fixed[k]).abs() / (problem.upper()[k] - problem.lower()[k]))
                    .fold(0.0, f64::max);
                let member = Member {
                    x,
                    ..r.best.clone()
                };
                let frame = population_frame(&problem, &[member], ctx.seed())?;
                let value = f64s(&frame, objective)?[0];
                rows.push(subset, vars, objective, pi, value, shift, r.evaluations);
                frames.push(frame);
            }
        }
        let mut out = frames
            .into_iter()
            .reduce(|a, b| a.vstack(&b).expect("same schema"))
            .ok_or_else(|| fail("stages.sensitivity has no subset or objective"))?;
        rows.append_to(&mut out)?;
        Ok(Outputs::default().frame("runs", out))
    }
}

/// The per-run columns of `runs` besides the population columns.
#[derive(Default)]
struct Rows {
    subset: Vec<String>,
    variables: Vec<String>,
    objective: Vec<String>,
    pi: Vec<f64>,
    value: Vec<f64>,
    shortfall: Vec<f64>,
    shift: Vec<f64>,
    evaluations: Vec<u64>,
}

impl Rows {
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        subset: &str,
        vars: &[String],
        objective: &str,
        pi: f64,
        value: f64,
        shift: f64,
        evaluations: u64,
    ) {
        let shortfall = if objective == "U" {
            (pi - value) / pi
        } else {
            (value - pi) / pi
        };
        self.subset.push(subset.to_string());
        self.variables.push(vars.join(","));
        self.objective.push(objective.to_string());
        self.pi.push(pi);
        self.value.push(value);
        self.shortfall.push(shortfall);
        self.shift.push(shift);
        self.evaluations.push(evaluations);
    }

    fn append_to(self, df: &mut DataFrame) -> Result<(), StageError> {
        df.with_column(Column::new("subset".into(), self.subset))?;
        df.with_column(Column::new("variables".into(), self.variables))?;
        df.with_column(Column::new("objective".into(), self.objective))?;
        df.with_column(Column::new("pi".into(), self.pi))?;
        df.with_column(Column::new("value".into(), self.value))?;
        df.with_column(Column::new("shortfall".into(), self.shortfall))?;
        df.with_column(Column::new("variable_shift".into(), self.shift))?;
        df.with_column(Column::new("evaluations".into(), self.evaluations))?;
        df.rechunk_mut();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::problems::{TestFunction, TestProblem};

    #[test]
    fn the_fixed_variables_keep_their_values() {
        let p = TestProblem::new(TestFunction::Sphere, Some(4));
        let s = Subspace::new(&p, vec![2, 0], vec![1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(s.dim(), 2);
        assert_eq!(s.full(&[0.5, -1.0]), vec![-1.0, 2.0, 0.5, 4.0]);
        assert_eq!(s.lower(), &[p.lower()[2], p.lower()[0]]);
        let e = s.evaluate(&[0.0, 0.0]);
        assert_eq!(e.objectives, p.evaluate(&[0.0, 2.0, 0.0, 4.0]).objectives);
        assert!(Subspace::new(&p, vec![4], vec![0.0; 4]).is_err());
        assert!(Subspace::new(&p, vec![1, 1], vec![0.0; 4]).is_err());
        assert!(Subspace::new(&p, vec![1], vec![0.0; 3]).is_err());
    }
}
