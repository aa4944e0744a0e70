//! The ESM's methods claims: the shape basis (ESM 1.1, Fig. S2), the motion basis (S.4),
//! feasibility during the optimisation (ESM 1.3), the minimum height d0 (S.10), the
//! non-convex front of Fig. S6 and the smooth transition of the optima with m (ESM 1.3.1).

use super::rules::*;
use super::section4_shape::{height_profile, peduncle_range};
use super::study::{MassData, Opt, OutlineData, Study};
use super::{Cause, Claim, Verdict};
use nalgebra::{DMatrix, DVector};
use serde_json::json;

/// The least-squares fit of eq. (9) with N_S + 1 shape functions, d/L ≈ a √x + Σ b_n D_n(x)
/// (a = D/L, b_n = a C_n), to heights sampled at equally spaced x/L; the fitted heights.
pub fn fit_shape(height: &[f64], n_s: usize) -> Vec<f64> {
    use crate::model::shape::shape_function;
    let n = height.len() - 1;
    let x: Vec<f64> = (0..=n).map(|k| k as f64 / n as f64).collect();
    let cols = n_s + 2;
    let a = DMatrix::from_fn(n + 1, cols, |i, j| {
        if j == 0 {
            x[i].sqrt()
        } else {
            shape_function(j - 1, x[i])
        }
    });
    let b = DVector::from_column_slice(height);
    let coef = a
        .clone()
        .svd(true, true)
        .solve(&b, 1e-12)
        .unwrap_or_else(|_| DVector::zeros(cols));
    (a * coef).iter().copied().collect()
}

/// The relative error Δ = ∫|d − d_r| dx / max d_r (= 1 − S of Appendix A(c)), trapezoidal.
pub fn relative_error(d: &[f64], d_r: &[f64]) -> f64 {
    1.0 - crate::stages::similarity::similarity(d, d_r)
}

/// Δ of the fits with N_S = 0 … 5 (1 … 6 shape functions) to an outline.
pub fn shape_errors(o: &OutlineData) -> Vec<f64> {
    (0..=5)
        .map(|n_s| relative_error(&fit_shape(&o.height, n_s), &o.height))
        .collect()
}

/// ESM 1.1, Fig. S2: N_S = 3∼4 shape functions give errors of 3 % or less for fish.
pub fn shape_basis_convergence(s: &Study) -> Claim {
    let spec = Spec {
        id: "shape_basis_convergence",
        section: "ESM 1.1, Fig. S2",
        statement: "The expansion (9) converges rapidly, requiring only N_S = 3 ∼ 4 to achieve relative errors of 3% or less for fish-like bodies",
    };
    let rule = "least-squares fits of eq. (9), d/L = (D/L)(√x + Σ_{n=0}^{N_S} C_n D_n(x)), with D/L and the C_n free, to each fish outline of data/outlines (the KRM fish; the whale is not fish-like) sampled at 201 points; relative error Δ = ∫|d − d_r| dx / max d_r (1 − S of Appendix A(c)); reproduced if Δ ≤ 3 % for every fish outline at N_S = 4, partly if at ≥ 75 % of them, else not reproduced; Δ at N_S = 2 (the optimisation's) and 3 reported beside";
    let rows: Vec<(&OutlineData, Vec<f64>)> = s
        .outlines
        .iter()
        .filter(|o| o.fish)
        .map(|o| (o, shape_errors(o)))
        .collect();
    let pass: Vec<bool> = rows.iter().map(|r| r.1[4] <= 0.03).collect();
    let at = |k: usize| rows.iter().map(|r| r.1[k]).collect::<Vec<_>>();
    let worst = |k: usize| min_max(&at(k)).1;
    let failing: Vec<String> = rows
        .iter()
        .zip(&pass)
        .filter(|(_, &p)| !p)
        .map(|(r, _)| format!("{} ({})", r.0.stem, pct(r.1[4])))
        .collect();
    claim(
        spec,
        rule,
        format!(
            "{} fish outlines: Δ ≤ 3 % at N_S = 4 for {}; largest Δ at N_S = 2, 3, 4, 5: {}, {}, {}, {}; median at N_S = 3: {}; above 3 % at N_S = 4: {}",
            rows.len(), count(&pass), pct(worst(2)), pct(worst(3)), pct(worst(4)), pct(worst(5)),
            pct(percentile(&at(3), 50.0)),
            if failing.is_empty() { "none".into() } else { failing.join(", ") }
        ),
        json!({"outlines": rows.iter().map(|r| r.0.stem.clone()).collect::<Vec<_>>(),
               "relative_error_by_n_s": rows.iter().map(|r| r.1.clone()).collect::<Vec<_>>()}),
        share(pass.iter().filter(|&&p| p).count(), pass.len(), 1.0, PARTLY_FRACTION),
        why(
            Cause::Range,
            format!("the outlines differ from the paper's (its Fig. S2 shows an Atlantic salmon; data/ holds NOAA's KRM fish, fins excluded): {}", failing.join(", ")),
        ),
    )
}

