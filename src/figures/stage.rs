//! What every figure stage shares: its instance declaration, reading optimal organisms from
//! `front[m]` artefacts, and rendering + publishing with the embedded provenance (provenance
//! contract, part 1) and a caption for the generated `figures/README.md`.
//!
//! A figure instance's artefacts: the published `<out_dir>/<name>.png` and `.svg`, the JSON
//! `provenance` (exactly what the images embed, read back by the executor for the sidecar,
//! `pipeline::sidecar`) and the JSON `caption` (read by `figures_readme`).

use super::output::{render_png, render_svg, ProvenanceStamp};
use super::{Figure, FigureError};
use crate::config::ResolvedConfig;
use crate::pipeline::code::CodeFingerprints;
use crate::pipeline::fingerprint::sha256_hex;
use crate::pipeline::frame::{bools, f64s};
use crate::pipeline::stage::{Artefacts, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::collections::BTreeMap;

/// A figure's caption, as the generated `figures/README.md` lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Caption {
    /// File stem (`fig2`).
    pub name: String,
    /// Short title (`Fig. 2: optimal organisms against mass`).
    pub title: String,
    /// The caption.
    pub text: String,
    /// What each panel shows, in panel order.
    pub panels: Vec<String>,
    /// Where our data or method differ from the paper's.
    pub differences: Vec<String>,
}

/// A figure error as a stage error.
pub fn fig_err(e: FigureError) -> StageError {
    StageError::Failed(e.to_string())
}

/// The spec shared by every figure kind: its own settings and the output directory.
pub fn figure_spec(cfg: &ResolvedConfig, kind: &str) -> InstanceSpec {
    InstanceSpec::new(kind, &[])
        .param(cfg, &format!("figures.{kind}"))
        .param(cfg, "figures.out_dir")
}

/// One combined hash of the import closure of the figure's module `module` (its
/// `module_path!()`; module=hash lines, sorted): the `code_fingerprint` of the provenance. Only
/// what the figure's code reaches enters, so the image bytes do not change when unrelated code
/// does.
pub fn code_fingerprint(module: &str) -> String {
    let text: String = CodeFingerprints::builtin()
        .closure(module)
        .iter()
        .map(|(m, h)| format!("{m}={h}\n"))
        .collect();
    sha256_hex(text.as_bytes())
}

/// The provenance a figure embeds (deterministic: nothing run-specific).
pub fn provenance(ctx: &Ctx, module: &str) -> Value {
    let data: BTreeMap<String, String> = ctx
        .spec()
        .data
        .iter()
        .map(|rel| {
            let h = ctx
                .data_file(rel)
                .map(sha256_hex)
                .unwrap_or_else(|_| "missing".into());
            (rel.clone(), h)
        })
        .collect();
    json!({
        "instance": ctx.spec().id,
        "fingerprint": ctx.fingerprint(),
        "swimopt_version": env!("CARGO_PKG_VERSION"),
        "code_fingerprint": code_fingerprint(module),
        "params": ctx.spec().params,
        "data": data,
        "lineage": ctx.lineage(),
    })
}

/// Render `fig` to PNG and SVG with the provenance and publish both under `out_dir`, with the
/// `provenance` and `caption` JSON artefacts.
pub fn publish<F: Figure>(
    ctx: &Ctx,
    module: &str,
    fig: &F,
    caption: &Caption,
) -> Result<Outputs, StageError> {
    let out_dir: String = ctx.param("figures.out_dir")?;
    let prov = provenance(ctx, module);
    let stamp = ProvenanceStamp::from_value(&prov).map_err(fig_err)?;
    let png = render_png(fig, &stamp).map_err(fig_err)?;
    let svg = render_svg(fig, &stamp).map_err(fig_err)?;
    let name = fig.name();
    let caption = serde_json::to_value(caption).map_err(|e| StageError::Failed(e.to_string()))?;
    Ok(Outputs::default()
        .json("provenance", prov)
        .json("caption", caption)
        .publish(&format!("{out_dir}/{name}.png"), png)
        .publish(&format!("{out_dir}/{name}.svg"), svg.into_bytes()))
}

