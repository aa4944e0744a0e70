//! The paper's claims (§4, §5, Appendix A, ESM), each a small pure function of the study's
//! artefacts ([`Study`]) returning a [`Claim`]: the statement quoted with its section, the rule
//! that decides the verdict, what was measured and the verdict. Verdicts are computed here from
//! the numbers, never typed.
//!
//! Conventions shared by the rules:
//! * "at every m": over the masses whose Π(m) is not empty; *reproduced* when the condition
//!   holds at every one, *partly* at ≥ 75 % of them ([`PARTLY_FRACTION`]), else *not
//!   reproduced*; *not testable* without such masses.
//! * "O(x)": within half a decade of x, i.e. log10 q ∈ [log10 x − 0.5, log10 x + 0.5].
//! * A claim about the ends of the paper's mass range 1e-3 … 1e6 kg is *not testable* on a run
//!   whose masses do not reach both ends ([`covers_paper_range`]).
//! * A claim with several parts combines them with [`combine`].

use serde::Serialize;
use serde_json::{json, Value};
use std::collections::BTreeMap;

/// The verdict of one claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Reproduced,
    Partly,
    NotReproduced,
    NotTestable,
}

impl Verdict {
    /// The verdict as written in REPORT.md.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Partly => "partly",
            Verdict::NotReproduced => "not reproduced",
            Verdict::NotTestable => "not testable",
        }
    }

    /// The verdict as written in report.json (its serde name).
    pub fn key(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Partly => "partly",
            Verdict::NotReproduced => "not_reproduced",
            Verdict::NotTestable => "not_testable",
        }
    }

    /// Every verdict, in report order.
    pub const ALL: [Verdict; 4] = [
        Verdict::Reproduced,
        Verdict::Partly,
        Verdict::NotReproduced,
        Verdict::NotTestable,
    ];
}

/// One checked claim.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// A short stable id (`re_span`, `mu_max` …).
    pub id: &'static str,
    /// Where the paper says it (`§4`, `ESM 3.3` …).
    pub section: &'static str,
    /// The paper's statement, quoted briefly.
    pub statement: &'static str,
    /// The rule that decides the verdict.
    pub rule: String,
    /// What our run gives, in words and numbers.
    pub measured: String,
    /// The numbers behind `measured` (NaN is written as null).
    pub numbers: BTreeMap<String, Value>,
    /// The computed verdict.
    pub verdict: Verdict,
}

/// One organism: its nine model variables ξ (order of `model::VARIABLE_NAMES`: Re, hT_over_L,
/// R0, R1, D_over_L, B_over_L, C0, C1, C2) and the C20 outputs the checks read ([`QUANTITIES`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Organism {
    pub xi: [f64; 9],
    pub q: BTreeMap<String, f64>,
    /// C20 `feasible` and no violation.
    pub feasible: bool,
}

impl Organism {
    /// A C20 output (NaN when absent).
    pub fn get(&self, name: &str) -> f64 {
        self.q.get(name).copied().unwrap_or(f64::NAN)
    }
}

/// The C20 outputs an [`Organism`] carries.
pub const QUANTITIES: [&str; 15] = [
    "U",
    "COT",
    "Re",
    "T",
    "L",
    "U_over_L",
    "hT_total_over_L",
    "mu_max",
    "vr_max",
    "eta_muscle",
    "eta_local_max",
    "D_over_L",
    "B_over_L",
    "C_P_M",
    "C_P_T",
];

/// One MO-CMA-ES run's final population and log (a `sweep[m, seed]` instance).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepRun {
    pub seed: u64,
    /// The optimiser coordinates (log10 Re, then ξ without Re) of the feasible members of the
    /// final population.
    pub feasible_coordinates: Vec<[f64; 9]>,
    /// Size of the final population.
    pub population: usize,
    /// The logged (generation, hypervolume) pairs.
    pub hypervolume: Vec<(u64, f64)>,
}

/// Everything about one mass.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MassData {
    /// Body mass \[kg\].
    pub m: f64,
    /// Π(m), ascending U (COT-optimal end first).
    pub front: Vec<Organism>,
    /// Row of the U-optimal organism in `front`.
    pub u_opt: Option<usize>,
    /// Row of the COT-optimal organism in `front`.
    pub cot_opt: Option<usize>,
    /// The single-objective CMA-ES optimum per objective (`C_P_M`, `C_P_T`, `U`, `COT`).
    pub alternatives: BTreeMap<String, Organism>,
    /// The sweep runs of this mass.
    pub sweeps: Vec<SweepRun>,
}

impl MassData {
    /// The U-optimal (`Opt::U`) or COT-optimal organism.
    pub fn opt(&self, o: Opt) -> Option<&Organism> {
        let i = match o {
            Opt::U => self.u_opt,
            Opt::Cot => self.cot_opt,
        }?;
        self.front.get(i)
    }
}

/// Which extreme of Π(m).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Opt {
    U,
    Cot,
}

impl Opt {
    /// The allometry artefacts' name of the optimum.
    pub fn name(self) -> &'static str {
        match self {
            Opt::U => "u_opt",
            Opt::Cot => "cot_opt",
        }
    }
}

/// One row of the allometry `fits` artefact.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub optimum: String,
    pub quantity: String,
    pub segment: String,
    pub n: u64,
    pub exponent: f64,
    pub exponent_lo: f64,
    pub exponent_hi: f64,
    pub prefactor: f64,
    pub r2: f64,
}

/// One row of the allometry `empirical` artefact.
#[derive(Debug, Clone, PartialEq)]
pub struct EmpiricalFit {
    pub optimum: String,
    pub segment: String,
    pub quantity: String,
    pub law: String,
    pub law_exponent: f64,
    pub exponent: f64,
    pub exponent_lo: f64,
    pub exponent_hi: f64,
    pub mean_log10_ratio: f64,
}

/// One row of the similarity `matches` artefact, with the size of the matched front.
#[derive(Debug, Clone, PartialEq)]
pub struct Match {
    pub outline: String,
    pub species: String,
    pub s: f64,
    pub m: f64,
    pub front_row: u64,
    pub front_size: u64,
}

/// One NSGA-II comparison (an `nsga2[m]` instance).
#[derive(Debug, Clone, PartialEq)]
pub struct Nsga2Comparison {
    pub m: f64,
    pub mocmaes_evaluations: u64,
    pub mocmaes_hypervolume: f64,
    pub nsga2_evaluations: u64,
    pub nsga2_hypervolume: f64,
}

/// The study's artefacts as the checks read them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Study {
    /// Per mass, ascending m.
    pub masses: Vec<MassData>,
    /// (R_T)_U-opt and (R_T)_COT-opt \[kg\], from the allometry `transitions`.
    pub rt_u: Option<[f64; 2]>,
    pub rt_cot: Option<[f64; 2]>,
    pub fits: Vec<Fit>,
    pub empirical: Vec<EmpiricalFit>,
    /// The optimisation box in optimiser coordinates (log10 Re first), [lower, upper].
    pub bounds: [[f64; 2]; 9],
    /// The model's maximum local muscle efficiency (`muscle::maximum_local_efficiency`).
    pub eta_local_bound: f64,
    pub matches: Vec<Match>,
    pub nsga2: Vec<Nsga2Comparison>,
}

impl Study {
    /// The masses with a non-empty Π.
    fn nonempty(&self) -> impl Iterator<Item = &MassData> {
        self.masses
            .iter()
            .filter(|d| d.u_opt.is_some() && d.cot_opt.is_some())
    }

    /// The fit of (optimum, quantity, segment).
    pub fn fit(&self, optimum: &str, quantity: &str, segment: &str) -> Option<&Fit> {
        self.fits
            .iter()
            .find(|f| f.optimum == optimum && f.quantity == quantity && f.segment == segment)
    }
}

/// The share of masses at which an "at every m" condition must hold for *partly*.
pub const PARTLY_FRACTION: f64 = 0.75;

/// The paper's mass range \[kg\].
pub const PAPER_MASS_RANGE: [f64; 2] = [1e-3, 1e6];

/// The verdict of an "at every m" condition from its per-mass outcomes.
pub fn every_mass(pass: &[bool]) -> Verdict {
    let n = pass.len();
    let k = pass.iter().filter(|&&p| p).count();
    if n == 0 {
        Verdict::NotTestable
    } else if k == n {
        Verdict::Reproduced
    } else if k as f64 >= PARTLY_FRACTION * n as f64 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    }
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
fn holds(b: bool) -> Verdict {
    if b {
        Verdict::Reproduced
    } else {
        Verdict::NotReproduced
    }
}

/// Do the run's masses reach both ends of the paper's range (to 0.1 %)?
pub fn covers_paper_range(s: &Study) -> bool {
    let lo = s.masses.iter().map(|d| d.m).fold(f64::INFINITY, f64::min);
    let hi = s
        .masses
        .iter()
        .map(|d| d.m)
        .fold(f64::NEG_INFINITY, f64::max);
    lo <= PAPER_MASS_RANGE[0] * 1.001 && hi >= PAPER_MASS_RANGE[1] * 0.999
}

/// Why a range-end claim is not testable on this run (empty when it is).
fn range_note(s: &Study) -> String {
    if covers_paper_range(s) {
        String::new()
    } else {
        format!(
            "; not testable: the run's masses ({}) do not reach both ends of the paper's 1e-3 … 1e6 kg",
            mass_range_text(s)
        )
    }
}

fn mass_range_text(s: &Study) -> String {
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

fn pct(x: f64) -> String {
    format!("{}%", sig(100.0 * x))
}

/// A claim's fixed text.
struct Spec {
    id: &'static str,
    section: &'static str,
    statement: &'static str,
}

fn claim(
    spec: Spec,
    rule: impl Into<String>,
    measured: impl Into<String>,
    numbers: Value,
    verdict: Verdict,
) -> Claim {
    let numbers = match numbers {
        Value::Object(m) => m.into_iter().collect(),
        _ => BTreeMap::new(),
    };
    Claim {
        id: spec.id,
        section: spec.section,
        statement: spec.statement,
        rule: rule.into(),
        measured: measured.into(),
        numbers,
        verdict,
    }
}

/// (m, value of the U-optimal organism, value of the COT-optimal organism).
type OptimaPoint = (f64, f64, f64);

/// Per non-empty mass: (m, U-opt value, COT-opt value) of a quantity.
fn optima_series(s: &Study, q: &str) -> Vec<OptimaPoint> {
    s.nonempty()
        .map(|d| {
            (
                d.m,
                d.opt(Opt::U).map_or(f64::NAN, |o| o.get(q)),
                d.opt(Opt::Cot).map_or(f64::NAN, |o| o.get(q)),
            )
        })
        .collect()
}

/// Every value of a quantity over every Π(m).
fn all_front_values(s: &Study, q: &str) -> Vec<f64> {
    s.masses
        .iter()
        .flat_map(|d| d.front.iter().map(move |o| o.get(q)))
        .filter(|v| v.is_finite())
        .collect()
}

fn min_max(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if v.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        (lo, hi)
    }
}

