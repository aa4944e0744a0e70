//! ESM Fig. S9: friction coefficient C_f and drag coefficient C_D against Re (ESM eq. S.11,
//! MODEL.md C13), with the optimal organisms.
//!
//! Lines: `C_f(Re)` (laminar `1.33 Re^{−1/2}` below Re_cr, turbulent `0.072 Re^{−1/5}` from
//! Re_cr on; the jump at Re_cr = 5·10⁵ is drawn as a dotted vertical segment and Re_cr marked),
//! and `C_D = C_f (1 + 1.5 D_L^{1.5} + 7 D_L³)` for a few maximum lateral dimensions D_L.
//! Points (optional, supplied by the caller from the pipeline's optimal organisms): C_f as
//! filled and C_D as open circles, U-optimal red, COT-optimal blue.

use super::stage::FigureStage;
use super::stage::{single_panel_spec, Caption};
use super::style::{self, Axis, Dash, LegendPos, LineStyle, Marker, MarkerShape, Panel};
use super::{Figure, FigureError};
use crate::config::ResolvedConfig;
use crate::model::drag::{drag_coefficient, friction_coefficient};
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, StageError};
use crate::stages::ids::per_mass_inputs;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};

/// Which optimum an organism is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Optimum {
    /// Fastest (U-optimal) organism of Π(m).
    U,
    /// Most economical (COT-optimal) organism of Π(m).
    Cot,
}

/// One optimal organism as Fig. S9 shows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrganismPoint {
    pub optimum: Optimum,
    /// Reynolds number `U L/ν`.
    pub re: f64,
    /// Friction coefficient C_f.
    pub c_f: f64,
    /// Drag coefficient C_D.
    pub c_d: f64,
}

/// Inputs of Fig. S9.
#[derive(Debug, Clone, PartialEq)]
pub struct S9Params {
    /// Reynolds-number range of the lines.
    pub re_min: f64,
    pub re_max: f64,
    /// Critical Reynolds number of S.11.
    pub re_cr: f64,
    /// Maximum lateral dimensions D_L of the C_D lines.
    pub dl: Vec<f64>,
    /// Line samples per decade of Re.
    pub per_decade: usize,
}

impl Default for S9Params {
    /// Re = 10² … 10⁹, Re_cr = 5·10⁵ (Appendix A), D_L = 0.1, 0.2, 0.3.
    fn default() -> Self {
        Self {
            re_min: 1e2,
            re_max: 1e9,
            re_cr: 5e5,
            dl: vec![0.1, 0.2, 0.3],
            per_decade: 20,
        }
    }
}

/// A coefficient against Re on both sides of the jump.
#[derive(Debug, Clone, PartialEq)]
pub struct Branches {
    /// `(Re, value)` for Re ≤ Re_cr on the laminar law (the last point is its left limit at
    /// Re_cr).
    pub laminar: Vec<(f64, f64)>,
    /// `(Re, value)` for Re ≥ Re_cr on the turbulent law.
    pub turbulent: Vec<(f64, f64)>,
}

/// Series of Fig. S9.
#[derive(Debug, Clone, PartialEq)]
pub struct S9Data {
    pub params: S9Params,
    /// C_f(Re).
    pub friction: Branches,
    /// `(D_L, C_D(Re))` per D_L.
    pub drag: Vec<(f64, Branches)>,
    /// U-optimal and COT-optimal organisms.
    pub u_opt: Vec<OrganismPoint>,
    pub cot_opt: Vec<OrganismPoint>,
}

fn branches(p: &S9Params, f: impl Fn(f64) -> f64) -> Branches {
    let (lo, hi, cr) = (p.re_min.log10(), p.re_max.log10(), p.re_cr.log10());
    let n = ((hi - lo) * p.per_decade as f64).ceil().max(1.0) as usize;
    let grid: Vec<f64> = (0..=n)
        .map(|i| 10f64.powf(lo + (hi - lo) * i as f64 / n as f64))
        .collect();
    let mut laminar: Vec<(f64, f64)> = Vec::new();
    let mut turbulent: Vec<(f64, f64)> = Vec::new();
    if (lo..=hi).contains(&cr) {
        // The laminar law's left limit at Re_cr (S.11 with an infinite critical Re).
        laminar.push((p.re_cr, f(friction_coefficient(p.re_cr, f64::INFINITY))));
        turbulent.push((p.re_cr, f(friction_coefficient(p.re_cr, p.re_cr))));
    }
    for re in grid {
        if re < p.re_cr {
            laminar.push((re, f(friction_coefficient(re, p.re_cr))));
        } else if re > p.re_cr {
            turbulent.push((re, f(friction_coefficient(re, p.re_cr))));
        }
    }
    laminar.sort_by(|a, b| a.0.total_cmp(&b.0));
    turbulent.sort_by(|a, b| a.0.total_cmp(&b.0));
    Branches { laminar, turbulent }
}

