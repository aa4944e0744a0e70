//! §4's claims about the optimal organisms' motion (Fig. 3) and shape (Figs. 4, S12), and
//! their departures from the allometric trends inside R_T.

use super::rules::*;
use super::study::{MassData, Opt, Organism, Study};
use super::{Cause, Claim, Verdict};
use serde_json::json;

/// `max_{x ≤ L/2} |r(x)| / r(L)` of an organism's parametrised envelope (S.2; r(L) = ĥ_T).
pub fn anterior_envelope(o: &Organism) -> f64 {
    use crate::model::motion::{envelope, envelope_coefficients};
    let r = envelope_coefficients(o.xi[2], o.xi[3]);
    let tail = envelope(r, 1.0).abs();
    (0..=100)
        .map(|i| envelope(r, 0.5 * i as f64 / 100.0).abs())
        .fold(0.0, f64::max)
        / tail
}

/// `max_{x ≤ L/2} |H(x)| / |H(L)|` of an organism's actual lateral motion (after the boundary
/// correction, with recoil; |H(L)|/L = `hT_total_over_L`); NaN without the motion.
pub fn anterior_motion(o: &Organism) -> f64 {
    let front = o
        .lateral
        .iter()
        .filter(|p| p.0 <= 0.5)
        .map(|p| p.1)
        .fold(f64::NAN, f64::max);
    front / o.get("hT_total_over_L")
}

/// The head's share of the tail amplitude: |r(0)|/r(L) and |H(x₁)|/|H(L)| at the first node.
pub fn head_share(o: &Organism) -> (f64, f64) {
    use crate::model::motion::{envelope, envelope_coefficients};
    let r = envelope_coefficients(o.xi[2], o.xi[3]);
    let actual = o
        .lateral
        .first()
        .map_or(f64::NAN, |p| p.1 / o.get("hT_total_over_L"));
    ((envelope(r, 0.0) / envelope(r, 1.0)).abs(), actual)
}

/// (m, anterior share of r(x) of the U- and COT-optimal organism, the same of |H(x)|).
type EnvelopeRow = (f64, [f64; 2], [f64; 2]);

/// The ratio below which the COT-optimal anterior share is "well below" the U-optimal one.
pub const WELL_BELOW: f64 = 2.0 / 3.0;

/// §4, Fig. 3: COT-optimal motion confined to the aft body ((sub)carangiform).
pub fn aft_envelope(s: &Study) -> Claim {
    let spec = Spec {
        id: "aft_envelope",
        section: "§4, Fig. 3",
        statement: "Considering (r(x))_COT-opt, the motion is largely confined to the aft part of the body which, together with λ'_b = 1, consistently resembles the (sub)carangiform motion",
    };
    let rule = "anterior share a = max over the anterior half (x ≤ L/2) of |r| / r(L) of the parametrised envelope r(x) of Fig. 3 (S.2, from R0, R1); comparative: (a)_COT-opt ≤ 2/3 (a)_U-opt (\"well below\") at every m (partly at ≥ 75 %); the absolute levels and the same share of the actual lateral motion |H(x)| (after the boundary correction, with recoil) are reported beside";
    let rows: Vec<EnvelopeRow> = s
        .nonempty()
        .map(|d| {
            let a = Opt::BOTH.map(|o| d.opt(o).map_or(f64::NAN, anterior_envelope));
            let h = Opt::BOTH.map(|o| d.opt(o).map_or(f64::NAN, anterior_motion));
            (d.m, a, h)
        })
        .collect();
    let ms: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let pass: Vec<bool> = rows.iter().map(|r| r.1[1] <= WELL_BELOW * r.1[0]).collect();
    let col = |f: &dyn Fn(&EnvelopeRow) -> f64| -> Vec<f64> { rows.iter().map(f).collect() };
    let (cot_r, u_r) = (col(&|r| r.1[1]), col(&|r| r.1[0]));
    let (cot_h, u_h) = (col(&|r| r.2[1]), col(&|r| r.2[0]));
    let range = |v: &[f64]| {
        let (a, b) = min_max(v);
        format!("{} to {}", sig(a), sig(b))
    };
    claim(
        spec,
        rule,
        format!(
            "(a)_COT-opt ≤ 2/3 (a)_U-opt at {} masses (fails at m = {}); r(x): (a)_COT-opt {}, (a)_U-opt {}; actual motion |H|: COT-optimal {}, U-optimal {}",
            count(&pass), list(&failing_masses(&ms, &pass)), range(&cot_r), range(&u_r), range(&cot_h), range(&u_h)
        ),
        json!({"masses": ms, "anterior_r_cot_opt": cot_r, "anterior_r_u_opt": u_r,
               "anterior_motion_cot_opt": cot_h, "anterior_motion_u_opt": u_h}),
        every_mass(&pass),
        optima_cause(s, &failing_masses(&ms, &pass)),
    )
}

