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

use super::empirical::{EmpiricalPoint, Group, Relations};
use super::stage::FigureStage;
use super::stage::{fig_err, figure_spec, front_tables, strs, Caption, FrontTable};
use super::style::{
    self, legend_strip, legend_strip_height, panel_grid, panel_tag, Axis, Dash, LegendSymbol,
    LineStyle, Marker, MarkerShape, Panel,
};
use super::{empirical, Figure, FigureError};
use crate::config::ResolvedConfig;
use crate::pipeline::frame::f64s;
use crate::pipeline::stage::{Artefacts, Ctx, Inputs, InstanceSpec, StageError};
use crate::stages::ids::per_mass_inputs;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend, RGBColor};
use std::collections::BTreeMap;

/// One panel: a C20 quantity and its axis label (markup).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelSpec {
    pub quantity: &'static str,
    pub label: &'static str,
}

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

/// Single-objective optima of `alternatives[m]` at one mass: objective → quantity → value.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AlternativeOptima {
    pub m: f64,
    pub optima: BTreeMap<String, BTreeMap<String, f64>>,
}

/// A transition region R_T of one optimum: `[m_lo, m_hi]` \[kg\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    pub m_lo: f64,
    pub m_hi: f64,
}

/// A labelled line (an empirical law) in physical units.
#[derive(Debug, Clone, PartialEq)]
pub struct LawLine {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// The series of one panel, in physical units `(m [kg], value)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PanelSeries {
    pub quantity: String,
    pub label: String,
    /// `(m, min, max)` of the quantity over Π(m).
    pub band: Vec<(f64, f64, f64)>,
    pub u_opt: Vec<(f64, f64)>,
    pub cot_opt: Vec<(f64, f64)>,
    pub cp_m: Vec<(f64, f64)>,
    pub cp_t: Vec<(f64, f64)>,
    pub fish: Vec<(f64, f64)>,
    pub cetacean: Vec<(f64, f64)>,
    pub laws: Vec<LawLine>,
    /// A horizontal reference (value, label), e.g. Re_cr on (a).
    pub reference: Option<(f64, String)>,
    /// `(m, min, max)` of the U-optimal organism's value over the seeds' own fronts (masses
    /// with two seeds or more; [`with_seed_spread`]).
    pub u_spread: Vec<(f64, f64, f64)>,
    /// The same for the COT-optimal organism.
    pub cot_spread: Vec<(f64, f64, f64)>,
}

/// The seed spread of the two optima at one mass (from `front[m]`'s `seed_optima`): per
/// quantity, `(min, max, seeds)` over the seeds' own U-optimal and COT-optimal organisms.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SeedRanges {
    pub m: f64,
    pub u_opt: BTreeMap<String, (f64, f64, usize)>,
    pub cot_opt: BTreeMap<String, (f64, f64, usize)>,
}

/// Read the seed ranges of `quantities` from a `front[m]` instance; `None` when it has no
/// `seed_optima` (artefacts of an older version).
pub fn seed_ranges(a: &Artefacts, quantities: &[&str]) -> Result<Option<SeedRanges>, StageError> {
    let Some(df) = a.frames.get("seed_optima") else {
        return Ok(None);
    };
    let m = a
        .spec
        .params
        .get("m")
        .and_then(|v| v.as_f64())
        .ok_or_else(|| StageError::Failed(format!("{}: no parameter `m`", a.spec.id)))?;
    let optimum = strs(df, "optimum")?;
    let mut r = SeedRanges {
        m,
        ..Default::default()
    };
    for &q in quantities {
        let col = f64s(df, q)?;
        for (label, out) in [("U", &mut r.u_opt), ("COT", &mut r.cot_opt)] {
            let s = crate::stages::spread::Spread::of(
                optimum
                    .iter()
                    .zip(&col)
                    .filter(|(o, _)| o.as_str() == label)
                    .map(|(_, &v)| v),
            );
            out.insert(q.to_string(), (s.min, s.max, s.n_seeds));
        }
    }
    Ok(Some(r))
}

