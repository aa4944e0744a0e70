//! Fingerprints (STYLE.md principle 6, after cargo's): an explicit struct of everything that
//! determines an instance's artefacts, hashed with SHA-256 over a canonical JSON encoding
//! (object keys sorted, no whitespace, numbers as serde_json prints them). The parts are stored
//! in the manifest and the run record so that [`FingerprintParts::dirty_reasons`] can say *why*
//! an instance is stale.
//!
//! What is in the key and why:
//! * `engine`: [`ENGINE_FORMAT`], bumped when the artefact format changes;
//! * `kind`: the stage kind;
//! * `params`: the resolved parameters the stage declared, flattened to leaves
//!   (`model.F0` → 150000.0), so a reason can name one constant;
//! * `seed`: the instance's seed;
//! * `inputs`: for every input instance, the *content* hash of each artefact (not its
//!   fingerprint: a recomputed input with unchanged content leaves this instance fresh, the
//!   early cutoff);
//! * `code`: every module of the stage module's import closure with its token hash
//!   ([`super::code`]), so a reason can name the module that changed;
//!
//! Not in the key: mtimes, paths, the host, the git commit, timings, untracked settings.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fmt;

/// Version of the engine's artefact format; part of every fingerprint.
pub const ENGINE_FORMAT: u32 = 1;

/// Everything that determines an instance's artefacts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FingerprintParts {
    /// Engine format version.
    pub engine: u32,
    /// Stage kind.
    pub kind: String,
    /// Flattened parameters.
    pub params: BTreeMap<String, Value>,
    /// Seed.
    pub seed: Option<u64>,
    /// Input id → artefact name → content hash.
    pub inputs: BTreeMap<String, BTreeMap<String, String>>,
    /// Module (of the stage's import closure) → its token hash.
    pub code: BTreeMap<String, String>,
    /// Data file (relative to the project root) → SHA-256 of its content (`missing` if absent).
    #[serde(default)]
    pub data: BTreeMap<String, String>,
}

impl FingerprintParts {
    /// Hex SHA-256 of the canonical encoding.
    pub fn hash(&self) -> String {
        let v = serde_json::to_value(self).expect("fingerprint parts serialise");
        sha256_hex(canonical_json(&v).as_bytes())
    }

    /// Why `self` differs from `old` (empty when equal).
    pub fn dirty_reasons(&self, old: &FingerprintParts) -> Vec<DirtyReason> {
        let mut r = Vec::new();
        if self.engine != old.engine {
            r.push(DirtyReason::Engine {
                old: old.engine,
                new: self.engine,
            });
        }
        if self.kind != old.kind {
            r.push(DirtyReason::Kind {
                old: old.kind.clone(),
                new: self.kind.clone(),
            });
        }
        diff_maps(&old.params, &self.params, |path, old, new| {
            r.push(DirtyReason::Param {
                path: path.to_string(),
                old: old.cloned(),
                new: new.cloned(),
            })
        });
        if self.seed != old.seed {
            r.push(DirtyReason::Seed {
                old: old.seed,
                new: self.seed,
            });
        }
        diff_maps(&old.inputs, &self.inputs, |id, old, new| match (old, new) {
            (Some(o), Some(n)) => {
                let mut names: Vec<&String> = o.keys().chain(n.keys()).collect();
                names.sort();
                names.dedup();
                let changed = names
                    .into_iter()
                    .filter(|k| o.get(*k) != n.get(*k))
                    .cloned()
                    .collect();
                r.push(DirtyReason::Input {
                    id: id.to_string(),
                    artefacts: changed,
                })
            }
            (None, _) => r.push(DirtyReason::InputAdded { id: id.to_string() }),
            (_, None) => r.push(DirtyReason::InputRemoved { id: id.to_string() }),
        });
        diff_maps(&old.code, &self.code, |module, _, _| {
            r.push(DirtyReason::Code {
                module: module.to_string(),
            })
        });
        diff_maps(&old.data, &self.data, |path, _, _| {
            r.push(DirtyReason::Data {
                path: path.to_string(),
            })
        });
        r
    }
}

fn diff_maps<V: PartialEq>(
    old: &BTreeMap<String, V>,
    new: &BTreeMap<String, V>,
    mut f: impl FnMut(&str, Option<&V>, Option<&V>),
) {
    let mut keys: Vec<&String> = old.keys().chain(new.keys()).collect();
    keys.sort();
    keys.dedup();
    for k in keys {
        let (o, n) = (old.get(k), new.get(k));
        if o != n {
            f(k, o, n);
        }
    }
}

