//! `allometry`: the scaling of the optimal organisms with body mass (§4, Figs. 2 and S12).
//!
//! * `optima`: for every mass and every quantity of Figs. 2 and S12, the value of the U-optimal
//!   and of the COT-optimal organism of Π(m) and the range of Π(m).
//! * `transitions`: the transition regions (R_T)_U-opt and (R_T)_COT-opt. Rule (`below_re_cr`):
//!   a mass is a transition mass of an optimum when that optimum swims with
//!   `(1 − rt_margin) Re_cr ≤ Re ≤ Re_cr` (just below the critical Reynolds number, to stay
//!   laminar); R_T is the closed mass interval from the smallest to the largest transition mass
//!   (every mass inside it counts as in R_T). No transition mass: no R_T.
//! * `fits`: log10–log10 least-squares power laws q = a m^b per optimum and quantity, on the
//!   masses below R_T and on those above it (masses in R_T are in neither), or on all masses
//!   (`segment = all`) when there is no R_T. Values that are not finite and positive are left
//!   out. Confidence intervals of b and log10 a from Student's t with n − 2 degrees of freedom
//!   at `stages.allometry.confidence` ([`super::stats`]); the prefactor interval is
//!   10^(log10 a ± half-width). R² of the log–log fit.
//! * `seed_spread`: per fit, the spread over the seeds of the exponent: each seed's own optima
//!   (`front[m]`'s `seed_optima`) fitted on the same segments (Π's R_T).
//! * `empirical`: the fitted U, COT and L laws next to the empirical laws L = 0.443 m^0.321
//!   (and its inverse form m = 12.62 L^3.11, i.e. L = 12.62^(−1/3.11) m^(1/3.11)),
//!   U = 0.50 m^0.27 and COT = 0.33 m^−0.24, with whether the empirical exponent lies in the
//!   fit's interval and the mean log10 ratio of the optimal organisms to the law over the
//!   segment's masses.

use super::common::{bools, f64s, FrameBuilder};
use super::stats::{fit_line, LineFit};
use crate::config::schema::AllometryStage;
use crate::config::ResolvedConfig;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::ids::{input_mass, per_mass_inputs};
use polars_core::prelude::DataFrame;

/// The quantities of Figs. 2 and S12 (C20 column names of the front): those reported for each
/// optimum of `front[m]`.
pub use super::spread::OPTIMUM_QUANTITIES as QUANTITIES;

/// The two optima, by the name of the front's marker column.
pub const OPTIMA: [&str; 2] = ["u_opt", "cot_opt"];

/// The empirical laws compared: (quantity, label, prefactor, exponent).
pub fn empirical_laws() -> [(&'static str, &'static str, f64, f64); 4] {
    [
        ("L", "L = 0.443 m^0.321", 0.443, 0.321),
        (
            "L",
            "m = 12.62 L^3.11",
            12.62f64.powf(-1.0 / 3.11),
            1.0 / 3.11,
        ),
        ("U", "U = 0.50 m^0.27", 0.50, 0.27),
        ("COT", "COT = 0.33 m^-0.24", 0.33, -0.24),
    ]
}

/// The allometry stage.
pub struct Allometry;

impl Stage<ResolvedConfig> for Allometry {
    crate::stage_kind!("allometry");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let mut s = InstanceSpec::new("allometry", &[]).param(cfg, "stages.allometry");
        s = per_mass_inputs(s, "front", &cfg.masses);
        vec![s]
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let settings: AllometryStage = ctx.param("stages.allometry")?;
        let mut fronts: Vec<(f64, &DataFrame)> = Vec::new();
        for a in inputs.of_kind("front") {
            let m = input_mass(a)?;
            fronts.push((m, a.frame("front")?));
        }
        fronts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let table = OptimaTable::from_fronts(&fronts)?;
        let analysis = table.analyse(&settings);
        let mut seed_optima: Vec<(f64, Option<&DataFrame>)> = Vec::new();
        for a in inputs.of_kind("front") {
            seed_optima.push((input_mass(a)?, a.frames.get("seed_optima")));
        }
        seed_optima.sort_by(|a, b| a.0.total_cmp(&b.0));
        let per_seed = SeedSeries::from_seed_optima(&seed_optima)?;
        let spread = analysis.seed_exponents(&table.m, &per_seed, settings.confidence);
        Ok(Outputs::default()
            .frame("optima", table.frame()?)
            .frame("transitions", analysis.transitions_frame()?)
            .frame("fits", analysis.fits_frame()?)
            .frame("seed_spread", analysis.seed_spread_frame(&spread)?)
            .frame("empirical", analysis.empirical_frame(&table)?))
    }
}

