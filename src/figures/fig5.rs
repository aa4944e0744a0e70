//! Fig. 5: the body outlines of real species in `data/outlines/` (blue) against the
//! best-matching predicted shape of Π(m) (red) with its shape similarity S (`similarity`
//! stage), drawn as ±height/2 about the body axis at one common scale in body lengths; the
//! predicted speed next to the observed one where `data/` has speeds of that species; and,
//! in the last panel, the range of masses compared for each outline as a double-arrow line
//! (dot: the best match's mass).

use super::empirical::{self, EmpiricalPoint};
use super::stage::FigureStage;
use super::stage::{fig_err, figure_spec, nice_linear, strs, Caption};
use super::style::{self, Axis, LineStyle, Panel};
use super::{Figure, FigureError};
use crate::config::ResolvedConfig;
use crate::pipeline::frame::f64s;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, StageError};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One outline's match, as `similarity`'s `matches` row gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Match {
    pub outline: String,
    pub species: String,
    /// Best shape similarity S [–].
    pub s: f64,
    /// Mass of the best match \[kg\] and the range compared \[kg\].
    pub m: f64,
    pub m_lo: f64,
    pub m_hi: f64,
    /// Predicted speed of the best match [m/s].
    pub u: f64,
}

/// One panel of Fig. 5.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeciesPanel {
    pub m: Match,
    /// `(x/L, height/L)` of the outline and of the predicted organism.
    pub outline: Vec<(f64, f64)>,
    pub predicted: Vec<(f64, f64)>,
    /// Observed speeds of the species in `data/` [m/s] (with their sources).
    pub observed_u: Vec<(f64, String)>,
}

/// The panels of Fig. 5 (pure): the matches whose outline stem or species is in `species`
/// (all when empty), with their profiles (by outline) and the observed speeds of the same
/// species (case-insensitive name) among `empirical`.
pub fn fig5_data(
    matches: &[Match],
    profiles: &[(String, f64, f64, f64)],
    species: &[String],
    empirical: &[EmpiricalPoint],
) -> Result<Vec<SpeciesPanel>, FigureError> {
    let chosen: Vec<&Match> = matches
        .iter()
        .filter(|m| {
            species.is_empty() || species.iter().any(|s| *s == m.outline || *s == m.species)
        })
        .collect();
    if chosen.is_empty() {
        return Err(FigureError::InvalidInput(format!(
            "Fig. 5: no outline of {species:?} among the similarity matches"
        )));
    }
    Ok(chosen
        .into_iter()
        .map(|m| {
            let rows = profiles.iter().filter(|p| p.0 == m.outline);
            let outline = rows.clone().map(|p| (p.1, p.2)).collect();
            let predicted = rows.map(|p| (p.1, p.3)).collect();
            let observed_u = empirical
                .iter()
                .filter(|p| p.quantity == "U" && p.species.eq_ignore_ascii_case(&m.species))
                .map(|p| (p.value, p.source.clone()))
                .collect();
            SpeciesPanel {
                m: m.clone(),
                outline,
                predicted,
                observed_u,
            }
        })
        .collect())
}

const COLS: usize = 3;
const PANEL: (u32, u32) = (1350, 760);
const RANGE_PANEL_ROW_H: u32 = 70;

/// The renderer of Fig. 5.
#[derive(Debug, Clone)]
pub struct Fig5 {
    pub panels: Vec<SpeciesPanel>,
}

impl Fig5 {
    fn rows(&self) -> usize {
        self.panels.len().div_ceil(COLS).max(1)
    }
    fn range_h(&self) -> u32 {
        400 + RANGE_PANEL_ROW_H * self.panels.len() as u32
    }
}

impl Figure for Fig5 {
    fn name(&self) -> &str {
        "fig5"
    }

