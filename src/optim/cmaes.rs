//! CMA-ES, Hansen's standard (μ/μ_w, λ) evolution strategy with cumulative step-size adaptation
//! (CSA) and rank-one plus rank-μ covariance update, as in Hansen's tutorial ("The CMA
//! Evolution Strategy: A Tutorial", arXiv:1604.00772, Table 1 and Fig. 6) with positive
//! recombination weights only (no active update). It is the single-objective check of the
//! paper (ESM 1.3, refs. [6, 7]).
//!
//! Search happens in normalised coordinates with the constraint handling of
//! [`super::constraints`] (the fitness is the penalised objective). The eigendecomposition of C
//! (nalgebra `SymmetricEigen`) is updated lazily, every `λ/(c_1 + c_μ)/n/10` generations
//! (tutorial, §B.2 "lazy update").

use std::collections::VecDeque;

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, StandardNormal};

use super::constraints::{
    sample_admissible, BoxMap, ConstraintParams, FeasibleInit, InitParams, Member,
};
use super::driver::{GenerationRecord, Optimiser, StopReason};
use super::error::OptimError;
use super::problem::{Evaluation, Problem};

/// Stopping criteria (names and defaults of pycma's options). The evaluation budget
/// (`maxfevals`) is the driver's [`super::driver::Budget`].
#[derive(Debug, Clone, PartialEq)]
pub struct CmaEsStop {
    /// Stop when the best penalised fitness is ≤ this (`ftarget`). Default none.
    pub target_fitness: Option<f64>,
    /// Stop when the best fitness of the last `10 + ⌈30 n/λ⌉` generations and all values of
    /// the current one lie within this range (`tolfun`, default 1e-11).
    pub tol_fun: f64,
    /// Stop when `σ √C_ii` and `σ |p_c,i|` are all below this, in normalised coordinates
    /// (`tolx`, default 1e-11).
    pub tol_x: f64,
    /// Stop when the condition number of C exceeds this (`tolconditioncov`, default 1e14).
    pub max_condition: f64,
}

impl Default for CmaEsStop {
    fn default() -> Self {
        Self {
            target_fitness: None,
            tol_fun: 1e-11,
            tol_x: 1e-11,
            max_condition: 1e14,
        }
    }
}

/// Strategy parameters of CMA-ES (apart from the evolving state); defaults of Hansen's tutorial
/// Table 1 (identical to pycma's for positive weights).
#[derive(Debug, Clone, PartialEq)]
pub struct CmaEsParams {
    /// Population size λ = 4 + ⌊3 ln n⌋.
    pub lambda: usize,
    /// Parents μ = ⌊λ/2⌋.
    pub mu: usize,
    /// Recombination weights w_i ∝ ln((λ+1)/2) − ln i, i = 1..μ, summing to 1.
    pub weights: Vec<f64>,
    /// Variance-effective selection mass μ_eff = 1/Σ w_i².
    pub mu_eff: f64,
    /// c_σ = (μ_eff + 2)/(n + μ_eff + 5).
    pub c_sigma: f64,
    /// d_σ = 1 + 2 max(0, √((μ_eff − 1)/(n + 1)) − 1) + c_σ.
    pub d_sigma: f64,
    /// c_c = (4 + μ_eff/n)/(n + 4 + 2 μ_eff/n).
    pub c_c: f64,
    /// c_1 = 2/((n + 1.3)² + μ_eff).
    pub c_1: f64,
    /// c_μ = min(1 − c_1, 2 (μ_eff − 2 + 1/μ_eff)/((n + 2)² + μ_eff)).
    pub c_mu: f64,
    /// Mean learning rate c_m = 1.
    pub c_m: f64,
    /// Initial step size in normalised coordinates. Default 0.3 (Hansen's advice: about a
    /// quarter to a third of the search interval).
    pub sigma0: f64,
    /// Initial mean in problem coordinates; `None`: one feasible uniform random point
    /// (rejection sampling, as for the paper's initial population).
    pub x0: Option<Vec<f64>>,
    /// Stopping criteria.
    pub stop: CmaEsStop,
    /// Box/inequality/resampling parameters (C19).
    pub constraints: ConstraintParams,
    /// Feasible start parameters (used when `x0` is `None`).
    pub init: InitParams,
}

impl CmaEsParams {
    /// The defaults for dimension `n`.
    pub fn new(n: usize) -> Self {
        Self::with_lambda(n, 4 + (3.0 * (n as f64).ln()).floor() as usize)
    }