/// Compute the Fig. S9 series (pure). `organisms` may be empty; every one must have positive
/// finite Re, C_f and C_D. The lines cover `[re_min, re_max]` widened to whole decades around
/// the organisms (`params` of the result is the widened range).
pub fn s9_data(p: &S9Params, organisms: &[OrganismPoint]) -> Result<S9Data, FigureError> {
    let bad = |m: String| Err(FigureError::InvalidInput(format!("Fig. S9: {m}")));
    let pos = |v: f64| v.is_finite() && v > 0.0;
    if !(pos(p.re_min) && pos(p.re_max) && p.re_min < p.re_max && pos(p.re_cr)) {
        return bad(format!(
            "Re range {}..{} / Re_cr {} must be positive and increasing",
            p.re_min, p.re_max, p.re_cr
        ));
    }
    if p.per_decade == 0 || p.per_decade > 1000 {
        return bad(format!("{} samples per decade", p.per_decade));
    }
    if let Some(dl) = p.dl.iter().find(|&&d| !(d.is_finite() && d >= 0.0)) {
        return bad(format!("D_L = {dl} must be finite and ≥ 0"));
    }
    for (i, o) in organisms.iter().enumerate() {
        if !(pos(o.re) && pos(o.c_f) && pos(o.c_d)) {
            return bad(format!(
                "organism {i} has Re = {}, C_f = {}, C_D = {}",
                o.re, o.c_f, o.c_d
            ));
        }
    }
    // The lines span the requested range widened to the decades holding every organism.
    let mut p = p.clone();
    for o in organisms {
        p.re_min = p.re_min.min(10f64.powf(o.re.log10().floor()));
        p.re_max = p.re_max.max(10f64.powf(o.re.log10().ceil()));
    }
    let p = &p;
    let friction = branches(p, |cf| cf);
    let drag =
        p.dl.iter()
            .map(|&dl| (dl, branches(p, |cf| drag_coefficient(cf, dl))))
            .collect();
    let pick = |which: Optimum| -> Vec<OrganismPoint> {
        organisms
            .iter()
            .filter(|o| o.optimum == which)
            .copied()
            .collect()
    };
    Ok(S9Data {
        params: p.clone(),
        friction,
        drag,
        u_opt: pick(Optimum::U),
        cot_opt: pick(Optimum::Cot),
    })
}

/// Axis and legend labels (markup of [`style::parse_markup`]).
pub const X_LABEL: &str = "Reynolds number Re = UL/ν";
pub const Y_LABEL: &str = "C_{f}, C_{D}";
pub const CF_LABEL: &str = "C_{f}(Re), eq. (S.11)";
/// Legend label of the C_D line for `D_L = dl`.
pub fn cd_label(dl: f64) -> String {
    format!("C_{{D}}, D_{{L}} = {dl}")
}

/// The renderer of Fig. S9.
#[derive(Debug, Clone)]
pub struct FigS9 {
    pub data: S9Data,
    /// Canvas size \[px\] (default [`style::SINGLE_PANEL`]).
    pub size: (u32, u32),
}

impl FigS9 {
    pub fn new(data: S9Data) -> Self {
        Self {
            data,
            size: style::SINGLE_PANEL,
        }
    }
}

impl Figure for FigS9 {
    fn name(&self) -> &str {
        "figs9"
    }

    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let d = &self.data;
        let all_re = [d.params.re_min, d.params.re_max]
            .into_iter()
            .chain(d.u_opt.iter().chain(&d.cot_opt).map(|o| o.re));
        let x = Axis::log_covering(X_LABEL, all_re)?;
        let values = |b: &Branches| -> Vec<f64> {
            b.laminar.iter().chain(&b.turbulent).map(|p| p.1).collect()
        };
        let all_c = values(&d.friction)
            .into_iter()
            .chain(d.drag.iter().flat_map(|(_, b)| values(b)))
            .chain(
                d.u_opt
                    .iter()
                    .chain(&d.cot_opt)
                    .flat_map(|o| [o.c_f, o.c_d]),
            );
        let y = Axis::log_covering(Y_LABEL, all_c)?;
        let mut panel = Panel::new(root, x, y)?;

        let re_cr = d.params.re_cr;
        panel.vline(re_cr, LineStyle::thin(style::REFERENCE, Dash::Dashed), None)?;
        let (_, y_axis) = panel.axes();
        let y_top = 10f64.powf(y_axis.plot_range().1);
        panel.text(
            (re_cr, y_top),
            (16, 14),
            &format!("Re_{{cr}} = {}", style::scientific(re_cr)),
        )?;

