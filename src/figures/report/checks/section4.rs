//! §4's claims about the optimal organisms' Re, U, COT, T, h_T/L and μ_max, in the paper's
//! order.

use super::rules::*;
use super::study::{MassData, Opt, Study};
use super::{Cause, Claim, Verdict};
use serde_json::{json, Value};

/// Masses of the paper's range (≤ 1e6 kg, to 0.1 %).
fn in_paper_range(m: f64) -> bool {
    m <= PAPER_MASS_RANGE[1] * 1.001
}

/// §4: Re of Π grows over about four orders of magnitude over 1e-3 … 1e6 kg.
pub fn re_span(s: &Study) -> Claim {
    let spec = Spec {
        id: "re_span",
        section: "§4, Fig. 2a",
        statement: "The Reynolds number Re employed by the optimal populations Π grows over four orders of magnitude (m = 0.001 … 1,000,000 kg)",
    };
    let rule = "needs masses reaching 1e-3 and 1e6 kg (else not testable); span = log10(max Re of Π) − log10(min Re) over the masses ≤ 1e6 kg (the paper's range); reproduced if 3.5 ≤ span < 5.5 decades, partly if 3 ≤ span < 6.5, else not reproduced";
    let (lo, hi) = min_max(&front_values(s, "Re", in_paper_range));
    let span = (hi / lo).log10();
    let (_, hi_all) = min_max(&all_front_values(s, "Re"));
    let verdict = graded(
        covers_paper_range(s) && span.is_finite(),
        (3.5..5.5).contains(&span),
        (3.0..6.5).contains(&span),
    );
    claim(
        spec,
        rule,
        format!(
            "Re of Π from {} to {} over the masses ≤ 1e6 kg: {} decades (with the masses above 1e6 kg the largest Re is {}){}",
            sig(lo), sig(hi), sig(span), sig(hi_all), range_note(s)
        ),
        json!({"re_min": lo, "re_max": hi, "span_decades": span, "re_max_all_masses": hi_all,
               "covers_paper_range": covers_paper_range(s)}),
        verdict,
        why(Cause::Unknown, format!("the span is {} decades against the paper's four", sig(span))),
    )
}

/// The share of the masses in `rt` whose optimum `o` swims with Re within `band` below Re_cr.
fn pinned(s: &Study, o: Opt, band: f64) -> (usize, usize, f64) {
    let rt = s.rt(o);
    let re: Vec<f64> = s
        .nonempty()
        .filter(|d| in_rt(d.m, rt))
        .map(|d| d.opt_value(o, "Re"))
        .collect();
    let k = re
        .iter()
        .filter(|&&r| r >= (1.0 - band) * s.re_cr && r <= s.re_cr)
        .count();
    (k, re.len(), min_max(&re).0)
}

/// The band below Re_cr in which an organism counts as pinned at the transition.
pub const PINNED_BAND: f64 = 0.1;

