//! Physics tests of the swimmer model (issue 2): analytic identities, conservation laws,
//! invariances, convergence, root finding and golden values, each with an explicit tolerance.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swimopt::model::constants::{CorrectionConstants, RootChoice};
use swimopt::model::motion::{basis_motion, MotionSettings};
use swimopt::model::muscle::{maximum_local_efficiency, SINGLE_VELOCITY_LIMIT};
use swimopt::model::{EvalError, Model, ModelConstants, Outputs, OUTPUT_NAMES};
use swimopt::swimmer_problem::SwimmerBounds;

/// A random draw from the C19 box (log10 Re uniform) and a log-uniform mass in 1e-3 … 1e6 kg.
fn random_swimmer(rng: &mut ChaCha8Rng) -> (f64, [f64; 9]) {
    let m = 10f64.powf(rng.random_range(-3.0..6.0));
    (m, SwimmerBounds::default().sample_variables(rng))
}

/// `count` evaluable swimmers with a fixed seed that satisfy the shape and motion integrity
/// conditions S.10 (r > 0, d ≥ d0): every swimmer the optimisers evaluate (ESM 1.3), feasible
/// for (7) or not. (A body with d < 0 somewhere has a negative I and A and is not a body.)
fn evaluable_swimmers(model: &Model, seed: u64, count: usize) -> Vec<(f64, [f64; 9], Outputs)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let (m, xi) = random_swimmer(&mut rng);
        let (viol_r, viol_d) = model.integrity_violations(&xi);
        if viol_r >= 0.0 || viol_d > 0.0 {
            continue;
        }
        if let Ok(o) = model.evaluate(m, &xi) {
            out.push((m, xi, o));
        }
    }
    out
}

const TYPICAL: (f64, [f64; 9]) = (1.0, [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0.0, 0.0, 0.0]);

#[test]
fn mass_is_conserved_and_the_body_closes() {
    let model = Model::paper();
    for (m, _, o) in evaluable_swimmers(&model, 1, 200) {
        let rel = (model.constants.rho * o.volume - m).abs() / m;
        assert!(rel < 1e-12, "ρV = m fails by {rel:e}");
    }
}

#[test]
fn corrected_motion_has_free_ends_and_converges_spectrally() {
    let settings = |order| MotionSettings {
        order,
        wavelength: 1.0,
        alpha: 35.0,
        correct: true,
        constants: CorrectionConstants::Mid,
    };
    let grid: Vec<f64> = (0..=2000).map(|i| i as f64 / 2000.0).collect();
    for n in 0..3 {
        let fine = basis_motion(n, &settings(50));
        let coarse = basis_motion(n, &settings(40));
        let max_of = |b: &swimopt::model::motion::BasisMotion, d: usize| {
            grid.iter()
                .map(|&s| b.eval(d, s).norm())
                .fold(0.0, f64::max)
        };
        let curvature_scale = max_of(&fine, 2);
        for &s in &[0.0, 1.0] {
            assert!(fine.eval(2, s).norm() / curvature_scale < 1e-8);
            assert!(fine.eval(3, s).norm() / curvature_scale < 1e-8);
        }
        // ESM Fig. S4: max of ĥ and its derivatives change by < 1e-6 between N = 40 and 50.
        for d in 0..=3 {
            let (a, b) = (max_of(&fine, d), max_of(&coarse, d));
            assert!(
                (a - b).abs() / a < 1e-6,
                "basis {n}, derivative {d}: {:e}",
                (a - b).abs() / a
            );
        }
    }
    // Through the evaluation: the residual reported after the correction.
    let model = Model::paper();
    for (_, _, o) in evaluable_swimmers(&model, 2, 100) {
        assert!(o.bc_residual < 1e-8, "bc residual {:e}", o.bc_residual);
    }
}

