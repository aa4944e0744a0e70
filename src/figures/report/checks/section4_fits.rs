//! §4's claims about the allometric fits q = a m^b (the allometry stage's `fits` and
//! `empirical`) below and above R_T.

use super::rules::*;
use super::study::{EmpiricalFit, Fit, Opt, Study};
use super::{Cause, Claim, Verdict};
use serde_json::{json, Value};

/// §4: the slope of U–m decreases over R_T for both optima.
pub fn u_slope_decrease(s: &Study) -> Claim {
    let spec = Spec {
        id: "u_slope_decrease",
        section: "§4, Fig. 2b",
        statement: "We find a decrease in slopes of (U)_U-opt − m and (U)_COT-opt − m over R_T, as has been previously suggested",
    };
    let rule = "the allometry fits U = a m^b below and above R_T: b_above < b_below for each optimum; reproduced if for both, partly if for one, not reproduced if for neither; not testable without fits on both sides";
    let mut k = 0;
    let mut n = 0;
    let mut text = Vec::new();
    let mut nums = serde_json::Map::new();
    for o in Opt::BOTH {
        let pair = (s.fit(o.name(), "U", "below"), s.fit(o.name(), "U", "above"));
        match pair {
            (Some(b), Some(a)) if b.exponent.is_finite() && a.exponent.is_finite() => {
                n += 1;
                k += usize::from(a.exponent < b.exponent);
                text.push(format!(
                    "{}: {} below, {} above",
                    o.name(),
                    sig(b.exponent),
                    sig(a.exponent)
                ));
                nums.insert(
                    o.name().into(),
                    json!({"below": b.exponent, "above": a.exponent}),
                );
            }
            _ => text.push(format!("{}: no fits on both sides of R_T", o.name())),
        }
    }
    let verdict = if n == 0 {
        Verdict::NotTestable
    } else {
        share(k, 2, 1.0, 0.5)
    };
    claim(
        spec,
        rule,
        format!("U exponents {}", text.join("; ")),
        Value::Object(nums),
        verdict,
        why(
            Cause::Unknown,
            "the fitted U exponent does not fall across R_T for every optimum",
        ),
    )
}

/// Does a fit have a finite confidence interval?
fn has_interval(f: &Fit) -> bool {
    f.exponent_lo.is_finite() && f.exponent_hi.is_finite()
}

/// §4: a change of slope over R_T is common to almost all quantities.
pub fn slope_change_common(s: &Study) -> Claim {
    let spec = Spec {
        id: "slope_change_common",
        section: "§4, Figs. 2, S12",
        statement: "Different behaviour in R_T, accompanied with the change of (·)_U-opt − m and (·)_COT-opt − m slopes over it, is a common feature of almost all quantities describing Π(m)",
    };
    let rule = "for each optimum and each quantity of the allometry fits with confidence intervals on both sides of R_T: the slope changes when the two exponent intervals are disjoint; reproduced if ≥ 75 % of the testable pairs change, partly if ≥ 50 %, else not reproduced; not testable without such pairs";
    let (mut changed, mut unchanged) = (Vec::new(), Vec::new());
    for b in s
        .fits
        .iter()
        .filter(|f| f.segment == "below" && has_interval(f))
    {
        let Some(a) = s
            .fit(&b.optimum, &b.quantity, "above")
            .filter(|a| has_interval(a))
        else {
            continue;
        };
        let disjoint = a.exponent_hi < b.exponent_lo || b.exponent_hi < a.exponent_lo;
        let key = format!("{} {}", b.optimum, b.quantity);
        if disjoint {
            changed.push(key);
        } else {
            unchanged.push(key);
        }
    }
    let n = changed.len() + unchanged.len();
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
        share(changed.len(), n, PARTLY_FRACTION, 0.5),
        why(
            Cause::Unknown,
            format!(
                "the exponent intervals overlap across R_T for {}",
                unchanged.join(", ")
            ),
        ),
    )
}

