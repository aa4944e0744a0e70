//! Barycentric interpolation (second form) on the Chebyshev–Lobatto points (ESM 1.2.1, MODEL.md
//! C5): the single form, and the pair form the swimmer's muscle stations use, whose sums run in
//! four fixed lanes (portable and AVX2 alike) so that the bits do not depend on the CPU.

use nalgebra::Complex;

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
pub(super) fn barycentric_sums_portable(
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
pub(super) unsafe fn barycentric_sums_avx2(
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