#[test]
fn recoil_moment_balance_and_energy_close_to_round_off() {
    let model = Model::paper();
    for (m, xi, o) in evaluable_swimmers(&model, 3, 300) {
        // M(L) = M'(L) = 0 hold iff the recoil satisfies the force and moment balance (2) (C10).
        for (what, residual) in [
            ("M(L)", o.moment_end_residual),
            ("M'(L)", o.shear_end_residual),
            ("recoil (2)", o.recoil_residual),
        ] {
            assert!(residual < 1e-10, "{what} {residual:e} for {m} {xi:?}");
        }
        // mean ∫M ∂t h'' dx = P_hydro + P_visc.
        assert!(
            o.energy_balance_residual < 1e-10,
            "energy {:e} for {m} {xi:?}: P_mech {} P_hydro {} P_visc {}",
            o.energy_balance_residual,
            o.mechanical_power,
            o.hydro_power,
            o.viscous_power
        );
        // Thrust = drag at the chosen root.
        assert!(
            o.thrust_drag_residual < 1e-10,
            "F_T − F_D {:e}",
            o.thrust_drag_residual
        );
    }
}

#[test]
fn adding_a_rigid_motion_changes_nothing_but_the_imposed_amplitude() {
    // The recoil y0 + xφ absorbs any a + b·x added to the imposed motion (C12 item 5).
    let base = Model::paper();
    let mut shifted = base.clone();
    let (a, b) = ([0.37, -0.2, 0.11], [-0.5, 0.8, 0.05]);
    for n in 0..3 {
        for j in 0..shifted.grid.sigma.len() {
            let s = shifted.grid.s[j];
            shifted.motion.value[n][j] +=
                nalgebra::Complex::new(a[n] + b[n] * s, 0.3 * a[n] - b[n] * s);
            shifted.motion.slope[n][j] += nalgebra::Complex::new(b[n], -b[n]);
        }
    }
    let nose = Model::new(ModelConstants {
        correction_constants: CorrectionConstants::Nose,
        ..ModelConstants::default()
    })
    .unwrap();
    // The recoil amplitudes themselves absorb the added motion; the total motion does not change.
    let skip = [
        "hT_imposed_over_L",
        "recoil_y0_over_L",
        "recoil_phi",
        "bc_residual_after_correction",
        "M_end_residual",
        "dMdx_end_residual",
        "energy_balance_residual",
        "thrust_drag_residual",
        "recoil_residual",
    ];
    // Away from v_r → 1, where F_fib → 0 and |μ| amplifies round-off without bound (C8).
    let swimmers = evaluable_swimmers(&base, 4, 400);
    let well_conditioned: Vec<_> = swimmers
        .iter()
        .filter(|s| s.2.vr_max < 0.9)
        .take(100)
        .collect();
    assert!(well_conditioned.len() >= 50);
    for &&(m, xi, o) in &well_conditioned {
        for other in [&shifted, &nose] {
            let p = other.evaluate(m, &xi).expect("still evaluable");
            // max|μ| at the last stations before the tail is the ratio of two quantities that
            // vanish there (M ~ (L − x)², b A ~ (L − x)²), so it inherits a relative round-off
            // of ~ε/(1 − s)² ≈ 2.5e-9 at the last node (s ≈ 1 − 3e-4), allowed 8-fold; elsewhere
            // 1e-10 holds.
            let (_, fields) = base.evaluate_with_fields(m, &xi).unwrap();
            let n = fields.mu_max.len();
            let at = (0..n)
                .max_by(|&a, &b| fields.mu_max[a].total_cmp(&fields.mu_max[b]))
                .unwrap();
            let tail_gap = 1.0 - fields.x_over_l[n - 1];
            let mu_tol = if at + 3 >= n {
                1e-10f64.max(8.0 * f64::EPSILON / (tail_gap * tail_gap))
            } else {
                1e-10
            };
            for ((name, x), y) in OUTPUT_NAMES.iter().zip(o.values()).zip(p.values()) {
                if skip.contains(name) {
                    continue;
                }
                let mu_like = matches!(*name, "mu_max" | "viol_mu")
                    || (*name == "viol_max" && o.viol_max == o.viol_mu);
                let tol = if mu_like { mu_tol } else { 1e-10 };
                let scale = x.abs().max(1e-300);
                assert!(
                    (x - y).abs() <= tol * scale + 1e-13,
                    "{name}: {x} vs {y} for {m} {xi:?}"
                );
            }
        }
    }
}