/// Why an instance must be recomputed (cargo's "dirty reason").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum DirtyReason {
    /// Never built (no earlier run recorded this instance).
    NeverBuilt,
    /// Built before, but its artefacts are no longer in the store.
    NotInStore,
    /// A stored artefact no longer matches its manifest.
    Corrupt { problems: Vec<String> },
    /// The engine format changed.
    Engine { old: u32, new: u32 },
    /// The stage kind changed.
    Kind { old: String, new: String },
    /// A parameter changed (or was added/removed: `None`).
    Param {
        path: String,
        old: Option<Value>,
        new: Option<Value>,
    },
    /// The seed changed.
    Seed { old: Option<u64>, new: Option<u64> },
    /// An input's content changed.
    Input { id: String, artefacts: Vec<String> },
    /// A new input.
    InputAdded { id: String },
    /// An input dropped.
    InputRemoved { id: String },
    /// The code of a module of the stage's import closure changed (or the module entered or
    /// left the closure).
    Code { module: String },
    /// A data file changed (or was added or removed).
    Data { path: String },
}

fn show(v: &Option<Value>) -> String {
    match v {
        Some(v) => canonical_json(v),
        None => "(absent)".into(),
    }
}

impl fmt::Display for DirtyReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DirtyReason::NeverBuilt => write!(f, "never built"),
            DirtyReason::NotInStore => write!(f, "artefacts not in the store"),
            DirtyReason::Corrupt { problems } => write!(f, "corrupt: {}", problems.join("; ")),
            DirtyReason::Engine { old, new } => write!(f, "engine format {old} → {new}"),
            DirtyReason::Kind { old, new } => write!(f, "stage kind {old} → {new}"),
            DirtyReason::Param { path, old, new } => {
                write!(f, "param {path}: {} → {}", show(old), show(new))
            }
            DirtyReason::Seed { old, new } => write!(f, "seed {old:?} → {new:?}"),
            DirtyReason::Input { id, artefacts } => {
                write!(f, "input {id} changed ({})", artefacts.join(", "))
            }
            DirtyReason::InputAdded { id } => write!(f, "new input {id}"),
            DirtyReason::InputRemoved { id } => write!(f, "input {id} removed"),
            DirtyReason::Code { module } => write!(f, "code of {module} changed"),
            DirtyReason::Data { path } => write!(f, "data file {path} changed"),
        }
    }
}

/// Flatten nested objects into dotted leaves; arrays and scalars are leaves.
pub fn flatten(prefix: &str, v: &Value, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(m) if !m.is_empty() => {
            for (k, x) in m {
                flatten(&format!("{prefix}.{k}"), x, out);
            }
        }
        _ => {
            out.insert(prefix.to_string(), v.clone());
        }
    }
}

/// Canonical JSON text: sorted keys, no whitespace.
pub fn canonical_json(v: &Value) -> String {
    let mut s = String::new();
    write_canonical(v, &mut s);
    s
}

fn write_canonical(v: &Value, out: &mut String) {
    match v {
        Value::Object(m) => {
            let mut keys: Vec<&String> = m.keys().collect();
            keys.sort();
            out.push('{');
            for (i, k) in keys.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&serde_json::to_string(k).expect("string"));
                out.push(':');
                write_canonical(&m[k], out);
            }
            out.push('}');
        }
        Value::Array(a) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_canonical(x, out);
            }
            out.push(']');
        }
        _ => out.push_str(&serde_json::to_string(v).expect("scalar")),
    }
}

/// Hex SHA-256.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex::encode(Sha256::digest(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn parts() -> FingerprintParts {
        let mut params = BTreeMap::new();
        flatten(
            "model",
            &json!({"F0": 150000.0, "rho": 1000.0}),
            &mut params,
        );
        FingerprintParts {
            engine: ENGINE_FORMAT,
            kind: "toy_sweep".into(),
            params,
            seed: Some(1),
            inputs: BTreeMap::new(),
            code: [("model".to_string(), "aa".to_string())].into(),
            data: BTreeMap::new(),
        }
    }

    #[test]
    fn the_hash_ignores_key_order_and_is_stable() {
        let a = canonical_json(&json!({"b": 1, "a": [1.5, {"y": 2, "x": 3}]}));
        assert_eq!(a, r#"{"a":[1.5,{"x":3,"y":2}],"b":1}"#);
        assert_eq!(parts().hash(), parts().hash());
        assert_eq!(parts().hash().len(), 64);
    }

    #[test]
    fn a_changed_constant_is_named_with_old_and_new_values() {
        let old = parts();
        let mut new = parts();
        new.params.insert("model.F0".into(), json!(100000.0));
        assert_ne!(old.hash(), new.hash());
        let r = new.dirty_reasons(&old);
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].to_string(), "param model.F0: 150000.0 → 100000.0");
    }

    #[test]
    fn a_changed_code_group_and_input_are_named() {
        let old = parts();
        let mut new = parts();
        new.code.insert("model".into(), "bb".into());
        new.inputs
            .insert("x".into(), [("a".to_string(), "h".to_string())].into());
        let r: Vec<String> = new
            .dirty_reasons(&old)
            .iter()
            .map(|r| r.to_string())
            .collect();
        assert_eq!(r, vec!["new input x", "code of model changed"]);
    }
}