fn count(pass: &[bool]) -> String {
    format!("{}/{}", pass.iter().filter(|&&p| p).count(), pass.len())
}

fn failing_masses(ms: &[f64], pass: &[bool]) -> Vec<f64> {
    ms.iter()
        .zip(pass)
        .filter(|(_, &p)| !p)
        .map(|(&m, _)| m)
        .collect()
}

fn list(ms: &[f64]) -> String {
    if ms.is_empty() {
        "none".into()
    } else {
        ms.iter().map(|&m| sig(m)).collect::<Vec<_>>().join(", ")
    }
}

fn rt_text(rt: Option<[f64; 2]>) -> String {
    rt.map_or("none".into(), |[a, b]| {
        format!("[{}, {}] kg", sig(a), sig(b))
    })
}

// ---------------------------------------------------------------------------------------------
// The claims, in the paper's order.

/// §4: Re of Π grows over about four orders of magnitude over 1e-3 … 1e6 kg.
pub fn re_span(s: &Study) -> Claim {
    let spec = Spec {
        id: "re_span",
        section: "§4, Fig. 2a",
        statement: "The Reynolds number Re employed by the optimal populations Π grows over four orders of magnitude (m = 0.001 … 1,000,000 kg)",
    };
    let rule = "needs masses reaching 1e-3 and 1e6 kg (else not testable); span = log10(max Re of Π over all m) − log10(min Re); reproduced if 3.5 ≤ span < 5.5 decades, partly if 3 ≤ span < 6.5, else not reproduced";
    let re = all_front_values(s, "Re");
    let (lo, hi) = min_max(&re);
    let span = (hi / lo).log10();
    let verdict = if !covers_paper_range(s) || !span.is_finite() {
        Verdict::NotTestable
    } else if (3.5..5.5).contains(&span) {
        Verdict::Reproduced
    } else if (3.0..6.5).contains(&span) {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    claim(
        spec,
        rule,
        format!(
            "Re of Π from {} to {}: {} decades over masses {}{}",
            sig(lo),
            sig(hi),
            sig(span),
            mass_range_text(s),
            range_note(s)
        ),
        json!({"re_min": lo, "re_max": hi, "span_decades": span, "covers_paper_range": covers_paper_range(s)}),
        verdict,
    )
}

/// §4: transition regions just below Re_cr; (R_T)_U-opt at smaller m than (R_T)_COT-opt.
pub fn transition_regions(s: &Study) -> Claim {
    let spec = Spec {
        id: "transition_regions",
        section: "§4, Fig. 2a",
        statement: "a transition region R_T separating otherwise allometric relationships … the range of m for which U-optimal and COT-optimal organisms swim at speeds just below Re_cr … reflecting the earlier transition to turbulent flow of U-optimal organisms",
    };
    let rule = "R_T of each optimum from the allometry stage (masses whose optimum has (1 − rt_margin) Re_cr ≤ Re ≤ Re_cr); reproduced if both exist and (R_T)_U-opt lies at smaller m (lower and upper ends ≤ those of (R_T)_COT-opt, geometric centre strictly smaller); partly if both exist in another order or only one exists; not reproduced if neither exists";
    let centre = |r: [f64; 2]| (r[0] * r[1]).sqrt();
    let verdict = match (s.rt_u, s.rt_cot) {
        (Some(u), Some(c)) => {
            if u[0] <= c[0] && u[1] <= c[1] && centre(u) < centre(c) {
                Verdict::Reproduced
            } else {
                Verdict::Partly
            }
        }
        (None, None) => Verdict::NotReproduced,
        _ => Verdict::Partly,
    };
    let nan2 = [f64::NAN; 2];
    claim(
        spec,
        rule,
        format!(
            "(R_T)_U-opt = {}, (R_T)_COT-opt = {}",
            rt_text(s.rt_u),
            rt_text(s.rt_cot)
        ),
        json!({"rt_u": s.rt_u.unwrap_or(nan2), "rt_cot": s.rt_cot.unwrap_or(nan2)}),
        verdict,
    )
}

fn order_of(x: f64, decade: f64) -> bool {
    (x.log10() - decade).abs() <= 0.5
}

/// §4, Fig. S12a: U from O(0.1) to O(1) m/s; U/L from O(1) to O(0.1) L/s.
pub fn speed_range(s: &Study) -> Claim {
    let spec = Spec {
        id: "speed_range",
        section: "§4, Figs. 2b, S12a",
        statement: "The optimised swimming speed U obtains values from O(0.1 − 1) m/s (corresponding to relative swimming speed U/L in body-lengths/s from O(1) to O(0.1))",
    };
    let rule = "needs masses reaching 1e-3 and 1e6 kg; for both optima: U at the smallest mass is O(0.1) m/s and at the largest O(1) m/s, U/L at the smallest mass is O(1) L/s and at the largest O(0.1) L/s (O(x): within half a decade of x); reproduced if all 8 hold, partly if ≥ 6, else not reproduced";
    let u = optima_series(s, "U");
    let ul = optima_series(s, "U_over_L");
    let (Some(first), Some(last)) = (u.first(), u.last()) else {
        return claim(
            spec,
            rule,
            "no non-empty Π",
            json!({}),
            Verdict::NotTestable,
        );
    };
    let (ul_first, ul_last) = (ul[0], ul[ul.len() - 1]);
    let conds = [
        order_of(first.1, -1.0),
        order_of(first.2, -1.0),
        order_of(last.1, 0.0),
        order_of(last.2, 0.0),
        order_of(ul_first.1, 0.0),
        order_of(ul_first.2, 0.0),
        order_of(ul_last.1, -1.0),
        order_of(ul_last.2, -1.0),
    ];
    let k = conds.iter().filter(|&&c| c).count();
    let verdict = if !covers_paper_range(s) {
        Verdict::NotTestable
    } else if k == 8 {
        Verdict::Reproduced
    } else if k >= 6 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    claim(
        spec,
        rule,
        format!(
            "at m = {} kg: U = {} / {} m/s, U/L = {} / {} L/s (U-opt / COT-opt); at m = {} kg: U = {} / {} m/s, U/L = {} / {} L/s; {k}/8 conditions hold{}",
            sig(first.0), sig(first.1), sig(first.2), sig(ul_first.1), sig(ul_first.2),
            sig(last.0), sig(last.1), sig(last.2), sig(ul_last.1), sig(ul_last.2), range_note(s)
        ),
        json!({
            "m_smallest": first.0, "m_largest": last.0,
            "U_smallest": [first.1, first.2], "U_largest": [last.1, last.2],
            "U_over_L_smallest": [ul_first.1, ul_first.2], "U_over_L_largest": [ul_last.1, ul_last.2],
            "conditions_met": k, "covers_paper_range": covers_paper_range(s),
        }),
        verdict,
    )
}

/// A per-mass order between the two optima of a quantity, "at every m".
fn optima_order(s: &Study, q: &str, u_greater: bool) -> (Vec<f64>, Vec<bool>, Vec<OptimaPoint>) {
    let series = optima_series(s, q);
    let ms: Vec<f64> = series.iter().map(|x| x.0).collect();
    let pass: Vec<bool> = series
        .iter()
        .map(|&(_, u, c)| if u_greater { u > c } else { u < c })
        .collect();
    (ms, pass, series)
}

/// §4: (Re)_U-opt > (Re)_COT-opt for a given m.
pub fn re_order(s: &Study) -> Claim {
    let spec = Spec {
        id: "re_order",
        section: "§4, Fig. 2a",
        statement: "(Re)_U-opt > (Re)_COT-opt for a given m",
    };
    let (ms, pass, series) = optima_order(s, "Re", true);
    let ratio: Vec<f64> = series.iter().map(|x| x.1 / x.2).collect();
    let (lo, hi) = min_max(&ratio);
    claim(
        spec,
        "(Re)_U-opt > (Re)_COT-opt at every m (partly at ≥ 75 % of the masses)",
        format!(
            "holds at {} masses; (Re)_U-opt/(Re)_COT-opt from {} to {}; fails at m = {}",
            count(&pass),
            sig(lo),
            sig(hi),
            list(&failing_masses(&ms, &pass))
        ),
        json!({"masses": ms, "ratio_u_over_cot": ratio}),
        every_mass(&pass),
    )
}

/// §4: (μ_max)_U-opt = 1 at every m; (μ_max)_COT-opt < 1 generally.
pub fn mu_max(s: &Study) -> Claim {
    let spec = Spec {
        id: "mu_max",
        section: "§4, Fig. 2f",
        statement: "As expected, (μ_max)_U-opt = 1 for all m, limiting the maximal achievable swimming speed. Generally, (μ_max)_COT-opt < 1",
    };
    let rule = "part 1: |(μ_max)_U-opt − 1| ≤ 0.01 at every m (partly at ≥ 75 %); part 2 (\"generally\"): (μ_max)_COT-opt < 0.99 at ≥ 75 % of the masses (reproduced), at ≥ 50 % (partly), else not reproduced; parts combined";
    let series = optima_series(s, "mu_max");
    let ms: Vec<f64> = series.iter().map(|x| x.0).collect();
    let p1: Vec<bool> = series.iter().map(|x| (x.1 - 1.0).abs() <= 0.01).collect();
    let p2: Vec<bool> = series.iter().map(|x| x.2 < 0.99).collect();
    let frac2 = p2.iter().filter(|&&p| p).count() as f64 / p2.len().max(1) as f64;
    let v2 = if p2.is_empty() {
        Verdict::NotTestable
    } else if frac2 >= PARTLY_FRACTION {
        Verdict::Reproduced
    } else if frac2 >= 0.5 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    let (u_lo, u_hi) = min_max(&series.iter().map(|x| x.1).collect::<Vec<_>>());
    let (c_lo, c_hi) = min_max(&series.iter().map(|x| x.2).collect::<Vec<_>>());
    claim(
        spec,
        rule,
        format!(
            "(μ_max)_U-opt in [{}, {}], = 1 (±0.01) at {} masses (fails at m = {}); (μ_max)_COT-opt in [{}, {}], < 0.99 at {} masses",
            sig(u_lo), sig(u_hi), count(&p1), list(&failing_masses(&ms, &p1)), sig(c_lo), sig(c_hi), count(&p2)
        ),
        json!({"masses": ms, "mu_max_u_opt": series.iter().map(|x| x.1).collect::<Vec<_>>(),
               "mu_max_cot_opt": series.iter().map(|x| x.2).collect::<Vec<_>>()}),
        combine(&[every_mass(&p1), v2]),
    )
}

/// §4: T > 0.1 s even for the smallest organisms; (T)_COT-opt > (T)_U-opt at every m.
pub fn period(s: &Study) -> Claim {
    let spec = Spec {
        id: "period",
        section: "§4, Fig. 2d",
        statement: "Over the entire m-range, (T)_COT-opt > (T)_U-opt consistently … even for the smallest organisms investigated, T > 0.1 sec",
    };
    let rule = "part 1: every organism of every Π(m) has T > 0.1 s (reproduced, else not reproduced); part 2: (T)_COT-opt > (T)_U-opt at every m (partly at ≥ 75 %); parts combined";
    let t = all_front_values(s, "T");
    let (t_min, _) = min_max(&t);
    let v1 = if t.is_empty() {
        Verdict::NotTestable
    } else {
        holds(t_min > 0.1)
    };
    let (ms, pass, _) = optima_order(s, "T", false);
    let smallest = s
        .nonempty()
        .next()
        .map(|d| {
            let v: Vec<f64> = d.front.iter().map(|o| o.get("T")).collect();
            (d.m, min_max(&v).0)
        })
        .unwrap_or((f64::NAN, f64::NAN));
    claim(
        spec,
        rule,
        format!(
            "min T over all Π = {} s (smallest mass {} kg: min T = {} s); (T)_COT-opt > (T)_U-opt at {} masses (fails at m = {})",
            sig(t_min), sig(smallest.0), sig(smallest.1), count(&pass), list(&failing_masses(&ms, &pass))
        ),
        json!({"t_min": t_min, "t_min_smallest_mass": smallest.1, "order_holds": pass, "masses": ms}),
        combine(&[v1, every_mass(&pass)]),
    )
}

/// The masses strictly below both R_T and strictly above both.
fn sub_regions(s: &Study) -> Option<(f64, f64)> {
    let (u, c) = (s.rt_u?, s.rt_cot?);
    Some((u[0].min(c[0]), u[1].max(c[1])))
}

/// §4: h_T/L ≪ 1, decreasing in each sub-region; the optima's order flips across R_T.
pub fn tail_amplitude(s: &Study) -> Claim {
    let spec = Spec {
        id: "tail_amplitude",
        section: "§4, Fig. 2e",
        statement: "h_T/L shows a decreasing trend in each of the sub-regions … Generally, h_T/L ≪ 1 … (h_T/L)_U-opt < (h_T/L)_COT-opt below R_T but (h_T/L)_U-opt > (h_T/L)_COT-opt above R_T",
    };
    let rule = "part 1: h_T/L (hT_total_over_L) of both optima ≤ 0.2 at every m; part 2: the fitted exponent of h_T/L is < 0 for each optimum on each segment of the allometry fits (all: reproduced, some: partly); part 3: (h_T/L)_U-opt < (h_T/L)_COT-opt at every m below both R_T and > above both (each side at every m, partly at ≥ 75 %; not testable without both R_T); parts combined";
    let series = optima_series(s, "hT_total_over_L");
    let p1: Vec<bool> = series.iter().map(|x| x.1 <= 0.2 && x.2 <= 0.2).collect();
    let (_, max_ht) = min_max(
        &series
            .iter()
            .flat_map(|x| [x.1, x.2])
            .filter(|v| v.is_finite())
            .collect::<Vec<_>>(),
    );
    let trend: Vec<(String, f64)> = s
        .fits
        .iter()
        .filter(|f| f.quantity == "hT_total_over_L" && f.n >= 2 && f.exponent.is_finite())
        .map(|f| (format!("{} {}", f.optimum, f.segment), f.exponent))
        .collect();
    let neg = trend.iter().filter(|t| t.1 < 0.0).count();
    let v2 = if trend.is_empty() {
        Verdict::NotTestable
    } else if neg == trend.len() {
        Verdict::Reproduced
    } else if neg > 0 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    let (v3, text3) = match sub_regions(s) {
        None => (
            Verdict::NotTestable,
            "no R_T for both optima: order flip not testable".to_string(),
        ),
        Some((lo, hi)) => {
            let below: Vec<bool> = series
                .iter()
                .filter(|x| x.0 < lo)
                .map(|x| x.1 < x.2)
                .collect();
            let above: Vec<bool> = series
                .iter()
                .filter(|x| x.0 > hi)
                .map(|x| x.1 > x.2)
                .collect();
            (
                combine(&[every_mass(&below), every_mass(&above)]),
                format!(
                    "U-opt < COT-opt at {} masses below R_T, U-opt > COT-opt at {} masses above",
                    count(&below),
                    count(&above)
                ),
            )
        }
    };
    let trend_text: Vec<String> = trend
        .iter()
        .map(|(k, e)| format!("{k}: {}", sig(*e)))
        .collect();
    claim(
        spec,
        rule,
        format!(
            "max h_T/L of the optima = {}, ≤ 0.2 at {} masses; exponents {}; {}",
            sig(max_ht),
            count(&p1),
            if trend_text.is_empty() {
                "none".into()
            } else {
                trend_text.join(", ")
            },
            text3
        ),
        json!({"max_hT_over_L": max_ht, "exponents": trend.iter().map(|t| json!({"fit": t.0, "exponent": t.1})).collect::<Vec<_>>()}),
        combine(&[every_mass(&p1), v2, v3]),
    )
}

/// ESM 3.3: muscle efficiencies of 3 %–20 %.
pub fn muscle_efficiency(s: &Study) -> Claim {
    let spec = Spec {
        id: "muscle_efficiency",
        section: "ESM 3.3",
        statement: "Our theoretically predicted organisms obtain muscle efficiencies of 3%-20%, depending on the size and the location on the Pareto front",
    };
    let rule = "range [min, max] of eta_muscle = P_mech/P_musc over every Π(m); reproduced if the minimum is within a factor 2 of 3 % (1.5–6 %) and the maximum within a factor 2 of 20 % (10–40 %), partly if one end is, else not reproduced";
    let e = all_front_values(s, "eta_muscle");
    let (lo, hi) = min_max(&e);
    let a = (0.015..=0.06).contains(&lo);
    let b = (0.10..=0.40).contains(&hi);
    let verdict = if e.is_empty() {
        Verdict::NotTestable
    } else if a && b {
        Verdict::Reproduced
    } else if a || b {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    claim(
        spec,
        rule,
        format!(
            "muscle efficiency of Π from {} to {} ({} organisms)",
            pct(lo),
            pct(hi),
            e.len()
        ),
        json!({"eta_min": lo, "eta_max": hi, "n": e.len()}),
        verdict,
    )
}

/// ESM 3.3: the maximum local muscle efficiency η_M' of 44.6 %.
pub fn max_local_efficiency(s: &Study) -> Claim {
    let spec = Spec {
        id: "max_local_efficiency",
        section: "ESM 3.3",
        statement: "Based on our model, η_M' can achieve a maximum value of 44.6%",
    };
    let rule = "part 1: the model's bound (muscle::maximum_local_efficiency with the run's Hill constant G) equals 44.6 % to the paper's rounding (±0.05 percentage points; partly within ±1 point); part 2: no organism of any Π(m) has eta_local_max above that bound (+0.1 point); parts combined";
    let eta = s.eta_local_bound;
    let v1 = if !eta.is_finite() {
        Verdict::NotTestable
    } else if (eta - 0.446).abs() <= 0.0005 {
        Verdict::Reproduced
    } else if (eta - 0.446).abs() <= 0.01 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    let local = all_front_values(s, "eta_local_max");
    let (_, hi) = min_max(&local);
    let v2 = if local.is_empty() || !eta.is_finite() {
        Verdict::NotTestable
    } else {
        holds(hi <= eta + 0.001)
    };
    claim(
        spec,
        rule,
        format!(
            "model bound η_M',max = {}; largest eta_local_max in Π = {}",
            pct(eta),
            pct(hi)
        ),
        json!({"eta_local_bound": eta, "eta_local_max_front": hi}),
        combine(&[v1, v2]),
    )
}

fn law_u(m: f64) -> f64 {
    0.50 * m.powf(0.27)
}

fn law_cot(m: f64) -> f64 {
    0.33 * m.powf(-0.24)
}

/// §4: a slight general under-prediction of COT (vs COT = 0.33 m^-0.24).
pub fn cot_underprediction(s: &Study) -> Claim {
    let spec = Spec {
        id: "cot_underprediction",
        section: "§4, Fig. 2c",
        statement: "The results we obtain show a slight general under-prediction of the COT range",
    };
    let rule = "r = mean over m of log10((COT)_COT-opt / (0.33 m^−0.24)) (the empirical law of ESM 1.3); reproduced if −0.5 ≤ r < 0 (below the law by less than half a decade) and (COT)_COT-opt is below the law at ≥ 75 % of the masses; partly if r < 0 otherwise (under-predicted, but by more than half a decade or not generally); not reproduced if r ≥ 0";
    let series = optima_series(s, "COT");
    let logs: Vec<f64> = series
        .iter()
        .map(|x| (x.2 / law_cot(x.0)).log10())
        .filter(|v| v.is_finite())
        .collect();
    let r = logs.iter().sum::<f64>() / logs.len() as f64;
    let below: Vec<bool> = logs.iter().map(|&v| v < 0.0).collect();
    let frac = below.iter().filter(|&&b| b).count() as f64 / below.len().max(1) as f64;
    let u_logs: Vec<f64> = series
        .iter()
        .map(|x| (x.1 / law_cot(x.0)).log10())
        .filter(|v| v.is_finite())
        .collect();
    let r_u = u_logs.iter().sum::<f64>() / u_logs.len() as f64;
    let verdict = if logs.is_empty() {
        Verdict::NotTestable
    } else if (-0.5..0.0).contains(&r) && frac >= PARTLY_FRACTION {
        Verdict::Reproduced
    } else if r < 0.0 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    claim(
        spec,
        rule,
        format!(
            "mean log10 ratio to the law: {} for (COT)_COT-opt (a factor {}), {} for (COT)_U-opt; (COT)_COT-opt below the law at {} masses",
            sig(r), sig(10f64.powf(r)), sig(r_u), count(&below)
        ),
        json!({"mean_log10_ratio_cot_opt": r, "mean_log10_ratio_u_opt": r_u, "fraction_below": frac}),
        verdict,
    )
}

/// Deviation of an organism from the empirical U and COT laws: max |log10(q/law)|.
fn law_deviation(m: f64, o: &Organism) -> f64 {
    let du = (o.get("U") / law_u(m)).log10().abs();
    let dc = (o.get("COT") / law_cot(m)).log10().abs();
    du.max(dc)
}

/// §4: C_P^M deviates by orders of magnitude at large m; C_P^T gives reasonable results.
pub fn power_coefficients(s: &Study) -> Claim {
    let spec = Spec {
        id: "power_coefficients",
        section: "§4, Fig. 2a–e",
        statement: "power-output-based power coefficient C_P^M is not an adequate objective function as its predictions deviate from empirical data by several orders of magnitude for larger m … optimising power-consumption-based power coefficient C_P^T gives reasonable results (similar to optimising U or COT)",
    };
    let rule = "deviation of a CMA-ES optimum (feasible ones only) from the empirical laws U = 0.50 m^0.27, COT = 0.33 m^−0.24: dev = max(|log10(U/law)|, |log10(COT/law)|) [decades]; part 1: the mean dev of the C_P^M optima over the upper half of the run's log-mass range is ≥ 1 decade (reproduced), ≥ 0.5 (partly), else not reproduced; part 2: the C_P^T optimum has dev ≤ 0.5 at every m (partly at ≥ 75 %); parts combined";
    let ms: Vec<f64> = s.masses.iter().map(|d| d.m).collect();
    let (lo, hi) = min_max(&ms);
    let mid = (lo * hi).sqrt();
    let dev = |name: &str, keep: &dyn Fn(f64) -> bool| -> Vec<(f64, f64)> {
        s.masses
            .iter()
            .filter(|d| keep(d.m))
            .filter_map(|d| {
                let o = d.alternatives.get(name)?;
                o.feasible.then(|| (d.m, law_deviation(d.m, o)))
            })
            .filter(|x| x.1.is_finite())
            .collect()
    };
    let dm = dev("C_P_M", &|m| m >= mid);
    let mean_m = dm.iter().map(|x| x.1).sum::<f64>() / dm.len() as f64;
    let v1 = if dm.is_empty() {
        Verdict::NotTestable
    } else if mean_m >= 1.0 {
        Verdict::Reproduced
    } else if mean_m >= 0.5 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    let dt = dev("C_P_T", &|_| true);
    let pass_t: Vec<bool> = dt.iter().map(|x| x.1 <= 0.5).collect();
    let (_, max_t) = min_max(&dt.iter().map(|x| x.1).collect::<Vec<_>>());
    let pi_dev: Vec<f64> = s
        .nonempty()
        .flat_map(|d| {
            [Opt::U, Opt::Cot]
                .into_iter()
                .filter_map(move |o| d.opt(o).map(|x| law_deviation(d.m, x)))
        })
        .collect();
    let (_, max_pi) = min_max(&pi_dev);
    claim(
        spec,
        rule,
        format!(
            "C_P^M optima at m ≥ {} kg: mean dev {} decades ({} masses); C_P^T optima: dev ≤ 0.5 at {} masses, max {} decades; for comparison Π's optima deviate by at most {} decades",
            sig(mid), sig(mean_m), dm.len(), count(&pass_t), sig(max_t), sig(max_pi)
        ),
        json!({"m_large_from": mid, "mean_dev_cpm_large": mean_m, "max_dev_cpt": max_t, "max_dev_front_optima": max_pi,
               "dev_cpm": dm.iter().map(|x| json!([x.0, x.1])).collect::<Vec<_>>(),
               "dev_cpt": dt.iter().map(|x| json!([x.0, x.1])).collect::<Vec<_>>()}),
        combine(&[v1, every_mass(&pass_t)]),
    )
}

/// `max_{x ≤ L/2} |r(x)| / r(L)` of an organism's envelope (S.2; r(L) = ĥ_T).
pub fn anterior_envelope(o: &Organism) -> f64 {
    use crate::model::motion::{envelope, envelope_coefficients};
    let r = envelope_coefficients(o.xi[2], o.xi[3]);
    let tail = envelope(r, 1.0).abs();
    (0..=100)
        .map(|i| envelope(r, 0.5 * i as f64 / 100.0).abs())
        .fold(0.0, f64::max)
        / tail
}

/// §4, Fig. 3: COT-optimal envelopes confined to the aft body.
pub fn aft_envelope(s: &Study) -> Claim {
    let spec = Spec {
        id: "aft_envelope",
        section: "§4, Fig. 3",
        statement: "Considering (r(x))_COT-opt, the motion is largely confined to the aft part of the body which, together with λ'_b = 1, consistently resembles the (sub)carangiform motion",
    };
    let rule = "the envelope r(x) of S.2 from R0, R1: (r(x))_COT-opt is aft-confined when max over the anterior half (x ≤ L/2) of |r| ≤ r(L)/3; at every m (partly at ≥ 75 %)";
    let ms: Vec<f64> = s.nonempty().map(|d| d.m).collect();
    let a_cot: Vec<f64> = s
        .nonempty()
        .map(|d| d.opt(Opt::Cot).map_or(f64::NAN, anterior_envelope))
        .collect();
    let a_u: Vec<f64> = s
        .nonempty()
        .map(|d| d.opt(Opt::U).map_or(f64::NAN, anterior_envelope))
        .collect();
    let pass: Vec<bool> = a_cot.iter().map(|&a| a <= 1.0 / 3.0).collect();
    let (lo, hi) = min_max(&a_cot);
    let (ulo, uhi) = min_max(&a_u);
    claim(
        spec,
        rule,
        format!(
            "anterior-half max |r|/r(L) of the COT-optimal organisms from {} to {}, ≤ 1/3 at {} masses (fails at m = {}); U-optimal: {} to {}",
            sig(lo), sig(hi), count(&pass), list(&failing_masses(&ms, &pass)), sig(ulo), sig(uhi)
        ),
        json!({"masses": ms, "anterior_cot_opt": a_cot, "anterior_u_opt": a_u}),
        every_mass(&pass),
    )
}

/// The caudal-peduncle depth of an organism's height profile d(x) (eq. 9): with d_min the
/// smallest height on x ∈ [L/2, L) at x*, `1 − d_min / min(d(L), max_{x < x*} d)`, or 0 when
/// the minimum is at the tail.
pub fn peduncle_depth(o: &Organism) -> f64 {
    use crate::model::shape::ShapeParams;
    let shape = ShapeParams {
        tail_height: o.xi[4],
        width: o.xi[5],
        coefficients: [o.xi[6], o.xi[7], o.xi[8]],
    };
    let n = 400;
    let d: Vec<f64> = (0..=n)
        .map(|i| shape.height((i as f64 / n as f64).sqrt()))
        .collect();
    let tail = d[n];
    let (k, d_min) = (n / 2..n)
        .map(|i| (i, d[i]))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a non-empty aft half");
    if d_min >= tail {
        return 0.0;
    }
    let before = d[..k].iter().copied().fold(0.0, f64::max);
    let reference = tail.min(before);
    if reference <= 0.0 {
        0.0
    } else {
        (1.0 - d_min / reference).max(0.0)
    }
}

/// §4, Fig. 4: a caudal peduncle, more pronounced for COT-optimal organisms at m = 1 … 100 kg.
pub fn caudal_peduncle(s: &Study) -> Claim {
    let spec = Spec {
        id: "caudal_peduncle",
        section: "§4, Fig. 4",
        statement: "the emergence of the caudal peduncle that is more pronounced for COT-optimal organisms in the range m = 1 ∼ 100 kg",
    };
    let rule = "peduncle depth p of the height profile d(x) of eq. (9) from D/L, C0–C2: d_min = min of d on [L/2, L) at x*, p = 1 − d_min / min(d(L), max_{x<x*} d) (0 if d_min ≥ d(L)); a peduncle when p ≥ 0.2; part 1: the COT-optimal organism has one at every m in [1, 100] kg (partly at ≥ 75 %); part 2: mean p of the COT-optimal organisms > mean p of the U-optimal ones over that range; parts combined; not testable without masses in [1, 100] kg";
    let in_range: Vec<&MassData> = s
        .nonempty()
        .filter(|d| (1.0..=100.0).contains(&d.m))
        .collect();
    let ms: Vec<f64> = in_range.iter().map(|d| d.m).collect();
    let p_cot: Vec<f64> = in_range
        .iter()
        .map(|d| d.opt(Opt::Cot).map_or(f64::NAN, peduncle_depth))
        .collect();
    let p_u: Vec<f64> = in_range
        .iter()
        .map(|d| d.opt(Opt::U).map_or(f64::NAN, peduncle_depth))
        .collect();
    let pass: Vec<bool> = p_cot.iter().map(|&p| p >= 0.2).collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let v2 = if in_range.is_empty() {
        Verdict::NotTestable
    } else {
        holds(mean(&p_cot) > mean(&p_u))
    };
    claim(
        spec,
        rule,
        format!(
            "masses in [1, 100] kg: {}; COT-optimal depth p = {}; U-optimal p = {}; peduncle (p ≥ 0.2) at {} COT-optimal organisms",
            list(&ms),
            p_cot.iter().map(|&p| sig(p)).collect::<Vec<_>>().join(", "),
            p_u.iter().map(|&p| sig(p)).collect::<Vec<_>>().join(", "),
            count(&pass)
        ),
        json!({"masses": ms, "depth_cot_opt": p_cot, "depth_u_opt": p_u}),
        combine(&[every_mass(&pass), v2]),
    )
}

/// §4, Figs. S12e,f: D and B reach 0.4 L in some cases.
pub fn lateral_dimensions(s: &Study) -> Claim {
    let spec = Spec {
        id: "lateral_dimensions",
        section: "§4, Figs. S12e,f",
        statement: "Although the shapes are mostly slender, lateral dimensions D and B reach 0.4L in some cases",
    };
    let rule = "the largest D/L and B/L over every Π(m); each reaches 0.4 L when ≥ 0.38 (5 % tolerance); reproduced if both do, partly if one does, else not reproduced";
    let (_, d) = min_max(&all_front_values(s, "D_over_L"));
    let (_, b) = min_max(&all_front_values(s, "B_over_L"));
    let (a1, a2) = (d >= 0.38, b >= 0.38);
    let verdict = if !d.is_finite() || !b.is_finite() {
        Verdict::NotTestable
    } else if a1 && a2 {
        Verdict::Reproduced
    } else if a1 || a2 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    claim(
        spec,
        rule,
        format!("max D/L = {}, max B/L = {} over all Π", sig(d), sig(b)),
        json!({"max_D_over_L": d, "max_B_over_L": b}),
        verdict,
    )
}

/// ESM 1.3.1: CMA-ES extremes equal to MO-CMA-ES's.
pub fn cmaes_extremes(s: &Study) -> Claim {
    let spec = Spec {
        id: "cmaes_extremes",
        section: "ESM 1.3.1",
        statement: "We have compared the results obtained by MO-CMA-ES to the results obtained by single-objective CMA-ES, running it separately for COT and U optimisation … The comparison shows no difference in results between the two methods",
    };
    let rule = "per mass, the CMA-ES `U` optimum's U and the `COT` optimum's COT against Π's U-optimal U and COT-optimal COT; the same when both optima are feasible and both relative differences are ≤ 1 % in magnitude; at every m with both runs (partly at ≥ 75 %)";
    let mut ms = Vec::new();
    let mut pass = Vec::new();
    let (mut du, mut dc) = (Vec::new(), Vec::new());
    let mut infeasible = 0usize;
    for d in s.nonempty() {
        let (Some(cu), Some(cc)) = (d.alternatives.get("U"), d.alternatives.get("COT")) else {
            continue;
        };
        let fu = d.opt(Opt::U).map_or(f64::NAN, |o| o.get("U"));
        let fc = d.opt(Opt::Cot).map_or(f64::NAN, |o| o.get("COT"));
        let ru = (cu.get("U") - fu) / fu;
        let rc = (cc.get("COT") - fc) / fc;
        ms.push(d.m);
        infeasible += usize::from(!(cu.feasible && cc.feasible));
        pass.push(cu.feasible && cc.feasible && ru.abs() <= 0.01 && rc.abs() <= 0.01);
        du.push(ru);
        dc.push(rc);
    }
    let better_u = du.iter().filter(|&&r| r > 0.01).count();
    let better_c = dc.iter().filter(|&&r| r < -0.01).count();
    let (ulo, uhi) = min_max(&du);
    let (clo, chi) = min_max(&dc);
    claim(
        spec,
        rule,
        format!(
            "equal within 1 % at {} masses (differs at m = {}); (U_CMA − U_Π)/U_Π from {} to {} (CMA-ES faster by > 1 % at {}); (COT_CMA − COT_Π)/COT_Π from {} to {} (CMA-ES cheaper by > 1 % at {}); infeasible CMA-ES optima at {infeasible} masses",
            count(&pass), list(&failing_masses(&ms, &pass)), pct(ulo), pct(uhi), better_u, pct(clo), pct(chi), better_c
        ),
        json!({"masses": ms, "relative_difference_U": du, "relative_difference_COT": dc, "infeasible": infeasible}),
        every_mass(&pass),
    )
}

/// The box edge tolerance of [`bounds_inactive`] in normalised coordinates.
pub const BOUND_TOLERANCE: f64 = 0.005;

/// Appendix A(b), ESM 1.3 (Fig. S7): the bounds are never active in the final populations.
pub fn bounds_inactive(s: &Study) -> Claim {
    let spec = Spec {
        id: "bounds_inactive",
        section: "Appendix A(b); ESM 1.3, Fig. S7",
        statement: "the bounds imposed on the variables are never active in the final population … the final populations were not influenced by the bounds we set, i.e. all the solutions are found within the bounds",
    };
    let rule = "normalised variables ξ_n = (ξ − ξ_lb)/(ξ_ub − ξ_lb) (log10 Re for Re) of the feasible members of every sweep's final population; a member is at a bound when some ξ_n < 0.005 or > 0.995; reproduced if no member is, partly if ≤ 5 % of the members are, else not reproduced";
    let names = crate::stages::common::variable_columns();
    let mut per_var = [0usize; 9];
    let (mut total, mut at, mut on) = (0usize, 0usize, 0usize);
    for d in &s.masses {
        for run in &d.sweeps {
            for x in &run.feasible_coordinates {
                total += 1;
                let (mut near, mut exact) = (false, false);
                for (k, (&v, b)) in x.iter().zip(&s.bounds).enumerate() {
                    let n = (v - b[0]) / (b[1] - b[0]);
                    if !(BOUND_TOLERANCE..=1.0 - BOUND_TOLERANCE).contains(&n) {
                        per_var[k] += 1;
                        near = true;
                    }
                    exact |= v <= b[0] || v >= b[1];
                }
                at += usize::from(near);
                on += usize::from(exact);
            }
        }
    }
    let share = at as f64 / total as f64;
    let verdict = if total == 0 {
        Verdict::NotTestable
    } else if at == 0 {
        Verdict::Reproduced
    } else if share <= 0.05 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    let by_var: Vec<String> = names
        .iter()
        .zip(per_var)
        .filter(|(_, c)| *c > 0)
        .map(|(n, c)| format!("{n}: {c}"))
        .collect();
    claim(
        spec,
        rule,
        format!(
            "{at} of {total} feasible final members ({}) at a bound, {on} of them exactly on it (a searched point outside the box, evaluated clipped: C19){}",
            pct(share),
            if by_var.is_empty() {
                String::new()
            } else {
                format!(" ({})", by_var.join(", "))
            }
        ),
        json!({"members": total, "at_bound": at, "on_bound": on, "share": share,
               "at_bound_by_variable": names.iter().zip(per_var).map(|(n, c)| (n.to_string(), json!(c))).collect::<serde_json::Map<_, _>>()}),
        verdict,
    )
}

/// §4: the slope of U–m decreases over R_T for both optima.
pub fn u_slope_decrease(s: &Study) -> Claim {
    let spec = Spec {
        id: "u_slope_decrease",
        section: "§4, Fig. 2b",
        statement: "We find a decrease in slopes of (U)_U-opt − m and (U)_COT-opt − m over R_T, as has been previously suggested",
    };
    let rule = "the allometry fits U = a m^b below and above R_T: b_above < b_below for each optimum; reproduced if for both, partly if for one, not reproduced if for neither; not testable without fits on both sides";
    let mut parts = Vec::new();
    let mut text = Vec::new();
    let mut nums = serde_json::Map::new();
    for o in [Opt::U, Opt::Cot] {
        let b = s.fit(o.name(), "U", "below");
        let a = s.fit(o.name(), "U", "above");
        match (b, a) {
            (Some(b), Some(a)) if b.exponent.is_finite() && a.exponent.is_finite() => {
                parts.push(holds(a.exponent < b.exponent));
                text.push(format!(
                    "{}: {} below, {} above",
                    o.name(),
                    sig(b.exponent),
                    sig(a.exponent)
                ));
                nums.insert(
                    o.name().to_string(),
                    json!({"below": b.exponent, "above": a.exponent}),
                );
            }
            _ => {
                parts.push(Verdict::NotTestable);
                text.push(format!("{}: no fits on both sides of R_T", o.name()));
            }
        }
    }
    let verdict = if parts.iter().all(|&v| v == Verdict::NotTestable) {
        Verdict::NotTestable
    } else {
        match parts.iter().filter(|&&v| v == Verdict::Reproduced).count() {
            2 => Verdict::Reproduced,
            1 => Verdict::Partly,
            _ => Verdict::NotReproduced,
        }
    };
    claim(
        spec,
        rule,
        format!("U exponents {}", text.join("; ")),
        Value::Object(nums),
        verdict,
    )
}

/// §4: a change of slope over R_T is common to almost all quantities.
pub fn slope_change_common(s: &Study) -> Claim {
    let spec = Spec {
        id: "slope_change_common",
        section: "§4, Figs. 2, S12",
        statement: "Different behaviour in R_T, accompanied with the change of (·)_U-opt − m and (·)_COT-opt − m slopes over it, is a common feature of almost all quantities describing Π(m)",
    };
    let rule = "for each optimum and each quantity of the allometry fits with confidence intervals on both sides of R_T: the slope changes when the two exponent intervals are disjoint; reproduced if ≥ 75 % of the testable pairs change, partly if ≥ 50 %, else not reproduced; not testable without such pairs";
    let mut changed = Vec::new();
    let mut unchanged = Vec::new();
    for b in s.fits.iter().filter(|f| f.segment == "below") {
        let Some(a) = s.fit(&b.optimum, &b.quantity, "above") else {
            continue;
        };
        let ok = |f: &Fit| f.exponent_lo.is_finite() && f.exponent_hi.is_finite();
        if !ok(a) || !ok(b) {
            continue;
        }
        let disjoint = a.exponent_hi < b.exponent_lo || b.exponent_hi < a.exponent_lo;
        let key = format!("{} {}", b.optimum, b.quantity);
        if disjoint {
            changed.push(key);
        } else {
            unchanged.push(key);
        }
    }
    let n = changed.len() + unchanged.len();
    let frac = changed.len() as f64 / n as f64;
    let verdict = if n == 0 {
        Verdict::NotTestable
    } else if frac >= 0.75 {
        Verdict::Reproduced
    } else if frac >= 0.5 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    claim(
        spec,
        rule,
        if n == 0 {
            "not testable: no (optimum, quantity) pair has exponent intervals on both sides of R_T (needs an R_T and ≥ 3 masses on each side)".to_string()
        } else {
            format!(
                "slope changes at {} of {n} (optimum, quantity) pairs; unchanged: {}",
                changed.len(),
                if unchanged.is_empty() {
                    "none".into()
                } else {
                    unchanged.join(", ")
                }
            )
        },
        json!({"changed": changed, "unchanged": unchanged}),
        verdict,
    )
}

/// Abstract, §4: the optimal organisms' U and COT against the empirical laws.
pub fn empirical_laws(s: &Study) -> Claim {
    let spec = Spec {
        id: "empirical_laws",
        section: "Abstract; §4, Figs. 2b,c",
        statement: "Our results are corroborated by empirical data from swimming animals over nine orders of magnitude in size",
    };
    let rule = "the allometry `empirical` rows for U (law 0.50 m^0.27) and COT (law 0.33 m^−0.24), per optimum and segment: the optimal organisms lie within half a decade of the law on average (|mean log10 ratio| ≤ 0.5); reproduced if every row does, partly if ≥ 50 % do, else not reproduced; the fitted exponents next to the laws' are listed";
    let rows: Vec<&EmpiricalFit> = s
        .empirical
        .iter()
        .filter(|e| (e.quantity == "U" || e.quantity == "COT") && e.mean_log10_ratio.is_finite())
        .collect();
    let pass: Vec<bool> = rows
        .iter()
        .map(|e| e.mean_log10_ratio.abs() <= 0.5)
        .collect();
    let k = pass.iter().filter(|&&p| p).count();
    let verdict = if rows.is_empty() {
        Verdict::NotTestable
    } else if k == rows.len() {
        Verdict::Reproduced
    } else if 2 * k >= rows.len() {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    let text: Vec<String> = rows
        .iter()
        .map(|e| {
            format!(
                "{} {} {}: exponent {} [{}, {}] vs {}, mean log10 ratio {}",
                e.optimum,
                e.quantity,
                e.segment,
                sig(e.exponent),
                sig(e.exponent_lo),
                sig(e.exponent_hi),
                sig(e.law_exponent),
                sig(e.mean_log10_ratio)
            )
        })
        .collect();
    claim(
        spec,
        rule,
        format!(
            "{k}/{} within half a decade; {}",
            rows.len(),
            text.join("; ")
        ),
        json!({"rows": rows.iter().map(|e| json!({"optimum": e.optimum, "quantity": e.quantity, "segment": e.segment,
            "exponent": e.exponent, "law_exponent": e.law_exponent, "mean_log10_ratio": e.mean_log10_ratio})).collect::<Vec<_>>()}),
        verdict,
    )
}

/// Appendix A(b), ESM 1.3.1 (Fig. S8): every run converges.
pub fn convergence(s: &Study) -> Claim {
    let spec = Spec {
        id: "convergence",
        section: "Appendix A(b); ESM 1.3.1, Fig. S8",
        statement: "The optimisation converges in all cases",
    };
    let rule = "per sweep run, the logged hypervolume (fixed reference per run) at the last generation G against the last logged generation ≤ 0.9 G: converged when it grew by ≤ 1 % of its final value; at every run (partly at ≥ 75 % of the runs)";
    let mut pass = Vec::new();
    let mut worst = (f64::NAN, f64::NEG_INFINITY, 0u64);
    for d in &s.masses {
        for run in &d.sweeps {
            let Some(&(g_last, hv_last)) = run.hypervolume.last() else {
                continue;
            };
            let cut = (0.9 * g_last as f64).floor() as u64;
            let Some(&(_, hv_cut)) = run.hypervolume.iter().rev().find(|(g, _)| *g <= cut) else {
                continue;
            };
            let growth = (hv_last - hv_cut) / hv_last.abs();
            let ok = growth.is_finite() && growth <= 0.01;
            if growth.is_finite() && growth > worst.1 {
                worst = (d.m, growth, run.seed);
            }
            pass.push(ok);
        }
    }
    claim(
        spec,
        rule,
        format!(
            "converged at {} runs; largest growth over the last 10 % of generations {} (m = {} kg, seed {})",
            count(&pass),
            pct(worst.1),
            sig(worst.0),
            worst.2
        ),
        json!({"runs": pass.len(), "converged": pass.iter().filter(|&&p| p).count(),
               "largest_growth": if worst.1.is_finite() { worst.1 } else { f64::NAN }}),
        every_mass(&pass),
    )
}

/// ESM 1.3.1: NSGA-II matches MO-CMA-ES only with far more evaluations.
pub fn nsga2_comparison(s: &Study) -> Claim {
    let spec = Spec {
        id: "nsga2_comparison",
        section: "ESM 1.3.1",
        statement: "The results obtained by this method [NSGA-II] mostly match those obtained by MO-CMA-ES, but the method suffers from being stuck on local Pareto fronts … It also requires large number of generations and large population sizes for convergence",
    };
    let rule = "per NSGA-II mass, both fronts' hypervolumes in (−Ũ, COT~) with one common reference, NSGA-II run with at most MO-CMA-ES's evaluations: MO-CMA-ES's hypervolume ≥ NSGA-II's (NSGA-II needs more evaluations to match); at every NSGA-II mass (partly at ≥ 75 %)";
    let pass: Vec<bool> = s
        .nsga2
        .iter()
        .map(|c| c.mocmaes_hypervolume >= c.nsga2_hypervolume)
        .collect();
    let text: Vec<String> = s
        .nsga2
        .iter()
        .map(|c| {
            format!(
                "m = {} kg: HV {} (MO-CMA-ES, {} evaluations) vs {} (NSGA-II, {})",
                sig(c.m),
                sig(c.mocmaes_hypervolume),
                c.mocmaes_evaluations,
                sig(c.nsga2_hypervolume),
                c.nsga2_evaluations
            )
        })
        .collect();
    claim(
        spec,
        rule,
        if text.is_empty() {
            "no NSGA-II runs in this study".to_string()
        } else {
            format!("MO-CMA-ES ahead at {}; {}", count(&pass), text.join("; "))
        },
        json!({"masses": s.nsga2.iter().map(|c| c.m).collect::<Vec<_>>(),
               "hypervolume_mocmaes": s.nsga2.iter().map(|c| c.mocmaes_hypervolume).collect::<Vec<_>>(),
               "hypervolume_nsga2": s.nsga2.iter().map(|c| c.nsga2_hypervolume).collect::<Vec<_>>()}),
        every_mass(&pass),
    )
}

/// §5: the tuna-similar organism is close to COT-optimal.
pub fn tuna_cot_optimal(s: &Study) -> Claim {
    let spec = Spec {
        id: "tuna_cot_optimal",
        section: "§5, Fig. 5",
        statement: "the tuna-similar organism being close to COT-optimal — a feat for which tuna is often noted",
    };
    let rule = "for each outline whose species names a tuna, the best shape match's position on its front t = row/(|Π| − 1) (0 = COT-optimal end, 1 = U-optimal end; Π sorted by U); close to COT-optimal when t ≤ 0.25; reproduced if for every tuna outline, partly if for some, else not reproduced; not testable without a tuna outline";
    let tuna: Vec<&Match> = s
        .matches
        .iter()
        .filter(|m| m.species.to_lowercase().contains("tuna") && m.front_size > 0)
        .collect();
    let pos: Vec<f64> = tuna
        .iter()
        .map(|m| {
            if m.front_size > 1 {
                m.front_row as f64 / (m.front_size - 1) as f64
            } else {
                0.0
            }
        })
        .collect();
    let pass: Vec<bool> = pos.iter().map(|&t| t <= 0.25).collect();
    let k = pass.iter().filter(|&&p| p).count();
    let verdict = if pass.is_empty() {
        Verdict::NotTestable
    } else if k == pass.len() {
        Verdict::Reproduced
    } else if k > 0 {
        Verdict::Partly
    } else {
        Verdict::NotReproduced
    };
    let text: Vec<String> = tuna
        .iter()
        .zip(&pos)
        .map(|(m, t)| {
            format!(
                "{}: S = {}, m = {} kg, row {} of {}, t = {}",
                m.outline,
                sig(m.s),
                sig(m.m),
                m.front_row,
                m.front_size,
                sig(*t)
            )
        })
        .collect();
    claim(
        spec,
        rule,
        if text.is_empty() {
            "no tuna outline among the similarity matches".to_string()
        } else {
            text.join("; ")
        },
        json!({"outlines": tuna.iter().map(|m| m.outline.clone()).collect::<Vec<_>>(), "position": pos}),
        verdict,
    )
}

/// Ranks (1-based, ties averaged).
fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            r[k] = avg;
        }
        i = j + 1;
    }
    r
}

