//! ESM 1.3.1's cross-checks of the fronts: single-objective CMA-ES, NSGA-II and the
//! sensitivity analysis over subsets of the variables.

use super::rules::*;
use super::study::{Nsga2Comparison, Opt, Study};
use super::{Cause, Claim, Verdict};
use serde_json::json;

/// Per mass: (m, U gain, COT gain, U gain of the polish, COT gain of the polish) of the CMA-ES
/// check over Π's ends (positive = CMA-ES better; NaN where a run found nothing feasible), and
/// whether the gains are the independent runs' (`check`) or the best of all runs (`optima`).
fn check_gains(s: &Study) -> (Vec<[f64; 5]>, bool) {
    let mut independent = true;
    let rows = s
        .nonempty()
        .filter_map(|d| {
            if let Some(c) = &d.check {
                let g = |r: &Option<super::study::CheckRow>, polish: bool| {
                    r.as_ref().map_or(f64::NAN, |r| match polish {
                        false if r.independent_feasible => r.gain_independent,
                        true if r.polish_feasible => r.gain_polish,
                        _ => f64::NAN,
                    })
                };
                Some([
                    d.m,
                    g(&c.u, false),
                    g(&c.cot, false),
                    g(&c.u, true),
                    g(&c.cot, true),
                ])
            } else {
                independent = false;
                end_gains(d).map(|(u, c)| [d.m, u, c, f64::NAN, f64::NAN])
            }
        })
        .collect();
    (rows, independent)
}

