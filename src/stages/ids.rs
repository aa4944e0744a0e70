//! Instance ids of the study's per-mass and per-(mass, seed) stages: `kind[m=…]`,
//! `sweep[m=…,seed=…]`, with masses written by [`mass_label`].

use crate::config::{mass_label, ResolvedConfig};
use crate::pipeline::stage::{Artefacts, InstanceSpec, StageError};

/// `kind[m=…]` id.
pub fn per_mass_id(kind: &str, m: f64) -> String {
    InstanceSpec::new(kind, &[("m", mass_label(m))]).id
}

/// `kind[m=…,seed=…]` id (`sweep` and the engine demonstration's `toy_sweep`).
pub fn per_seed_id(kind: &str, m: f64, seed: u64) -> String {
    InstanceSpec::new(kind, &[("m", mass_label(m)), ("seed", seed.to_string())]).id
}

/// `sweep[m=…,seed=…]` id.
pub fn sweep_id(m: f64, seed: u64) -> String {
    per_seed_id("sweep", m, seed)
}

/// A per-mass spec `kind[m=…]` with the mass `m` as a parameter.
pub fn per_mass(kind: &str, m: f64) -> InstanceSpec {
    InstanceSpec::new(kind, &[("m", mass_label(m))]).value("m", m)
}

/// The body mass \[kg\] an instance declared as its parameter `m`, if any.
pub fn mass_param(spec: &InstanceSpec) -> Option<f64> {
    spec.params.get("m").and_then(serde_json::Value::as_f64)
}

/// The mass m \[kg\] of a per-mass instance's artefacts; an error naming the instance if it has
/// none.
pub fn input_mass(a: &Artefacts) -> Result<f64, StageError> {
    mass_param(&a.spec)
        .ok_or_else(|| StageError::Failed(format!("{}: no parameter `m`", a.spec.id)))
}

/// `spec` with the `kind[m=…]` instance of every mass of `masses` as an input.
pub fn per_mass_inputs(spec: InstanceSpec, kind: &str, masses: &[f64]) -> InstanceSpec {
    masses
        .iter()
        .fold(spec, |s, &m| s.input(per_mass_id(kind, m)))
}

/// The spec of a per-mass cross-check `kind[m=…]` over Π(m): `front[m=…]` as its input, the
/// model, the bounds and its own settings `stages.<kind>` as parameters, the first sweep seed.
pub fn over_front(kind: &str, m: f64, cfg: &ResolvedConfig) -> InstanceSpec {
    per_mass(kind, m)
        .param(cfg, "model")
        .param(cfg, "bounds")
        .param(cfg, &format!("stages.{kind}"))
        .input(per_mass_id("front", m))
        .seed(cfg.seeds[0])
}
