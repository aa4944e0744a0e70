//! Optimisers (MO-CMA-ES, CMA-ES, NSGA-II) and Pareto utilities.
//!
//! Everything here is pure: no files, clocks, environment or globals; randomness comes from a
//! seeded `rand_chacha` generator owned by each optimiser. Optimisers are ask/tell state
//! machines over a [`Problem`]; [`driver::run`] is the one loop (ask → evaluate the batch in
//! parallel with rayon, order preserved → tell → observe) so that a run is bit-identical
//! whatever the thread count.

pub mod cmaes;
pub mod constraints;
pub mod driver;
pub mod error;
pub mod mocmaes;
pub mod nsga2;
pub mod pareto;
pub mod problem;
pub mod problems;
pub mod restarts;

pub use error::OptimError;
pub use problem::{Evaluation, Problem};
