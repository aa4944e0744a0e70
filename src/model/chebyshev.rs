//! Chebyshev machinery: Lobatto nodes, Clenshaw–Curtis weights, cumulative (spectral)
//! integration, coefficient-space calculus and barycentric interpolation (ESM 1.2.1, ref. \[2\]
//! there: Boyd 2001; MODEL.md C5).
//!
//! Conventions: a Chebyshev series on an interval `[a, b]` is `Σ_k c_k T_k(u)` with
//! `u = (2y − a − b)/(b − a)` and a *plain* sum (no halved first term, C3). Nodes are the
//! Chebyshev–Lobatto points ordered from `a` to `b`.

use nalgebra::Complex;
use std::f64::consts::PI;

/// Chebyshev–Lobatto points on `[0, 1]`, ascending: `y_j = (1 − cos(πj/K))/2`, `j = 0..=K`.
pub fn lobatto_unit(k: usize) -> Vec<f64> {
    (0..=k)
        .map(|j| {
            if j == 0 {
                0.0
            } else if j == k {
                1.0
            } else {
                0.5 * (1.0 - (PI * j as f64 / k as f64).cos())
            }
        })
        .collect()
}

/// Clenshaw–Curtis weights for `∫₀¹ f(y) dy` on [`lobatto_unit`]`(K)`; exact for polynomials of
/// degree ≤ K (Waldvogel's closed form; the node order does not matter as the rule is symmetric).
pub fn clenshaw_curtis_unit(k: usize) -> Vec<f64> {
    assert!(k >= 1);
    let kf = k as f64;
    let mut w = vec![0.0; k + 1];
    for (j, wj) in w.iter_mut().enumerate() {
        let theta = PI * j as f64 / kf;
        let mut sum = 0.0;
        for m in 1..=k / 2 {
            let bm = if 2 * m == k { 1.0 } else { 2.0 };
            sum += bm / (4.0 * (m * m) as f64 - 1.0) * (2.0 * m as f64 * theta).cos();
        }
        let cj = if j == 0 || j == k { 1.0 } else { 2.0 };
        // On [−1, 1] the weight is c_j/K (1 − sum); halve it for [0, 1].
        *wj = 0.5 * cj / kf * (1.0 - sum);
    }
    w
}

/// Chebyshev coefficients (plain sum) of the degree-K interpolant through values at the
/// Lobatto points of [`lobatto_unit`]`(K)` (ascending), as a dense `(K+1) × (K+1)` matrix
/// `C` with `c = C f`. Uses the discrete orthogonality of `T_n` on Lobatto points.
pub fn values_to_coefficients_matrix(k: usize) -> Vec<Vec<f64>> {
    let kf = k as f64;
    // Ascending nodes u_j = −cos(πj/K) ⇒ T_n(u_j) = (−1)^n cos(nπj/K).
    (0..=k)
        .map(|n| {
            let cn = if n == 0 || n == k { 2.0 } else { 1.0 };
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            (0..=k)
                .map(|j| {
                    let cj = if j == 0 || j == k { 0.5 } else { 1.0 };
                    let angle = PI * ((n * j) % (2 * k)) as f64 / kf;
                    2.0 / (kf * cn) * cj * sign * angle.cos()
                })
                .collect()
        })
        .collect()
}

/// Values → coefficients for a single vector (see [`values_to_coefficients_matrix`]).
pub fn interpolate_coefficients<T>(values: &[T]) -> Vec<T>
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T> + Default,
{
    let k = values.len() - 1;
    let m = values_to_coefficients_matrix(k);
    m.iter()
        .map(|row| {
            row.iter()
                .zip(values)
                .fold(T::default(), |acc, (&r, &v)| acc + v * r)
        })
        .collect()
}

/// A coefficient of a Chebyshev series: real or complex.
pub trait Coefficient:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<f64, Output = Self>
    + Default
{
}

impl<T> Coefficient for T where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>
        + Default
{
}

/// Evaluate `Σ c_k T_k(u)` by Clenshaw's recurrence.
pub fn clenshaw<T>(coeffs: &[T], u: f64) -> T
where
    T: Coefficient,
{
    let mut b1 = T::default();
    let mut b2 = T::default();
    for &c in coeffs.iter().skip(1).rev() {
        let b0 = c + b1 * (2.0 * u) - b2;
        b2 = b1;
        b1 = b0;
    }
    match coeffs.first() {
        Some(&c0) => c0 + b1 * u - b2,
        None => T::default(),
    }
}

