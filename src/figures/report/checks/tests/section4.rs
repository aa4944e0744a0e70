//! §4's claims (optima, fits) violated one at a time.

use super::super::rules::law_cot;
use super::super::section4::*;
use super::super::section4_fits::*;
use super::*;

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
    assert_eq!(violated(re_span, &s), Verdict::NotReproduced);
}

#[test]
fn transition_regions_in_the_wrong_order_absent_or_not_at_re_cr() {
    let mut s = paper_like();
    std::mem::swap(&mut s.rt_u, &mut s.rt_cot);
    assert_eq!(violated(transition_regions, &s), Verdict::Partly);
    let mut s = paper_like();
    s.re_cr = 1e6;
    assert_eq!(violated(transition_regions, &s), Verdict::Partly);
    s.rt_u = None;
    s.rt_cot = None;
    assert_eq!(violated(transition_regions, &s), Verdict::NotReproduced);
}

#[test]
fn speeds_a_hundred_times_too_large() {
    let mut s = paper_like();
    for d in &mut s.masses {
        for o in &mut d.front {
            for q in ["U", "U_over_L"] {
                let v = o.get(q);
                o.q.insert(q.into(), 100.0 * v);
            }
        }
    }
    assert_eq!(violated(speed_range, &s), Verdict::NotReproduced);
    // A span reaching beyond O(1) only above 1e6 kg does not count against it.
    let mut s = paper_like();
    let mut big = s.masses.last().unwrap().clone();
    big.m = 5.62e6;
    for o in &mut big.front {
        o.q.insert("U".into(), 50.0);
    }
    s.masses.push(big);
    assert_eq!(verdict(speed_range, &s), Verdict::Reproduced);
    assert!(speed_range(&s).measured.contains("above 1e6 kg: U from 50"));
}

#[test]
fn re_order_reversed_and_within_the_seed_spread() {
    let mut s = paper_like();
    set(&mut s, Opt::U, "Re", |_, v| 0.1 * v);
    let c = re_order(&s);
    assert_eq!(c.verdict, Verdict::NotReproduced);
    assert_eq!(
        c.why_differs.unwrap().cause,
        Cause::Model,
        "CMA-ES confirms the ends"
    );
    // The seeds' own optima overlap in Re at every mass: the order is within noise.
    for d in &mut s.masses {
        for (seed, f) in [(1, 1.0), (2, 100.0)] {
            for (o, k) in [(Opt::U, 2), (Opt::Cot, 0)] {
                let mut x = d.front[k].clone();
                let re = x.get("Re");
                x.q.insert("Re".into(), re * f);
                d.seed_optima.push((seed, o, x));
            }
        }
    }
    assert_eq!(re_order(&s).why_differs.unwrap().cause, Cause::Convergence);
}

#[test]
fn u_rising_in_the_transition_regions() {
    let in_u = |m: f64| (RT_U[0]..=RT_U[1]).contains(&m);
    let mut s = paper_like();
    // The U-optimal speed falls by far more than the COT-optimal one: not "more pronounced".
    set(&mut s, Opt::U, "U", |m, v| {
        if in_u(m) {
            v * m.powf(-0.5)
        } else {
            v
        }
    });
    assert_eq!(violated(u_decrease_in_rt, &s), Verdict::Partly);
    let mut s = paper_like();
    set(&mut s, Opt::U, "U", |m, v| if in_u(m) { v * m } else { v });
    set(
        &mut s,
        Opt::Cot,
        "U",
        |m, v| if in_rt(m) { v * m } else { v },
    );
    assert_eq!(violated(u_decrease_in_rt, &s), Verdict::NotReproduced);
    s.rt_u = None;
    s.rt_cot = None;
    assert_eq!(verdict(u_decrease_in_rt, &s), Verdict::NotTestable);
}

fn in_rt(m: f64) -> bool {
    (RT_COT[0]..=RT_COT[1]).contains(&m)
}

#[test]
fn cot_over_predicted_or_far_too_low() {
    let mut s = paper_like();
    set(&mut s, Opt::Cot, "COT", |m, _| 3.0 * law_cot(m));
    assert_eq!(violated(cot_underprediction, &s), Verdict::NotReproduced);
    set(&mut s, Opt::Cot, "COT", |m, _| 0.01 * law_cot(m));
    assert_eq!(violated(cot_underprediction, &s), Verdict::Partly);
}

