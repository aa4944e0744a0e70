//! Imposed motion (paper eq. 1, ESM S.1–S.8; MODEL.md C1, C2, C3, C12).
//!
//! * Envelope `r(s) = ĥ_T Σ_{n=0}^{2} R_n T_n(2s−1)`, `R2 = 1 − R0 − R1` (S.2, C2, C3), and
//!   complex amplitude `Ĥ(s) = r(s) e^{−2πi s L/λ_b}` (eq. 1, C1).
//! * Fourier–Chebyshev representation of order N (S.3) and the boundary-condition correction
//!   (S.4–S.8, C12): `δ(s)` (S.5) interpolated to degree N, its last four coefficients adjusted so
//!   that (S.7) holds exactly, integrated twice (degree N+2, not truncated) with the integration
//!   constants of C12 item 5, and subtracted.
//! * The correction is linear in `(R0, R1, R2)`, so the three corrected basis motions
//!   `B_n(s) = T_n(2s−1) e^{−2πi s/λ'}` are built once per `(N, K, λ', α)` ([`MotionBasis`]).
//!
//! Derivatives are with respect to `s = x/L`.

use super::chebyshev::{
    clenshaw, derivative_coefficients, integral_coefficients, interpolate_coefficients,
    lobatto_unit,
};
use super::constants::CorrectionConstants;
use nalgebra::{Complex, Matrix4, Vector4};
use std::f64::consts::PI;

type C64 = Complex<f64>;

/// The envelope coefficients `(R0, R1, R2)` with `R2 = 1 − R0 − R1` (C2).
pub fn envelope_coefficients(r0: f64, r1: f64) -> [f64; 3] {
    [r0, r1, 1.0 - r0 - r1]
}

/// `r(s)/ĥ_T` (S.2, C3).
pub fn envelope(r: [f64; 3], s: f64) -> f64 {
    let u = 2.0 * s - 1.0;
    r[0] + r[1] * u + r[2] * (2.0 * u * u - 1.0)
}

/// `min_s r(s)/ĥ_T` over `[0, 1]`, exactly (r is quadratic in u = 2s − 1).
pub fn envelope_minimum(r: [f64; 3]) -> f64 {
    let at = |u: f64| r[0] + r[1] * u + r[2] * (2.0 * u * u - 1.0);
    let mut m = at(-1.0).min(at(1.0));
    if r[2] > 0.0 {
        let u = -r[1] / (4.0 * r[2]);
        if u.abs() < 1.0 {
            m = m.min(at(u));
        }
    }
    m
}

/// Settings that determine the corrected basis motions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionSettings {
    /// Order N of the Chebyshev expansion (S.3).
    pub order: usize,
    /// Body wavelength λ_b/L.
    pub wavelength: f64,
    /// α of S.5.
    pub alpha: f64,
    /// Apply the correction (C12); `false` only for checks.
    pub correct: bool,
    /// Integration constants (C12 item 5).
    pub constants: CorrectionConstants,
}

/// One corrected basis motion as a Chebyshev series in `u = 2s − 1` (degree N+2).
#[derive(Debug, Clone)]
pub struct BasisMotion {
    /// Coefficients of the motion.
    pub coeffs: Vec<C64>,
    /// Coefficients of d/ds.
    pub d1: Vec<C64>,
    /// Coefficients of d²/ds².
    pub d2: Vec<C64>,
    /// Coefficients of d³/ds³.
    pub d3: Vec<C64>,
    /// Uncorrected S.3 interpolant (for checks and Fig. S4).
    pub uncorrected: Vec<C64>,
}

impl BasisMotion {
    /// Value of the `order`-th s-derivative (0..=3) at `s`.
    pub fn eval(&self, order: usize, s: f64) -> C64 {
        let c = match order {
            0 => &self.coeffs,
            1 => &self.d1,
            2 => &self.d2,
            _ => &self.d3,
        };
        clenshaw(c, 2.0 * s - 1.0)
    }
}