    /// The defaults for dimension `n` with population size `lambda` (≥ 2).
    pub fn with_lambda(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = (lambda / 2).max(1);
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        Self {
            lambda,
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            c_m: 1.0,
            sigma0: 0.3,
            x0: None,
            stop: CmaEsStop::default(),
            constraints: ConstraintParams::default(),
            init: InitParams::default(),
        }
    }
}

struct Pending {
    u: Vec<f64>,
    x: Vec<f64>,
    d2: f64,
    y: DVector<f64>,
}

enum Phase {
    /// The feasible uniform random start is being searched (`x0` is `None`).
    Init(FeasibleInit),
    /// The given start `x0` is evaluated before the first generation, so that it counts as a
    /// point the run has seen: its normalised coordinates and the point itself, clamped into the
    /// box (evaluated as given, not after a round trip through normalised coordinates).
    Start(Vec<f64>, Vec<f64>),
    Running,
}

/// The CMA-ES state machine.
pub struct CmaEs {
    params: CmaEsParams,
    map: BoxMap,
    n: usize,
    rng: ChaCha12Rng,
    phase: Phase,
    mean: DVector<f64>,
    sigma: f64,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    inv_sqrt_c: DMatrix<f64>,
    eigen_generation: usize,
    chi_n: f64,
    pending: Vec<Pending>,
    evaluations: usize,
    generation: usize,
    best: Option<Member>,
    best_feasible: Option<Member>,
    history: VecDeque<f64>,
    last_values: Vec<f64>,
}

impl CmaEs {
    /// A fresh run on the single-objective `problem`.
    pub fn new(
        problem: &dyn Problem,
        params: CmaEsParams,
        rng: ChaCha12Rng,
    ) -> Result<Self, OptimError> {
        let map = BoxMap::new(problem)?;
        if problem.n_objectives() != 1 {
            return Err(OptimError::ObjectiveCount {
                algorithm: "CMA-ES",
                expected: "1".into(),
                found: problem.n_objectives(),
            });
        }
        if params.lambda < 2 || params.weights.len() != params.mu || params.mu > params.lambda {
            return Err(OptimError::InvalidParameter {
                name: "lambda",
                reason: format!("need lambda >= 2 and mu = {} weights <= lambda", params.mu),
            });
        }
        if !(params.sigma0 > 0.0 && params.sigma0.is_finite()) {
            return Err(OptimError::InvalidParameter {
                name: "sigma0",
                reason: "must be positive and finite".into(),
            });
        }
        let n = map.dim();
        let nf = n as f64;
        let (phase, mean) = match &params.x0 {
            Some(x0) => {
                if x0.len() != n {
                    return Err(OptimError::InvalidParameter {
                        name: "x0",
                        reason: format!("length {} != dim {n}", x0.len()),
                    });
                }
                let u = map.to_u(x0);
                let x = x0
                    .iter()
                    .zip(problem.lower().iter().zip(problem.upper()))
                    .map(|(&v, (&lo, &hi))| v.clamp(lo, hi))
                    .collect();
                (Phase::Start(u.clone(), x), DVector::from_vec(u))
            }
            None => (
                Phase::Init(FeasibleInit::new(
                    1,
                    params.init.clone(),
                    &params.constraints,
                )),
                DVector::zeros(n),
            ),
        };
        Ok(Self {
            n,
            map,
            rng,
            phase,
            mean,
            sigma: params.sigma0,
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            inv_sqrt_c: DMatrix::identity(n, n),
            eigen_generation: 0,
            chi_n: nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf)),
            pending: Vec::new(),
            evaluations: 0,
            generation: 0,
            best: None,
            best_feasible: None,
            history: VecDeque::new(),
            last_values: Vec::new(),
            params,
        })
    }

    /// Convenience: seeds a ChaCha12 generator from `seed`.
    pub fn with_seed(
        problem: &dyn Problem,
        params: CmaEsParams,
        seed: u64,
    ) -> Result<Self, OptimError> {
        Self::new(problem, params, ChaCha12Rng::seed_from_u64(seed))
    }

    /// The strategy parameters.
    pub fn params(&self) -> &CmaEsParams {
        &self.params
    }

    /// The member of least penalised fitness among every point evaluated so far (the start
    /// included): what the strategy itself ranks best. It can be infeasible when a slightly
    /// violating point's penalty is smaller than its gain in the objective.
    pub fn best(&self) -> Option<&Member> {
        self.best.as_ref()
    }

    /// The feasible member (evaluable, no constraint violated, finite objective) of least
    /// objective among every point evaluated so far, the start included; `None` while no
    /// feasible point was seen. A run started from a feasible point can therefore never report
    /// a feasible result worse than its start.
    pub fn best_feasible(&self) -> Option<&Member> {
        self.best_feasible.as_ref()
    }

    /// [`Self::best_feasible`] if the run has seen a feasible point, else [`Self::best`].
    pub fn result(&self) -> Option<&Member> {
        self.best_feasible.as_ref().or(self.best.as_ref())
    }

    /// The current mean in problem coordinates (clipped into the box).
    pub fn mean_x(&self) -> Vec<f64> {
        self.map.clip_to_x(self.mean.as_slice()).0
    }

    /// The current step size σ (normalised coordinates).
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Keeps `m` if it beats the best so far (penalised fitness) or the best feasible point so
    /// far (raw objective). Every evaluated point must pass through here.
    fn consider_best(&mut self, m: &Member) {
        if self
            .best
            .as_ref()
            .is_none_or(|b| m.fitness[0] < b.fitness[0])
        {
            self.best = Some(m.clone());
        }
        if m.evaluation.is_feasible()
            && self
                .best_feasible
                .as_ref()
                .is_none_or(|b| m.evaluation.objectives[0] < b.evaluation.objectives[0])
        {
            self.best_feasible = Some(m.clone());
        }
    }

    fn update_eigen(&mut self) {
        let n = self.n;
        // Enforce symmetry before decomposing.
        let c = (&self.c + self.c.transpose()) * 0.5;
        self.c = c.clone();
        let eig = nalgebra::SymmetricEigen::new(c);
        self.b = eig.eigenvectors;
        self.d = eig.eigenvalues.map(|v| v.max(1e-300).sqrt());
        let dinv = DMatrix::from_diagonal(&self.d.map(|v| 1.0 / v));
        self.inv_sqrt_c = &self.b * dinv * self.b.transpose();
        debug_assert_eq!(self.b.nrows(), n);
        self.eigen_generation = self.generation;
    }
}

