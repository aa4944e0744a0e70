//! MO-CMA-ES, the generational (μ+λ) variant with λ = μ and one offspring per parent
//! (Igel, Hansen & Roth 2007, "Covariance matrix adaptation for multi-objective
//! optimization", Evol. Comput. 15:1–28, Algorithms 1–4), the algorithm the paper uses
//! (ESM 1.3, "default parameters").
//!
//! Each individual carries its own step size σ, smoothed success rate p̄_succ, evolution path
//! p_c and a Cholesky factor A of its covariance (C = A Aᵀ) together with A⁻¹, updated by the
//! O(n²) rank-one rule of Igel, Suttorp & Hansen 2006 ("A computational efficient covariance
//! matrix update and a (1+1)-CMA for evolution strategies", GECCO; used for MO-CMA-ES in
//! Suttorp, Hansen & Igel 2009): no eigendecomposition. Search happens in normalised
//! coordinates with the constraint handling of [`super::constraints`].
//!
//! One generation: every parent `i` draws `u' = u_i + σ_i A_i z`, `z ~ N(0, I)` (resampled until
//! admissible); parents and offspring are ranked by non-dominated sorting, the last front that
//! does not fit is reduced by greedily removing the least exact hypervolume contributor
//! ([`pareto::greedy_reduce_2d`]); then parent and offspring update σ and p̄_succ with the
//! offspring's success λ_succ, and the offspring updates p_c and A with its step `A_i z`.
//! For three or more objectives the last front is reduced by crowding distance instead (an
//! extension of ours: exact contributions are implemented in 2-D only).

use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, StandardNormal};

use super::constraints::{
    sample_admissible, BoxMap, ConstraintParams, FeasibleInit, InitParams, Member,
};
use super::driver::{GenerationRecord, Optimiser};
use super::error::OptimError;
use super::pareto::{self, HvReference};
use super::problem::{Evaluation, Problem};

/// When an offspring counts as successful (λ_succ = 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SuccessRule {
    /// Population-based (Voss, Hansen & Igel 2010, "Improved step size adaptation for the
    /// MO-CMA-ES", GECCO): successful iff the offspring is selected into the next population.
    /// Default (issue 3).
    #[default]
    PopulationBased,
    /// Individual-based (Igel, Hansen & Roth 2007): successful iff the offspring is better than
    /// its parent in the ≺_Q order of the union Q: lower non-domination rank, or equal rank and
    /// larger hypervolume contribution within that front of Q.
    IndividualBased,
}

/// Which factor multiplies C in the p̄_succ ≥ p_thresh branch of the covariance update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CovarianceVariant {
    /// Igel, Hansen & Roth 2007, Algorithm 2: `C ← (1 − c_cov) C + c_cov (p_c p_cᵀ +
    /// c_c (2 − c_c) C)`, i.e. the factor `1 − c_cov + c_cov c_c (2 − c_c)`. Default.
    #[default]
    Paper,
    /// The factor `1 − c_cov + c_c (2 − c_c)` found in DEAP's and Shark's code.
    DeapShark,
}

/// Reference point of the hypervolume reported in the per-generation log.
#[derive(Debug, Clone, PartialEq)]
pub enum LogReference {
    /// A fixed point (e.g. (1.1, 1.1) on ZDT).
    Fixed([f64; 2]),
    /// Fixed once from the initial population: its componentwise worst penalised objectives
    /// plus `margin_fraction` of their range (so the curve is comparable across generations).
    InitialNadir { margin_fraction: f64 },
}

impl Default for LogReference {
    /// `InitialNadir { margin_fraction: 0.1 }` (our choice).
    fn default() -> Self {
        Self::InitialNadir {
            margin_fraction: 0.1,
        }
    }
}

