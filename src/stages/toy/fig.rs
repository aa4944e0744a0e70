//! `toy_fig`: the engine demonstration's "figure" (see [`super`]).

use crate::config::ResolvedConfig;
use crate::pipeline::frame::f64s;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use polars_core::prelude::*;
use serde_json::json;

/// `toy_fig`: a tiny SVG "figure" of the summary, published to `<figures.out_dir>/toy_fig.svg`
/// with the provenance contract's `<metadata><swimopt:provenance fingerprint=…>` element.
pub struct ToyFig;

impl Stage<ResolvedConfig> for ToyFig {
    crate::stage_kind!("toy_fig");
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