/// Coefficients of `d/du Σ c_k T_k(u)` (one degree lower; returned with the same length, the
/// last entry zero).
pub fn derivative_coefficients<T>(coeffs: &[T]) -> Vec<T>
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T> + Default,
{
    let n = coeffs.len();
    let mut d = vec![T::default(); n];
    if n < 2 {
        return d;
    }
    // d_{k-1} = d_{k+1} + 2k c_k, then d_0 is halved (plain-sum convention).
    for k in (1..n).rev() {
        let next = if k + 1 < n { d[k + 1] } else { T::default() };
        d[k - 1] = next + coeffs[k] * (2.0 * k as f64);
    }
    d[0] = d[0] * 0.5;
    d
}

/// Coefficients of an antiderivative of `Σ c_k T_k(u)` (one degree higher, so the result has
/// one more entry); the constant term is left zero.
pub fn integral_coefficients<T>(coeffs: &[T]) -> Vec<T>
where
    T: Coefficient,
{
    let mut b = Vec::new();
    integral_coefficients_with(coeffs, |k| 1.0 / (2.0 * k as f64), &mut b);
    b
}

/// [`integral_coefficients`] into `out`, with `1/(2k)` (or a multiple by a power of two)
/// from `reciprocal(k)`.
#[inline(always)]
fn integral_coefficients_with<T>(coeffs: &[T], reciprocal: impl Fn(usize) -> f64, out: &mut Vec<T>)
where
    T: Coefficient,
{
    let n = coeffs.len();
    let c = |k: usize| if k < n { coeffs[k] } else { T::default() };
    // Every entry is written below, so a reused buffer needs no zeroing.
    out.resize(n + 1, T::default());
    out[0] = T::default();
    let entry = |k: usize| {
        let prev = if k == 1 { c(0) * 2.0 } else { c(k - 1) };
        (prev - c(k + 1)) * reciprocal(k)
    };
    if n < 4 {
        for (k, bk) in out.iter_mut().enumerate().skip(1) {
            *bk = entry(k);
        }
        return;
    }
    // Both neighbours inside the series for 2 ≤ k ≤ n − 2 (no branches there).
    for (k, (bk, (&prev, &next))) in out[2..n - 1]
        .iter_mut()
        .zip(coeffs[1..n - 2].iter().zip(&coeffs[3..]))
        .enumerate()
    {
        *bk = (prev - next) * reciprocal(k + 2);
    }
    for k in [1, n - 1, n] {
        out[k] = entry(k);
    }
}

/// Cumulative integration matrix on [`lobatto_unit`]`(K)`: `(Q f)_j = ∫₀^{y_j} p(y) dy`, where
/// `p` is the degree-K interpolant of `f`. Exact for polynomials of degree ≤ K.
pub fn cumulative_integration_matrix(k: usize) -> Vec<Vec<f64>> {
    let to_coeffs = values_to_coefficients_matrix(k);
    let nodes = lobatto_unit(k);
    let mut q = vec![vec![0.0; k + 1]; k + 1];
    // Column i: integrate the cardinal function of node i.
    for i in 0..=k {
        let c: Vec<f64> = (0..=k).map(|n| to_coeffs[n][i]).collect();
        // On [0, 1], dy = du/2.
        let mut b = integral_coefficients(&c);
        for v in b.iter_mut() {
            *v *= 0.5;
        }
        let at_start = clenshaw(&b, -1.0);
        for (j, &y) in nodes.iter().enumerate() {
            q[j][i] = clenshaw(&b, 2.0 * y - 1.0) - at_start;
        }
    }
    q
}

#[inline(always)]
fn cumulative_kernel(grid: &BodyGrid, g: &[Complex<f64>], out: &mut [Complex<f64>]) {
    let n = grid.k + 1;
    let g = &g[..n];
    for (b, chunk) in out[..n].chunks_mut(4).enumerate() {
        let block = &grid.blocked[b * n * 4..(b + 1) * n * 4];
        let mut re = [0.0f64; 4];
        let mut im = [0.0f64; 4];
        for (col, v) in block.chunks_exact(4).zip(g) {
            for r in 0..4 {
                re[r] += col[r] * v.re;
                im[r] += col[r] * v.im;
            }
        }
        for (r, o) in chunk.iter_mut().enumerate() {
            *o = Complex::new(re[r], im[r]);
        }
    }
}

