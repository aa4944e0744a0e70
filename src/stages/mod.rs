//! The study's stages (issue 5): thin adapters over [`crate::model`] and [`crate::optim`] that
//! the pipeline engine runs. One file per stage kind; schemas of every artefact in
//! `docs/stages.md`. Kinds not implemented here are still declared in
//! [`crate::pipeline::study`] (their `run` returns `NotImplemented`).

pub mod allometry;
pub mod alternatives;
pub mod common;
pub mod convergence;
pub mod front;
pub mod merge;
pub mod nsga2;
pub mod outlines;
pub mod report;
pub mod similarity;
pub mod spread;
pub mod stats;
pub mod sweep;

use crate::pipeline::registry::Registry;

/// Register the implemented study stages (replacing their declarations).
pub fn register(r: &mut Registry) {
    r.register(sweep::Sweep);
    r.register(merge::Merge);
    r.register(front::Front);
    r.register(alternatives::Alternatives);
    r.register(nsga2::Nsga2Run);
    r.register(allometry::Allometry);
    r.register(similarity::Similarity);
    r.register(report::Report);
    r.register(convergence::ConvergenceRun);
    r.register(convergence::Convergence);
}
