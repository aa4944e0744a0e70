//! The paper's constraint handling (ESM 1.3; MODEL.md C19), shared by every optimiser.
//!
//! * **Normalised coordinates.** Optimisers search `u ∈ [0, 1]^n`, the affine image of the
//!   problem's box: `x = lower + u ∘ (upper − lower)` ([`BoxMap`]).
//! * **Box bounds** (Igel, Hansen & Roth 2007, as in Shark): a point `u` outside the box is
//!   evaluated at its clipped image `u'` and `α |u − u'|²` (normalised coordinates,
//!   `α = 1e-6`, [`ConstraintParams::alpha`]) is added to every objective.
//! * **Inequality constraints** (paper eq. 7, ESM 1.3): `e(v) = exp(10 v) − 1` with
//!   `v = max(0, violation)` is added to every (minimised) objective. Beyond `v = 2` the
//!   penalty continues linearly with matching value and slope ([`inequality_penalty`]), so it
//!   never overflows and a larger violation always ranks worse.
//! * **Unevaluable points** (and points with a non-finite objective) get the finite value
//!   [`UNEVALUABLE`] `= 1e100` in every objective, while every evaluable penalised objective is
//!   saturated into `[−1e99, 1e99]` ([`OBJECTIVE_CAP`]). Every evaluable point therefore
//!   strictly dominates every unevaluable one, so unevaluable points rank behind all evaluable
//!   ones in non-dominated sorting and in scalar sorting, and hypervolume arithmetic stays
//!   finite. (A huge finite penalty was chosen over a lexicographic key so that one fitness
//!   vector serves sorting, hypervolume and CMA-ES ranking alike.)
//! * **Feasible random start** by rejection sampling ([`FeasibleInit`]) and **offspring
//!   resampling** until [`Problem::is_admissible`] holds ([`sample_admissible`]).

use rand::Rng;

use super::error::OptimError;
use super::problem::{Evaluation, Problem};

/// Value of every objective of an unevaluable point (see the module doc).
pub const UNEVALUABLE: f64 = 1e100;
/// Evaluable penalised objectives are saturated into `[−OBJECTIVE_CAP, OBJECTIVE_CAP]`.
pub const OBJECTIVE_CAP: f64 = 1e99;
/// Rate of the exponential inequality penalty, `exp(RATE · v) − 1` (ESM 1.3).
pub const PENALTY_RATE: f64 = 10.0;
/// Violation beyond which the exponential penalty continues linearly (C19: "beyond |Δc| = 2").
pub const PENALTY_KNEE: f64 = 2.0;

/// Violations are capped at this value before the penalty (keeps it finite, ~5e89).
pub const MAX_VIOLATION: f64 = 1e80;

/// Parameters of the constraint handling.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintParams {
    /// Weight of the squared distance to the box in normalised coordinates. Default `1e-6`
    /// (MODEL.md C19, after Igel et al. 2007 / Shark).
    pub alpha: f64,
    /// How many times an offspring is resampled until `is_admissible` holds; after the cap the
    /// last sample is kept (and evaluated: the problem then reports it as violated or
    /// unevaluable). Default 100 (our choice: S.10 rejects few points near a parent).
    pub resample_cap: usize,
}

impl Default for ConstraintParams {
    fn default() -> Self {
        Self {
            alpha: 1e-6,
            resample_cap: 100,
        }
    }
}

/// The inequality penalty `e(v) = exp(10 v) − 1` of ESM 1.3 for `v = max(0, violation)`,
/// continued linearly beyond `v = 2` with the same value and slope:
/// `e(v) = e(2) + 10 exp(20) (v − 2)`. `v` is capped at [`MAX_VIOLATION`] (a NaN violation
/// counts as the cap), so the result is always finite.
pub fn inequality_penalty(violation: f64) -> f64 {
    let v = if violation.is_nan() {
        f64::INFINITY
    } else {
        violation.clamp(0.0, MAX_VIOLATION)
    };
    if v <= PENALTY_KNEE {
        (PENALTY_RATE * v).exp_m1()
    } else {
        let e_knee = (PENALTY_RATE * PENALTY_KNEE).exp();
        (e_knee - 1.0) + PENALTY_RATE * e_knee * (v - PENALTY_KNEE)
    }
}

