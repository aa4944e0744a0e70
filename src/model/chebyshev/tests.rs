//! Unit tests of the Chebyshev machinery: quadrature and integration exactness, the FFT
//! transforms against the dense ones, coefficient calculus, barycentric interpolation (both
//! builds of the pair form).

#[cfg(target_arch = "x86_64")]
use super::barycentric::barycentric_sums_avx2;
use super::barycentric::barycentric_sums_portable;
use super::*;

#[test]
fn clenshaw_curtis_is_exact_for_polynomials_up_to_k() {
    let k = 16;
    let y = lobatto_unit(k);
    let w = clenshaw_curtis_unit(k);
    for p in 0..=k {
        let q: f64 = y.iter().zip(&w).map(|(&y, &w)| w * y.powi(p as i32)).sum();
        assert!(
            (q - 1.0 / (p as f64 + 1.0)).abs() < 1e-14,
            "degree {p}: {q}"
        );
    }
}

#[test]
fn cumulative_integration_is_exact() {
    let k = 20;
    let y = lobatto_unit(k);
    let q = cumulative_integration_matrix(k);
    let f: Vec<f64> = y
        .iter()
        .map(|&y| 3.0 * y * y - 2.0 * y.powi(7) + 1.0)
        .collect();
    for (j, &yj) in y.iter().enumerate() {
        let num: f64 = q[j].iter().zip(&f).map(|(a, b)| a * b).sum();
        let exact = yj.powi(3) - 0.25 * yj.powi(8) + yj;
        assert!((num - exact).abs() < 1e-14);
    }
}

#[test]
fn fft_transforms_match_the_dense_ones() {
    let k = 24;
    let t = ChebyshevTransform::new(k);
    let y = lobatto_unit(k);
    let f: Vec<Complex<f64>> = y
        .iter()
        .map(|&y| Complex::new((3.0 * y).sin(), y * y - 0.2))
        .collect();
    let mut buf = Vec::new();
    let transform = |f: &[Complex<f64>], buf: &mut Vec<Complex<f64>>| {
        let mut out = Vec::new();
        t.coefficients(f, buf, &mut out);
        out
    };
    let values = |c: &[Complex<f64>], buf: &mut Vec<Complex<f64>>| {
        let mut out = Vec::new();
        t.values(c, buf, &mut out);
        out
    };
    let c = transform(&f, &mut buf);
    let dense = interpolate_coefficients(&f);
    for (a, b) in c.iter().zip(&dense) {
        assert!((a - b).norm() < 1e-14);
    }
    let back = values(&c, &mut buf);
    for (a, b) in back.iter().zip(&f) {
        assert!((a - b).norm() < 1e-14);
    }
    // Folding: a series of degree K+2 evaluated at the nodes.
    let mut high = vec![Complex::default(); k + 3];
    high[k + 2] = Complex::new(1.0, 0.0);
    let vals = values(&high, &mut buf);
    for (j, &yj) in y.iter().enumerate() {
        assert!((vals[j].re - chebyshev_t(k + 2, 2.0 * yj - 1.0)).abs() < 1e-12);
    }
    // Cumulative integral of 2y·g against the dense matrix.
    let grid = BodyGrid::new(k);
    let mut dense_out = vec![Complex::default(); k + 1];
    grid.cumulative_into(&f, &mut dense_out);
    let w: Vec<Complex<f64>> = f.iter().zip(&y).map(|(v, &yy)| v * (2.0 * yy)).collect();
    let cw = transform(&w, &mut buf);
    let integ = values(&integral_from_start(&cw), &mut buf);
    for (a, b) in integ.iter().zip(&dense_out) {
        assert!((a - b).norm() < 1e-14);
    }
    let x2: Vec<Complex<f64>> = times_u_plus_one(&[Complex::new(1.0, 0.0)]);
    assert!((x2[0].re - 1.0).abs() < 1e-15 && (x2[1].re - 1.0).abs() < 1e-15);
}