fn cumulative_generic(grid: &BodyGrid, g: &[Complex<f64>], out: &mut [Complex<f64>]) {
    cumulative_kernel(grid, g, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn cumulative_avx2(grid: &BodyGrid, g: &[Complex<f64>], out: &mut [Complex<f64>]) {
    cumulative_kernel(grid, g, out)
}

/// Barycentric weights of the Chebyshev–Lobatto points (ascending or descending alike).
pub fn barycentric_weights(k: usize) -> Vec<f64> {
    (0..=k)
        .map(|j| {
            let s = if j % 2 == 0 { 1.0 } else { -1.0 };
            if j == 0 || j == k {
                0.5 * s
            } else {
                s
            }
        })
        .collect()
}

/// Barycentric interpolation (second form) of node values at `y`.
pub fn barycentric<T>(nodes: &[f64], weights: &[f64], values: &[T], y: f64) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T> + Default,
{
    let mut num = T::default();
    let mut den = 0.0;
    for ((&yj, &wj), &fj) in nodes.iter().zip(weights).zip(values) {
        let d = y - yj;
        if d == 0.0 {
            return fj;
        }
        let t = wj / d;
        num = num + fj * t;
        den += t;
    }
    num * (1.0 / den)
}

/// Two complex node-value sets `a`, `b` as four real columns, for [`barycentric_pair`]:
/// `[a.re, a.im, b.re, b.im]`, each with one value per node.
pub type PairColumns<'a> = [&'a [f64]; 4];

/// Writes `a` and `b` into `buffer` as the four columns of [`PairColumns`] (`buffer` holds at
/// least `4 · a.len()` values; `b` is as long as `a`).
pub fn pair_columns<'a>(
    a: &[Complex<f64>],
    b: &[Complex<f64>],
    buffer: &'a mut [f64],
) -> PairColumns<'a> {
    let n = a.len();
    let (a_re, rest) = buffer[..4 * n].split_at_mut(n);
    let (a_im, rest) = rest.split_at_mut(n);
    let (b_re, b_im) = rest.split_at_mut(n);
    for (j, (&va, &vb)) in a.iter().zip(&b[..n]).enumerate() {
        (a_re[j], a_im[j], b_re[j], b_im[j]) = (va.re, va.im, vb.re, vb.im);
    }
    [a_re, a_im, b_re, b_im]
}

/// Barycentric interpolation of two complex node-value sets at the same point (the weights
/// `w_j/(y − y_j)` are shared); `nodes` ascending, and `y` between `nodes[bracket.start]` and
/// `nodes[bracket.end − 1]` (the whole range of nodes if nothing narrower is known). The values
/// come as real columns ([`pair_columns`]).
pub fn barycentric_pair(
    nodes: &[f64],
    weights: &[f64],
    values: PairColumns<'_>,
    y: f64,
    bracket: std::ops::Range<usize>,
) -> [Complex<f64>; 2] {
    let [a_re, a_im, b_re, b_im] = values;
    // At a node the formula is 0/0: the node's values. The nodes ascend, so only those of the
    // bracket can equal y, and a binary search there finds an exact match (a linear scan of
    // all nodes cost as much as a quarter of the sum below, a search of all a tenth).
    let start = bracket.start;
    if let Ok(j) = nodes[bracket].binary_search_by(|x| x.total_cmp(&y)) {
        let j = start + j;
        return [
            Complex::new(a_re[j], a_im[j]),
            Complex::new(b_re[j], b_im[j]),
        ];
    }
    let [ar, ai, br, bi, den] = barycentric_sums(nodes, weights, values, y);
    [Complex::new(ar, ai) / den, Complex::new(br, bi) / den]
}

