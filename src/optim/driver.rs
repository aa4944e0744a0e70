//! The optimiser interface and the one driver loop (STYLE.md principle 3; after argmin's
//! executor): ask → evaluate the batch in parallel → tell → observe.
//!
//! Evaluations run with rayon's `par_iter().map(..).collect()`, which preserves order, and
//! every random draw happens inside `ask` on the optimiser's own seeded generator, so a run is
//! bit-identical whatever the number of threads. To choose the thread count, call [`run`]
//! inside `rayon::ThreadPool::install`.

use rayon::prelude::*;

use super::constraints::Member;
use super::error::OptimError;
use super::pareto;
use super::problem::{Evaluation, Problem};

/// One line of the per-generation log (the convergence figure S8).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GenerationRecord {
    /// Completed generations (0 = the initial population).
    pub generation: usize,
    /// Evaluations so far, the rejection-sampled start included.
    pub evaluations: usize,
    /// Hypervolume of the population's first front (penalised objectives) with respect to the
    /// optimiser's log reference point; NaN for single-objective runs or when undefined.
    pub hypervolume: f64,
    /// Size of the population's first front (1 for CMA-ES).
    pub front_size: usize,
    /// Mean, min and max step size σ (normalised coordinates); NaN for NSGA-II.
    pub mean_sigma: f64,
    pub min_sigma: f64,
    pub max_sigma: f64,
    /// Best penalised fitness so far (single objective only, else NaN).
    pub best_fitness: f64,
    /// Per objective, the least raw (minimised) value among the population's feasible
    /// members at this generation, NaN when none is feasible; empty when the optimiser does
    /// not report it (MO-CMA-ES does).
    pub feasible_best: Vec<f64>,
}

impl GenerationRecord {
    /// A record with the statistics of `sigmas` and NaN elsewhere.
    pub(crate) fn with_sigmas(generation: usize, evaluations: usize, sigmas: &[f64]) -> Self {
        let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for &s in sigmas {
            lo = lo.min(s);
            hi = hi.max(s);
            sum += s;
        }
        let n = sigmas.len();
        Self {
            generation,
            evaluations,
            hypervolume: f64::NAN,
            front_size: 0,
            // Clamped: the rounded mean of equal values can exceed their maximum by an ulp.
            mean_sigma: if n > 0 {
                (sum / n as f64).clamp(lo, hi)
            } else {
                f64::NAN
            },
            min_sigma: if n > 0 { lo } else { f64::NAN },
            max_sigma: if n > 0 { hi } else { f64::NAN },
            best_fitness: f64::NAN,
            feasible_best: Vec::new(),
        }
    }

    /// [`Self::feasible_best`] of `members` for `m` objectives.
    pub(crate) fn feasible_best_of(members: &[&Member], m: usize) -> Vec<f64> {
        let mut best = vec![f64::NAN; m];
        for mem in members.iter().filter(|x| x.evaluation.is_feasible()) {
            for (b, &f) in best.iter_mut().zip(&mem.evaluation.objectives) {
                if b.is_nan() || f < *b {
                    *b = f;
                }
            }
        }
        best
    }
}

/// An ask/tell optimiser over a [`Problem`].
pub trait Optimiser {
    /// The next batch of points to evaluate, in problem coordinates (already inside the box).
    fn ask(&mut self, problem: &dyn Problem) -> Result<Vec<Vec<f64>>, OptimError>;
    /// The evaluations of the last batch, in the same order.
    fn tell(&mut self, evaluations: Vec<Evaluation>) -> Result<(), OptimError>;
    /// Size of the next batch when it is known in advance (after the start), else `None`.
    fn next_batch_size(&self) -> Option<usize>;
    /// Evaluations told so far.
    fn evaluations(&self) -> usize;
    /// Completed generations (0 until the initial population is complete).
    fn generation(&self) -> usize;
    /// The log record of the current state.
    fn record(&self) -> GenerationRecord;
    /// The current population (for CMA-ES: the best point so far).
    fn population(&self) -> Vec<Member>;
    /// An optimiser-specific reason to stop (e.g. CMA-ES's tolfun), if any.
    fn stop_reason(&self) -> Option<StopReason> {
        None
    }
}

/// What the observer tells the driver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// Why a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// The next batch would exceed the evaluation budget.
    MaxEvaluations,
    /// The generation budget is spent.
    MaxGenerations,
    /// The observer asked to stop.
    Observer,
    /// CMA-ES reached the target fitness.
    TargetFitness,
    /// CMA-ES stagnation criteria (pycma's names).
    TolFun,
    TolX,
    ConditionCov,
}

/// Limits of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// No batch is started that would take the evaluation count past this (the feasible start
    /// always completes, whatever it costs).
    pub max_evaluations: usize,
    /// Stop after this many generations.
    pub max_generations: Option<usize>,
}

/// Summary of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    pub generations: usize,
    pub evaluations: usize,
    pub stop: StopReason,
}

/// Evaluates a batch in parallel on the current rayon pool, preserving order.
pub fn evaluate_batch(problem: &dyn Problem, xs: &[Vec<f64>]) -> Vec<Evaluation> {
    xs.par_iter().map(|x| problem.evaluate(x)).collect()
}

/// Runs `optimiser` on `problem` until the budget, its own stopping rule or the observer stops
/// it. The observer sees the record after the initial population and after every generation.
pub fn run(
    optimiser: &mut dyn Optimiser,
    problem: &dyn Problem,
    budget: Budget,
    observer: &mut dyn FnMut(&GenerationRecord) -> Control,
) -> Result<RunOutcome, OptimError> {
    let mut last_generation = None;
    let stop = loop {
        let g = optimiser.generation();
        if let Some(n) = optimiser.next_batch_size() {
            if last_generation != Some(g) {
                last_generation = Some(g);
                if observer(&optimiser.record()) == Control::Stop {
                    break StopReason::Observer;
                }
            }
            if let Some(r) = optimiser.stop_reason() {
                break r;
            }
            if budget.max_generations.is_some_and(|m| g >= m) {
                break StopReason::MaxGenerations;
            }
            if optimiser.evaluations() + n > budget.max_evaluations {
                break StopReason::MaxEvaluations;
            }
        }
        let xs = optimiser.ask(problem)?;
        let evals = evaluate_batch(problem, &xs);
        optimiser.tell(evals)?;
    };
    Ok(RunOutcome {
        generations: optimiser.generation(),
        evaluations: optimiser.evaluations(),
        stop,
    })
}

/// The final non-dominated set of a population: members with a feasible evaluation, first front
/// of their raw objectives, identical objective vectors kept once (first occurrence).
pub fn final_front(members: &[Member]) -> Vec<Member> {
    let feasible: Vec<&Member> = members
        .iter()
        .filter(|m| m.evaluation.is_feasible())
        .collect();
    let objs: Vec<&[f64]> = feasible
        .iter()
        .map(|m| m.evaluation.objectives.as_slice())
        .collect();
    pareto::non_dominated_union(&[&objs[..]])
        .into_iter()
        .map(|(_, i)| feasible[i].clone())
        .collect()
}
