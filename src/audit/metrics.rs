//! The study's headline numbers of one run, read from its stored artefacts (schemas in
//! docs/stages.md), for `swimopt diff`. A kind missing from the run contributes nothing.
//!
//! * per mass, from `front[m]` ([`crate::stages::spread::front_metrics`]): the U-optimal and
//!   COT-optimal organisms' every quantity of Figs. 2 and S12 (`Re`, `U`, `COT`, `T`,
//!   `hT_total_over_L`, `mu_max`, `U_over_L`, `stride_over_L`, `vr_max`, `L`, `D_over_L`,
//!   `B_over_L`); Π(m)'s size, its hypervolume (`summary.json`) and its range of U and COT;
//!   each with its spread over the seeds (`summary.seed_spread`) when the run stored one;
//! * overall, from `allometry`'s `fits`: every power-law exponent with its confidence interval
//!   and its spread over the seeds (`seed_spread`);
//! * overall, from `similarity`'s `matches`: the best S per outline (species), with its spread
//!   over the seeds (`seed_spread`).

use super::runs::is_done;
use super::AuditError;
use crate::pipeline::record::RunRecord;
use crate::pipeline::stage::Artefacts;
use crate::pipeline::store::Store;
use crate::stages::spread::{self, Spread};
use std::collections::BTreeMap;

/// Scope of the metrics that are not per mass.
pub const OVERALL: &str = "overall";

/// The organism quantities reported for each optimum: every quantity Figs. 2 and S12 plot.
pub const ORGANISM_QUANTITIES: [&str; 12] = spread::OPTIMUM_QUANTITIES;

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
    /// Its spread over the seeds (`front[m]`'s `summary.seed_spread`), if stored.
    pub spread: Option<Spread>,
}

impl Metric {
    /// The key metrics are matched by across runs.
    pub fn key(&self) -> (String, String) {
        (self.scope.clone(), self.name.clone())
    }
}

use crate::pipeline::frame::{try_f64s as col_f64, try_strs as col_str};

fn front_metrics(a: &Artefacts, out: &mut Vec<Metric>) {
    let Some(m) = crate::stages::ids::mass_param(&a.spec) else {
        return;
    };
    let scope = format!("m={}", crate::config::mass_label(m));
    let summary = a.json.get("summary");
    let spread = summary.and_then(|s| s.get("seed_spread"));
    let num = |k: &str| {
        summary
            .and_then(|s| s.get(k))
            .and_then(|v| v.as_f64())
            .unwrap_or(f64::NAN)
    };
    let Some(df) = a.frames.get("front") else {
        // A summary without its frame (not written by any version): the two summary numbers.
        if summary.is_some() {
            for (name, v) in [
                ("front hypervolume", num("hypervolume")),
                ("front size", num("size")),
            ] {
                out.push(Metric {
                    scope: scope.clone(),
                    mass: Some(m),
                    name: name.into(),
                    value: v,
                    ci: None,
                    spread: None,
                });
            }
        }
        return;
    };
    let head = summary.map(|_| (num("hypervolume"), num("size")));
    for (name, value) in spread::front_metrics(df, head) {
        let spread = spread
            .and_then(|s| s.get(&name))
            .and_then(spread::Spread::from_json);
        out.push(Metric {
            scope: scope.clone(),
            mass: Some(m),
            name,
            value,
            ci: None,
            spread,
        });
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
    // The exponents' seed spread, by (optimum, quantity, segment).
    let spread = seed_spread_frame(a, &["optimum", "quantity", "segment"], "exponent");
    for i in 0..df.height() {
        let key = format!("{}\u{0}{}\u{0}{}", opt[i], q[i], seg[i]);
        out.push(Metric {
            scope: OVERALL.into(),
            mass: None,
            name: format!("exponent {} ({}, {})", q[i], opt[i], seg[i]),
            value: b[i],
            ci: Some((lo[i], hi[i])),
            spread: spread.get(&key).copied(),
        });
    }
}

/// A stage's `seed_spread` frame: key columns joined by NUL → the spread of `<prefix>_min`,
/// `<prefix>_max`, `n_seeds` (empty when the artefact is absent).
fn seed_spread_frame(a: &Artefacts, keys: &[&str], prefix: &str) -> BTreeMap<String, Spread> {
    let mut out = BTreeMap::new();
    let Some(df) = a.frames.get("seed_spread") else {
        return out;
    };
    let cols: Option<Vec<Vec<String>>> = keys.iter().map(|k| col_str(df, k)).collect();
    let (Some(cols), Some(lo), Some(hi), Some(n)) = (
        cols,
        col_f64(df, &format!("{prefix}_min")),
        col_f64(df, &format!("{prefix}_max")),
        col_f64(df, "n_seeds"),
    ) else {
        return out;
    };
    for i in 0..df.height() {
        let key: Vec<&str> = cols.iter().map(|c| c[i].as_str()).collect();
        out.insert(
            key.join("\u{0}"),
            Spread {
                min: lo[i],
                max: hi[i],
                n_seeds: n[i] as usize,
            },
        );
    }
    out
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
    let spread = seed_spread_frame(a, &["outline"], "S");
    for i in 0..df.height() {
        out.push(Metric {
            scope: OVERALL.into(),
            mass: None,
            name: format!("S {} ({})", species[i], outline[i]),
            value: s[i],
            ci: None,
            spread: spread.get(&outline[i]).copied(),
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
