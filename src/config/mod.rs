//! Configuration in two layers (STYLE.md principle 4): [`schema`] is the serde mirror of
//! `pipeline.yaml` (unknown keys denied), [`resolve`] applies a profile and validates the result
//! ([`validate`]) into a [`ResolvedConfig`], whose errors name the file, line, field path and bad value.

pub mod error;
pub mod limits;
pub mod resolve;
pub mod schema;
pub mod text;
pub mod validate;

pub use error::{ConfigError, Location};
pub use resolve::{load, load_str, mass_label, ResolvedConfig};
