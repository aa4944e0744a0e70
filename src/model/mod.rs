//! The swimmer model (paper §2, ESM §1–3, conventions C1–C20 of MODEL.md): pure functions, no
//! I/O. [`Model::evaluate`] is one evaluation of a swimmer of mass m with the nine variables.
//!
//! One module per sub-model: [`shape`] (eq. 9, NACA width), [`motion`] (S.1–S.8), [`hydro`]
//! (eq. 2, S.9, Lighthill thrust, the steady-swimming root), [`drag`] (S.11), [`beam`]
//! (eqs. 3–4), [`muscle`] (eqs. 5–7, S.12–S.13); [`swimmer`] ties them together.

pub mod beam;
pub mod chebyshev;
pub mod constants;
pub mod drag;
pub mod hydro;
pub mod motion;
pub mod muscle;
pub mod outputs;
pub mod poly;
pub mod shape;
pub mod swimmer;

pub use constants::ModelConstants;
pub use outputs::{Outputs, FLAG_NAMES, OUTPUT_NAMES};
pub use swimmer::{EvalError, Fields, Model, N_VARIABLES, VARIABLE_NAMES};