/// Per mass (ascending) and quantity: the U-optimal and COT-optimal values and Π's range.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimaTable {
    pub m: Vec<f64>,
    /// `values[q][k][i]`: quantity `QUANTITIES[q]`, `k` = 0 u_opt, 1 cot_opt, 2 min, 3 max.
    pub values: Vec<[Vec<f64>; 4]>,
}

impl OptimaTable {
    /// From the front frames (mass ascending). An empty front gives NaN.
    pub fn from_fronts(fronts: &[(f64, &DataFrame)]) -> Result<Self, StageError> {
        let mut values: Vec<[Vec<f64>; 4]> =
            QUANTITIES.iter().map(|_| Default::default()).collect();
        for (_, df) in fronts {
            let marks = [bools(df, OPTIMA[0])?, bools(df, OPTIMA[1])?];
            for (q, name) in QUANTITIES.iter().enumerate() {
                let v = f64s(df, name)?;
                for (k, mark) in marks.iter().enumerate() {
                    let val = mark.iter().position(|&b| b).map_or(f64::NAN, |i| v[i]);
                    values[q][k].push(val);
                }
                let finite = v.iter().copied().filter(|x| x.is_finite());
                let lo = finite.clone().fold(f64::INFINITY, f64::min);
                let hi = finite.fold(f64::NEG_INFINITY, f64::max);
                values[q][2].push(if lo.is_finite() { lo } else { f64::NAN });
                values[q][3].push(if hi.is_finite() { hi } else { f64::NAN });
            }
        }
        Ok(Self {
            m: fronts.iter().map(|f| f.0).collect(),
            values,
        })
    }

    /// The series of one optimum (`k` = 0 u_opt, 1 cot_opt) of a quantity.
    pub fn series(&self, quantity: &str, k: usize) -> &[f64] {
        let q = QUANTITIES
            .iter()
            .position(|&n| n == quantity)
            .expect("a known quantity");
        &self.values[q][k]
    }

    /// Long format: `m`, `quantity`, `u_opt`, `cot_opt`, `min`, `max`.
    pub fn frame(&self) -> Result<DataFrame, StageError> {
        let (mut m, mut q, mut cols) = (Vec::new(), Vec::new(), [vec![], vec![], vec![], vec![]]);
        for (i, &mass) in self.m.iter().enumerate() {
            for (j, name) in QUANTITIES.iter().enumerate() {
                m.push(mass);
                q.push(name.to_string());
                for (col, series) in cols.iter_mut().zip(&self.values[j]) {
                    col.push(series[i]);
                }
            }
        }
        let [a, b, c, d] = cols;
        FrameBuilder::new()
            .f64("m", m)
            .str("quantity", q)
            .f64("u_opt", a)
            .f64("cot_opt", b)
            .f64("min", c)
            .f64("max", d)
            .build()
    }

    /// Transition regions and fits.
    pub fn analyse(&self, s: &AllometryStage) -> Analysis {
        let mut out = Analysis::default();
        for (k, optimum) in OPTIMA.iter().enumerate() {
            let rt = transition_region(&self.m, self.series("Re", k), s.re_cr, s.rt_margin);
            out.transitions.push((
                optimum,
                rt,
                self.m.iter().filter(|&&m| in_rt(m, rt)).count(),
            ));
            for quantity in QUANTITIES {
                for (segment, fit) in
                    segment_fits(&self.m, self.series(quantity, k), rt, s.confidence)
                {
                    out.fits.push(PowerFit {
                        optimum,
                        quantity,
                        segment,
                        fit,
                    });
                }
            }
        }
        out
    }
}

