//! The stage abstraction the scientific stages implement.
//!
//! A [`Stage`] is a *kind* of work (`sweep`, `merge`, `fig2` …). From the study's resolved
//! config (any type `C`) it declares its [`InstanceSpec`]s: the unit of caching and parallelism,
//! each with an id such as `sweep[m=0.1,seed=3]`, the parameters it reads (and only those: they
//! enter its fingerprint), its inputs (other instances' ids) and its seed; the module that
//! implements the kind gives its code fingerprint (its import closure, [`super::code`]). The
//! engine runs an instance by calling [`Stage::run`] with a [`Ctx`] and its loaded [`Inputs`];
//! the stage returns [`Outputs`]: named DataFrames (stored as Parquet), small JSON documents and
//! files to publish outside the store (figures). Stages never touch the store or the clock.

use super::study_config::StudyConfig;
use polars_core::prelude::{DataFrame, PolarsError};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// An instance id, e.g. `sweep[m=0.1,seed=3]`, `allometry`.
pub type InstanceId = String;

/// What one instance of a stage is: declared, not computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InstanceSpec {
    /// The unique id (`kind[key=value,…]`).
    pub id: InstanceId,
    /// The stage kind.
    pub kind: String,
    /// The parameters the instance reads, by dotted path (`model`, `optimiser.population`, or an
    /// instance key such as `m`). They are flattened to leaves in the fingerprint.
    pub params: BTreeMap<String, Value>,
    /// Settings that provably do not change any artefact (sleeps, thread counts). Not in the
    /// fingerprint.
    pub untracked: BTreeMap<String, Value>,
    /// The instances whose artefacts this one reads.
    pub inputs: Vec<InstanceId>,
    /// The seed of the instance's random stream, if it uses one.
    pub seed: Option<u64>,
    /// Data files it reads (e.g. `data/outlines/cod.csv`), relative to the project root: their
    /// content hashes enter the fingerprint; read them with [`Ctx::data_file`].
    #[serde(default)]
    pub data: Vec<String>,
    /// Config paths [`InstanceSpec::param`] did not find: the DAG is not built while any
    /// instance has one (a bug in the stage's declaration, reported as an error, not a panic).
    #[serde(skip)]
    pub missing_params: Vec<String>,
}

impl InstanceSpec {
    /// A spec with id `kind[k1=v1,k2=v2]` (or `kind` when `keys` is empty); the keys also
    /// become parameters.
    pub fn new(kind: &str, keys: &[(&str, String)]) -> Self {
        let id = if keys.is_empty() {
            kind.to_string()
        } else {
            let inner: Vec<String> = keys.iter().map(|(k, v)| format!("{k}={v}")).collect();
            format!("{kind}[{}]", inner.join(","))
        };
        let mut params = BTreeMap::new();
        for (k, v) in keys {
            params.insert(format!("key.{k}"), Value::String(v.clone()));
        }
        Self {
            id,
            kind: kind.to_string(),
            params,
            untracked: BTreeMap::new(),
            inputs: Vec::new(),
            seed: None,
            data: Vec::new(),
            missing_params: Vec::new(),
        }
    }

    /// Read the config value at a dotted `path` into the parameters. A path the config does not
    /// have is recorded in [`InstanceSpec::missing_params`], and building the DAG fails naming it.
    pub fn param(mut self, cfg: &(impl StudyConfig + ?Sized), path: &str) -> Self {
        match cfg.select(path) {
            Some(v) => {
                self.params.insert(path.to_string(), v);
            }
            None => self.missing_params.push(path.to_string()),
        }
        self
    }

    /// An explicit parameter (e.g. the mass `m` as a number).
    pub fn value(mut self, key: &str, v: impl Serialize) -> Self {
        self.params.insert(key.to_string(), to_json(v));
        self
    }

    /// An untracked setting (see [`InstanceSpec::untracked`]).
    pub fn untracked(mut self, key: &str, v: impl Serialize) -> Self {
        self.untracked.insert(key.to_string(), to_json(v));
        self
    }