#[test]
fn times_u_plus_one_matches_the_term_by_term_product() {
    let all: Vec<Complex<f64>> = (0..9)
        .map(|n| Complex::new((n as f64 * 0.7).sin(), -0.1 * n as f64))
        .collect();
    for len in 0..=all.len() {
        let c = &all[..len];
        // Term by term: (u + 1) T_0 = T_0 + T_1, (u + 1) T_n = T_n + (T_{n+1} + T_{n-1})/2.
        let mut naive = vec![Complex::default(); len + 1];
        for (n, &v) in c.iter().enumerate() {
            naive[n] += v;
            if n == 0 {
                naive[1] += v;
            } else {
                naive[n + 1] += v * 0.5;
                naive[n - 1] += v * 0.5;
            }
        }
        assert_eq!(times_u_plus_one(c), naive, "length {len}");
    }
}

#[test]
fn coefficient_calculus_round_trips() {
    let all = [0.3, -1.2, 0.7, 0.25, -0.1, 0.05, 0.4];
    // Every length: the short series and the edges of the long ones take other paths.
    for len in 1..=all.len() {
        let c = &all[..len];
        let d = derivative_coefficients(&integral_coefficients(c));
        assert_eq!(d.len(), len + 1);
        for (a, b) in c.iter().zip(&d) {
            assert!((a - b).abs() < 1e-14, "length {len}");
        }
    }
    // d/du T_3 = 3 U_2 = 12u² − 3 ⇒ at u = 0.4: −1.08.
    let t3 = vec![0.0, 0.0, 0.0, 1.0];
    assert!((clenshaw(&derivative_coefficients(&t3), 0.4) + 1.08).abs() < 1e-14);
}

#[test]
fn interpolation_and_barycentric_agree() {
    let k = 12;
    let y = lobatto_unit(k);
    let f: Vec<f64> = y.iter().map(|&y| (2.0 * y).sin()).collect();
    let c = interpolate_coefficients(&f);
    let w = barycentric_weights(k);
    for &t in &[0.013, 0.37, 0.9] {
        let a = clenshaw(&c, 2.0 * t - 1.0);
        let b = barycentric(&y, &w, &f, t);
        assert!((a - b).abs() < 1e-13);
        assert!((a - (2.0 * t).sin()).abs() < 1e-9);
    }
    assert!((chebyshev_t(5, 0.3) - (5.0 * 0.3f64.acos()).cos()).abs() < 1e-14);
}

/// The pair interpolation against the one-set form, at nodes exactly, and its AVX2 sums
/// against the portable ones bit for bit (every `n mod 4`, points between and near nodes).
#[test]
fn barycentric_pair_matches_the_single_form_and_its_builds_agree() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let mut compared = 0;
    for k in [1, 2, 3, 4, 7, 12, 33, 128, 130] {
        let y = lobatto_unit(k);
        let w = barycentric_weights(k);
        let mut value = || Complex::new(rng.random_range(-1.0..1.0), rng.random_range(-1e3..1e3));
        let a: Vec<Complex<f64>> = (0..=k).map(|_| value()).collect();
        let b: Vec<Complex<f64>> = (0..=k).map(|_| value()).collect();
        let mut buffer = vec![0.0; 4 * (k + 1)];
        let columns = pair_columns(&a, &b, &mut buffer);
        for j in 0..=k {
            let [aj, bj] = barycentric_pair(&y, &w, columns, y[j], 0..k + 1);
            assert_eq!((aj, bj), (a[j], b[j]), "node {j} of K = {k}");
        }
        for i in 0..200 {
            let t = match i % 3 {
                0 => rng.random_range(0.0..1.0),
                // An ulp or a few from a node: the largest terms.
                1 => {
                    let node = y[rng.random_range(0..=k)];
                    node + node.max(0.01) * f64::EPSILON * rng.random_range(1.0..8.0)
                }
                _ => rng.random_range(0.4..0.6),
            };
            if y.contains(&t) || !(0.0..=1.0).contains(&t) {
                continue;
            }
            let [pa, pb] = barycentric_pair(&y, &w, columns, t, 0..k + 1);
            for (pair, set) in [(pa, &a), (pb, &b)] {
                let single = barycentric(&y, &w, set, t);
                let scale = set.iter().map(|v| v.norm()).fold(0.0, f64::max);
                assert!((pair - single).norm() <= 1e-12 * scale, "K = {k}, y = {t}");
            }
            let portable = barycentric_sums_portable(&y, &w, columns, t);
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                let vector = unsafe { barycentric_sums_avx2(&y, &w, columns, t) };
                assert_eq!(vector.map(f64::to_bits), portable.map(f64::to_bits));
                compared += 1;
            }
        }
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        assert!(compared > 1000, "{compared} comparisons");
    }
}