/// Strategy parameters of MO-CMA-ES (apart from the evolving state). Defaults:
/// Igel, Hansen & Roth 2007, Table 1, unless stated otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct MoCmaEsParams {
    /// Population size μ (= λ). The paper uses 500.
    pub mu: usize,
    /// Initial step size in normalised coordinates (fraction of the box width). Default 0.6:
    /// our recollection of the σ(0) = 60 % of x_u − x_l used in Igel, Hansen & Roth 2007's
    /// benchmark runs (not re-checked against the paper's text here). The paper (ESM 1.3) says
    /// only "default parameters".
    pub sigma0: f64,
    /// Step-size damping d = 1 + n/2.
    pub d: f64,
    /// Target success probability p_target = 1/(5 + 1/2).
    pub p_target: f64,
    /// Success-rate averaging c_p = p_target/(2 + p_target).
    pub c_p: f64,
    /// Evolution-path learning rate c_c = 2/(n + 2).
    pub c_c: f64,
    /// Covariance learning rate c_cov = 2/(n² + 6).
    pub c_cov: f64,
    /// Success-rate threshold p_thresh = 0.44.
    pub p_thresh: f64,
    /// Success notion. Default [`SuccessRule::PopulationBased`].
    pub success: SuccessRule,
    /// Covariance update variant. Default [`CovarianceVariant::Paper`].
    pub covariance: CovarianceVariant,
    /// Reference rule for contributions during selection. Default
    /// [`HvReference::NadirPlusMargin`] with margin 1 (our choice, see there).
    pub selection_reference: HvReference,
    /// Reference of the logged hypervolume. Default [`LogReference::InitialNadir`] with 0.1.
    pub log_reference: LogReference,
    /// Box/inequality/resampling parameters (C19).
    pub constraints: ConstraintParams,
    /// Feasible start parameters.
    pub init: InitParams,
}

impl MoCmaEsParams {
    /// The defaults for dimension `n` and population size `mu`.
    pub fn new(n: usize, mu: usize) -> Self {
        let nf = n as f64;
        let p_target = 1.0 / (5.0 + 0.5);
        Self {
            mu,
            sigma0: 0.6,
            d: 1.0 + nf / 2.0,
            p_target,
            c_p: p_target / (2.0 + p_target),
            c_c: 2.0 / (nf + 2.0),
            c_cov: 2.0 / (nf * nf + 6.0),
            p_thresh: 0.44,
            success: SuccessRule::default(),
            covariance: CovarianceVariant::default(),
            selection_reference: HvReference::default(),
            log_reference: LogReference::default(),
            constraints: ConstraintParams::default(),
            init: InitParams::default(),
        }
    }

    fn validate(&self) -> Result<(), OptimError> {
        let bad = |name, reason: &str| {
            Err(OptimError::InvalidParameter {
                name,
                reason: reason.into(),
            })
        };
        if self.mu == 0 {
            return bad("mu", "population size must be at least 1");
        }
        if !(self.sigma0 > 0.0 && self.sigma0.is_finite()) {
            return bad("sigma0", "must be positive and finite");
        }
        for (name, v) in [("c_p", self.c_p), ("c_c", self.c_c), ("c_cov", self.c_cov)] {
            if !(v > 0.0 && v <= 1.0) {
                return bad(name, "must lie in (0, 1]");
            }
        }
        if !(self.p_target > 0.0 && self.p_target < 1.0) {
            return bad("p_target", "must lie in (0, 1)");
        }
        if self.d.is_nan() || self.d <= 0.0 {
            return bad("d", "must be positive");
        }
        if let HvReference::NadirPlusMargin(m) = self.selection_reference {
            if m.is_nan() || m <= 0.0 {
                return bad("selection_reference", "the margin must be positive");
            }
        }
        Ok(())
    }
}