/// Spearman's rank correlation (NaN for fewer than 3 pairs or a constant series).
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let pairs: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(&a, &b)| (a, b))
        .collect();
    if pairs.len() < 3 {
        return f64::NAN;
    }
    let rx = ranks(&pairs.iter().map(|p| p.0).collect::<Vec<_>>());
    let ry = ranks(&pairs.iter().map(|p| p.1).collect::<Vec<_>>());
    let n = rx.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    sxy / (sxx * syy).sqrt()
}

/// §4, ESM 6.2 (Fig. S12c): T grows with m while max v_r falls.
pub fn period_vs_contraction(s: &Study) -> Claim {
    let spec = Spec {
        id: "period_vs_contraction",
        section: "§4; ESM 6.2, Fig. S12c",
        statement: "We find that the increase in T with m is correlated with the decrease in maximum max v_r",
    };
    let rule = "per optimum over the masses: Spearman's ρ(m, T) ≥ 0.5 (T increases with m) and ρ(T, max v_r) ≤ −0.5; reproduced if for both optima, partly if for one, else not reproduced; not testable with fewer than 3 masses";
    let mut parts = Vec::new();
    let mut text = Vec::new();
    let mut nums = serde_json::Map::new();
    for (k, o) in [Opt::U, Opt::Cot].into_iter().enumerate() {
        let t = optima_series(s, "T");
        let v = optima_series(s, "vr_max");
        let pick = |x: &(f64, f64, f64)| if k == 0 { x.1 } else { x.2 };
        let ms: Vec<f64> = t.iter().map(|x| x.0).collect();
        let tv: Vec<f64> = t.iter().map(pick).collect();
        let vv: Vec<f64> = v.iter().map(pick).collect();
        let (r_mt, r_tv) = (spearman(&ms, &tv), spearman(&tv, &vv));
        parts.push(if r_mt.is_nan() || r_tv.is_nan() {
            Verdict::NotTestable
        } else {
            holds(r_mt >= 0.5 && r_tv <= -0.5)
        });
        text.push(format!(
            "{}: ρ(m, T) = {}, ρ(T, max v_r) = {}",
            o.name(),
            sig(r_mt),
            sig(r_tv)
        ));
        nums.insert(
            o.name().to_string(),
            json!({"rho_m_T": r_mt, "rho_T_vr_max": r_tv}),
        );
    }
    let verdict = if parts.contains(&Verdict::NotTestable) {
        Verdict::NotTestable
    } else {
        match parts.iter().filter(|&&v| v == Verdict::Reproduced).count() {
            2 => Verdict::Reproduced,
            1 => Verdict::Partly,
            _ => Verdict::NotReproduced,
        }
    };
    claim(spec, rule, text.join("; "), Value::Object(nums), verdict)
}