/// The five sums of [`barycentric_pair`] away from the nodes: `Σ_j c_j t_j` for each column
/// c and `Σ_j t_j`, with `t_j = w_j/(y − y_j)`. Each sum is four interleaved partial sums
/// (node j into partial sum j mod 4, the last `n mod 4` nodes added after the others), fixed
/// here and not left to the vectoriser, so that the result does not depend on the CPU's
/// vector width, then `(p₀ + p₁) + (p₂ + p₃)`.
///
/// Where the CPU has AVX2 the partial sums are one vector each, in intrinsics: written as
/// arrays, LLVM kept them in memory inside the evaluation's function, and on its own it
/// split each into two 2-lane halves. No fused multiply–adds in either form: the same bits.
#[inline(always)]
fn barycentric_sums(nodes: &[f64], weights: &[f64], values: PairColumns<'_>, y: f64) -> [f64; 5] {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { barycentric_sums_avx2(nodes, weights, values, y) };
    }
    barycentric_sums_portable(nodes, weights, values, y)
}

/// [`barycentric_sums`] without vector intrinsics (the reference for the AVX2 form).
fn barycentric_sums_portable(
    nodes: &[f64],
    weights: &[f64],
    values: PairColumns<'_>,
    y: f64,
) -> [f64; 5] {
    let mut partial = [[0.0; SUM_LANES]; 5];
    for j in 0..nodes.len() {
        add_node(&mut partial, j % SUM_LANES, j, nodes, weights, values, y);
    }
    partial.map(combine_lanes)
}

/// Partial sums per lane of [`barycentric_sums`]: `partial[c][l]` is column c's sum l,
/// `partial[4]` the denominator's.
const SUM_LANES: usize = 4;

/// Node j into lane l of the partial sums (both forms of [`barycentric_sums`]).
#[inline(always)]
fn add_node(
    partial: &mut [[f64; SUM_LANES]; 5],
    l: usize,
    j: usize,
    nodes: &[f64],
    weights: &[f64],
    values: PairColumns<'_>,
    y: f64,
) {
    let t = weights[j] / (y - nodes[j]);
    for (p, column) in partial.iter_mut().zip(&values) {
        p[l] += column[j] * t;
    }
    partial[4][l] += t;
}

/// `(p₀ + p₁) + (p₂ + p₃)`.
#[inline(always)]
fn combine_lanes(p: [f64; SUM_LANES]) -> f64 {
    (p[0] + p[1]) + (p[2] + p[3])
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn barycentric_sums_avx2(
    nodes: &[f64],
    weights: &[f64],
    values: PairColumns<'_>,
    y: f64,
) -> [f64; 5] {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_div_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd,
        _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd,
    };
    const L: usize = SUM_LANES;
    let n = nodes.len();
    let full = n - n % L;
    let [a_re, a_im, b_re, b_im] = values;
    let (weights, a_re, a_im, b_re, b_im) = (
        &weights[..n],
        &a_re[..n],
        &a_im[..n],
        &b_re[..n],
        &b_im[..n],
    );
    let vy = _mm256_set1_pd(y);
    let mut sums = [_mm256_setzero_pd(); 5];
    for start in (0..full).step_by(L) {
        // SAFETY: start + L ≤ full ≤ n, the length of every slice here.
        let load = |s: &[f64]| unsafe { _mm256_loadu_pd(s.as_ptr().add(start)) };
        let d = _mm256_sub_pd(vy, load(nodes));
        let t = _mm256_div_pd(load(weights), d);
        sums[0] = _mm256_add_pd(sums[0], _mm256_mul_pd(load(a_re), t));
        sums[1] = _mm256_add_pd(sums[1], _mm256_mul_pd(load(a_im), t));
        sums[2] = _mm256_add_pd(sums[2], _mm256_mul_pd(load(b_re), t));
        sums[3] = _mm256_add_pd(sums[3], _mm256_mul_pd(load(b_im), t));
        sums[4] = _mm256_add_pd(sums[4], t);
    }
    let mut partial = [[0.0; L]; 5];
    for (p, v) in partial.iter_mut().zip(sums) {
        // SAFETY: p holds four f64.
        unsafe { _mm256_storeu_pd(p.as_mut_ptr(), v) };
    }
    // The columns cut to n, as above, so the tail's loads need no bounds checks.
    let values = [a_re, a_im, b_re, b_im];
    for j in full..n {
        add_node(&mut partial, j - full, j, nodes, weights, values, y);
    }
    // Not `partial.map`: compiled out of line, for the baseline CPU (an array map was before).
    let [ar, ai, br, bi, den] = partial;
    [
        combine_lanes(ar),
        combine_lanes(ai),
        combine_lanes(br),
        combine_lanes(bi),
        combine_lanes(den),
    ]
}