/// Per seed, the series of its own optima (`front[m]`'s `seed_optima`) over the masses:
/// `series[seed][q][k][i]`, quantity `QUANTITIES[q]`, `k` = 0 u_opt, 1 cot_opt, mass `i`
/// (ascending; NaN where that seed has no optimum or the front no `seed_optima`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SeedSeries {
    pub series: std::collections::BTreeMap<u64, Vec<[Vec<f64>; 2]>>,
}

impl SeedSeries {
    /// From each mass's `seed_optima` frame (mass ascending; `None` for a front without one).
    pub fn from_seed_optima(fronts: &[(f64, Option<&DataFrame>)]) -> Result<Self, StageError> {
        let n = fronts.len();
        let mut out = Self::default();
        for (i, (_, df)) in fronts.iter().enumerate() {
            let Some(df) = df else { continue };
            let seeds: Vec<u64> = df
                .column("seed")?
                .cast(&polars_core::prelude::DataType::UInt64)?
                .u64()?
                .into_no_null_iter()
                .collect();
            let optimum: Vec<String> = df
                .column("optimum")?
                .str()?
                .iter()
                .map(|v| v.unwrap_or("").to_string())
                .collect();
            for (q, name) in QUANTITIES.iter().enumerate() {
                let v = f64s(df, name)?;
                for (r, &seed) in seeds.iter().enumerate() {
                    let k = match optimum[r].as_str() {
                        "U" => 0,
                        "COT" => 1,
                        _ => continue,
                    };
                    let e = out.series.entry(seed).or_insert_with(|| {
                        QUANTITIES
                            .iter()
                            .map(|_| [vec![f64::NAN; n], vec![f64::NAN; n]])
                            .collect()
                    });
                    e[q][k][i] = v[r];
                }
            }
        }
        Ok(out)
    }
}

impl Analysis {
    /// The spread over the seeds of every fit's exponent: each seed's own optima fitted on the
    /// same segments (the union's R_T), in `fits` order.
    pub fn seed_exponents(
        &self,
        m: &[f64],
        seeds: &SeedSeries,
        confidence: f64,
    ) -> Vec<crate::stages::spread::Spread> {
        self.fits
            .iter()
            .map(|p| {
                let k = OPTIMA.iter().position(|&o| o == p.optimum).unwrap_or(0);
                let q = QUANTITIES
                    .iter()
                    .position(|&n| n == p.quantity)
                    .unwrap_or(0);
                let rt = self
                    .transitions
                    .iter()
                    .find(|t| t.0 == p.optimum)
                    .and_then(|t| t.1);
                crate::stages::spread::Spread::of(seeds.series.values().map(|s| {
                    segment_fits(m, &s[q][k], rt, confidence)
                        .into_iter()
                        .find(|(seg, _)| *seg == p.segment)
                        .and_then(|(_, f)| f.line.map(|l| l.slope))
                        .unwrap_or(f64::NAN)
                }))
            })
            .collect()
    }

    /// A frame builder with the fits' key columns `optimum`, `quantity`, `segment`.
    fn keys(&self) -> FrameBuilder {
        let f = &self.fits;
        FrameBuilder::new()
            .column_of("optimum", f, |p| p.optimum.to_string())
            .column_of("quantity", f, |p| p.quantity.to_string())
            .column_of("segment", f, |p| p.segment.to_string())
    }

