//! The pipeline engine: a content-hashed DAG of stage instances over an atomic Parquet
//! artefact store.
//!
//! * [`fingerprint`]: fingerprints and dirty reasons; [`code`] and [`codehash`]: code
//!   fingerprints computed by `build.rs`.

pub mod code;
pub mod codehash;
pub mod fingerprint;
