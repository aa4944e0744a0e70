//! `report`: the reproduction report (issues 8, 22). Every claim of the paper's §4, §5,
//! Appendix A and ESM that the run can speak to, checked against the run's artefacts by a small
//! pure function with a stated rule ([`checks`]); the stage loads the artefacts into a
//! [`checks::Study`] ([`load`]), runs the checks and writes `figures/REPORT.md` and
//! `figures/report.json` ([`render`]; published under `figures.out_dir`; also stored as the
//! `claims` frame and `report` JSON).
//!
//! Inputs: `allometry` (transition regions, fits, empirical-law comparison), `similarity`
//! (best matches), every `front[m]` (Π, the seeds' own optima), every `alternatives[m]` (the
//! CMA-ES optima and check), every `sweep[m, seed]` (final populations, logs, population
//! samples), the `nsga2[m]` and `sensitivity[m]` instances, each only when its kind is in
//! `pipeline:`; and the data files: the outlines of `data/outlines/`, the measured periods and
//! speeds of `data/` (sources in `data/SOURCES.md`).

pub mod checks;
pub mod load;
pub mod render;

pub use render::{claims_frame, render_markdown, report_json, summary, NOT_CHECKED};

use crate::config::schema::Bounds;
use crate::config::ResolvedConfig;
use crate::figures::empirical::{CATSHARK, LITERATURE};
use crate::model::ModelConstants;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::common::fail;
use crate::stages::ids::{per_mass_id, per_mass_inputs, sweep_id};
use crate::stages::outlines::{outline_path, OUTLINES};

/// Sample points of the outlines for S and the shape fits.
pub const SAMPLES: usize = 200;

/// The report stage.
pub struct Report;

impl Stage<ResolvedConfig> for Report {
    crate::stage_kind!("report");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let has = |k: &str| cfg.pipeline.iter().any(|p| p == k);
        let mut s = InstanceSpec::new("report", &[])
            .param(cfg, "model")
            .param(cfg, "bounds")
            .param(cfg, "stages.allometry.rt_margin")
            .param(cfg, "figures.out_dir")
            .value("samples", SAMPLES);
        for stem in OUTLINES {
            s = s.data_file(&outline_path(stem));
        }
        for path in [CATSHARK, LITERATURE] {
            s = s.data_file(path);
        }
        for kind in ["allometry", "similarity"] {
            if has(kind) {
                s = s.input(kind);
            }
        }
        for &m in &cfg.masses {
            for kind in ["front", "alternatives"] {
                if has(kind) {
                    s = s.input(per_mass_id(kind, m));
                }
            }
            if has("sweep") {
                for &seed in &cfg.seeds {
                    s = s.input(sweep_id(m, seed));
                }
            }
        }
        for (kind, masses) in [
            ("nsga2", &cfg.stages.nsga2.masses),
            ("sensitivity", &cfg.stages.sensitivity.masses),
        ] {
            if has(kind) {
                s = per_mass_inputs(s, kind, masses);
            }
        }
        vec![s]
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let out_dir: String = ctx.param("figures.out_dir")?;
        let mut env = load::Env {
            bounds: ctx.param::<Bounds>("bounds")?,
            constants: ctx.param::<ModelConstants>("model")?,
            rt_margin: ctx.param("stages.allometry.rt_margin")?,
            outlines: Vec::new(),
            data: Vec::new(),
            samples: SAMPLES,
        };
        let paths: Vec<(&str, String)> = OUTLINES.iter().map(|&s| (s, outline_path(s))).collect();
        for (stem, path) in &paths {
            env.outlines.push((stem, ctx.data_file(path)?));
        }
        for path in [CATSHARK, LITERATURE] {
            env.data.push((path, ctx.data_file(path)?));
        }
        let study = load::load(inputs, &env)?;
        let claims = checks::all(&study);
        let doc = report_json(&study, &claims, ctx.fingerprint());
        let md = render_markdown(&study, &claims, ctx.fingerprint());
        let mut json_bytes = serde_json::to_vec_pretty(&doc).map_err(fail)?;
        json_bytes.push(b'\n');
        Ok(Outputs::default()
            .frame("claims", claims_frame(&claims)?)
            .json("report", doc)
            .publish(&format!("{out_dir}/REPORT.md"), md.into_bytes())
            .publish(&format!("{out_dir}/report.json"), json_bytes))
    }
}
