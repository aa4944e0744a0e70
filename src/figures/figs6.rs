//! ESM Fig. S6: the Pareto front Π(m) of one mass (`figures.figs6.mass`) in the (U, COT) plane,
//! with its U-optimal (red) and COT-optimal (blue) ends. Choose a mass in the transition region
//! R_T to see the non-convex front the ESM shows.

use super::stage::FigureStage;
use super::stage::{
    fig_err, front_table, nice_linear, single_panel_size, single_panel_spec, Caption, FrontTable,
};
use super::style::{self, LegendPos, LineStyle, Marker, MarkerShape, Panel};
use super::{Figure, FigureError};
use crate::config::ResolvedConfig;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, StageError};
use crate::stages::ids::per_mass_id;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};

/// The front of Fig. S6: `(U [m/s], COT [–])` by ascending U, and its ends.
#[derive(Debug, Clone, PartialEq)]
pub struct S6Data {
    pub m: f64,
    pub front: Vec<(f64, f64)>,
    pub u_opt: Option<(f64, f64)>,
    pub cot_opt: Option<(f64, f64)>,
    /// Whether some member lies above the chord between its neighbours (a non-convex front in
    /// the minimised (−U, COT) sense).
    pub non_convex: bool,
}

/// The series of Fig. S6 (pure); non-finite rows are left out.
pub fn s6_data(f: &FrontTable) -> Result<S6Data, FigureError> {
    let (u, cot) = (f.col("U")?, f.col("COT")?);
    let mut front: Vec<(f64, f64)> = u
        .iter()
        .zip(cot)
        .map(|(&u, &c)| (u, c))
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let pick = |row: Option<usize>| {
        let p = (f.at("U", row), f.at("COT", row));
        (p.0.is_finite() && p.1.is_finite()).then_some(p)
    };
    // Both objectives minimised (−U, COT): a convex front has every member on or below the
    // chord of its neighbours.
    let non_convex = front.windows(3).any(|w| {
        let (a, b, c) = (w[0], w[1], w[2]);
        let t = (b.0 - a.0) / (c.0 - a.0);
        let chord = a.1 + t * (c.1 - a.1);
        c.0 > a.0 && b.1 > chord + 1e-12 * chord.abs()
    });
    Ok(S6Data {
        m: f.m,
        front,
        u_opt: pick(f.u_opt),
        cot_opt: pick(f.cot_opt),
        non_convex,
    })
}

/// The renderer of Fig. S6.
#[derive(Debug, Clone)]
pub struct FigS6 {
    pub data: S6Data,
    pub size: (u32, u32),
}

impl Figure for FigS6 {
    fn name(&self) -> &str {
        "figs6"
    }
    fn size(&self) -> (u32, u32) {
        self.size
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let d = &self.data;
        let x = nice_linear("U [m s^{-1}]", d.front.iter().map(|p| p.0), false)?;
        let y = nice_linear("COT [–]", d.front.iter().map(|p| p.1), false)?;
        let mut p = Panel::new(root, x, y)?;
        p.line(
            &d.front,
            LineStyle::thin(style::REFERENCE, style::Dash::Solid),
            None,
        )?;
        p.markers(
            &d.front,
            Marker {
                size: 7,
                ..Marker::new(MarkerShape::FilledCircle, style::REFERENCE)
            },
            Some(&format!(
                "Π(m), m = {} kg ({} organisms)",
                style::scientific(d.m),
                d.front.len()
            )),
        )?;
        if let Some(c) = d.cot_opt {
            p.markers(
                &[c],
                Marker::new(MarkerShape::OpenCircle, style::COT_OPT),
                Some("COT-optimal"),
            )?;
        }
        if let Some(u) = d.u_opt {
            p.markers(
                &[u],
                Marker::new(MarkerShape::OpenCircle, style::U_OPT),
                Some("U-optimal"),
            )?;
        }
        p.legend(LegendPos::Auto)
    }
}

/// The `figs6` stage.
pub struct FigS6Stage;

impl FigureStage for FigS6Stage {
    type Drawing = FigS6;
    crate::stage_kind!("figs6");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        single_panel_spec(cfg, "figs6").input(per_mass_id("front", cfg.figures.figs6.mass))
    }
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(FigS6, Caption), StageError> {
        let a = inputs
            .of_kind("front")
            .next()
            .ok_or_else(|| StageError::Failed("figs6: no front input".into()))?;
        let data = s6_data(&front_table(a, &[])?).map_err(fig_err)?;
        let caption = Caption {
            name: "figs6".into(),
            title: "Fig. S6: a Pareto front in the (U, COT) plane".into(),
            text: format!(
                "Π(m) of m = {} kg (`figures.figs6.mass`): every organism of the front (grey), \
                 the COT-optimal (blue) and U-optimal (red) ends. This front is {}.",
                style::scientific(data.m),
                if data.non_convex {
                    "non-convex (some organism lies above the chord of its neighbours)"
                } else {
                    "convex"
                }
            ),
            panels: vec!["single panel: COT against U over Π(m)".into()],
            differences: vec![
                "The ESM shows a non-convex front of a mass in R_T; which mass is drawn here is \
                 set in pipeline.yaml (`figures.figs6.mass`)."
                    .into(),
            ],
        };
        let fig = FigS6 {
            data,
            size: single_panel_size(ctx)?,
        };
        Ok((fig, caption))
    }
}