/// Add the seed spread of the two optima to every panel (pure): masses inside the figure's
/// range with two seeds or more; a single seed has zero width and draws nothing.
pub fn with_seed_spread(data: &mut MassAxisData, ranges: &[SeedRanges]) {
    let [lo, hi] = data.m_range;
    let in_range = |m: f64| m >= lo * (1.0 - 1e-12) && m <= hi * (1.0 + 1e-12);
    for p in &mut data.panels {
        for r in ranges.iter().filter(|r| in_range(r.m)) {
            for (src, dst) in [(&r.u_opt, &mut p.u_spread), (&r.cot_opt, &mut p.cot_spread)] {
                if let Some(&(min, max, n)) = src.get(&p.quantity) {
                    if n >= 2 && min.is_finite() && max.is_finite() {
                        dst.push((r.m, min, max));
                    }
                }
            }
        }
        p.u_spread.sort_by(|a, b| a.0.total_cmp(&b.0));
        p.cot_spread.sort_by(|a, b| a.0.total_cmp(&b.0));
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

/// The data of a mass-axis figure (Fig. 2 or S12).
#[derive(Debug, Clone, PartialEq)]
pub struct MassAxisData {
    /// Mass-axis range \[kg\].
    pub m_range: [f64; 2],
    pub panels: Vec<PanelSeries>,
    pub rt_u: Option<Transition>,
    pub rt_cot: Option<Transition>,
}

/// Everything [`mass_axis_data`] reads.
#[derive(Debug, Clone, Copy)]
pub struct MassAxisInputs<'a> {
    pub panels: &'a [PanelSpec],
    pub fronts: &'a [FrontTable],
    pub alternatives: &'a [AlternativeOptima],
    pub rt_u: Option<Transition>,
    pub rt_cot: Option<Transition>,
    pub empirical: &'a [EmpiricalPoint],
    pub relations: &'a Relations,
    pub m_range: [f64; 2],
    /// Critical Re, drawn on the `Re` panel.
    pub re_cr: Option<f64>,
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

/// Points per decade of the law lines.
const LAW_SAMPLES_PER_DECADE: usize = 10;

/// Bainbridge's law holds for fish up to 30 cm (validity column of `empirical_relations.csv`).
const BAINBRIDGE_MAX_LENGTH_M: f64 = 0.3;

fn log_grid(range: [f64; 2]) -> Vec<f64> {
    let (lo, hi) = (range[0].log10(), range[1].log10());
    let n = ((hi - lo) * LAW_SAMPLES_PER_DECADE as f64).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| 10f64.powf(lo + (hi - lo) * i as f64 / n as f64))
        .collect()
}

/// The law lines of a quantity. Mass-less laws go through m = 12.62 L^3.11 (and the frequency
/// laws through U = 0.50 m^0.27); their labels say so.
fn laws_for(quantity: &str, rel: &Relations, m_range: [f64; 2]) -> Vec<LawLine> {
    let grid = log_grid(m_range);
    let power = |q: &str| -> Option<LawLine> {
        let p = rel.power_law(q, "m")?;
        Some(LawLine {
            label: format!("{q} = {} m^{{{}}}", p.prefactor, p.exponent),
            points: grid
                .iter()
                .map(|&m| (m, p.prefactor * m.powf(p.exponent)))
                .collect(),
        })
    };
    let length_of = |m: f64| -> Option<f64> {
        let p = rel.power_law("m", "L")?;
        Some((m / p.prefactor).powf(1.0 / p.exponent))
    };
    match quantity {
        "U" | "COT" | "L" => power(quantity).into_iter().collect(),
        "T" => {
            let (Some(u), Some(_)) = (rel.power_law("U", "m"), rel.power_law("m", "L")) else {
                return Vec::new();
            };
            rel.frequency
                .iter()
                .map(|f| {
                    let bainbridge = f.relation.starts_with("V = ");
                    let author = f.source.split(',').next().unwrap_or("").trim();
                    let points = grid
                        .iter()
                        .filter_map(|&m| {
                            let l = length_of(m)?;
                            if bainbridge && l > BAINBRIDGE_MAX_LENGTH_M {
                                return None;
                            }
                            let u_over_l = u.prefactor * m.powf(u.exponent) / l;
                            Some((m, 1.0 / (f.a * u_over_l + f.b)))
                        })
                        .collect();
                    LawLine {
                        label: author.to_string(),
                        points,
                    }
                })
                .collect()
        }
        _ => Vec::new(),
    }
}

/// The series of a mass-axis figure (pure). Masses outside `m_range` are left out; empty
/// fronts give no points.
pub fn mass_axis_data(inp: MassAxisInputs) -> Result<MassAxisData, FigureError> {
    let [lo, hi] = inp.m_range;
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Err(FigureError::InvalidInput(format!(
            "mass range {lo}..{hi} must be positive and increasing"
        )));
    }
    let in_range = |m: f64| m >= lo * (1.0 - 1e-12) && m <= hi * (1.0 + 1e-12);
    let mut panels = Vec::new();
    for spec in inp.panels {
        let q = spec.quantity;
        let mut s = PanelSeries {
            quantity: q.to_string(),
            label: spec.label.to_string(),
            ..Default::default()
        };
        for f in inp.fronts.iter().filter(|f| in_range(f.m) && !f.is_empty()) {
            let col = f.col(q)?;
            let finite: Vec<f64> = col.iter().copied().filter(|v| v.is_finite()).collect();
            if let (Some(min), Some(max)) = (
                finite.iter().copied().reduce(f64::min),
                finite.iter().copied().reduce(f64::max),
            ) {
                s.band.push((f.m, min, max));
            }
            s.u_opt.push((f.m, f.at(q, f.u_opt)));
            s.cot_opt.push((f.m, f.at(q, f.cot_opt)));
        }
        for a in inp.alternatives.iter().filter(|a| in_range(a.m)) {
            let get = |o: &str| a.optima.get(o).and_then(|v| v.get(q)).copied();
            if let Some(v) = get("C_P_M") {
                s.cp_m.push((a.m, v));
            }
            if let Some(v) = get("C_P_T") {
                s.cp_t.push((a.m, v));
            }
        }
        for p in inp.empirical.iter().filter(|p| p.quantity == q) {
            match p.group {
                Group::Fish => s.fish.push((p.m, p.value)),
                Group::Cetacean => s.cetacean.push((p.m, p.value)),
            }
        }
        s.laws = laws_for(q, inp.relations, inp.m_range);
        if q == "Re" {
            if let Some(re) = inp.re_cr {
                s.reference = Some((re, format!("Re_{{cr}} = {}", style::scientific(re))));
            }
        }
        panels.push(s);
    }
    Ok(MassAxisData {
        m_range: inp.m_range,
        panels,
        rt_u: inp.rt_u,
        rt_cot: inp.rt_cot,
    })
}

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