/// The allometric expectation of optimum `o`'s quantity `q` inside its R_T: the log–log line
/// from the `below` fit at R_T's lower end to the `above` fit at its upper end.
pub fn expectation(s: &Study, o: Opt, q: &str, m: f64) -> f64 {
    let (Some([lo, hi]), Some(b), Some(a)) = (
        s.rt(o),
        s.fit(o.name(), q, "below"),
        s.fit(o.name(), q, "above"),
    ) else {
        return f64::NAN;
    };
    let (e0, e1) = (b.at(lo), a.at(hi));
    if hi <= lo {
        return (e0 * e1).sqrt();
    }
    let t = (m / lo).ln() / (hi / lo).ln();
    (e0.ln() + t * (e1 / e0).ln()).exp()
}

/// log10(q / expectation) of optimum `o` at the masses of its R_T.
fn rt_residuals(s: &Study, o: Opt, q: &str) -> Vec<(f64, f64)> {
    let rt = s.rt(o);
    s.nonempty()
        .filter(|d| in_rt(d.m, rt))
        .map(|d| (d.m, (d.opt_value(o, q) / expectation(s, o, q, d.m)).log10()))
        .filter(|x| x.1.is_finite())
        .collect()
}

/// §4: very small amplitudes of (r(x))_COT-opt in R_T.
pub fn rt_small_amplitude(s: &Study) -> Claim {
    let spec = Spec {
        id: "rt_small_amplitude",
        section: "§4, Figs. 2e, 3",
        statement: "Very small amplitudes of (r(x))_COT-opt in R_T (cf. figure 2e) are in line with the decrease in (U)_COT-opt",
    };
    let rule = "(h_T/L)_COT-opt (the tail amplitude of Fig. 2e) at the masses of (R_T)_COT-opt against its allometric expectation (the log–log line from the `below` fit at R_T's lower end to the `above` fit at its upper end): g = the geometric mean of the ratios; reproduced if g ≤ 1/2 (\"very small\"), partly if g < 1, else not reproduced; not testable without R_T and fits on both sides";
    let r = rt_residuals(s, Opt::Cot, "hT_total_over_L");
    let g = 10f64.powf(mean(&r.iter().map(|x| x.1).collect::<Vec<_>>()));
    let verdict = if r.is_empty() {
        Verdict::NotTestable
    } else {
        at_most(g, 0.5, 1.0 - 1e-12)
    };
    claim(
        spec,
        rule,
        format!(
            "(R_T)_COT-opt = {}: (h_T/L)_COT-opt is {} of its expectation on average over {} masses (ratios {})",
            rt_text(s.rt_cot), sig(g), r.len(), join(r.iter().map(|x| sig(10f64.powf(x.1))))
        ),
        json!({"masses": r.iter().map(|x| x.0).collect::<Vec<_>>(), "log10_ratio": r.iter().map(|x| x.1).collect::<Vec<_>>(), "geometric_mean_ratio": g}),
        verdict,
        ends_cause(s, &r.iter().map(|x| x.0).collect::<Vec<_>>(), &[Opt::Cot]),
    )
}

