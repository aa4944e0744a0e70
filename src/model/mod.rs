//! The swimmer model (paper §2, ESM §1–3, conventions C1–C20 of MODEL.md).

pub mod constants;

pub use constants::ModelConstants;
