//! The engine's demonstration stages, small enough for the test suite to run in seconds while
//! exercising everything the real study needs: per-(mass, seed) instances with a seeded random
//! stream, a merge over seeds, a summary over masses and a "figure" published outside the store.
//! Select them with `pipeline: [toy_sweep, toy_merge, toy_summary, toy_fig]`.

use super::registry::Registry;
use super::stage::{derived_seed, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::config::{mass_label, ResolvedConfig};
use crate::model::ModelConstants;
use polars::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use std::time::Duration;

/// Register the toy kinds.
pub fn register(r: &mut Registry) {
    r.register(ToySweep);
    r.register(ToyMerge);
    r.register(ToySummary);
    r.register(ToyFig);
}

fn sweep_id(m: f64, seed: u64) -> String {
    InstanceSpec::new(
        "toy_sweep",
        &[("m", mass_label(m)), ("seed", seed.to_string())],
    )
    .id
}

fn merge_id(m: f64) -> String {
    InstanceSpec::new("toy_merge", &[("m", mass_label(m))]).id
}

fn fail(e: impl std::fmt::Display) -> StageError {
    StageError::Failed(e.to_string())
}

fn f64s(df: &DataFrame, col: &str) -> Result<Vec<f64>, StageError> {
    Ok(df.column(col)?.f64()?.into_no_null_iter().collect())
}

/// `toy_sweep[m,seed]`: `toy.rows` random rows, y = x · F0/150 kPa · (1 + |log10 m|), in
/// `toy.steps` steps of `toy.sleep_ms` each.
pub struct ToySweep;

impl Stage for ToySweep {
    fn kind(&self) -> &'static str {
        "toy_sweep"
    }
    fn code_deps(&self) -> &'static [&'static str] {
        &["model", "pipeline/toy"]
    }
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let mut v = Vec::new();
        for &m in &cfg.masses {
            for &seed in &cfg.seeds {
                let fails = cfg
                    .toy
                    .fail_masses
                    .iter()
                    .any(|&f| mass_label(f) == mass_label(m));
                v.push(
                    InstanceSpec::new(
                        "toy_sweep",
                        &[("m", mass_label(m)), ("seed", seed.to_string())],
                    )
                    .value("m", m)
                    .param(cfg, "model")
                    .param(cfg, "toy.rows")
                    .param(cfg, "toy.steps")
                    .untracked("sleep_ms", cfg.toy.sleep_ms)
                    .untracked("fail", fails)
                    .untracked(
                        "panic",
                        cfg.toy
                            .panic_masses
                            .iter()
                            .any(|&f| mass_label(f) == mass_label(m)),
                    )
                    .seed(seed),
                );
            }
        }
        v
    }
    fn run(&self, ctx: &Ctx, _inputs: &Inputs) -> Result<Outputs, StageError> {
        let m: f64 = ctx.param("m")?;
        let model: ModelConstants = ctx.param("model")?;
        let rows: usize = ctx.param("toy.rows")?;
        let steps: u64 = ctx.param("toy.steps")?;
        let sleep: u64 = ctx.untracked("sleep_ms", 0);
        if ctx.untracked("fail", false) {
            return Err(StageError::Failed(format!(
                "toy failure requested for m={}",
                mass_label(m)
            )));
        }
        if ctx.untracked("panic", false) {
            panic!("toy panic requested for m={}", mass_label(m));
        }
        let mut rng = ChaCha8Rng::from_seed(derived_seed("toy_sweep", ctx.seed(), m));
        for s in 1..=steps {
            ctx.check_cancelled()?;
            std::thread::sleep(Duration::from_millis(sleep));
            ctx.add_evaluations((rows as u64).div_ceil(steps));
            ctx.progress(s, steps, "step");
        }
        let x: Vec<f64> = (0..rows).map(|_| rng.random::<f64>()).collect();
        let scale = model.f0 / 150e3 * (1.0 + m.log10().abs());
        let y: Vec<f64> = x.iter().map(|x| x * scale).collect();
        let i: Vec<u32> = (0..rows as u32).collect();
        let df = df!(
            "m" => vec![m; rows],
            "seed" => vec![ctx.seed(); rows],
            "i" => i,
            "x" => x,
            "y" => y,
        )?;
        Ok(Outputs::default().frame("population", df))
    }
}

/// `toy_merge[m]`: the union over seeds of the sweep rows with y > `toy.merge_threshold`.
pub struct ToyMerge;

