//! Chebyshev machinery: Lobatto nodes, Clenshaw–Curtis weights, cumulative (spectral)
//! integration and coefficient-space calculus (ESM 1.2.1, ref. \[2\] there: Boyd 2001;
//! MODEL.md C5). Barycentric interpolation is in `barycentric.rs`, the FFT-based transforms
//! in `transform.rs`, the body discretisation in `grid.rs` (all re-exported here).
//!
//! Conventions: a Chebyshev series on an interval `[a, b]` is `Σ_k c_k T_k(u)` with
//! `u = (2y − a − b)/(b − a)` and a *plain* sum (no halved first term, C3). Nodes are the
//! Chebyshev–Lobatto points ordered from `a` to `b`.

mod barycentric;
mod grid;
#[cfg(test)]
mod tests;
mod transform;

pub use barycentric::{
    barycentric, barycentric_pair, barycentric_weights, pair_columns, PairColumns,
};
pub use grid::BodyGrid;
pub use transform::ChebyshevTransform;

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