/// d/ds of a series in u = 2s − 1.
fn ds(c: &[C64]) -> Vec<C64> {
    derivative_coefficients(c)
        .into_iter()
        .map(|v| v * 2.0)
        .collect()
}

/// The S.5 corrective function.
fn corrective_function(d0: C64, d1: C64, dp0: C64, dp1: C64, alpha: f64, s: f64) -> C64 {
    (d0 + (dp0 + d0 * alpha) * s) * (-alpha * s).exp()
        + (d1 + (dp1 - d1 * alpha) * (s - 1.0)) * (alpha * (s - 1.0)).exp()
}

/// Build the corrected basis motion `B_n` (S.3–S.8).
pub fn basis_motion(n: usize, settings: &MotionSettings) -> BasisMotion {
    let order = settings.order;
    let k = 2.0 * PI / settings.wavelength;
    let pts = lobatto_unit(order);
    let values: Vec<C64> = pts
        .iter()
        .map(|&s| C64::from_polar(super::chebyshev::chebyshev_t(n, 2.0 * s - 1.0), -k * s))
        .collect();
    let a = interpolate_coefficients(&values);
    let mut coeffs = a.clone();
    coeffs.resize(order + 3, C64::default());
    if settings.correct {
        let a2 = ds(&ds(&a));
        let a3 = ds(&a2);
        let (d0, d1) = (clenshaw(&a2, -1.0), clenshaw(&a2, 1.0));
        let (dp0, dp1) = (clenshaw(&a3, -1.0), clenshaw(&a3, 1.0));
        let dvals: Vec<C64> = pts
            .iter()
            .map(|&s| corrective_function(d0, d1, dp0, dp1, settings.alpha, s))
            .collect();
        let mut cd = interpolate_coefficients(&dvals);
        // (S.7): adjust C_{N−3..N} so that δ and dδ/ds take their end values exactly.
        let target = [d0, d1, dp0, dp1];
        let cdp = ds(&cd);
        let current = [
            clenshaw(&cd, -1.0),
            clenshaw(&cd, 1.0),
            clenshaw(&cdp, -1.0),
            clenshaw(&cdp, 1.0),
        ];
        let mut m = Matrix4::<f64>::zeros();
        for (col, j) in (order - 3..=order).enumerate() {
            let jf = j as f64;
            let parity = if j % 2 == 0 { 1.0 } else { -1.0 };
            m[(0, col)] = parity; // T_j(−1)
            m[(1, col)] = 1.0; // T_j(1)
            m[(2, col)] = 2.0 * (-parity) * jf * jf; // d/ds T_j at u = −1
            m[(3, col)] = 2.0 * jf * jf; // d/ds T_j at u = 1
        }
        let lu = m.lu();
        let re = Vector4::from_fn(|i, _| (target[i] - current[i]).re);
        let im = Vector4::from_fn(|i, _| (target[i] - current[i]).im);
        let (xr, xi) = (
            lu.solve(&re).expect("S.7 system is regular"),
            lu.solve(&im).expect("S.7 system is regular"),
        );
        for (col, j) in (order - 3..=order).enumerate() {
            cd[j] += C64::new(xr[col], xi[col]);
        }
        // Integrate twice in s (d/ds = 2 d/du ⇒ ∫ds = ½∫du).
        let half = |c: Vec<C64>| -> Vec<C64> { c.into_iter().map(|v| v * 0.5).collect() };
        let i1 = half(integral_coefficients(&cd));
        let mut i2 = half(integral_coefficients(&i1));
        // Fix c0 + c1 s so the correction and its slope vanish at the chosen point.
        let u_fix = match settings.constants {
            CorrectionConstants::Mid => 0.0,
            CorrectionConstants::Nose => -1.0,
        };
        let slope = clenshaw(&ds(&i2), u_fix);
        // Subtract slope·(s − s_fix) = slope·(u − u_fix)/2 and then the value.
        i2[1] -= slope * 0.5;
        i2[0] += slope * 0.5 * u_fix;
        let value = clenshaw(&i2, u_fix);
        i2[0] -= value;
        for (c, v) in coeffs.iter_mut().zip(i2) {
            *c -= v;
        }
    }
    let d1 = ds(&coeffs);
    let d2 = ds(&d1);
    let d3 = ds(&d2);
    BasisMotion {
        coeffs,
        d1,
        d2,
        d3,
        uncorrected: a,
    }
}