/// The head share above which head motion counts as significant.
pub const SIGNIFICANT_HEAD: f64 = 0.3;

/// §4: in some cases significant motion of the head.
pub fn head_motion(s: &Study) -> Claim {
    let spec = Spec {
        id: "head_motion",
        section: "§4, Fig. 3",
        statement: "We note that in some cases, there is significant motion of the head. This less-than-intuitive kinematics is a limitation of the present body model wherein the muscle actuation extends throughout the fish body, including the head",
    };
    let rule = "head share = the head's lateral amplitude over the tail's, for the parametrised envelope |r(0)|/r(L) and for the actual motion |H(x₁)|/|H(L)| at the first body node; significant when ≥ 0.3 in either; reproduced if some U-optimal organism has it (\"in some cases\"), partly if only COT-optimal ones do, else not reproduced";
    let rows: Vec<(f64, [(f64, f64); 2])> = s
        .nonempty()
        .map(|d| {
            (
                d.m,
                Opt::BOTH.map(|o| d.opt(o).map_or((f64::NAN, f64::NAN), head_share)),
            )
        })
        .collect();
    let sig_head = |x: (f64, f64)| x.0 >= SIGNIFICANT_HEAD || x.1 >= SIGNIFICANT_HEAD;
    let at = |k: usize| -> Vec<f64> {
        rows.iter()
            .filter(|r| sig_head(r.1[k]))
            .map(|r| r.0)
            .collect()
    };
    let (mu, mc) = (at(0), at(1));
    let verdict = graded(!rows.is_empty(), !mu.is_empty(), !mc.is_empty());
    let max_of = |k: usize, f: fn((f64, f64)) -> f64| {
        min_max(&rows.iter().map(|r| f(r.1[k])).collect::<Vec<_>>()).1
    };
    claim(
        spec,
        rule,
        format!(
            "significant head motion of the U-optimal organism at m = {}, of the COT-optimal at m = {}; largest head share r(x) / actual: U-optimal {} / {}, COT-optimal {} / {}",
            list(&mu), list(&mc), sig(max_of(0, |x| x.0)), sig(max_of(0, |x| x.1)), sig(max_of(1, |x| x.0)), sig(max_of(1, |x| x.1))
        ),
        json!({"masses_u_opt": mu, "masses_cot_opt": mc,
               "head_share_u_opt": rows.iter().map(|r| [r.1[0].0, r.1[0].1]).collect::<Vec<_>>(),
               "head_share_cot_opt": rows.iter().map(|r| [r.1[1].0, r.1[1].1]).collect::<Vec<_>>()}),
        verdict,
        ends_cause(s, &rows.iter().map(|r| r.0).collect::<Vec<_>>(), &[Opt::U]),
    )
}

