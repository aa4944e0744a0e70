//! CMA-ES with restarts from feasible uniform random starts: IPOP (Auger & Hansen 2005, "A
//! restart CMA evolution strategy with increasing population size", CEC) and BIPOP (Hansen
//! 2009, "Benchmarking a BI-population CMA-ES on the BBOB-2009 function testbed", GECCO
//! workshop). These are the independent single-objective runs of the paper's cross-check
//! (ESM 1.3.1: "running it separately for COT and U optimisation").
//!
//! * **IPOP**: run `r` (r = 0, 1, …) has λ = 2^r λ0 and σ0.
//! * **BIPOP**: run 0 has λ0 and σ0 and is counted in neither regime. Every later run is made in
//!   the regime that has spent fewer evaluations so far (ties: large): the *large* regime
//!   doubles λ each time it runs (λ_L = 2^k λ0 on its k-th run) with σ0; the *small* regime
//!   draws `v ~ U(0, 1)` and uses `λ = ⌊λ0 (λ_L/(2 λ0))^(v²)⌋` (at least λ0) and
//!   `σ = σ0 · 10^(−2 v)`, where λ_L is the large regime's latest λ, with at most half the
//!   evaluations of the large regime's latest run (our reading of Hansen 2009, §2).
//!
//! Each run starts from its own feasible uniform random point ([`CmaEsParams::x0`] `None`), ends
//! by CMA-ES's own stopping rules, at `max_generations` or when the shared evaluation `budget`
//! would be exceeded; no run is started that cannot complete one generation. The result of each
//! run and of all of them is the best *feasible* point evaluated (the start included), or when
//! none was feasible the least penalised one ([`CmaEs::result`]).

use rand::Rng;
use rand_chacha::ChaCha12Rng;

use super::cmaes::{CmaEs, CmaEsParams, CmaEsStop};
use super::constraints::{ConstraintParams, InitParams, Member};
use super::driver::{self, Budget, Control, GenerationRecord, StopReason};
use super::error::OptimError;
use super::problem::Problem;

/// The restart rule (`ipop` or `bipop` in `pipeline.yaml`'s `stages.alternatives.restart_rule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RestartRule {
    /// λ doubled at every restart (Auger & Hansen 2005).
    Ipop,
    /// Large (λ doubling) and small (random smaller λ and σ0) regimes alternated by the
    /// evaluations each has spent (Hansen 2009).
    Bipop,
}

/// Which BIPOP regime a run belongs to (IPOP runs are all `Large`; run 0 is `First`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    First,
    Large,
    Small,
}

impl Regime {
    /// `first`, `large` or `small`.
    pub fn name(self) -> &'static str {
        match self {
            Self::First => "first",
            Self::Large => "large",
            Self::Small => "small",
        }
    }
}

/// Settings of a restart sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct RestartParams {
    pub rule: RestartRule,
    /// λ of the first run (≥ 2).
    pub lambda0: usize,
    /// Initial step size of the runs, normalised coordinates (BIPOP's small regime scales it).
    pub sigma0: f64,
    /// Evaluations of all runs together, their feasible starts included.
    pub budget: usize,
    /// Most runs after the first.
    pub max_restarts: usize,
    /// Most generations of one run.
    pub max_generations: usize,
    /// CMA-ES stopping rules of each run.
    pub stop: CmaEsStop,
    pub constraints: ConstraintParams,
    /// The feasible random start of each run.
    pub init: InitParams,
}

/// One run of the sequence.
#[derive(Debug, Clone)]
pub struct RestartRun {
    pub regime: Regime,
    pub lambda: usize,
    pub sigma0: f64,
    pub generations: usize,
    /// Evaluations of this run, its feasible start included.
    pub evaluations: usize,
    pub stop: StopReason,
    /// The run's result ([`CmaEs::result`]).
    pub best: Option<Member>,
}

/// The runs and the best of their results.
#[derive(Debug, Clone)]
pub struct RestartOutcome {
    pub runs: Vec<RestartRun>,
    /// Index into `runs` of the best result (see [`better`]).
    pub best_run: Option<usize>,
    /// Evaluations of all runs.
    pub evaluations: usize,
}

impl RestartOutcome {
    /// The best result of all runs.
    pub fn best(&self) -> Option<&Member> {
        self.best_run.and_then(|i| self.runs[i].best.as_ref())
    }
}

/// Whether single-objective member `a` is better than `b`: feasible beats infeasible; two
/// feasible members compare by raw objective, two infeasible ones by penalised fitness.
pub fn better(a: &Member, b: &Member) -> bool {
    match (a.evaluation.is_feasible(), b.evaluation.is_feasible()) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.evaluation.objectives[0] < b.evaluation.objectives[0],
        (false, false) => a.fitness[0] < b.fitness[0],
    }
}