impl Optimiser for CmaEs {
    fn ask(&mut self, problem: &dyn Problem) -> Result<Vec<Vec<f64>>, OptimError> {
        match &mut self.phase {
            Phase::Init(init) => return Ok(init.ask(problem, &self.map, &mut self.rng)),
            Phase::Start(_, x) => return Ok(vec![x.clone()]),
            Phase::Running => {}
        }
        let n = self.n;
        let cap = self.params.constraints.resample_cap;
        self.pending.clear();
        for _ in 0..self.params.lambda {
            let (rng, b, d, mean, sigma) =
                (&mut self.rng, &self.b, &self.d, &self.mean, self.sigma);
            let (u, y, x, d2) = sample_admissible(problem, &self.map, cap, || {
                let z = DVector::from_fn(n, |i, _| {
                    let g: f64 = StandardNormal.sample(&mut *rng);
                    d[i] * g
                });
                let y = b * z;
                let u: Vec<f64> = (0..n).map(|i| mean[i] + sigma * y[i]).collect();
                (u, y)
            });
            self.pending.push(Pending { u, x, d2, y });
        }
        Ok(self.pending.iter().map(|p| p.x.clone()).collect())
    }

    fn tell(&mut self, evaluations: Vec<Evaluation>) -> Result<(), OptimError> {
        crate::optim::error::check_objectives(&evaluations, 1)?;
        if let Phase::Init(init) = &mut self.phase {
            let k = evaluations.len();
            let done = init.tell(evaluations)?;
            self.evaluations += k;
            if let Some(mut members) = done {
                let m = members.remove(0);
                self.mean = DVector::from_vec(m.u.clone());
                self.consider_best(&m);
                self.phase = Phase::Running;
            }
            return Ok(());
        }
        if let Phase::Start(u, x) = &self.phase {
            crate::optim::error::check_batch(1, evaluations.len())?;
            let (u, x) = (u.clone(), x.clone());
            let d2 = self.map.clip_to_x(&u).1;
            let e = evaluations.into_iter().next().expect("one evaluation");
            self.evaluations += 1;
            let m = Member::new(u, x, d2, e, self.params.constraints.alpha);
            self.consider_best(&m);
            self.phase = Phase::Running;
            return Ok(());
        }
        crate::optim::error::check_batch(self.pending.len(), evaluations.len())?;
        self.evaluations += evaluations.len();
        let alpha = self.params.constraints.alpha;
        let pending = std::mem::take(&mut self.pending);
        let mut ys = Vec::with_capacity(pending.len());
        let mut members = Vec::with_capacity(pending.len());
        for (p, e) in pending.into_iter().zip(evaluations) {
            members.push(Member::new(p.u, p.x, p.d2, e, alpha));
            ys.push(p.y);
        }
        let mut order: Vec<usize> = (0..members.len()).collect();
        order.sort_by(|&a, &b| {
            members[a].fitness[0]
                .total_cmp(&members[b].fitness[0])
                .then(a.cmp(&b))
        });
        for m in &members {
            self.consider_best(m);
        }
        self.last_values = members.iter().map(|m| m.fitness[0]).collect();

        let p = &self.params;
        let n = self.n as f64;
        let mut y_w = DVector::zeros(self.n);
        for (w, &i) in p.weights.iter().zip(&order) {
            y_w.axpy(*w, &ys[i], 1.0);
        }
        self.mean.axpy(p.c_m * self.sigma, &y_w, 1.0);
        let cs = p.c_sigma;
        let step = &self.inv_sqrt_c * &y_w;
        self.p_sigma = &self.p_sigma * (1.0 - cs) + step * (cs * (2.0 - cs) * p.mu_eff).sqrt();
        let g1 = (self.generation + 1) as f64;
        let norm_ps = self.p_sigma.norm();
        let h_sigma = norm_ps / (1.0 - (1.0 - cs).powf(2.0 * g1)).sqrt()
            < (1.4 + 2.0 / (n + 1.0)) * self.chi_n;
        let cc = p.c_c;
        let hs = if h_sigma { 1.0 } else { 0.0 };
        self.p_c = &self.p_c * (1.0 - cc) + &y_w * (hs * (cc * (2.0 - cc) * p.mu_eff).sqrt());
        let delta = (1.0 - hs) * cc * (2.0 - cc);
        let wsum: f64 = p.weights.iter().sum();
        let decay = 1.0 + p.c_1 * delta - p.c_1 - p.c_mu * wsum;
        let mut c = &self.c * decay;
        c.ger(p.c_1, &self.p_c, &self.p_c, 1.0);
        for (w, &i) in p.weights.iter().zip(&order) {
            c.ger(p.c_mu * w, &ys[i], &ys[i], 1.0);
        }
        self.c = c;
        self.sigma *= ((cs / p.d_sigma) * (norm_ps / self.chi_n - 1.0)).exp();

        let best_now = members[order[0]].fitness[0];
        let hist_len = 10 + (30.0 * n / p.lambda as f64).ceil() as usize;
        self.history.push_back(best_now);
        while self.history.len() > hist_len {
            self.history.pop_front();
        }
        self.generation += 1;
        let gap = p.lambda as f64 / (p.c_1 + p.c_mu) / n / 10.0;
        if (self.generation - self.eigen_generation) as f64 > gap {
            self.update_eigen();
        }
        Ok(())
    }

