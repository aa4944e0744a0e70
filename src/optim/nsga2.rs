//! NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002, IEEE TEC 6:182): binary tournament on
//! (rank, crowding distance), simulated binary crossover (SBX; Deb & Agrawal 1995, bounded form
//! of Deb's reference code), polynomial mutation (Deb & Goyal 1996, bounded form), and
//! (μ+μ) rank-and-crowding survival. The paper's comparison run (ESM 1.3, "standard settings").
//!
//! Constraints: the same penalty scheme as MO-CMA-ES ([`super::constraints`]) rather than
//! Deb's constrained domination, so that all three optimisers rank the same fitness. Variation
//! works in normalised coordinates and keeps children inside `[0, 1]^n`, so the box penalty is
//! never active; children are re-drawn until admissible (up to the resample cap).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

use super::constraints::{BoxMap, ConstraintParams, FeasibleInit, InitParams, Member};
use super::driver::{GenerationRecord, Optimiser};
use super::error::OptimError;
use super::mocmaes::LogReference;
use super::pareto;
use super::problem::{Evaluation, Problem};

/// Strategy parameters of NSGA-II (Deb et al. 2002, §V, for real-coded runs).
#[derive(Debug, Clone, PartialEq)]
pub struct Nsga2Params {
    /// Population size N (offspring per generation as well). Deb et al. use 100.
    pub pop_size: usize,
    /// Crossover probability p_c = 0.9.
    pub p_c: f64,
    /// SBX distribution index η_c = 20.
    pub eta_c: f64,
    /// Mutation probability per variable; `None` means 1/n.
    pub p_m: Option<f64>,
    /// Polynomial-mutation distribution index η_m = 20.
    pub eta_m: f64,
    /// Reference of the logged hypervolume (as for MO-CMA-ES).
    pub log_reference: LogReference,
    /// Penalty/resampling parameters (C19).
    pub constraints: ConstraintParams,
    /// Feasible start parameters.
    pub init: InitParams,
}

impl Nsga2Params {
    /// Defaults with population size `pop_size`.
    pub fn new(pop_size: usize) -> Self {
        Self {
            pop_size,
            p_c: 0.9,
            eta_c: 20.0,
            p_m: None,
            eta_m: 20.0,
            log_reference: LogReference::default(),
            constraints: ConstraintParams::default(),
            init: InitParams::default(),
        }
    }
}

/// SBX on one pair of parents in `[0, 1]^n` (Deb & Agrawal 1995, bounded variant): each
/// variable crosses with probability ½ when the parents differ, and the two children swap that
/// variable with probability ½.
pub fn sbx<R: Rng>(a: &[f64], b: &[f64], eta: f64, rng: &mut R) -> (Vec<f64>, Vec<f64>) {
    let (mut c1, mut c2) = (a.to_vec(), b.to_vec());
    for i in 0..a.len() {
        if rng.random::<f64>() > 0.5 || (a[i] - b[i]).abs() <= 1e-14 {
            continue;
        }
        let (y1, y2) = if a[i] < b[i] {
            (a[i], b[i])
        } else {
            (b[i], a[i])
        };
        let r: f64 = rng.random();
        let spread = |beta: f64| {
            let alpha = 2.0 - beta.powf(-(eta + 1.0));
            if r <= 1.0 / alpha {
                (r * alpha).powf(1.0 / (eta + 1.0))
            } else {
                (1.0 / (2.0 - r * alpha)).powf(1.0 / (eta + 1.0))
            }
        };
        let bq1 = spread(1.0 + 2.0 * y1 / (y2 - y1));
        let bq2 = spread(1.0 + 2.0 * (1.0 - y2) / (y2 - y1));
        let x1 = (0.5 * ((y1 + y2) - bq1 * (y2 - y1))).clamp(0.0, 1.0);
        let x2 = (0.5 * ((y1 + y2) + bq2 * (y2 - y1))).clamp(0.0, 1.0);
        if rng.random::<f64>() <= 0.5 {
            c1[i] = x2;
            c2[i] = x1;
        } else {
            c1[i] = x1;
            c2[i] = x2;
        }
    }
    (c1, c2)
}

/// Polynomial mutation in `[0, 1]^n` (bounded form of Deb's reference code), each variable
/// with probability `p_m`.
pub fn polynomial_mutation<R: Rng>(x: &mut [f64], p_m: f64, eta: f64, rng: &mut R) {
    let pow = 1.0 / (eta + 1.0);
    for y in x.iter_mut() {
        if rng.random::<f64>() > p_m {
            continue;
        }
        let (d1, d2) = (*y, 1.0 - *y);
        let r: f64 = rng.random();
        let dq = if r < 0.5 {
            let v = 2.0 * r + (1.0 - 2.0 * r) * (1.0 - d1).powf(eta + 1.0);
            v.powf(pow) - 1.0
        } else {
            let v = 2.0 * (1.0 - r) + 2.0 * (r - 0.5) * (1.0 - d2).powf(eta + 1.0);
            1.0 - v.powf(pow)
        };
        *y = (*y + dq).clamp(0.0, 1.0);
    }
}

