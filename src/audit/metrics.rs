//! The study's headline numbers of one run, read from its stored artefacts (schemas in
//! docs/stages.md), for `swimopt diff`. A kind missing from the run contributes nothing.
//!
//! * per mass, from `front[m]`: the U-optimal and COT-optimal organisms' `U`, `COT`, `Re`,
//!   `T`, `hT_total_over_L` (h_T/L), `mu_max`; Π(m)'s size, its hypervolume (`summary.json`)
//!   and its range of U and COT;
//! * overall, from `allometry`'s `fits`: every power-law exponent with its confidence interval;
//! * overall, from `similarity`'s `matches`: the best S per outline (species).

use super::runs::is_done;
use super::AuditError;
use crate::pipeline::record::RunRecord;
use crate::pipeline::stage::Artefacts;
use crate::pipeline::store::Store;
use polars::prelude::*;
use std::collections::BTreeMap;

/// Scope of the metrics that are not per mass.
pub const OVERALL: &str = "overall";

/// The organism quantities reported for each optimum.
pub const ORGANISM_QUANTITIES: [&str; 6] = ["U", "COT", "Re", "T", "hT_total_over_L", "mu_max"];

/// One number of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    /// `m=<mass>` or [`OVERALL`].
    pub scope: String,
    /// The body mass \[kg\] of a per-mass metric.
    pub mass: Option<f64>,
    /// What it is, e.g. `U-optimal U` or `exponent U (u_opt, all)`.
    pub name: String,
    /// Its value (NaN when the run could not compute it, e.g. an empty Π).
    pub value: f64,
    /// Its confidence interval, if it has one.
    pub ci: Option<(f64, f64)>,
}

impl Metric {
    /// The key metrics are matched by across runs.
    pub fn key(&self) -> (String, String) {
        (self.scope.clone(), self.name.clone())
    }
}

fn col_f64(df: &DataFrame, name: &str) -> Option<Vec<f64>> {
    let c = df.column(name).ok()?.cast(&DataType::Float64).ok()?;
    Some(
        c.f64()
            .ok()?
            .iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect(),
    )
}

fn col_bool(df: &DataFrame, name: &str) -> Option<Vec<bool>> {
    Some(
        df.column(name)
            .ok()?
            .bool()
            .ok()?
            .iter()
            .map(|v| v.unwrap_or(false))
            .collect(),
    )
}

fn col_str(df: &DataFrame, name: &str) -> Option<Vec<String>> {
    Some(
        df.column(name)
            .ok()?
            .str()
            .ok()?
            .iter()
            .map(|v| v.unwrap_or("").to_string())
            .collect(),
    )
}

fn front_metrics(a: &Artefacts, out: &mut Vec<Metric>) {
    let Some(m) = a.spec.params.get("m").and_then(|v| v.as_f64()) else {
        return;
    };
    let scope = format!("m={}", crate::config::mass_label(m));
    let mut push = |name: String, value: f64| {
        out.push(Metric {
            scope: scope.clone(),
            mass: Some(m),
            name,
            value,
            ci: None,
        })
    };
    if let Some(s) = a.json.get("summary") {
        let num = |k: &str| s.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
        push("front hypervolume".into(), num("hypervolume"));
        push("front size".into(), num("size"));
    }
    let Some(df) = a.frames.get("front") else {
        return;
    };
    for (flag, label) in [("u_opt", "U-optimal"), ("cot_opt", "COT-optimal")] {
        let row = col_bool(df, flag).and_then(|f| f.iter().position(|&b| b));
        for q in ORGANISM_QUANTITIES {
            let v = match (row, col_f64(df, q)) {
                (Some(r), Some(c)) => c[r],
                (None, Some(_)) => f64::NAN,
                (_, None) => continue,
            };
            push(format!("{label} {q}"), v);
        }
    }
    for q in ["U", "COT"] {
        if let Some(c) = col_f64(df, q) {
            let finite = c.iter().copied().filter(|v| v.is_finite());
            let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(v), h.max(v))
            });
            let ok = lo.is_finite();
            push(format!("Π min {q}"), if ok { lo } else { f64::NAN });
            push(format!("Π max {q}"), if ok { hi } else { f64::NAN });
        }
    }
}

fn allometry_metrics(a: &Artefacts, out: &mut Vec<Metric>) {
    let Some(df) = a.frames.get("fits") else {
        return;
    };
    let (Some(opt), Some(q), Some(seg), Some(b), Some(lo), Some(hi)) = (
        col_str(df, "optimum"),
        col_str(df, "quantity"),
        col_str(df, "segment"),
        col_f64(df, "exponent"),
        col_f64(df, "exponent_lo"),
        col_f64(df, "exponent_hi"),
    ) else {
        return;
    };
    for i in 0..df.height() {
        out.push(Metric {
            scope: OVERALL.into(),
            mass: None,
            name: format!("exponent {} ({}, {})", q[i], opt[i], seg[i]),
            value: b[i],
            ci: Some((lo[i], hi[i])),
        });
    }
}

fn similarity_metrics(a: &Artefacts, out: &mut Vec<Metric>) {
    let Some(df) = a.frames.get("matches") else {
        return;
    };
    let (Some(outline), Some(species), Some(s)) = (
        col_str(df, "outline"),
        col_str(df, "species"),
        col_f64(df, "S"),
    ) else {
        return;
    };
    for i in 0..df.height() {
        out.push(Metric {
            scope: OVERALL.into(),
            mass: None,
            name: format!("S {} ({})", species[i], outline[i]),
            value: s[i],
            ci: None,
        });
    }
}

/// Every metric of `run`, keyed by (scope, name).
pub fn run_metrics(
    store: &Store,
    run: &RunRecord,
) -> Result<BTreeMap<(String, String), Metric>, AuditError> {
    let mut v = Vec::new();
    for e in run.instances.iter().filter(|e| is_done(e)) {
        if !matches!(e.kind.as_str(), "front" | "allometry" | "similarity") {
            continue;
        }
        let Some(fp) = &e.fingerprint else { continue };
        let m = store.read_manifest(fp).map_err(|err| {
            AuditError::Lineage(format!(
                "{} of run {} is not in the store (removed by gc?): {err}",
                e.id, run.id
            ))
        })?;
        let a = store.load(&m)?;
        match e.kind.as_str() {
            "front" => front_metrics(&a, &mut v),
            "allometry" => allometry_metrics(&a, &mut v),
            _ => similarity_metrics(&a, &mut v),
        }
    }
    Ok(v.into_iter().map(|m| (m.key(), m)).collect())
}
