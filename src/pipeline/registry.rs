//! What a study hands the engine: its stage kinds and the work it does after each run, over a
//! resolved configuration the engine sees only through [`StudyConfig`]
//! ([`super::study_config`]). The engine knows no
//! study; a composition root outside `pipeline/` builds the registry (for the swimmer study,
//! `crate::study`).

use super::record::RunRecord;
use super::stage::Stage;
use super::store::Store;
pub use super::study_config::StudyConfig;
use std::path::Path;

/// Work a study does after every run, outside the store: files that carry run-specific facts
/// (run id, commit, timings) and so cannot be stage artefacts, such as the provenance sidecars
/// of published figures. A failure is reported as a warning; the run's results stand.
pub trait RunObserver: Send + Sync {
    /// What the observer writes (for the warning).
    fn name(&self) -> &'static str;
    /// Called once the run's instances are done and before its record is written.
    fn after_run(
        &self,
        store: &Store,
        record: &RunRecord,
        project_root: &Path,
    ) -> Result<(), String>;
}

/// A [`RunObserver`] that is a name and a function, which is what most observers are.
pub struct AfterRun {
    /// What it writes (for the warning).
    pub name: &'static str,
    /// The work, called like [`RunObserver::after_run`].
    pub write: fn(&Store, &RunRecord, &Path) -> Result<(), String>,
}

impl RunObserver for AfterRun {
    fn name(&self) -> &'static str {
        self.name
    }
    fn after_run(
        &self,
        store: &Store,
        record: &RunRecord,
        project_root: &Path,
    ) -> Result<(), String> {
        (self.write)(store, record, project_root)
    }
}

/// The stage kinds and run observers of a study over its config type `C`.
pub struct Registry<C> {
    stages: Vec<Box<dyn Stage<C>>>,
    observers: Vec<Box<dyn RunObserver>>,
}

impl<C> Default for Registry<C> {
    fn default() -> Self {
        Self {
            stages: Vec::new(),
            observers: Vec::new(),
        }
    }
}

impl<C> Registry<C> {
    /// An empty registry.
    pub fn empty() -> Self {
        Self::default()
    }

    /// Add a kind (a later registration of the same kind replaces the earlier one).
    pub fn register(&mut self, stage: impl Stage<C> + 'static) {
        self.stages.retain(|s| s.kind() != stage.kind());
        self.stages.push(Box::new(stage));
    }

    /// Add an observer of every run.
    pub fn observe(&mut self, observer: impl RunObserver + 'static) {
        self.observers.push(Box::new(observer));
    }

    /// A kind by name.
    pub fn get(&self, kind: &str) -> Option<&dyn Stage<C>> {
        self.stages
            .iter()
            .find(|s| s.kind() == kind)
            .map(|s| s.as_ref())
    }

    /// The registered kind names.
    pub fn kinds(&self) -> Vec<&'static str> {
        self.stages.iter().map(|s| s.kind()).collect()
    }

    /// The run observers, in registration order.
    pub fn observers(&self) -> impl Iterator<Item = &dyn RunObserver> {
        self.observers.iter().map(|o| o.as_ref())
    }
}