#[test]
fn periods_far_above_or_below_the_measured_ones() {
    let mut s = paper_like();
    for p in &mut s.data {
        p.value *= 0.01;
    }
    assert_eq!(violated(period_vs_measured, &s), Verdict::NotReproduced);
    let mut s = paper_like();
    for p in &mut s.data {
        p.value *= 2.0;
    }
    assert_eq!(violated(period_vs_measured, &s), Verdict::Partly);
    s.data.clear();
    assert_eq!(verdict(period_vs_measured, &s), Verdict::NotTestable);
}

#[test]
fn short_periods_in_the_wrong_order() {
    let mut s = paper_like();
    for d in &mut s.masses {
        for (i, o) in d.front.iter_mut().enumerate() {
            o.q.insert("T".into(), 0.05 * (1.0 + i as f64));
        }
    }
    assert_eq!(violated(period, &s), Verdict::NotReproduced);
}

#[test]
fn contraction_rate_growing_with_the_period() {
    let mut s = paper_like();
    for o in Opt::BOTH {
        set(&mut s, o, "vr_max", |m, _| 0.1 * m.powf(0.05));
    }
    assert_eq!(violated(period_vs_contraction, &s), Verdict::NotReproduced);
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
    assert_eq!(violated(tail_amplitude, &s), Verdict::NotReproduced);
}

#[test]
fn mu_max_below_one_for_the_fastest_and_one_for_the_cheapest() {
    let mut s = paper_like();
    set(&mut s, Opt::U, "mu_max", |_, _| 0.9);
    set(&mut s, Opt::Cot, "mu_max", |_, _| 1.0);
    assert_eq!(violated(mu_max, &s), Verdict::NotReproduced);
    assert_eq!(violated(rt_muscle_reserve, &s), Verdict::NotReproduced);
    s.rt_cot = None;
    assert_eq!(verdict(rt_muscle_reserve, &s), Verdict::NotTestable);
}

#[test]
fn power_coefficients_the_other_way_round() {
    let mut s = paper_like();
    for d in &mut s.masses {
        let m = d.m;
        let (u, c) = (super::super::rules::law_u(m), law_cot(m));
        d.alternatives.get_mut("C_P_M").unwrap().q =
            [("U".to_string(), u), ("COT".to_string(), c)].into();
        d.alternatives.get_mut("C_P_T").unwrap().q =
            [("U".to_string(), 0.001 * u), ("COT".to_string(), c)].into();
    }
    assert_eq!(violated(power_coefficients, &s), Verdict::NotReproduced);
}

#[test]
fn u_slopes_increasing_and_unchanged_slopes() {
    let mut s = paper_like();
    for f in &mut s.fits {
        if f.quantity == "U" && f.segment == "above" {
            f.exponent = 0.5;
        }
    }
    assert_eq!(violated(u_slope_decrease, &s), Verdict::NotReproduced);
    for f in &mut s.fits {
        f.exponent = 0.1;
        f.exponent_lo = 0.0;
        f.exponent_hi = 0.2;
    }
    assert_eq!(violated(slope_change_common, &s), Verdict::NotReproduced);
    s.fits.clear();
    assert_eq!(verdict(slope_change_common, &s), Verdict::NotTestable);
    assert_eq!(verdict(u_slope_decrease, &s), Verdict::NotTestable);
    assert_eq!(verdict(loglog_linear, &s), Verdict::NotTestable);
}

#[test]
fn scattered_log_log_relations() {
    let mut s = paper_like();
    for f in &mut s.fits {
        f.r2 = 0.5;
    }
    assert_eq!(violated(loglog_linear, &s), Verdict::NotReproduced);
    for f in s.fits.iter_mut().filter(|f| f.quantity == "Re") {
        f.r2 = 0.99;
    }
    assert_eq!(violated(loglog_linear, &s), Verdict::Partly);
}

#[test]
fn far_from_the_empirical_laws() {
    let mut s = paper_like();
    for e in &mut s.empirical {
        e.mean_log10_ratio = 1.2;
    }
    assert_eq!(violated(empirical_laws, &s), Verdict::NotReproduced);
}
