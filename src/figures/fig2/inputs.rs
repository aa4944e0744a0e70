//! What a mass-axis figure (Figs. 2 and S12) reads from its stage's inputs: the `front[m]`
//! tables and seed ranges, the `alternatives[m]` optima, `allometry`'s transitions and the
//! empirical overlays of data/; with the caption parts the two figures share.

use super::data::{
    mass_axis_data, with_seed_spread, AlternativeOptima, MassAxisInputs, PanelSpec, SeedRanges,
    Transition,
};
use super::render::MassAxisFigure;
use crate::figures::empirical::{self, EmpiricalPoint, Relations};
use crate::figures::stage::{fig_err, front_tables, strs};
use crate::pipeline::frame::f64s;
use crate::pipeline::stage::{Artefacts, Ctx, Inputs, InstanceSpec, StageError};
use crate::stages::ids::input_mass;
use std::collections::BTreeMap;

/// The mass-axis figure `name` of a stage's inputs, over the mass range `figures.<name>.m_range`:
/// the `front[m]` tables and seed ranges of the panels' quantities, the `alternatives[m]`
/// optima among the inputs (Fig. S12 declares none), `allometry`'s transitions and the
/// empirical overlays; `re_cr` is drawn on the `Re` panel. With the figure, the literature
/// points drawn, for the caption ([`empirical_summary`]).
pub fn mass_axis_figure(
    ctx: &Ctx,
    inputs: &Inputs,
    name: &str,
    panels: &[PanelSpec],
    re_cr: Option<f64>,
) -> Result<(MassAxisFigure, String), StageError> {
    let m_range: [f64; 2] = ctx.param(&format!("figures.{name}.m_range"))?;
    let quantities: Vec<&str> = panels.iter().map(|p| p.quantity).collect();
    let fronts = front_tables(inputs.of_kind("front"), &quantities)?;
    let ranges = all_seed_ranges(inputs, &quantities)?;
    let alternatives = inputs
        .of_kind("alternatives")
        .map(|a| alternative_optima(a, &quantities))
        .collect::<Result<Vec<_>, _>>()?;
    let (rt_u, rt_cot) = transitions(inputs.get("allometry")?)?;
    let (points, relations) = load_empirical(ctx)?;
    let mut data = mass_axis_data(MassAxisInputs {
        panels,
        fronts: &fronts,
        alternatives: &alternatives,
        rt_u,
        rt_cot,
        empirical: &points,
        relations: &relations,
        m_range,
        re_cr,
    })
    .map_err(fig_err)?;
    with_seed_spread(&mut data, &ranges);
    let fig = MassAxisFigure {
        name: name.into(),
        data,
    };
    Ok((fig, empirical_summary(&points, &quantities)))
}

/// Read the seed ranges of `quantities` from a `front[m]` instance; `None` when it has no
/// `seed_optima` (artefacts of an older version).
pub fn seed_ranges(a: &Artefacts, quantities: &[&str]) -> Result<Option<SeedRanges>, StageError> {
    let Some(df) = a.frames.get("seed_optima") else {
        return Ok(None);
    };
    let m = input_mass(a)?;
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

/// Read the `alternatives[m]` optima (`objective` rows) with the given quantities.
pub fn alternative_optima(
    a: &Artefacts,
    quantities: &[&str],
) -> Result<AlternativeOptima, StageError> {
    let m = input_mass(a)?;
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

/// The caption sentence on the seed-spread whiskers.
pub const WHISKER_CAPTION: &str = "Thin red/blue whiskers beside the circles (with caps): the \
    range (min to max) of the U-/COT-optimal organism's value over the seeds, each seed's own \
    front giving its own optima (`front[m]`'s `seed_optima`); drawn where the run has two seeds \
    or more (a single seed has zero width).";
