//! The pipeline engine: a content-hashed DAG of stage instances over an atomic Parquet
//! artefact store. It knows no study: a study hands it a [`Registry`] of its stage kinds (and
//! run observers) over its own config type, seen through [`StudyConfig`].
//!
//! * [`stage`]: the [`Stage`] trait, [`InstanceSpec`], [`Ctx`], [`Inputs`], [`Outputs`];
//!   [`frame`]: building and reading the DataFrames stages exchange;
//! * [`registry`]: what a study registers ([`Registry`], [`StudyConfig`], [`RunObserver`]);
//! * [`graph`]: the DAG and its renderings; [`session`]: a loaded project;
//! * [`fingerprint`]: fingerprints and dirty reasons; [`code`]: code fingerprints (module
//!   import closures computed by `build.rs` from the sources, rules in `codehash.rs`);
//! * [`plan`]: what the store says about each instance (the one place dirty reasons are
//!   derived), read by both executors and `status`;
//! * [`store`]: the artefact store; [`record`]: run records; [`atomic`], [`host`]: atomic
//!   files and host facts below them;
//! * [`exec`]: the local executor; [`slurm`]: the Slurm executor (job arrays against a
//!   shared store); [`progress`]: the stderr display;
//! * [`ops`]: the operations behind `run`, `status`, `gc`, `run-instance`.

pub mod atomic;
pub mod code;
#[cfg(test)]
pub mod codehash;
pub mod exec;
pub mod fingerprint;
pub mod frame;
pub mod graph;
pub mod host;
pub mod ops;
pub mod plan;
pub mod progress;
pub mod record;
pub mod registry;
pub mod session;
pub mod slurm;
pub mod stage;
pub mod store;
pub mod study_config;
pub mod suggest;

pub use registry::{Registry, RunObserver};
pub use stage::{
    derived_seed, Artefacts, Ctx, Inputs, InstanceSpec, NoProgress, Outputs, Stage, StageError,
};
pub use study_config::StudyConfig;