/// The least-squares line y = c + β x and its R² (NaN with fewer than 3 points).
fn line(points: &[(f64, f64)]) -> (f64, f64) {
    if points.len() < 3 {
        return (f64::NAN, f64::NAN);
    }
    let n = points.len() as f64;
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = points.iter().map(|p| (p.1 - my).powi(2)).sum();
    let beta = sxy / sxx;
    (beta, sxy * sxy / (sxx * syy))
}

/// The orders before a series first falls to its round-off floor: 10 × the median |Δ| of its
/// last 10 orders (round-off, amplified by each derivative, takes over there).
pub fn before_floor(orders: &[usize], delta: &[f64]) -> Vec<(usize, f64)> {
    let tail: Vec<f64> = delta.iter().rev().take(10).copied().collect();
    let floor = 10.0 * percentile(&tail, 50.0);
    orders
        .iter()
        .zip(delta)
        .take_while(|(_, &v)| v > floor)
        .filter(|(_, &v)| v > 0.0 && v.is_finite())
        .map(|(&n, &v)| (n, v))
        .collect()
}

/// ESM S.4: the corrected motion converges exponentially fast in N.
pub fn motion_basis_convergence(s: &Study) -> Claim {
    let spec = Spec {
        id: "motion_basis_convergence",
        section: "ESM 1.2.1, Fig. S4",
        statement: "With this correction, most of the original motion is not polluted by high harmonics and the convergence with the increase in spectral harmonics N is exponentially fast",
    };
    let rule = "Fig. S4's series (the figs4 computation with the run's α, λ_b/L and correction constants: |Δ_χ(N)| = |max χ^N − max χ^{N−1}| / max χ^N for χ = ĥ and its first four derivatives, N = 5 … 60); per χ, the orders before |Δ| first falls to its round-off floor (10 × the median of its last 10 orders), at least 5 of them; the least-squares lines of log10|Δ| against N (exponential) and against log10 N (algebraic); exponential when its slope is negative and it fits at least as well (R²) as the algebraic one; reproduced if for all 5 χ, partly if for ≥ 3, else not reproduced";
    let Some(mc) = &s.motion_convergence else {
        return claim(
            spec,
            rule,
            "no Fig. S4 series",
            json!({}),
            Verdict::NotTestable,
            why(Cause::Unknown, ""),
        );
    };
    let fits: Vec<[(f64, f64); 2]> = mc
        .delta
        .iter()
        .map(|d| {
            let pts = before_floor(&mc.orders, d);
            if pts.len() < 5 {
                return [(f64::NAN, f64::NAN); 2];
            }
            let exp: Vec<(f64, f64)> = pts.iter().map(|&(n, v)| (n as f64, v.log10())).collect();
            let alg: Vec<(f64, f64)> = pts
                .iter()
                .map(|&(n, v)| ((n as f64).log10(), v.log10()))
                .collect();
            [line(&exp), line(&alg)]
        })
        .collect();
    let exponential: Vec<bool> = fits
        .iter()
        .map(|f| f[0].0 < 0.0 && f[0].1 >= f[1].1)
        .collect();
    let testable = fits.iter().any(|f| f[0].0.is_finite());
    let k = exponential.iter().filter(|&&e| e).count();
    let labels = ["ĥ", "ĥ'", "ĥ''", "ĥ'''", "ĥ''''"];
    let text = join(fits.iter().zip(labels).map(|(f, l)| {
        format!(
            "{l}: {} decades per order, R² {} (algebraic {})",
            sig(f[0].0),
            sig(f[0].1),
            sig(f[1].1)
        )
    }));
    claim(
        spec,
        rule,
        format!("exponential for {k}/{} χ; {text}", fits.len()),
        json!({"slope_per_order": fits.iter().map(|f| f[0].0).collect::<Vec<_>>(),
               "r2_exponential": fits.iter().map(|f| f[0].1).collect::<Vec<_>>(),
               "r2_algebraic": fits.iter().map(|f| f[1].1).collect::<Vec<_>>()}),
        if testable {
            share(k, fits.len(), 1.0, 0.6)
        } else {
            Verdict::NotTestable
        },
        why(
            Cause::Model,
            format!("the corrected motion of the model as specified (C12) converges so: {text}"),
        ),
    )
}

