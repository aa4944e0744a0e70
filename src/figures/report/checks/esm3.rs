//! ESM 3.3's claims about the muscle model's efficiencies.

use super::rules::*;
use super::study::Study;
use super::{Cause, Claim, Verdict};
use serde_json::json;

/// ESM 3.3: the maximum local muscle efficiency η_M' of 44.6 %.
pub fn max_local_efficiency(s: &Study) -> Claim {
    let spec = Spec {
        id: "max_local_efficiency",
        section: "ESM 3.3",
        statement: "Based on our model, η_M' can achieve a maximum value of 44.6%",
    };
    let rule = "part 1: the model's bound (muscle::maximum_local_efficiency with the run's Hill constant G) is 44.6 % within ±0.2 percentage points (an independent implementation of the same model gives 44.51 %: the paper's value is not reproducible to its last digit; partly within ±1 point); part 2: no organism of any Π(m) has eta_local_max above that bound (+0.1 point); parts combined; Π's largest eta_local_max is reported beside";
    let eta = s.eta_local_bound;
    let v1 = at_most((eta - 0.446).abs(), 0.002, 0.01);
    let (_, hi) = min_max(&all_front_values(s, "eta_local_max"));
    let v2 = if !hi.is_finite() || !eta.is_finite() {
        Verdict::NotTestable
    } else {
        holds(hi <= eta + 0.001)
    };
    claim(
        spec,
        rule,
        format!(
            "model bound η_M',max = {} ({} points from 44.6 %); largest eta_local_max in Π = {}",
            pct(eta),
            sig(100.0 * (eta - 0.446)),
            pct(hi)
        ),
        json!({"eta_local_bound": eta, "eta_local_max_front": hi}),
        combine(&[v1, v2]),
        why(
            Cause::Model,
            format!(
                "the bound is a property of the Hill relations S.12–S.13 with G as specified: {}",
                pct(eta)
            ),
        ),
    )
}

/// ESM 3.3: muscle efficiencies of 3 %–20 %.
pub fn muscle_efficiency(s: &Study) -> Claim {
    let spec = Spec {
        id: "muscle_efficiency",
        section: "ESM 3.3",
        statement: "Our theoretically predicted organisms obtain muscle efficiencies of 3%-20%, depending on the size and the location on the Pareto front",
    };
    let rule = "efficiency η = P_mech/P_musc (C16: the muscles' mechanical power ∫ mean(M ∂t h'') dx over their metabolic power); the paper does not define its \"muscle efficiency\" (its ref. [15], Webb 1971, uses the thrust power over the metabolic power), so P_hydro/P_musc and U F_T/P_musc are reported beside; the 5th and 95th percentiles of η over every organism of every Π(m) (the minimum and maximum over ~10⁴ organisms are outliers); reproduced if the 5th percentile is within a factor 2 of 3 % (1.5–6 %) and the 95th within a factor 2 of 20 % (10–40 %), partly if one is, else not reproduced";
    let e = all_front_values(s, "eta_muscle");
    let (p5, p95) = (percentile(&e, 5.0), percentile(&e, 95.0));
    let (lo, hi) = min_max(&e);
    let a = (0.015..=0.06).contains(&p5);
    let b = (0.10..=0.40).contains(&p95);
    let verdict = if e.is_empty() {
        Verdict::NotTestable
    } else {
        share(usize::from(a) + usize::from(b), 2, 1.0, 0.5)
    };
    let other = |q: &str| {
        let v = all_front_values(s, q);
        (percentile(&v, 5.0), percentile(&v, 95.0))
    };
    let (h5, h95) = other("eta_hydro_over_musc");
    let (t5, t95) = other("eta_thrust_over_musc");
    claim(
        spec,
        rule,
        format!(
            "P_mech/P_musc over {} organisms: 5th–95th percentile {} – {} (min {}, max {}); P_hydro/P_musc {} – {}; U F_T/P_musc {} – {}",
            e.len(), pct(p5), pct(p95), pct(lo), pct(hi), pct(h5), pct(h95), pct(t5), pct(t95)
        ),
        json!({"eta_p5": p5, "eta_p95": p95, "eta_min": lo, "eta_max": hi, "n": e.len(),
               "hydro_over_musc_p5_p95": [h5, h95], "thrust_over_musc_p5_p95": [t5, t95]}),
        verdict,
        why(
            Cause::Model,
            format!(
                "with η = P_mech/P_musc as specified (C16) the percentiles are {} – {}; the paper's definition is not stated (P_hydro/P_musc gives {} – {}, U F_T/P_musc {} – {})",
                pct(p5), pct(p95), pct(h5), pct(h95), pct(t5), pct(t95)
            ),
        ),
    )
}
