//! Appendix A(b)'s claims about the optimisation: the bounds are never active in the final
//! population, and the optimisation converges in all cases.

use super::rules::*;
use super::study::{Study, SweepRun};
use super::{Cause, Claim};
use serde_json::json;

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
    for x in s
        .masses
        .iter()
        .flat_map(|d| &d.sweeps)
        .flat_map(|r| &r.feasible_coordinates)
    {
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
    let share_at = at as f64 / total as f64;
    // No member at a bound: reproduced; at most 5 %: partly (NaN without members: untestable).
    let verdict = at_most(share_at, 0.0, 0.05);
    let by_var = join(
        names
            .iter()
            .zip(per_var)
            .filter(|(_, c)| *c > 0)
            .map(|(n, c)| format!("{n}: {c}")),
    );
    claim(
        spec,
        rule,
        format!(
            "{at} of {total} feasible final members ({}) at a bound, {on} of them exactly on it (a searched point outside the box, evaluated clipped: C19){}",
            pct(share_at),
            if by_var.is_empty() { String::new() } else { format!(" ({by_var})") }
        ),
        json!({"members": total, "at_bound": at, "on_bound": on, "share": share_at,
               "at_bound_by_variable": names.iter().zip(per_var).map(|(n, c)| (n.to_string(), json!(c))).collect::<serde_json::Map<_, _>>()}),
        verdict,
        why(
            Cause::Model,
            format!("the problem as specified (C19: points outside the box are penalised and evaluated clipped) lets the populations sit on the box where the optimum lies beyond it: {by_var}"),
        ),
    )
}

/// The value of a logged series at the last generation and at the last generation ≤ 0.9 G.
fn last_tenth(series: &[(u64, f64)]) -> Option<(f64, f64)> {
    let &(g_last, last) = series.last()?;
    let cut = (0.9 * g_last as f64).floor() as u64;
    let &(_, at_cut) = series.iter().rev().find(|(g, _)| *g <= cut)?;
    Some((at_cut, last))
}

/// Relative changes over a run's last 10 % of generations: hypervolume growth, U_max gain and
/// COT_min drop (each positive = still improving; NaN when not logged).
pub fn run_changes(r: &SweepRun) -> [f64; 3] {
    let rel = |x: Option<(f64, f64)>, f: fn(f64, f64) -> f64| x.map_or(f64::NAN, |(a, b)| f(a, b));
    [
        rel(last_tenth(&r.hypervolume), |a, b| (b - a) / b.abs()),
        rel(last_tenth(&r.u_max), |a, b| (b - a) / b),
        rel(last_tenth(&r.cot_min), |a, b| (a - b) / b),
    ]
}

/// The growth thresholds of a converged run: hypervolume, and each end of the front.
pub const HV_GROWTH: f64 = 0.01;
pub const END_CHANGE: f64 = 0.005;

/// Appendix A(b), ESM 1.3.1 (Fig. S8): every run converges.
pub fn convergence(s: &Study) -> Claim {
    let spec = Spec {
        id: "convergence",
        section: "Appendix A(b); ESM 1.3.1, Fig. S8",
        statement: "The optimisation converges in all cases",
    };
    let rule = "per sweep run, over its last 10 % of generations (the last logged generation G against the last logged one ≤ 0.9 G): part 1: the logged hypervolume grew by ≤ 1 % of its final value; part 2 (the front's two ends, which a nadir-referenced hypervolume barely sees): the largest feasible U grew and the smallest feasible COT fell by ≤ 0.5 % each (the `u_max`, `cot_min` columns of the log; not testable without them); each at every run (partly at ≥ 75 % of the runs); parts combined";
    let runs: Vec<(f64, u64, [f64; 3])> = s
        .masses
        .iter()
        .flat_map(|d| d.sweeps.iter().map(move |r| (d.m, r.seed, run_changes(r))))
        .collect();
    let hv: Vec<bool> = runs
        .iter()
        .filter(|r| r.2[0].is_finite())
        .map(|r| r.2[0] <= HV_GROWTH)
        .collect();
    let ends: Vec<bool> = runs
        .iter()
        .filter(|r| r.2[1].is_finite() || r.2[2].is_finite())
        .map(|r| nan_or_le(r.2[1], END_CHANGE) && nan_or_le(r.2[2], END_CHANGE))
        .collect();
    let worst = |k: usize| {
        runs.iter()
            .filter(|r| r.2[k].is_finite())
            .max_by(|a, b| a.2[k].total_cmp(&b.2[k]))
            .map_or((f64::NAN, 0, f64::NAN), |r| (r.0, r.1, r.2[k]))
    };
    let w = [worst(0), worst(1), worst(2)];
    let text = |k: usize, what: &str| {
        if !w[k].2.is_finite() {
            return format!("{what} not logged");
        }
        format!(
            "{what} {} (m = {} kg, seed {})",
            pct(w[k].2),
            sig(w[k].0),
            w[k].1
        )
    };
    claim(
        spec,
        rule,
        format!(
            "hypervolume converged at {} runs, ends at {} runs; largest changes over the last 10 % of generations: {}; {}; {}",
            count(&hv), count(&ends), text(0, "hypervolume"), text(1, "U_max"), text(2, "COT_min")
        ),
        json!({"runs": runs.len(), "hypervolume_converged": hv.iter().filter(|&&p| p).count(),
               "ends_converged": ends.iter().filter(|&&p| p).count(), "ends_logged": ends.len(),
               "largest_hypervolume_growth": w[0].2, "largest_u_max_gain": w[1].2, "largest_cot_min_drop": w[2].2}),
        combine(&[every_mass(&hv), every_mass(&ends)]),
        why(
            Cause::Convergence,
            format!("runs still improving at their end: {}, {}, {}", text(0, "hypervolume"), text(1, "U_max"), text(2, "COT_min")),
        ),
    )
}

/// `x ≤ t`, counting NaN (not logged) as no evidence against.
fn nan_or_le(x: f64, t: f64) -> bool {
    x.is_nan() || x <= t
}
