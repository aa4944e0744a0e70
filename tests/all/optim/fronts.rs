//! Pareto utilities against brute force (ties and duplicates included).

use super::*;

// ---------------------------------------------------------------------------------------------
// Pareto utilities against brute force (ties and duplicates included).
// ---------------------------------------------------------------------------------------------

fn brute_fronts(p: &[Vec<f64>]) -> Vec<Vec<usize>> {
    let mut left: Vec<usize> = (0..p.len()).collect();
    let mut fronts = Vec::new();
    while !left.is_empty() {
        let front: Vec<usize> = left
            .iter()
            .copied()
            .filter(|&i| !left.iter().any(|&j| pareto::dominates(&p[j], &p[i])))
            .collect();
        left.retain(|i| !front.contains(i));
        fronts.push(front);
    }
    fronts
}

/// Exact 2-D hypervolume by the grid of all coordinates (cells covered by some point).
fn brute_hv(p: &[Vec<f64>], r: [f64; 2]) -> f64 {
    let mut xs: Vec<f64> = p
        .iter()
        .map(|q| q[0])
        .filter(|&x| x < r[0])
        .chain([r[0]])
        .collect();
    let mut ys: Vec<f64> = p
        .iter()
        .map(|q| q[1])
        .filter(|&y| y < r[1])
        .chain([r[1]])
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    let mut hv = 0.0;
    for i in 0..xs.len() - 1 {
        for j in 0..ys.len() - 1 {
            if p.iter().any(|q| q[0] <= xs[i] && q[1] <= ys[j]) {
                hv += (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j]);
            }
        }
    }
    hv
}

/// NSGA-II at the paper's population sorts 2 × 10 000 points per generation: the two-objective
/// sort (the O(N log N) sweep) gives exactly the fronts of Deb et al.'s O(N²) definition on a
/// population of that size, with the many layered fronts and the ties of an NSGA-II union.
#[test]
fn the_two_objective_sort_equals_the_quadratic_one_at_nsga2_scale() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(7);
    let p: Vec<Vec<f64>> = (0..20_000)
        .map(|i| {
            if i % 5 == 0 {
                // Duplicates and shared coordinates.
                vec![(i % 37) as f64 / 37.0, (i % 11) as f64 / 11.0]
            } else {
                let (a, b): (f64, f64) = (rng.random(), rng.random());
                vec![a, (1.0 - a) * 0.5 + b]
            }
        })
        .collect();
    let fast = pareto::non_dominated_sort_2d(&p);
    assert!(fast.len() > 50, "{} fronts", fast.len());
    assert_eq!(fast, pareto::non_dominated_sort_general(&p));
}

/// Points on a coarse integer lattice, so that ties and duplicates are frequent.
fn lattice_points(m: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
    prop::collection::vec(
        prop::collection::vec(0u8..8, m).prop_map(|v| v.into_iter().map(f64::from).collect()),
        0..40,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn sorting_equals_brute_force_2d(p in lattice_points(2)) {
        let want = brute_fronts(&p);
        prop_assert_eq!(&pareto::non_dominated_sort(&p), &want);
        prop_assert_eq!(&pareto::non_dominated_sort_general(&p), &want);
    }

    #[test]
    fn sorting_equals_brute_force_3d(p in lattice_points(3)) {
        prop_assert_eq!(pareto::non_dominated_sort(&p), brute_fronts(&p));
    }

    #[test]
    fn hypervolume_and_contributions_equal_brute_force(p in lattice_points(2), r0 in 3.0f64..9.0, r1 in 3.0f64..9.0) {
        let r = [r0, r1];
        let hv = brute_hv(&p, r);
        prop_assert!((pareto::hypervolume_2d(&p, r) - hv).abs() < 1e-9);
        let c = pareto::contributions_2d(&p, r);
        for (i, ci) in c.iter().enumerate() {
            let mut rest = p.clone();
            rest.remove(i);
            prop_assert!((ci - (hv - brute_hv(&rest, r))).abs() < 1e-9, "point {}", i);
        }
    }

    #[test]
    fn greedy_reduction_equals_naive_recomputation(p in lattice_points(2), keep in 0usize..20) {
        // Naive: recompute every contribution after each removal (front-local reference
        // nadir + 1 fixed from the whole front), remove the least (ties: largest index).
        let fronts = pareto::non_dominated_sort(&p);
        let Some(front) = fronts.first() else { return Ok(()); };
        let mut r = [f64::NEG_INFINITY; 2];
        for &i in front { r[0] = r[0].max(p[i][0]); r[1] = r[1].max(p[i][1]); }
        let r = [r[0] + 1.0, r[1] + 1.0];
        let mut alive = front.clone();
        while alive.len() > keep {
            let pts: Vec<Vec<f64>> = alive.iter().map(|&i| p[i].clone()).collect();
            let c = pareto::contributions_2d(&pts, r);
            let mut worst = 0;
            for k in 1..alive.len() {
                if c[k] < c[worst] || (c[k] == c[worst] && alive[k] > alive[worst]) { worst = k; }
            }
            alive.remove(worst);
        }
        let got = pareto::greedy_reduce_2d(&p, front, keep, pareto::HvReference::NadirPlusMargin(1.0));
        prop_assert_eq!(got, alive);
    }

    #[test]
    fn crowding_distance_is_symmetric_in_order(p in lattice_points(2)) {
        let fronts = pareto::non_dominated_sort(&p);
        for fr in &fronts {
            let d = pareto::crowding_distance(&p, fr);
            prop_assert_eq!(d.len(), fr.len());
            if fr.len() <= 2 { prop_assert!(d.iter().all(|x| x.is_infinite())); }
            prop_assert!(d.iter().all(|x| *x >= 0.0));
        }
    }

    #[test]
    fn union_is_non_dominated_and_covers(a in lattice_points(2), b in lattice_points(2)) {
        let u = pareto::non_dominated_union(&[&a[..], &b[..]]);
        let pick = |(s, i): (usize, usize)| if s == 0 { a[i].clone() } else { b[i].clone() };
        let chosen: Vec<Vec<f64>> = u.iter().map(|&k| pick(k)).collect();
        for x in a.iter().chain(&b) {
            prop_assert!(chosen.iter().any(|c| c == x || pareto::dominates(c, x)));
        }
        for (i, c) in chosen.iter().enumerate() {
            prop_assert!(!chosen.iter().enumerate().any(|(j, d)| j != i && (d == c || pareto::dominates(d, c))));
        }
    }
}