    /// `optimum`, `quantity`, `segment` (as `fits`), `exponent_min`, `exponent_max`,
    /// `n_seeds` (u64): the spread of the exponent over the seeds.
    pub fn seed_spread_frame(
        &self,
        spread: &[crate::stages::spread::Spread],
    ) -> Result<DataFrame, StageError> {
        self.keys()
            .column_of("exponent_min", spread, |s| s.min)
            .column_of("exponent_max", spread, |s| s.max)
            .column_of("n_seeds", spread, |s| s.n_seeds as u64)
            .build()
    }
}

fn in_rt(m: f64, rt: Option<[f64; 2]>) -> bool {
    rt.is_some_and(|[lo, hi]| m >= lo && m <= hi)
}

/// R_T of one optimum: the hull of the masses whose optimum has
/// `(1 − margin) re_cr ≤ Re ≤ re_cr`, or `None`.
pub fn transition_region(m: &[f64], re: &[f64], re_cr: f64, margin: f64) -> Option<[f64; 2]> {
    let lo_re = (1.0 - margin) * re_cr;
    let hits: Vec<f64> = m
        .iter()
        .zip(re)
        .filter(|(_, &r)| r >= lo_re && r <= re_cr)
        .map(|(&m, _)| m)
        .collect();
    let lo = hits.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = hits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (!hits.is_empty()).then_some([lo, hi])
}

/// A power-law fit on one segment.
#[derive(Debug, Clone)]
pub struct SegmentFit {
    pub m_min: f64,
    pub m_max: f64,
    pub line: Option<LineFit>,
}

/// The log–log fits of `q(m)` below and above `rt` (or over all masses without R_T).
pub fn segment_fits(
    m: &[f64],
    q: &[f64],
    rt: Option<[f64; 2]>,
    confidence: f64,
) -> Vec<(&'static str, SegmentFit)> {
    type Keep = Box<dyn Fn(f64) -> bool>;
    let segments: Vec<(&'static str, Keep)> = match rt {
        Some([lo, hi]) => vec![
            ("below", Box::new(move |x| x < lo)),
            ("above", Box::new(move |x| x > hi)),
        ],
        None => vec![("all", Box::new(|_| true))],
    };
    segments
        .into_iter()
        .map(|(name, keep)| {
            let (xs, ys): (Vec<f64>, Vec<f64>) = m
                .iter()
                .zip(q)
                .filter(|(&m, &v)| keep(m) && v.is_finite() && v > 0.0 && m > 0.0)
                .map(|(&m, &v)| (m.log10(), v.log10()))
                .unzip();
            let m_min = xs.iter().copied().fold(f64::INFINITY, f64::min);
            let m_max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (
                name,
                SegmentFit {
                    m_min: if xs.is_empty() {
                        f64::NAN
                    } else {
                        10f64.powf(m_min)
                    },
                    m_max: if xs.is_empty() {
                        f64::NAN
                    } else {
                        10f64.powf(m_max)
                    },
                    line: fit_line(&xs, &ys, confidence),
                },
            )
        })
        .collect()
}

/// One row of `fits`.
#[derive(Debug, Clone)]
pub struct PowerFit {
    pub optimum: &'static str,
    pub quantity: &'static str,
    pub segment: &'static str,
    pub fit: SegmentFit,
}

/// The transitions and fits of both optima.
#[derive(Debug, Clone, Default)]
pub struct Analysis {
    /// (optimum, R_T, masses in R_T).
    pub transitions: Vec<(&'static str, Option<[f64; 2]>, usize)>,
    pub fits: Vec<PowerFit>,
}

impl Analysis {
    /// The fit of (optimum, quantity, segment), if any.
    pub fn fit(&self, optimum: &str, quantity: &str, segment: &str) -> Option<&PowerFit> {
        self.fits
            .iter()
            .find(|f| f.optimum == optimum && f.quantity == quantity && f.segment == segment)
    }

