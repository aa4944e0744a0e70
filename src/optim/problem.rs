//! The problem contract every optimiser in [`crate::optim`] is written against.
//!
//! A problem reports raw, un-penalised objective values and its largest constraint violation;
//! the optimisers turn those into penalised fitness values with [`crate::optim::constraints`]
//! (the paper's ESM 1.3 and MODEL.md C19).

/// One evaluation of a candidate, as the problem reports it (raw, un-penalised).
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Objective values, all to be minimised (a maximised objective enters negated).
    pub objectives: Vec<f64>,
    /// Largest constraint violation: <= 0 feasible, > 0 violated (dimensionless).
    pub violation: f64,
    /// false when the point could not be evaluated at all (ranked behind every evaluable point).
    pub evaluable: bool,
}

impl Evaluation {
    /// A feasible, evaluable result with the given objectives.
    pub fn feasible(objectives: Vec<f64>) -> Self {
        Self {
            objectives,
            violation: 0.0,
            evaluable: true,
        }
    }

    /// A point that could not be evaluated; `n_objectives` NaNs stand in for the objectives.
    pub fn unevaluable(n_objectives: usize) -> Self {
        Self {
            objectives: vec![f64::NAN; n_objectives],
            violation: f64::INFINITY,
            evaluable: false,
        }
    }

    /// Evaluable, finite objectives and no constraint violated (`violation <= 0`).
    pub fn is_feasible(&self) -> bool {
        self.evaluable && self.violation <= 0.0 && self.objectives.iter().all(|f| f.is_finite())
    }
}

/// An optimisation problem: box bounds, objectives to minimise and a constraint violation.
///
/// `evaluate` must be a pure function of `x` (the driver evaluates batches in parallel and a run
/// is bit-identical whatever the thread count only if it is).
pub trait Problem: Sync {
    fn dim(&self) -> usize;
    fn n_objectives(&self) -> usize;
    /// Box bounds in the problem's own coordinates.
    fn lower(&self) -> &[f64];
    fn upper(&self) -> &[f64];
    fn evaluate(&self, x: &[f64]) -> Evaluation;
    /// Integrity constraints (the paper's S.10) that are cheap to test: offspring failing this
    /// are resampled (up to a documented cap). Default: always admissible.
    fn is_admissible(&self, _x: &[f64]) -> bool {
        true
    }
}