/// The caudal-peduncle depth of an organism's height profile d(x) (eq. 9): with d_min the
/// smallest height on x ∈ [L/2, L) at x*, `1 − d_min / min(d(L), max_{x < x*} d)`, or 0 when
/// the minimum is at the tail.
pub fn peduncle_depth(o: &Organism) -> f64 {
    let d = height_profile(o, 400);
    let n = d.len() - 1;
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

/// d(x)/L of eq. (9) at x/L = i/n, i = 0..=n.
pub fn height_profile(o: &Organism, n: usize) -> Vec<f64> {
    use crate::model::shape::ShapeParams;
    let shape = ShapeParams {
        tail_height: o.xi[4],
        width: o.xi[5],
        coefficients: [o.xi[6], o.xi[7], o.xi[8]],
    };
    (0..=n)
        .map(|i| shape.height((i as f64 / n as f64).sqrt()))
        .collect()
}

/// The masses of the paper's peduncle range [1, 100] kg with a non-empty Π.
pub fn peduncle_range(s: &Study) -> Vec<&MassData> {
    s.nonempty()
        .filter(|d| (1.0..=100.0).contains(&d.m))
        .collect()
}

/// §4, Fig. 4: a caudal peduncle, more pronounced for COT-optimal organisms at m = 1 … 100 kg.
pub fn caudal_peduncle(s: &Study) -> Claim {
    let spec = Spec {
        id: "caudal_peduncle",
        section: "§4, Fig. 4",
        statement: "the emergence of the caudal peduncle that is more pronounced for COT-optimal organisms in the range m = 1 ∼ 100 kg",
    };
    let rule = "peduncle depth p of the height profile d(x) of eq. (9) from D/L, C0–C2: d_min = min of d on [L/2, L) at x*, p = 1 − d_min / min(d(L), max_{x<x*} d) (0 if d_min ≥ d(L)); a peduncle when p ≥ 0.2; part 1: the COT-optimal organism has one at every m in [1, 100] kg (partly at ≥ 75 %); part 2: mean p of the COT-optimal organisms > mean p of the U-optimal ones over that range; parts combined; not testable without masses in [1, 100] kg";
    let in_range = peduncle_range(s);
    let ms: Vec<f64> = in_range.iter().map(|d| d.m).collect();
    let depth = |o: Opt| -> Vec<f64> {
        in_range
            .iter()
            .map(|d| d.opt(o).map_or(f64::NAN, peduncle_depth))
            .collect()
    };
    let (p_cot, p_u) = (depth(Opt::Cot), depth(Opt::U));
    let pass: Vec<bool> = p_cot.iter().map(|&p| p >= 0.2).collect();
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
            list(&ms), join(p_cot.iter().map(|&p| sig(p))), join(p_u.iter().map(|&p| sig(p))), count(&pass)
        ),
        json!({"masses": ms, "depth_cot_opt": p_cot, "depth_u_opt": p_u}),
        combine(&[every_mass(&pass), v2]),
        ends_cause(s, &failing_masses(&ms, &pass), &[Opt::Cot]),
    )
}

/// §4: over R_T, generally smaller U and L than the allometric expectation.
pub fn rt_below_allometry(s: &Study) -> Claim {
    let spec = Spec {
        id: "rt_below_allometry",
        section: "§4, Figs. 2b, 4, S12d",
        statement: "Over the transition region R_T in the middle, optimal organisms have generally smaller U and L than the allometric expectation as they try to remain in the laminar regime",
    };
    let rule = "per optimum and quantity (U, L): the residuals log10(q / expectation) at the masses of the optimum's R_T, the expectation being the log–log line from the `below` fit at R_T's lower end to the `above` fit at its upper end; a pair is \"generally smaller\" when the residual is < 0 at ≥ 75 % of its masses; reproduced if all 4 pairs are, partly if ≥ 2, else not reproduced; not testable without R_T and fits on both sides";
    let mut parts = Vec::new();
    let mut text = Vec::new();
    let mut nums = serde_json::Map::new();
    let mut failing: Vec<(Opt, Vec<f64>)> = Vec::new();
    for o in Opt::BOTH {
        for q in ["U", "L"] {
            let r = rt_residuals(s, o, q);
            if r.is_empty() {
                text.push(format!("{} {q}: not testable", o.name()));
                continue;
            }
            let k = r.iter().filter(|x| x.1 < 0.0).count();
            let ok = k as f64 >= PARTLY_FRACTION * r.len() as f64;
            if !ok {
                failing.push((o, r.iter().map(|x| x.0).collect()));
            }
            parts.push(ok);
            let m = mean(&r.iter().map(|x| x.1).collect::<Vec<_>>());
            text.push(format!(
                "{} {q}: below at {k}/{}, mean residual {} decades",
                o.name(),
                r.len(),
                sig(m)
            ));
            nums.insert(
                format!("{} {q}", o.name()),
                json!({"below": k, "n": r.len(), "mean_log10_residual": m}),
            );
        }
    }
    let k = parts.iter().filter(|&&p| p).count();
    let mut ends: Vec<Opt> = failing.iter().map(|f| f.0).collect();
    ends.dedup();
    let mut rt_ms: Vec<f64> = failing.iter().flat_map(|f| f.1.clone()).collect();
    rt_ms.sort_by(f64::total_cmp);
    rt_ms.dedup();
    claim(
        spec,
        rule,
        text.join("; "),
        serde_json::Value::Object(nums),
        // An untestable pair keeps the claim from being wholly reproduced.
        match share(k, parts.len(), 1.0, 0.5) {
            Verdict::Reproduced if parts.len() < 4 => Verdict::Partly,
            v => v,
        },
        ends_cause(s, &rt_ms, &ends),
    )
}