/// `C' = α C + β v vᵀ` on the Cholesky factor `A` (C = A Aᵀ, row-major n×n) and its inverse,
/// in O(n²) (Igel, Suttorp & Hansen 2006, Theorem 1 and Lemma 1): with `w = A⁻¹ v`,
/// `A' = √α A + (√α/|w|²)(√(1 + β|w|²/α) − 1) v wᵀ` and
/// `A'⁻¹ = A⁻¹/√α − 1/(√α |w|²) (1 − 1/√(1 + β|w|²/α)) w (wᵀ A⁻¹)`.
pub fn cholesky_rank_one_update(
    a: &mut [f64],
    a_inv: &mut [f64],
    n: usize,
    alpha: f64,
    beta: f64,
    v: &[f64],
) {
    let sa = alpha.sqrt();
    let mut w = vec![0.0; n];
    for i in 0..n {
        let row = &a_inv[i * n..(i + 1) * n];
        w[i] = row.iter().zip(v).map(|(x, y)| x * y).sum();
    }
    let w2: f64 = w.iter().map(|x| x * x).sum();
    if w2 <= 0.0 || !w2.is_finite() {
        a.iter_mut().for_each(|x| *x *= sa);
        a_inv.iter_mut().for_each(|x| *x /= sa);
        return;
    }
    let root = (1.0 + beta / alpha * w2).sqrt();
    let ca = sa / w2 * (root - 1.0);
    let ci = 1.0 / (sa * w2) * (1.0 - 1.0 / root);
    // wᵀ A⁻¹ (row vector), from the old inverse.
    let mut wta = vec![0.0; n];
    for i in 0..n {
        let wi = w[i];
        for (j, x) in a_inv[i * n..(i + 1) * n].iter().enumerate() {
            wta[j] += wi * x;
        }
    }
    for i in 0..n {
        for j in 0..n {
            let k = i * n + j;
            a[k] = sa * a[k] + ca * v[i] * w[j];
            a_inv[k] = a_inv[k] / sa - ci * w[i] * wta[j];
        }
    }
}

/// One member of the MO-CMA-ES population with its strategy state.
#[derive(Debug, Clone)]
pub struct Individual {
    /// The searched point and its evaluation.
    pub member: Member,
    /// Step size σ (normalised coordinates).
    pub sigma: f64,
    /// Smoothed success rate p̄_succ.
    pub p_succ: f64,
    /// Evolution path p_c.
    pub p_c: Vec<f64>,
    /// Cholesky factor A of the covariance (row-major n×n), C = A Aᵀ.
    pub a: Vec<f64>,
    /// A⁻¹ (row-major).
    pub a_inv: Vec<f64>,
}

#[derive(Debug, Clone)]
struct PendingOffspring {
    parent: usize,
    u: Vec<f64>,
    x: Vec<f64>,
    d2: f64,
    step: Vec<f64>,
}

#[derive(Debug, Clone)]
enum Phase {
    Init(FeasibleInit),
    Running,
}

/// The MO-CMA-ES state machine (cloneable: a clone continues the run identically).
#[derive(Debug, Clone)]
pub struct MoCmaEs {
    params: MoCmaEsParams,
    map: BoxMap,
    n: usize,
    m: usize,
    rng: ChaCha12Rng,
    phase: Phase,
    pop: Vec<Individual>,
    pending: Vec<PendingOffspring>,
    evaluations: usize,
    generation: usize,
    log_reference: Option<[f64; 2]>,
}

impl MoCmaEs {
    /// A fresh run on `problem` (which fixes n, the box and the number of objectives) with
    /// strategy `params`, drawing from `rng`.
    pub fn new(
        problem: &dyn Problem,
        params: MoCmaEsParams,
        rng: ChaCha12Rng,
    ) -> Result<Self, OptimError> {
        params.validate()?;
        let map = BoxMap::new(problem)?;
        let m = problem.n_objectives();
        if m < 2 {
            return Err(OptimError::ObjectiveCount {
                algorithm: "MO-CMA-ES",
                expected: "at least 2".into(),
                found: m,
            });
        }
        let init = FeasibleInit::new(params.mu, params.init.clone(), &params.constraints);
        Ok(Self {
            n: map.dim(),
            m,
            map,
            rng,
            phase: Phase::Init(init),
            pop: Vec::new(),
            pending: Vec::new(),
            evaluations: 0,
            generation: 0,
            log_reference: match params.log_reference {
                LogReference::Fixed(r) => Some(r),
                LogReference::InitialNadir { .. } => None,
            },
            params,
        })
    }

    /// Convenience: seeds a ChaCha12 generator from `seed`.
    pub fn with_seed(
        problem: &dyn Problem,
        params: MoCmaEsParams,
        seed: u64,
    ) -> Result<Self, OptimError> {
        Self::new(problem, params, ChaCha12Rng::seed_from_u64(seed))
    }

    /// The strategy parameters.
    pub fn params(&self) -> &MoCmaEsParams {
        &self.params
    }

    /// The current population with its strategy state.
    pub fn individuals(&self) -> &[Individual] {
        &self.pop
    }