/// Every claim, in report order.
pub fn all(s: &Study) -> Vec<Claim> {
    CHECKS.iter().map(|f| f(s)).collect()
}

/// The check functions, in report order.
pub const CHECKS: &[fn(&Study) -> Claim] = &[
    re_span,
    transition_regions,
    speed_range,
    re_order,
    mu_max,
    period,
    tail_amplitude,
    muscle_efficiency,
    max_local_efficiency,
    cot_underprediction,
    power_coefficients,
    aft_envelope,
    caudal_peduncle,
    lateral_dimensions,
    cmaes_extremes,
    bounds_inactive,
    u_slope_decrease,
    slope_change_common,
    empirical_laws,
    period_vs_contraction,
    convergence,
    nsga2_comparison,
    tuna_cot_optimal,
];

#[cfg(test)]
mod tests {
    use super::*;

    fn org(q: &[(&str, f64)], xi: [f64; 9]) -> Organism {
        Organism {
            xi,
            q: q.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
            feasible: true,
        }
    }

    /// ξ of a carangiform envelope (r/ĥ_T = 0.2 at the head, 0.1 mid-body, 1 at the tail) and
    /// a body with a caudal peduncle (C = 0.1, −0.2, 0.1).
    const CARANGIFORM_PEDUNCLE: [f64; 9] = [1e5, 0.1, 0.35, 0.4, 0.1, 0.1, 0.1, -0.2, 0.1];
    /// ξ of a linear (anguilliform-like) envelope and a body without peduncle (C = 0).
    const ANGUILLIFORM_PLAIN: [f64; 9] = [1e5, 0.1, 0.5, 0.5, 0.1, 0.1, 0.0, 0.0, 0.0];

