//! The overlay figure of `swimopt diff` (`figures/diff/fig2_diff.{png,svg}`): Fig. 2(a, b)-like
//! panels of U and COT against m, the U-optimal (red) and COT-optimal (blue) organisms and the
//! range of Π(m) (band) of two runs; the old run muted (pale, dashed, open markers, grey band),
//! the new one in the paper's colours, so a change can be seen.

use super::style::{
    self, Axis, Dash, LegendPos, LegendSymbol, LineStyle, Marker, MarkerShape, Panel,
};
use super::{Figure, FigureError};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend, RGBColor};

/// One quantity of one run against mass, one point per mass (ascending m).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct QuantitySeries {
    /// (m \[kg\], value) of the U-optimal organisms.
    pub u_opt: Vec<(f64, f64)>,
    /// (m, value) of the COT-optimal organisms.
    pub cot_opt: Vec<(f64, f64)>,
    /// (m, min over Π(m)) and (m, max over Π(m)).
    pub min: Vec<(f64, f64)>,
    pub max: Vec<(f64, f64)>,
}

/// One run's series.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSeries {
    /// Legend label (e.g. `A 20261213T…`).
    pub label: String,
    /// U [m/s].
    pub u: QuantitySeries,
    /// COT [-].
    pub cot: QuantitySeries,
}

/// The overlay of an old and a new run.
#[derive(Debug, Clone, PartialEq)]
pub struct DiffOverlay {
    pub old: RunSeries,
    pub new: RunSeries,
}

/// `c` mixed with white: `keep` of the colour remains.
fn pale(c: RGBColor, keep: f64) -> RGBColor {
    let mix = |x: u8| (x as f64 * keep + 255.0 * (1.0 - keep)).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

const OLD_BAND: RGBColor = RGBColor(215, 215, 215);

impl DiffOverlay {
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        label: &str,
        pick: impl Fn(&RunSeries) -> &QuantitySeries,
    ) -> Result<(), FigureError> {
        let all = [&self.old, &self.new];
        let xs = all.iter().flat_map(|r| {
            let q = pick(r);
            q.u_opt.iter().chain(&q.cot_opt).map(|p| p.0)
        });
        let x = Axis::log_covering("body mass m [kg]", xs)?;
        let ys = all.iter().flat_map(|r| {
            let q = pick(r);
            q.u_opt
                .iter()
                .chain(&q.cot_opt)
                .chain(&q.min)
                .chain(&q.max)
                .map(|p| p.1)
        });
        let y = Axis::log_covering(label, ys)?;
        let mut panel = Panel::new(area, x, y)?;
        for (run, muted) in [(&self.old, true), (&self.new, false)] {
            let q = pick(run);
            let band = if muted { OLD_BAND } else { style::PARETO_BAND };
            panel.band(&q.min, &q.max, band, Some(&format!("Π(m), {}", run.label)))?;
        }
        for (run, muted) in [(&self.old, true), (&self.new, false)] {
            let q = pick(run);
            for (pts, colour, name) in [
                (&q.u_opt, style::U_OPT, "U-optimal"),
                (&q.cot_opt, style::COT_OPT, "COT-optimal"),
            ] {
                let (line, marker) = if muted {
                    let c = pale(colour, 0.45);
                    (
                        LineStyle {
                            dash: Dash::Dashed,
                            ..LineStyle::solid(c)
                        },
                        Marker::new(MarkerShape::OpenCircle, c),
                    )
                } else {
                    (
                        LineStyle::solid(colour),
                        Marker::new(MarkerShape::FilledCircle, colour),
                    )
                };
                panel.line(pts, line, None)?;
                panel.markers(pts, marker, None)?;
                panel.legend_entry(
                    LegendSymbol::LineWithMarker(line, marker),
                    &format!("{name}, {}", run.label),
                );
            }
        }
        panel.legend(LegendPos::Auto)
    }
}

impl Figure for DiffOverlay {
    fn name(&self) -> &str {
        "fig2_diff"
    }

    fn size(&self) -> (u32, u32) {
        style::grid_size(1, 2)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let panels = style::panel_grid(root, 1, 2);
        self.panel(&panels[0], "U [m/s]", |r| &r.u)?;
        self.panel(&panels[1], "COT", |r| &r.cot)?;
        for (i, p) in panels.iter().enumerate() {
            style::panel_tag(p, i)?;
        }
        Ok(())
    }
}
