//! The seed spread of the per-mass results (issue 21, point 3), and the per-mass metrics that
//! `swimopt diff` reports, defined once here for both.
//!
//! Π(m) is the non-dominated union of the MO-CMA-ES runs of every seed. Each seed's own front
//! (the non-dominated feasible set of *that seed's* final population: the rows of the merged
//! population whose `seed` column holds it, with the same candidate rule as Π) has its own
//! U-optimal and COT-optimal organism and its own value of every per-mass metric. The spread of
//! a metric is its minimum and maximum over the seeds whose value is finite, and the number of
//! those seeds; one seed gives a zero-width spread (min = max).
//!
//! Every metric of a seed is computed exactly as Π(m)'s, on that seed's front, its
//! hypervolume included: with `optimiser.reference_point.policy: nadir_margin` each seed front
//! gets its own nadir-based reference point, as Π gets its own. The spread is meant as the noise
//! of the statistic Π's value is, and Π's reference point moves with the seeds too (a common
//! reference would give a narrow spread that misses that part of the noise; Fig. S8(b) and the
//! convergence study, which compare levels, use one reference per mass instead).

use super::common::fail;
use super::front::pareto_front;
use crate::config::schema::ReferencePoint;
use crate::pipeline::stage::StageError;
use polars_core::prelude::*;
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;

/// The quantities reported for each optimum: every quantity Figs. 2 and S12 plot (C20 column
/// names of the front); `allometry` fits the same list.
pub const OPTIMUM_QUANTITIES: [&str; 12] = [
    "Re",
    "U",
    "COT",
    "T",
    "hT_total_over_L",
    "mu_max",
    "U_over_L",
    "stride_over_L",
    "vr_max",
    "L",
    "D_over_L",
    "B_over_L",
];

/// The two optima: marker column of the front, metric-name prefix, `optimum` label in
/// `seed_optima`.
pub const OPTIMA: [(&str, &str, &str); 2] = [
    ("u_opt", "U-optimal", "U"),
    ("cot_opt", "COT-optimal", "COT"),
];

use crate::pipeline::frame::try_f64s as col_f64;

fn first_true(df: &DataFrame, name: &str) -> Option<Option<usize>> {
    let c = df.column(name).ok()?.bool().ok()?;
    Some(c.iter().position(|b| b == Some(true)))
}

/// The per-mass metrics of one front, by name, in a fixed order: `front hypervolume` and
/// `front size` (when `summary` = (hypervolume, size) is given), `U-optimal <q>` and
/// `COT-optimal <q>` for every q of [`OPTIMUM_QUANTITIES`] the frame has (NaN for an empty
/// front), and `Π min U`, `Π max U`, `Π min COT`, `Π max COT` (over the finite values; NaN when
/// none). `front` has the columns of `front[m]`'s `front` (`u_opt`, `cot_opt` marking the
/// optima). Columns the frame lacks are left out, so artefacts of older versions still read.
pub fn front_metrics(front: &DataFrame, summary: Option<(f64, f64)>) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    if let Some((hv, size)) = summary {
        out.push(("front hypervolume".to_string(), hv));
        out.push(("front size".to_string(), size));
    }
    for (flag, label, _) in OPTIMA {
        let Some(row) = first_true(front, flag) else {
            continue;
        };
        for q in OPTIMUM_QUANTITIES {
            let Some(c) = col_f64(front, q) else { continue };
            out.push((format!("{label} {q}"), row.map_or(f64::NAN, |r| c[r])));
        }
    }
    for q in ["U", "COT"] {
        let Some(c) = col_f64(front, q) else { continue };
        let finite = c.iter().copied().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
        let ok = lo.is_finite();
        out.push((format!("Π min {q}"), if ok { lo } else { f64::NAN }));
        out.push((format!("Π max {q}"), if ok { hi } else { f64::NAN }));
    }
    out
}

/// The spread of one metric over the seeds (serialised as [`Spread::to_json`]'s object; NaN
/// as null).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Spread {
    /// Smallest value over the seeds with a finite value (NaN when there is none).
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Seeds with a finite value.
    pub n_seeds: usize,
}

impl Spread {
    /// The spread of `values` (non-finite values are left out).
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let (mut min, mut max, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0);
        for v in values.into_iter().filter(|v| v.is_finite()) {
            min = min.min(v);
            max = max.max(v);
            n += 1;
        }
        if n == 0 {
            (min, max) = (f64::NAN, f64::NAN);
        }
        Self {
            min,
            max,
            n_seeds: n,
        }
    }

    /// max − min (0 for one seed, NaN for none).
    pub fn width(&self) -> f64 {
        self.max - self.min
    }

    /// `{"min": …, "max": …, "n_seeds": …}` (NaN as null).
    pub fn to_json(&self) -> Value {
        let num = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
        json!({"min": num(self.min), "max": num(self.max), "n_seeds": self.n_seeds})
    }

    /// Read back [`Spread::to_json`]; `None` if it is not such an object.
    pub fn from_json(v: &Value) -> Option<Self> {
        let n = v.get("n_seeds")?.as_u64()? as usize;
        let num = |k: &str| v.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN);
        Some(Self {
            min: num("min"),
            max: num("max"),
            n_seeds: n,
        })
    }
}

