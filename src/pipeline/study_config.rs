//! What the engine needs of a study's resolved configuration ([`StudyConfig`]): the engine is
//! generic over the config type and reads it only through this trait.

use serde_json::Value;

/// What the engine needs of a study's resolved configuration.
pub trait StudyConfig: Send + Sync {
    /// The stage kinds to instantiate (the config's `pipeline:` list), in order.
    fn stage_kinds(&self) -> &[String];
    /// The profile applied, if any (recorded in run records).
    fn profile(&self) -> Option<&str>;
    /// The whole resolved configuration as JSON (its hash goes into run records).
    fn to_json(&self) -> Value;
    /// The value at a dotted path (`model.F0`), for an instance's declared parameters.
    fn select(&self, path: &str) -> Option<Value>;
    /// Parallel instances when the command line does not say (0 = the number of cores).
    fn default_jobs(&self) -> usize {
        0
    }
}