#[test]
fn every_real_root_is_found_and_the_smallest_admissible_is_chosen() {
    let model = Model::paper();
    let largest = Model::new(ModelConstants {
        root_choice: RootChoice::LargestAdmissible,
        ..ModelConstants::default()
    })
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut several, mut checked) = (0, 0);
    while checked < 400 {
        let (m, xi) = random_swimmer(&mut rng);
        let Ok(o) = model.evaluate(m, &xi) else {
            continue;
        };
        checked += 1;
        // Brute-force sign scan of the net force over σ̃ ∈ (0, 4 σ̃_chosen] on a fine log grid.
        let probe = hydro_net_force_probe(&model, m, &xi);
        let top = 4.0 * o.reduced_frequency;
        let mut crossings = 0;
        let n = 20_000;
        let mut prev = probe(1e-3 * top);
        for i in 1..=n {
            let s = 1e-3 * top * (1000f64).powf(i as f64 / n as f64);
            let v = probe(s);
            if (v > 0.0) != (prev > 0.0) {
                crossings += 1;
            }
            prev = v;
        }
        assert!(
            crossings <= o.n_roots as usize,
            "scan found {crossings} crossings, roots {}",
            o.n_roots
        );
        if o.n_admissible_roots >= 2 {
            several += 1;
            let l = largest.evaluate(m, &xi).unwrap();
            assert!(o.reduced_frequency < l.reduced_frequency);
        }
        assert!(o.slip_ratio < 1.0, "the chosen root has U < c");
    }
    // Not every seed draws a swimmer with several admissible roots (MODEL.md: none seen), so
    // this only records what was seen.
    eprintln!("swimmers with several admissible roots: {several} of {checked}");
}

/// The net force (F_T − F_D)/(ρU²L²) as a direct function of σ̃, rebuilt from the public
/// hydro API through a model evaluation at a fixed Re (used for the sign scan).
fn hydro_net_force_probe(model: &Model, m: f64, xi: &[f64; 9]) -> impl Fn(f64) -> f64 {
    let steady = model.steady_swimming(m, xi).expect("evaluable");
    move |s| steady.net_force(s)
}

#[test]
fn a_swimmer_without_admissible_root_is_a_typed_error() {
    let model = Model::paper();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut seen = 0;
    for _ in 0..2000 {
        let (m, xi) = random_swimmer(&mut rng);
        if let Err(e) = model.evaluate(m, &xi) {
            assert!(
                matches!(
                    e,
                    EvalError::NoAdmissibleRoot { .. } | EvalError::DegenerateShape(_)
                ),
                "{e}"
            );
            seen += 1;
        }
    }
    assert!(
        seen > 0,
        "the wide box always contains swimmers that cannot swim"
    );
    assert!(matches!(
        model.evaluate(-1.0, &TYPICAL.1),
        Err(EvalError::InvalidInput { .. })
    ));
    assert!(matches!(
        model.evaluate(1.0, &[f64::NAN; 9]),
        Err(EvalError::InvalidInput { .. })
    ));
}

#[test]
fn maximum_local_muscle_efficiency() {
    // Sinusoidal moment and contraction velocity in phase, k = max|v_r| ≈ 0.269: 44.51 %. The
    // ESM quotes 44.6 % (section 3.3); the instantaneous maximum v_r F_fib/P_fib is 45.09 %.
    let (eta, k, delta) = maximum_local_efficiency(4.0);
    assert!((eta - 0.44510).abs() < 5e-5, "{eta}");
    assert!(
        (eta - 0.446).abs() < 0.002,
        "within 0.2 points of the ESM's 44.6 %"
    );
    assert!(
        (k - 0.269).abs() < 0.005 && delta.abs() < 0.01,
        "{k} {delta}"
    );
    // No evaluated swimmer beats it locally.
    let model = Model::paper();
    for (_, _, o) in evaluable_swimmers(&model, 7, 200) {
        if o.feasible {
            assert!(o.eta_local_max <= eta + 1e-3, "{}", o.eta_local_max);
        }
    }
}

#[test]
fn golden_values() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/model.json"
    ))
    .unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let model = Model::paper();
    let cases = doc["cases"].as_array().unwrap();
    assert!(cases.len() >= 10);
    for case in cases {
        let m = case["m"].as_f64().unwrap();
        let xi: Vec<f64> = case["xi"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let o = model.evaluate(m, &xi).unwrap();
        for (name, v) in OUTPUT_NAMES.iter().zip(o.values()) {
            let Some(g) = case["outputs"][*name].as_f64() else {
                panic!("golden file lacks {name}");
            };
            // Residuals are round-off: compare them to an absolute 1e-12; everything else to
            // 1e-9 relative (a model change moves them by far more; a refactor that reorders
            // sums moves them by ~1e-14).
            let tol = if name.ends_with("residual") || *name == "bc_residual_after_correction" {
                1e-12
            } else {
                1e-9 * g.abs().max(1e-300)
            };
            assert!((v - g).abs() <= tol, "m = {m}: {name} = {v}, golden {g}");
        }
        assert_eq!(
            o.n_roots as u64,
            case["outputs"]["n_roots"].as_u64().unwrap()
        );
        assert_eq!(o.feasible, case["outputs"]["feasible"].as_bool().unwrap());
    }
}

