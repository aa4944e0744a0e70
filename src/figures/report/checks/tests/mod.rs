//! Tests of the claims on synthetic studies: [`paper_like`] is built to satisfy every claim as
//! the paper states it (all reproduced); each test of the section files changes it so that one
//! claim is violated and checks the verdict and that the claim says why it differs.

mod esm;
mod section4;
mod shape;

use super::rules::{law_cot, law_u};
use super::section4_shape::height_profile;
use super::*;
use std::collections::BTreeMap;

pub(super) fn org(q: &[(&str, f64)], xi: [f64; 9]) -> Organism {
    Organism {
        xi,
        q: q.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        feasible: true,
        lateral: Vec::new(),
    }
}

/// ξ of a carangiform envelope (r/ĥ_T = 0.2 at the head, 0.1 mid-body, 1 at the tail) and a
/// body whose caudal peduncle comes down to within 0.4 % of the minimum height d0 (S.10).
pub(super) const CARANGIFORM_PEDUNCLE: [f64; 9] =
    [1e5, 0.1, 0.35, 0.4, 0.1, 0.1, 0.85, -0.65, -0.7];
/// ξ of a linear envelope from 0.4 ĥ_T at the head (r = 0.4 + 0.6 x/L) and a body without
/// peduncle (C = 0).
pub(super) const HEAD_PLAIN: [f64; 9] = [1e5, 0.1, 0.7, 0.3, 0.1, 0.1, 0.0, 0.0, 0.0];

/// The transition regions of the synthetic study \[kg\].
pub(super) const RT_U: [f64; 2] = [1.0, 10.0];
pub(super) const RT_COT: [f64; 2] = [10.0, 100.0];

/// A quantity of one optimum: a m^b below its R_T, c m^e above it, and inside it the log–log
/// line between the two laws at R_T's ends times `dip`.
#[derive(Clone, Copy)]
pub(super) struct Law {
    pub below: (f64, f64),
    pub above: (f64, f64),
    pub dip: f64,
}

impl Law {
    const fn new(below: (f64, f64), above: (f64, f64), dip: f64) -> Self {
        Self { below, above, dip }
    }
    pub fn at(&self, rt: [f64; 2], m: f64) -> f64 {
        let f = |(a, b): (f64, f64), m: f64| a * f64::powf(m, b);
        let [lo, hi] = rt;
        if m < lo {
            f(self.below, m)
        } else if m > hi {
            f(self.above, m)
        } else {
            let (e0, e1) = (f(self.below, lo), f(self.above, hi));
            let t = (m / lo).ln() / (hi / lo).ln();
            self.dip * (e0.ln() + t * (e1 / e0).ln()).exp()
        }
    }
}

/// The laws of the U-optimal and the COT-optimal organism: (quantity, U-optimal, COT-optimal).
pub(super) fn laws() -> Vec<(&'static str, Law, Law)> {
    vec![
        (
            "Re",
            Law::new((4.75e5, 0.5), (4.75e5 / 10f64.sqrt(), 0.5), 1.0),
            Law::new((4.6e5 / 10f64.sqrt(), 0.5), (4.6e4, 0.5), 1.0),
        ),
        (
            "U",
            Law::new((0.2, 0.15), (0.19 / 10f64.powf(0.1), 0.1), 0.9),
            Law::new(
                (0.1, 0.15),
                (0.1 * 10f64.powf(0.05) / 100f64.powf(0.05), 0.05),
                0.9,
            ),
        ),
        (
            "T",
            Law::new((0.5, 0.1), (0.5 * 10f64.powf(-0.1), 0.2), 1.0),
            Law::new((0.75, 0.1), (1.4 / 100f64.powf(0.2), 0.2), 1.0),
        ),
        (
            "hT_total_over_L",
            Law::new((0.08, -0.02), (0.17, -0.06), 1.0),
            Law::new((0.1, -0.02), (0.1, -0.05), 0.4),
        ),
        (
            "L",
            Law::new((0.4, 0.33), (0.5, 0.30), 0.9),
            Law::new((0.45, 0.33), (0.55, 0.30), 0.9),
        ),
    ]
}