/// Penalised fitness vector (all minimised) of one evaluation, given the squared distance
/// `box_dist2 = |u − u'|²` of the searched point to the box in normalised coordinates.
pub fn penalised_fitness(eval: &Evaluation, box_dist2: f64, alpha: f64) -> Vec<f64> {
    let finite = eval.evaluable && eval.objectives.iter().all(|f| !f.is_nan());
    if !finite {
        return vec![UNEVALUABLE; eval.objectives.len()];
    }
    let add = alpha * box_dist2 + inequality_penalty(eval.violation);
    eval.objectives
        .iter()
        .map(|&f| {
            let v = f + add;
            if v.is_nan() {
                OBJECTIVE_CAP
            } else {
                v.clamp(-OBJECTIVE_CAP, OBJECTIVE_CAP)
            }
        })
        .collect()
}

/// The affine map between the problem's box and the unit cube.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxMap {
    lower: Vec<f64>,
    width: Vec<f64>,
}

impl BoxMap {
    /// Checks the bounds (lengths equal `dim`, finite, `lower < upper`).
    pub fn new(problem: &dyn Problem) -> Result<Self, OptimError> {
        let (lo, hi, n) = (problem.lower(), problem.upper(), problem.dim());
        if n == 0 {
            return Err(OptimError::InvalidBounds("dimension is zero".into()));
        }
        if lo.len() != n || hi.len() != n {
            return Err(OptimError::InvalidBounds(format!(
                "dim {n} but {} lower and {} upper bounds",
                lo.len(),
                hi.len()
            )));
        }
        for i in 0..n {
            if !(lo[i].is_finite() && hi[i].is_finite() && lo[i] < hi[i]) {
                return Err(OptimError::InvalidBounds(format!(
                    "variable {i}: [{}, {}]",
                    lo[i], hi[i]
                )));
            }
        }
        Ok(Self {
            lower: lo.to_vec(),
            width: lo.iter().zip(hi).map(|(l, h)| h - l).collect(),
        })
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Problem coordinates of a normalised point (no clipping).
    pub fn to_x(&self, u: &[f64]) -> Vec<f64> {
        u.iter()
            .zip(&self.lower)
            .zip(&self.width)
            .map(|((u, l), w)| l + u * w)
            .collect()
    }

    /// Normalised coordinates of a problem point.
    pub fn to_u(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(&self.lower)
            .zip(&self.width)
            .map(|((x, l), w)| (x - l) / w)
            .collect()
    }

    /// The clipped point `x'` in problem coordinates and `|u − u'|²` in normalised ones.
    pub fn clip_to_x(&self, u: &[f64]) -> (Vec<f64>, f64) {
        let mut d2 = 0.0;
        let x = u
            .iter()
            .zip(&self.lower)
            .zip(&self.width)
            .map(|((&u, l), w)| {
                // NaN clips to the lower bound and counts as a unit distance.
                let c = if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) };
                d2 += if u.is_nan() { 1.0 } else { (u - c) * (u - c) };
                l + c * w
            })
            .collect();
        (x, d2)
    }
}

/// A searched point with its evaluation: the unit the optimisers keep and report.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// The point as the optimiser searched it, normalised, possibly outside `[0, 1]^n`.
    pub u: Vec<f64>,
    /// The evaluated (clipped) point `x'` in problem coordinates (C19: "report x'").
    pub x: Vec<f64>,
    /// `|u − u'|²`, the squared distance to the box in normalised coordinates.
    pub box_dist2: f64,
    /// The problem's raw evaluation at `x`.
    pub evaluation: Evaluation,
    /// Penalised objectives (all minimised): what the optimiser ranks.
    pub fitness: Vec<f64>,
}