/// Chebyshev polynomial `T_n(u)` by the three-term recurrence.
pub fn chebyshev_t(n: usize, u: f64) -> f64 {
    let (mut a, mut b) = (1.0, u);
    match n {
        0 => 1.0,
        1 => u,
        _ => {
            for _ in 2..=n {
                let c = 2.0 * u * b - a;
                a = b;
                b = c;
            }
            b
        }
    }
}

#[cfg(test)]
mod tests {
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
            let mut value =
                || Complex::new(rng.random_range(-1.0..1.0), rng.random_range(-1e3..1e3));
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
}

/// Chebyshev transforms on the Lobatto points of [`lobatto_unit`]`(K)` by FFT (a DCT-I as a
/// complex FFT of size 2K), for cumulative integration in O(K log K).
#[derive(Clone)]
pub struct ChebyshevTransform {
    k: usize,
    fft: std::sync::Arc<dyn rustfft::Fft<f64>>,
    /// `(−1)^n/(K c_n)` (`c_0 = c_K = 2`, else 1): cosine sums to coefficients.
    coefficient_scale: Vec<f64>,
    /// `½·(1/(2k))`, `k ≥ 1` (entry 0 unused), for integrals of series up to degree K + 4.
    half_reciprocal: Vec<f64>,
}

impl std::fmt::Debug for ChebyshevTransform {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChebyshevTransform")
            .field("k", &self.k)
            .finish()
    }
}

impl ChebyshevTransform {
    pub fn new(k: usize) -> Self {
        let fft = rustfft::FftPlanner::new().plan_fft_forward(2 * k);
        let kf = k as f64;
        let coefficient_scale = (0..=k)
            .map(|n| {
                let c = if n == 0 || n == k { 2.0 } else { 1.0 };
                let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
                sign / (kf * c)
            })
            .collect();
        let half_reciprocal = (0..k + 6).map(|n| 0.5 * (1.0 / (2.0 * n as f64))).collect();
        Self {
            k,
            fft,
            coefficient_scale,
            half_reciprocal,
        }
    }

    /// The 2K-point buffer of the even extension (the first 2K entries of `buf`, followed by
    /// the FFT's scratch). `buf` only grows, so a reused buffer is not zeroed again: callers
    /// write every entry of the extension, and the scratch needs no initial value.
    fn extension<'b>(&self, buf: &'b mut Vec<Complex<f64>>) -> &'b mut [Complex<f64>] {
        let needed = 2 * self.k + self.fft.get_inplace_scratch_len();
        if buf.len() < needed {
            buf.resize(needed, Complex::default());
        }
        &mut buf[..2 * self.k]
    }

    /// Cosine sums `F_j = Σ_{n=0}^{K} e_n cos(nπj/K)`, `j = 0..=K`, of the `e_n` whose even
    /// extension (`e_0`, `e_n/2` at n and 2K − n, `e_K`) [`Self::extension`] holds: the DFT of
    /// the extension, in place; the sums are its first K+1 entries.
    fn cosine_sums<'b>(&self, buf: &'b mut [Complex<f64>]) -> &'b [Complex<f64>] {
        let (data, scratch) = buf.split_at_mut(2 * self.k);
        self.fft.process_with_scratch(data, scratch);
        &data[..=self.k]
    }

    /// Chebyshev coefficients (in u = 2y − 1) of the degree-K interpolant of node values, into
    /// `out` (its previous contents are dropped; `buf` is the FFT's buffer).
    #[inline(always)]
    pub fn coefficients(
        &self,
        values: &[Complex<f64>],
        buf: &mut Vec<Complex<f64>>,
        out: &mut Vec<Complex<f64>>,
    ) {
        let k = self.k;
        // Ascending nodes u_j = −cos(πj/K): T_n(u_j) = (−1)^n cos(nπj/K). The DFT of the even
        // extension of e = (f_0, 2f_1, …, 2f_{K−1}, f_K) gives 2 Σ''_j f_j cos(nπj/K); the
        // extension holds e_n/2 = f_n in the middle.
        let data = self.extension(buf);
        data[..=k].copy_from_slice(&values[..=k]);
        let (head, tail) = data.split_at_mut(k + 1);
        for (mirror, &v) in tail.iter_mut().zip(head[1..k].iter().rev()) {
            *mirror = v;
        }
        let sums = self.cosine_sums(buf);
        out.resize(k + 1, Complex::default());
        for ((o, &g), &scale) in out.iter_mut().zip(sums).zip(&self.coefficient_scale) {
            *o = g * scale;
        }
    }

    /// Node values of a series of any degree, into `out` (its previous contents are dropped):
    /// coefficients above K are folded back (T_{K+m} = T_{K−m} on the Lobatto points) and the
    /// cosine sum is taken.
    #[inline(always)]
    pub fn values(
        &self,
        coeffs: &[Complex<f64>],
        buf: &mut Vec<Complex<f64>>,
        out: &mut Vec<Complex<f64>>,
    ) {
        let k = self.k;
        let data = self.extension(buf);
        data[..=k].fill(Complex::default());
        for (n, &c) in coeffs.iter().enumerate() {
            let idx = if n <= k { n } else { 2 * k - n };
            data[idx] += c;
        }
        for (n, v) in data[..=k].iter_mut().enumerate() {
            if n % 2 == 1 {
                *v = -*v;
            }
        }
        let (head, tail) = data.split_at_mut(k + 1);
        for v in head[1..k].iter_mut() {
            *v *= 0.5;
        }
        for (mirror, &v) in tail.iter_mut().zip(head[1..k].iter().rev()) {
            *mirror = v;
        }
        out.clear();
        out.extend_from_slice(self.cosine_sums(buf));
    }

    /// [`integral_from_start`] into `out`, for series of degree up to K + 4 (the reciprocals
    /// come from a table; the same values and operations, so the same bits).
    #[inline(always)]
    pub fn integral_from_start_into(&self, coeffs: &[Complex<f64>], out: &mut Vec<Complex<f64>>) {
        let table = &self.half_reciprocal;
        if coeffs.len() < table.len() {
            integral_from_start_with(coeffs, |k| table[k], out);
        } else {
            integral_from_start_with(coeffs, |k| 0.5 * (1.0 / (2.0 * k as f64)), out);
        }
    }
}