/// ESM 1.3.1: single-objective CMA-ES finds no better ends than MO-CMA-ES.
pub fn cmaes_extremes(s: &Study) -> Claim {
    let spec = Spec {
        id: "cmaes_extremes",
        section: "ESM 1.3.1",
        statement: "We have compared the results obtained by MO-CMA-ES to the results obtained by single-objective CMA-ES, running it separately for COT and U optimisation … The comparison shows no difference in results between the two methods",
    };
    let rule = "one-sided, against the independent CMA-ES runs (random feasible starts with restarts; `alternatives[m]`'s `check` frame): per mass, the independent runs' max U and min COT against Π's max U and min COT; the mass fails only where CMA-ES is better than Π by more than 0.5 % in either (gain = (x − Π)/Π for U, (Π − x)/Π for COT); at every m (partly at ≥ 75 %); a run without a feasible result does not fail the mass but is counted; the warm-started polish from Π's end is reported beside. Without `check` frames (an older run) the best of all the single-objective runs is used";
    let (rows, independent) = check_gains(s);
    let ms: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let better = |x: f64| x > END_TOLERANCE;
    let pass: Vec<bool> = rows
        .iter()
        .map(|r| !better(r[1]) && !better(r[2]))
        .collect();
    let col = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<_>>();
    let infeasible = rows
        .iter()
        .filter(|r| r[1].is_nan() || r[2].is_nan())
        .count();
    let worst = rows
        .iter()
        .flat_map(|r| [(r[0], r[1], "U"), (r[0], r[2], "COT")])
        .filter(|x| x.1.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let (_, pu) = min_max(&col(3));
    let (_, pc) = min_max(&col(4));
    claim(
        spec,
        rule,
        format!(
            "{}: CMA-ES no better than Π (≤ 0.5 %) at {} masses (better at m = {}); largest gain {}; masses without a feasible CMA-ES result for an end: {infeasible}; polish from Π's ends: largest gain U {}, COT {}",
            if independent { "independent runs" } else { "best of all single-objective runs (no `check` frame)" },
            count(&pass), list(&failing_masses(&ms, &pass)),
            worst.map_or("none".into(), |w| format!("{} in {} at m = {} kg", pct(w.1), w.2, sig(w.0))),
            pct(pu), pct(pc)
        ),
        json!({"masses": ms, "gain_U": col(1), "gain_COT": col(2), "gain_polish_U": col(3), "gain_polish_COT": col(4),
               "independent": independent, "no_feasible_result": infeasible}),
        every_mass(&pass),
        why(
            Cause::Convergence,
            format!(
                "Π's ends are not converged at {} masses: CMA-ES beats them by up to {}",
                pass.iter().filter(|&&p| !p).count(),
                worst.map_or("-".into(), |w| format!("{} ({} at m = {} kg)", pct(w.1), w.2, sig(w.0)))
            ),
        ),
    )
}

/// The paper's NSGA-II budget per mass: n_pop = 10 000, n_gen = 500.
pub const PAPER_NSGA2: [u64; 2] = [10_000, 500];

/// The NSGA-II and MO-CMA-ES gaps at one mass: hypervolume (relative, positive = NSGA-II
/// behind), max U and min COT (relative, positive = NSGA-II worse).
fn nsga2_gaps(s: &Study, c: &Nsga2Comparison) -> [f64; 3] {
    let d = s.masses.iter().find(|d| d.m == c.m);
    let pu = d.map_or(f64::NAN, |d| d.opt_value(Opt::U, "U"));
    let pc = d.map_or(f64::NAN, |d| d.opt_value(Opt::Cot, "COT"));
    [
        (c.mocmaes_hypervolume - c.nsga2_hypervolume) / c.mocmaes_hypervolume,
        (pu - c.nsga2_u_max) / pu,
        (c.nsga2_cot_min - pc) / pc,
    ]
}

/// Mean |deviation of the middle mass from the log–log line through its neighbours| of a
/// series over consecutive masses (NaN with fewer than 3).
fn roughness(points: &[(f64, f64)]) -> f64 {
    let dev: Vec<f64> = points
        .windows(3)
        .map(|w| {
            let (x, y): (Vec<f64>, Vec<f64>) = w.iter().map(|p| (p.0.log10(), p.1.log10())).unzip();
            (y[1] - (y[0] + (y[2] - y[0]) * (x[1] - x[0]) / (x[2] - x[0]))).abs()
        })
        .collect();
    if dev.is_empty() {
        f64::NAN
    } else {
        mean(&dev)
    }
}

/// The gap within which NSGA-II "matches" MO-CMA-ES, and the excess roughness that makes its
/// transitions between masses non-smooth.
pub const MATCH_GAP: f64 = 0.05;
pub const ROUGHER: f64 = 0.01;

/// ESM 1.3.1: NSGA-II mostly matches MO-CMA-ES, but gets stuck and needs far more evaluations.
pub fn nsga2_comparison(s: &Study) -> Claim {
    let spec = Spec {
        id: "nsga2_comparison",
        section: "ESM 1.3.1",
        statement: "The results obtained by this method [NSGA-II] mostly match those obtained by MO-CMA-ES, but the method suffers from being stuck on local Pareto fronts, making non-smooth transitions between solutions for different m. It also requires large number of generations and large population sizes for convergence (n_pop = 10000, n_gen = 500)",
    };
    let rule = "per NSGA-II mass (`nsga2[m]`, with the budget of stages.nsga2; the paper's is 10 000 × 500): part 1 (\"mostly match\"): NSGA-II's final front within 5 % of Π(m) in hypervolume (one common reference in (−Ũ, COT~)), max U and min COT (each |gap| ≤ 5 %) at ≥ 2/3 of the masses (partly ≥ 1/3); part 2 (\"requires large … for convergence\"): at MO-CMA-ES's number of evaluations (the `nsga2_equal` snapshot) NSGA-II's hypervolume ≤ Π's at every mass (partly ≥ 75 %); part 3 (\"non-smooth transitions between solutions for different m\"): over ≥ 3 NSGA-II masses, the mean kink of log10 max U and log10 min COT from mass to mass (the middle mass off the line through its neighbours) exceeds MO-CMA-ES's at the same masses by > 0.01 decades (not testable with fewer masses); parts combined";
    let rows: Vec<(&Nsga2Comparison, [f64; 3])> =
        s.nsga2.iter().map(|c| (c, nsga2_gaps(s, c))).collect();
    let matched: Vec<bool> = rows
        .iter()
        .map(|r| r.1.iter().all(|g| g.abs() <= MATCH_GAP))
        .collect();
    let k = matched.iter().filter(|&&p| p).count();
    let equal: Vec<bool> = rows
        .iter()
        .map(|r| r.0.equal_hypervolume <= r.0.mocmaes_hypervolume)
        .collect();
    let ends = |f: &dyn Fn(&Nsga2Comparison) -> (f64, f64)| -> [Vec<(f64, f64)>; 2] {
        let v: Vec<(f64, (f64, f64))> = rows.iter().map(|r| (r.0.m, f(r.0))).collect();
        [
            v.iter().map(|x| (x.0, x.1 .0)).collect(),
            v.iter().map(|x| (x.0, x.1 .1)).collect(),
        ]
    };
    let ns = ends(&|c| (c.nsga2_u_max, c.nsga2_cot_min));
    let mo = ends(&|c| {
        let d = s.masses.iter().find(|d| d.m == c.m);
        d.map_or((f64::NAN, f64::NAN), |d| {
            (d.opt_value(Opt::U, "U"), d.opt_value(Opt::Cot, "COT"))
        })
    });
    let rough = |e: &[Vec<(f64, f64)>; 2]| mean(&[roughness(&e[0]), roughness(&e[1])]);
    let (r_ns, r_mo) = (rough(&ns), rough(&mo));
    let v3 = if rows.len() < 3 {
        Verdict::NotTestable
    } else {
        holds(r_ns > r_mo + ROUGHER)
    };
    let budget = join(rows.iter().map(|r| {
        format!(
            "{} × {} ({} evaluations)",
            r.0.population, r.0.generations, r.0.nsga2_evaluations
        )
    }));
    let text = join(rows.iter().zip(&equal).map(|(r, e)| {
        format!(
            "m = {} kg: gaps HV {}, U {}, COT {}; at MO-CMA-ES's {} evaluations HV {} vs {} ({})",
            sig(r.0.m),
            pct(r.1[0]),
            pct(r.1[1]),
            pct(r.1[2]),
            r.0.mocmaes_evaluations,
            sig(r.0.equal_hypervolume),
            sig(r.0.mocmaes_hypervolume),
            if *e {
                "MO-CMA-ES ahead"
            } else {
                "NSGA-II ahead"
            }
        )
    }));
    let short = rows
        .iter()
        .any(|r| r.0.population * r.0.generations < PAPER_NSGA2[0] * PAPER_NSGA2[1]);
    let v1 = share(k, rows.len(), 2.0 / 3.0, 1.0 / 3.0);
    claim(
        spec,
        rule,
        if rows.is_empty() {
            "no NSGA-II runs in this study".to_string()
        } else {
            format!(
                "NSGA-II population × generations per mass: {budget}{}; within 5 % at {k}/{} masses; {text}; kinks from mass to mass: NSGA-II {} decades, MO-CMA-ES {}",
                if short { " (less than the paper's 10 000 × 500 = 5 000 000: see docs/report.md, rule 22)" } else { "" },
                rows.len(), sig(r_ns), sig(r_mo)
            )
        },
        json!({"masses": rows.iter().map(|r| r.0.m).collect::<Vec<_>>(),
               "gap_hypervolume": rows.iter().map(|r| r.1[0]).collect::<Vec<_>>(),
               "gap_U_max": rows.iter().map(|r| r.1[1]).collect::<Vec<_>>(),
               "gap_COT_min": rows.iter().map(|r| r.1[2]).collect::<Vec<_>>(),
               "hypervolume_equal_evaluations": rows.iter().map(|r| r.0.equal_hypervolume).collect::<Vec<_>>(),
               "evaluations_nsga2": rows.iter().map(|r| r.0.nsga2_evaluations).collect::<Vec<_>>(),
               "roughness_nsga2": r_ns, "roughness_mocmaes": r_mo}),
        combine(&[v1, every_mass(&equal), v3]),
        nsga2_why(v1, v3, short, &budget, &text, (r_ns, r_mo)),
    )
}

/// Why the NSGA-II comparison differs, by the part that does: far from Π at a budget below the
/// paper's is NSGA-II's convergence; as smooth from mass to mass as MO-CMA-ES is not explained
/// by the run (the paper's NSGA-II got stuck, ours did not).
fn nsga2_why(
    v1: Verdict,
    v3: Verdict,
    short: bool,
    budget: &str,
    text: &str,
    rough: (f64, f64),
) -> super::WhyDiffers {
    let missed = |v: Verdict| matches!(v, Verdict::Partly | Verdict::NotReproduced);
    if missed(v1) && short {
        why(
            Cause::Convergence,
            format!("NSGA-II ran with {budget}, less than the paper's 10 000 × 500, and is more than 5 % from Π: {text}"),
        )
    } else if missed(v3) && !missed(v1) {
        why(
            Cause::Unknown,
            format!(
                "NSGA-II ({budget}) matches Π and is no rougher from mass to mass than MO-CMA-ES (kinks {} vs {} decades): it did not get stuck on local fronts as the paper's did; {text}",
                sig(rough.0), sig(rough.1)
            ),
        )
    } else {
        why(Cause::Unknown, format!("NSGA-II ran with {budget}: {text}"))
    }
}

/// The shortfall of a sensitivity run within which its result counts as "robust".
pub const ROBUST: f64 = 0.05;

/// ESM 1.3.1: optimising subsets of the variables gives robust, slightly sub-optimal U, COT.
pub fn sensitivity(s: &Study) -> Claim {
    let spec = Spec {
        id: "sensitivity",
        section: "ESM 1.3.1",
        statement: "Sensitivity analysis was also performed, where only some optimisation variables were included in the optimisation, and the results were shown to be robust. In these cases, the values of U and COT are slightly sub-optimal, compared to the values presented in this paper where all the variables were optimised at once",
    };
    let rule = "the `sensitivity` stage: per selected mass, subset of the variables (the others fixed at Π(m)'s optimum for the objective) and objective (max U, min COT), single-objective CMA-ES over the subset from random feasible starts; shortfall = (Π − x)/Π for U, (x − Π)/Π for COT (positive = sub-optimal); part 1 (\"robust\"): a feasible result with |shortfall| ≤ 5 % in every run (partly at ≥ 75 %); part 2 (\"slightly sub-optimal\", never better than all variables optimised at once): shortfall ≥ −0.5 % in every feasible run (partly at ≥ 75 %); parts combined";
    let runs = &s.sensitivity;
    let robust: Vec<bool> = runs
        .iter()
        .map(|r| r.feasible && r.shortfall.abs() <= ROBUST)
        .collect();
    let feasible: Vec<&super::study::SensitivityRun> = runs.iter().filter(|r| r.feasible).collect();
    let sub: Vec<bool> = feasible
        .iter()
        .map(|r| r.shortfall >= -END_TOLERANCE)
        .collect();
    let (lo, hi) = min_max(&feasible.iter().map(|r| r.shortfall).collect::<Vec<_>>());
    let better: Vec<String> = feasible
        .iter()
        .filter(|r| r.shortfall < -END_TOLERANCE)
        .map(|r| {
            format!(
                "{} {} at {} kg ({})",
                r.subset,
                r.objective,
                sig(r.m),
                pct(-r.shortfall)
            )
        })
        .collect();
    let far: Vec<String> = runs
        .iter()
        .zip(&robust)
        .filter(|(_, &ok)| !ok)
        .map(|(r, _)| {
            format!(
                "{} {} at {} kg ({})",
                r.subset,
                r.objective,
                sig(r.m),
                if r.feasible {
                    pct(r.shortfall)
                } else {
                    "infeasible".into()
                }
            )
        })
        .collect();
    let mut subsets: Vec<String> = runs
        .iter()
        .map(|r| format!("{} = [{}]", r.subset, r.variables))
        .collect();
    subsets.sort();
    subsets.dedup();
    let (_, shift) = min_max(
        &feasible
            .iter()
            .map(|r| r.variable_shift)
            .collect::<Vec<_>>(),
    );
    claim(
        spec,
        rule,
        if runs.is_empty() {
            "no sensitivity runs in this study".to_string()
        } else {
            format!(
                "{} runs over the subsets {}; shortfall from {} to {}; robust (≤ 5 %) in {}; never better than Π by > 0.5 % in {}; better: {}; not robust: {}; largest shift of an optimised variable from Π's optimum {} of its box",
                runs.len(), subsets.join(", "), pct(lo), pct(hi), count(&robust), count(&sub),
                if better.is_empty() { "none".into() } else { better.join(", ") },
                if far.is_empty() { "none".into() } else { far.join(", ") },
                sig(shift)
            )
        },
        json!({"runs": runs.len(), "robust": robust.iter().filter(|&&p| p).count(), "not_better": sub.iter().filter(|&&p| p).count(),
               "shortfall_min": lo, "shortfall_max": hi, "largest_variable_shift": shift}),
        combine(&[every_mass(&robust), every_mass(&sub)]),
        if !better.is_empty() {
            why(
                Cause::Convergence,
                format!(
                    "optimising a subset beats Π, so Π is not converged there: {}",
                    better.join(", ")
                ),
            )
        } else {
            why(
                Cause::Convergence,
                format!(
                    "the subset optimisations fall short of Π by more than 5 %: {}",
                    far.join(", ")
                ),
            )
        },
    )
}
