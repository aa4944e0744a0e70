//! ESM Fig. S12: further properties of the optimal organisms against body mass, six log–log
//! panels (a) U/L, (b) λ_S/L, (c) max v_r, (d) L, (e) D/L, (f) B/L, drawn like Fig. 2 (the
//! series and the renderer are [`super::fig2`]'s).

use super::fig2::{
    mass_axis_figure, with_empirical_data, MassAxisFigure, PanelSpec, WHISKER_CAPTION,
};
use super::stage::FigureStage;
use super::stage::{figure_spec, Caption};
use crate::config::ResolvedConfig;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, StageError};
use crate::stages::ids::per_mass_inputs;

/// The panels of Fig. S12.
pub const FIGS12_PANELS: [PanelSpec; 6] = [
    PanelSpec {
        quantity: "U_over_L",
        label: "U/L [s^{-1}]",
    },
    PanelSpec {
        quantity: "stride_over_L",
        label: "λ_{S}/L [–]",
    },
    PanelSpec {
        quantity: "vr_max",
        label: "max |v_{r}| [–]",
    },
    PanelSpec {
        quantity: "L",
        label: "L [m]",
    },
    PanelSpec {
        quantity: "D_over_L",
        label: "D/L [–]",
    },
    PanelSpec {
        quantity: "B_over_L",
        label: "B/L [–]",
    },
];

/// The `figs12` stage.
pub struct FigS12;

impl FigureStage for FigS12 {
    type Drawing = MassAxisFigure;
    crate::stage_kind!("figs12");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        let mut s = with_empirical_data(figure_spec(cfg, "figs12")).input("allometry");
        s = per_mass_inputs(s, "front", &cfg.masses);
        s
    }
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(MassAxisFigure, Caption), StageError> {
        let (fig, drawn) = mass_axis_figure(ctx, inputs, "figs12", &FIGS12_PANELS, None)?;
        let caption = Caption {
            name: "figs12".into(),
            title: "Fig. S12: further properties of the optimal organisms against mass".into(),
            text: "U/L, stride length λ_S/L, max |v_r|, L, D/L and B/L of Π(m) against m, drawn \
                   as Fig. 2 (band: range of Π(m); blue/red circles: COT-/U-optimal; dashed: \
                   ends of R_T; stars: data/ fish and cetaceans; thin line in (d): the \
                   empirical length law L = 0.443 m^0.321). "
                .to_string()
                + WHISKER_CAPTION,
            panels: vec![
                "(a) relative speed U/L [1/s]".into(),
                "(b) stride length over body length λ_S/L = UT/L [–]".into(),
                "(c) maximum relative muscle contraction velocity max |v_r| [–]".into(),
                "(d) body length L [m]".into(),
                "(e) tail height D/L [–]".into(),
                "(f) width parameter B/L [–]".into(),
            ],
            differences: vec![
                format!(
                    "Empirical stars as in Fig. 2 (rows of data/ with a mass or a length): {}.",
                    drawn
                ),
                "No C_P^M/C_P^T lines here (the paper's Fig. S12 has none either).".into(),
            ],
        };
        Ok((fig, caption))
    }
}