/// A figure of the paper as a pipeline stage: one instance, drawn from its inputs, published
/// with its provenance and caption by [`FigureKind`] (every figure shares that part).
pub trait FigureStage: Send + Sync {
    /// What is drawn.
    type Drawing: Figure;
    /// The stage kind (`fig2`), as listed in `pipeline:`.
    fn kind(&self) -> &'static str;
    /// The implementing module: write `module_path!()` (its import closure is the figure's code
    /// fingerprint).
    fn code_module(&self) -> &'static str;
    /// The figure's one instance (start from [`figure_spec`] or [`single_panel_spec`]).
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec;
    /// The drawing and its caption, from the declared parameters and the inputs.
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(Self::Drawing, Caption), StageError>;
}

/// The pipeline stage of a [`FigureStage`].
pub struct FigureKind<F>(pub F);

impl<F: FigureStage> Stage<ResolvedConfig> for FigureKind<F> {
    fn kind(&self) -> &'static str {
        self.0.kind()
    }
    fn code_module(&self) -> &'static str {
        self.0.code_module()
    }
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        vec![self.0.declare(cfg)]
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let (drawing, caption) = self.0.draw(ctx, inputs)?;
        publish(ctx, self.0.code_module(), &drawing, &caption)
    }
}

/// Π(m) of one `front[m]` instance, as columns by name.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontTable {
    /// Body mass \[kg\].
    pub m: f64,
    /// Columns read, by C20 name.
    pub columns: BTreeMap<String, Vec<f64>>,
    /// Row of the U-optimal organism (argmax U), if Π is not empty.
    pub u_opt: Option<usize>,
    /// Row of the COT-optimal organism (argmin COT).
    pub cot_opt: Option<usize>,
}

impl FrontTable {
    /// Rows of Π(m).
    pub fn len(&self) -> usize {
        self.columns.values().next().map_or(0, Vec::len)
    }

    /// Whether Π(m) is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A column read by [`front_table`].
    pub fn col(&self, name: &str) -> Result<&[f64], FigureError> {
        self.columns.get(name).map(Vec::as_slice).ok_or_else(|| {
            FigureError::InvalidInput(format!("front[m={}]: no column `{name}`", self.m))
        })
    }

    /// `name` at a row.
    pub fn at(&self, name: &str, row: Option<usize>) -> f64 {
        row.and_then(|r| self.columns.get(name).and_then(|c| c.get(r)).copied())
            .unwrap_or(f64::NAN)
    }
}

/// The spec of a figure drawn from Π(m) at its own masses `figures.<kind>.masses`: [`figure_spec`]
/// with `front[m]` of each as inputs.
pub fn per_mass_figure_spec(cfg: &ResolvedConfig, kind: &str, masses: &[f64]) -> InstanceSpec {
    crate::stages::ids::per_mass_inputs(figure_spec(cfg, kind), "front", masses)
}

/// The masses `figures.<kind>.masses` of a [`per_mass_figure_spec`] figure and its Π tables
/// with `columns`, in mass order.
pub fn per_mass_fronts(
    ctx: &Ctx,
    inputs: &Inputs,
    kind: &str,
    columns: &[&str],
) -> Result<(Vec<f64>, Vec<FrontTable>), StageError> {
    let masses: Vec<f64> = ctx.param(&format!("figures.{kind}.masses"))?;
    let fronts = front_tables(inputs.of_kind("front"), columns)?;
    Ok((masses, fronts))
}

/// The panel captions of a figure with one panel (or row) per mass: `(a) m = 10⁻² kg`, ….
pub fn mass_panels(masses: &[f64]) -> Vec<String> {
    masses
        .iter()
        .enumerate()
        .map(|(i, &m)| {
            format!(
                "{} m = {} kg",
                super::style::tag(i),
                super::style::scientific(m)
            )
        })
        .collect()
}

