//! The study's stage kinds, declared (instances, parameters, inputs, seeds, code groups) so that
//! `swimopt dag` and `swimopt status` work on the real `pipeline.yaml` today. Their `run` is not
//! written yet: it returns [`StageError::NotImplemented`]. Each stage's author replaces its
//! entry here with a registration of the real stage from `src/stages/` or `src/figures/` (a
//! later registration of the same kind replaces this one).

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

fn all_masses(mut s: InstanceSpec, cfg: &ResolvedConfig, kind: &str) -> InstanceSpec {
    for &m in &cfg.masses {
        s = s.input(per_mass_id(kind, m));
    }
    s
}

fn figure(cfg: &ResolvedConfig, kind: &str) -> InstanceSpec {
    InstanceSpec::new(kind, &[])
        .param(cfg, &format!("figures.{kind}"))
        .param(cfg, "figures.out_dir")
        .param(cfg, "figures.width_px")
        .param(cfg, "figures.height_px")
}

fn fig2(cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
    let s = figure(cfg, "fig2").input("allometry");
    vec![all_masses(all_masses(s, cfg, "front"), cfg, "alternatives")]
}

fn figs12(cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
    vec![all_masses(
        figure(cfg, "figs12").input("allometry"),
        cfg,
        "front",
    )]
}

fn fig3(cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
    let mut s = figure(cfg, "fig3");
    for &m in &cfg.figures.fig3.masses {
        s = s.input(per_mass_id("front", m));
    }
    vec![s]
}

fn fig4(cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
    let mut s = figure(cfg, "fig4");
    for &m in &cfg.figures.fig4.masses {
        s = s.input(per_mass_id("front", m));
    }
    vec![s]
}

fn fig5(cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
    vec![figure(cfg, "fig5").input("similarity")]
}

fn figs4(cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
    vec![figure(cfg, "figs4").param(cfg, "model")]
}

fn figs6(cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
    vec![figure(cfg, "figs6").input(per_mass_id("front", cfg.figures.figs6.mass))]
}

fn figs8(cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
    let mut s = figure(cfg, "figs8");
    for &seed in &cfg.seeds {
        s = s.input(sweep_id(cfg.figures.figs8.mass, seed));
    }
    vec![s]
}

fn figs9(cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
    vec![all_masses(
        figure(cfg, "figs9").param(cfg, "model").input("allometry"),
        cfg,
        "front",
    )]
}

/// Register the study's kinds not yet implemented in [`crate::stages`] (declared only).
pub fn register(r: &mut Registry) {
    let table: &[(&'static str, &'static [&'static str], Declare)] = &[
        ("fig2", &["figures/fig2", "figures/style"], fig2),
        ("fig3", &["model", "figures/fig3", "figures/style"], fig3),
        ("fig4", &["model", "figures/fig4", "figures/style"], fig4),
        ("fig5", &["figures/fig5", "figures/style"], fig5),
        ("figs12", &["figures/figs12", "figures/style"], figs12),
        ("figs4", &["model", "figures/figs4", "figures/style"], figs4),
        ("figs6", &["figures/figs6", "figures/style"], figs6),
        ("figs8", &["figures/figs8", "figures/style"], figs8),
        ("figs9", &["model", "figures/figs9", "figures/style"], figs9),
    ];
    for &(kind, deps, declare) in table {
        r.register(Declared {
            kind,
            deps,
            declare,
        });
    }
}