    fn size(&self) -> (u32, u32) {
        (
            PANEL.0 * COLS as u32,
            PANEL.1 * self.rows() as u32 + self.range_h(),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let (top, bottom) = root.split_vertically(PANEL.1 * self.rows() as u32);
        let half = |v: f64| v / 2.0;
        let y = nice_linear(
            "z/L [–]",
            self.panels
                .iter()
                .flat_map(|p| p.outline.iter().chain(&p.predicted).map(|q| half(q.1))),
            true,
        )?;
        let areas = style::panel_grid(&top, self.rows(), COLS);
        for (i, (area, p)) in areas.iter().zip(&self.panels).enumerate() {
            let x = Axis::linear("x/L [–]", 0.0, 1.0, 0.2)?;
            let mut panel = Panel::new(area, x, y.clone())?;
            for (line, colour) in [(&p.outline, style::COT_OPT), (&p.predicted, style::U_OPT)] {
                let up: Vec<(f64, f64)> = line.iter().map(|&(x, h)| (x, half(h))).collect();
                let down: Vec<(f64, f64)> = line.iter().map(|&(x, h)| (x, -half(h))).collect();
                panel.line(&up, LineStyle::solid(colour), None)?;
                panel.line(&down, LineStyle::solid(colour), None)?;
            }
            let y_top = y.plot_range().1;
            panel.text(
                (0.0, y_top),
                (16, 10),
                &format!("{}: S = {:.3}", p.m.species, p.m.s),
            )?;
            let mut kin = format!("predicted U = {:.2} m/s", p.m.u);
            if let (Some(lo), Some(hi)) = (
                p.observed_u.iter().map(|o| o.0).reduce(f64::min),
                p.observed_u.iter().map(|o| o.0).reduce(f64::max),
            ) {
                if (hi - lo).abs() < 1e-9 {
                    kin.push_str(&format!("; observed {lo:.2} m/s"));
                } else {
                    kin.push_str(&format!("; observed {lo:.2}–{hi:.2} m/s"));
                }
            }
            panel.text((0.0, -y_top), (16, -62), &kin)?;
            style::panel_tag(area, i)?;
        }

        // The mass ranges compared: one double-arrow line per outline.
        let x = Axis::log_covering(
            "m [kg]",
            self.panels.iter().flat_map(|p| [p.m.m_lo, p.m.m_hi, p.m.m]),
        )?;
        let n = self.panels.len() as f64;
        let yk = Axis::linear("outline", 0.0, n + 1.0, if n > 10.0 { 2.0 } else { 1.0 })?;
        let mut panel = Panel::new(&bottom, x, yk)?;
        for (k, p) in self.panels.iter().enumerate() {
            let yv = n - k as f64;
            let (lo, hi) = (p.m.m_lo, p.m.m_hi);
            if lo > 0.0 && hi > 0.0 {
                panel.line(
                    &[(lo, yv), (hi, yv)],
                    LineStyle::thin(BLACK, style::Dash::Solid),
                    None,
                )?;
                let (Some(a), Some(b)) = (panel.to_plot((lo, yv)), panel.to_plot((hi, yv))) else {
                    continue;
                };
                let chart = panel.chart();
                if hi > lo * (1.0 + 1e-9) {
                    chart.draw_series([
                        EmptyElement::at(a)
                            + Polygon::new(vec![(0, 0), (22, -12), (22, 12)], BLACK.filled()),
                        EmptyElement::at(b)
                            + Polygon::new(vec![(0, 0), (-22, -12), (-22, 12)], BLACK.filled()),
                    ])?;
                } else {
                    // One mass compared: a bar instead of a double arrow.
                    chart.draw_series([EmptyElement::at(a)
                        + PathElement::new(vec![(0, -16), (0, 16)], BLACK.stroke_width(5))])?;
                }
                if let Some(c) = panel.to_plot((p.m.m, yv)) {
                    panel.chart().draw_series([
                        EmptyElement::at(c) + Circle::new((0, 0), 11, style::U_OPT.filled())
                    ])?;
                }
                // The label right of the range, or left of it when the range ends in the
                // right third of the axis.
                let label = format!("{} ({})", p.m.species, p.m.outline);
                let (x0, x1) = panel.axes().0.plot_range();
                if a.0 < x0 + 0.3 * (x1 - x0) && b.0 > x0 + 0.66 * (x1 - x0) {
                    // A range over most of the axis: the label above it.
                    panel.text((lo, yv), (34, -58), &label)?;
                } else if b.0 > x0 + 0.66 * (x1 - x0) {
                    let width = (label.chars().count() as f64 * 0.56 * style::FONT_LEGEND) as i32;
                    panel.text((lo, yv), (-34 - width, -26), &label)?;
                } else {
                    panel.text((hi, yv), (34, -26), &label)?;
                }
            }
        }
        style::panel_tag(&bottom, self.panels.len())
    }
}

/// The `fig5` stage.
pub struct Fig5Stage;

impl FigureStage for Fig5Stage {
    type Drawing = Fig5;
    crate::stage_kind!("fig5");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        figure_spec(cfg, "fig5")
            .input("similarity")
            .data_file(empirical::LITERATURE)
    }
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(Fig5, Caption), StageError> {
        let species: Vec<String> = ctx.param("figures.fig5.species")?;
        let sim = inputs.get("similarity")?;
        let df = sim.frame("matches")?;
        let (outline, names) = (strs(df, "outline")?, strs(df, "species")?);
        let (s, m, lo, hi, u) = (
            f64s(df, "S")?,
            f64s(df, "m")?,
            f64s(df, "m_lo")?,
            f64s(df, "m_hi")?,
            f64s(df, "U")?,
        );
        let matches: Vec<Match> = (0..outline.len())
            .map(|i| Match {
                outline: outline[i].clone(),
                species: names[i].clone(),
                s: s[i],
                m: m[i],
                m_lo: lo[i],
                m_hi: hi[i],
                u: u[i],
            })
            .collect();
        let pf = sim.frame("profiles")?;
        let (po, px, ph, pd) = (
            strs(pf, "outline")?,
            f64s(pf, "x_over_L")?,
            f64s(pf, "outline_height_over_L")?,
            f64s(pf, "organism_height_over_L")?,
        );
        let profiles: Vec<(String, f64, f64, f64)> = (0..po.len())
            .map(|i| (po[i].clone(), px[i], ph[i], pd[i]))
            .collect();
        let lit = empirical::parse_literature(
            empirical::LITERATURE,
            ctx.data_file(empirical::LITERATURE)?,
        )
        .map_err(|e| StageError::Failed(e.to_string()))?;
        let panels = fig5_data(&matches, &profiles, &species, &lit).map_err(fig_err)?;
        let listed: Vec<String> = panels
            .iter()
            .map(|p| format!("{} ({}, S = {:.3})", p.m.species, p.m.outline, p.m.s))
            .collect();
        let n = panels.len();
        let caption = Caption {
            name: "fig5".into(),
            title: "Fig. 5: real species against their best-matching predicted shapes".into(),
            text: format!(
                "Blue: the body outline (height, fins excluded) of a real specimen from \
                 data/outlines/; red: the organism of Π(m) of largest shape similarity S \
                 (Appendix A(c)) among the masses within a factor 10^0.5 of the specimen's mass \
                 m = 12.62 L^3.11 (all masses for the right whale, whose file has no length), \
                 both as ±height/2 at one common scale; the predicted speed of that organism \
                 and, where data/ has speeds of the species, the observed ones (a range in \
                 data/ given as its geometric mean, as in Fig. 2). Last panel: \
                 the mass range compared for each outline (double arrow) and the best match's \
                 mass (red dot). Outlines: {}.",
                listed.join("; ")
            ),
            panels: (0..=n)
                .map(|i| {
                    if i < n {
                        format!("{} {}", style::tag(i), panels[i].m.species)
                    } else {
                        format!("{} mass ranges compared", style::tag(i))
                    }
                })
                .collect(),
            differences: vec![
                "These species are ours, not the paper's: 15 fish outlines of the NOAA KRM \
                 library and a right whale outline (data/SOURCES.md); the paper compared other \
                 species from other sources."
                    .into(),
                "The match is on shape only (`stages.similarity.kinematics_weight` = 0); \
                 kinematics are shown, not weighed, and only speeds are available for few of \
                 these species."
                    .into(),
            ],
        };
        Ok((Fig5 { panels }, caption))
    }
}