/// Plain power laws of the two optima: (quantity, (a, b) U-optimal, (a, b) COT-optimal).
type PowerLaw = (&'static str, (f64, f64), (f64, f64));
const POWER: [PowerLaw; 3] = [
    ("U_over_L", (1.4, -0.1), (0.9, -0.1)),
    ("stride_over_L", (0.7, 0.02), (0.5, 0.02)),
    ("vr_max", (0.5, -0.05), (0.4, -0.05)),
];

/// The fitted rows of the laws (intervals ±0.01, R² 0.99).
fn fits() -> Vec<Fit> {
    let row = |optimum: &str, q: &str, segment: &str, (a, b): (f64, f64)| Fit {
        optimum: optimum.into(),
        quantity: q.into(),
        segment: segment.into(),
        n: 10,
        exponent: b,
        exponent_lo: b - 0.01,
        exponent_hi: b + 0.01,
        prefactor: a,
        r2: 0.99,
    };
    laws()
        .into_iter()
        .flat_map(|(q, u, c)| {
            [
                row("u_opt", q, "below", u.below),
                row("u_opt", q, "above", u.above),
                row("cot_opt", q, "below", c.below),
                row("cot_opt", q, "above", c.above),
            ]
        })
        .collect()
}

/// The three organisms of Π(m): COT-optimal, middle, U-optimal (ascending U).
fn front_at(i: usize, m: f64) -> [Organism; 3] {
    let mut q: [BTreeMap<&str, f64>; 2] = Default::default();
    for (name, u, c) in laws() {
        q[0].insert(name, u.at(RT_U, m));
        q[1].insert(name, c.at(RT_COT, m));
    }
    for (name, u, c) in POWER {
        q[0].insert(name, u.0 * m.powf(u.1));
        q[1].insert(name, c.0 * m.powf(c.1));
    }
    for (k, (cot, mu, eta)) in [(1.5, 1.0, 0.03), (0.5, 0.8, 0.2)].into_iter().enumerate() {
        let v = &mut q[k];
        v.insert("COT", cot * law_cot(m));
        v.insert("mu_max", mu);
        v.insert("eta_muscle", eta);
        v.insert("eta_local_max", 0.4);
        v.insert("D_over_L", 0.1);
        v.insert("B_over_L", 0.1);
    }
    // The middle organism: geometric means, on the chord of a convex front outside
    // (R_T)_COT-opt and well above it (a kink) inside.
    let mut mid: BTreeMap<&str, f64> = q[0]
        .keys()
        .map(|&k| (k, (q[0][k] * q[1][k]).sqrt()))
        .collect();
    let inside = (RT_COT[0]..=RT_COT[1]).contains(&m);
    mid.insert("COT", if inside { 1.4 } else { 0.6 } * law_cot(m));
    mid.insert("mu_max", 0.9);
    mid.insert("eta_muscle", 0.1);
    let wide = if i == 20 { 0.4 } else { 0.1 };
    mid.insert("D_over_L", wide);
    mid.insert("B_over_L", wide);
    let o =
        |v: &BTreeMap<&str, f64>, xi| org(&v.iter().map(|(k, x)| (*k, *x)).collect::<Vec<_>>(), xi);
    [
        o(&q[1], CARANGIFORM_PEDUNCLE),
        o(&mid, CARANGIFORM_PEDUNCLE),
        o(&q[0], HEAD_PLAIN),
    ]
}

/// A `check` row confirming Π's end.
fn confirmed(pi: f64) -> CheckRow {
    CheckRow {
        pi,
        independent: pi,
        polish: pi,
        best: pi,
        independent_evaluations: 1000,
        polish_evaluations: 1000,
        independent_feasible: true,
        polish_feasible: true,
        ..Default::default()
    }
}

fn mass_data(i: usize) -> MassData {
    let m = 10f64.powf(-3.0 + 0.25 * i as f64);
    let front = front_at(i, m);
    let mut alternatives = BTreeMap::new();
    alternatives.insert("U".to_string(), front[2].clone());
    alternatives.insert("COT".to_string(), front[0].clone());
    alternatives.insert(
        "C_P_M".to_string(),
        org(&[("U", 0.001 * law_u(m)), ("COT", law_cot(m))], HEAD_PLAIN),
    );
    alternatives.insert(
        "C_P_T".to_string(),
        org(&[("U", law_u(m)), ("COT", law_cot(m))], HEAD_PLAIN),
    );
    let check = CmaesCheck {
        u: Some(confirmed(front[2].get("U"))),
        cot: Some(confirmed(front[0].get("COT"))),
    };
    MassData {
        m,
        front: front.to_vec(),
        u_opt: Some(2),
        cot_opt: Some(0),
        alternatives,
        check: Some(check),
        sweeps: vec![SweepRun {
            seed: 1,
            feasible_coordinates: vec![[0.5; 9]; 4],
            population: 5,
            generations: 10,
            hypervolume: vec![(0, 0.5), (9, 0.995), (10, 1.0)],
            u_max: vec![(0, 1.0), (9, 1.999), (10, 2.0)],
            cot_min: vec![(0, 2.0), (9, 1.0005), (10, 1.0)],
            samples: vec![(1, 10, 6), (10, 10, 10)],
        }],
        ..Default::default()
    }
}

/// A synthetic study built to satisfy every claim as the paper states it.
pub(super) fn paper_like() -> Study {
    let masses: Vec<MassData> = (0..=36).map(mass_data).collect();
    let nsga2 = [12, 13, 14]
        .iter()
        .zip([1.0, 0.96, 1.0])
        .map(|(&i, kink)| {
            let d = &masses[i];
            Nsga2Comparison {
                m: d.m,
                mocmaes_evaluations: 1000,
                mocmaes_hypervolume: 1.0,
                nsga2_evaluations: 5000,
                nsga2_hypervolume: 0.99,
                equal_evaluations: 1000,
                equal_hypervolume: 0.8,
                population: 100,
                generations: 50,
                nsga2_u_max: kink * d.opt_value(Opt::U, "U"),
                nsga2_cot_min: d.opt_value(Opt::Cot, "COT") / kink,
            }
        })
        .collect();
    let sensitivity = ["motion", "shape"]
        .iter()
        .flat_map(|s| ["U", "COT"].map(|o| (s, o)))
        .map(|(s, o)| SensitivityRun {
            m: 1.0,
            subset: s.to_string(),
            variables: "R0,R1".into(),
            objective: o.into(),
            pi: 1.0,
            value: 0.99,
            shortfall: 0.01,
            feasible: true,
            variable_shift: 0.05,
        })
        .collect();
    let cot_opt = masses[8].front[0].clone();
    let outline = |stem: &str, species: &str, o: &Organism| OutlineData {
        stem: stem.into(),
        species: species.into(),
        fish: true,
        height: height_profile(o, 200),
        length_m: Some(0.25),
    };
    let point = |set: &str, m: f64, q: &str, v: f64| DataPoint {
        set: set.into(),
        fish: true,
        m,
        quantity: q.into(),
        value: v,
        source: "synthetic".into(),
    };
    let orders: Vec<usize> = (5..=60).collect();
    let delta = (0..5)
        .map(|k| {
            orders
                .iter()
                .map(|&n| 10f64.powf(-0.5 * n as f64 + 0.1 * k as f64).max(1e-12))
                .collect()
        })
        .collect();
    Study {
        masses,
        rt_u: Some(RT_U),
        rt_cot: Some(RT_COT),
        rt_margin: 0.1,
        re_cr: 5e5,
        fits: fits(),
        empirical: ["u_opt", "cot_opt"]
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
            .collect(),
        bounds: [[0.0, 1.0]; 9],
        eta_local_bound: 0.446,
        d0_fraction: 0.025,
        d0_decay: 20.0,
        matches: vec![Match {
            outline: "bluefin".into(),
            species: "Atlantic bluefin tuna".into(),
            s: 0.9,
            m: 100.0,
            front_row: 0,
            front_size: 3,
        }],
        nsga2,
        sensitivity,
        outlines: vec![
            outline("krm_atlantic_mackerel_test", "Atlantic mackerel", &cot_opt),
            outline("krm_plain_test", "plain fish", &org(&[], HEAD_PLAIN)),
        ],
        data: vec![
            point("catshark", 0.04, "T", 0.3),
            point("catshark", 0.04, "U_over_L", 1.5),
            point("bonito", 1.2, "U_over_L", 1.1),
        ],
        motion_convergence: Some(MotionConvergence { orders, delta }),
    }
}

pub(super) fn verdict(f: fn(&Study) -> Claim, s: &Study) -> Verdict {
    f(s).verdict
}

/// The verdict of a violated claim, asserting that it says why it differs.
pub(super) fn violated(f: fn(&Study) -> Claim, s: &Study) -> Verdict {
    let c = f(s);
    let w = c
        .why_differs
        .as_ref()
        .unwrap_or_else(|| panic!("{}: no why_differs", c.id));
    assert!(!w.evidence.is_empty(), "{}: empty evidence", c.id);
    c.verdict
}

/// Apply `f` to the quantity `q` of the U-optimal or COT-optimal organism at every mass.
pub(super) fn set(s: &mut Study, o: Opt, q: &str, f: impl Fn(f64, f64) -> f64) {
    for d in &mut s.masses {
        let i = match o {
            Opt::U => d.u_opt.unwrap(),
            Opt::Cot => d.cot_opt.unwrap(),
        };
        let m = d.m;
        let v = d.front[i].q.entry(q.to_string()).or_insert(f64::NAN);
        *v = f(m, *v);
    }
}

#[test]
fn the_shared_rules() {
    use super::rules::*;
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
    assert_eq!(at_most(0.1, 0.1, 0.2), Reproduced);
    assert_eq!(at_most(0.15, 0.1, 0.2), Partly);
    assert_eq!(at_least(0.15, 0.2, 0.1), Partly);
    assert_eq!(at_most(f64::NAN, 0.1, 0.2), NotTestable);
    assert_eq!(share(1, 3, 1.0, f64::MIN_POSITIVE), Partly);
    assert_eq!(share(0, 3, 1.0, f64::MIN_POSITIVE), NotReproduced);
    assert_eq!(sig(0.1234), "0.123");
    assert_eq!(sig(12.345), "12.3");
    assert_eq!(sig(1.5e6), "1.50e6");
    assert!((percentile(&[1.0, 2.0, 3.0, 4.0, 5.0], 50.0) - 3.0).abs() < 1e-12);
    assert!((percentile(&[1.0, 2.0], 25.0) - 1.25).abs() < 1e-12);
    let series = [(1.0, 1.0), (100.0, 100.0)];
    assert!((log_interp(&series, 10.0) - 10.0).abs() < 1e-9);
    assert!(log_interp(&series, 1000.0).is_nan());
    assert!((loglog_slope(&[(1.0, 2.0), (10.0, 20.0), (100.0, 200.0)]) - 1.0).abs() < 1e-12);
}

#[test]
fn a_study_as_the_paper_describes_it_reproduces_every_claim() {
    let s = paper_like();
    let claims = all(&s);
    assert!(claims.len() >= 38, "{} claims", claims.len());
    for c in &claims {
        assert_eq!(c.verdict, Verdict::Reproduced, "{}: {}", c.id, c.measured);
        assert!(c.why_differs.is_none(), "{}", c.id);
    }
    let mut ids: Vec<&str> = claims.iter().map(|c| c.id).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), claims.len(), "claim ids are unique");
}

#[test]
fn every_claim_is_not_testable_without_artefacts_and_says_nothing_differs() {
    // (The model's efficiency bound is computed from its constants, not from artefacts.)
    let empty = Study {
        eta_local_bound: f64::NAN,
        ..Default::default()
    };
    for c in all(&empty) {
        assert_eq!(c.verdict, Verdict::NotTestable, "{}: {}", c.id, c.measured);
        assert!(c.why_differs.is_none());
    }
}

#[test]
fn why_differs_is_serialised_only_when_the_claim_differs() {
    let mut s = paper_like();
    s.eta_local_bound = 0.4505;
    let c = esm3::max_local_efficiency(&s);
    let v = serde_json::to_value(&c).unwrap();
    assert_eq!(v["verdict"], "partly");
    assert_eq!(v["why_differs"]["cause"], "model");
    let ok = serde_json::to_value(esm3::muscle_efficiency(&s)).unwrap();
    assert!(ok.get("why_differs").is_none());
}