    /// Declare an input.
    pub fn input(mut self, id: impl Into<InstanceId>) -> Self {
        self.inputs.push(id.into());
        self
    }

    /// Declare a data file (path relative to the project root, `/`-separated).
    pub fn data_file(mut self, rel_path: &str) -> Self {
        self.data.push(rel_path.to_string());
        self
    }

    /// Set the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = Some(seed);
        self
    }
}

fn to_json(v: impl Serialize) -> Value {
    serde_json::to_value(v).expect("a parameter always serialises to JSON")
}

/// The `kind` and `code_module` of a [`Stage`] (or a figure stage) implementation:
/// `swimopt::stage_kind!("sweep");` names the kind and gives the module the macro is invoked in
/// (`module_path!()` at the call site) as its code module.
#[macro_export]
macro_rules! stage_kind {
    ($kind:literal) => {
        fn kind(&self) -> &'static str {
            $kind
        }
        fn code_module(&self) -> &'static str {
            module_path!()
        }
    };
}

/// A stage kind of a study whose resolved config is a `C`. Implementations are stateless;
/// register them in a [`Registry`](super::registry::Registry).
pub trait Stage<C>: Send + Sync {
    /// The kind, as listed in `pipeline:` (e.g. `sweep`).
    fn kind(&self) -> &'static str;
    /// The module that implements the kind: write `module_path!()`. Its import closure is the
    /// stage's code fingerprint ([`CodeFingerprints::closure`](super::code::CodeFingerprints)),
    /// so no dependency list is kept by hand.
    fn code_module(&self) -> &'static str;
    /// The instances for this config. Inputs may name instances of any kind in `pipeline:`.
    fn instances(&self, cfg: &C) -> Vec<InstanceSpec>;
    /// Compute one instance. Must be a pure function of `ctx.spec()` (params, seed) and
    /// `inputs`: no clock, no environment, no files.
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError>;
}

/// A failure of a stage instance.
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    /// Ctrl-C: the instance stopped early and is not stored.
    #[error("cancelled")]
    Cancelled,
    /// A declared parameter is missing or has the wrong shape (a bug in the stage).
    #[error("parameter `{path}`: {message}")]
    Param { path: String, message: String },
    /// An input lacks an artefact.
    #[error("input `{input}` has no artefact `{artefact}`")]
    MissingArtefact { input: String, artefact: String },
    /// An input is not among the instance's inputs.
    #[error("`{0}` is not an input of this instance")]
    UnknownInput(String),
    /// A DataFrame operation failed.
    #[error("polars: {0}")]
    Polars(#[from] PolarsError),
    /// Anything else the stage reports.
    #[error("{0}")]
    Failed(String),
}

/// Progress reported by a running instance, e.g. generation 40 of 500.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Steps done.
    pub step: u64,
    /// Total steps.
    pub total: u64,
    /// What a step is ("generation", "step" …).
    pub unit: &'static str,
}

/// Where progress goes (the engine's display).
pub trait ProgressSink: Send + Sync {
    /// `evaluations` is the instance's running total.
    fn progress(&self, id: &str, p: Progress, evaluations: u64);
}

/// A sink that drops progress (for stage unit tests).
pub struct NoProgress;

impl ProgressSink for NoProgress {
    fn progress(&self, _id: &str, _p: Progress, _evaluations: u64) {}
}

/// A 32-byte seed for a random stream derived from (stream name, seed, key) only, so that a
/// stage's results never depend on scheduling or thread count (STYLE.md principle 8). `key`
/// tells the instances of one seed apart (the swimmer study passes its mass's bits,
/// `m.to_bits()`). Feed it to e.g. `rand_chacha::ChaCha8Rng::from_seed`.
pub fn derived_seed(stream: &str, seed: u64, key: u64) -> [u8; 32] {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    h.update(stream.as_bytes());
    h.update([0u8]);
    h.update(seed.to_le_bytes());
    h.update(key.to_le_bytes());
    h.finalize().into()
}