/// The three corrected basis motions sampled at the model's σ nodes (`s = σ²`).
#[derive(Debug, Clone)]
pub struct MotionBasis {
    pub settings: MotionSettings,
    pub basis: [BasisMotion; 3],
    /// `value[n][j]`, `slope[n][j]` (d/ds), `curvature[n][j]` (d²/ds²) at node j.
    pub value: [Vec<C64>; 3],
    pub slope: [Vec<C64>; 3],
    pub curvature: [Vec<C64>; 3],
    /// `[B''(0), B''(1), B'''(0), B'''(1)]` per basis (zero up to round-off when corrected).
    pub end_residuals: [[C64; 4]; 3],
}

impl MotionBasis {
    pub fn new(settings: MotionSettings, sigma_nodes: &[f64]) -> Self {
        let basis = [0, 1, 2].map(|n| basis_motion(n, &settings));
        let sample = |f: &dyn Fn(&BasisMotion, f64) -> C64| -> [Vec<C64>; 3] {
            [0, 1, 2].map(|n| {
                sigma_nodes
                    .iter()
                    .map(|&sg| f(&basis[n], sg * sg))
                    .collect()
            })
        };
        let value = sample(&|b, s| b.eval(0, s));
        let slope = sample(&|b, s| b.eval(1, s));
        let curvature = sample(&|b, s| b.eval(2, s));
        let end_residuals = [0, 1, 2].map(|n| {
            let b = &basis[n];
            [
                b.eval(2, 0.0),
                b.eval(2, 1.0),
                b.eval(3, 0.0),
                b.eval(3, 1.0),
            ]
        });
        Self {
            settings,
            basis,
            value,
            slope,
            curvature,
            end_residuals,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(order: usize) -> MotionSettings {
        MotionSettings {
            order,
            wavelength: 1.0,
            alpha: 35.0,
            correct: true,
            constants: CorrectionConstants::Mid,
        }
    }

    #[test]
    fn corrected_basis_satisfies_free_end_conditions() {
        for n in 0..3 {
            let b = basis_motion(n, &settings(50));
            let scale = (0..=1000)
                .map(|i| b.eval(2, i as f64 / 1000.0).norm())
                .fold(0.0, f64::max);
            for &s in &[0.0, 1.0] {
                assert!(b.eval(2, s).norm() / scale < 1e-8, "h'' at {s}");
                assert!(b.eval(3, s).norm() / scale < 1e-8, "h''' at {s}");
            }
        }
    }

    #[test]
    fn correction_is_confined_to_the_ends() {
        let b = basis_motion(1, &settings(50));
        let exact = |s: f64| C64::from_polar(2.0 * s - 1.0, -2.0 * PI * s);
        assert!((b.eval(0, 0.5) - exact(0.5)).norm() < 1e-12);
        assert!((b.eval(0, 0.3) - exact(0.3)).norm() < 1e-4);
    }

    #[test]
    fn envelope_minimum_is_exact() {
        let r = envelope_coefficients(0.2, -0.5);
        let brute = (0..=100_000)
            .map(|i| envelope(r, i as f64 / 100_000.0))
            .fold(f64::INFINITY, f64::min);
        assert!((envelope_minimum(r) - brute).abs() < 1e-9);
        assert!((envelope(r, 1.0) - 1.0).abs() < 1e-15);
        assert!((envelope(r, 0.0) - (1.0 - 2.0 * r[1])).abs() < 1e-15);
    }
}
