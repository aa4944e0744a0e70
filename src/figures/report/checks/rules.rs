//! The rules and helpers every check shares: how per-mass outcomes, parts and shares become a
//! verdict, the claim builder, number formatting and the series the checks read.

use super::study::{MassData, Opt, Organism, Study};
use super::{Cause, Claim, Verdict, WhyDiffers};
use serde_json::Value;
use std::collections::BTreeMap;

/// The share of masses at which an "at every m" condition must hold for *partly*.
pub const PARTLY_FRACTION: f64 = 0.75;

/// The paper's mass range \[kg\].
pub const PAPER_MASS_RANGE: [f64; 2] = [1e-3, 1e6];

/// The verdict of an "at every m" condition from its per-mass outcomes.
pub fn every_mass(pass: &[bool]) -> Verdict {
    let k = pass.iter().filter(|&&p| p).count();
    share(k, pass.len(), 1.0, PARTLY_FRACTION)
}

/// `k` of `n` cases hold: *reproduced* at a share ≥ `full`, *partly* at ≥ `partly`, else *not
/// reproduced*; *not testable* without cases.
pub fn share(k: usize, n: usize, full: f64, partly: f64) -> Verdict {
    if n == 0 {
        return Verdict::NotTestable;
    }
    let f = k as f64 / n as f64;
    graded(true, f >= full, f >= partly)
}

/// The ladder every graded rule ends in: *not testable* unless `testable`, else *reproduced* if
/// `reproduced`, *partly* if `partly`, else *not reproduced*.
pub fn graded(testable: bool, reproduced: bool, partly: bool) -> Verdict {
    if !testable {
        Verdict::NotTestable
    } else if reproduced {
        Verdict::Reproduced
    } else if partly {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    }
}

/// A graded number, smaller is better: *reproduced* at `x ≤ full`, *partly* at `x ≤ partly`,
/// else *not reproduced*; *not testable* for a non-finite `x`.
pub fn at_most(x: f64, full: f64, partly: f64) -> Verdict {
    graded(x.is_finite(), x <= full, x <= partly)
}

/// A graded number, larger is better (see [`at_most`]).
pub fn at_least(x: f64, full: f64, partly: f64) -> Verdict {
    at_most(-x, -full, -partly)
}

/// Several parts of one claim: *reproduced* when every testable part is and none is untestable,
/// *not reproduced* when no part is reproduced or partly, *not testable* when no part is
/// testable, else *partly*.
pub fn combine(parts: &[Verdict]) -> Verdict {
    let testable: Vec<Verdict> = parts
        .iter()
        .copied()
        .filter(|&v| v != Verdict::NotTestable)
        .collect();
    if testable.is_empty() {
        Verdict::NotTestable
    } else if testable.len() == parts.len() && testable.iter().all(|&v| v == Verdict::Reproduced) {
        Verdict::Reproduced
    } else if testable.iter().all(|&v| v == Verdict::NotReproduced) {
        Verdict::NotReproduced
    } else {
        Verdict::Partly
    }
}

/// A boolean part: *reproduced* or *not reproduced*.
pub fn holds(b: bool) -> Verdict {
    if b {
        Verdict::Reproduced
    } else {
        Verdict::NotReproduced
    }
}

/// [`holds`], or *not testable* when the condition could not be evaluated.
pub fn holds_if(b: Option<bool>) -> Verdict {
    b.map_or(Verdict::NotTestable, holds)
}

/// Do the run's masses reach both ends of the paper's range (to 0.1 %)?
pub fn covers_paper_range(s: &Study) -> bool {
    let (lo, hi) = min_max(&s.masses.iter().map(|d| d.m).collect::<Vec<_>>());
    lo <= PAPER_MASS_RANGE[0] * 1.001 && hi >= PAPER_MASS_RANGE[1] * 0.999
}

/// Why a range-end claim is not testable on this run (empty when it is).
pub fn range_note(s: &Study) -> String {
    if covers_paper_range(s) {
        String::new()
    } else {
        format!(
            "; not testable: the run's masses ({}) do not reach both ends of the paper's 1e-3 … 1e6 kg",
            mass_range_text(s)
        )
    }
}

/// `first … last kg` of the run's masses.
pub fn mass_range_text(s: &Study) -> String {
    match (s.masses.first(), s.masses.last()) {
        (Some(a), Some(b)) => format!("{} … {} kg", sig(a.m), sig(b.m)),
        _ => "no masses".into(),
    }
}

/// A number with three significant digits (scientific outside [0.01, 10⁴)).
pub fn sig(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if !(0.01..1e4).contains(&a) {
        format!("{x:.2e}")
    } else {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    }
}

/// A fraction as a percentage with three significant digits.
pub fn pct(x: f64) -> String {
    format!("{}%", sig(100.0 * x))
}

