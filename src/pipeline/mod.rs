//! The pipeline engine: a content-hashed DAG of stage instances over an atomic Parquet
//! artefact store.
//!
//! * [`stage`]: the [`Stage`] trait the scientific stages implement, [`InstanceSpec`],
//!   [`Ctx`], [`Inputs`], [`Outputs`];
//! * [`registry`]: the stage kinds; [`study`] declares the paper's, [`toy`] the engine's
//!   test stages;
//! * [`graph`]: the DAG and its renderings;
//! * [`fingerprint`]: fingerprints and dirty reasons; [`code`] and [`codehash`]: code
//!   fingerprints computed by `build.rs`;
//! * [`store`]: the artefact store; [`record`]: run records;
//! * [`sidecar`]: the provenance sidecars of published figures;
//! * [`exec`]: parallel execution; [`progress`]: the stderr display;
//! * [`ops`]: the operations behind `run`, `status`, `dag`, `gc`, `run-instance`;
//! * [`slurm`]: the Slurm executor (job arrays against a shared store).

pub mod atomic;
pub mod code;
pub mod codehash;
pub mod exec;
pub mod fingerprint;
pub mod graph;
pub mod host;
pub mod ops;
pub mod progress;
pub mod record;
pub mod registry;
pub mod sidecar;
pub mod slurm;
pub mod stage;
pub mod store;
pub mod study;
pub mod toy;

pub use stage::{
    derived_seed, Artefacts, Ctx, Inputs, InstanceSpec, NoProgress, Outputs, Stage, StageError,
};
