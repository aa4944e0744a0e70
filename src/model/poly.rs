//! Small polynomial utilities for the steady-swimming equation (C11, C14): products of complex
//! polynomials in the reduced frequency and all real roots of a real polynomial in an interval.
//!
//! Root isolation is by recursion on derivatives: the real roots of `p'` split the interval into
//! pieces on which `p` is monotone, so each piece holds at most one root, found by a safeguarded
//! Newton–bisection iteration. This finds every simple real root (and reports touching double
//! roots as roots of even multiplicity) without eigenvalues.

use nalgebra::Complex;
use smallvec::SmallVec;

type C64 = Complex<f64>;

/// Coefficients `[c0, c1, …]` of `p(x) = Σ c_k x^k`, inline up to degree 15 (the
/// steady-swimming polynomials have degree ≤ 8: no heap allocation per evaluation).
pub type RealPoly = SmallVec<[f64; 16]>;

/// A complex polynomial, stored like [`RealPoly`].
pub type ComplexPoly = SmallVec<[C64; 16]>;

/// The product of two complex polynomials into `out`, which has `a.len() + b.len() − 1`
/// entries (a fixed-size array in the steady-swimming set-up: returned by value, a `SmallVec`
/// per product was a call to `memcpy`).
#[inline]
pub fn mul_into(a: &[C64], b: &[C64], out: &mut [C64]) {
    out.fill(C64::default());
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
}

/// `|p(x)|²` for real x, as a real polynomial: `p(x) conj(p(x))`.
pub fn abs_squared(p: &[C64]) -> RealPoly {
    if p.is_empty() {
        return RealPoly::new();
    }
    let mut out = smallvec::smallvec![0.0; 2 * p.len() - 1];
    abs_squared_into(p, &mut out);
    out
}

/// [`abs_squared`] into `out`, which has `2 p.len() − 1` entries.
#[inline]
pub fn abs_squared_into(p: &[C64], out: &mut [f64]) {
    out.fill(0.0);
    for (i, &x) in p.iter().enumerate() {
        for (j, &y) in p.iter().enumerate() {
            out[i + j] += (x * y.conj()).re;
        }
    }
}

/// Evaluate a complex polynomial at a real point (Horner).
pub fn eval_complex(p: &[C64], x: f64) -> C64 {
    p.iter().rev().fold(C64::default(), |acc, &c| acc * x + c)
}

/// Evaluate a real polynomial (Horner).
pub fn eval(p: &[f64], x: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}

/// Value and first derivative of a real polynomial.
pub fn eval_with_derivative(p: &[f64], x: f64) -> (f64, f64) {
    let mut v = 0.0;
    let mut d = 0.0;
    for &c in p.iter().rev() {
        d = d * x + v;
        v = v * x + c;
    }
    (v, d)
}

/// Derivative coefficients.
pub fn derivative(p: &[f64]) -> RealPoly {
    derivative_terms(p).collect()
}

/// The coefficients of `p'`, lowest first (collected into whatever container the caller uses).
fn derivative_terms(p: &[f64]) -> impl Iterator<Item = f64> + '_ {
    p.iter().enumerate().skip(1).map(|(k, &c)| k as f64 * c)
}

/// Drop leading coefficients that are zero relative to the largest one (`tol` relative).
pub fn trim(mut p: RealPoly, tol: f64) -> RealPoly {
    p.truncate(trimmed_len(&p, tol));
    p
}

/// The length of `p` without its leading coefficients that are zero relative to the largest
/// one (`tol` relative); at least 1 for a non-empty `p`.
fn trimmed_len(p: &[f64], tol: f64) -> usize {
    let scale = p.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let mut len = p.len();
    while len > 1 && p[len - 1].abs() <= tol * scale {
        len -= 1;
    }
    len
}

/// Cauchy's bound: every root satisfies `|x| ≤ 1 + max_k |c_k/c_n|`.
pub fn cauchy_bound(p: &[f64]) -> f64 {
    let n = p.len() - 1;
    let lead = p[n].abs();
    1.0 + p[..n].iter().fold(0.0f64, |m, c| m.max(c.abs() / lead))
}

/// Fujiwara's bound: every root satisfies `|x| ≤ 2 max(|c_{n−1}/c_n|, |c_{n−2}/c_n|^{1/2}, …,
/// |c_0/(2c_n)|^{1/n})`. Usually far tighter than [`cauchy_bound`], which shortens the Newton
/// descent onto the largest root.
pub fn fujiwara_bound(p: &[f64]) -> f64 {
    let n = p.len() - 1;
    let lead = p[n].abs();
    let mut bound = 0.0f64;
    for k in 1..=n {
        let c = p[n - k].abs() / lead;
        let c = if k == n { 0.5 * c } else { c };
        let root = match k {
            1 => c,
            2 => c.sqrt(),
            _ => c.powf(1.0 / k as f64),
        };
        bound = bound.max(root);
    }
    2.0 * bound
}

/// `Σ |c_k| |x|^k`: the scale of the round-off in [`eval`] at `x`.
fn eval_magnitude(p: &[f64], x: f64) -> f64 {
    let ax = x.abs();
    p.iter().rev().fold(0.0, |acc, &c| acc * ax + c.abs())
}

