//! Fig. 2: the optimal organisms against body mass, six log–log panels (a) Re, (b) U, (c) COT,
//! (d) T, (e) h_T/L, (f) μ_max. Also the machinery Fig. S12 shares (same look, other
//! quantities): [`mass_axis_data`] (pure) and the renderer [`MassAxisFigure`].
//!
//! Per panel: the range of Π(m) (min/max over the front) as a yellow band, the COT-optimal
//! (blue) and U-optimal (red) organisms as circles, the transition regions (R_T)_U-opt (red
//! dashed) and (R_T)_COT-opt (blue dashed) as vertical lines at their ends (from
//! `allometry`'s `transitions`), the single-objective C_P^M (cyan) and C_P^T (green) optima of
//! `alternatives[m]` as lines, empirical fish (magenta) and cetaceans (black) as stars and the
//! empirical laws as thin labelled lines; the critical Re on (a). Beside each optimum's circle,
//! a thin whisker in its colour spans its range over the seeds (`front[m]`'s `seed_optima`;
//! [`with_seed_spread`]), the COT-optimal one shifted left, the U-optimal one right.
//!
//! The series are extracted in `data.rs` (pure), drawn in `render.rs`, read from the stage's
//! inputs in `inputs.rs` (shared with Fig. S12); this file holds the panels and the stage.

mod data;
mod inputs;
mod render;
#[cfg(test)]
mod tests;

pub use data::{
    mass_axis_data, with_seed_spread, AlternativeOptima, LawLine, MassAxisData, MassAxisInputs,
    PanelSeries, PanelSpec, SeedRanges, Transition,
};
pub use inputs::{
    all_seed_ranges, alternative_optima, empirical_summary, load_empirical, mass_axis_figure,
    seed_ranges, transitions, with_empirical_data, WHISKER_CAPTION,
};
pub use render::MassAxisFigure;

use super::stage::{figure_spec, Caption, FigureStage};
use crate::config::ResolvedConfig;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, StageError};
use crate::stages::ids::per_mass_inputs;

/// The panels of Fig. 2.
pub const FIG2_PANELS: [PanelSpec; 6] = [
    PanelSpec {
        quantity: "Re",
        label: "Re = UL/ν [–]",
    },
    PanelSpec {
        quantity: "U",
        label: "U [m s^{-1}]",
    },
    PanelSpec {
        quantity: "COT",
        label: "COT [–]",
    },
    PanelSpec {
        quantity: "T",
        label: "T [s]",
    },
    PanelSpec {
        quantity: "hT_total_over_L",
        label: "h_{T}/L [–]",
    },
    PanelSpec {
        quantity: "mu_max",
        label: "μ_{max} [–]",
    },
];

/// The `fig2` stage.
pub struct Fig2;

impl FigureStage for Fig2 {
    type Drawing = MassAxisFigure;
    crate::stage_kind!("fig2");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        let mut s = with_empirical_data(figure_spec(cfg, "fig2"))
            .param(cfg, "stages.allometry.Re_cr")
            .input("allometry");
        s = per_mass_inputs(s, "front", &cfg.masses);
        s = per_mass_inputs(s, "alternatives", &cfg.masses);
        s
    }
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(MassAxisFigure, Caption), StageError> {
        let re_cr: f64 = ctx.param("stages.allometry.Re_cr")?;
        let (fig, drawn) = mass_axis_figure(ctx, inputs, "fig2", &FIG2_PANELS, Some(re_cr))?;
        let caption = Caption {
            name: "fig2".into(),
            title: "Fig. 2: the optimal organisms against body mass".into(),
            text: "Re, U, COT, T, h_T/L and μ_max of the organisms of Π(m) against m. Yellow band: \
                   the range of Π(m) (min to max over the front at each mass); blue circles: \
                   COT-optimal, red circles: U-optimal organisms; red/blue dashed verticals: the \
                   ends of the transition regions (R_T)_U-opt and (R_T)_COT-opt (allometry rule \
                   `below_re_cr`); cyan and green lines: the single-objective C_P^M- and \
                   C_P^T-optimal organisms (CMA-ES, `alternatives`); stars: measured fish \
                   (magenta) and cetaceans (black) from data/; thin lines: the empirical laws \
                   U = 0.50 m^0.27, COT = 0.33 m^-0.24 and, in (d), the tail-beat frequency laws \
                   of Bainbridge 1958 (fish up to 30 cm) and Rohr & Fish 2004 (odontocetes), \
                   which relate f to U/L and are drawn with U = 0.50 m^0.27 and L from \
                   m = 12.62 L^3.11. Dashed grey line in (a): the critical Re. "
                .to_string() + WHISKER_CAPTION,
            panels: vec![
                "(a) Reynolds number Re = UL/ν, with the critical Re = 5·10⁵".into(),
                "(b) swimming speed U [m/s]".into(),
                "(c) cost of transport COT = P/(m g U) [–]".into(),
                "(d) tail-beat period T [s]".into(),
                "(e) total tail amplitude with recoil h_T/L [–]".into(),
                "(f) maximum muscle activation μ_max [–]".into(),
            ],
            differences: vec![
                format!(
                    "Empirical stars: only rows of data/ with a mass (or a length, converted \
                     with m = 12.62 L^3.11) and the value are drawn; a range is drawn at its \
                     geometric mean. They are not the paper's compilation (Videler 1993 and \
                     others could not be sourced). Drawn: {}.",
                    drawn
                ),
                "Few cetacean rows give a mass or length, so there are far fewer black stars \
                 than in the paper."
                    .into(),
                "The optimisation settings (masses, seeds, population, generations) are those \
                 of the profile run; a short profile gives a rougher front than the paper's."
                    .into(),
            ],
        };
        Ok((fig, caption))
    }
}