    /// `optimum`, `found`, `m_lo`, `m_hi`, `n_masses`.
    pub fn transitions_frame(&self) -> Result<DataFrame, StageError> {
        let t = &self.transitions;
        FrameBuilder::new()
            .column_of("optimum", t, |x| x.0.to_string())
            .column_of("found", t, |x| x.1.is_some())
            .column_of("m_lo", t, |x| x.1.map_or(f64::NAN, |r| r[0]))
            .column_of("m_hi", t, |x| x.1.map_or(f64::NAN, |r| r[1]))
            .column_of("n_masses", t, |x| x.2 as u64)
            .build()
    }

    /// `optimum`, `quantity`, `segment`, `n`, `m_min`, `m_max`, `exponent`, `exponent_lo`,
    /// `exponent_hi`, `prefactor`, `prefactor_lo`, `prefactor_hi`, `r2`.
    pub fn fits_frame(&self) -> Result<DataFrame, StageError> {
        let f = &self.fits;
        let get = |g: &dyn Fn(&LineFit) -> f64| -> Vec<f64> {
            f.iter()
                .map(|p| p.fit.line.as_ref().map_or(f64::NAN, g))
                .collect()
        };
        self.keys()
            .column_of("n", f, |p| p.fit.line.as_ref().map_or(0, |l| l.n as u64))
            .column_of("m_min", f, |p| p.fit.m_min)
            .column_of("m_max", f, |p| p.fit.m_max)
            .f64("exponent", get(&|l| l.slope))
            .f64("exponent_lo", get(&|l| l.slope - l.slope_half_width))
            .f64("exponent_hi", get(&|l| l.slope + l.slope_half_width))
            .f64("prefactor", get(&|l| 10f64.powf(l.intercept)))
            .f64(
                "prefactor_lo",
                get(&|l| 10f64.powf(l.intercept - l.intercept_half_width)),
            )
            .f64(
                "prefactor_hi",
                get(&|l| 10f64.powf(l.intercept + l.intercept_half_width)),
            )
            .f64("r2", get(&|l| l.r2))
            .build()
    }

    /// `optimum`, `segment`, `quantity`, `law`, `law_prefactor`, `law_exponent`, `exponent`,
    /// `exponent_lo`, `exponent_hi`, `law_exponent_in_ci`, `mean_log10_ratio`.
    pub fn empirical_frame(&self, table: &OptimaTable) -> Result<DataFrame, StageError> {
        let mut fb = EmpiricalRows::default();
        for (k, optimum) in OPTIMA.iter().enumerate() {
            for (quantity, law, a, b) in empirical_laws() {
                let q = table.series(quantity, k);
                for p in self
                    .fits
                    .iter()
                    .filter(|p| p.optimum == *optimum && p.quantity == quantity)
                {
                    let (lo, hi) = (p.fit.m_min, p.fit.m_max);
                    let ratios: Vec<f64> = table
                        .m
                        .iter()
                        .zip(q)
                        .filter(|(&m, &v)| m >= lo && m <= hi && v.is_finite() && v > 0.0)
                        .map(|(&m, &v)| (v / (a * m.powf(b))).log10())
                        .collect();
                    let line = p.fit.line.as_ref();
                    let e = line.map_or(f64::NAN, |l| l.slope);
                    let h = line.map_or(f64::NAN, |l| l.slope_half_width);
                    fb.optimum.push(optimum.to_string());
                    fb.segment.push(p.segment.to_string());
                    fb.quantity.push(quantity.to_string());
                    fb.law.push(law.to_string());
                    fb.law_prefactor.push(a);
                    fb.law_exponent.push(b);
                    fb.exponent.push(e);
                    fb.exponent_lo.push(e - h);
                    fb.exponent_hi.push(e + h);
                    fb.in_ci.push((b - e).abs() <= h);
                    fb.ratio.push(if ratios.is_empty() {
                        f64::NAN
                    } else {
                        ratios.iter().sum::<f64>() / ratios.len() as f64
                    });
                }
            }
        }
        FrameBuilder::new()
            .str("optimum", fb.optimum)
            .str("segment", fb.segment)
            .str("quantity", fb.quantity)
            .str("law", fb.law)
            .f64("law_prefactor", fb.law_prefactor)
            .f64("law_exponent", fb.law_exponent)
            .f64("exponent", fb.exponent)
            .f64("exponent_lo", fb.exponent_lo)
            .f64("exponent_hi", fb.exponent_hi)
            .bool("law_exponent_in_ci", fb.in_ci)
            .f64("mean_log10_ratio", fb.ratio)
            .build()
    }
}

#[derive(Default)]
struct EmpiricalRows {
    optimum: Vec<String>,
    segment: Vec<String>,
    quantity: Vec<String>,
    law: Vec<String>,
    law_prefactor: Vec<f64>,
    law_exponent: Vec<f64>,
    exponent: Vec<f64>,
    exponent_lo: Vec<f64>,
    exponent_hi: Vec<f64>,
    in_ci: Vec<bool>,
    ratio: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Synthetic optima: power laws with a jump across a transition band of masses
    /// [1, 10] where Re sits just below Re_cr.
    fn synthetic() -> OptimaTable {
        let m: Vec<f64> = (0..37)
            .map(|i| 10f64.powf(-3.0 + 0.25 * i as f64))
            .collect();
        let mut values: Vec<[Vec<f64>; 4]> =
            QUANTITIES.iter().map(|_| Default::default()).collect();
        for &mass in &m {
            let re = if mass < 1.0 {
                1e4 * mass
            } else if mass <= 10.0 {
                4.95e5
            } else {
                1e7 * mass.sqrt()
            };
            let u = if mass < 1.0 {
                0.3 * mass.powf(0.2)
            } else {
                2.0 * mass.powf(0.4)
            };
            for (q, name) in QUANTITIES.iter().enumerate() {
                let v = match *name {
                    "Re" => re,
                    "U" => u,
                    _ => 0.7 * mass.powf(0.1),
                };
                values[q][0].push(v);
                values[q][1].push(v);
                values[q][2].push(0.5 * v);
                values[q][3].push(2.0 * v);
            }
        }
        OptimaTable { m, values }
    }