fn validate(p: &RestartParams) -> Result<(), OptimError> {
    let bad = |name, reason: &str| {
        Err(OptimError::InvalidParameter {
            name,
            reason: reason.into(),
        })
    };
    if p.lambda0 < 2 {
        return bad("lambda0", "must be at least 2");
    }
    if !(p.sigma0 > 0.0 && p.sigma0.is_finite()) {
        return bad("sigma0", "must be positive and finite");
    }
    if p.max_generations == 0 {
        return bad("max_generations", "must be at least 1");
    }
    if p.max_restarts > 30 {
        return bad(
            "max_restarts",
            "must be at most 30 (λ doubles with each restart)",
        );
    }
    Ok(())
}

/// Runs the restart sequence on the single-objective `problem`. `rng_of(r)` gives run `r`'s
/// generator (BIPOP's small-regime draws come from it before the run starts);
/// `observer(r, record)` sees every generation of run `r` and may stop the whole sequence.
pub fn run(
    problem: &dyn Problem,
    params: &RestartParams,
    rng_of: &mut dyn FnMut(usize) -> ChaCha12Rng,
    observer: &mut dyn FnMut(usize, &GenerationRecord) -> Control,
) -> Result<RestartOutcome, OptimError> {
    validate(params)?;
    let mut out = RestartOutcome {
        runs: Vec::new(),
        best_run: None,
        evaluations: 0,
    };
    let (mut spent_large, mut spent_small) = (0usize, 0usize);
    let (mut large_lambda, mut large_count, mut last_large_evals) = (params.lambda0, 0u32, 0usize);
    for r in 0..=params.max_restarts {
        let mut rng = rng_of(r);
        let remaining = params.budget.saturating_sub(out.evaluations);
        let (regime, lambda, sigma0, cap) = match (params.rule, r) {
            (_, 0) => (Regime::First, params.lambda0, params.sigma0, remaining),
            (RestartRule::Ipop, r) => (
                Regime::Large,
                params.lambda0.saturating_mul(1 << r.min(30)),
                params.sigma0,
                remaining,
            ),
            (RestartRule::Bipop, _) if spent_small < spent_large => {
                let v: f64 = rng.random();
                let ratio = large_lambda as f64 / (2.0 * params.lambda0 as f64);
                let lambda =
                    ((params.lambda0 as f64) * ratio.max(1.0).powf(v * v)).floor() as usize;
                let cap = remaining.min((last_large_evals / 2).max(lambda));
                (
                    Regime::Small,
                    lambda.max(params.lambda0),
                    params.sigma0 * 10f64.powf(-2.0 * v),
                    cap,
                )
            }
            (RestartRule::Bipop, _) => {
                large_count += 1;
                large_lambda = params.lambda0.saturating_mul(1 << large_count.min(30));
                (Regime::Large, large_lambda, params.sigma0, remaining)
            }
        };
        if remaining < lambda {
            break;
        }
        let mut p = CmaEsParams::with_lambda(problem.dim(), lambda);
        p.sigma0 = sigma0;
        p.x0 = None;
        p.stop = params.stop.clone();
        p.constraints = params.constraints.clone();
        p.init = params.init.clone();
        let mut es = CmaEs::new(problem, p, rng)?;
        let budget = Budget {
            max_evaluations: cap,
            max_generations: Some(params.max_generations),
        };
        let outcome = driver::run(&mut es, problem, budget, &mut |rec| observer(r, rec))?;
        out.evaluations += outcome.evaluations;
        match regime {
            Regime::Large => {
                spent_large += outcome.evaluations;
                last_large_evals = outcome.evaluations;
            }
            Regime::Small => spent_small += outcome.evaluations,
            Regime::First => last_large_evals = outcome.evaluations,
        }
        let best = es.result().cloned();
        if let Some(b) = &best {
            if out.best().is_none_or(|a| better(b, a)) {
                out.best_run = Some(out.runs.len());
            }
        }
        let stopped = outcome.stop == StopReason::Observer;
        out.runs.push(RestartRun {
            regime,
            lambda,
            sigma0,
            generations: outcome.generations,
            evaluations: outcome.evaluations,
            stop: outcome.stop,
            best,
        });
        if stopped {
            break;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::problem::Evaluation;
    use rand::SeedableRng;

    /// Rastrigin in n = 4 on [−5.12, 5.12]^n, feasible iff x_0 ≤ 3 (so that the constraint
    /// handling is exercised): multimodal, global minimum 0 at the origin.
    struct Rastrigin;
    impl Problem for Rastrigin {
        fn dim(&self) -> usize {
            4
        }
        fn n_objectives(&self) -> usize {
            1
        }
        fn lower(&self) -> &[f64] {
            &[-5.12; 4]
        }
        fn upper(&self) -> &[f64] {
            &[5.12; 4]
        }
        fn evaluate(&self, x: &[f64]) -> Evaluation {
            let f = x
                .iter()
                .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos() + 10.0)
                .sum();
            Evaluation {
                objectives: vec![f],
                violation: (x[0] - 3.0) / 3.0,
                evaluable: true,
            }
        }
    }

    fn params(rule: RestartRule) -> RestartParams {
        RestartParams {
            rule,
            lambda0: 8,
            sigma0: 0.3,
            budget: 20_000,
            max_restarts: 9,
            max_generations: 400,
            stop: CmaEsStop::default(),
            constraints: ConstraintParams::default(),
            init: InitParams::default(),
        }
    }

    fn go(rule: RestartRule, seed: u64) -> RestartOutcome {
        let mut rng_of = |r: usize| ChaCha12Rng::seed_from_u64(seed * 1000 + r as u64);
        run(&Rastrigin, &params(rule), &mut rng_of, &mut |_, _| {
            Control::Continue
        })
        .unwrap()
    }

    #[test]
    fn ipop_doubles_lambda_and_keeps_to_the_budget() {
        let o = go(RestartRule::Ipop, 1);
        assert!(o.runs.len() >= 2, "{} runs", o.runs.len());
        for (r, run) in o.runs.iter().enumerate() {
            assert_eq!(run.lambda, 8 << r);
            assert!(run.generations <= 400);
        }
        let total: usize = o.runs.iter().map(|r| r.evaluations).sum();
        assert_eq!(total, o.evaluations);
        // Only the last run's feasible start can pass the budget (by < 100 evaluations here).
        assert!(o.evaluations <= 20_000 + 100, "{}", o.evaluations);
    }

    #[test]
    fn the_result_is_the_best_feasible_point_of_all_runs() {
        for rule in [RestartRule::Ipop, RestartRule::Bipop] {
            let o = go(rule, 2);
            let best = o.best().expect("a result");
            assert!(best.evaluation.is_feasible());
            for run in &o.runs {
                let b = run.best.as_ref().unwrap();
                assert!(b.evaluation.is_feasible());
                assert!(best.evaluation.objectives[0] <= b.evaluation.objectives[0]);
            }
        }
    }

    #[test]
    fn bipop_alternates_regimes_with_smaller_populations_in_the_small_one() {
        let o = go(RestartRule::Bipop, 3);
        assert_eq!(o.runs[0].regime, Regime::First);
        assert!(o.runs.len() >= 3, "{} runs", o.runs.len());
        assert_eq!(o.runs[1].regime, Regime::Large);
        assert_eq!(o.runs[1].lambda, 16);
        assert!(o.runs.iter().any(|r| r.regime == Regime::Small));
        let mut large = 8;
        for run in &o.runs[1..] {
            match run.regime {
                Regime::Large => {
                    large = run.lambda;
                    assert_eq!(run.sigma0, 0.3);
                }
                Regime::Small => {
                    assert!(run.lambda >= 8 && run.lambda <= large / 2);
                    assert!(run.sigma0 <= 0.3 && run.sigma0 >= 0.003);
                }
                Regime::First => panic!("only run 0 is first"),
            }
        }
    }

    #[test]
    fn restarts_find_rastrigins_global_basin_more_often_than_single_runs() {
        // Rastrigin's local minima lie at integer points with f ≈ number of non-zero
        // coordinates; f < 0.5 means the global basin was found.
        // Seeds 1–6 (20 000 evaluations): the first run alone finds it once, IPOP 4 times.
        let found = |o: &RestartOutcome| o.best().unwrap().evaluation.objectives[0] < 0.5;
        let restarts = (1..=6)
            .filter(|&s| found(&go(RestartRule::Ipop, s)))
            .count();
        let single = (1..=6)
            .filter(|&s| found(&go(RestartRule::Ipop, s).runs[0].clone().into_outcome()))
            .count();
        assert!(
            restarts >= 4,
            "IPOP found the global basin in {restarts} of 6"
        );
        assert!(restarts > single, "IPOP {restarts}, single runs {single}");
    }

    impl RestartRun {
        fn into_outcome(self) -> RestartOutcome {
            RestartOutcome {
                evaluations: self.evaluations,
                runs: vec![self],
                best_run: Some(0),
            }
        }
    }

    #[test]
    fn bad_settings_are_typed_errors() {
        let mut p = params(RestartRule::Ipop);
        p.lambda0 = 1;
        let mut rng_of = |_| ChaCha12Rng::seed_from_u64(0);
        let e = run(&Rastrigin, &p, &mut rng_of, &mut |_, _| Control::Continue);
        assert!(matches!(
            e,
            Err(OptimError::InvalidParameter {
                name: "lambda0",
                ..
            })
        ));
    }
}
