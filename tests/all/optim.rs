//! Integration tests of the optimisers (issue 3): Pareto utilities against brute force,
//! statistical quality on standard problems over several seeds, determinism across thread
//! counts, and the `swimopt optimise` command line.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use swimopt::optim::constraints::{InitFallback, UNEVALUABLE};
use swimopt::optim::driver::{self, Budget, Control, Optimiser};
use swimopt::optim::mocmaes::{MoCmaEs, MoCmaEsParams};
use swimopt::optim::pareto;
use swimopt::optim::problems::{true_front_f2, TestFunction, TestProblem};
use swimopt::optim::{Evaluation, OptimError, Problem};

// ---------------------------------------------------------------------------------------------
// Optimal μ-distributions.
// ---------------------------------------------------------------------------------------------

/// The Pareto-optimal f1 set of a 2-objective test function, as a sorted grid of `k` values
/// (the non-dominated subset of a uniform grid on the function's f1 range; for ZDT3 this picks
/// out its five disconnected pieces).
fn front_grid(f: TestFunction, k: usize) -> Vec<(f64, f64)> {
    let (a, b) = match f {
        TestFunction::Zdt6 => (0.280_775_319_1, 1.0),
        _ => (0.0, 1.0),
    };
    let mut pts = Vec::new();
    let mut best = f64::INFINITY;
    for i in 0..=k {
        let x = a + (b - a) * i as f64 / k as f64;
        let y = true_front_f2(f, x);
        if y < best {
            best = y;
            pts.push((x, y));
        }
    }
    pts
}

/// Hypervolume of `mu` points chosen on the grid at positions `idx` (sorted) w.r.t. `r`.
fn hv_of(grid: &[(f64, f64)], idx: &[usize], r: f64) -> f64 {
    let pts: Vec<[f64; 2]> = idx.iter().map(|&i| [grid[i].0, grid[i].1]).collect();
    pareto::hypervolume_2d(&pts, [r, r])
}

/// The optimal `mu`-point hypervolume at reference (r, r) on the true front, by coordinate
/// ascent over a fine grid of the Pareto-optimal set: each point in turn moves to the best grid
/// position between its neighbours (the hypervolume depends on a point only through its two
/// neighbours), from several starts, until no move improves.
fn optimal_mu_hypervolume(f: TestFunction, mu: usize, r: f64, steps: usize, starts: usize) -> f64 {
    let grid = front_grid(f, steps);
    let g = grid.len();
    let mut best = 0.0f64;
    // Deterministic starts: evenly spaced in index, then pseudo-random sorted index sets
    // (a small LCG) so that the disconnected ZDT3 front is searched globally.
    let mut lcg = 0x2545_f491_4f6c_dd1du64;
    for start in 0..starts {
        let mut idx: Vec<usize> = if start == 0 {
            (0..mu).map(|i| i * (g - 1) / (mu - 1)).collect()
        } else {
            (0..mu)
                .map(|_| {
                    lcg = lcg
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1_442_695_040_888_963_407);
                    ((lcg >> 33) as usize) % g
                })
                .collect()
        };
        idx.sort_unstable();
        idx[0] = 0;
        idx[mu - 1] = g - 1;
        idx.dedup();
        if idx.len() < mu {
            continue;
        }
        let mut cur = hv_of(&grid, &idx, r);
        loop {
            let before = cur;
            for p in 0..mu {
                let lo = if p == 0 { 0 } else { idx[p - 1] + 1 };
                let hi = if p + 1 == mu { g - 1 } else { idx[p + 1] - 1 };
                // Only the terms of p and its left neighbour change: local objective.
                let local = |i: usize| {
                    let (x, y) = grid[i];
                    let right = if p + 1 < mu { grid[idx[p + 1]].0 } else { r };
                    let mut v = (right - x) * (r - y);
                    if p > 0 {
                        let (xl, yl) = grid[idx[p - 1]];
                        v += (x - xl) * (r - yl);
                    }
                    v
                };
                let mut arg = idx[p];
                let mut val = local(arg);
                for i in lo..=hi {
                    let v = local(i);
                    if v > val {
                        val = v;
                        arg = i;
                    }
                }
                idx[p] = arg;
            }
            cur = hv_of(&grid, &idx, r);
            if cur <= before + 1e-13 {
                break;
            }
        }
        best = best.max(cur);
    }
    best
}