impl Member {
    /// Assembles a member, computing its penalised fitness.
    pub fn new(
        u: Vec<f64>,
        x: Vec<f64>,
        box_dist2: f64,
        evaluation: Evaluation,
        alpha: f64,
    ) -> Self {
        let fitness = penalised_fitness(&evaluation, box_dist2, alpha);
        Self {
            u,
            x,
            box_dist2,
            evaluation,
            fitness,
        }
    }
}

/// Draws normalised points from `draw` until the clipped point is admissible, at most
/// `cap` times in all (the last draw is kept when the cap is hit). Returns the draw, its clipped
/// problem point and `|u − u'|²`.
pub fn sample_admissible<T>(
    problem: &dyn Problem,
    map: &BoxMap,
    cap: usize,
    mut draw: impl FnMut() -> (Vec<f64>, T),
) -> (Vec<f64>, T, Vec<f64>, f64) {
    let mut tries = 0;
    loop {
        let (u, extra) = draw();
        tries += 1;
        let (x, d2) = map.clip_to_x(&u);
        if tries >= cap.max(1) || problem.is_admissible(&x) {
            return (u, extra, x, d2);
        }
    }
}

/// What [`FeasibleInit`] does when its attempt cap is hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InitFallback {
    /// Fail with [`OptimError::InfeasibleStart`] (default: the paper starts from a feasible
    /// population).
    #[default]
    Error,
    /// Complete the population with the best infeasible points seen (by penalised fitness sum,
    /// evaluable before unevaluable).
    LeastViolating,
}

/// Parameters of the feasible random start.
#[derive(Debug, Clone, PartialEq)]
pub struct InitParams {
    /// The attempt cap is `attempts_per_point × needed` evaluations. Default 100 (our choice:
    /// succeeds whenever at least ~1 % of the box is feasible).
    pub attempts_per_point: usize,
    /// Behaviour when the cap is hit. Default [`InitFallback::Error`].
    pub fallback: InitFallback,
}

impl Default for InitParams {
    fn default() -> Self {
        Self {
            attempts_per_point: 100,
            fallback: InitFallback::Error,
        }
    }
}

/// Ask/tell rejection sampler for a feasible random initial population: uniform in the box,
/// resampled until admissible (up to the resample cap), kept when evaluable and
/// `violation <= 0`. Each evaluation counts as one attempt.
#[derive(Debug, Clone)]
pub struct FeasibleInit {
    needed: usize,
    cap: usize,
    attempts: usize,
    accepted: Vec<Member>,
    rejected: Vec<Member>,
    pending: Vec<(Vec<f64>, Vec<f64>, f64)>,
    params: InitParams,
    alpha: f64,
    resample_cap: usize,
}

impl FeasibleInit {
    /// A sampler for `needed` feasible points.
    pub fn new(needed: usize, params: InitParams, constraints: &ConstraintParams) -> Self {
        Self {
            needed,
            cap: params.attempts_per_point.max(1).saturating_mul(needed),
            attempts: 0,
            accepted: Vec::new(),
            rejected: Vec::new(),
            pending: Vec::new(),
            params,
            alpha: constraints.alpha,
            resample_cap: constraints.resample_cap,
        }
    }

    /// Evaluations spent so far.
    pub fn attempts(&self) -> usize {
        self.attempts
    }

    /// The next batch (problem coordinates). Its size is the number still needed divided by the
    /// observed acceptance rate (so that a low feasibility rate costs few rounds), capped by the
    /// attempts left.
    pub fn ask<R: Rng>(
        &mut self,
        problem: &dyn Problem,
        map: &BoxMap,
        rng: &mut R,
    ) -> Vec<Vec<f64>> {
        let missing = self.needed - self.accepted.len();
        let rate = (self.accepted.len() as f64 + 1.0) / (self.attempts as f64 + 1.0);
        let want = ((missing as f64) / rate.min(1.0)).ceil() as usize;
        let left = self.cap.saturating_sub(self.attempts).max(1);
        let batch = want.max(missing).min(left).max(1);
        let n = map.dim();
        self.pending.clear();
        for _ in 0..batch {
            let (u, (), x, d2) = sample_admissible(problem, map, self.resample_cap, || {
                ((0..n).map(|_| rng.random::<f64>()).collect(), ())
            });
            self.pending.push((u, x, d2));
        }
        self.pending.iter().map(|p| p.1.clone()).collect()
    }