enum Phase {
    Init(FeasibleInit),
    Running,
}

/// The NSGA-II state machine.
pub struct Nsga2 {
    params: Nsga2Params,
    map: BoxMap,
    m: usize,
    rng: ChaCha12Rng,
    phase: Phase,
    pop: Vec<Member>,
    rank: Vec<usize>,
    crowding: Vec<f64>,
    pending: Vec<(Vec<f64>, Vec<f64>)>,
    evaluations: usize,
    generation: usize,
    log_reference: Option<[f64; 2]>,
}

impl Nsga2 {
    /// A fresh run on `problem`.
    pub fn new(
        problem: &dyn Problem,
        params: Nsga2Params,
        rng: ChaCha12Rng,
    ) -> Result<Self, OptimError> {
        let map = BoxMap::new(problem)?;
        if params.pop_size < 2 {
            return Err(OptimError::InvalidParameter {
                name: "pop_size",
                reason: "must be at least 2".into(),
            });
        }
        let m = problem.n_objectives();
        if m < 2 {
            return Err(OptimError::ObjectiveCount {
                algorithm: "NSGA-II",
                expected: "at least 2".into(),
                found: m,
            });
        }
        Ok(Self {
            phase: Phase::Init(FeasibleInit::new(
                params.pop_size,
                params.init.clone(),
                &params.constraints,
            )),
            log_reference: match params.log_reference {
                LogReference::Fixed(r) => Some(r),
                LogReference::InitialNadir { .. } => None,
            },
            map,
            m,
            rng,
            pop: Vec::new(),
            rank: Vec::new(),
            crowding: Vec::new(),
            pending: Vec::new(),
            evaluations: 0,
            generation: 0,
            params,
        })
    }

    /// Convenience: seeds a ChaCha12 generator from `seed`.
    pub fn with_seed(
        problem: &dyn Problem,
        params: Nsga2Params,
        seed: u64,
    ) -> Result<Self, OptimError> {
        Self::new(problem, params, ChaCha12Rng::seed_from_u64(seed))
    }

    fn assign_rank_and_crowding(&mut self) {
        let fit: Vec<&[f64]> = self.pop.iter().map(|m| m.fitness.as_slice()).collect();
        let fronts = pareto::non_dominated_sort(&fit);
        self.rank = pareto::ranks_from_fronts(&fronts, fit.len());
        self.crowding = vec![0.0; fit.len()];
        for fr in &fronts {
            for (&i, d) in fr.iter().zip(pareto::crowding_distance(&fit, fr)) {
                self.crowding[i] = d;
            }
        }
    }

    fn tournament(&mut self) -> usize {
        let n = self.pop.len();
        let a = self.rng.random_range(0..n);
        let mut b = self.rng.random_range(0..n - 1);
        if b >= a {
            b += 1;
        }
        let better = |x: usize, y: usize| {
            self.rank[x] < self.rank[y]
                || (self.rank[x] == self.rank[y] && self.crowding[x] > self.crowding[y])
        };
        if better(a, b) {
            a
        } else if better(b, a) {
            b
        } else if self.rng.random::<bool>() {
            a
        } else {
            b
        }
    }
}

impl Optimiser for Nsga2 {
    fn ask(&mut self, problem: &dyn Problem) -> Result<Vec<Vec<f64>>, OptimError> {
        if let Phase::Init(init) = &mut self.phase {
            return Ok(init.ask(problem, &self.map, &mut self.rng));
        }
        let n = self.map.dim();
        let p_m = self.params.p_m.unwrap_or(1.0 / n as f64);
        let cap = self.params.constraints.resample_cap.max(1);
        let want = self.params.pop_size;
        self.pending.clear();
        while self.pending.len() < want {
            let mut tries = 0;
            let children = loop {
                tries += 1;
                let (i, j) = (self.tournament(), self.tournament());
                let (mut c1, mut c2) = if self.rng.random::<f64>() <= self.params.p_c {
                    sbx(
                        &self.pop[i].u,
                        &self.pop[j].u,
                        self.params.eta_c,
                        &mut self.rng,
                    )
                } else {
                    (self.pop[i].u.clone(), self.pop[j].u.clone())
                };
                polynomial_mutation(&mut c1, p_m, self.params.eta_m, &mut self.rng);
                polynomial_mutation(&mut c2, p_m, self.params.eta_m, &mut self.rng);
                let ok = |c: &[f64]| problem.is_admissible(&self.map.clip_to_x(c).0);
                if tries >= cap || (ok(&c1) && ok(&c2)) {
                    break [c1, c2];
                }
            };
            for c in children {
                if self.pending.len() < want {
                    let x = self.map.clip_to_x(&c).0;
                    self.pending.push((c, x));
                }
            }
        }
        Ok(self.pending.iter().map(|p| p.1.clone()).collect())
    }

