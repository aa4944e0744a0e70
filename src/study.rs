//! The composition root of the swimmer study: its stage kinds (`crate::stages`, the figures,
//! the engine demonstration's toy stages) and run observers registered into the engine's
//! [`Registry`], and [`open`], which loads `pipeline.yaml` into a [`Session`]. The engine
//! (`crate::pipeline`) knows nothing of what is registered here.

use crate::config::{self, ConfigError, ResolvedConfig};
use crate::pipeline::code::CodeFingerprints;
use crate::pipeline::registry::Registry;
use crate::pipeline::session::{PipelineError, Session};
use std::path::Path;

/// Every stage kind and run observer of the study. Registration lives here, not in the
/// stages' or figures' own modules, so that no stage's import closure (its code fingerprint)
/// holds the other kinds.
pub fn registry() -> Registry<ResolvedConfig> {
    use crate::figures::stage::FigureKind;
    use crate::figures::{
        fig2, fig3, fig4, fig5, figs12, figs4, figs6, figs8, figs9, figs_convergence, report,
    };
    use crate::stages::{
        allometry, alternatives, convergence, front, merge, nsga2, sensitivity, similarity, sweep,
        toy,
    };
    let mut r = Registry::empty();
    r.register(sweep::Sweep);
    r.register(merge::Merge);
    r.register(front::Front);
    r.register(alternatives::Alternatives);
    r.register(nsga2::Nsga2Run);
    r.register(sensitivity::Sensitivity);
    r.register(allometry::Allometry);
    r.register(similarity::Similarity);
    r.register(report::Report);
    r.register(convergence::ConvergenceRun);
    r.register(convergence::Convergence);
    r.register(FigureKind(fig2::Fig2));
    r.register(FigureKind(figs12::FigS12));
    r.register(FigureKind(fig3::Fig3Stage));
    r.register(FigureKind(fig4::Fig4Stage));
    r.register(FigureKind(fig5::Fig5Stage));
    r.register(FigureKind(figs4::FigS4Stage));
    r.register(FigureKind(figs6::FigS6Stage));
    r.register(FigureKind(figs8::FigS8Stage));
    r.register(FigureKind(figs9::FigS9Stage));
    r.register(FigureKind(figs_convergence::FigConvergenceStage));
    r.register(crate::figures::readme::FiguresReadme);
    r.observe(crate::figures::sidecar::SIDECARS_OBSERVER);
    r.observe(crate::figures::html::INDEX_HTML_OBSERVER);
    // The engine demonstration's stages (the test suite's toy pipelines).
    r.register(toy::ToySweep);
    r.register(toy::ToyMerge);
    r.register(toy::ToySummary);
    r.register(toy::fig::ToyFig);
    r
}

/// Where a session's files are.
pub struct SessionOptions<'a> {
    /// The config file.
    pub config: &'a Path,
    /// The store directory (`<project root>/.swimopt` when `None`).
    pub store: Option<&'a Path>,
    /// The profile.
    pub profile: Option<&'a str>,
    /// Code fingerprints (normally [`CodeFingerprints::builtin`]).
    pub code: CodeFingerprints,
}

/// An error opening the study.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// The config is invalid (a usage error).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The DAG cannot be built (a usage error) or the store failed.
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
}

/// Load the config (with its profile) and build the study's DAG over the store.
pub fn open(o: SessionOptions) -> Result<Session<ResolvedConfig>, OpenError> {
    let registry = registry();
    let cfg = config::load(o.config, o.profile, &registry.kinds())?;
    Ok(Session::new(cfg, registry, o.config, o.store, o.code)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::code::{crate_relative, ABSENT};

    #[test]
    fn every_stage_names_its_own_module_for_its_code_fingerprint() {
        let r = registry();
        let code = CodeFingerprints::builtin();
        for kind in r.kinds() {
            let module = r.get(kind).unwrap().code_module();
            assert_ne!(code.get(crate_relative(module)), ABSENT, "{kind}: {module}");
            assert!(
                module.starts_with("swimopt::stages::") || module.starts_with("swimopt::figures::"),
                "{kind}: {module}"
            );
        }
        let module = |k: &str| r.get(k).unwrap().code_module();
        assert_eq!(module("sweep"), "swimopt::stages::sweep");
        assert_eq!(module("fig2"), "swimopt::figures::fig2");
        assert_eq!(module("toy_fig"), "swimopt::stages::toy::fig");
    }
}
