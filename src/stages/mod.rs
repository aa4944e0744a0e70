//! The study's stages (issue 5): thin adapters over [`crate::model`] and [`crate::optim`] that
//! the pipeline engine runs. One file per stage kind; schemas of every artefact in
//! `docs/stages.md`; instance ids in [`ids`]. [`toy`] holds the engine demonstration's small
//! stages that the test suite runs through the CLI.

pub mod allometry;
pub mod alternatives;
pub mod common;
pub mod convergence;
pub mod front;
pub mod ids;
pub mod merge;
pub mod nsga2;
pub mod outlines;
pub mod sensitivity;
pub mod similarity;
pub mod spread;
pub mod stats;
pub mod sweep;
pub mod table;
pub mod toy;