#[test]
fn chosen_roots_are_stable_speeds() {
    // C14 (ii): at fixed ω an upward crossing is stable when σ̃F_T'/F_T exceeds 1/2 (laminar)
    // or 1/5 (turbulent).
    let model = Model::paper();
    for (m, xi, o) in evaluable_swimmers(&model, 8, 300) {
        assert!(o.stable, "log-slope {} for {m} {xi:?}", o.thrust_log_slope);
    }
}

/// The swimmers of `tests/golden/optimised.json` (front members of a paper run).
fn optimised_swimmers() -> Vec<(f64, Vec<f64>)> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/optimised.json"
    ))
    .unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let xi = c["xi"].as_array().unwrap();
            (
                c["m"].as_f64().unwrap(),
                xi.iter().map(|v| v.as_f64().unwrap()).collect(),
            )
        })
        .collect()
}

/// The outputs that depend on the muscle's phase samples through P_musc (C15, C16): `evaluate`
/// takes those samples in f32 (`muscle::Precision::Single`), `evaluate_reference` in f64.
/// (mu_max, viol_mu and viol_max depend on the samples too, and on the refinement's search.)
const FROM_MUSCLE_POWER: [&str; 10] = [
    "P_musc",
    "P_tot",
    "COT",
    "COT_norm",
    "C_P_T",
    "C_P_tot",
    "eta_muscle",
    "eta_local_max",
    "eta_hydro_over_musc",
    "eta_thrust_over_musc",
];

/// Issue 2 allows a cheaper muscle sampling than C15's only where mu_max and P_musc stay within
/// 1e-4 relative of C15's. `evaluate` (f32 phase samples, 10 of the 21 refinement points)
/// against `evaluate_reference` (C15 as written, in f64) on 200 optimised swimmers (where
/// |μ| = 1 at several places) and 300 random evaluable ones. What follows from P_musc must
/// agree to 1e-6 (the f32 samples' bound, `muscle::Precision::Single`), every other output to
/// round-off (only the muscle sampling differs).
#[test]
fn fast_muscle_sampling_matches_c15() {
    let model = Model::paper();
    let mut cases: Vec<(f64, Vec<f64>)> = optimised_swimmers();
    assert_eq!(cases.len(), 200);
    // Random ones where the Hill model holds (max|v_r| ≤ 1: beyond, F_fib is floored at
    // 1e-12 F0 (C8) and |μ| ~ 1e12 is a violation measure, not a muscle activity).
    cases.extend(
        evaluable_swimmers(&model, 15, 3000)
            .into_iter()
            .filter(|(_, _, o)| o.vr_max <= 1.0)
            .take(300)
            .map(|(m, xi, _)| (m, xi.to_vec())),
    );
    assert_eq!(cases.len(), 500);
    let (mut worst_mu, mut worst_p, mut identical) = (0.0f64, 0.0f64, 0);
    for (m, xi) in &cases {
        let fast = model.evaluate(*m, xi).unwrap();
        let reference = model.evaluate_reference(*m, xi).unwrap();
        let d_mu = (fast.mu_max - reference.mu_max).abs() / reference.mu_max;
        let d_p = (fast.muscle_power - reference.muscle_power).abs() / reference.muscle_power;
        assert!(
            d_mu <= 1e-4,
            "m = {m}, xi = {xi:?}: mu_max {} vs C15 {}",
            fast.mu_max,
            reference.mu_max
        );
        assert!(
            d_p <= 1e-4,
            "m = {m}, xi = {xi:?}: P_musc {} vs C15 {}",
            fast.muscle_power,
            reference.muscle_power
        );
        worst_mu = worst_mu.max(d_mu);
        worst_p = worst_p.max(d_p);
        identical += usize::from(fast.mu_max == reference.mu_max);
        for ((name, a), b) in OUTPUT_NAMES
            .iter()
            .zip(fast.values())
            .zip(reference.values())
        {
            let tol = if FROM_MUSCLE_POWER.contains(name) {
                1e-6
            } else if ["mu_max", "viol_mu", "viol_max"].contains(name) {
                continue;
            } else {
                1e-12
            };
            assert!(
                (a - b).abs() <= tol * b.abs().max(1e-300),
                "{name}: {a} vs {b}"
            );
        }
    }
    eprintln!(
        "fast muscle sampling vs C15 over {} swimmers: worst mu_max {worst_mu:.2e}, worst P_musc {worst_p:.2e}, mu_max bit-identical in {identical}",
        cases.len()
    );
}