/// §4: transition regions just below Re_cr; (R_T)_U-opt at smaller m than (R_T)_COT-opt.
pub fn transition_regions(s: &Study) -> Claim {
    let spec = Spec {
        id: "transition_regions",
        section: "§4, Fig. 2a",
        statement: "a transition region R_T separating otherwise allometric relationships … the range of m for which U-optimal and COT-optimal organisms swim at speeds just below Re_cr … reflecting the earlier transition to turbulent flow of U-optimal organisms",
    };
    let rule = format!(
        "R_T of each optimum from the allometry stage: the hull of the masses whose optimum has (1 − rt_margin) Re_cr ≤ Re ≤ Re_cr, this run's rt_margin = {}; part 1: both exist and (R_T)_U-opt lies at smaller m (lower and upper ends ≤ those of (R_T)_COT-opt, geometric centre strictly smaller), partly if both exist in another order or only one exists; part 2 (\"just below Re_cr\"): at ≥ 75 % of each R_T's masses the optimum swims within {} % below Re_cr (Re ≥ {} Re_cr), partly for one optimum; parts combined",
        sig(s.rt_margin), sig(100.0 * PINNED_BAND), sig(1.0 - PINNED_BAND)
    );
    let centre = |r: [f64; 2]| (r[0] * r[1]).sqrt();
    let v1 = match (s.rt_u, s.rt_cot) {
        _ if s.nonempty().next().is_none() => Verdict::NotTestable,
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
    let p = Opt::BOTH.map(|o| pinned(s, o, PINNED_BAND));
    let ok = p
        .iter()
        .filter(|x| x.1 > 0 && x.0 as f64 >= 0.75 * x.1 as f64)
        .count();
    let v2 = if p.iter().all(|x| x.1 == 0) {
        Verdict::NotTestable
    } else {
        share(ok, 2, 1.0, 0.5)
    };
    let nan2 = [f64::NAN; 2];
    claim(
        spec,
        rule,
        format!(
            "(R_T)_U-opt = {}, (R_T)_COT-opt = {}; within {} % below Re_cr: {}/{} U-optimal (smallest Re {}), {}/{} COT-optimal (smallest Re {})",
            rt_text(s.rt_u), rt_text(s.rt_cot), sig(100.0 * PINNED_BAND),
            p[0].0, p[0].1, sig(p[0].2), p[1].0, p[1].1, sig(p[1].2)
        ),
        json!({"rt_u": s.rt_u.unwrap_or(nan2), "rt_cot": s.rt_cot.unwrap_or(nan2), "rt_margin": s.rt_margin,
               "pinned_u": [p[0].0, p[0].1], "pinned_cot": [p[1].0, p[1].1]}),
        combine(&[v1, v2]),
        why(Cause::Unknown, "the transition regions are not as the paper describes them: see the measured R_T and Re"),
    )
}

fn order_of(x: f64, decade: f64) -> bool {
    (x.log10() - decade).abs() <= 0.5
}

/// §4, Fig. S12a: U spans O(0.1) to O(1) m/s; U/L spans O(1) to O(0.1) L/s.
pub fn speed_range(s: &Study) -> Claim {
    let spec = Spec {
        id: "speed_range",
        section: "§4, Figs. 2b, S12a",
        statement: "The optimised swimming speed U obtains values from O(0.1 − 1) m/s (corresponding to relative swimming speed U/L in body-lengths/s from O(1) to O(0.1))",
    };
    let rule = "needs masses reaching 1e-3 and 1e6 kg; the span of U and U/L over every organism of Π(m) for m ≤ 1e6 kg (the paper's range): min U is O(0.1) m/s, max U is O(1) m/s, max U/L is O(1) L/s, min U/L is O(0.1) L/s (O(x): within half a decade of x); reproduced if all 4 hold, partly if 3, else not reproduced; the masses above 1e6 kg are reported separately";
    let (u_lo, u_hi) = min_max(&front_values(s, "U", in_paper_range));
    let (ul_lo, ul_hi) = min_max(&front_values(s, "U_over_L", in_paper_range));
    let (xu_lo, xu_hi) = min_max(&front_values(s, "U", |m| !in_paper_range(m)));
    let (xul_lo, xul_hi) = min_max(&front_values(s, "U_over_L", |m| !in_paper_range(m)));
    let conds = [
        ("min U", order_of(u_lo, -1.0)),
        ("max U", order_of(u_hi, 0.0)),
        ("max U/L", order_of(ul_hi, 0.0)),
        ("min U/L", order_of(ul_lo, -1.0)),
    ];
    let k = conds.iter().filter(|c| c.1).count();
    let verdict = if !covers_paper_range(s) || !u_lo.is_finite() {
        Verdict::NotTestable
    } else {
        share(k, 4, 1.0, 0.75)
    };
    let failing: Vec<String> = conds
        .iter()
        .filter(|c| !c.1)
        .map(|c| c.0.to_string())
        .collect();
    let extreme_masses: Vec<f64> = [
        (u_lo, "U"),
        (u_hi, "U"),
        (ul_lo, "U_over_L"),
        (ul_hi, "U_over_L"),
    ]
    .iter()
    .filter_map(|&(v, q)| {
        s.masses
            .iter()
            .find(|d| d.front.iter().any(|o| o.get(q) == v))
            .map(|d| d.m)
    })
    .collect();
    claim(
        spec,
        rule,
        format!(
            "over m ≤ 1e6 kg: U from {} to {} m/s, U/L from {} to {} L/s; {k}/4 conditions hold (failing: {}); above 1e6 kg: U from {} to {} m/s, U/L from {} to {} L/s{}",
            sig(u_lo), sig(u_hi), sig(ul_lo), sig(ul_hi),
            if failing.is_empty() { "none".into() } else { failing.join(", ") },
            sig(xu_lo), sig(xu_hi), sig(xul_lo), sig(xul_hi), range_note(s)
        ),
        json!({"U_span": [u_lo, u_hi], "U_over_L_span": [ul_lo, ul_hi],
               "U_span_above_1e6": [xu_lo, xu_hi], "U_over_L_span_above_1e6": [xul_lo, xul_hi],
               "conditions_met": k, "covers_paper_range": covers_paper_range(s)}),
        verdict,
        optima_cause(s, &extreme_masses),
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
    let failing = failing_masses(&ms, &pass);
    claim(
        spec,
        "(Re)_U-opt > (Re)_COT-opt at every m (partly at ≥ 75 % of the masses)",
        format!(
            "holds at {} masses; (Re)_U-opt/(Re)_COT-opt from {} to {}; fails at m = {}",
            count(&pass),
            sig(lo),
            sig(hi),
            list(&failing)
        ),
        json!({"masses": ms, "ratio_u_over_cot": ratio}),
        every_mass(&pass),
        noise_or(s, &ms, &pass, "Re", optima_cause(s, &failing)),
    )
}

/// The masses of R_T(o) with a non-empty Π, with U of the optimum.
fn rt_values(s: &Study, o: Opt, q: &str) -> Vec<(f64, f64)> {
    let rt = s.rt(o);
    s.nonempty()
        .filter(|d| in_rt(d.m, rt))
        .map(|d| (d.m, d.opt_value(o, q)))
        .collect()
}

/// §4: U-optimal U decreases slightly over (R_T)_U-opt, COT-optimal U more so over its R_T.
pub fn u_decrease_in_rt(s: &Study) -> Claim {
    let spec = Spec {
        id: "u_decrease_in_rt",
        section: "§4, Fig. 2b",
        statement: "The slight decrease of (U)_U-opt in the transition region (R_T)_U-opt is due to the organism's inability to cross the laminar-to-turbulent transition with the available muscle. A similar, but more pronounced decrease of (U)_COT-opt in the transition region (R_T)_COT-opt",
    };
    let rule = "over the masses of each optimum's own R_T: the least-squares slope b of log10 U against log10 m and the fall log10 U(first mass) − log10 U(last mass) [decades]; part 1: (U)_U-opt decreases over (R_T)_U-opt (b < 0); part 2: (U)_COT-opt decreases over (R_T)_COT-opt (b < 0) and by more than (U)_U-opt (a larger fall), partly if it decreases by less; parts combined; not testable without an R_T of ≥ 2 masses";
    let stats = Opt::BOTH.map(|o| {
        let v = rt_values(s, o, "U");
        let fall = match (v.first(), v.last()) {
            (Some(a), Some(b)) if v.len() >= 2 => (a.1 / b.1).log10(),
            _ => f64::NAN,
        };
        (loglog_slope(&v), fall, v.len())
    });
    let [(bu, fu, nu), (bc, fc, nc)] = stats;
    let v1 = if bu.is_finite() {
        holds(bu < 0.0)
    } else {
        Verdict::NotTestable
    };
    let v2 = if !bc.is_finite() {
        Verdict::NotTestable
    } else if bc >= 0.0 {
        Verdict::NotReproduced
    } else if !fu.is_finite() || fc > fu {
        Verdict::Reproduced
    } else {
        Verdict::Partly
    };
    // The cause from the failing part's optimum and masses.
    let failing: Vec<Opt> = [(Opt::U, v1), (Opt::Cot, v2)]
        .into_iter()
        .filter(|x| matches!(x.1, Verdict::Partly | Verdict::NotReproduced))
        .map(|x| x.0)
        .collect();
    let rt_ms: Vec<f64> = failing
        .iter()
        .flat_map(|&o| rt_values(s, o, "U").into_iter().map(|x| x.0))
        .collect();
    claim(
        spec,
        rule,
        format!(
            "(U)_U-opt over (R_T)_U-opt ({nu} masses): slope {}, fall {} decades; (U)_COT-opt over (R_T)_COT-opt ({nc} masses): slope {}, fall {} decades",
            sig(bu), sig(fu), sig(bc), sig(fc)
        ),
        json!({"slope_u_opt": bu, "fall_u_opt": fu, "slope_cot_opt": bc, "fall_cot_opt": fc}),
        combine(&[v1, v2]),
        ends_cause(s, &rt_ms, &failing),
    )
}

/// §4: a slight general under-prediction of the COT range (vs COT = 0.33 m^-0.24).
pub fn cot_underprediction(s: &Study) -> Claim {
    let spec = Spec {
        id: "cot_underprediction",
        section: "§4, Fig. 2c",
        statement: "The results we obtain show a slight general under-prediction of the COT range which might imply that the values of P_s or ν_b we use might be lower than those in many natural organisms",
    };
    let rule = "the COT range of Π(m) is the band from (COT)_COT-opt to (COT)_U-opt; its geometric centre c(m) against the empirical law 0.33 m^−0.24 (ESM 1.3): r = mean over m of log10(c/law); reproduced if −log10 2 ≤ r < 0 (below the law by at most a factor 2: \"slight\") and c is below the law at ≥ 75 % of the masses (\"general\"); partly if r < 0 otherwise (by more than a factor 2, or not generally); not reproduced if r ≥ 0";
    let series = optima_series(s, "COT");
    let logs = |f: &dyn Fn(&OptimaPoint) -> f64| -> Vec<f64> {
        series
            .iter()
            .map(|x| (f(x) / law_cot(x.0)).log10())
            .filter(|v| v.is_finite())
            .collect()
    };
    let centre = logs(&|x| (x.1 * x.2).sqrt());
    let r = mean(&centre);
    let below: Vec<bool> = centre.iter().map(|&v| v < 0.0).collect();
    let frac = below.iter().filter(|&&b| b).count() as f64 / below.len().max(1) as f64;
    let (r_cot, r_u) = (mean(&logs(&|x| x.2)), mean(&logs(&|x| x.1)));
    let verdict = graded(
        !centre.is_empty(),
        (-2f64.log10()..0.0).contains(&r) && frac >= PARTLY_FRACTION,
        r < 0.0,
    );
    claim(
        spec,
        rule,
        format!(
            "mean log10 ratio of the band's centre to the law: {} (a factor {}), below the law at {} masses; the band's ends: {} for (COT)_COT-opt (a factor {}), {} for (COT)_U-opt",
            sig(r), sig(10f64.powf(r)), count(&below), sig(r_cot), sig(10f64.powf(r_cot)), sig(r_u)
        ),
        json!({"mean_log10_ratio_centre": r, "fraction_below": frac,
               "mean_log10_ratio_cot_opt": r_cot, "mean_log10_ratio_u_opt": r_u}),
        verdict,
        why(
            Cause::Model,
            format!("the paper itself attributes the under-prediction to the model's P_s and ν_b; this run's band centre lies a factor {} from the law", sig(10f64.powf(r))),
        ),
    )
}

/// A data set's measured values of a quantity: (set, geometric-mean mass, geometric mean).
pub(crate) fn data_sets(s: &Study, q: &str, fish_only: bool) -> Vec<(String, f64, f64, usize)> {
    let mut sets: Vec<String> = s
        .data
        .iter()
        .filter(|p| p.quantity == q && (p.fish || !fish_only))
        .map(|p| p.set.clone())
        .collect();
    sets.sort();
    sets.dedup();
    sets.into_iter()
        .map(|set| {
            let pts: Vec<_> = s
                .data
                .iter()
                .filter(|p| p.quantity == q && p.set == set)
                .collect();
            let n = pts.len() as f64;
            let gm = |f: &dyn Fn(&&super::study::DataPoint) -> f64| {
                (pts.iter().map(|p| f(p).ln()).sum::<f64>() / n).exp()
            };
            (set, gm(&|p| p.m), gm(&|p| p.value), pts.len())
        })
        .collect()
}

/// §4, Fig. 2d: T in the laminar regime slightly greater than measured (same order).
pub fn period_vs_measured(s: &Study) -> Claim {
    let spec = Spec {
        id: "period_vs_measured",
        section: "§4, Fig. 2d",
        statement: "The obtained tail-beat period T in the laminar regime seems to be slightly greater than the measured one (but of the same order)",
    };
    let rule = "measured fish tail-beat periods of data/ (small-spotted catshark, Berio et al.; rainbow trout, table of median-fin kinematics), per species the geometric means of mass and T; the optima's T at that mass (log–log interpolation between the run's masses) where both optima are laminar (Re < Re_cr); r = T_model/T_measured with T_model the geometric mean of (T)_U-opt and (T)_COT-opt (the centre of Π's band); reproduced if 1 ≤ r ≤ 10^0.5 (greater, of the same order) for every species, partly if every r is within half a decade but some is < 1, else not reproduced; not testable without a species in the run's laminar masses";
    let t = Opt::BOTH.map(|o| optimum_series(s, o, "T"));
    let re = Opt::BOTH.map(|o| optimum_series(s, o, "Re"));
    let mut rows = Vec::new();
    for (set, m, tm, n) in data_sets(s, "T", true) {
        let tu = log_interp(&t[0], m);
        let tc = log_interp(&t[1], m);
        let laminar = re.iter().all(|r| log_interp(r, m) < s.re_cr);
        if tu.is_finite() && tc.is_finite() && laminar {
            rows.push((set, m, tm, n, tu / tm, tc / tm));
        }
    }
    let centre: Vec<f64> = rows.iter().map(|r| (r.4 * r.5).sqrt()).collect();
    let half = 10f64.powf(0.5);
    let verdict = graded(
        !rows.is_empty(),
        centre.iter().all(|&r| (1.0..=half).contains(&r)),
        centre.iter().all(|&r| (1.0 / half..=half).contains(&r)),
    );
    let text: Vec<String> =
        rows.iter()
            .zip(&centre)
            .map(|(r, c)| {
                format!(
                "{} ({} values, {} kg, T = {} s): T_model/T_measured = {} (U-opt {}, COT-opt {})",
                r.0, r.3, sig(r.1), sig(r.2), sig(*c), sig(r.4), sig(r.5)
            )
            })
            .collect();
    claim(
        spec,
        rule,
        if text.is_empty() {
            "no measured fish period at a laminar mass of this run".to_string()
        } else {
            text.join("; ")
        },
        json!({"species": rows.iter().map(|r| r.0.clone()).collect::<Vec<_>>(),
               "ratio_centre": centre, "ratio_u_opt": rows.iter().map(|r| r.4).collect::<Vec<_>>(),
               "ratio_cot_opt": rows.iter().map(|r| r.5).collect::<Vec<_>>()}),
        verdict,
        period_why(&rows, &centre),
    )
}

/// The cause of a period mismatch: where every measured period lies inside Π's band (from
/// the U-optimal to the COT-optimal organism's T), the measured fish swim elsewhere on the front
/// than its centre (a difference of species and regime); else unknown, with the ratios.
fn period_why(rows: &[(String, f64, f64, usize, f64, f64)], centre: &[f64]) -> super::WhyDiffers {
    let inside = rows.iter().all(|r| r.4 <= 1.0 && r.5 >= 1.0);
    let text = join(rows.iter().zip(centre).map(|(r, c)| {
        format!(
            "{}: band centre {} × measured, band {} … {} ×",
            r.0,
            sig(*c),
            sig(r.4),
            sig(r.5)
        )
    }));
    if inside {
        why(
            Cause::Range,
            format!("every measured period lies inside Π's band of T at its mass, so the fish (catshark, trout: not the paper's data of Videler 1993) swim at a place on the front other than its centre: {text}"),
        )
    } else {
        why(
            Cause::Unknown,
            format!("a measured period lies outside Π's band of T: {text}"),
        )
    }
}

/// §4: T > 0.1 s even for the smallest organisms; (T)_COT-opt > (T)_U-opt at every m.
pub fn period(s: &Study) -> Claim {
    let spec = Spec {
        id: "period",
        section: "§4, Fig. 2d",
        statement: "Over the entire m-range, (T)_COT-opt > (T)_U-opt consistently … even for the smallest organisms investigated, T > 0.1 sec",
    };
    let rule = "part 1: every organism of every Π(m) has T > 0.1 s (reproduced, else not reproduced); part 2: (T)_COT-opt > (T)_U-opt at every m (partly at ≥ 75 %); parts combined";
    let (t_min, _) = min_max(&all_front_values(s, "T"));
    let v1 = if t_min.is_finite() {
        holds(t_min > 0.1)
    } else {
        Verdict::NotTestable
    };
    let (ms, pass, _) = optima_order(s, "T", false);
    let smallest = s.nonempty().next().map_or((f64::NAN, f64::NAN), |d| {
        let v: Vec<f64> = d.front.iter().map(|o| o.get("T")).collect();
        (d.m, min_max(&v).0)
    });
    let failing = failing_masses(&ms, &pass);
    claim(
        spec,
        rule,
        format!(
            "min T over all Π = {} s (smallest mass {} kg: min T = {} s); (T)_COT-opt > (T)_U-opt at {} masses (fails at m = {})",
            sig(t_min), sig(smallest.0), sig(smallest.1), count(&pass), list(&failing)
        ),
        json!({"t_min": t_min, "t_min_smallest_mass": smallest.1, "order_holds": pass, "masses": ms}),
        combine(&[v1, every_mass(&pass)]),
        noise_or(s, &ms, &pass, "T", optima_cause(s, &failing)),
    )
}

/// Spearman's ρ(m, T) and ρ(T, max v_r) of one optimum.
fn period_correlations(s: &Study, o: Opt) -> (f64, f64) {
    let t = optimum_series(s, o, "T");
    let v = optimum_series(s, o, "vr_max");
    let ms: Vec<f64> = t.iter().map(|x| x.0).collect();
    let tv: Vec<f64> = t.iter().map(|x| x.1).collect();
    let vv: Vec<f64> = v.iter().map(|x| x.1).collect();
    (spearman(&ms, &tv), spearman(&tv, &vv))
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
        for &k in &idx[i..=j] {
            r[k] = (i + j) as f64 / 2.0 + 1.0;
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
    let r = Opt::BOTH.map(|o| period_correlations(s, o));
    let testable = r.iter().all(|x| x.0.is_finite() && x.1.is_finite());
    let k = r.iter().filter(|x| x.0 >= 0.5 && x.1 <= -0.5).count();
    let verdict = if testable {
        share(k, 2, 1.0, 0.5)
    } else {
        Verdict::NotTestable
    };
    let mut nums = serde_json::Map::new();
    let mut text = Vec::new();
    for (o, (a, b)) in Opt::BOTH.iter().zip(r) {
        text.push(format!(
            "{}: ρ(m, T) = {}, ρ(T, max v_r) = {}",
            o.name(),
            sig(a),
            sig(b)
        ));
        nums.insert(o.name().into(), json!({"rho_m_T": a, "rho_T_vr_max": b}));
    }
    claim(
        spec,
        rule,
        text.join("; "),
        Value::Object(nums),
        verdict,
        why(
            Cause::Unknown,
            "the rank correlations over the masses are weaker than the rule's ±0.5",
        ),
    )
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
    let (_, max_ht) = min_max(&series.iter().flat_map(|x| [x.1, x.2]).collect::<Vec<_>>());
    let trend: Vec<(String, f64)> = s
        .fits
        .iter()
        .filter(|f| f.quantity == "hT_total_over_L" && f.n >= 2 && f.exponent.is_finite())
        .map(|f| (format!("{} {}", f.optimum, f.segment), f.exponent))
        .collect();
    let neg = trend.iter().filter(|t| t.1 < 0.0).count();
    // All negative: reproduced; some: partly; none: not reproduced.
    let v2 = share(neg, trend.len(), 1.0, f64::MIN_POSITIVE);
    let mut side = (Vec::new(), Vec::new(), Vec::new());
    let (v3, text3) = match sub_regions(s) {
        None => (
            Verdict::NotTestable,
            "no R_T for both optima: order flip not testable".to_string(),
        ),
        Some((lo, hi)) => {
            for x in &series {
                if x.0 < lo || x.0 > hi {
                    side.0.push(x.0);
                    side.1.push(if x.0 < lo { x.1 < x.2 } else { x.1 > x.2 });
                    side.2.push(x.0 < lo);
                }
            }
            let pick = |below: bool| -> Vec<bool> {
                side.1
                    .iter()
                    .zip(&side.2)
                    .filter(|(_, &b)| b == below)
                    .map(|(&p, _)| p)
                    .collect()
            };
            let (b, a) = (pick(true), pick(false));
            (
                combine(&[every_mass(&b), every_mass(&a)]),
                format!(
                    "U-opt < COT-opt at {} masses below R_T, U-opt > COT-opt at {} masses above",
                    count(&b),
                    count(&a)
                ),
            )
        }
    };
    let trend_text = join(trend.iter().map(|(k, e)| format!("{k}: {}", sig(*e))));
    claim(
        spec,
        rule,
        format!(
            "max h_T/L of the optima = {}, ≤ 0.2 at {} masses; exponents {}; {}",
            sig(max_ht),
            count(&p1),
            if trend.is_empty() {
                "none".into()
            } else {
                trend_text
            },
            text3
        ),
        json!({"max_hT_over_L": max_ht, "exponents": trend.iter().map(|t| json!({"fit": t.0, "exponent": t.1})).collect::<Vec<_>>()}),
        combine(&[every_mass(&p1), v2, v3]),
        noise_or(
            s,
            &side.0,
            &side.1,
            "hT_total_over_L",
            optima_cause(s, &failing_masses(&side.0, &side.1)),
        ),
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
    let k2 = p2.iter().filter(|&&p| p).count();
    let (u_lo, u_hi) = min_max(&series.iter().map(|x| x.1).collect::<Vec<_>>());
    let (c_lo, c_hi) = min_max(&series.iter().map(|x| x.2).collect::<Vec<_>>());
    let at_one = failing_masses(&ms, &p2);
    claim(
        spec,
        rule,
        format!(
            "(μ_max)_U-opt in [{}, {}], = 1 (±0.01) at {} masses (fails at m = {}); (μ_max)_COT-opt in [{}, {}], < 0.99 at {} masses (≈ 1 at m = {})",
            sig(u_lo), sig(u_hi), count(&p1), list(&failing_masses(&ms, &p1)), sig(c_lo), sig(c_hi), count(&p2), list(&at_one)
        ),
        json!({"masses": ms, "mu_max_u_opt": series.iter().map(|x| x.1).collect::<Vec<_>>(),
               "mu_max_cot_opt": series.iter().map(|x| x.2).collect::<Vec<_>>()}),
        combine(&[every_mass(&p1), share(k2, p2.len(), PARTLY_FRACTION, 0.5)]),
        ends_cause(s, &at_one, &[Opt::Cot]),
    )
}

/// §4: in (R_T)_COT-opt "more muscle units could be employed": (μ_max)_COT-opt < 1 there.
pub fn rt_muscle_reserve(s: &Study) -> Claim {
    let spec = Spec {
        id: "rt_muscle_reserve",
        section: "§4, Figs. 2b,f",
        statement: "A similar, but more pronounced decrease of (U)_COT-opt in the transition region (R_T)_COT-opt can be explained by energetic arguments: here more muscle units could be employed but that would result in undesirably higher COT",
    };
    let rule = "(μ_max)_COT-opt < 0.99 (muscle in reserve) at every mass of (R_T)_COT-opt (partly at ≥ 75 %); the share outside R_T is reported beside; not testable without (R_T)_COT-opt";
    let rt = s.rt_cot;
    let (inside, outside): (Vec<&MassData>, Vec<&MassData>) =
        s.nonempty().partition(|d| in_rt(d.m, rt));
    let reserve = |v: &[&MassData]| -> Vec<bool> {
        v.iter()
            .map(|d| d.opt_value(Opt::Cot, "mu_max") < 0.99)
            .collect()
    };
    let (pi, po) = (reserve(&inside), reserve(&outside));
    let ms: Vec<f64> = inside.iter().map(|d| d.m).collect();
    let verdict = if rt.is_none() {
        Verdict::NotTestable
    } else {
        every_mass(&pi)
    };
    claim(
        spec,
        rule,
        format!(
            "(R_T)_COT-opt = {}: (μ_max)_COT-opt < 0.99 at {} of its masses (not at m = {}); outside R_T at {}",
            rt_text(rt), count(&pi), list(&failing_masses(&ms, &pi)), count(&po)
        ),
        json!({"masses": ms, "reserve": pi, "reserve_outside": po}),
        verdict,
        ends_cause(s, &failing_masses(&ms, &pi), &[Opt::Cot]),
    )
}

/// Deviations from the empirical laws of the feasible CMA-ES optima of objective `name`.
fn alternative_deviation(s: &Study, name: &str, keep: impl Fn(f64) -> bool) -> Vec<(f64, f64)> {
    s.masses
        .iter()
        .filter(|d| keep(d.m))
        .filter_map(|d| {
            let o = d.alternatives.get(name)?;
            o.feasible.then(|| (d.m, law_deviation(d.m, o)))
        })
        .filter(|x| x.1.is_finite())
        .collect()
}

/// The larger deviation from the laws of Π(m)'s two optima.
fn front_deviation(d: &MassData) -> f64 {
    Opt::BOTH
        .iter()
        .filter_map(|&o| d.opt(o).map(|x| law_deviation(d.m, x)))
        .fold(f64::NAN, f64::max)
}

/// §4: C_P^M deviates by orders of magnitude at large m; C_P^T gives results like U or COT.
pub fn power_coefficients(s: &Study) -> Claim {
    let spec = Spec {
        id: "power_coefficients",
        section: "§4, Fig. 2a–e",
        statement: "power-output-based power coefficient C_P^M is not an adequate objective function as its predictions deviate from empirical data by several orders of magnitude for larger m … optimising power-consumption-based power coefficient C_P^T gives reasonable results (similar to optimising U or COT)",
    };
    let rule = "deviation of an organism from the empirical laws U = 0.50 m^0.27, COT = 0.33 m^−0.24: dev = max(|log10(U/law)|, |log10(COT/law)|) [decades] (feasible CMA-ES optima only); part 1: the mean dev of the C_P^M optima over the upper half of the run's log-mass range is ≥ 2 decades (\"several orders of magnitude\": reproduced), ≥ 1 (partly), else not reproduced; part 2 (comparative): at each m the C_P^T optimum's dev is at most 0.2 decade above the larger dev of Π(m)'s U- and COT-optimal organisms (\"similar to optimising U or COT\"), at every m (partly at ≥ 75 %); parts combined";
    let (lo, hi) = min_max(&s.masses.iter().map(|d| d.m).collect::<Vec<_>>());
    let mid = (lo * hi).sqrt();
    let dm = alternative_deviation(s, "C_P_M", |m| m >= mid);
    let mean_m = mean(&dm.iter().map(|x| x.1).collect::<Vec<_>>());
    let v1 = at_least(mean_m, 2.0, 1.0);
    let dt = alternative_deviation(s, "C_P_T", |_| true);
    let cmp: Vec<(f64, f64, f64)> = dt
        .iter()
        .filter_map(|&(m, d)| {
            let f = s.masses.iter().find(|x| x.m == m).map(front_deviation)?;
            f.is_finite().then_some((m, d, f))
        })
        .collect();
    let pass_t: Vec<bool> = cmp.iter().map(|x| x.1 <= x.2 + 0.2).collect();
    let excess: Vec<f64> = cmp.iter().map(|x| x.1 - x.2).collect();
    let (_, max_excess) = min_max(&excess);
    let ms_t: Vec<f64> = cmp.iter().map(|x| x.0).collect();
    claim(
        spec,
        rule,
        format!(
            "C_P^M optima at m ≥ {} kg: mean dev {} decades ({} masses); C_P^T optima: dev within 0.2 decade of Π's optima at {} masses (not at m = {}), largest excess {} decades",
            sig(mid), sig(mean_m), dm.len(), count(&pass_t), list(&failing_masses(&ms_t, &pass_t)), sig(max_excess)
        ),
        json!({"m_large_from": mid, "mean_dev_cpm_large": mean_m, "max_excess_cpt_over_front": max_excess,
               "dev_cpm": dm.iter().map(|x| json!([x.0, x.1])).collect::<Vec<_>>(),
               "dev_cpt_and_front": cmp.iter().map(|x| json!([x.0, x.1, x.2])).collect::<Vec<_>>()}),
        combine(&[v1, every_mass(&pass_t)]),
        why(
            Cause::Unknown,
            format!("the C_P^T optima exceed Π's deviation from the laws by up to {} decades, or the C_P^M optima deviate by less than several decades ({})", sig(max_excess), sig(mean_m)),
        ),
    )
}