/// Read the `alternatives[m]` optima (`objective` rows) with the given quantities.
pub fn alternative_optima(
    a: &Artefacts,
    quantities: &[&str],
) -> Result<AlternativeOptima, StageError> {
    let m = a
        .spec
        .params
        .get("m")
        .and_then(|v| v.as_f64())
        .ok_or_else(|| StageError::Failed(format!("{}: no parameter `m`", a.spec.id)))?;
    let df = a.frame("optima")?;
    let objectives = strs(df, "objective")?;
    let mut optima: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
    for q in quantities {
        let col = f64s(df, q)?;
        for (o, v) in objectives.iter().zip(col) {
            optima
                .entry(o.clone())
                .or_default()
                .insert(q.to_string(), v);
        }
    }
    Ok(AlternativeOptima { m, optima })
}

/// The seed ranges of every `front[m]` input that has them.
pub fn all_seed_ranges(
    inputs: &Inputs,
    quantities: &[&str],
) -> Result<Vec<SeedRanges>, StageError> {
    let mut v = Vec::new();
    for a in inputs.of_kind("front") {
        v.extend(seed_ranges(a, quantities)?);
    }
    Ok(v)
}

/// The caption sentence on the seed-spread whiskers.
pub const WHISKER_CAPTION: &str = "Thin red/blue whiskers beside the circles (with caps): the \
    range (min to max) of the U-/COT-optimal organism's value over the seeds, each seed's own \
    front giving its own optima (`front[m]`'s `seed_optima`); drawn where the run has two seeds \
    or more (a single seed has zero width).";