    fn next_batch_size(&self) -> Option<usize> {
        match self.phase {
            Phase::Init(_) | Phase::Start(..) => None,
            Phase::Running => Some(self.params.lambda),
        }
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }

    fn generation(&self) -> usize {
        self.generation
    }

    fn record(&self) -> GenerationRecord {
        let mut r = GenerationRecord::with_sigmas(self.generation, self.evaluations, &[self.sigma]);
        r.front_size = 1;
        r.best_fitness = self.best.as_ref().map_or(f64::NAN, |b| b.fitness[0]);
        r
    }

    fn population(&self) -> Vec<Member> {
        self.best.iter().cloned().collect()
    }

    fn stop_reason(&self) -> Option<StopReason> {
        let s = &self.params.stop;
        if let (Some(t), Some(b)) = (s.target_fitness, &self.best) {
            if b.fitness[0] <= t {
                return Some(StopReason::TargetFitness);
            }
        }
        if self.generation == 0 {
            return None;
        }
        let n = self.n as f64;
        let hist_len = 10 + (30.0 * n / self.params.lambda as f64).ceil() as usize;
        if self.history.len() >= hist_len {
            let (lo, hi) = self
                .history
                .iter()
                .chain(&self.last_values)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            if hi - lo < s.tol_fun {
                return Some(StopReason::TolFun);
            }
        }
        let tolx = (0..self.n).all(|i| {
            self.sigma * self.c[(i, i)].sqrt() < s.tol_x && self.sigma * self.p_c[i].abs() < s.tol_x
        });
        if tolx {
            return Some(StopReason::TolX);
        }
        let (dmin, dmax) = self.d.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
        if (dmax / dmin).powi(2) > s.max_condition {
            return Some(StopReason::ConditionCov);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_parameters_for_n_10() {
        // Hand values (Hansen's tutorial Table 1, n = 10): λ = 4 + ⌊3 ln 10⌋ = 10, μ = 5.
        let p = CmaEsParams::new(10);
        assert_eq!((p.lambda, p.mu), (10, 5));
        let raw: Vec<f64> = (1..=5).map(|i| (5.5f64).ln() - (i as f64).ln()).collect();
        let s: f64 = raw.iter().sum();
        for (w, r) in p.weights.iter().zip(&raw) {
            assert!((w - r / s).abs() < 1e-15);
        }
        let mu_eff = s * s / raw.iter().map(|r| r * r).sum::<f64>();
        assert!((p.mu_eff - mu_eff).abs() < 1e-12);
        assert!((p.c_sigma - (mu_eff + 2.0) / (15.0 + mu_eff)).abs() < 1e-15);
        assert!((p.c_1 - 2.0 / (11.3f64.powi(2) + mu_eff)).abs() < 1e-15);
        assert!((p.d_sigma - (1.0 + p.c_sigma)).abs() < 1e-15); // μ_eff ≈ 3.17 < n + 2
    }

    /// f = 20 Σ (x_i − 2)² on [−5, 5]³, feasible iff x_0 ≤ 1: the constrained optimum (1, 2, 2)
    /// (f = 20) lies on the constraint, where f falls at a rate 40 against the penalty's 10, so
    /// the penalised optimum (x_0 ≈ 1.13) is infeasible.
    struct Shifted;
    impl Problem for Shifted {
        fn dim(&self) -> usize {
            3
        }
        fn n_objectives(&self) -> usize {
            1
        }
        fn lower(&self) -> &[f64] {
            &[-5.0; 3]
        }
        fn upper(&self) -> &[f64] {
            &[5.0; 3]
        }
        fn evaluate(&self, x: &[f64]) -> Evaluation {
            Evaluation {
                objectives: vec![20.0 * x.iter().map(|v| (v - 2.0) * (v - 2.0)).sum::<f64>()],
                violation: x[0] - 1.0,
                evaluable: true,
            }
        }
    }

    fn run_from(x0: Vec<f64>, sigma0: f64, seed: u64) -> CmaEs {
        let mut p = CmaEsParams::new(3);
        p.x0 = Some(x0);
        p.sigma0 = sigma0;
        let mut es = CmaEs::with_seed(&Shifted, p, seed).unwrap();
        let budget = crate::optim::driver::Budget {
            max_evaluations: usize::MAX,
            max_generations: Some(30),
        };
        crate::optim::driver::run(&mut es, &Shifted, budget, &mut |_| {
            crate::optim::driver::Control::Continue
        })
        .unwrap();
        es
    }

    #[test]
    fn a_run_never_reports_worse_than_its_start() {
        // Started at the constrained optimum with a large step: every sample is worse or
        // infeasible, so before the start was evaluated `best` was a sample worse than it.
        let start = vec![1.0, 2.0, 2.0];
        for seed in 1..=10 {
            let es = run_from(start.clone(), 0.3, seed);
            let f = es.best_feasible().expect("the start is feasible");
            assert!(f.evaluation.is_feasible());
            assert!(f.evaluation.objectives[0] <= 20.0, "seed {seed}: {f:?}");
            assert!(es.best().unwrap().fitness[0] <= 20.0);
            assert_eq!(es.result(), es.best_feasible());
            // The start is counted: one evaluation before the 30 generations.
            assert_eq!(es.evaluations(), 1 + 30 * es.params().lambda);
        }
        // From elsewhere the run improves on its start and stays feasible in its result.
        let es = run_from(vec![-3.0, -3.0, -3.0], 0.1, 1);
        let f = es.best_feasible().unwrap();
        assert!(f.evaluation.objectives[0] < 1500.0 && f.evaluation.is_feasible());
    }

    #[test]
    fn best_feasible_ignores_points_whose_penalty_is_smaller_than_their_gain() {
        // The strategy converges to the infeasible penalised optimum; the feasible result is
        // still feasible and no worse than the feasible start (f = 45).
        let mut infeasible_best = 0;
        for seed in 1..=5 {
            let es = run_from(vec![0.5, 2.0, 2.0], 0.05, seed);
            let b = es.best().unwrap();
            let f = es.best_feasible().unwrap();
            assert!(f.evaluation.is_feasible());
            assert!(f.evaluation.objectives[0] <= 45.0);
            assert!(b.fitness[0] <= f.fitness[0]);
            infeasible_best += usize::from(!b.evaluation.is_feasible());
        }
        assert!(
            infeasible_best >= 1,
            "the penalised best was always feasible"
        );
    }
}