/// Generations after which a population counts as past its "few initial generations".
pub const FEW_GENERATIONS: u64 = 10;
/// The feasible share a population keeps after them.
pub const FEASIBLE_SHARE: f64 = 0.95;

/// ESM 1.3: the individuals remain feasible after a few initial generations.
pub fn feasible_after_start(s: &Study) -> Claim {
    let spec = Spec {
        id: "feasible_after_start",
        section: "ESM 1.3",
        statement: "This penalisation has proved to have satisfactory performance and the individuals remain in the feasible region throughout the optimisation, after the adjustments in few initial generations",
    };
    let rule = "the sweeps' population samples (`samples`, Fig. S8): per run, the share of feasible members at every sampled generation ≥ 10; a run stays feasible when that share is ≥ 95 % at each; at every run (partly at ≥ 75 %); not testable without samples at generation ≥ 10";
    let mut pass = Vec::new();
    let mut worst = (f64::INFINITY, 0.0, 0u64, 0u64);
    for d in &s.masses {
        for r in &d.sweeps {
            let late: Vec<&(u64, usize, usize)> = r
                .samples
                .iter()
                .filter(|x| x.0 >= FEW_GENERATIONS && x.1 > 0)
                .collect();
            if late.is_empty() {
                continue;
            }
            let shares: Vec<(u64, f64)> = late
                .iter()
                .map(|x| (x.0, x.2 as f64 / x.1 as f64))
                .collect();
            for &(g, f) in &shares {
                if f < worst.0 {
                    worst = (f, d.m, r.seed, g);
                }
            }
            pass.push(shares.iter().all(|x| x.1 >= FEASIBLE_SHARE));
        }
    }
    claim(
        spec,
        rule,
        format!(
            "feasible (≥ 95 %) after generation 10 in {} runs; smallest feasible share {} (m = {} kg, seed {}, generation {})",
            count(&pass), pct(worst.0), sig(worst.1), worst.2, worst.3
        ),
        json!({"runs": pass.len(), "feasible_runs": pass.iter().filter(|&&p| p).count(), "smallest_share": worst.0}),
        every_mass(&pass),
        why(
            Cause::Model,
            format!("the penalty scheme as specified (ESM 1.3, C19) leaves infeasible members in the population: {} feasible at m = {} kg, generation {}", pct(worst.0), sig(worst.1), worst.3),
        ),
    )
}