/// Read `allometry`'s `transitions`: (R_T)_U-opt and (R_T)_COT-opt when found.
pub fn transitions(a: &Artefacts) -> Result<(Option<Transition>, Option<Transition>), StageError> {
    let df = a.frame("transitions")?;
    let names = strs(df, "optimum")?;
    let found = crate::pipeline::frame::bools(df, "found")?;
    let (lo, hi) = (f64s(df, "m_lo")?, f64s(df, "m_hi")?);
    let get = |name: &str| {
        names
            .iter()
            .position(|n| n == name)
            .filter(|&i| found[i] && lo[i].is_finite() && hi[i].is_finite())
            .map(|i| Transition {
                m_lo: lo[i],
                m_hi: hi[i],
            })
    };
    Ok((get("u_opt"), get("cot_opt")))
}

/// Load the empirical overlays declared as data files.
pub fn load_empirical(ctx: &Ctx) -> Result<(Vec<EmpiricalPoint>, Relations), StageError> {
    let err = |e: crate::stages::outlines::DataError| StageError::Failed(e.to_string());
    let mut points =
        empirical::parse_literature(empirical::LITERATURE, ctx.data_file(empirical::LITERATURE)?)
            .map_err(err)?;
    points.extend(
        empirical::parse_catshark(empirical::CATSHARK, ctx.data_file(empirical::CATSHARK)?)
            .map_err(err)?,
    );
    let rel =
        empirical::parse_relations(empirical::RELATIONS, ctx.data_file(empirical::RELATIONS)?)
            .map_err(err)?;
    Ok((points, rel))
}

/// The empirical data files a mass-axis figure reads.
pub fn with_empirical_data(s: InstanceSpec) -> InstanceSpec {
    s.data_file(empirical::LITERATURE)
        .data_file(empirical::CATSHARK)
        .data_file(empirical::RELATIONS)
}

/// The points drawn from the literature, for the caption: `species (source)` per row.
pub fn empirical_summary(points: &[EmpiricalPoint], quantities: &[&str]) -> String {
    let mut seen: Vec<String> = Vec::new();
    for p in points.iter().filter(|p| quantities.contains(&p.quantity)) {
        let s = format!(
            "{} ({}{})",
            p.species,
            p.source,
            if p.mass_from_length {
                "; mass from m = 12.62 L^3.11"
            } else {
                ""
            }
        );
        if !seen.contains(&s) {
            seen.push(s);
        }
    }
    seen.join("; ")
}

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
        let m_range: [f64; 2] = ctx.param("figures.fig2.m_range")?;
        let re_cr: f64 = ctx.param("stages.allometry.Re_cr")?;
        let quantities: Vec<&str> = FIG2_PANELS.iter().map(|p| p.quantity).collect();
        let fronts = front_tables(inputs.of_kind("front"), &quantities)?;
        let ranges = all_seed_ranges(inputs, &quantities)?;
        let alternatives = inputs
            .of_kind("alternatives")
            .map(|a| alternative_optima(a, &quantities))
            .collect::<Result<Vec<_>, _>>()?;
        let (rt_u, rt_cot) = transitions(inputs.get("allometry")?)?;
        let (points, relations) = load_empirical(ctx)?;
        let mut data = mass_axis_data(MassAxisInputs {
            panels: &FIG2_PANELS,
            fronts: &fronts,
            alternatives: &alternatives,
            rt_u,
            rt_cot,
            empirical: &points,
            relations: &relations,
            m_range,
            re_cr: Some(re_cr),
        })
        .map_err(fig_err)?;
        with_seed_spread(&mut data, &ranges);
        let fig = MassAxisFigure {
            name: "fig2".into(),
            data,
        };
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
                    empirical_summary(&points, &quantities)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_have_glyphs_in_the_embedded_font() {
        for p in FIG2_PANELS {
            assert_eq!(
                style::missing_glyphs(p.label),
                Vec::<char>::new(),
                "{}",
                p.label
            );
        }
        for l in [
            "(R_{T})_{U-opt}",
            "C_{P}^{M}-optimal",
            "range of Π(m)",
            "Re_{cr} = 5·10⁵",
        ] {
            assert_eq!(style::missing_glyphs(l), Vec::<char>::new(), "{l}");
        }
    }
}
