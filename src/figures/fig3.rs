//! Fig. 3: the motion envelopes r(x) of the U-optimal (red) and COT-optimal (blue) organisms
//! for the masses of `figures.fig3.masses`, one panel per mass, drawn as ±r(x)/L (the lateral
//! excursion of the body's imposed motion over a period).
//!
//! r(x) is the parametrised envelope of S.2, `r(s) = ĥ_T Σ R_n T_n(2s − 1)` with s = x/L and
//! R2 = 1 − R0 − R1 (MODEL.md C2, C3), from the organism's `hT_param_over_L`, `R0`, `R1`.

use super::stage::FigureStage;
use super::stage::{
    fig_err, front_at, mass_panels, nice_linear, per_mass_figure_spec, per_mass_fronts, Caption,
    FrontTable,
};
use super::style::{self, legend_strip, legend_strip_height, panel_grid, Axis, LineStyle, Panel};
use super::{Figure, FigureError};
use crate::config::ResolvedConfig;
use crate::model::motion::{envelope, envelope_coefficients};
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, StageError};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};

/// Points of an envelope line.
const SAMPLES: usize = 101;

/// The envelopes at one mass: `(x/L, r/L)`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopePanel {
    pub m: f64,
    pub u_opt: Vec<(f64, f64)>,
    pub cot_opt: Vec<(f64, f64)>,
}

/// r(x)/L of the organism at `row` of `f` (empty when the row is missing or not finite).
fn envelope_of(f: &FrontTable, row: Option<usize>) -> Vec<(f64, f64)> {
    let (h, r0, r1) = (
        f.at("hT_param_over_L", row),
        f.at("R0", row),
        f.at("R1", row),
    );
    if !(h.is_finite() && r0.is_finite() && r1.is_finite()) {
        return Vec::new();
    }
    let r = envelope_coefficients(r0, r1);
    (0..SAMPLES)
        .map(|i| {
            let s = i as f64 / (SAMPLES - 1) as f64;
            (s, h * envelope(r, s))
        })
        .collect()
}

/// The envelopes of the optima at each of `masses` (pure). Every mass must have a front.
pub fn fig3_data(fronts: &[FrontTable], masses: &[f64]) -> Result<Vec<EnvelopePanel>, FigureError> {
    masses
        .iter()
        .map(|&m| {
            let f = front_at(fronts, m, "Fig. 3")?;
            Ok(EnvelopePanel {
                m,
                u_opt: envelope_of(f, f.u_opt),
                cot_opt: envelope_of(f, f.cot_opt),
            })
        })
        .collect()
}

/// The renderer of Fig. 3: one panel per mass, two columns, a legend strip on top.
#[derive(Debug, Clone)]
pub struct Fig3 {
    pub panels: Vec<EnvelopePanel>,
}

impl Fig3 {
    fn cols(&self) -> usize {
        self.panels.len().clamp(1, 2)
    }
    fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.cols()).max(1)
    }
}

impl Figure for Fig3 {
    fn name(&self) -> &str {
        "fig3"
    }

    fn size(&self) -> (u32, u32) {
        let (w, h) = style::grid_size(self.rows() as u32, 2);
        (w, h + legend_strip_height(1))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let (strip, grid) = root.split_vertically(legend_strip_height(1));
        let all = self
            .panels
            .iter()
            .flat_map(|p| p.u_opt.iter().chain(&p.cot_opt).map(|q| q.1));
        let y_template = nice_linear("r/L [–]", all, true)?;
        let mut entries = Vec::new();
        for (i, (area, p)) in panel_grid(&grid, self.rows(), 2)
            .iter()
            .zip(&self.panels)
            .enumerate()
        {
            let x = Axis::linear("x/L [–]", 0.0, 1.0, 0.2)?;
            let mut panel = Panel::new(area, x, y_template.clone())?;
            // COT-optimal dashed over U-optimal solid: both stay visible where they coincide.
            for (line, style, label) in [
                (&p.u_opt, LineStyle::solid(style::U_OPT), "U-optimal"),
                (&p.cot_opt, LineStyle::dashed(style::COT_OPT), "COT-optimal"),
            ] {
                let neg: Vec<(f64, f64)> = line.iter().map(|&(x, r)| (x, -r)).collect();
                panel.line(line, style, Some(&format!("±r(x), {label}")))?;
                panel.line(&neg, style, None)?;
            }
            // The mass beside the panel tag, above the plot (inside it hid the envelopes).
            style::draw_rich(
                area,
                (130, 18),
                &format!("m = {} kg", style::scientific(p.m)),
                style::FONT_LEGEND,
                false,
            )?;
            if i == 0 {
                entries = panel.legend_entries().to_vec();
            }
            style::panel_tag(area, i)?;
        }
        legend_strip(&strip, &entries)
    }
}

/// The `fig3` stage.
pub struct Fig3Stage;

impl FigureStage for Fig3Stage {
    type Drawing = Fig3;
    crate::stage_kind!("fig3");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        per_mass_figure_spec(cfg, "fig3", &cfg.figures.fig3.masses)
    }
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(Fig3, Caption), StageError> {
        let (masses, fronts) =
            per_mass_fronts(ctx, inputs, "fig3", &["hT_param_over_L", "R0", "R1"])?;
        let fig = Fig3 {
            panels: fig3_data(&fronts, &masses).map_err(fig_err)?,
        };
        let list: Vec<String> = masses.iter().map(|&m| style::scientific(m)).collect();
        let caption = Caption {
            name: "fig3".into(),
            title: "Fig. 3: motion envelopes of the optimal organisms".into(),
            text: format!(
                "The envelope ±r(x)/L of the imposed lateral motion of the U-optimal (red) and \
                 COT-optimal (blue) organism of Π(m) for m = {} kg (`figures.fig3.masses`).",
                list.join(", ")
            ),
            panels: mass_panels(&masses),
            differences: vec![
                "r(x) is the parametrised envelope (S.2) before the boundary-condition \
                 correction and without recoil; the paper does not say which of these it draws."
                    .into(),
            ],
        };
        Ok((fig, caption))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_have_glyphs() {
        for l in ["r/L [–]", "x/L [–]", "±r(x), U-optimal", "m = 10⁻² kg"] {
            assert_eq!(style::missing_glyphs(l), Vec::<char>::new(), "{l}");
        }
    }
}
