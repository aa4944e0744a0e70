//! The renderer of the mass-axis figures (Figs. 2 and S12): a 3 × 2 grid of log–log panels
//! with a figure-wide legend strip, the law lines labelled where they cover the fewest data,
//! the seed-spread whiskers beside the optima.

use super::data::{MassAxisData, PanelSeries};
use crate::figures::style::{
    self, legend_strip, legend_strip_height, panel_grid, panel_tag, Axis, Dash, LegendSymbol,
    LineStyle, Marker, MarkerShape, Panel,
};
use crate::figures::{Figure, FigureError};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend, RGBColor};

/// The law lines of a panel: thin dark grey, the second one dotted.
fn law_style(i: usize) -> LineStyle {
    LineStyle::thin(
        RGBColor(60, 60, 60),
        if i.is_multiple_of(2) {
            Dash::Solid
        } else {
            Dash::Dotted
        },
    )
}

/// The renderer of Figs. 2 and S12: a 3 × 2 grid with a figure-wide legend strip on top.
#[derive(Debug, Clone)]
pub struct MassAxisFigure {
    pub name: String,
    pub data: MassAxisData,
}

const LEGEND_ROWS: u32 = 2;

impl Figure for MassAxisFigure {
    fn name(&self) -> &str {
        &self.name
    }

    fn size(&self) -> (u32, u32) {
        let rows = self.data.panels.len().div_ceil(2) as u32;
        let (w, h) = style::grid_size(rows, 2);
        (w, h + legend_strip_height(LEGEND_ROWS))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let d = &self.data;
        let rows = d.panels.len().div_ceil(2);
        let (strip, grid) = root.split_vertically(legend_strip_height(LEGEND_ROWS));
        let mut entries: Vec<(LegendSymbol, String)> = Vec::new();
        let lo = d.m_range[0].log10().floor() as i32;
        let hi = d.m_range[1].log10().ceil() as i32;
        for (i, (area, s)) in panel_grid(&grid, rows, 2).iter().zip(&d.panels).enumerate() {
            let x = Axis::log_decades("m [kg]", lo, hi)?;
            let values = s
                .band
                .iter()
                .flat_map(|b| [b.1, b.2])
                .chain(
                    s.u_opt
                        .iter()
                        .chain(&s.cot_opt)
                        .chain(&s.cp_m)
                        .chain(&s.cp_t)
                        .map(|p| p.1),
                )
                .chain(s.fish.iter().chain(&s.cetacean).map(|p| p.1))
                .chain(
                    s.u_spread
                        .iter()
                        .chain(&s.cot_spread)
                        .flat_map(|b| [b.1, b.2]),
                )
                .chain(s.reference.iter().map(|r| r.0))
                .collect::<Vec<f64>>();
            let y = match Axis::log_covering(&s.label, values.iter().copied()) {
                Ok(y) => y,
                // Nothing positive to show (e.g. an empty study): one decade around 1.
                Err(_) => Axis::log_decades(&s.label, -1, 1)?,
            };
            let mut p = Panel::new(area, x, y)?;
            let lower: Vec<(f64, f64)> = s.band.iter().map(|b| (b.0, b.1)).collect();
            let upper: Vec<(f64, f64)> = s.band.iter().map(|b| (b.0, b.2)).collect();
            p.band(&lower, &upper, style::PARETO_BAND, Some("range of Π(m)"))?;
            if let Some((re, label)) = &s.reference {
                let (x0, x1) = d.m_range.into();
                p.line(
                    &[(x0, *re), (x1, *re)],
                    LineStyle::thin(style::REFERENCE, Dash::Dashed),
                    None,
                )?;
                p.text((x0, *re), (20, -56), label)?;
            }
            for (rt, colour, label) in [
                (d.rt_u, style::U_OPT, "(R_{T})_{U-opt}"),
                (d.rt_cot, style::COT_OPT, "(R_{T})_{COT-opt}"),
            ] {
                if let Some(rt) = rt {
                    let line = LineStyle::dashed(colour);
                    p.vline(rt.m_lo, line, Some(label))?;
                    p.vline(rt.m_hi, line, None)?;
                }
            }
            // Laws: thin grey lines labelled in the panel (not in the legend), drawn only
            // inside the panel's value range (they span more decades than the data; plotters
            // would draw them flat along the frame).
            let (y0, y1) = p.axes().1.plot_range();
            let mut law_labels = Vec::new();
            for (k, law) in s.laws.iter().enumerate() {
                let inside: Vec<(f64, f64)> = law
                    .points
                    .iter()
                    .copied()
                    .filter(|&(_, v)| v > 0.0 && (y0..=y1).contains(&v.log10()))
                    .collect();
                p.line(&inside, law_style(k), None)?;
                let label = if k % 2 == 1 {
                    format!("{} (dotted)", law.label)
                } else {
                    law.label.clone()
                };
                if let Some((at, offset)) = law_label_place(&p, s, &inside, &label)? {
                    law_labels.push((at, offset, label));
                }
            }
            // Only series with data get a legend entry (Fig. S12 has no C_P lines).
            let label = |v: &[(f64, f64)], l: &'static str| (!v.is_empty()).then_some(l);
            p.line(
                &s.cp_m,
                LineStyle::solid(style::CP_M),
                label(&s.cp_m, "C_{P}^{M}-optimal"),
            )?;
            p.line(
                &s.cp_t,
                LineStyle::solid(style::CP_T),
                label(&s.cp_t, "C_{P}^{T}-optimal"),
            )?;
            p.markers(
                &s.fish,
                Marker::new(MarkerShape::Star, style::FISH),
                label(&s.fish, "fish (data/)"),
            )?;
            p.markers(
                &s.cetacean,
                Marker::new(MarkerShape::Star, style::CETACEAN),
                label(&s.cetacean, "cetaceans (data/)"),
            )?;
            whiskers(
                &mut p,
                &s.cot_spread,
                -WHISKER_DODGE_DECADES,
                style::COT_OPT,
                "COT-optimal, range over seeds",
            )?;
            whiskers(
                &mut p,
                &s.u_spread,
                WHISKER_DODGE_DECADES,
                style::U_OPT,
                "U-optimal, range over seeds",
            )?;
            p.markers(
                &s.cot_opt,
                Marker::new(MarkerShape::FilledCircle, style::COT_OPT),
                Some("COT-optimal"),
            )?;
            // Smaller red on top of blue: an organism optimal in both shows as a ringed dot.
            p.markers(
                &s.u_opt,
                Marker {
                    size: style::MARKER_SIZE * 2 / 3,
                    ..Marker::new(MarkerShape::FilledCircle, style::U_OPT)
                },
                Some("U-optimal"),
            )?;
            // Labels last, so that no marker hides their text.
            for (at, offset, label) in &law_labels {
                p.text(*at, *offset, label)?;
            }
            for e in p.legend_entries() {
                if !entries.iter().any(|(_, l)| *l == e.1) {
                    entries.push(e.clone());
                }
            }
            panel_tag(area, i)?;
        }
        legend_strip(&strip, &entries)
    }
}

