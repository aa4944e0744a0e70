//! §4's motion and shape claims, §5 and ESM 6 violated one at a time.

use super::super::esm1::d0_clearance;
use super::super::esm6::*;
use super::super::section4_shape::*;
use super::super::section5::tuna_cot_optimal;
use super::*;

#[test]
fn shape_and_envelope_measures() {
    let o = |xi| org(&[("hT_total_over_L", 0.2)], xi);
    assert!(peduncle_depth(&o(CARANGIFORM_PEDUNCLE)) > 0.9);
    assert_eq!(peduncle_depth(&o(HEAD_PLAIN)), 0.0);
    assert!((anterior_envelope(&o(CARANGIFORM_PEDUNCLE)) - 0.2).abs() < 1e-12);
    assert!((anterior_envelope(&o(HEAD_PLAIN)) - 0.7).abs() < 1e-12);
    assert!((head_share(&o(HEAD_PLAIN)).0 - 0.4).abs() < 1e-12);
    let s = paper_like();
    let (c, x) = d0_clearance(&s, &o(CARANGIFORM_PEDUNCLE));
    assert!(
        c > 1.0 && c < 1.01 && (0.85..0.95).contains(&x),
        "{c} at {x}"
    );
    assert!(d0_clearance(&s, &o(HEAD_PLAIN)).0 > 10.0);
    // The actual motion's share, from |H(x)| at the nodes over |H(L)|.
    let mut m = o(HEAD_PLAIN);
    m.lateral = vec![(0.1, 0.05), (0.5, 0.08), (0.9, 0.18)];
    assert!((anterior_motion(&m) - 0.4).abs() < 1e-12);
    assert!((head_share(&m).1 - 0.25).abs() < 1e-12);
}

#[test]
fn anguilliform_cheapest_organisms() {
    let mut s = paper_like();
    for d in &mut s.masses {
        d.front[0].xi = HEAD_PLAIN;
    }
    assert_eq!(violated(aft_envelope, &s), Verdict::NotReproduced);
    assert_eq!(violated(caudal_peduncle, &s), Verdict::NotReproduced);
    s.masses.retain(|d| d.m < 1.0);
    assert_eq!(verdict(caudal_peduncle, &s), Verdict::NotTestable);
}

#[test]
fn no_dip_of_the_amplitude_or_of_u_and_l_in_r_t() {
    let mut s = paper_like();
    let in_cot = |m: f64| (RT_COT[0]..=RT_COT[1]).contains(&m);
    set(&mut s, Opt::Cot, "hT_total_over_L", |m, v| {
        if in_cot(m) {
            v / 0.4 * 0.7
        } else {
            v
        }
    });
    assert_eq!(violated(rt_small_amplitude, &s), Verdict::Partly);
    set(&mut s, Opt::Cot, "hT_total_over_L", |m, v| {
        if in_cot(m) {
            3.0 * v
        } else {
            v
        }
    });
    assert_eq!(violated(rt_small_amplitude, &s), Verdict::NotReproduced);
    for o in Opt::BOTH {
        for q in ["U", "L"] {
            set(&mut s, o, q, |m, v| {
                if (1.0..=100.0).contains(&m) {
                    2.0 * v
                } else {
                    v
                }
            });
        }
    }
    assert_eq!(violated(rt_below_allometry, &s), Verdict::NotReproduced);
    s.fits.clear();
    assert_eq!(verdict(rt_below_allometry, &s), Verdict::NotTestable);
    assert_eq!(verdict(rt_small_amplitude, &s), Verdict::NotTestable);
}

#[test]
fn heads_that_do_not_move() {
    let mut s = paper_like();
    let still = [1e5, 0.1, 0.35, 0.4, 0.1, 0.1, 0.0, 0.0, 0.0];
    for d in &mut s.masses {
        d.front[2].xi = still;
    }
    assert_eq!(verdict(head_motion, &s), Verdict::NotReproduced);
    // Only a COT-optimal head moving: partly.
    s.masses[3].front[0].xi = HEAD_PLAIN;
    assert_eq!(violated(head_motion, &s), Verdict::Partly);
}

#[test]
fn slender_bodies_only_or_thick_ones_on_the_box() {
    let mut s = paper_like();
    for d in &mut s.masses {
        for o in &mut d.front {
            o.q.insert("D_over_L".into(), 0.1);
            o.q.insert("B_over_L".into(), 0.1);
        }
    }
    assert_eq!(violated(lateral_dimensions, &s), Verdict::NotReproduced);
    s.masses[3].front[1].q.insert("D_over_L".into(), 1.0);
    let c = lateral_dimensions(&s);
    assert_eq!(
        c.verdict,
        Verdict::Partly,
        "on the bound only: {}",
        c.measured
    );
    assert_eq!(c.why_differs.unwrap().cause, Cause::Model);
    s.masses[3].front[1].q.insert("D_over_L".into(), 0.45);
    assert_eq!(violated(lateral_dimensions, &s), Verdict::Partly);
}

#[test]
fn a_fast_bluefin_and_only_skipjack() {
    let mut s = paper_like();
    s.matches[0].front_row = 2;
    assert_eq!(violated(tuna_cot_optimal, &s), Verdict::NotReproduced);
    s.matches[0].species = "Skipjack tuna".into();
    s.matches[0].front_row = 0;
    let c = tuna_cot_optimal(&s);
    assert_eq!(c.verdict, Verdict::NotTestable);
    assert!(c.measured.contains("no bluefin-tuna outline"));
    assert!(c.measured.contains("Skipjack tuna"));
}

#[test]
fn a_u_optimal_mackerel() {
    let mut s = paper_like();
    let u = s.masses[8].front[2].clone();
    s.outlines[0].height = height_profile(&u, 200);
    assert_eq!(violated(mackerel_cot_optimal, &s), Verdict::NotReproduced);
    s.masses.retain(|d| d.m > 1.0);
    assert_eq!(verdict(mackerel_cot_optimal, &s), Verdict::NotTestable);
}

#[test]
fn relative_speeds_far_from_nature() {
    let mut s = paper_like();
    for p in &mut s.data {
        p.value *= 10.0;
    }
    assert_eq!(violated(u_over_l_nature, &s), Verdict::NotReproduced);
    s.data[2].value /= 10.0;
    assert_eq!(violated(u_over_l_nature, &s), Verdict::Partly);
    s.data.clear();
    assert_eq!(verdict(u_over_l_nature, &s), Verdict::NotTestable);
}