    fn fit(optimum: &str, quantity: &str, segment: &str, b: f64, half: f64) -> Fit {
        Fit {
            optimum: optimum.into(),
            quantity: quantity.into(),
            segment: segment.into(),
            n: 10,
            exponent: b,
            exponent_lo: b - half,
            exponent_hi: b + half,
            prefactor: 1.0,
            r2: 0.99,
        }
    }

    /// A synthetic study built to satisfy every claim as the paper states it.
    fn paper_like() -> Study {
        let mut masses = Vec::new();
        for i in 0..=36 {
            let m = 10f64.powf(-3.0 + 0.25 * i as f64);
            let flip = if m < 1.0 { 0.8 } else { 1.25 };
            let ht_cot = 0.1 * m.powf(-0.02);
            let u_u = 0.15 * m.powf(0.15);
            let t_u = 0.5 * m.powf(0.1);
            let quantities = |u: f64, cot: f64, re: f64, t: f64, ht: f64, mu: f64, eta: f64| {
                vec![
                    ("U", u),
                    ("COT", cot),
                    ("Re", re),
                    ("T", t),
                    ("U_over_L", 0.8 * m.powf(-0.1) * u / u_u),
                    ("hT_total_over_L", ht),
                    ("mu_max", mu),
                    ("vr_max", 0.5 * m.powf(-0.05)),
                    ("eta_muscle", eta),
                    ("eta_local_max", 0.4),
                    ("D_over_L", if i == 20 { 0.4 } else { 0.1 }),
                    ("B_over_L", if i == 20 { 0.4 } else { 0.1 }),
                ]
            };
            let cot_opt = org(
                &quantities(
                    0.8 * u_u,
                    0.7 * law_cot(m),
                    1.4e4 * m.sqrt(),
                    1.5 * t_u,
                    ht_cot,
                    0.8,
                    0.2,
                ),
                CARANGIFORM_PEDUNCLE,
            );
            let mid = org(
                &quantities(
                    0.9 * u_u,
                    law_cot(m),
                    1.7e4 * m.sqrt(),
                    1.2 * t_u,
                    ht_cot,
                    0.9,
                    0.1,
                ),
                CARANGIFORM_PEDUNCLE,
            );
            let u_opt = org(
                &quantities(
                    u_u,
                    1.5 * law_cot(m),
                    2e4 * m.sqrt(),
                    t_u,
                    flip * ht_cot,
                    1.0,
                    0.03,
                ),
                ANGUILLIFORM_PLAIN,
            );
            let mut alternatives = BTreeMap::new();
            alternatives.insert("U".to_string(), u_opt.clone());
            alternatives.insert("COT".to_string(), cot_opt.clone());
            alternatives.insert(
                "C_P_M".to_string(),
                org(
                    &[("U", 0.01 * law_u(m)), ("COT", law_cot(m))],
                    ANGUILLIFORM_PLAIN,
                ),
            );
            alternatives.insert(
                "C_P_T".to_string(),
                org(&[("U", law_u(m)), ("COT", law_cot(m))], ANGUILLIFORM_PLAIN),
            );
            masses.push(MassData {
                m,
                front: vec![cot_opt, mid, u_opt],
                u_opt: Some(2),
                cot_opt: Some(0),
                alternatives,
                sweeps: vec![SweepRun {
                    seed: 1,
                    feasible_coordinates: vec![[0.5; 9]; 4],
                    population: 5,
                    hypervolume: vec![(0, 0.5), (9, 0.995), (10, 1.0)],
                }],
            });
        }
        let mut fits = Vec::new();
        for (o, below, above) in [("u_opt", 0.3, 0.1), ("cot_opt", 0.2, 0.05)] {
            fits.push(fit(o, "U", "below", below, 0.02));
            fits.push(fit(o, "U", "above", above, 0.02));
            fits.push(fit(o, "hT_total_over_L", "below", -0.1, 0.02));
            fits.push(fit(o, "hT_total_over_L", "above", -0.3, 0.05));
        }
        let empirical = ["u_opt", "cot_opt"]
            .iter()
            .flat_map(|o| {
                ["U", "COT"].map(|q| EmpiricalFit {
                    optimum: o.to_string(),
                    segment: "below".into(),
                    quantity: q.into(),
                    law: "law".into(),
                    law_exponent: 0.27,
                    exponent: 0.25,
                    exponent_lo: 0.2,
                    exponent_hi: 0.3,
                    mean_log10_ratio: 0.1,
                })
            })
            .collect();
        Study {
            masses,
            rt_u: Some([1.0, 10.0]),
            rt_cot: Some([10.0, 100.0]),
            fits,
            empirical,
            bounds: [[0.0, 1.0]; 9],
            eta_local_bound: 0.446,
            matches: vec![Match {
                outline: "krm_skipjack_tuna".into(),
                species: "Skipjack tuna".into(),
                s: 0.9,
                m: 1.0,
                front_row: 0,
                front_size: 3,
            }],
            nsga2: vec![Nsga2Comparison {
                m: 1.0,
                mocmaes_evaluations: 1000,
                mocmaes_hypervolume: 1.0,
                nsga2_evaluations: 990,
                nsga2_hypervolume: 0.8,
            }],
        }
    }