    fn tell(&mut self, evaluations: Vec<Evaluation>) -> Result<(), OptimError> {
        crate::optim::error::check_objectives(&evaluations, self.m)?;
        if let Phase::Init(init) = &mut self.phase {
            let done = init.tell_counting(evaluations, &mut self.evaluations)?;
            if let Some(members) = done {
                self.pop = members;
                self.assign_rank_and_crowding();
                if self.log_reference.is_none() && self.m == 2 {
                    if let LogReference::InitialNadir { margin_fraction } =
                        self.params.log_reference
                    {
                        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
                        for m in &self.pop {
                            for k in 0..2 {
                                lo[k] = lo[k].min(m.fitness[k]);
                                hi[k] = hi[k].max(m.fitness[k]);
                            }
                        }
                        let r = |k: usize| hi[k] + margin_fraction * (hi[k] - lo[k]).max(1e-12);
                        self.log_reference = Some([r(0), r(1)]);
                    }
                }
                self.phase = Phase::Running;
            }
            return Ok(());
        }
        crate::optim::error::check_batch(self.pending.len(), evaluations.len())?;
        self.evaluations += evaluations.len();
        let alpha = self.params.constraints.alpha;
        let mut q = std::mem::take(&mut self.pop);
        for ((u, x), e) in std::mem::take(&mut self.pending)
            .into_iter()
            .zip(evaluations)
        {
            q.push(Member::new(u, x, 0.0, e, alpha));
        }
        let fit: Vec<&[f64]> = q.iter().map(|m| m.fitness.as_slice()).collect();
        let fronts = pareto::non_dominated_sort(&fit);
        let n = self.params.pop_size;
        let mut kept: Vec<usize> = Vec::with_capacity(n);
        for fr in &fronts {
            if kept.len() + fr.len() <= n {
                kept.extend_from_slice(fr);
            } else {
                let d = pareto::crowding_distance(&fit, fr);
                let mut order: Vec<usize> = (0..fr.len()).collect();
                order.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(fr[a].cmp(&fr[b])));
                let room = n - kept.len();
                kept.extend(order.into_iter().take(room).map(|p| fr[p]));
            }
            if kept.len() == n {
                break;
            }
        }
        kept.sort_unstable();
        let mut take = vec![false; q.len()];
        for &k in &kept {
            take[k] = true;
        }
        self.pop = q
            .into_iter()
            .enumerate()
            .filter(|(i, _)| take[*i])
            .map(|(_, m)| m)
            .collect();
        self.assign_rank_and_crowding();
        self.generation += 1;
        Ok(())
    }

    fn next_batch_size(&self) -> Option<usize> {
        match self.phase {
            Phase::Init(_) => None,
            Phase::Running => Some(self.params.pop_size),
        }
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }

    fn generation(&self) -> usize {
        self.generation
    }

    fn record(&self) -> GenerationRecord {
        let mut r = GenerationRecord::with_sigmas(self.generation, self.evaluations, &[]);
        let first: Vec<&[f64]> = self
            .pop
            .iter()
            .zip(&self.rank)
            .filter(|(_, &k)| k == 0)
            .map(|(m, _)| m.fitness.as_slice())
            .collect();
        r.front_size = first.len();
        if let (Some(reference), 2) = (self.log_reference, self.m) {
            r.hypervolume = pareto::hypervolume_2d(&first, reference);
        }
        r
    }

    fn population(&self) -> Vec<Member> {
        self.pop.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variation_stays_in_the_unit_box() {
        let mut rng = ChaCha12Rng::seed_from_u64(3);
        let (a, b) = (vec![0.0, 0.2, 1.0, 0.5], vec![1.0, 0.3, 1.0, 0.0]);
        for _ in 0..1000 {
            let (mut c1, mut c2) = sbx(&a, &b, 20.0, &mut rng);
            polynomial_mutation(&mut c1, 1.0, 20.0, &mut rng);
            polynomial_mutation(&mut c2, 1.0, 20.0, &mut rng);
            assert!(c1.iter().chain(&c2).all(|v| (0.0..=1.0).contains(v)));
        }
    }
}
