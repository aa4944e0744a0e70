//! The registry of stage kinds. The real study's stages register here as they are written
//! (`src/stages/`, `src/figures/`); until then [`super::study`] declares their DAG shape.

use super::stage::Stage;

/// The stage kinds the engine knows.
pub struct Registry {
    stages: Vec<Box<dyn Stage>>,
}

impl Registry {
    /// An empty registry.
    pub fn empty() -> Self {
        Self { stages: Vec::new() }
    }

    /// Every stage kind of this build: the study's and the engine's toy stages.
    pub fn standard() -> Self {
        let mut r = Self::empty();
        super::study::register(&mut r);
        crate::stages::register(&mut r);
        crate::figures::register(&mut r);
        super::toy::register(&mut r);
        r
    }

    /// Add a kind (a later registration of the same kind replaces the earlier one).
    pub fn register(&mut self, stage: impl Stage + 'static) {
        self.stages.retain(|s| s.kind() != stage.kind());
        self.stages.push(Box::new(stage));
    }

    /// A kind by name.
    pub fn get(&self, kind: &str) -> Option<&dyn Stage> {
        self.stages
            .iter()
            .find(|s| s.kind() == kind)
            .map(|s| s.as_ref())
    }

    /// The registered kind names.
    pub fn kinds(&self) -> Vec<&'static str> {
        self.stages.iter().map(|s| s.kind()).collect()
    }
}