/// Root of `p` in `[a, b]` where `p(a)` and `p(b)` have opposite signs (or one is zero):
/// Newton steps kept inside a shrinking bracket, bisection otherwise. It stops when a step no
/// longer moves `x`, when the bracket has collapsed, or when `|p(x)|` is at the round-off of
/// its evaluation (beyond that, steps only chase noise one bisection at a time).
fn bracketed_root(p: &[f64], mut a: f64, mut b: f64) -> f64 {
    let mut fa = eval(p, a);
    if fa == 0.0 {
        return a;
    }
    if eval(p, b) == 0.0 {
        return b;
    }
    let mut x = 0.5 * (a + b);
    for _ in 0..200 {
        let (fx, dx) = eval_with_derivative(p, x);
        if fx == 0.0 || fx.abs() <= 4.0 * f64::EPSILON * eval_magnitude(p, x) {
            return x;
        }
        if (fx < 0.0) == (fa < 0.0) {
            a = x;
            fa = fx;
        } else {
            b = x;
        }
        let newton = x - fx / dx;
        let next = if dx != 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if (next - x).abs() <= 4.0 * f64::EPSILON * x.abs().max(1e-300)
            || b - a <= 4.0 * f64::EPSILON * b.abs()
        {
            return next;
        }
        x = next;
    }
    x
}

/// All real roots of `p` in `[lo, hi]` at which `p` changes sign (crossings), ascending. A root
/// of even multiplicity (a touching point, which has measure zero) is not a crossing and is not
/// reported.
pub fn real_roots_in(p: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    roots_in(p, lo, hi).into_vec()
}

/// Coefficients and roots on the stack for the low degrees the model has (≤ 8 here).
type Small = SmallVec<[f64; 16]>;

/// [`real_roots_in`] without heap allocations for degrees below 16 (it recurses through
/// every derivative, and one evaluation solves a sextic).
fn roots_in(p: &[f64], lo: f64, hi: f64) -> Small {
    let len = trimmed_len(p, 1e-300);
    let p = &p[..len];
    let mut roots = Small::new();
    match len {
        0 | 1 => return roots,
        2 => {
            let r = -p[0] / p[1];
            if r >= lo && r <= hi {
                roots.push(r);
            }
            return roots;
        }
        _ => {}
    }
    let crit = roots_in(&derivative_terms(p).collect::<Small>(), lo, hi);
    let mut knots = Small::new();
    knots.push(lo);
    knots.extend(crit.iter().copied().filter(|&c| c > lo && c < hi));
    knots.push(hi);
    for w in knots.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (fa, fb) = (eval(p, a), eval(p, b));
        if fa == 0.0 || fb == 0.0 || (fa < 0.0) != (fb < 0.0) {
            let r = bracketed_root(p, a, b);
            if roots
                .last()
                .is_none_or(|&last| r - last > 1e-14 * r.abs().max(1.0))
            {
                roots.push(r);
            }
        }
    }
    roots.sort_by(|a, b| a.total_cmp(b));
    roots
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(roots: &[f64]) -> RealPoly {
        roots
            .iter()
            .fold(smallvec::smallvec![1.0], |p: RealPoly, &r| {
                let mut out: RealPoly = smallvec::smallvec![0.0; p.len() + 1];
                for (k, &c) in p.iter().enumerate() {
                    out[k + 1] += c;
                    out[k] -= r * c;
                }
                out
            })
    }

    #[test]
    fn finds_all_roots_of_a_sextic() {
        let roots = [-3.0, 0.5, 1.25, 2.0, 7.5, 40.0];
        let p = from_roots(&roots);
        let found = real_roots_in(&p, -cauchy_bound(&p), cauchy_bound(&p));
        assert_eq!(found.len(), 6, "{found:?}");
        for (a, b) in found.iter().zip(&roots) {
            assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn fujiwara_bound_holds_and_finds_the_same_roots() {
        let roots = [-3.0, 0.5, 1.25, 2.0, 7.5, 40.0];
        let p = from_roots(&roots);
        let f = fujiwara_bound(&p);
        assert!(f >= 40.0 && f <= cauchy_bound(&p), "{f}");
        // A root exactly at the bound: x^2 - 4 (bound 2·(4/2)^{1/2} = 2.83 ≥ 2).
        assert!(fujiwara_bound(&[-4.0, 0.0, 1.0]) >= 2.0);
        let found = real_roots_in(&p, -f, f);
        assert_eq!(found.len(), 6, "{found:?}");
        for (a, b) in found.iter().zip(&roots) {
            assert!((a - b).abs() < 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn close_roots_and_no_roots() {
        let p = from_roots(&[1.0, 1.0 + 1e-6, 5.0]);
        assert_eq!(real_roots_in(&p, 0.0, 10.0).len(), 3);
        // x² + 1 has no real root.
        assert!(real_roots_in(&[1.0, 0.0, 1.0], -10.0, 10.0).is_empty());
        // A double root is a touching point, not a crossing: only x = 3 is reported.
        let q = from_roots(&[2.0, 2.0, 3.0]);
        let r = real_roots_in(&q, 0.0, 10.0);
        assert_eq!(r.len(), 1, "{r:?}");
        assert!((r[0] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn complex_products() {
        let a = [C64::new(1.0, 1.0), C64::new(0.0, 2.0)];
        let b = [C64::new(0.5, 0.0), C64::new(1.0, -1.0)];
        let mut p = [C64::default(); 3];
        mul_into(&a, &b, &mut p);
        for &x in &[0.3, -1.7] {
            let direct = eval_complex(&a, x) * eval_complex(&b, x);
            assert!((eval_complex(&p, x) - direct).norm() < 1e-14);
            assert!((eval(&abs_squared(&p), x) - direct.norm_sqr()).abs() < 1e-13);
        }
    }
}
