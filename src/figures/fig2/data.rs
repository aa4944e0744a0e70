//! The series of a mass-axis figure (Figs. 2 and S12), extracted from the fronts, the
//! single-objective optima, the transitions, the seed ranges and the empirical data (pure): the
//! Π(m) band, the two optima, the C_P lines, the empirical points and laws per panel.

use crate::figures::empirical::{EmpiricalPoint, Group, Relations};
use crate::figures::stage::FrontTable;
use crate::figures::{style, FigureError};
use std::collections::BTreeMap;

/// One panel: a C20 quantity and its axis label (markup).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelSpec {
    pub quantity: &'static str,
    pub label: &'static str,
}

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