/// An upstream instance of the lineage of the instance being run (for provenance sidecars).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineageEntry {
    /// Instance id.
    pub id: InstanceId,
    /// Stage kind.
    pub kind: String,
    /// Its fingerprint.
    pub fingerprint: String,
    /// Its parameters.
    pub params: BTreeMap<String, Value>,
    /// Its seed.
    pub seed: Option<u64>,
    /// Its artefacts' content hashes.
    pub artefacts: BTreeMap<String, String>,
    /// The data files it read, with their SHA-256.
    pub data: BTreeMap<String, String>,
}

/// The context of one running instance.
pub struct Ctx<'a> {
    spec: &'a InstanceSpec,
    fingerprint: &'a str,
    lineage: &'a [LineageEntry],
    data: &'a BTreeMap<String, Vec<u8>>,
    sink: &'a dyn ProgressSink,
    cancel: &'a AtomicBool,
    evaluations: AtomicU64,
}

impl<'a> Ctx<'a> {
    /// Built by the engine (and by stage unit tests).
    pub fn new(
        spec: &'a InstanceSpec,
        fingerprint: &'a str,
        lineage: &'a [LineageEntry],
        data: &'a BTreeMap<String, Vec<u8>>,
        sink: &'a dyn ProgressSink,
        cancel: &'a AtomicBool,
    ) -> Self {
        Self {
            spec,
            fingerprint,
            lineage,
            data,
            sink,
            cancel,
            evaluations: AtomicU64::new(0),
        }
    }

    /// The instance being run.
    pub fn spec(&self) -> &InstanceSpec {
        self.spec
    }

    /// The instance's fingerprint (deterministic: a figure may embed it).
    pub fn fingerprint(&self) -> &str {
        self.fingerprint
    }

    /// Every upstream instance (transitively), in topological order.
    pub fn lineage(&self) -> &[LineageEntry] {
        self.lineage
    }

    /// The bytes of a declared data file (verified against the hash in the fingerprint).
    pub fn data_file(&self, rel_path: &str) -> Result<&[u8], StageError> {
        self.data
            .get(rel_path)
            .map(|v| v.as_slice())
            .ok_or_else(|| StageError::Param {
                path: rel_path.to_string(),
                message: "data file not declared in instances()".into(),
            })
    }

    /// A declared parameter, deserialised: `path` is a declared key or lies below one
    /// (`figures.fig3.masses` when `figures.fig3` was declared).
    pub fn param<T: DeserializeOwned>(&self, path: &str) -> Result<T, StageError> {
        let v = self.lookup(path).ok_or_else(|| StageError::Param {
            path: path.to_string(),
            message: "not declared in instances()".into(),
        })?;
        serde_json::from_value(v.clone()).map_err(|e| StageError::Param {
            path: path.to_string(),
            message: e.to_string(),
        })
    }

    fn lookup(&self, path: &str) -> Option<&Value> {
        if let Some(v) = self.spec.params.get(path) {
            return Some(v);
        }
        self.spec.params.iter().find_map(|(k, v)| {
            let rest = path.strip_prefix(k.as_str())?.strip_prefix('.')?;
            rest.split('.').try_fold(v, |v, seg| v.get(seg))
        })
    }

    /// An untracked setting, or `default` when absent.
    pub fn untracked<T: DeserializeOwned>(&self, key: &str, default: T) -> T {
        self.spec
            .untracked
            .get(key)
            .and_then(|v| serde_json::from_value(v.clone()).ok())
            .unwrap_or(default)
    }

    /// The seed (0 when the instance declared none).
    pub fn seed(&self) -> u64 {
        self.spec.seed.unwrap_or(0)
    }

