//! Declared-only stage kinds (instances, parameters, inputs, seeds, code groups) so that
//! `swimopt dag` and `swimopt status` work on a `pipeline.yaml` before a kind's `run` is
//! written: it returns [`StageError::NotImplemented`]. Every kind of the study is now
//! implemented in `src/stages/` or `src/figures/`, so the table is empty; the id helpers stay.

use super::registry::Registry;
use super::stage::{Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::config::{mass_label, ResolvedConfig};

type Declare = fn(&ResolvedConfig) -> Vec<InstanceSpec>;

/// A declared-only stage kind.
pub struct Declared {
    kind: &'static str,
    deps: &'static [&'static str],
    declare: Declare,
}

impl Stage for Declared {
    fn kind(&self) -> &'static str {
        self.kind
    }
    fn code_deps(&self) -> &'static [&'static str] {
        self.deps
    }
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        (self.declare)(cfg)
    }
    fn run(&self, _ctx: &Ctx, _inputs: &Inputs) -> Result<Outputs, StageError> {
        Err(StageError::NotImplemented(self.kind.to_string()))
    }
}

/// `kind[m=…]` id.
pub fn per_mass_id(kind: &str, m: f64) -> String {
    InstanceSpec::new(kind, &[("m", mass_label(m))]).id
}

/// `sweep[m=…,seed=…]` id.
pub fn sweep_id(m: f64, seed: u64) -> String {
    InstanceSpec::new("sweep", &[("m", mass_label(m)), ("seed", seed.to_string())]).id
}

/// A per-mass spec `kind[m=…]` with the mass `m` as a parameter.
pub fn per_mass(kind: &str, m: f64) -> InstanceSpec {
    InstanceSpec::new(kind, &[("m", mass_label(m))]).value("m", m)
}

/// Register the study's kinds not yet implemented in [`crate::stages`] (declared only).
pub fn register(r: &mut Registry) {
    // Every kind of the study is implemented (src/stages/, src/figures/).
    let table: &[(&'static str, &'static [&'static str], Declare)] = &[];
    for &(kind, deps, declare) in table {
        r.register(Declared {
            kind,
            deps,
            declare,
        });
    }
}