/// min over the aft half of d(x)/d0(x) and where (x/L), for the run's d0 of S.10.
pub fn d0_clearance(s: &Study, o: &super::study::Organism) -> (f64, f64) {
    let n = 400;
    let d = height_profile(o, n);
    (n / 2..n)
        .map(|i| {
            let x = i as f64 / n as f64;
            let d0 = s.d0_fraction * o.xi[4] * (1.0 - (-s.d0_decay * x).exp());
            (d[i] / d0, x)
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap_or((f64::NAN, f64::NAN))
}

/// (m, (min d/d0, where) of the COT-optimal organism, the same of the U-optimal one).
type ClearanceRow = (f64, (f64, f64), (f64, f64));

/// d ≤ this multiple of d0 counts as the constraint being active.
pub const D0_ACTIVE: f64 = 1.1;

/// ESM S.10: d ≥ d0 active at the caudal peduncle of some COT-optimal organisms.
pub fn d0_active_at_peduncle(s: &Study) -> Claim {
    let spec = Spec {
        id: "d0_active_at_peduncle",
        section: "ESM 1.3, S.10",
        statement: "d0(x) accounts for minimal height (set to ∼ 0.025D here) the organism has to have, ensuring structural integrity. This was, in some cases, an active constraint for the maximal reduction in the caudal peduncle area",
    };
    let rule = "for the COT-optimal organisms at m ∈ [1, 100] kg (the peduncle range of Fig. 4): c = min over the aft half (x ≥ L/2) of d(x)/d0(x), d from eq. (9), d0 = d0_fraction D (1 − e^(−d0_decay x/L)) with the run's constants; the constraint is active when c ≤ 1.1 (within 10 % of d0); reproduced if it is for some organism (\"in some cases\"), else not reproduced; not testable without masses in [1, 100] kg";
    let rows: Vec<ClearanceRow> = peduncle_range(s)
        .iter()
        .map(|d| {
            let c = |o: Opt| {
                d.opt(o)
                    .map_or((f64::NAN, f64::NAN), |x| d0_clearance(s, x))
            };
            (d.m, c(Opt::Cot), c(Opt::U))
        })
        .collect();
    let active: Vec<f64> = rows
        .iter()
        .filter(|r| r.1 .0 <= D0_ACTIVE)
        .map(|r| r.0)
        .collect();
    let verdict = if rows.is_empty() {
        Verdict::NotTestable
    } else {
        holds(!active.is_empty())
    };
    claim(
        spec,
        rule,
        format!(
            "active (d ≤ 1.1 d0) for the COT-optimal organism at m = {}; min d/d0 of the COT-optimal organisms: {}; of the U-optimal: {}",
            list(&active),
            join(rows.iter().map(|r| format!("{} (x/L = {})", sig(r.1 .0), sig(r.1 .1)))),
            join(rows.iter().map(|r| sig(r.2 .0)))
        ),
        json!({"masses": rows.iter().map(|r| r.0).collect::<Vec<_>>(), "clearance_cot_opt": rows.iter().map(|r| r.1 .0).collect::<Vec<_>>(),
               "clearance_u_opt": rows.iter().map(|r| r.2 .0).collect::<Vec<_>>(), "active": active}),
        verdict,
        ends_cause(s, &rows.iter().map(|r| r.0).collect::<Vec<_>>(), &[Opt::Cot]),
    )
}

/// How far a front (−U, COT) rises above its lower convex hull: the largest vertical gap,
/// over the front's COT extent (0 for a convex front; NaN with fewer than 3 points).
pub fn nonconvexity(d: &MassData) -> f64 {
    let mut p: Vec<(f64, f64)> = d
        .front
        .iter()
        .map(|o| (-o.get("U"), o.get("COT")))
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    if p.len() < 3 {
        return f64::NAN;
    }
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for &q in &p {
        while hull.len() >= 2 {
            let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
            if (b.0 - a.0) * (q.1 - a.1) - (b.1 - a.1) * (q.0 - a.0) <= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(q);
    }
    let below = |x: f64| {
        let k = hull.partition_point(|h| h.0 < x).clamp(1, hull.len() - 1);
        let (a, b) = (hull[k - 1], hull[k]);
        if b.0 == a.0 {
            a.1.min(b.1)
        } else {
            a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
        }
    };
    let (lo, hi) = min_max(&p.iter().map(|q| q.1).collect::<Vec<_>>());
    let gap = p.iter().map(|q| q.1 - below(q.0)).fold(0.0, f64::max);
    gap / (hi - lo)
}

/// A front is non-convex when it rises above its hull by more than this share of its extent.
pub const NONCONVEX: f64 = 0.02;

/// ESM Fig. S6: a non-convex Pareto front in (R_T)_COT-opt.
pub fn nonconvex_front(s: &Study) -> Claim {
    let spec = Spec {
        id: "nonconvex_front",
        section: "ESM 1.3, Fig. S6",
        statement: "An example of non-convex Pareto front for a final population in (R_T)_COT-opt. The kink can cause more abrupt changes in the characteristics of optimal organisms on Π",
    };
    let rule = "per mass, Π(m) in the objective plane (−U, COT): its largest rise above its own lower convex hull over its COT extent; non-convex when > 2 %; reproduced if Π is non-convex at some mass of (R_T)_COT-opt, partly if only at masses outside it, else not reproduced; not testable without (R_T)_COT-opt";
    let rows: Vec<(f64, f64, bool)> = s
        .nonempty()
        .map(|d| (d.m, nonconvexity(d), in_rt(d.m, s.rt_cot)))
        .filter(|r| r.1.is_finite())
        .collect();
    let nonconvex = |inside: bool| -> Vec<f64> {
        rows.iter()
            .filter(|r| r.2 == inside && r.1 > NONCONVEX)
            .map(|r| r.0)
            .collect()
    };
    let (a, b) = (nonconvex(true), nonconvex(false));
    let verdict = graded(
        s.rt_cot.is_some() && !rows.is_empty(),
        !a.is_empty(),
        !b.is_empty(),
    );
    let (_, deepest) = min_max(&rows.iter().filter(|r| r.2).map(|r| r.1).collect::<Vec<_>>());
    claim(
        spec,
        rule,
        format!(
            "non-convex Π at m = {} in (R_T)_COT-opt = {} (deepest rise {} of the extent there), at m = {} outside it",
            list(&a), rt_text(s.rt_cot), pct(deepest), list(&b)
        ),
        json!({"masses": rows.iter().map(|r| r.0).collect::<Vec<_>>(), "nonconvexity": rows.iter().map(|r| r.1).collect::<Vec<_>>(),
               "nonconvex_in_rt": a, "nonconvex_outside_rt": b}),
        verdict,
        optima_cause(s, &rows.iter().filter(|r| r.2).map(|r| r.0).collect::<Vec<_>>()),
    )
}

/// The quantities of the optima whose smoothness in m is checked.
pub const SMOOTH_QUANTITIES: [&str; 9] = [
    "Re",
    "U",
    "COT",
    "T",
    "hT_total_over_L",
    "L",
    "stride_over_L",
    "vr_max",
    "D_over_L",
];

/// A kink larger than this (decades, the middle mass off the line through its neighbours) is a
/// jump.
pub const JUMP: f64 = 0.05;

/// One jump: (optimum, quantity, middle mass, deviation in decades, within the seed spread).
type Jump = (Opt, &'static str, f64, f64, Option<bool>);

/// Every triple of consecutive masses in one regime of an optimum (below, inside or above its
/// R_T) and the jumps among them.
fn jumps(s: &Study) -> (usize, Vec<Jump>) {
    let mut tested = 0;
    let mut out = Vec::new();
    for o in Opt::BOTH {
        let rt = s.rt(o);
        let side = |m: f64| {
            rt.map_or(0, |[lo, hi]| {
                if m < lo {
                    -1
                } else if m > hi {
                    1
                } else {
                    0
                }
            })
        };
        let ds: Vec<&MassData> = s.nonempty().collect();
        for w in ds.windows(3) {
            // All three in one regime of this optimum: below, inside or above its R_T (the
            // change of slope at R_T's ends is the paper's own finding, not a jump).
            if side(w[0].m) != side(w[1].m) || side(w[1].m) != side(w[2].m) {
                continue;
            }
            for q in SMOOTH_QUANTITIES {
                let y: Vec<f64> = w.iter().map(|d| d.opt_value(o, q).log10()).collect();
                let x: Vec<f64> = w.iter().map(|d| d.m.log10()).collect();
                if y.iter().any(|v| !v.is_finite()) {
                    continue;
                }
                tested += 1;
                let line = y[0] + (y[2] - y[0]) * (x[1] - x[0]) / (x[2] - x[0]);
                let dev = y[1] - line;
                if dev.abs() > JUMP {
                    out.push((
                        o,
                        q,
                        w[1].m,
                        dev,
                        within_spread(w[1], o, q, 10f64.powf(line)),
                    ));
                }
            }
        }
    }
    (tested, out)
}

/// ESM 1.3.1: the optima vary smoothly with m (outside R_T).
pub fn smooth_transition(s: &Study) -> Claim {
    let spec = Spec {
        id: "smooth_transition",
        section: "ESM 1.3.1",
        statement: "Since we are performing the optimisation for a sequence of increasing m, the smooth transition of (·)_COT-opt and (·)_U-opt values with the increase in m serves as an additional indication that the global Pareto front has been reached",
    };
    let rule = "per optimum, quantity (Re, U, COT, T, h_T/L, L, λ_S/L, max v_r, D/L) and triple of consecutive masses in one regime of that optimum (all three below its R_T, inside it or above it: the change of slope at R_T's ends is the paper's own finding): the middle mass's log10 q off the log–log line through its neighbours; a jump when off by > 0.05 decades (a 12 % kink); reproduced if no jump, partly if jumps in ≤ 5 % of the triples, else not reproduced; where the run has the seeds' own optima, each jump says whether the line's value lies within the middle mass's seed spread (a jump within optimiser noise)";
    let (tested, j) = jumps(s);
    let noisy = j.iter().filter(|x| x.4 == Some(true)).count();
    let text = capped(
        j.iter()
            .map(|x| {
                format!(
                    "{} {} at {} kg ({} decades{})",
                    x.0.name(),
                    x.1,
                    sig(x.2),
                    sig(x.3),
                    match x.4 {
                        Some(true) => ", within the seed spread",
                        Some(false) => ", beyond the seed spread",
                        None => "",
                    }
                )
            })
            .collect(),
        12,
    );
    let mut jm: Vec<f64> = j.iter().map(|x| x.2).collect();
    jm.sort_by(f64::total_cmp);
    jm.dedup();
    let mut ends: Vec<Opt> = j.iter().map(|x| x.0).collect();
    ends.sort_by_key(|o| o.name());
    ends.dedup();
    let base = ends_cause(s, &jm, &ends);
    let w = if !j.is_empty() && noisy * 2 >= j.len() {
        why(
            Cause::Convergence,
            format!(
                "{noisy} of the {} jumps lie within the seeds' spread: {text}",
                j.len()
            ),
        )
    } else {
        with_context(base, format!("jumps: {text}"))
    };
    claim(
        spec,
        rule,
        format!(
            "{} jumps in {tested} triples{}",
            j.len(),
            if j.is_empty() {
                String::new()
            } else {
                format!(": {text}")
            }
        ),
        json!({"triples": tested, "jumps": j.iter().map(|x| json!({"optimum": x.0.name(), "quantity": x.1, "m": x.2, "deviation_decades": x.3, "within_seed_spread": x.4})).collect::<Vec<_>>()}),
        if tested == 0 {
            Verdict::NotTestable
        } else {
            at_most(j.len() as f64 / tested as f64, 0.0, 0.05)
        },
        w,
    )
}