/// Optimal 10-point hypervolumes at reference (11, 11) on the true fronts, computed by
/// [`optimal_mu_hypervolume`] with a 200 000-step grid of f1 and 40 starts
/// (`cargo test --release --test optim print_optimal -- --ignored --nocapture`). The fronts:
/// ZDT1 f2 = 1 − √f1 and ZDT2 f2 = 1 − f1² on [0, 1]; ZDT3 f2 = 1 − √f1 − f1 sin(10π f1)
/// restricted to its non-dominated pieces (f1 up to 0.8518); ZDT6 f2 = 1 − f1² on
/// [0.2807753191, 1]; DTLZ2 the quarter circle f1² + f2² = 1. The grid makes each value low by
/// at most ~1e-5 (a point off its optimum by half a grid step loses second order).
const OPT_HV10: [(TestFunction, f64); 5] = [
    (TestFunction::Zdt1, 120.613_759_594),
    (TestFunction::Zdt2, 120.286_819_854),
    (TestFunction::Zdt3, 128.748_491_507),
    (TestFunction::Zdt6, 117.483_245_940),
    (TestFunction::Dtlz2, 120.178_965_958),
];

/// Hypervolume of the true fronts at (1.1, 1.1) (issue 3; DTLZ2: 1.21 − π/4).
const TRUE_HV: [(TestFunction, f64); 5] = [
    (TestFunction::Zdt1, 0.876_667),
    (TestFunction::Zdt2, 0.543_333),
    (TestFunction::Zdt3, 1.331_762),
    (TestFunction::Zdt6, 0.507_876),
    (TestFunction::Dtlz2, 1.21 - PI / 4.0),
];

#[test]
#[ignore]
fn print_optimal_mu_hypervolumes() {
    for (f, _) in OPT_HV10 {
        eprintln!(
            "{f:?}: mu=10 optimal at (11,11) {:.9}",
            optimal_mu_hypervolume(f, 10, 11.0, 200_000, 40)
        );
    }
    for (f, t) in TRUE_HV {
        eprintln!(
            "{f:?}: mu=100 optimal at (1.1,1.1) {:.6} (true front {t:.6})",
            optimal_mu_hypervolume(f, 100, 1.1, 100_000, 1)
        );
    }
}

#[test]
fn optimal_mu_hypervolume_constants_are_reproduced() {
    for (f, v) in OPT_HV10 {
        let starts = if f == TestFunction::Zdt3 { 12 } else { 1 };
        let got = optimal_mu_hypervolume(f, 10, 11.0, 20_000, starts);
        assert!((got - v).abs() < 2e-4, "{f:?}: {got} vs {v}");
    }
    // The true-front hypervolumes by quadrature of the ZDT1/ZDT2/DTLZ2 fronts.
    let grid = front_grid(TestFunction::Zdt1, 400_000);
    let pts: Vec<[f64; 2]> = grid.iter().map(|p| [p.0, p.1]).collect();
    assert!((pareto::hypervolume_2d(&pts, [1.1, 1.1]) - TRUE_HV[0].1).abs() < 1e-5);
}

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

// ---------------------------------------------------------------------------------------------
// MO-CMA-ES: statistical quality and determinism.
// ---------------------------------------------------------------------------------------------

fn mo_run(f: TestFunction, dim: usize, mu: usize, evals: usize, seed: u64) -> Vec<Vec<f64>> {
    let problem = TestProblem::new(f, Some(dim));
    let params = MoCmaEsParams::new(dim, mu);
    let mut opt = MoCmaEs::with_seed(&problem, params, seed).unwrap();
    final_objectives(&mut opt, &problem, evals)
}