/// What [`seed_spread`] returns.
#[derive(Debug, Clone)]
pub struct SeedSpread {
    /// The seeds of the merged population, ascending.
    pub seeds: Vec<u64>,
    /// One row per (seed, optimum): the population columns of each seed's U-optimal and
    /// COT-optimal organism plus `optimum` (`U` or `COT`); a seed with an empty front has none.
    pub optima: DataFrame,
    /// Metric name → spread over the seeds (every name of [`front_metrics`]).
    pub spread: BTreeMap<String, Spread>,
}

impl SeedSpread {
    /// The `seed_spread` object of `front[m]`'s summary.
    pub fn spread_json(&self) -> Value {
        let mut m = Map::new();
        for (k, s) in &self.spread {
            m.insert(k.clone(), s.to_json());
        }
        Value::Object(m)
    }
}

/// Each seed's own front of the merged population `pop` (candidates as Π: `ok`,
/// `viol_max ≤ tol`, U and COT finite), its optima and the spread of every per-mass metric,
/// each computed as Π's (`reference`: Π's reference-point rule, applied to the seed's front).
pub fn seed_spread(
    pop: &DataFrame,
    tol: f64,
    reference: &ReferencePoint,
) -> Result<SeedSpread, StageError> {
    let seed_col: Vec<u64> = pop
        .column("seed")?
        .cast(&DataType::UInt64)?
        .u64()?
        .iter()
        .map(|v| v.ok_or_else(|| fail("merged population: a null `seed`")))
        .collect::<Result<_, _>>()?;
    let mut seeds = seed_col.clone();
    seeds.sort_unstable();
    seeds.dedup();
    let mut values: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut names: Vec<String> = Vec::new();
    let mut optima: Option<DataFrame> = None;
    for &s in &seeds {
        let mask =
            BooleanChunked::from_iter_values("seed".into(), seed_col.iter().map(|&x| x == s));
        let sub = pop.filter(&mask)?;
        let (front, summary) = pareto_front(&sub, tol, reference)?;
        let hv = summary["hypervolume"].as_f64().unwrap_or(f64::NAN);
        for (name, v) in front_metrics(&front, Some((hv, front.height() as f64))) {
            if !values.contains_key(&name) {
                names.push(name.clone());
            }
            values.entry(name).or_default().push(v);
        }
        for (flag, _, label) in OPTIMA {
            let Some(Some(row)) = first_true(&front, flag) else {
                continue;
            };
            let mut r = front.slice(row as i64, 1).drop_many(["u_opt", "cot_opt"]);
            r.with_column(Column::new("optimum".into(), [label]))?;
            optima = Some(match optima {
                None => r,
                Some(acc) => acc.vstack(&r)?,
            });
        }
    }
    let optima = match optima {
        Some(mut df) => {
            df.rechunk_mut();
            df
        }
        None => empty_optima(pop)?,
    };
    let spread = names
        .into_iter()
        .map(|n| {
            let s = Spread::of(values[&n].iter().copied());
            (n, s)
        })
        .collect();
    Ok(SeedSpread {
        seeds,
        optima,
        spread,
    })
}

/// No optimum at all: the population's columns with no rows, plus `optimum`.
fn empty_optima(pop: &DataFrame) -> Result<DataFrame, StageError> {
    let mut df = pop.clear();
    df.with_column(Column::new("optimum".into(), Vec::<String>::new()))?;
    Ok(df)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_optimum_quantities_are_those_of_figs_2_and_s12() {
        assert_eq!(OPTIMUM_QUANTITIES, crate::stages::allometry::QUANTITIES);
        let mut plotted: Vec<&str> = crate::figures::fig2::FIG2_PANELS
            .iter()
            .chain(&crate::figures::figs12::FIGS12_PANELS)
            .map(|p| p.quantity)
            .collect();
        let mut ours = OPTIMUM_QUANTITIES.to_vec();
        plotted.sort_unstable();
        ours.sort_unstable();
        assert_eq!(plotted, ours);
    }

    #[test]
    fn the_spread_of_one_seed_has_zero_width() {
        let s = Spread::of([0.7]);
        assert_eq!((s.min, s.max, s.n_seeds), (0.7, 0.7, 1));
        assert_eq!(s.width(), 0.0);
        let s = Spread::of([f64::NAN, 2.0, 1.0, f64::INFINITY]);
        assert_eq!((s.min, s.max, s.n_seeds), (1.0, 2.0, 2));
        let none = Spread::of([f64::NAN]);
        assert_eq!(none.n_seeds, 0);
        assert_eq!(
            none.to_json(),
            json!({"min": null, "max": null, "n_seeds": 0})
        );
        assert_eq!(Spread::from_json(&s.to_json()), Some(s));
    }
}