/// `∫₀^y p dy'` for a Chebyshev series in u = 2y − 1 on [0, 1] (dy = du/2): one degree higher,
/// zero at y = 0.
pub fn integral_from_start(coeffs: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut b = Vec::new();
    integral_from_start_with(coeffs, |k| 0.5 * (1.0 / (2.0 * k as f64)), &mut b);
    b
}

/// `dy = du/2` halves the coefficients of [`integral_coefficients`]: `half_reciprocal(k)` is
/// `½·(1/(2k))` (scaling by ½ is exact, so the same bits as halving afterwards).
#[inline(always)]
fn integral_from_start_with(
    coeffs: &[Complex<f64>],
    half_reciprocal: impl Fn(usize) -> f64,
    b: &mut Vec<Complex<f64>>,
) {
    integral_coefficients_with(coeffs, half_reciprocal, b);
    let at_start = b
        .iter()
        .enumerate()
        .fold(Complex::default(), |acc, (n, &v)| {
            if n % 2 == 0 {
                acc + v
            } else {
                acc - v
            }
        });
    b[0] -= at_start;
}

/// The series times `(u + 1)` (= 2y on [0, 1]): one degree higher.
pub fn times_u_plus_one(c: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut out = Vec::new();
    times_u_plus_one_into(c, &mut out);
    out
}

/// [`times_u_plus_one`] into `out` (its previous contents are dropped).
#[inline(always)]
pub fn times_u_plus_one_into(c: &[Complex<f64>], out: &mut Vec<Complex<f64>>) {
    // (u + 1) T_0 = T_0 + T_1 and (u + 1) T_n = T_n + (T_{n+1} + T_{n−1})/2: entry m sums,
    // in this order, the contributions of c_{m−1}, c_m and c_{m+1} (from zero, as a loop over
    // n adding into the entries would).
    let len = c.len();
    out.resize(len + 1, Complex::default());
    let entry = |m: usize| {
        let mut acc = Complex::default();
        if m == 1 {
            acc += c[0];
        } else if m >= 2 {
            acc += c[m - 1] * 0.5;
        }
        if m < len {
            acc += c[m];
        }
        if m + 1 < len {
            acc += c[m + 1] * 0.5;
        }
        acc
    };
    if len < 4 {
        for (m, o) in out.iter_mut().enumerate() {
            *o = entry(m);
        }
        return;
    }
    for (o, ((&below, &at), &above)) in out[2..len - 1]
        .iter_mut()
        .zip(c[1..len - 2].iter().zip(&c[2..len - 1]).zip(&c[3..]))
    {
        *o = ((Complex::<f64>::default() + below * 0.5) + at) + above * 0.5;
    }
    for m in [0, 1, len - 1, len] {
        out[m] = entry(m);
    }
}