    fn start(&mut self, members: Vec<Member>) {
        let n = self.n;
        let mut eye = vec![0.0; n * n];
        for i in 0..n {
            eye[i * n + i] = 1.0;
        }
        self.pop = members
            .into_iter()
            .map(|member| Individual {
                member,
                sigma: self.params.sigma0,
                p_succ: self.params.p_target,
                p_c: vec![0.0; n],
                a: eye.clone(),
                a_inv: eye.clone(),
            })
            .collect();
        if self.log_reference.is_none() && self.m == 2 {
            if let LogReference::InitialNadir { margin_fraction } = self.params.log_reference {
                let mut lo = [f64::INFINITY; 2];
                let mut hi = [f64::NEG_INFINITY; 2];
                for ind in &self.pop {
                    for k in 0..2 {
                        lo[k] = lo[k].min(ind.member.fitness[k]);
                        hi[k] = hi[k].max(ind.member.fitness[k]);
                    }
                }
                let r = |k: usize| hi[k] + margin_fraction * (hi[k] - lo[k]).max(1e-12);
                self.log_reference = Some([r(0), r(1)]);
            }
        }
        self.phase = Phase::Running;
    }

    /// Selection of μ out of the union `q`: the indices kept (ascending), the fronts and the
    /// ranks.
    fn select(&self, q: &[Individual]) -> (Vec<usize>, Vec<Vec<usize>>) {
        let fit: Vec<&[f64]> = q.iter().map(|i| i.member.fitness.as_slice()).collect();
        let fronts = pareto::non_dominated_sort(&fit);
        let mu = self.params.mu;
        let mut kept = Vec::with_capacity(mu);
        for fr in &fronts {
            if kept.len() + fr.len() <= mu {
                kept.extend_from_slice(fr);
                if kept.len() == mu {
                    break;
                }
                continue;
            }
            let room = mu - kept.len();
            if self.m == 2 {
                kept.extend(pareto::greedy_reduce_2d(
                    &fit,
                    fr,
                    room,
                    self.params.selection_reference,
                ));
            } else {
                let d = pareto::crowding_distance(&fit, fr);
                let mut order: Vec<usize> = (0..fr.len()).collect();
                order.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(fr[a].cmp(&fr[b])));
                kept.extend(order.into_iter().take(room).map(|p| fr[p]));
            }
            break;
        }
        kept.sort_unstable();
        (kept, fronts)
    }

    fn step_size_update(&self, ind: &mut Individual, success: bool) {
        let p = &self.params;
        let lambda = if success { 1.0 } else { 0.0 };
        ind.p_succ = (1.0 - p.c_p) * ind.p_succ + p.c_p * lambda;
        ind.sigma *= ((ind.p_succ - p.p_target) / (p.d * (1.0 - p.p_target))).exp();
    }

    fn covariance_update(&self, ind: &mut Individual, step: &[f64]) {
        let p = &self.params;
        let cc = p.c_c;
        let (alpha, beta);
        if ind.p_succ < p.p_thresh {
            let s = (cc * (2.0 - cc)).sqrt();
            for (pc, x) in ind.p_c.iter_mut().zip(step) {
                *pc = (1.0 - cc) * *pc + s * x;
            }
            alpha = 1.0 - p.c_cov;
            beta = p.c_cov;
        } else {
            for pc in ind.p_c.iter_mut() {
                *pc *= 1.0 - cc;
            }
            alpha = match p.covariance {
                CovarianceVariant::Paper => 1.0 - p.c_cov + p.c_cov * cc * (2.0 - cc),
                CovarianceVariant::DeapShark => 1.0 - p.c_cov + cc * (2.0 - cc),
            };
            beta = p.c_cov;
        }
        let pc = ind.p_c.clone();
        cholesky_rank_one_update(&mut ind.a, &mut ind.a_inv, self.n, alpha, beta, &pc);
    }
}