    fn verdict(f: fn(&Study) -> Claim, s: &Study) -> Verdict {
        f(s).verdict
    }

    /// Apply `f` to the quantity `q` of the U-optimal (`u`) or COT-optimal organism at every mass.
    fn set(s: &mut Study, o: Opt, q: &str, f: impl Fn(f64, f64) -> f64) {
        for d in &mut s.masses {
            let i = match o {
                Opt::U => d.u_opt.unwrap(),
                Opt::Cot => d.cot_opt.unwrap(),
            };
            let m = d.m;
            let v = d.front[i].q.get_mut(q).unwrap();
            *v = f(m, *v);
        }
    }

    #[test]
    fn the_shared_rules() {
        assert_eq!(every_mass(&[]), Verdict::NotTestable);
        assert_eq!(every_mass(&[true; 4]), Verdict::Reproduced);
        assert_eq!(every_mass(&[true, true, true, false]), Verdict::Partly);
        assert_eq!(
            every_mass(&[true, true, false, false]),
            Verdict::NotReproduced
        );
        use Verdict::*;
        assert_eq!(combine(&[Reproduced, Reproduced]), Reproduced);
        assert_eq!(combine(&[Reproduced, NotTestable]), Partly);
        assert_eq!(combine(&[NotReproduced, NotTestable]), NotReproduced);
        assert_eq!(combine(&[NotTestable, NotTestable]), NotTestable);
        assert_eq!(combine(&[Reproduced, NotReproduced]), Partly);
        assert_eq!(sig(0.1234), "0.123");
        assert_eq!(sig(12.345), "12.3");
        assert_eq!(sig(1.5e6), "1.50e6");
        assert!((spearman(&[1.0, 2.0, 3.0, 4.0], &[4.0, 3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
        assert!(spearman(&[1.0, 2.0], &[1.0, 2.0]).is_nan());
    }

    #[test]
    fn shape_and_envelope_measures() {
        let o = |xi| org(&[], xi);
        assert!(peduncle_depth(&o(CARANGIFORM_PEDUNCLE)) > 0.25);
        assert_eq!(peduncle_depth(&o(ANGUILLIFORM_PLAIN)), 0.0);
        assert!((anterior_envelope(&o(CARANGIFORM_PEDUNCLE)) - 0.2).abs() < 1e-12);
        assert!((anterior_envelope(&o(ANGUILLIFORM_PLAIN)) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_study_as_the_paper_describes_it_reproduces_every_claim() {
        let s = paper_like();
        for c in all(&s) {
            assert_eq!(c.verdict, Verdict::Reproduced, "{}: {}", c.id, c.measured);
        }
        assert_eq!(all(&s).len(), CHECKS.len());
    }

    #[test]
    fn claims_about_the_ends_of_the_mass_range_need_the_whole_range() {
        let mut s = paper_like();
        s.masses.retain(|d| d.m <= 1e4);
        assert_eq!(verdict(re_span, &s), Verdict::NotTestable);
        assert_eq!(verdict(speed_range, &s), Verdict::NotTestable);
        assert!(re_span(&s).measured.contains("not testable"));
    }

    #[test]
    fn re_span_fails_for_a_narrow_range() {
        let mut s = paper_like();
        for d in &mut s.masses {
            for o in &mut d.front {
                o.q.insert("Re".into(), 1e5);
            }
        }
        assert_eq!(verdict(re_span, &s), Verdict::NotReproduced);
    }

    #[test]
    fn transition_regions_in_the_wrong_order_or_absent() {
        let mut s = paper_like();
        std::mem::swap(&mut s.rt_u, &mut s.rt_cot);
        assert_eq!(verdict(transition_regions, &s), Verdict::Partly);
        s.rt_u = None;
        s.rt_cot = None;
        assert_eq!(verdict(transition_regions, &s), Verdict::NotReproduced);
    }

    #[test]
    fn speeds_a_hundred_times_too_large() {
        let mut s = paper_like();
        set(&mut s, Opt::U, "U", |_, v| 100.0 * v);
        set(&mut s, Opt::Cot, "U", |_, v| 100.0 * v);
        assert_eq!(verdict(speed_range, &s), Verdict::NotReproduced);
    }

    #[test]
    fn re_order_reversed() {
        let mut s = paper_like();
        set(&mut s, Opt::U, "Re", |_, v| 0.1 * v);
        assert_eq!(verdict(re_order, &s), Verdict::NotReproduced);
    }

    #[test]
    fn mu_max_below_one_for_the_fastest_and_one_for_the_cheapest() {
        let mut s = paper_like();
        set(&mut s, Opt::U, "mu_max", |_, _| 0.9);
        set(&mut s, Opt::Cot, "mu_max", |_, _| 1.0);
        assert_eq!(verdict(mu_max, &s), Verdict::NotReproduced);
    }

    #[test]
    fn short_periods_in_the_wrong_order() {
        let mut s = paper_like();
        for d in &mut s.masses {
            for (i, o) in d.front.iter_mut().enumerate() {
                o.q.insert("T".into(), 0.05 * (1.0 + i as f64));
            }
        }
        assert_eq!(verdict(period, &s), Verdict::NotReproduced);
    }

    #[test]
    fn large_growing_amplitudes_without_the_flip() {
        let mut s = paper_like();
        set(&mut s, Opt::U, "hT_total_over_L", |m, _| {
            if m < 1.0 {
                0.6
            } else {
                0.4
            }
        });
        set(&mut s, Opt::Cot, "hT_total_over_L", |_, _| 0.5);
        for f in &mut s.fits {
            if f.quantity == "hT_total_over_L" {
                f.exponent = 0.2;
            }
        }
        assert_eq!(verdict(tail_amplitude, &s), Verdict::NotReproduced);
    }

    #[test]
    fn muscle_efficiency_out_of_range() {
        let mut s = paper_like();
        for d in &mut s.masses {
            for o in &mut d.front {
                o.q.insert("eta_muscle".into(), 0.6);
            }
        }
        assert_eq!(verdict(muscle_efficiency, &s), Verdict::NotReproduced);
    }

    #[test]
    fn a_wrong_local_efficiency_bound_exceeded_by_organisms() {
        let mut s = paper_like();
        s.eta_local_bound = 0.30;
        assert_eq!(verdict(max_local_efficiency, &s), Verdict::NotReproduced);
        // The model's own bound with the paper's G is checked for real.
        s.eta_local_bound = crate::model::muscle::maximum_local_efficiency(4.0).0;
        assert_ne!(verdict(max_local_efficiency, &s), Verdict::NotReproduced);
    }

    #[test]
    fn cot_over_predicted_or_far_too_low() {
        let mut s = paper_like();
        set(&mut s, Opt::Cot, "COT", |m, _| 3.0 * law_cot(m));
        assert_eq!(verdict(cot_underprediction, &s), Verdict::NotReproduced);
        set(&mut s, Opt::Cot, "COT", |m, _| 0.01 * law_cot(m));
        assert_eq!(verdict(cot_underprediction, &s), Verdict::Partly);
    }

    #[test]
    fn power_coefficients_the_other_way_round() {
        let mut s = paper_like();
        for d in &mut s.masses {
            let m = d.m;
            d.alternatives.get_mut("C_P_M").unwrap().q =
                [("U".to_string(), law_u(m)), ("COT".to_string(), law_cot(m))].into();
            d.alternatives.get_mut("C_P_T").unwrap().q = [
                ("U".to_string(), 0.01 * law_u(m)),
                ("COT".to_string(), law_cot(m)),
            ]
            .into();
        }
        assert_eq!(verdict(power_coefficients, &s), Verdict::NotReproduced);
    }

    #[test]
    fn anguilliform_cheapest_organisms() {
        let mut s = paper_like();
        for d in &mut s.masses {
            d.front[0].xi = ANGUILLIFORM_PLAIN;
        }
        assert_eq!(verdict(aft_envelope, &s), Verdict::NotReproduced);
        assert_eq!(verdict(caudal_peduncle, &s), Verdict::NotReproduced);
        s.masses.retain(|d| d.m < 1.0);
        assert_eq!(verdict(caudal_peduncle, &s), Verdict::NotTestable);
    }

    #[test]
    fn slender_bodies_only() {
        let mut s = paper_like();
        for d in &mut s.masses {
            for o in &mut d.front {
                o.q.insert("D_over_L".into(), 0.1);
                o.q.insert("B_over_L".into(), 0.1);
            }
        }
        assert_eq!(verdict(lateral_dimensions, &s), Verdict::NotReproduced);
        s.masses[3].front[1].q.insert("D_over_L".into(), 0.45);
        assert_eq!(verdict(lateral_dimensions, &s), Verdict::Partly);
    }

    #[test]
    fn cmaes_finds_faster_organisms() {
        let mut s = paper_like();
        for d in &mut s.masses {
            let o = d.alternatives.get_mut("U").unwrap();
            let u = o.get("U");
            o.q.insert("U".into(), 1.1 * u);
        }
        assert_eq!(verdict(cmaes_extremes, &s), Verdict::NotReproduced);
        let mut s = paper_like();
        for d in s.masses.iter_mut().take(20) {
            d.alternatives.get_mut("COT").unwrap().feasible = false;
        }
        assert_eq!(verdict(cmaes_extremes, &s), Verdict::NotReproduced);
    }

    #[test]
    fn final_members_on_the_box() {
        let mut s = paper_like();
        s.masses[0].sweeps[0].feasible_coordinates[0][4] = 1.0;
        assert_eq!(verdict(bounds_inactive, &s), Verdict::Partly);
        for d in &mut s.masses {
            for x in &mut d.sweeps[0].feasible_coordinates {
                x[1] = 0.0;
            }
        }
        assert_eq!(verdict(bounds_inactive, &s), Verdict::NotReproduced);
    }

    #[test]
    fn u_slopes_increasing_and_unchanged_slopes() {
        let mut s = paper_like();
        for f in &mut s.fits {
            if f.quantity == "U" && f.segment == "above" {
                f.exponent = 0.5;
            }
        }
        assert_eq!(verdict(u_slope_decrease, &s), Verdict::NotReproduced);
        for f in &mut s.fits {
            f.exponent = 0.1;
            f.exponent_lo = 0.0;
            f.exponent_hi = 0.2;
        }
        assert_eq!(verdict(slope_change_common, &s), Verdict::NotReproduced);
        s.fits.clear();
        assert_eq!(verdict(slope_change_common, &s), Verdict::NotTestable);
        assert_eq!(verdict(u_slope_decrease, &s), Verdict::NotTestable);
    }

    #[test]
    fn far_from_the_empirical_laws() {
        let mut s = paper_like();
        for e in &mut s.empirical {
            e.mean_log10_ratio = 1.2;
        }
        assert_eq!(verdict(empirical_laws, &s), Verdict::NotReproduced);
    }

    #[test]
    fn contraction_rate_growing_with_the_period() {
        let mut s = paper_like();
        for o in [Opt::U, Opt::Cot] {
            set(&mut s, o, "vr_max", |m, _| 0.1 * m.powf(0.05));
        }
        assert_eq!(verdict(period_vs_contraction, &s), Verdict::NotReproduced);
    }

    #[test]
    fn runs_still_improving() {
        let mut s = paper_like();
        for d in &mut s.masses {
            d.sweeps[0].hypervolume = vec![(0, 0.1), (9, 0.5), (10, 1.0)];
        }
        assert_eq!(verdict(convergence, &s), Verdict::NotReproduced);
    }

    #[test]
    fn nsga2_ahead_of_mocmaes() {
        let mut s = paper_like();
        s.nsga2[0].nsga2_hypervolume = 2.0;
        assert_eq!(verdict(nsga2_comparison, &s), Verdict::NotReproduced);
        s.nsga2.clear();
        assert_eq!(verdict(nsga2_comparison, &s), Verdict::NotTestable);
    }

    #[test]
    fn a_fast_tuna() {
        let mut s = paper_like();
        s.matches[0].front_row = 2;
        assert_eq!(verdict(tuna_cot_optimal, &s), Verdict::NotReproduced);
        s.matches.clear();
        assert_eq!(verdict(tuna_cot_optimal, &s), Verdict::NotTestable);
    }
}