        let draw_branches =
            |panel: &mut Panel<DB>, b: &Branches, line: LineStyle, label: Option<&str>| {
                panel.line(&b.laminar, line, label)?;
                panel.line(&b.turbulent, line, None)?;
                if let (Some(l), Some(t)) = (b.laminar.last(), b.turbulent.first()) {
                    if l.0 == t.0 {
                        let jump = LineStyle {
                            dash: Dash::Dotted,
                            ..line
                        };
                        panel.line(&[*l, *t], jump, None)?;
                    }
                }
                Ok::<(), FigureError>(())
            };
        draw_branches(
            &mut panel,
            &d.friction,
            LineStyle::solid(style::SERIES[0]),
            Some(CF_LABEL),
        )?;
        for (i, (dl, b)) in d.drag.iter().enumerate() {
            // Orange, bluish green, reddish purple: clear of the red and blue of the optima.
            let colour = style::SERIES[[1, 3, 5, 6, 4][i % 5]];
            let line = LineStyle {
                dash: Dash::Dashed,
                ..LineStyle::solid(colour)
            };
            draw_branches(&mut panel, b, line, Some(&cd_label(*dl)))?;
        }
        for (points, colour, name) in [
            (&d.u_opt, style::U_OPT, "U-optimal"),
            (&d.cot_opt, style::COT_OPT, "COT-optimal"),
        ] {
            if points.is_empty() {
                continue;
            }
            let cf: Vec<(f64, f64)> = points.iter().map(|o| (o.re, o.c_f)).collect();
            let cd: Vec<(f64, f64)> = points.iter().map(|o| (o.re, o.c_d)).collect();
            panel.markers(
                &cf,
                Marker::new(MarkerShape::FilledCircle, colour),
                Some(&format!("C_{{f}}, {name}")),
            )?;
            panel.markers(
                &cd,
                Marker::new(MarkerShape::OpenCircle, colour),
                Some(&format!("C_{{D}}, {name}")),
            )?;
        }
        panel.legend(LegendPos::Auto)?;
        Ok(())
    }
}

/// The optimal organisms of the `front[m]` tables as Fig. S9 points (rows with positive finite
/// Re, C_f and C_D only).
pub fn organisms(fronts: &[super::stage::FrontTable]) -> Vec<OrganismPoint> {
    let mut v = Vec::new();
    for f in fronts {
        for (optimum, row) in [(Optimum::U, f.u_opt), (Optimum::Cot, f.cot_opt)] {
            let o = OrganismPoint {
                optimum,
                re: f.at("Re", row),
                c_f: f.at("C_f", row),
                c_d: f.at("C_D", row),
            };
            let pos = |v: f64| v.is_finite() && v > 0.0;
            if pos(o.re) && pos(o.c_f) && pos(o.c_d) {
                v.push(o);
            }
        }
    }
    v
}

/// The `figs9` stage: Fig. S9 with the optimal organisms of every `front[m]`.
pub struct FigS9Stage;

impl FigureStage for FigS9Stage {
    type Drawing = FigS9;
    crate::stage_kind!("figs9");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        let mut s = single_panel_spec(cfg, "figs9").param(cfg, "model.Re_cr");
        s = per_mass_inputs(s, "front", &cfg.masses);
        s
    }
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(FigS9, Caption), StageError> {
        use super::stage::{fig_err, front_tables, single_panel_size, Caption};
        let [re_min, re_max]: [f64; 2] = ctx.param("figures.figs9.re_range")?;
        let re_cr: f64 = ctx.param("model.Re_cr")?;
        let fronts = front_tables(inputs.of_kind("front"), &["Re", "C_f", "C_D"])?;
        let params = S9Params {
            re_min,
            re_max,
            re_cr,
            ..S9Params::default()
        };
        let mut fig = FigS9::new(s9_data(&params, &organisms(&fronts)).map_err(fig_err)?);
        fig.size = single_panel_size(ctx)?;
        let caption = Caption {
            name: "figs9".into(),
            title: "Fig. S9: friction and drag coefficients against Re".into(),
            text: "C_f(Re) of eq. (S.11) (laminar 1.33 Re^-1/2 below Re_cr, turbulent \
                   0.072 Re^-1/5 above; the jump at Re_cr dotted) and C_D = C_f (1 + 1.5 D_L^1.5 \
                   + 7 D_L^3) for D_L = 0.1, 0.2, 0.3 (dashed); circles: the U-optimal (red) \
                   and COT-optimal (blue) organisms of every mass, C_f filled, C_D open."
                .into(),
            panels: vec!["single panel: C_f and C_D against Re".into()],
            differences: vec![
                "The organisms are those of the profile's run (masses, seeds, generations).".into(),
            ],
        };
        Ok((fig, caption))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_inputs_are_errors() {
        let p = S9Params::default();
        assert!(s9_data(
            &S9Params {
                re_min: 0.0,
                ..p.clone()
            },
            &[]
        )
        .is_err());
        assert!(s9_data(
            &S9Params {
                dl: vec![f64::NAN],
                ..p.clone()
            },
            &[]
        )
        .is_err());
        let o = OrganismPoint {
            optimum: Optimum::U,
            re: 1e4,
            c_f: -1.0,
            c_d: 0.02,
        };
        assert!(matches!(
            s9_data(&p, &[o]),
            Err(FigureError::InvalidInput(_))
        ));
    }

    #[test]
    fn labels_have_glyphs_in_the_embedded_font() {
        for l in [
            X_LABEL,
            Y_LABEL,
            CF_LABEL,
            &cd_label(0.1),
            "Re_{cr} = 5·10⁵",
            "C_{f}, U-optimal",
        ] {
            assert_eq!(style::missing_glyphs(l), Vec::<char>::new(), "{l}");
        }
    }
}
