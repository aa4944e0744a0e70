//! `front[m]`: Π(m), the non-dominated *feasible* set of the merged population (ESM 1.3.1), on
//! (maximise U, minimise COT). An organism is a candidate iff it was evaluable (`ok`), its
//! largest constraint violation `viol_max` is ≤ `stages.front.feasibility_tolerance` and U and
//! COT are finite: infeasible organisms never enter Π. Of organisms with identical (U, COT) the
//! first (in merged-row order) is kept. Rows are sorted by ascending U (from the COT-optimal to
//! the U-optimal end), with `u_opt` marking argmax U and `cot_opt` argmin COT.
//!
//! The hypervolume is that of Π(m) in the minimised normalised objectives (−Ũ, COT~) with the
//! reference point of `optimiser.reference_point`: `fixed` uses `point`; `nadir_margin` uses
//! Π's own nadir plus `margin` times its extent in each objective (an extent of 0 counts as 1).
//!
//! Each seed's own front gives its own optima and the spread over seeds of every per-mass
//! metric (`seed_optima`, `summary.seed_spread`: [`super::spread`]).

use super::common::{bools, f64s, fail};
use crate::config::schema::{ReferencePoint, ReferencePolicy};
use crate::config::ResolvedConfig;
use crate::optim::pareto;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::ids::{per_mass, per_mass_id};
use polars_core::prelude::*;
use serde_json::json;

/// The front stage.
pub struct Front;

impl Stage<ResolvedConfig> for Front {
    crate::stage_kind!("front");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        cfg.masses
            .iter()
            .map(|&m| {
                per_mass("front", m)
                    .param(cfg, "stages.front")
                    .param(cfg, "optimiser.reference_point")
                    .input(per_mass_id("merge", m))
            })
            .collect()
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let m: f64 = ctx.param("m")?;
        let tol: f64 = ctx.param("stages.front.feasibility_tolerance")?;
        let reference: ReferencePoint = ctx.param("optimiser.reference_point")?;
        let merged = inputs
            .of_kind("merge")
            .next()
            .ok_or_else(|| fail("front has no merge input"))?
            .frame("population")?;
        let (front, summary) = pareto_front(merged, tol, &reference)?;
        let mut summary = summary;
        summary["m"] = json!(m);
        let spread = super::spread::seed_spread(merged, tol, &reference)?;
        summary["seeds"] = json!(spread.seeds);
        summary["seed_spread"] = spread.spread_json();
        Ok(Outputs::default()
            .frame("front", front)
            .frame("seed_optima", spread.optima)
            .json("summary", summary))
    }
}

/// The reference point of a front's hypervolume (see the module documentation).
pub fn reference_point(points: &[[f64; 2]], r: &ReferencePoint) -> [f64; 2] {
    match r.policy {
        ReferencePolicy::Fixed => r.point,
        ReferencePolicy::NadirMargin => {
            let mut out = [0.0; 2];
            for (k, o) in out.iter_mut().enumerate() {
                let lo = points.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
                let hi = points
                    .iter()
                    .map(|p| p[k])
                    .fold(f64::NEG_INFINITY, f64::max);
                let extent = if hi > lo { hi - lo } else { 1.0 };
                *o = hi + r.margin * extent;
            }
            out
        }
    }
}

/// Π of a population table: the front rows (with `u_opt`, `cot_opt`) and a summary JSON
/// (`n_population`, `n_feasible`, `size`, `hypervolume`, `reference`, the two extremes).
pub fn pareto_front(
    pop: &DataFrame,
    tol: f64,
    reference: &ReferencePoint,
) -> Result<(DataFrame, serde_json::Value), StageError> {
    let u = f64s(pop, "U")?;
    let cot = f64s(pop, "COT")?;
    let u_norm = f64s(pop, "U_norm")?;
    let cot_norm = f64s(pop, "COT_norm")?;
    let viol = f64s(pop, "viol_max")?;
    let ok = bools(pop, "ok")?;
    let candidates: Vec<usize> = (0..pop.height())
        .filter(|&i| ok[i] && viol[i] <= tol && u[i].is_finite() && cot[i].is_finite())
        .collect();
    let objs: Vec<[f64; 2]> = candidates.iter().map(|&i| [-u[i], cot[i]]).collect();
    let mut rows: Vec<usize> = pareto::non_dominated_union(&[&objs[..]])
        .into_iter()
        .map(|(_, k)| candidates[k])
        .collect();
    rows.sort_by(|&a, &b| u[a].total_cmp(&u[b]).then(a.cmp(&b)));
    let idx = IdxCa::from_vec("idx".into(), rows.iter().map(|&i| i as IdxSize).collect());
    let mut front = pop.take(&idx)?;
    let n = rows.len();
    let i_u = (0..n).max_by(|&a, &b| u[rows[a]].total_cmp(&u[rows[b]]).then(b.cmp(&a)));
    let i_cot = (0..n).min_by(|&a, &b| cot[rows[a]].total_cmp(&cot[rows[b]]).then(a.cmp(&b)));
    front.with_column(Column::new(
        "u_opt".into(),
        (0..n).map(|k| Some(k) == i_u).collect::<Vec<bool>>(),
    ))?;
    front.with_column(Column::new(
        "cot_opt".into(),
        (0..n).map(|k| Some(k) == i_cot).collect::<Vec<bool>>(),
    ))?;
    let norm: Vec<[f64; 2]> = rows.iter().map(|&i| [-u_norm[i], cot_norm[i]]).collect();
    let (hv, r) = if norm.is_empty() {
        (0.0, [f64::NAN; 2])
    } else {
        let r = reference_point(&norm, reference);
        (pareto::hypervolume_2d(&norm, r), r)
    };
    let extreme = |k: Option<usize>| {
        k.map(|k| {
            let i = rows[k];
            json!({"row": i, "U": u[i], "COT": cot[i], "U_norm": u_norm[i], "COT_norm": cot_norm[i]})
        })
    };
    let summary = json!({
        "n_population": pop.height(),
        "n_feasible": candidates.len(),
        "size": n,
        "hypervolume": hv,
        "reference": r,
        "objectives": ["-U_norm", "COT_norm"],
        "u_opt": extreme(i_u),
        "cot_opt": extreme(i_cot),
    });
    Ok((front, summary))
}