/// The R² above which a log–log fit counts as linear.
pub const LINEAR_R2: f64 = 0.95;

/// §4: otherwise allometric relationships, visible as linear Re–m relationships in log–log
/// plots; inherent allometric relationships for some quantities.
pub fn loglog_linear(s: &Study) -> Claim {
    let spec = Spec {
        id: "loglog_linear",
        section: "§4, Fig. 2a; §5",
        statement: "a transition region R_T separating otherwise allometric relationships (visible from the linear (Re)_U-opt − m or (Re)_COT-opt − m relationships in log-log plots) … Inherent allometric relationships (based on body mass m) are found for some quantities",
    };
    let rule = "the allometry's log10–log10 least-squares fits with ≥ 3 masses outside R_T (segments `below`, `above`, or `all` without R_T); part 1: every Re fit of both optima has R² ≥ 0.95 (partly if ≥ half do); part 2 (\"some quantities\"): ≥ 50 % of all fits have R² ≥ 0.95 (partly ≥ 25 %); parts combined; the R² of every fit is listed in the appendix";
    let fits: Vec<&Fit> = s
        .fits
        .iter()
        .filter(|f| f.n >= 3 && f.r2.is_finite())
        .collect();
    let linear = |f: &Fit| f.r2 >= LINEAR_R2;
    let re: Vec<&Fit> = fits
        .iter()
        .copied()
        .filter(|f| f.quantity == "Re")
        .collect();
    let k_re = re.iter().filter(|f| linear(f)).count();
    let k_all = fits.iter().filter(|f| linear(f)).count();
    let (re_lo, _) = min_max(&re.iter().map(|f| f.r2).collect::<Vec<_>>());
    let mut quantities: Vec<&str> = fits
        .iter()
        .filter(|f| linear(f))
        .map(|f| f.quantity.as_str())
        .collect();
    quantities.sort_unstable();
    quantities.dedup();
    let nonlinear: Vec<String> = fits
        .iter()
        .filter(|f| !linear(f))
        .map(|f| {
            format!(
                "{} {} {} (R² {})",
                f.optimum,
                f.quantity,
                f.segment,
                sig(f.r2)
            )
        })
        .collect();
    claim(
        spec,
        rule,
        format!(
            "Re: {k_re}/{} fits with R² ≥ 0.95 (smallest R² {}); all quantities: {k_all}/{} fits linear; linear for some segment: {}; not linear: {}",
            re.len(), sig(re_lo), fits.len(), quantities.join(", "),
            if nonlinear.is_empty() { "none".into() } else { nonlinear.join(", ") }
        ),
        json!({"re_linear": k_re, "re_fits": re.len(), "re_r2_min": re_lo, "linear": k_all, "fits": fits.len()}),
        combine(&[share(k_re, re.len(), 1.0, 0.5), share(k_all, fits.len(), 0.5, 0.25)]),
        why(Cause::Unknown, format!("R² below 0.95 for {}", nonlinear.join(", "))),
    )
}

/// The optima of the empirical rows that fail.
fn off_ends(rows: &[&EmpiricalFit], pass: &[bool]) -> Vec<Opt> {
    Opt::BOTH
        .into_iter()
        .filter(|o| {
            rows.iter()
                .zip(pass)
                .any(|(e, &p)| !p && e.optimum == o.name())
        })
        .collect()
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
    let off: Vec<String> = rows
        .iter()
        .zip(&pass)
        .filter(|(_, &p)| !p)
        .map(|(e, _)| {
            format!(
                "{} {} {} ({} decades)",
                e.optimum,
                e.quantity,
                e.segment,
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
        share(k, rows.len(), 1.0, 0.5),
        with_context(
            ends_cause(s, &nonempty_masses(s), &off_ends(&rows, &pass)),
            format!("more than half a decade off the law: {}", off.join(", ")),
        ),
    )
}