/// The f32 muscle samples are the default where they apply: every optimised swimmer (front
/// members of a paper run) has max|v_r| below the f32 limit, and its P_musc is not the f64
/// reference's bits (so the fast path ran), yet within 1e-6 of it.
#[test]
fn optimised_swimmers_are_sampled_in_single_precision() {
    let model = Model::paper();
    let mut differ = 0;
    for (m, xi) in optimised_swimmers() {
        let fast = model.evaluate(m, &xi).unwrap();
        let reference = model.evaluate_reference(m, &xi).unwrap();
        assert!(
            fast.vr_max <= SINGLE_VELOCITY_LIMIT,
            "m = {m}: max|v_r| = {}",
            fast.vr_max
        );
        let d = (fast.muscle_power - reference.muscle_power).abs() / reference.muscle_power;
        assert!(d <= 1e-6, "m = {m}: P_musc off by {d:e}");
        differ += usize::from(fast.muscle_power != reference.muscle_power);
    }
    eprintln!("P_musc differs from the f64 bits for {differ} of 200 optimised swimmers");
    assert!(
        differ >= 190,
        "only {differ} of 200 differ from the f64 bits"
    );
}

/// The AVX2 build of the evaluation (used where the CPU has it) and the baseline build give the
/// same bits for every output (no fused multiply–adds, sums in source order), so a study is
/// bit-identical across machines.
#[test]
fn vector_and_baseline_builds_agree_bit_for_bit() {
    let fast = Model::paper();
    let mut baseline = Model::paper();
    baseline.vector_build = false;
    let mut cases = optimised_swimmers();
    cases.extend(
        evaluable_swimmers(&fast, 21, 200)
            .into_iter()
            .map(|(m, xi, _)| (m, xi.to_vec())),
    );
    for (m, xi) in &cases {
        let a = fast.evaluate(*m, xi).unwrap();
        let b = baseline.evaluate(*m, xi).unwrap();
        for ((name, x), y) in OUTPUT_NAMES.iter().zip(a.values()).zip(b.values()) {
            assert_eq!(x.to_bits(), y.to_bits(), "m = {m}: {name} {x} vs {y}");
        }
    }
}

/// An evaluation reuses the buffers of earlier ones (`Model` keeps them): the same bits as
/// with fresh buffers, whatever was evaluated before, including evaluations that stopped
/// part-way (no admissible root, invalid input).
#[test]
fn reused_buffers_give_the_bits_of_fresh_ones() {
    let shared = Model::paper();
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let mut compared = 0;
    while compared < 150 {
        let (m, xi) = random_swimmer(&mut rng);
        // A fresh model (a clone starts with no buffers) for the reference.
        let fresh = shared.clone().evaluate(m, &xi);
        let reused = shared.evaluate(m, &xi);
        match (fresh, reused) {
            (Ok(a), Ok(b)) => {
                for ((name, x), y) in OUTPUT_NAMES.iter().zip(a.values()).zip(b.values()) {
                    assert_eq!(x.to_bits(), y.to_bits(), "m = {m}: {name} {x} vs {y}");
                }
                compared += 1;
            }
            (a, b) => assert_eq!(a.err(), b.err(), "m = {m}, xi = {xi:?}"),
        }
        // Leave the buffers as an invalid input and a half-finished evaluation left them.
        let _ = shared.evaluate(-1.0, &xi);
        let _ = shared.evaluate(m, &[1e-3, 0.1, 0.3, 0.4, 0.1, 0.1, 0.0, 0.0, 0.0]);
    }
}