    #[test]
    fn power_laws_with_a_jump_recover_exponents_and_transition() {
        let t = synthetic();
        let a = t.analyse(&AllometryStage::default());
        for (opt, rt, n) in &a.transitions {
            let [lo, hi] = rt.expect("a transition");
            assert!(
                (lo - 1.0).abs() < 1e-12 && (hi - 10.0).abs() < 1e-9,
                "{opt}: {lo} {hi}"
            );
            assert_eq!(*n, 5);
        }
        let below = a.fit("u_opt", "U", "below").unwrap().fit.line.unwrap();
        let above = a.fit("cot_opt", "U", "above").unwrap().fit.line.unwrap();
        assert!(
            (below.slope - 0.2).abs() < 1e-12 && (10f64.powf(below.intercept) - 0.3).abs() < 1e-12
        );
        assert!(
            (above.slope - 0.4).abs() < 1e-12 && (10f64.powf(above.intercept) - 2.0).abs() < 1e-11
        );
        assert!((below.r2 - 1.0).abs() < 1e-12 && below.n == 12 && above.n == 20);
        let df = a.fits_frame().unwrap();
        assert_eq!(df.height(), 2 * QUANTITIES.len() * 2);
        let e = a.empirical_frame(&t).unwrap();
        assert_eq!(e.height(), 2 * 4 * 2);
    }

    #[test]
    fn without_a_transition_one_fit_covers_all_masses() {
        let m = [0.01, 0.1, 1.0, 10.0];
        let re = [1e3, 1e4, 1e6, 1e7];
        assert_eq!(transition_region(&m, &re, 5e5, 0.5), None);
        let q: Vec<f64> = m.iter().map(|m: &f64| 3.0 * m.powf(-0.5)).collect();
        let fits = segment_fits(&m, &q, None, 0.95);
        assert_eq!(fits.len(), 1);
        assert_eq!(fits[0].0, "all");
        assert!((fits[0].1.line.unwrap().slope + 0.5).abs() < 1e-12);
    }
}