impl Optimiser for MoCmaEs {
    fn ask(&mut self, problem: &dyn Problem) -> Result<Vec<Vec<f64>>, OptimError> {
        if let Phase::Init(init) = &mut self.phase {
            return Ok(init.ask(problem, &self.map, &mut self.rng));
        }
        let n = self.n;
        let cap = self.params.constraints.resample_cap;
        self.pending.clear();
        for (i, parent) in self.pop.iter().enumerate() {
            let rng = &mut self.rng;
            let (u, step, x, d2) = sample_admissible(problem, &self.map, cap, || {
                let z: Vec<f64> = (0..n).map(|_| StandardNormal.sample(rng)).collect();
                let step: Vec<f64> = parent
                    .a
                    .chunks_exact(n)
                    .map(|row| row.iter().zip(&z).map(|(a, z)| a * z).sum())
                    .collect();
                let u = parent
                    .member
                    .u
                    .iter()
                    .zip(&step)
                    .map(|(u, s)| u + parent.sigma * s)
                    .collect();
                (u, step)
            });
            self.pending.push(PendingOffspring {
                parent: i,
                u,
                x,
                d2,
                step,
            });
        }
        Ok(self.pending.iter().map(|p| p.x.clone()).collect())
    }

    fn tell(&mut self, evaluations: Vec<Evaluation>) -> Result<(), OptimError> {
        crate::optim::error::check_objectives(&evaluations, self.m)?;
        if let Phase::Init(init) = &mut self.phase {
            let done = init.tell_counting(evaluations, &mut self.evaluations)?;
            if let Some(members) = done {
                self.start(members);
            }
            return Ok(());
        }
        crate::optim::error::check_batch(self.pending.len(), evaluations.len())?;
        self.evaluations += evaluations.len();
        let mu = self.pop.len();
        let alpha = self.params.constraints.alpha;
        let pending = std::mem::take(&mut self.pending);
        let mut q: Vec<Individual> = Vec::with_capacity(2 * mu);
        let mut offspring: Vec<Individual> = Vec::with_capacity(mu);
        let mut steps = Vec::with_capacity(mu);
        for (p, e) in pending.into_iter().zip(evaluations) {
            let parent = &self.pop[p.parent];
            offspring.push(Individual {
                member: Member::new(p.u, p.x, p.d2, e, alpha),
                sigma: parent.sigma,
                p_succ: parent.p_succ,
                p_c: parent.p_c.clone(),
                a: parent.a.clone(),
                a_inv: parent.a_inv.clone(),
            });
            steps.push(p.step);
        }
        q.append(&mut self.pop);
        q.append(&mut offspring);
        let (kept, fronts) = self.select(&q);
        let mut selected = vec![false; q.len()];
        for &k in &kept {
            selected[k] = true;
        }
        let success: Vec<bool> = match self.params.success {
            SuccessRule::PopulationBased => (0..mu).map(|k| selected[mu + k]).collect(),
            SuccessRule::IndividualBased => {
                let rank = pareto::ranks_from_fronts(&fronts, q.len());
                let fit: Vec<&[f64]> = q.iter().map(|i| i.member.fitness.as_slice()).collect();
                let mut contrib = vec![0.0; q.len()];
                for fr in &fronts {
                    let c = if self.m == 2 {
                        pareto::front_contributions_2d(&fit, fr, self.params.selection_reference)
                    } else {
                        pareto::crowding_distance(&fit, fr)
                    };
                    for (&i, c) in fr.iter().zip(c) {
                        contrib[i] = c;
                    }
                }
                (0..mu)
                    .map(|k| {
                        let (o, p) = (mu + k, k);
                        rank[o] < rank[p] || (rank[o] == rank[p] && contrib[o] > contrib[p])
                    })
                    .collect()
            }
        };
        for k in 0..mu {
            let (parents, children) = q.split_at_mut(mu);
            self.step_size_update(&mut parents[k], success[k]);
            self.step_size_update(&mut children[k], success[k]);
            self.covariance_update(&mut children[k], &steps[k]);
        }
        let mut next = Vec::with_capacity(mu);
        for (i, ind) in q.into_iter().enumerate() {
            if selected[i] {
                next.push(ind);
            }
        }
        self.pop = next;
        self.generation += 1;
        Ok(())
    }

    fn next_batch_size(&self) -> Option<usize> {
        match self.phase {
            Phase::Init(_) => None,
            Phase::Running => Some(self.pop.len()),
        }
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }

    fn generation(&self) -> usize {
        self.generation
    }

