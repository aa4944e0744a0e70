//! Typed errors of the optimisers.

use thiserror::Error;

/// Everything that can go wrong when setting up or running an optimiser.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum OptimError {
    /// A strategy parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter { name: &'static str, reason: String },
    /// The problem's box is malformed (lengths differ from `dim`, `lower >= upper`, non-finite).
    #[error("invalid box bounds: {0}")]
    InvalidBounds(String),
    /// The problem has a number of objectives the optimiser does not support.
    #[error("{algorithm} needs {expected} objective(s), the problem has {found}")]
    ObjectiveCount {
        algorithm: &'static str,
        expected: String,
        found: usize,
    },
    /// Rejection sampling of the initial population hit its attempt cap.
    #[error(
        "no feasible initial population: {found} of {needed} feasible points after {attempts} \
         attempts (cap reached)"
    )]
    InfeasibleStart {
        needed: usize,
        found: usize,
        attempts: usize,
    },
    /// `tell` received a batch whose size does not match the last `ask`.
    #[error("tell got {got} evaluations, ask handed out {expected}")]
    BatchMismatch { expected: usize, got: usize },
    /// An evaluation reported a number of objectives different from the problem's.
    #[error("an evaluation has {got} objectives, the problem declares {expected}")]
    ObjectiveLength { expected: usize, got: usize },
    /// `tell` was called without a pending `ask`.
    #[error("tell called without a pending ask")]
    NoPendingAsk,
}

/// The checks every optimiser's `tell` makes first: each evaluation has `m` objectives.
pub(crate) fn check_objectives(
    evaluations: &[crate::optim::problem::Evaluation],
    m: usize,
) -> Result<(), OptimError> {
    match evaluations.iter().find(|e| e.objectives.len() != m) {
        Some(e) => Err(OptimError::ObjectiveLength {
            expected: m,
            got: e.objectives.len(),
        }),
        None => Ok(()),
    }
}

/// A running-phase `tell` answers a pending `ask` of `pending` points with as many evaluations.
pub(crate) fn check_batch(pending: usize, got: usize) -> Result<(), OptimError> {
    if pending == 0 {
        return Err(OptimError::NoPendingAsk);
    }
    if got != pending {
        return Err(OptimError::BatchMismatch {
            expected: pending,
            got,
        });
    }
    Ok(())
}