    /// Report progress (shown on stderr; never stored).
    pub fn progress(&self, step: u64, total: u64, unit: &'static str) {
        self.sink.progress(
            &self.spec.id,
            Progress { step, total, unit },
            self.evaluations(),
        );
    }

    /// Count model evaluations (stored in the manifest; shown as evaluations per second).
    pub fn add_evaluations(&self, n: u64) {
        self.evaluations.fetch_add(n, Ordering::Relaxed);
    }

    /// Evaluations counted so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations.load(Ordering::Relaxed)
    }

    /// Has the user pressed Ctrl-C?
    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// `Err(Cancelled)` after Ctrl-C: call it between units of work.
    pub fn check_cancelled(&self) -> Result<(), StageError> {
        if self.is_cancelled() {
            Err(StageError::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// The loaded artefacts of one input instance.
#[derive(Debug, Clone)]
pub struct Artefacts {
    /// The input's spec (its params tell e.g. its mass and seed).
    pub spec: InstanceSpec,
    /// Its fingerprint.
    pub fingerprint: String,
    /// Its DataFrames.
    pub frames: BTreeMap<String, DataFrame>,
    /// Its JSON documents.
    pub json: BTreeMap<String, Value>,
}

impl Artefacts {
    /// A DataFrame artefact.
    pub fn frame(&self, name: &str) -> Result<&DataFrame, StageError> {
        self.frames
            .get(name)
            .ok_or_else(|| StageError::MissingArtefact {
                input: self.spec.id.clone(),
                artefact: name.to_string(),
            })
    }

    /// A JSON artefact.
    pub fn json(&self, name: &str) -> Result<&Value, StageError> {
        self.json
            .get(name)
            .ok_or_else(|| StageError::MissingArtefact {
                input: self.spec.id.clone(),
                artefact: name.to_string(),
            })
    }
}

/// The inputs of an instance, in the order it declared them.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    items: Vec<Artefacts>,
}

impl Inputs {
    /// Built by the engine (and by stage unit tests).
    pub fn new(items: Vec<Artefacts>) -> Self {
        Self { items }
    }

    /// One input by id.
    pub fn get(&self, id: &str) -> Result<&Artefacts, StageError> {
        self.items
            .iter()
            .find(|a| a.spec.id == id)
            .ok_or_else(|| StageError::UnknownInput(id.to_string()))
    }

    /// All inputs, in declaration order.
    pub fn iter(&self) -> impl Iterator<Item = &Artefacts> {
        self.items.iter()
    }

    /// The inputs of one stage kind, in declaration order.
    pub fn of_kind<'s>(&'s self, kind: &'s str) -> impl Iterator<Item = &'s Artefacts> + 's {
        self.items.iter().filter(move |a| a.spec.kind == kind)
    }
}

/// What an instance produces. Names must be plain file-name stems (`[A-Za-z0-9_.-]`).
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    /// DataFrames, stored as `<name>.parquet`.
    pub frames: BTreeMap<String, DataFrame>,
    /// Small JSON documents, stored as `<name>.json` (canonical, sorted keys).
    pub json: BTreeMap<String, Value>,
    /// Files to publish outside the store, by path relative to the project root (e.g.
    /// `figures/fig2.png`). They are stored too (hashed like every artefact), so a fresh
    /// instance republishes a missing or edited file without re-running.
    pub publish: BTreeMap<String, Vec<u8>>,
}

impl Outputs {
    /// Add a DataFrame.
    pub fn frame(mut self, name: &str, df: DataFrame) -> Self {
        self.frames.insert(name.to_string(), df);
        self
    }

    /// Add a JSON document.
    pub fn json(mut self, name: &str, v: Value) -> Self {
        self.json.insert(name.to_string(), v);
        self
    }

    /// Add a file to publish at `rel_path` (relative to the project root).
    pub fn publish(mut self, rel_path: &str, bytes: Vec<u8>) -> Self {
        self.publish.insert(rel_path.to_string(), bytes);
        self
    }
}