/// Half the horizontal distance between the two optima's whiskers, in decades of m.
const WHISKER_DODGE_DECADES: f64 = 0.06;
/// Half the width of a whisker's caps, in decades of m.
const WHISKER_CAP_DECADES: f64 = 0.025;

/// Draw seed-spread whiskers (min to max, with caps) beside the markers at `m`, shifted by
/// `dodge` decades.
fn whiskers<DB: DrawingBackend>(
    p: &mut Panel<'_, DB>,
    spread: &[(f64, f64, f64)],
    dodge: f64,
    colour: RGBColor,
    label: &str,
) -> Result<(), FigureError> {
    let style = LineStyle::thin(colour, Dash::Solid);
    let cap = 10f64.powf(WHISKER_CAP_DECADES);
    for &(m, lo, hi) in spread {
        let x = m * 10f64.powf(dodge);
        p.line(&[(x, lo), (x, hi)], style, None)?;
        for y in [lo, hi] {
            p.line(&[(x / cap, y), (x * cap, y)], style, None)?;
        }
    }
    if !spread.is_empty() {
        p.legend_entry(LegendSymbol::Line(style), label);
    }
    Ok(())
}

/// A text anchor (physical units) and its pixel offset, as [`Panel::text`] takes them.
type LabelPlace = ((f64, f64), (i32, i32));

/// Where to label a law line: at its left or right end, above or below it, whichever box
/// covers the fewest data (optima, empirical points, C_P lines, the Π band) and stays inside
/// the plot; ties keep the first candidate (right end, below). `None` for an empty line.
fn law_label_place<DB: DrawingBackend>(
    p: &Panel<'_, DB>,
    s: &PanelSeries,
    line: &[(f64, f64)],
    label: &str,
) -> Result<Option<LabelPlace>, FigureError> {
    if line.is_empty() {
        return Ok(None);
    }
    let width = p.text_width(label)?;
    let height = (style::FONT_LEGEND * 1.2) as i32;
    let (pl, pt, pr, pb) = p.plot_pixels();
    let points: Vec<(i32, i32)> = s
        .u_opt
        .iter()
        .chain(&s.cot_opt)
        .chain(&s.cp_m)
        .chain(&s.cp_t)
        .chain(&s.fish)
        .chain(&s.cetacean)
        .filter_map(|&q| p.pixel(q))
        .collect();
    let band: Vec<(i32, i32, i32)> = s
        .band
        .iter()
        .filter_map(|&(m, lo, hi)| {
            let (x, y_lo) = p.pixel((m, lo))?;
            let (_, y_hi) = p.pixel((m, hi))?;
            Some((x, y_lo.min(y_hi), y_lo.max(y_hi)))
        })
        .collect();
    let right = line[(line.len() * 9 / 10).min(line.len() - 1)];
    let left = line[line.len() / 20];
    let mut best: Option<(usize, LabelPlace)> = None;
    for (at, dx) in [(right, -width), (left, 10)] {
        for dy in [14, -58] {
            let Some((x, y)) = p.pixel(at) else { continue };
            let (l, t) = (x + dx, y + dy);
            let (r, b) = (l + width, t + height);
            if l < pl || r > pr || t < pt || b > pb {
                continue;
            }
            let covered = points
                .iter()
                .filter(|&&(px, py)| px >= l - 12 && px <= r + 12 && py >= t - 12 && py <= b + 12)
                .count()
                + band
                    .iter()
                    .filter(|&&(bx, y0, y1)| bx >= l && bx <= r && y1 >= t && y0 <= b)
                    .count();
            if best.is_none_or(|(c, _)| covered < c) {
                best = Some((covered, (at, (dx, dy))));
            }
        }
    }
    // Nothing fits inside the plot: the old placement (right end, below).
    Ok(Some(best.map_or((right, (-width, 14)), |(_, place)| place)))
}
