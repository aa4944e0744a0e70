//! Appendix A's and the ESM's claims violated one at a time.

use super::super::appendix_a::*;
use super::super::esm1::*;
use super::super::esm131::*;
use super::super::esm3::*;
use super::*;

#[test]
fn final_members_on_the_box() {
    let mut s = paper_like();
    s.masses[0].sweeps[0].feasible_coordinates[0][4] = 1.0;
    assert_eq!(violated(bounds_inactive, &s), Verdict::Partly);
    for d in &mut s.masses {
        for x in &mut d.sweeps[0].feasible_coordinates {
            x[1] = 0.0;
        }
    }
    assert_eq!(violated(bounds_inactive, &s), Verdict::NotReproduced);
}

#[test]
fn runs_still_improving_in_hypervolume_or_at_an_end() {
    let mut s = paper_like();
    for d in &mut s.masses {
        d.sweeps[0].hypervolume = vec![(0, 0.1), (9, 0.5), (10, 1.0)];
    }
    assert_eq!(violated(convergence, &s), Verdict::Partly);
    let mut s = paper_like();
    for d in &mut s.masses {
        d.sweeps[0].cot_min = vec![(0, 2.0), (9, 1.1), (10, 1.0)];
    }
    let c = convergence(&s);
    assert_eq!(c.verdict, Verdict::Partly, "{}", c.measured);
    assert_eq!(c.why_differs.unwrap().cause, Cause::Convergence);
    for d in &mut s.masses {
        d.sweeps[0].hypervolume = vec![(0, 0.1), (9, 0.5), (10, 1.0)];
    }
    assert_eq!(violated(convergence, &s), Verdict::NotReproduced);
    // Without the ends in the log (an older run) only the hypervolume is judged.
    let mut s = paper_like();
    for d in &mut s.masses {
        d.sweeps[0].u_max.clear();
        d.sweeps[0].cot_min.clear();
    }
    assert_eq!(verdict(convergence, &s), Verdict::Partly);
}

#[test]
fn outlines_that_eq_9_cannot_represent() {
    let mut s = paper_like();
    for o in &mut s.outlines {
        // A saw-tooth body.
        for (k, h) in o.height.iter_mut().enumerate() {
            *h = if k % 20 < 10 { 0.02 } else { 0.12 };
        }
    }
    assert_eq!(
        violated(shape_basis_convergence, &s),
        Verdict::NotReproduced
    );
    // An exact eq. (9) shape is fitted to round-off by 4 functions.
    let p = paper_like();
    let e = shape_errors(&p.outlines[0]);
    assert!(e[2] < 1e-9 && e[4] < 1e-9, "{e:?}");
}

#[test]
fn algebraic_convergence_of_the_motion() {
    let mut s = paper_like();
    let mc = s.motion_convergence.as_mut().unwrap();
    let orders = mc.orders.clone();
    for d in &mut mc.delta {
        *d = orders.iter().map(|&n| (n as f64).powi(-3)).collect();
    }
    assert_eq!(
        violated(motion_basis_convergence, &s),
        Verdict::NotReproduced
    );
    s.motion_convergence = None;
    assert_eq!(verdict(motion_basis_convergence, &s), Verdict::NotTestable);
    let orders: Vec<usize> = (1..=12).collect();
    let mut delta = vec![1e-1, 1e-3, 1e-5];
    delta.extend([1e-9; 9]);
    assert_eq!(before_floor(&orders, &delta).len(), 3);
}

#[test]
fn infeasible_populations_late_in_the_run() {
    let mut s = paper_like();
    for d in &mut s.masses {
        d.sweeps[0].samples = vec![(1, 10, 10), (10, 10, 5)];
    }
    assert_eq!(violated(feasible_after_start, &s), Verdict::NotReproduced);
    for d in &mut s.masses {
        d.sweeps[0].samples = vec![(1, 10, 3)];
    }
    assert_eq!(verdict(feasible_after_start, &s), Verdict::NotTestable);
}

#[test]
fn peduncles_far_from_the_minimum_height() {
    let mut s = paper_like();
    for d in &mut s.masses {
        d.front[0].xi = HEAD_PLAIN;
    }
    assert_eq!(violated(d0_active_at_peduncle, &s), Verdict::NotReproduced);
    s.d0_fraction = 0.8;
    // A minimum height of 0.8 D makes the plain body's tail region touch it.
    assert_eq!(verdict(d0_active_at_peduncle, &s), Verdict::Reproduced);
}

#[test]
fn convex_fronts_everywhere_or_only_outside_r_t() {
    let mut s = paper_like();
    for d in &mut s.masses {
        let c = d.front[1].get("COT");
        d.front[1].q.insert("COT".into(), c.min(c * 0.5 / 1.4));
    }
    assert_eq!(violated(nonconvex_front, &s), Verdict::NotReproduced);
    let m = s.masses[30].m;
    s.masses[30].front[1]
        .q
        .insert("COT".into(), 1.4 * super::super::rules::law_cot(m));
    assert_eq!(violated(nonconvex_front, &s), Verdict::Partly);
    s.rt_cot = None;
    assert_eq!(verdict(nonconvex_front, &s), Verdict::NotTestable);
}

