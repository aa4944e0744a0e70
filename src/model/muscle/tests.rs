//! Tests of the muscle model: S.12/S.13 at known points, the kernels' rearranged forms and
//! fast exps against them, the block and AVX2 forms against the one-station and portable ones
//! bit for bit, and f32 against f64 within 1e-6.

use super::block::{block_results, first_maxima};
use super::dispatch::{sample_stations_kernel, use_avx2};
use super::double::{kernel, lane_max, mu_loop_kernel};
use super::reference::{
    phase_loop_kernel, sample, sample_station_reference, sampled_maximum, station_result,
};
use super::single::binary_scale;
#[cfg(target_arch = "x86_64")]
use super::single::first_maxima_single_avx2;
use super::*;

/// The Hill constants of the paper (F0 = 150 kPa, v_max = 5 /s, G = 4).
fn paper_hill() -> HillConstants {
    HillConstants {
        f0: 150e3,
        v_max: 5.0,
        g: 4.0,
    }
}

/// Uniform numbers in [0, 1) from a 64-bit linear congruential generator (tests only).
fn unit_random(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Asserts that two stations' outputs are the same to the bit, every field.
fn assert_same_bits(a: &StationMuscle, b: &StationMuscle, context: std::fmt::Arguments<'_>) {
    for (name, x, y) in [
        ("mu_max", a.mu_max, b.mu_max),
        ("p_musc", a.p_musc, b.p_musc),
        ("p_mech", a.p_mech, b.p_mech),
        ("vr_max", a.vr_max, b.vr_max),
        ("efficiency", a.efficiency, b.efficiency),
    ] {
        assert_eq!(
            x.to_bits(),
            y.to_bits(),
            "{name}: {x:e} vs {y:e}, {context}"
        );
    }
}

/// `stations` sampled with [`Precision::Single`] and with [`Precision::Double`].
fn single_and_double(
    stations: &[Station],
    hc: &HillConstants,
    table: &PhaseTable,
    scratch: &mut SampleScratch,
) -> (Vec<StationMuscle>, Vec<StationMuscle>) {
    let mut run = |precision| {
        let mut out = vec![StationMuscle::default(); stations.len()];
        sample_stations(stations, hc, table, precision, scratch, &mut out);
        out
    };
    (run(Precision::Single), run(Precision::Double))
}

#[test]
fn hill_curves_at_known_points() {
    let g = 4.0;
    assert_eq!(hill_force(0.0, g), 1.0);
    assert!(
        (hill_force(-1e-15, g) - 1.0).abs() < 1e-12,
        "continuous at v_r = 0"
    );
    assert!((hill_force(0.5, g) - 0.5 / 3.0).abs() < 1e-15);
    assert!(
        (hill_force(1.0, g) - 1e-12).abs() < 1e-24,
        "floored at v_r = 1"
    );
    assert!(
        (hill_force(-1.0, g) - 1.8).abs() < 1e-15,
        "lengthening plateau 1.8 F0"
    );
    // Lengthening: 1.8 − 0.8 (0.5)/(1 + 15.12) at v_r = −0.5.
    assert!((hill_force(-0.5, g) - (1.8 - 0.4 / 16.12)).abs() < 1e-15);
    assert!((hill_power(0.0) - 0.07).abs() < 1e-15);
    assert!((hill_power(-1e-15) - 0.07).abs() < 1e-12);
    assert!((hill_power(1.0) - (0.23 - 0.16 * (-8.0f64).exp())).abs() < 1e-15);
    assert!((hill_power(-1.0) - (0.12 + 0.06 * (-23.0f64).exp())).abs() < 1e-15);
}

#[test]
fn avx2_and_baseline_loops_give_identical_bits() {
    // The dispatched loops (AVX2 where available) against the same code compiled for the
    // baseline target: sums and maxima are in source order, so the bits must agree.
    let table = PhaseTable::new(64);
    let n = table.len();
    let mut uniform = unit_random(0x2012u64);
    let mut next = || uniform() * 4.0 - 2.0;
    for _ in 0..500 {
        let hc = paper_hill();
        let st = Station {
            moment: C64::new(next(), next()),
            curvature_rate: C64::new(next(), next()),
            half_width: 0.01 + 1.5 * next().abs(),
            muscle_area: 1e-4,
        };
        let k = kernel_coefficients(&st, &hc);
        let (mut mu_a, mut mu_b, mut p_b) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        phase_loop_kernel(&table.cos, &table.sin, k, &mut mu_b, &mut p_b);
        let full_max = lane_max(&mu_b);
        // The whole station sampling, dispatched against the baseline build.
        let mut scratch = SampleScratch::default();
        for precision in [Precision::Double, Precision::Single] {
            let mut out_a = [StationMuscle::default()];
            let mut out_b = [StationMuscle::default()];
            sample_stations(&[st], &hc, &table, precision, &mut scratch, &mut out_a);
            let mut columns = OwnedResults::new(1);
            let results = columns.results();
            sample_stations_kernel(&[st], &hc, &table, precision, &mut scratch, results);
            columns.write_to(&mut out_b);
            assert_same_bits(&out_a[0], &out_b[0], format_args!("{precision:?}"));
        }
        let c = mu_loop(&table.cos, &table.sin, k, &mut mu_a);
        let d = mu_loop_kernel(&table.cos, &table.sin, k, &mut mu_b);
        assert_eq!(c.to_bits(), d.to_bits());
        assert_eq!(
            c.to_bits(),
            full_max.to_bits(),
            "mu-only kernel = full kernel"
        );
    }
}

#[test]
fn block_sampling_equals_one_station_at_a_time() {
    // Stations in lanes (with a padded last block) against the per-station form, bit for
    // bit, for whole-period and half-period tables; in f32, each station alone (in a
    // padded block) against the same station among others.
    let hc = paper_hill();
    let mut uniform = unit_random(0x5eedu64);
    let mut next = || uniform() * 2.0 - 1.0;
    for nt in [64, 63, 8, 3] {
        let table = PhaseTable::new(nt);
        for count in [1, 3, 4, 5, 11, 127] {
            let stations: Vec<Station> = (0..count)
                .map(|_| Station {
                    moment: C64::new(next(), next()),
                    curvature_rate: C64::new(3.0 * next(), 3.0 * next()),
                    half_width: 0.5 + 0.45 * next(),
                    muscle_area: 1e-4 * (1.5 + next()),
                })
                .collect();
            let mut scratch = SampleScratch::default();
            let mut flat = vec![0.0; 2 * table.len()];
            for precision in [Precision::Double, Precision::Single] {
                let mut out = vec![StationMuscle::default(); count];
                sample_stations(&stations, &hc, &table, precision, &mut scratch, &mut out);
                for (st, o) in stations.iter().zip(&out) {
                    let r = match precision {
                        Precision::Double => sample_station_reference(st, &hc, &table, &mut flat),
                        Precision::Single => {
                            sample_station(st, &hc, &table, precision, &mut scratch)
                        }
                    };
                    let context = format_args!("{precision:?}, Nt = {nt}, {count} stations");
                    assert_same_bits(o, &r, context);
                }
            }
        }
    }
}

#[test]
fn lane_argmax_is_the_first_maximum() {
    let cases: [&[f64]; 6] = [
        &[],
        &[3.0],
        &[1.0, 5.0, 2.0, 5.0, 0.0],
        &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
        &[9.0, 1.0, 1.0, 1.0, 9.0, 9.0, 1.0, 1.0],
    ];
    for v in cases {
        let expected = v
            .iter()
            .position(|&x| x == v.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
            .unwrap_or(0);
        assert_eq!(lane_argmax(v).0, expected, "{v:?}");
    }
    // Against a plain scan: ties (the first wins), NaN (never chosen), −∞, every length.
    let scan = |v: &[f64]| {
        let (mut jm, mut best) = (0, f64::NEG_INFINITY);
        for (j, &val) in v.iter().enumerate() {
            if val > best {
                (best, jm) = (val, j);
            }
        }
        (jm, best)
    };
    let mut next = unit_random(0xfa57);
    for len in 0..40 {
        for _ in 0..200 {
            let v: Vec<f64> = (0..len)
                .map(|_| match (next() * 7.0) as u32 {
                    0 => f64::NAN,
                    1 => f64::NEG_INFINITY,
                    k => k as f64,
                })
                .collect();
            let (j, best) = lane_argmax(&v);
            let (js, bs) = scan(&v);
            assert_eq!((j, best.to_bits()), (js, bs.to_bits()), "{v:?}");
        }
    }
}

#[test]
fn binary_scale_is_the_clamped_power_of_two_below_the_amplitude() {
    // From the biased exponent e of max(|a|, |b|), clamped to [1, 2045], 1023 for zero.
    let reference = |a: f64, b: f64| {
        let magnitude = a.abs().max(b.abs());
        let e = ((magnitude.to_bits() >> 52) & 0x7ff).clamp(1, 2045);
        let e = if magnitude == 0.0 { 1023 } else { e };
        (f64::from_bits((2046 - e) << 52), f64::from_bits(e << 52))
    };
    let special = [
        0.0,
        -0.0,
        5e-324,
        1e-310,
        f64::MIN_POSITIVE,
        1.0,
        1.5,
        2.0 - f64::EPSILON,
        2.0,
        1e300,
        f64::MAX,
        f64::INFINITY,
        f64::NAN,
    ];
    let mut next = unit_random(0xb175);
    let random = (0..2000).map(|_| {
        let sign = if next() < 0.5 { -1.0 } else { 1.0 };
        sign * (next() * 1400.0 - 700.0).exp2()
    });
    let values: Vec<f64> = special
        .iter()
        .flat_map(|&x| [x, -x])
        .chain(random)
        .collect();
    for (i, &a) in values.iter().enumerate() {
        for &b in values[i % 7..].iter().step_by(97).chain(&special) {
            let (scale, unscale) = binary_scale(a, b);
            let (rs, ru) = reference(a, b);
            assert_eq!(
                (scale.to_bits(), unscale.to_bits()),
                (rs.to_bits(), ru.to_bits())
            );
            assert_eq!(scale * unscale, 1.0, "{a:e} {b:e}");
            let magnitude = a.abs().max(b.abs());
            if magnitude >= f64::MIN_POSITIVE && magnitude < 2f64.powi(1023) {
                let scaled = magnitude * scale;
                assert!((1.0..2.0).contains(&scaled), "{a:e} {b:e}: {scaled}");
            }
        }
    }
}

#[test]
fn first_maxima_of_f32_rows_agree_with_the_intrinsics_form() {
    // Rows of 8 lanes with few distinct values (ties), NaN and −∞, 0 … 40 rows: the AVX2
    // form must pick each lane's first maximum exactly as the generic one does.
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        let mut next = unit_random(0x5eed);
        for rows in 0..41 {
            for _ in 0..100 {
                let v: Vec<f32> = (0..rows * SINGLE_BLOCK)
                    .map(|_| match (next() * 6.0) as u32 {
                        0 => f32::NAN,
                        1 => f32::NEG_INFINITY,
                        k => k as f32,
                    })
                    .collect();
                let generic = first_maxima::<f32, u32, SINGLE_BLOCK>(&v, f32::NEG_INFINITY);
                // SAFETY: the CPU supports AVX2 (checked above).
                let fast = unsafe { first_maxima_single_avx2(&v) };
                assert_eq!(generic, fast, "{v:?}");
            }
        }
    }
}

#[test]
fn block_results_equal_the_scalar_forms() {
    // Random stations (some without motion, so without kink) and random samples, the
    // maximum at every phase in turn (both ends of the wrap included), in blocks of 8 and
    // 4 with a padded short block: the lanes' results against the per-station forms, bit
    // for bit.
    let hc = paper_hill();
    let mut next = unit_random(0xb10c_u64);
    fn check<const B: usize>(
        stations: &[Station],
        hc: &HillConstants,
        table: &PhaseTable,
        samples: &[f64],
        first: usize,
        power_sum: [f64; B],
    ) {
        let n = table.len();
        let mut columns = StationColumns::default();
        columns.fill(stations, hc);
        let best_k: [usize; B] = std::array::from_fn(|l| (first + 5 * l) % n);
        let sample = |k: usize, l: usize| samples[k * B + l];
        let mut results = OwnedResults::new(stations.len());
        let block = columns.block::<B>(0);
        block_results(
            &block,
            hc,
            table,
            best_k,
            power_sum,
            sample,
            results.results(),
        );
        let mut out = vec![StationMuscle::default(); stations.len()];
        results.write_to(&mut out);
        for (l, (st, o)) in stations.iter().zip(&out).enumerate() {
            let mu_max = sampled_maximum(st, table, best_k[l], |k| sample(k, l));
            let r = station_result(st, hc, mu_max, power_sum[l], n);
            assert_same_bits(o, &r, format_args!("Nt = {}, lane {l}", table.n_full));
        }
    }
    let mut parabolas = 0;
    for nt in [64, 63, 8, 3, 2] {
        let table = PhaseTable::new(nt);
        let n = table.len();
        for count in [8, 5, 4, 3] {
            let stations: Vec<Station> = (0..count)
                .map(|j| Station {
                    moment: C64::new(next() - 0.5, next() - 0.5),
                    curvature_rate: if j == 2 {
                        C64::default()
                    } else {
                        C64::new(6.0 * next() - 3.0, 6.0 * next() - 3.0)
                    },
                    half_width: 0.05 + 0.4 * next(),
                    muscle_area: 1e-4 * (0.5 + next()),
                })
                .collect();
            let samples: Vec<f64> = (0..8 * n).map(|_| next()).collect();
            for first in 0..n {
                let power_sum: [f64; 8] = std::array::from_fn(|_| next());
                if count <= 4 {
                    let four = power_sum[..4].try_into().unwrap();
                    check::<4>(&stations, &hc, &table, &samples, first, four);
                }
                check::<8>(&stations, &hc, &table, &samples, first, power_sum);
                let st = &stations[0];
                let k = first % n;
                let with_vertex = sampled_maximum(st, &table, k, |k| samples[k * 8]);
                if with_vertex > samples[k * 8].max(kink_moment(st)) {
                    parabolas += 1;
                }
            }
        }
    }
    // The vertex branch is exercised, not only the samples and kinks.
    assert!(parabolas > 20, "{parabolas} maxima from the parabola");
}

#[test]
fn half_period_sampling_equals_full_period() {
    let st = Station {
        moment: C64::new(0.3, -1.1),
        curvature_rate: C64::new(-2.0, 0.7),
        half_width: 0.05,
        muscle_area: 1e-4,
    };
    let hc = paper_hill();
    let mut scratch = SampleScratch::default();
    let half = sample_station(
        &st,
        &hc,
        &PhaseTable::new(64),
        Precision::Double,
        &mut scratch,
    );
    // Full period by brute force.
    let mut p = 0.0;
    for k in 0..64 {
        let phi = 2.0 * PI * k as f64 / 64.0;
        p += sample(&st, &hc, phi.cos(), phi.sin()).1;
    }
    let p = p / 64.0 * hc.v_max / st.half_width;
    assert!((half.p_musc - p).abs() < 1e-13 * p);
    // The rational form of the kernel and the fast exp agree with S.12/S.13 as written.
    for i in -2000..=2000 {
        let v = i as f64 / 1000.0;
        let (a, b) = kernel(1.0, v, 4.0);
        let f = hill_force(v, 4.0);
        assert!((a - 1.0 / f).abs() <= 1e-14 * a, "v = {v}");
        assert!((b - hill_power(v) / f).abs() <= 1e-14 * b, "v = {v}");
    }
    // 2^y to about an ulp (measured: 2.2e-16) on [−1000, 0]. e^x as the kernel takes it,
    // 2^{x log₂e}, adds the roundings of log₂e and of the product: |x|·ε relative, the
    // size of the error the argument carries already (x is computed from M and ∂t h'').
    for i in 0..=1_000_000 {
        let y = -(i as f64) / 1000.0;
        let rel = (exp2_nonpositive(y) - y.exp2()).abs() / y.exp2();
        assert!(rel <= 3e-16, "2^{y}: {rel:e}");
        let x = -(i as f64) / 10000.0;
        let rel = (exp2_nonpositive(x * std::f64::consts::LOG2_E) - x.exp()).abs() / x.exp();
        assert!(rel <= 3e-16 + x.abs() * f64::EPSILON, "e^{x}: {rel:e}");
    }
    let dense = station_mu_max_dense(&st, &hc, &PhaseTable::new(400_000), &mut vec![0.0; 200_000]);
    assert!(
        (half.mu_max - dense).abs() < 2e-4 * dense,
        "{} vs {}",
        half.mu_max,
        dense
    );
}

#[test]
fn single_precision_exp_is_within_two_f32_ulps() {
    // 2^y in f32 against the f64 exp2, on [−126, 0] (below, the clamp's 2^−126 ≈ 1e-38).
    let mut worst = 0.0f64;
    for i in 0..=1_260_000 {
        let y = -(i as f64) / 10_000.0;
        // Against 2^y at the f32 argument the function is given (y rounded to f32).
        let exact = (y as f32 as f64).exp2();
        let rel = (exp2_nonpositive_single(y as f32) as f64 - exact).abs() / exact;
        worst = worst.max(rel);
    }
    assert!(worst <= 2.0 * f32::EPSILON as f64, "worst {worst:e}");
}

#[test]
fn single_precision_sampling_is_within_1e6_of_double() {
    // Random stations with max|v_r| up to the limit and moments from 1e-9 to 1e9 N m: f32
    // against f64 for max|μ| and P_musc. Beyond the limit f64 is used: identical bits.
    let hc = paper_hill();
    let table = PhaseTable::new(64);
    let mut next = unit_random(0xf32u64);
    let mut scratch = SampleScratch::default();
    let (mut worst_mu, mut worst_p) = (0.0f64, 0.0f64);
    for _ in 0..200 {
        let stations: Vec<Station> = (0..127)
            .map(|_| {
                let size = 10f64.powf(18.0 * next() - 9.0);
                let vr = SINGLE_VELOCITY_LIMIT * next();
                let turn = 2.0 * PI * next();
                let half_width = 0.01 + next();
                let rate = vr * hc.v_max / half_width;
                Station {
                    moment: C64::new(next() - 0.5, next() - 0.5) * size,
                    curvature_rate: C64::new(rate * turn.cos(), rate * turn.sin()),
                    half_width,
                    muscle_area: 1e-4,
                }
            })
            .collect();
        let (single, double) = single_and_double(&stations, &hc, &table, &mut scratch);
        for (a, b) in single.iter().zip(&double) {
            worst_mu = worst_mu.max((a.mu_max - b.mu_max).abs() / b.mu_max);
            worst_p = worst_p.max((a.p_musc - b.p_musc).abs() / b.p_musc);
            assert_eq!(a.p_mech.to_bits(), b.p_mech.to_bits());
            assert_eq!(a.vr_max.to_bits(), b.vr_max.to_bits());
        }
    }
    eprintln!("f32 against f64 sampling: worst mu_max {worst_mu:.2e}, P_musc {worst_p:.2e}");
    assert!(
        worst_mu <= 1e-6 && worst_p <= 1e-6,
        "mu {worst_mu:e}, P {worst_p:e}"
    );
    // A station past the limit: the whole call is sampled in f64.
    let mut fast = Station {
        moment: C64::new(1.0, 0.5),
        curvature_rate: C64::new(0.0, 0.0),
        half_width: 0.5,
        muscle_area: 1e-4,
    };
    fast.curvature_rate.re = 1.01 * SINGLE_VELOCITY_LIMIT * hc.v_max / fast.half_width;
    let slow = Station {
        curvature_rate: C64::new(0.3, -0.2),
        ..fast
    };
    let (single, double) = single_and_double(&[slow, fast], &hc, &table, &mut scratch);
    for (a, b) in single.iter().zip(&double) {
        assert_same_bits(a, b, format_args!("past the limit"));
    }
}