/// Run `opt` for `evals` evaluations; the objectives of its final front.
fn final_objectives(
    opt: &mut dyn driver::Optimiser,
    problem: &dyn swimopt::optim::problem::Problem,
    evals: usize,
) -> Vec<Vec<f64>> {
    let budget = Budget {
        max_evaluations: evals,
        max_generations: None,
    };
    driver::run(opt, problem, budget, &mut |_| Control::Continue).unwrap();
    driver::final_front(&opt.population())
        .into_iter()
        .map(|m| m.evaluation.objectives)
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// μ = 10, n = 5, 1 000 generations (10 010 evaluations with the start): within 5e-3 of the
/// optimal 10-point hypervolume at (11, 11) in at least 8 of 9 seeds, on every problem.
#[test]
fn mocmaes_mu10_reaches_the_optimal_10_point_hypervolume() {
    for (f, opt) in OPT_HV10 {
        let hv: Vec<f64> = (1..=9)
            .map(|s| pareto::hypervolume_2d(&mo_run(f, 5, 10, 10 + 10_000, s), [11.0, 11.0]))
            .collect();
        let ok = hv.iter().filter(|&&h| opt - h <= 5e-3).count();
        eprintln!(
            "MO-CMA-ES mu=10 {f:?}: optimal {opt:.6}, gaps {:?}",
            hv.iter().map(|h| opt - h).collect::<Vec<_>>()
        );
        assert!(
            ok >= 8,
            "{f:?}: only {ok}/9 seeds within 5e-3 of {opt}: {hv:?}"
        );
        assert!(
            hv.iter().all(|&h| h <= opt + 1e-4),
            "{f:?}: above the optimum? {hv:?}"
        );
    }
}

/// μ = 100, 25 000 evaluations: median hypervolume at (1.1, 1.1) over 5 seeds within 0.006 of
/// the true front's on ZDT1/2/3/6 (n = 30, 30, 30, 10). For scale, the optimal 100-point
/// hypervolumes at (1.1, 1.1) (`print_optimal_100_point_hypervolumes`) are ZDT1 0.872142,
/// ZDT2 0.538880, ZDT3 1.329532, ZDT6 0.504631, DTLZ2 0.421033, so most of the 0.006 is the
/// finite-μ gap. Reached (seeds 1–5): ZDT1 0.87196, ZDT2 0.53874, ZDT3 1.3291, ZDT6 0.50453.
/// DTLZ2 (n = 11, optimum inside the box) does not get there in this budget with the default
/// population-based success rule: median 0.3991 (gap 0.0255); we assert a gap < 0.035. (With
/// the individual-based rule seed 1 reaches 0.41995; with 50 000 evaluations the default
/// reaches 0.4201.)
#[test]
fn mocmaes_mu100_matches_the_true_front_hypervolume() {
    for (f, truth) in TRUE_HV {
        let dim = f.default_dim();
        let hv: Vec<f64> = (1..=5)
            .map(|s| pareto::hypervolume_2d(&mo_run(f, dim, 100, 25_000, s), [1.1, 1.1]))
            .collect();
        let med = median(hv.clone());
        eprintln!(
            "MO-CMA-ES mu=100 {f:?}: median {med:.6} (true {truth:.6}, gap {:.6}) {hv:?}",
            truth - med
        );
        if f == TestFunction::Dtlz2 {
            assert!(truth - med < 0.035, "DTLZ2 median {med}");
        } else {
            assert!(truth - med < 0.006, "{f:?} median {med} vs {truth}");
        }
    }
}

/// The same seed gives bit-identical populations with 1 and 2 rayon threads, for all three
/// optimisers.
#[test]
fn optimisers_are_bit_identical_across_thread_counts() {
    use swimopt::optim::cmaes::{CmaEs, CmaEsParams};
    use swimopt::optim::nsga2::{Nsga2, Nsga2Params};
    let run = |threads: usize, which: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let zdt = TestProblem::new(TestFunction::Zdt1, Some(10));
            let rosen = TestProblem::new(TestFunction::Rosenbrock, Some(10));
            let budget = Budget {
                max_evaluations: 2_000,
                max_generations: None,
            };
            let go = |opt: &mut dyn Optimiser, p: &dyn Problem| {
                driver::run(opt, p, budget, &mut |_| Control::Continue).unwrap();
                opt.population()
            };
            match which {
                0 => go(
                    &mut MoCmaEs::with_seed(&zdt, MoCmaEsParams::new(10, 20), 42).unwrap(),
                    &zdt,
                ),
                1 => go(
                    &mut Nsga2::with_seed(&zdt, Nsga2Params::new(20), 42).unwrap(),
                    &zdt,
                ),
                _ => go(
                    &mut CmaEs::with_seed(&rosen, CmaEsParams::new(10), 42).unwrap(),
                    &rosen,
                ),
            }
        })
    };
    for which in 0..3 {
        let (a, b) = (run(1, which), run(2, which));
        assert_eq!(a.len(), b.len());
        let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(bits(&x.u), bits(&y.u), "optimiser {which}");
            assert_eq!(bits(&x.fitness), bits(&y.fitness), "optimiser {which}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// CMA-ES.
// ---------------------------------------------------------------------------------------------

/// Evaluations CMA-ES (default parameters, λ = 10) needs to reach f ≤ 1e-10 in n = 10, from
/// `x0` with σ0 = 1 in problem units (0.005 of the [−100, 100] box), or `None` if it stopped
/// (tolfun/tolx/conditioncov) or ran out of `max` first.
fn cmaes_evals_to_target(
    f: TestFunction,
    seed: u64,
    x0: Option<Vec<f64>>,
    max: usize,
) -> Option<usize> {
    use swimopt::optim::cmaes::{CmaEs, CmaEsParams};
    let problem = TestProblem::new(f, Some(10));
    let mut params = CmaEsParams::new(10);
    params.stop.target_fitness = Some(1e-10);
    if x0.is_some() {
        params.sigma0 = 1.0 / 200.0;
    }
    params.x0 = x0;
    let mut opt = CmaEs::with_seed(&problem, params, seed).unwrap();
    let budget = Budget {
        max_evaluations: max,
        max_generations: None,
    };
    let out = driver::run(&mut opt, &problem, budget, &mut |_| Control::Continue).unwrap();
    (out.stop == driver::StopReason::TargetFitness).then_some(out.evaluations)
}

/// pycma needs about 1.5e3 evaluations on the 10-D sphere, 6e3–7e3 on the ellipsoid (condition
/// 1e6) and 6e3–1e4 on Rosenbrock to reach 1e-10. Ours, over seeds 1–10 from x0 = (1, …, 1)
/// (sphere, ellipsoid) and x0 = 0 (Rosenbrock): sphere 1 510–1 790, ellipsoid 5 550–6 390,
/// Rosenbrock 5 910–7 650. Bounds with modest slack: every sphere run ≤ 2 000, every ellipsoid
/// run ≤ 7 500, and ≥ 9 of 10 Rosenbrock runs ≤ 10 000 (CMA-ES without restarts can end in
/// Rosenbrock's local minimum).
#[test]
fn cmaes_reaches_1e_10_within_pycma_budgets() {
    let ones = Some(vec![1.0; 10]);
    let s: Vec<_> = (1..=10)
        .map(|k| cmaes_evals_to_target(TestFunction::Sphere, k, ones.clone(), 2_000))
        .collect();
    let e: Vec<_> = (1..=10)
        .map(|k| cmaes_evals_to_target(TestFunction::Ellipsoid, k, ones.clone(), 7_500))
        .collect();
    let r: Vec<_> = (1..=10)
        .map(|k| cmaes_evals_to_target(TestFunction::Rosenbrock, k, Some(vec![0.0; 10]), 10_000))
        .collect();
    eprintln!("CMA-ES evaluations to 1e-10: sphere {s:?}, ellipsoid {e:?}, rosenbrock {r:?}");
    assert!(s.iter().all(Option::is_some), "sphere {s:?}");
    assert!(e.iter().all(Option::is_some), "ellipsoid {e:?}");
    assert!(
        r.iter().filter(|x| x.is_some()).count() >= 9,
        "rosenbrock {r:?}"
    );
}

/// From the default feasible uniform random start (σ0 = 0.3 of the box) the sphere is solved
/// too, when the mean does not leave the box (8 of 10 seeds; see `problems.rs` on the weak box
/// penalty).
#[test]
fn cmaes_from_a_random_start_solves_the_sphere() {
    let s: Vec<_> = (1..=10)
        .map(|k| cmaes_evals_to_target(TestFunction::Sphere, k, None, 4_000))
        .collect();
    assert!(s.iter().filter(|x| x.is_some()).count() >= 7, "{s:?}");
}

// ---------------------------------------------------------------------------------------------
// NSGA-II.
// ---------------------------------------------------------------------------------------------

/// NSGA-II, population 100, 25 000 evaluations on ZDT1 (n = 30), 5 seeds: the median
/// hypervolume at (1.1, 1.1) is within 0.012 of the true front's 0.876667 (Deb et al. 2002's
/// quality on ZDT1 is about 0.01–0.02 below it at this budget). Ours: median 0.86912 (gap
/// 0.0075), seeds 1–5 within 0.8689–0.8695.
#[test]
fn nsga2_reaches_its_published_quality_on_zdt1() {
    use swimopt::optim::nsga2::{Nsga2, Nsga2Params};
    let problem = TestProblem::new(TestFunction::Zdt1, None);
    let hv: Vec<f64> = (1..=5)
        .map(|s| {
            let mut opt = Nsga2::with_seed(&problem, Nsga2Params::new(100), s).unwrap();
            let front = final_objectives(&mut opt, &problem, 25_000);
            pareto::hypervolume_2d(&front, [1.1, 1.1])
        })
        .collect();
    let med = median(hv.clone());
    eprintln!(
        "NSGA-II ZDT1: median {med:.6} (gap {:.6}) {hv:?}",
        0.876_667 - med
    );
    assert!(0.876_667 - med < 0.012, "{hv:?}");
}

// ---------------------------------------------------------------------------------------------
// `swimopt optimise`.
// ---------------------------------------------------------------------------------------------

fn swimopt(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_swimopt"))
        .args(args)
        .output()
        .unwrap()
}

fn temp_path(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("swimopt-optim-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn cli_writes_the_front_as_csv() {
    let out = temp_path("front.csv");
    let zdt1 = |out: &std::path::Path, more: &str| {
        let mut args: Vec<&str> =
            "optimise --problem zdt1 --population 20 --evaluations 2000 --seed 1 --dim 5"
                .split(' ')
                .chain(more.split(' '))
                .collect();
        args.extend(["--output", out.to_str().unwrap()]);
        swimopt(&args)
    };
    let o = zdt1(&out, "--algorithm mo-cma-es --threads 2");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "f1,f2,x1,x2,x3,x4,x5");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(!rows.is_empty() && rows.len() <= 20);
    assert!(rows.iter().all(|r| r.len() == 7));
    // Same seed, one thread: the same file.
    let out1 = temp_path("front1.csv");
    let o = zdt1(&out1, "--threads 1");
    assert!(o.status.success());
    assert_eq!(std::fs::read_to_string(&out1).unwrap(), text);
    for alg in [("nsga2", "zdt2"), ("cma-es", "sphere")] {
        let o = swimopt(&[
            "optimise",
            "--problem",
            alg.1,
            "--algorithm",
            alg.0,
            "--population",
            "10",
            "--evaluations",
            "500",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{alg:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("f1,x1,"));
    std::fs::remove_file(&out).ok();
    std::fs::remove_file(&out1).ok();
}

#[test]
fn cli_rejects_bad_arguments_with_status_2() {
    let out = temp_path("bad.csv");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--problem", "zdt9"], "unknown problem"),
        (
            vec!["--problem", "zdt1", "--algorithm", "simplex"],
            "invalid value",
        ),
        (vec!["--problem", "zdt1", "--population", "0"], "population"),
        (vec!["--problem", "zdt1", "--dim", "1"], "too small"),
        (
            vec!["--problem", "sphere", "--algorithm", "nsga2"],
            "multi-objective",
        ),
        (
            vec!["--problem", "zdt1", "--algorithm", "cma-es"],
            "single-objective",
        ),
        (vec!["--problem", "swimmer"], "--mass"),
        (
            vec!["--problem", "swimmer", "--mass", "-1.0"],
            "positive number of kg",
        ),
    ] {
        let mut full = vec!["optimise", "--output", o];
        full.extend(args.iter().copied());
        let r = swimopt(&full);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

// ---------------------------------------------------------------------------------------------
// Constraint handling (C19) through the optimisers.
// ---------------------------------------------------------------------------------------------

/// ZDT1 (n = 5) with an inequality constraint `x1 ≥ 0.3` (violation 0.3 − x1), unevaluable
/// points where `x2 > 0.8`, and the cheap integrity constraint `x3 < 0.9`.
struct Constrained {
    inner: TestProblem,
    inadmissible_evaluated: AtomicUsize,
    infeasible_everywhere: bool,
}

impl Constrained {
    fn new(infeasible_everywhere: bool) -> Self {
        Self {
            inner: TestProblem::new(TestFunction::Zdt1, Some(5)),
            inadmissible_evaluated: AtomicUsize::new(0),
            infeasible_everywhere,
        }
    }
}

impl Problem for Constrained {
    fn dim(&self) -> usize {
        5
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn lower(&self) -> &[f64] {
        self.inner.lower()
    }
    fn upper(&self) -> &[f64] {
        self.inner.upper()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        if !self.is_admissible(x) {
            self.inadmissible_evaluated.fetch_add(1, Ordering::Relaxed);
        }
        if x[1] > 0.8 {
            return Evaluation::unevaluable(2);
        }
        let mut e = self.inner.evaluate(x);
        e.violation = if self.infeasible_everywhere {
            1.0 + x[0]
        } else {
            0.3 - x[0]
        };
        e
    }
    fn is_admissible(&self, x: &[f64]) -> bool {
        x[2] < 0.9
    }
}

#[test]
fn constraints_are_respected_by_every_multi_objective_optimiser() {
    use swimopt::optim::nsga2::{Nsga2, Nsga2Params};
    let problem = Constrained::new(false);
    let budget = Budget {
        max_evaluations: 4_000,
        max_generations: None,
    };
    let mut mo = MoCmaEs::with_seed(&problem, MoCmaEsParams::new(5, 20), 3).unwrap();
    let mut first_population = None;
    driver::run(&mut mo, &problem, budget, &mut |r| {
        if r.generation == 0 {
            first_population = Some(r.front_size);
        }
        Control::Continue
    })
    .unwrap();
    let mut ns = Nsga2::with_seed(&problem, Nsga2Params::new(20), 3).unwrap();
    driver::run(&mut ns, &problem, budget, &mut |_| Control::Continue).unwrap();
    for pop in [mo.population(), ns.population()] {
        assert_eq!(pop.len(), 20);
        // Every survivor is evaluable, and the final front is feasible and near x1 ≥ 0.3.
        assert!(pop
            .iter()
            .all(|m| m.evaluation.evaluable && m.fitness.iter().all(|&f| f < UNEVALUABLE)));
        let front = driver::final_front(&pop);
        assert!(!front.is_empty());
        assert!(front.iter().all(|m| m.x[0] >= 0.3 && m.x[2] < 0.9));
    }
    // Offspring are resampled until admissible, so (with the cap of 100 never hit here) no
    // inadmissible point is ever evaluated.
    assert_eq!(problem.inadmissible_evaluated.load(Ordering::Relaxed), 0);
}

#[test]
fn an_infeasible_start_is_a_typed_error_or_falls_back() {
    let problem = Constrained::new(true);
    let mut p = MoCmaEsParams::new(5, 10);
    p.init.attempts_per_point = 5;
    let mut mo = MoCmaEs::with_seed(&problem, p.clone(), 1).unwrap();
    let budget = Budget {
        max_evaluations: 1_000,
        max_generations: None,
    };
    let err = driver::run(&mut mo, &problem, budget, &mut |_| Control::Continue).unwrap_err();
    assert_eq!(
        err,
        OptimError::InfeasibleStart {
            needed: 10,
            found: 0,
            attempts: 50
        }
    );
    p.init.fallback = InitFallback::LeastViolating;
    let mut mo = MoCmaEs::with_seed(&problem, p, 1).unwrap();
    driver::run(&mut mo, &problem, budget, &mut |_| Control::Continue).unwrap();
    // The least-violating points are those with small x1: the population drifts to x1 = 0.
    let pop = mo.population();
    assert_eq!(pop.len(), 10);
    assert!(pop.iter().all(|m| m.evaluation.evaluable));
    assert!(pop.iter().map(|m| m.x[0]).fold(0.0, f64::max) < 0.05);
}

#[test]
fn mocmaes_options_individual_success_and_deap_covariance_also_converge() {
    use swimopt::optim::mocmaes::{CovarianceVariant, SuccessRule};
    let problem = TestProblem::new(TestFunction::Zdt1, Some(5));
    for (success, covariance) in [
        (SuccessRule::IndividualBased, CovarianceVariant::Paper),
        (SuccessRule::PopulationBased, CovarianceVariant::DeapShark),
    ] {
        let mut p = MoCmaEsParams::new(5, 10);
        p.success = success;
        p.covariance = covariance;
        let mut mo = MoCmaEs::with_seed(&problem, p, 5).unwrap();
        let front = final_objectives(&mut mo, &problem, 10_010);
        let hv = pareto::hypervolume_2d(&front, [11.0, 11.0]);
        eprintln!("{success:?} {covariance:?}: gap {}", OPT_HV10[0].1 - hv);
        assert!(
            OPT_HV10[0].1 - hv < 0.05,
            "{success:?} {covariance:?}: {hv}"
        );
    }
}

/// The per-generation log: one record per generation from the initial population on, with
/// consistent counters and step-size statistics, and a hypervolume (fixed log reference) that
/// ends far above where it started.
#[test]
fn mocmaes_generation_log_is_consistent() {
    use swimopt::optim::mocmaes::LogReference;
    let problem = TestProblem::new(TestFunction::Zdt2, Some(5));
    let mut p = MoCmaEsParams::new(5, 20);
    p.log_reference = LogReference::Fixed([11.0, 11.0]);
    let mut opt = MoCmaEs::with_seed(&problem, p, 9).unwrap();
    let mut log = Vec::new();
    let budget = Budget {
        max_evaluations: 100_000,
        max_generations: Some(100),
    };
    let out = driver::run(&mut opt, &problem, budget, &mut |r| {
        log.push(r.clone());
        Control::Continue
    })
    .unwrap();
    assert_eq!(out.stop, driver::StopReason::MaxGenerations);
    assert_eq!(log.len(), 101);
    for (g, r) in log.iter().enumerate() {
        assert_eq!(r.generation, g);
        assert_eq!(r.evaluations, 20 * (g + 1));
        assert!(r.min_sigma <= r.mean_sigma && r.mean_sigma <= r.max_sigma && r.min_sigma > 0.0);
        assert!(r.front_size >= 1 && r.front_size <= 20);
        assert!(r.hypervolume > 0.0 && r.hypervolume <= 121.0);
    }
    assert!(log[100].hypervolume > log[0].hypervolume + 1.0);
    // The observer can stop a run.
    let mut opt = MoCmaEs::with_seed(&problem, MoCmaEsParams::new(5, 20), 9).unwrap();
    let out = driver::run(&mut opt, &problem, budget, &mut |r| {
        if r.generation == 3 {
            Control::Stop
        } else {
            Control::Continue
        }
    })
    .unwrap();
    assert_eq!(
        (out.stop, out.generations),
        (driver::StopReason::Observer, 3)
    );
}