    /// [`FeasibleInit::tell`], adding the batch to the optimiser's evaluation count `told` once it
    /// is taken.
    pub fn tell_counting(
        &mut self,
        evals: Vec<Evaluation>,
        told: &mut usize,
    ) -> Result<Option<Vec<Member>>, OptimError> {
        let k = evals.len();
        let done = self.tell(evals)?;
        *told += k;
        Ok(done)
    }

    /// Takes the evaluations of the last batch. Returns the population once complete.
    pub fn tell(&mut self, evals: Vec<Evaluation>) -> Result<Option<Vec<Member>>, OptimError> {
        if evals.len() != self.pending.len() || self.pending.is_empty() {
            return Err(OptimError::BatchMismatch {
                expected: self.pending.len(),
                got: evals.len(),
            });
        }
        self.attempts += evals.len();
        for ((u, x, d2), e) in self.pending.drain(..).zip(evals) {
            let m = Member::new(u, x, d2, e, self.alpha);
            if self.accepted.len() < self.needed && m.evaluation.is_feasible() {
                self.accepted.push(m);
            } else if self.params.fallback == InitFallback::LeastViolating {
                self.rejected.push(m);
            }
        }
        if self.accepted.len() == self.needed {
            return Ok(Some(std::mem::take(&mut self.accepted)));
        }
        if self.attempts >= self.cap {
            match self.params.fallback {
                InitFallback::Error => {
                    return Err(OptimError::InfeasibleStart {
                        needed: self.needed,
                        found: self.accepted.len(),
                        attempts: self.attempts,
                    })
                }
                InitFallback::LeastViolating => {
                    let key = |m: &Member| m.fitness.iter().sum::<f64>();
                    self.rejected.sort_by(|a, b| key(a).total_cmp(&key(b)));
                    let missing = self.needed - self.accepted.len();
                    let mut pop = std::mem::take(&mut self.accepted);
                    pop.extend(self.rejected.drain(..).take(missing));
                    return Ok(Some(pop));
                }
            }
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn penalty_is_continuous_with_matching_slope_at_the_knee() {
        let h = 1e-7;
        let left = inequality_penalty(2.0 - h);
        let at = inequality_penalty(2.0);
        let right = inequality_penalty(2.0 + h);
        assert!((at - (20f64).exp_m1()).abs() < 1e-6 * at);
        let slope_l = (at - left) / h;
        let slope_r = (right - at) / h;
        assert!((slope_l / slope_r - 1.0).abs() < 1e-5);
        assert_eq!(inequality_penalty(-3.0), 0.0);
        assert!(inequality_penalty(1e300).is_finite());
        assert!(inequality_penalty(5.0) < inequality_penalty(6.0));
    }

    #[test]
    fn unevaluable_is_dominated_by_every_evaluable_point() {
        let bad = penalised_fitness(&Evaluation::unevaluable(2), 0.0, 1e-6);
        let huge = Evaluation {
            objectives: vec![1e200, f64::INFINITY],
            violation: 1e300,
            evaluable: true,
        };
        let worst = penalised_fitness(&huge, 1e300, 1e-6);
        assert!(worst.iter().zip(&bad).all(|(a, b)| a < b));
    }

    #[test]
    fn box_penalty_uses_normalised_distance() {
        let e = Evaluation::feasible(vec![1.0, 2.0]);
        let f = penalised_fitness(&e, 4.0, 1e-6);
        assert_eq!(f, vec![1.0 + 4e-6, 2.0 + 4e-6]);
    }
}