#[test]
fn a_jump_of_the_optima_between_masses() {
    let mut s = paper_like();
    let k = 30;
    let t = s.masses[k].front[0].get("T");
    s.masses[k].front[0].q.insert("T".into(), 2.0 * t);
    let c = smooth_transition(&s);
    assert_eq!(c.verdict, Verdict::Partly, "{}", c.measured);
    assert!(c.measured.contains("cot_opt T at"), "{}", c.measured);
    assert_eq!(
        c.why_differs.unwrap().cause,
        Cause::Model,
        "CMA-ES confirms the ends"
    );
    // The seeds' own COT-optimal periods spread from 0.4 to 2 times Π's at every mass: the
    // jump lies within optimiser noise.
    for d in &mut s.masses {
        for (seed, f) in [(1, 0.4), (2, 2.0)] {
            let mut x = d.front[0].clone();
            let v = x.get("T");
            x.q.insert("T".into(), f * v);
            d.seed_optima.push((seed, Opt::Cot, x));
        }
    }
    assert_eq!(
        smooth_transition(&s).why_differs.unwrap().cause,
        Cause::Convergence
    );
    for d in &mut s.masses {
        for o in &mut d.front {
            let v = o.get("U") * (1.0 + 0.5 * (d.m.log10() * 7.0).sin());
            o.q.insert("U".into(), v);
        }
    }
    assert_eq!(violated(smooth_transition, &s), Verdict::NotReproduced);
}

#[test]
fn cmaes_better_than_pi_fails_and_worse_does_not() {
    let mut s = paper_like();
    for d in s.masses.iter_mut().take(20) {
        let r = d.check.as_mut().unwrap().u.as_mut().unwrap();
        r.gain_independent = -0.2;
    }
    assert_eq!(
        verdict(cmaes_extremes, &s),
        Verdict::Reproduced,
        "one-sided"
    );
    for d in &mut s.masses {
        d.check
            .as_mut()
            .unwrap()
            .cot
            .as_mut()
            .unwrap()
            .gain_independent = 0.03;
    }
    let c = cmaes_extremes(&s);
    assert_eq!(c.verdict, Verdict::NotReproduced);
    let w = c.why_differs.unwrap();
    assert_eq!(w.cause, Cause::Convergence);
    assert!(w.evidence.contains("3.00%"), "{}", w.evidence);
    // The polish alone beating Π does not fail the claim (it is reported beside).
    let mut s = paper_like();
    s.masses[0]
        .check
        .as_mut()
        .unwrap()
        .u
        .as_mut()
        .unwrap()
        .gain_polish = 0.5;
    assert_eq!(verdict(cmaes_extremes, &s), Verdict::Reproduced);
    // Without `check` frames: the single-objective optima (best of all runs).
    for d in &mut s.masses {
        d.check = None;
        let o = d.alternatives.get_mut("U").unwrap();
        let u = o.get("U");
        o.q.insert("U".into(), 1.1 * u);
    }
    let c = cmaes_extremes(&s);
    assert_eq!(c.verdict, Verdict::NotReproduced);
    assert!(c.measured.contains("no `check` frame"));
}

#[test]
fn nsga2_far_off_ahead_early_and_smooth() {
    let mut s = paper_like();
    for c in &mut s.nsga2 {
        c.nsga2_hypervolume = 0.5;
        c.equal_hypervolume = 1.5;
        c.nsga2_u_max = s
            .masses
            .iter()
            .find(|d| d.m == c.m)
            .unwrap()
            .opt_value(Opt::U, "U");
        c.nsga2_cot_min = s
            .masses
            .iter()
            .find(|d| d.m == c.m)
            .unwrap()
            .opt_value(Opt::Cot, "COT");
    }
    assert_eq!(violated(nsga2_comparison, &s), Verdict::NotReproduced);
    let mut s = paper_like();
    s.nsga2.truncate(2);
    let c = nsga2_comparison(&s);
    assert_eq!(
        c.verdict,
        Verdict::Partly,
        "no smoothness test on 2 masses: {}",
        c.measured
    );
    assert!(c.measured.contains("less than the paper's 10 000 × 500"));
    s.nsga2.clear();
    assert_eq!(verdict(nsga2_comparison, &s), Verdict::NotTestable);
}

#[test]
fn subsets_far_from_pi_or_better_than_it() {
    let mut s = paper_like();
    s.sensitivity[0].shortfall = 0.2;
    assert_eq!(violated(sensitivity, &s), Verdict::Partly);
    for r in &mut s.sensitivity {
        r.shortfall = -0.2;
    }
    let c = sensitivity(&s);
    assert_eq!(c.verdict, Verdict::NotReproduced);
    assert!(c.why_differs.unwrap().evidence.contains("beats Π"));
    s.sensitivity.clear();
    assert_eq!(verdict(sensitivity, &s), Verdict::NotTestable);
}

#[test]
fn a_wrong_local_efficiency_bound_exceeded_by_organisms() {
    let mut s = paper_like();
    s.eta_local_bound = 0.30;
    assert_eq!(violated(max_local_efficiency, &s), Verdict::NotReproduced);
    s.eta_local_bound = 0.4505;
    assert_eq!(violated(max_local_efficiency, &s), Verdict::Partly);
    // The model's own bound with the paper's G is within the rule's ±0.2 points.
    s.eta_local_bound = crate::model::muscle::maximum_local_efficiency(4.0).0;
    assert_eq!(verdict(max_local_efficiency, &s), Verdict::Reproduced);
}

#[test]
fn muscle_efficiency_out_of_range_and_outliers() {
    let mut s = paper_like();
    for d in &mut s.masses {
        for o in &mut d.front {
            o.q.insert("eta_muscle".into(), 0.6);
        }
    }
    assert_eq!(violated(muscle_efficiency, &s), Verdict::NotReproduced);
    // One extreme organism does not move the percentiles.
    let mut s = paper_like();
    s.masses[0].front[0].q.insert("eta_muscle".into(), 0.9);
    assert_eq!(verdict(muscle_efficiency, &s), Verdict::Reproduced);
}