impl Stage for ToyMerge {
    fn kind(&self) -> &'static str {
        "toy_merge"
    }
    fn code_deps(&self) -> &'static [&'static str] {
        &["pipeline/toy"]
    }
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        cfg.masses
            .iter()
            .map(|&m| {
                let mut s = InstanceSpec::new("toy_merge", &[("m", mass_label(m))])
                    .param(cfg, "toy.merge_threshold");
                for &seed in &cfg.seeds {
                    s = s.input(sweep_id(m, seed));
                }
                s
            })
            .collect()
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let threshold: f64 = ctx.param("toy.merge_threshold")?;
        let mut out: Option<DataFrame> = None;
        for a in inputs.of_kind("toy_sweep") {
            let df = a.frame("population")?;
            let mask = df.column("y")?.f64()?.gt(threshold);
            let kept = df.filter(&mask)?;
            out = Some(match out {
                None => kept,
                Some(acc) => acc.vstack(&kept)?,
            });
        }
        let df = out.ok_or_else(|| fail("toy_merge has no inputs"))?;
        Ok(Outputs::default().frame("population", df))
    }
}

/// `toy_summary`: per mass, the number of merged rows and their mean y.
pub struct ToySummary;

impl Stage for ToySummary {
    fn kind(&self) -> &'static str {
        "toy_summary"
    }
    fn code_deps(&self) -> &'static [&'static str] {
        &["pipeline/toy"]
    }
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let mut s = InstanceSpec::new("toy_summary", &[]);
        for &m in &cfg.masses {
            s = s.input(merge_id(m));
        }
        vec![s]
    }
    fn run(&self, _ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let (mut ms, mut ns, mut means) = (Vec::new(), Vec::new(), Vec::new());
        for a in inputs.of_kind("toy_merge") {
            let df = a.frame("population")?;
            let y = f64s(df, "y")?;
            let m = f64s(df, "m")?.first().copied().unwrap_or(f64::NAN);
            ms.push(m);
            ns.push(y.len() as u64);
            means.push(y.iter().sum::<f64>() / y.len().max(1) as f64);
        }
        let df = df!("m" => ms, "n" => ns, "mean_y" => means)?;
        Ok(Outputs::default().frame("summary", df))
    }
}

/// `toy_fig`: a tiny SVG "figure" of the summary, published to `<figures.out_dir>/toy_fig.svg`
/// with the provenance contract's `<metadata><swimopt:provenance fingerprint=…>` element.
pub struct ToyFig;

impl Stage for ToyFig {
    fn kind(&self) -> &'static str {
        "toy_fig"
    }
    fn code_deps(&self) -> &'static [&'static str] {
        &["pipeline/toy", "figures/style"]
    }
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let mut s = InstanceSpec::new("toy_fig", &[])
            .param(cfg, "figures.toy_fig")
            .param(cfg, "figures.out_dir")
            .input("toy_summary");
        if !cfg.figures.toy_fig.overlay.is_empty() {
            s = s.data_file(&cfg.figures.toy_fig.overlay);
        }
        vec![s]
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let title: String = ctx.param("figures.toy_fig.title")?;
        let scale: f64 = ctx.param("figures.toy_fig.scale")?;
        let out_dir: String = ctx.param("figures.out_dir")?;
        let overlay: String = ctx.param("figures.toy_fig.overlay")?;
        let overlay_lines = if overlay.is_empty() {
            0
        } else {
            ctx.data_file(&overlay)?.split(|&b| b == b'\n').count()
        };
        let df = inputs.get("toy_summary")?.frame("summary")?;
        let ms = f64s(df, "m")?;
        let ys = f64s(df, "mean_y")?;
        // The figure provenance contract (docs/audit.md): instance id, fingerprint and the
        // lineage (no run id or timings, so the bytes stay deterministic).
        let provenance = json!({
            "instance": ctx.spec().id,
            "fingerprint": ctx.fingerprint(),
            "swimopt_version": env!("CARGO_PKG_VERSION"),
            "lineage": ctx.lineage(),
        });
        let esc = |s: &str| {
            s.replace('&', "&amp;")
                .replace('<', "&lt;")
                .replace('>', "&gt;")
                .replace('"', "&quot;")
        };
        let mut svg = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"200\" height=\"100\">\
             <metadata><swimopt:provenance xmlns:swimopt=\"urn:swimopt:provenance\" \
             instance=\"{}\" fingerprint=\"{}\">{}</swimopt:provenance></metadata>\
             <title>{}</title><desc>overlay: {overlay_lines} lines</desc>",
            esc(&ctx.spec().id),
            ctx.fingerprint(),
            esc(&provenance.to_string()),
            esc(&title)
        );
        let ys_scaled: Vec<f64> = ys.iter().map(|y| y * scale).collect();
        for (k, y) in ys_scaled.iter().enumerate() {
            svg.push_str(&format!(
                "<circle cx=\"{}\" cy=\"{:.3}\" r=\"2\"/>",
                10 + 20 * k,
                100.0 - y.clamp(0.0, 100.0)
            ));
        }
        svg.push_str("</svg>\n");
        let series = df!("m" => ms, "y" => ys_scaled)?;
        Ok(Outputs::default()
            .frame("series", series)
            .json("caption", json!({ "title": title }))
            .publish(&format!("{out_dir}/toy_fig.svg"), svg.into_bytes()))
    }
}