/// The body discretisation of C5: K+1 Chebyshev–Lobatto points in `σ = √s`, with the
/// Clenshaw–Curtis weights and the cumulative-integration matrix for integrals in `s`.
#[derive(Debug, Clone)]
pub struct BodyGrid {
    /// K.
    pub k: usize,
    /// σ_j ascending, σ_0 = 0, σ_K = 1.
    pub sigma: Vec<f64>,
    /// s_j = σ_j².
    pub s: Vec<f64>,
    /// Weights of `∫₀¹ g ds = Σ_j weight_j g(s_j)` (= 2σ_j w_j).
    pub weight: Vec<f64>,
    /// Row-major `(K+1)²` matrix: `(∫₀^{s_j} g ds) = Σ_i cumulative[j(K+1)+i] g(s_i)`.
    pub cumulative: Vec<f64>,
    /// The same matrix in blocks of four rows, column-major inside a block
    /// (`blocked[(b(K+1) + i)·4 + r]` = row `4b + r`, column i), rows padded with zeros.
    blocked: Vec<f64>,
    /// Barycentric weights of the σ nodes.
    pub barycentric: Vec<f64>,
    /// FFT-based Chebyshev transforms on the σ nodes.
    pub transform: ChebyshevTransform,
}

impl BodyGrid {
    pub fn new(k: usize) -> Self {
        let sigma = lobatto_unit(k);
        let s: Vec<f64> = sigma.iter().map(|v| v * v).collect();
        let w = clenshaw_curtis_unit(k);
        let weight: Vec<f64> = sigma.iter().zip(&w).map(|(&sg, &w)| 2.0 * sg * w).collect();
        let q = cumulative_integration_matrix(k);
        let mut cumulative = vec![0.0; (k + 1) * (k + 1)];
        for j in 0..=k {
            for i in 0..=k {
                cumulative[j * (k + 1) + i] = q[j][i] * 2.0 * sigma[i];
            }
        }
        let n = k + 1;
        let blocks = n.div_ceil(4);
        let mut blocked = vec![0.0; blocks * n * 4];
        for j in 0..n {
            for i in 0..n {
                blocked[((j / 4) * n + i) * 4 + j % 4] = cumulative[j * n + i];
            }
        }
        Self {
            k,
            sigma,
            s,
            weight,
            cumulative,
            blocked,
            barycentric: barycentric_weights(k),
            transform: ChebyshevTransform::new(k),
        }
    }

    /// `∫₀¹ g ds`.
    pub fn integrate<T>(&self, g: &[T]) -> T
    where
        T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T> + Default,
    {
        g.iter()
            .zip(&self.weight)
            .fold(T::default(), |acc, (&v, &w)| acc + v * w)
    }

    /// [`BodyGrid::integrate`] of several node-value sets in one pass: each sum in node order
    /// (the same bits), the sums' chains of additions side by side instead of one after the
    /// other.
    #[inline(always)]
    pub fn integrate_each<const K: usize>(&self, g: [&[f64]; K]) -> [f64; K] {
        let n = self.weight.len();
        let g = g.map(|values| &values[..n]);
        let mut acc = [0.0; K];
        for (j, &w) in self.weight.iter().enumerate() {
            for k in 0..K {
                acc[k] += g[k][j] * w;
            }
        }
        acc
    }

    /// `G_j = ∫₀^{s_j} g ds` at every node, written into `out`.
    ///
    /// The matrix is stored column-major in blocks of four rows, so each step multiplies four
    /// contiguous matrix entries by one complex value (it vectorises; an AVX2 build of the same
    /// code is chosen at run time where available). Each row is summed in index order without
    /// fused multiply–adds, so the result is bit-identical whichever path runs.
    pub fn cumulative_into(&self, g: &[Complex<f64>], out: &mut [Complex<f64>]) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                unsafe { cumulative_avx2(self, g, out) };
                return;
            }
        }
        cumulative_generic(self, g, out);
    }
}