/// `k/n` of the cases that hold.
pub fn count(pass: &[bool]) -> String {
    format!("{}/{}", pass.iter().filter(|&&p| p).count(), pass.len())
}

/// The masses whose case fails.
pub fn failing_masses(ms: &[f64], pass: &[bool]) -> Vec<f64> {
    ms.iter()
        .zip(pass)
        .filter(|(_, &p)| !p)
        .map(|(&m, _)| m)
        .collect()
}

/// Masses as text (`none` when empty).
pub fn list(ms: &[f64]) -> String {
    if ms.is_empty() {
        "none".into()
    } else {
        join(ms.iter().map(|&m| sig(m)))
    }
}

/// Numbers or phrases joined by `, `.
pub fn join(items: impl IntoIterator<Item = String>) -> String {
    items.into_iter().collect::<Vec<_>>().join(", ")
}

/// An interval of masses as text.
pub fn rt_text(rt: Option<[f64; 2]>) -> String {
    rt.map_or("none".into(), |[a, b]| {
        format!("[{}, {}] kg", sig(a), sig(b))
    })
}

/// (min, max) of the finite values, NaN for none.
pub fn min_max(v: &[f64]) -> (f64, f64) {
    let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if f.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    (
        f.iter().copied().fold(f64::INFINITY, f64::min),
        f.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

/// Mean of the finite values (NaN for none).
pub fn mean(v: &[f64]) -> f64 {
    let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    f.iter().sum::<f64>() / f.len() as f64
}

/// The `p`-th percentile (0–100) of the finite values, linear between order statistics (NaN
/// for none).
pub fn percentile(v: &[f64], p: f64) -> f64 {
    let mut f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if f.is_empty() {
        return f64::NAN;
    }
    f.sort_by(f64::total_cmp);
    let h = (f.len() - 1) as f64 * p / 100.0;
    let (i, t) = (h.floor() as usize, h - h.floor());
    let j = (i + 1).min(f.len() - 1);
    f[i] + t * (f[j] - f[i])
}

/// The empirical speed law of ESM 1.3, U = 0.50 m^0.27 [m/s].
pub fn law_u(m: f64) -> f64 {
    0.50 * m.powf(0.27)
}

/// The empirical COT law of ESM 1.3, COT = 0.33 m^−0.24.
pub fn law_cot(m: f64) -> f64 {
    0.33 * m.powf(-0.24)
}

/// Deviation of an organism from the empirical U and COT laws: max |log10(q/law)| [decades].
pub fn law_deviation(m: f64, o: &Organism) -> f64 {
    let du = (o.get("U") / law_u(m)).log10().abs();
    let dc = (o.get("COT") / law_cot(m)).log10().abs();
    du.max(dc)
}

/// Is `m` inside the closed interval `rt`?
pub fn in_rt(m: f64, rt: Option<[f64; 2]>) -> bool {
    rt.is_some_and(|[lo, hi]| m >= lo && m <= hi)
}

/// The masses strictly below both R_T and strictly above both.
pub fn sub_regions(s: &Study) -> Option<(f64, f64)> {
    let (u, c) = (s.rt_u?, s.rt_cot?);
    Some((u[0].min(c[0]), u[1].max(c[1])))
}

/// (m, value of the U-optimal organism, value of the COT-optimal organism).
pub type OptimaPoint = (f64, f64, f64);

/// Per non-empty mass: (m, U-opt value, COT-opt value) of a quantity.
pub fn optima_series(s: &Study, q: &str) -> Vec<OptimaPoint> {
    s.nonempty()
        .map(|d| (d.m, d.opt_value(Opt::U, q), d.opt_value(Opt::Cot, q)))
        .collect()
}

/// Per non-empty mass: (m, value) of one optimum's quantity.
pub fn optimum_series(s: &Study, o: Opt, q: &str) -> Vec<(f64, f64)> {
    s.nonempty().map(|d| (d.m, d.opt_value(o, q))).collect()
}

/// Every finite value of a quantity over every Π(m) whose mass passes `keep`.
pub fn front_values(s: &Study, q: &str, keep: impl Fn(f64) -> bool) -> Vec<f64> {
    s.masses
        .iter()
        .filter(|d| keep(d.m))
        .flat_map(|d| d.front.iter().map(move |o| o.get(q)))
        .filter(|v| v.is_finite())
        .collect()
}

/// Every finite value of a quantity over every Π(m).
pub fn all_front_values(s: &Study, q: &str) -> Vec<f64> {
    front_values(s, q, |_| true)
}

/// The value of a series `(m, q)` (ascending m) at mass `m`, linear in log q against log m
/// between the two neighbouring masses; NaN outside the series' range or for non-positive
/// values.
pub fn log_interp(series: &[(f64, f64)], m: f64) -> f64 {
    let k = series.partition_point(|p| p.0 < m);
    if k < series.len() && series[k].0 == m {
        return series[k].1;
    }
    if k == 0 || k == series.len() {
        return f64::NAN;
    }
    let ((m0, q0), (m1, q1)) = (series[k - 1], series[k]);
    if !(q0 > 0.0 && q1 > 0.0) {
        return f64::NAN;
    }
    let t = (m / m0).ln() / (m1 / m0).ln();
    (q0.ln() + t * (q1 / q0).ln()).exp()
}

/// Does the seed spread of optimum `o`'s quantity `q` at this mass reach `x` (within the
/// range of values the seeds' own fronts gave)? `None` without a spread.
pub fn within_spread(d: &MassData, o: Opt, q: &str, x: f64) -> Option<bool> {
    d.spread(o, q).map(|s| x >= s.min && x <= s.max)
}

/// Do the seed spreads of the two optima's quantity `q` overlap at this mass (their order is
/// within optimiser noise)? `None` without spreads.
pub fn spreads_overlap(d: &MassData, q: &str) -> Option<bool> {
    let (a, b) = (d.spread(Opt::U, q)?, d.spread(Opt::Cot, q)?);
    Some(a.min <= b.max && b.min <= a.max)
}

/// The claim's fixed text and the rule that decides it.
pub struct Spec {
    pub id: &'static str,
    pub section: &'static str,
    pub statement: &'static str,
}

/// Why a claim differs, if its verdict is partly or not reproduced.
pub fn why(cause: Cause, evidence: impl Into<String>) -> WhyDiffers {
    WhyDiffers {
        cause,
        evidence: evidence.into(),
    }
}

/// The claim from its parts; `why_differs` is kept only for *partly* and *not reproduced*.
pub fn claim(
    spec: Spec,
    rule: impl Into<String>,
    measured: impl Into<String>,
    numbers: Value,
    verdict: Verdict,
    why_differs: WhyDiffers,
) -> Claim {
    let numbers: BTreeMap<String, Value> = match numbers {
        Value::Object(m) => m.into_iter().collect(),
        _ => BTreeMap::new(),
    };
    let differs = matches!(verdict, Verdict::Partly | Verdict::NotReproduced);
    Claim {
        id: spec.id,
        section: spec.section,
        statement: spec.statement,
        rule: rule.into(),
        measured: measured.into(),
        numbers,
        verdict,
        why_differs: differs.then_some(why_differs),
    }
}

/// The per-mass cases of an "at every m" comparison of the two optima, with the cause of its
/// failures: where the failing masses' seed spreads overlap (the order flips between seeds),
/// the optimiser's convergence; else `otherwise`.
pub fn noise_or(
    s: &Study,
    ms: &[f64],
    pass: &[bool],
    q: &str,
    otherwise: WhyDiffers,
) -> WhyDiffers {
    let failing = failing_masses(ms, pass);
    let noisy: Vec<f64> = failing
        .iter()
        .copied()
        .filter(|&m| {
            s.masses
                .iter()
                .find(|d| d.m == m)
                .and_then(|d| spreads_overlap(d, q))
                .unwrap_or(false)
        })
        .collect();
    if !failing.is_empty() && noisy.len() == failing.len() {
        why(
            Cause::Convergence,
            format!(
                "at every failing mass ({}) the seeds' own optima disagree: the seed spreads of the two optima's {q} overlap, so the order there is within the optimiser's noise",
                list(&failing)
            ),
        )
    } else if !noisy.is_empty() {
        WhyDiffers {
            cause: otherwise.cause,
            evidence: format!(
                "{}; at {} of the {} failing masses ({}) the seed spreads of {q} overlap (optimiser noise)",
                otherwise.evidence,
                noisy.len(),
                failing.len(),
                list(&noisy)
            ),
        }
    } else {
        otherwise
    }
}

/// The relative improvement of the best CMA-ES value over Π(m)'s ends (U, COT), positive =
/// CMA-ES better: from the `check` frame (`gain_best`), else from the single-objective optima
/// (best over all runs); `None` without either.
pub fn end_gains(d: &MassData) -> Option<(f64, f64)> {
    if let Some(c) = &d.check {
        let g = |r: &Option<super::study::CheckRow>| r.as_ref().map_or(f64::NAN, |r| r.gain_best);
        return Some((g(&c.u), g(&c.cot)));
    }
    let (u, c) = (d.alternatives.get("U")?, d.alternatives.get("COT")?);
    let (pu, pc) = (d.opt_value(Opt::U, "U"), d.opt_value(Opt::Cot, "COT"));
    let gu = if u.feasible {
        (u.get("U") - pu) / pu
    } else {
        f64::NAN
    };
    let gc = if c.feasible {
        (pc - c.get("COT")) / pc
    } else {
        f64::NAN
    };
    Some((gu, gc))
}

/// The tolerance of Π's ends against CMA-ES (issue 21's convergence criterion).
pub const END_TOLERANCE: f64 = 0.005;

/// The cause of a failure about Π's optima at the masses `ms` (both ends).
pub fn optima_cause(s: &Study, ms: &[f64]) -> WhyDiffers {
    ends_cause(s, ms, &Opt::BOTH)
}

/// The cause of a failure about the ends `ends` of Π at the masses `ms`, from the CMA-ES
/// checks there: the optimiser's convergence when CMA-ES beats Π's end by more than
/// [`END_TOLERANCE`] at half of the masses or more (the gaps are the evidence); the model when
/// it confirms the ends at every one of them (the optima are converged, so the difference is the
/// model's); otherwise, or without checks, unknown, with the counts.
pub fn ends_cause(s: &Study, ms: &[f64], ends: &[Opt]) -> WhyDiffers {
    let gains: Vec<(f64, f64, &str)> = ms
        .iter()
        .filter_map(|&m| s.masses.iter().find(|d| d.m == m))
        .filter_map(|d| end_gains(d).map(|g| (d, g)))
        .map(|(d, (gu, gc))| {
            let pick = |o: Opt| if o == Opt::U { (gu, "U") } else { (gc, "COT") };
            let (g, q) = ends
                .iter()
                .map(|&o| pick(o))
                .filter(|x| x.0.is_finite())
                .fold((f64::NAN, ""), |a, b| {
                    if a.0.is_nan() || b.0 > a.0 {
                        b
                    } else {
                        a
                    }
                });
            (d.m, g, q)
        })
        .filter(|x| x.1.is_finite())
        .collect();
    let which = match ends {
        [o] => format!("{} end", o.label()),
        _ => "two ends".to_string(),
    };
    if ms.is_empty() || gains.is_empty() {
        return why(
            Cause::Unknown,
            format!(
                "no CMA-ES check of Π's {which} at the masses concerned ({})",
                list(ms)
            ),
        );
    }
    let beaten: Vec<&(f64, f64, &str)> = gains.iter().filter(|x| x.1 > END_TOLERANCE).collect();
    let worst = gains
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("non-empty");
    let gap = format!("{} in {} at m = {} kg", pct(worst.1), worst.2, sig(worst.0));
    if beaten.is_empty() && gains.len() == ms.len() {
        why(
            Cause::Model,
            format!(
                "CMA-ES confirms Π's {which} at every mass concerned ({}): no run beats them by more than {} (largest gain {}), so the optima are the model's",
                list(ms), pct(END_TOLERANCE), pct(worst.1.max(0.0))
            ),
        )
    } else if 2 * beaten.len() >= ms.len() {
        why(
            Cause::Convergence,
            format!(
                "CMA-ES beats Π's {which} by more than 0.5 % at {} of the {} masses concerned (up to {gap}): Π is not converged there",
                beaten.len(), ms.len()
            ),
        )
    } else {
        why(
            Cause::Unknown,
            format!(
                "CMA-ES beats Π's {which} by more than {} at {} of the {} masses concerned (up to {gap}) and confirms them at the other {}",
                pct(END_TOLERANCE), beaten.len(), ms.len(), gains.len() - beaten.len()
            ),
        )
    }
}

/// At most `n` items of a list, then how many more.
pub fn capped(items: Vec<String>, n: usize) -> String {
    let more = items.len().saturating_sub(n);
    let mut text = join(items.into_iter().take(n));
    if more > 0 {
        text.push_str(&format!(" and {more} more"));
    }
    text
}

/// The least-squares slope of log10 q against log10 m over the finite positive points (NaN
/// with fewer than two).
pub fn loglog_slope(points: &[(f64, f64)]) -> f64 {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(m, q)| *m > 0.0 && *q > 0.0 && q.is_finite())
        .map(|(m, q)| (m.log10(), q.log10()))
        .collect();
    if p.len() < 2 {
        return f64::NAN;
    }
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|x| x.0).sum::<f64>() / n,
        p.iter().map(|x| x.1).sum::<f64>() / n,
    );
    let sxy: f64 = p.iter().map(|x| (x.0 - mx) * (x.1 - my)).sum();
    let sxx: f64 = p.iter().map(|x| (x.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// A cause with context put before its evidence.
pub fn with_context(w: WhyDiffers, context: impl std::fmt::Display) -> WhyDiffers {
    WhyDiffers {
        cause: w.cause,
        evidence: format!("{context}; {}", w.evidence),
    }
}

/// The masses of the study with a non-empty Π.
pub fn nonempty_masses(s: &Study) -> Vec<f64> {
    s.nonempty().map(|d| d.m).collect()
}