/// Read `columns` (and `U`, `COT`, `u_opt`, `cot_opt`) of a `front[m]` instance's `front`.
pub fn front_table(a: &Artefacts, columns: &[&str]) -> Result<FrontTable, StageError> {
    let m = crate::stages::ids::input_mass(a)?;
    let df = a.frame("front")?;
    let mut cols = BTreeMap::new();
    for &c in columns.iter().chain(&["U", "COT"]) {
        cols.insert(c.to_string(), f64s(df, c)?);
    }
    let first = |flags: Vec<bool>| flags.iter().position(|&b| b);
    Ok(FrontTable {
        m,
        columns: cols,
        u_opt: first(bools(df, "u_opt")?),
        cot_opt: first(bools(df, "cot_opt")?),
    })
}

/// The Π table of mass `m` among `fronts` (masses compared as their labels); `figure` names the
/// figure in the error.
pub fn front_at<'f>(
    fronts: &'f [FrontTable],
    m: f64,
    figure: &str,
) -> Result<&'f FrontTable, FigureError> {
    fronts
        .iter()
        .find(|f| crate::config::mass_label(f.m) == crate::config::mass_label(m))
        .ok_or_else(|| FigureError::InvalidInput(format!("{figure}: no front for m = {m}")))
}

/// The `front[m]` inputs, in mass order.
pub fn front_tables<'a>(
    inputs: impl Iterator<Item = &'a Artefacts>,
    columns: &[&str],
) -> Result<Vec<FrontTable>, StageError> {
    let mut v: Vec<FrontTable> = inputs
        .map(|a| front_table(a, columns))
        .collect::<Result<_, _>>()?;
    v.sort_by(|a, b| a.m.total_cmp(&b.m));
    Ok(v)
}

pub use crate::pipeline::frame::strs;

/// The canvas of a single-panel figure: `figures.width_px` × `figures.height_px` (declare both
/// with [`single_panel_spec`]); at least 2000 px wide (print quality) and 1200 px high (the
/// fixed-size text must fit).
pub fn single_panel_size(ctx: &Ctx) -> Result<(u32, u32), StageError> {
    let w: u32 = ctx.param("figures.width_px")?;
    let h: u32 = ctx.param("figures.height_px")?;
    if w < 2000 || h < 1200 {
        return Err(StageError::Param {
            path: "figures.width_px".into(),
            message: format!("{w} × {h} px: a single-panel figure needs at least 2000 × 1200 px"),
        });
    }
    Ok((w, h))
}

/// [`figure_spec`] plus the canvas size of a single-panel figure.
pub fn single_panel_spec(cfg: &ResolvedConfig, kind: &str) -> InstanceSpec {
    figure_spec(cfg, kind)
        .param(cfg, "figures.width_px")
        .param(cfg, "figures.height_px")
}

/// A linear axis covering `values` (finite ones) with a little margin and a round tick step
/// (1, 2 or 5 × 10ᵏ, 4 to 10 ticks); `symmetric` centres it on 0.
pub fn nice_linear(
    label: &str,
    values: impl IntoIterator<Item = f64>,
    symmetric: bool,
) -> Result<super::style::Axis, FigureError> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if symmetric {
        let a = lo.abs().max(hi.abs());
        (lo, hi) = (-a, a);
    }
    if hi - lo < 1e-12 * hi.abs().max(1.0) {
        let pad = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        (lo, hi) = (lo - pad, hi + pad);
    }
    let span = hi - lo;
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|k| k * mag)
        .find(|s| span / s <= 8.0)
        .unwrap_or(10.0 * mag);
    let lo = (lo / step).floor() * step;
    let hi = (hi / step).ceil() * step;
    super::style::Axis::linear(label, lo, hi, step)
}