    fn record(&self) -> GenerationRecord {
        let sigmas: Vec<f64> = self.pop.iter().map(|i| i.sigma).collect();
        let mut r = GenerationRecord::with_sigmas(self.generation, self.evaluations, &sigmas);
        let members: Vec<&Member> = self.pop.iter().map(|i| &i.member).collect();
        r.feasible_best = GenerationRecord::feasible_best_of(&members, self.m);
        let fit: Vec<&[f64]> = self
            .pop
            .iter()
            .map(|i| i.member.fitness.as_slice())
            .collect();
        let fronts = pareto::non_dominated_sort(&fit);
        if let Some(first) = fronts.first() {
            r.front_size = first.len();
            if let (Some(reference), 2) = (self.log_reference, self.m) {
                let pts: Vec<&[f64]> = first.iter().map(|&i| fit[i]).collect();
                r.hypervolume = pareto::hypervolume_2d(&pts, reference);
            }
        }
        r
    }

    fn population(&self) -> Vec<Member> {
        self.pop.iter().map(|i| i.member.clone()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat_mul_t(a: &[f64], n: usize) -> Vec<f64> {
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                c[i * n + j] = (0..n).map(|k| a[i * n + k] * a[j * n + k]).sum();
            }
        }
        c
    }

    #[test]
    fn default_parameter_table() {
        for n in [9usize, 30] {
            let p = MoCmaEsParams::new(n, 100);
            let nf = n as f64;
            let pt = 2.0 / 11.0;
            assert_eq!(p.d, 1.0 + nf / 2.0);
            assert!((p.p_target - pt).abs() < 1e-15);
            assert!((p.c_p - pt / (2.0 + pt)).abs() < 1e-15);
            // Hand values: n = 9: c_p = (2/11)/(24/11) = 1/12, c_c = 2/11, c_cov = 2/87;
            // n = 30: c_c = 1/16, c_cov = 2/906 = 1/453.
            assert!((p.c_p - 1.0 / 12.0).abs() < 1e-15);
            if n == 9 {
                assert_eq!(p.d, 5.5);
                assert!((p.c_c - 2.0 / 11.0).abs() < 1e-15);
                assert!((p.c_cov - 2.0 / 87.0).abs() < 1e-15);
            } else {
                assert_eq!(p.d, 16.0);
                assert!((p.c_c - 1.0 / 16.0).abs() < 1e-15);
                assert!((p.c_cov - 1.0 / 453.0).abs() < 1e-15);
            }
            assert_eq!(p.p_thresh, 0.44);
        }
    }

    #[test]
    fn cholesky_update_matches_explicit_covariance_update() {
        use rand::Rng;
        let mut rng = ChaCha12Rng::seed_from_u64(7);
        for n in [1usize, 3, 9] {
            let mut a = vec![0.0; n * n];
            let mut a_inv = vec![0.0; n * n];
            for i in 0..n {
                a[i * n + i] = 1.0;
                a_inv[i * n + i] = 1.0;
            }
            let mut c = mat_mul_t(&a, n);
            for step in 0..200 {
                let v: Vec<f64> = (0..n).map(|_| StandardNormal.sample(&mut rng)).collect();
                let (alpha, beta) = if step % 2 == 0 {
                    (1.0 - 0.02, 0.02)
                } else {
                    (rng.random_range(0.5..1.2), 0.1)
                };
                cholesky_rank_one_update(&mut a, &mut a_inv, n, alpha, beta, &v);
                for i in 0..n {
                    for j in 0..n {
                        c[i * n + j] = alpha * c[i * n + j] + beta * v[i] * v[j];
                    }
                }
                let aat = mat_mul_t(&a, n);
                let scale = c.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                for k in 0..n * n {
                    assert!((aat[k] - c[k]).abs() <= 1e-12 * scale, "n={n} step={step}");
                }
                // A⁻¹ A = I.
                for i in 0..n {
                    for j in 0..n {
                        let s: f64 = (0..n).map(|k| a_inv[i * n + k] * a[k * n + j]).sum();
                        let want = if i == j { 1.0 } else { 0.0 };
                        assert!((s - want).abs() < 1e-9);
                    }
                }
            }
        }
    }
}