/// The count of Π's organisms with `q` ≥ 0.38 (reaching 0.4 L), in the box's interior and at
/// its upper bound (within 0.5 % of its width).
fn reach(s: &Study, k: usize, q: &str) -> (usize, usize, f64) {
    let [lo, hi] = s.bounds[k];
    let edge = hi - 0.005 * (hi - lo);
    let v = all_front_values(s, q);
    let interior = v.iter().filter(|&&x| x >= 0.38 && x < edge).count();
    let at_bound = v.iter().filter(|&&x| x >= 0.38 && x >= edge).count();
    let max_interior = v
        .iter()
        .copied()
        .filter(|&x| x < edge)
        .fold(f64::NAN, f64::max);
    (interior, at_bound, max_interior)
}

/// §4, Figs. S12e,f: D and B reach 0.4 L in some cases.
pub fn lateral_dimensions(s: &Study) -> Claim {
    let spec = Spec {
        id: "lateral_dimensions",
        section: "§4, Figs. S12e,f",
        statement: "Although the shapes are mostly slender, lateral dimensions D and B reach 0.4L in some cases",
    };
    let rule = "per dimension (D/L, B/L) over every Π(m): organisms with a value ≥ 0.38 (0.4 L with 5 % tolerance) inside the box, i.e. below the box's upper bound by more than 0.5 % of its width (a value clipped onto the bound is the box's, not the optimum's); reproduced if both dimensions reach 0.38 inside the box, partly if one does or either reaches it only on the bound, else not reproduced";
    let d = reach(s, 4, "D_over_L");
    let b = reach(s, 5, "B_over_L");
    let inside = usize::from(d.0 > 0) + usize::from(b.0 > 0);
    let verdict = graded(
        !all_front_values(s, "D_over_L").is_empty(),
        inside == 2,
        inside == 1 || d.1 + b.1 > 0,
    );
    claim(
        spec,
        rule,
        format!(
            "D/L ≥ 0.38: {} organisms inside the box, {} on its upper bound {}; B/L ≥ 0.38: {} inside, {} on the bound {}; largest values inside the box: D/L {}, B/L {}",
            d.0, d.1, sig(s.bounds[4][1]), b.0, b.1, sig(s.bounds[5][1]), sig(d.2), sig(b.2)
        ),
        json!({"D_over_L_inside": d.0, "D_over_L_on_bound": d.1, "B_over_L_inside": b.0, "B_over_L_on_bound": b.1,
               "max_D_over_L_inside": d.2, "max_B_over_L_inside": b.2}),
        verdict,
        why(
            if d.1 + b.1 > 0 { Cause::Model } else { Cause::Unknown },
            format!(
                "{} organisms reach 0.38 only on the box's upper bound (the problem as specified bounds D/L and B/L by {} and {}); inside the box the largest values are D/L {} and B/L {}",
                d.1 + b.1, sig(s.bounds[4][1]), sig(s.bounds[5][1]), sig(d.2), sig(b.2)
            ),
        ),
    )
}
