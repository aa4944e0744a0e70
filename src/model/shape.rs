//! Body shape (paper eq. 9, ESM 1.1, S.10; MODEL.md C4, C5, C13, C18).
//!
//! * Height `d(s)/L = (D/L)(√s + Σ_{n=0}^{2} C_n D_n(s))`, `D_n(s) = T_n(2s−1) − T_{n+2}(2s−1)`
//!   (eq. 9 with N_S = 2, C4), so `d(0) = 0` and `d(L) = D` (tail height).
//! * Width `b(s)/L`: the ESM's NACA-00 profile with the closing `−0.0021 s` term; `b` is the full
//!   width, `max b ≈ 0.994 B` at `s ≈ 0.30`, `b(L) = 0` (C4).
//! * Elliptical cross-sections: `A = π d b/4`, `I = π d b³/64` (C5), added mass
//!   `m_a = ρπ d²/4` (C6). All are polynomials in `σ = √s`.
//!
//! Everything here is dimensionless (lengths in units of L) except where a doc says otherwise.

use super::chebyshev::chebyshev_t;
use std::f64::consts::PI;

/// The five shape variables of the optimisation (ESM 1.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeParams {
    /// Tail height D/L [-].
    pub tail_height: f64,
    /// Maximum thickness parameter B/L of the NACA-00 width [-].
    pub width: f64,
    /// Shape coefficients C0, C1, C2 of eq. (9) [-].
    pub coefficients: [f64; 3],
}

/// Number of points of the uniform grid on which `max d`, `max b` (C13) and `viol_d` (C18) are
/// taken.
pub const UNIFORM_GRID_POINTS: usize = 257;

impl ShapeParams {
    /// `d(s)/L` at `s = σ²` (eq. 9).
    pub fn height(&self, sigma: f64) -> f64 {
        let s = sigma * sigma;
        let u = 2.0 * s - 1.0;
        // T_0..T_4 at u, for D_n = T_n − T_{n+2}.
        let t0 = 1.0;
        let t1 = u;
        let t2 = 2.0 * u * t1 - t0;
        let t3 = 2.0 * u * t2 - t1;
        let t4 = 2.0 * u * t3 - t2;
        let [c0, c1, c2] = self.coefficients;
        self.tail_height * (sigma + c0 * (t0 - t2) + c1 * (t1 - t3) + c2 * (t2 - t4))
    }

    /// Full width `b(s)/L` at `s = σ²` (ESM 1.1, NACA-00 with the closing term).
    pub fn width_at(&self, sigma: f64) -> f64 {
        let s = sigma * sigma;
        let poly =
            0.2969 * sigma + s * (-0.1260 - 0.0021 + s * (-0.3516 + s * (0.2843 - 0.1015 * s)));
        self.width / 0.1 * poly
    }

    /// Largest lateral dimension `D_L = max_x max(d, b)/L` on the uniform grid (C13), and the
    /// shape-integrity violation `viol_d = max_{x>0} (d0 − d)/D` (S.10, C18).
    pub fn grid_measures(&self, grid: &UniformGrid) -> (f64, f64) {
        let mut dl_max: f64 = 0.0;
        let mut viol_d = f64::NEG_INFINITY;
        for (i, (&sigma, &d0)) in grid.sigma.iter().zip(&grid.d0).enumerate() {
            let d = self.height(sigma);
            let b = self.width_at(sigma);
            dl_max = dl_max.max(d).max(b);
            if i > 0 {
                viol_d = viol_d.max(d0 - d / self.tail_height);
            }
        }
        (dl_max, viol_d)
    }
}

/// The uniform grid in s of C13/C18 with the minimum height `d0(s)/D` of S.10 precomputed.
#[derive(Debug, Clone)]
pub struct UniformGrid {
    /// `√s_i`, `s_i = i/256`.
    pub sigma: Vec<f64>,
    /// `d0(s_i)/D = d0_fraction (1 − e^{−d0_decay s_i})`.
    pub d0: Vec<f64>,
}

impl UniformGrid {
    pub fn new(d0_fraction: f64, d0_decay: f64) -> Self {
        let n = UNIFORM_GRID_POINTS - 1;
        let s: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
        Self {
            sigma: s.iter().map(|v| v.sqrt()).collect(),
            d0: s
                .iter()
                .map(|&v| d0_fraction * (1.0 - (-d0_decay * v).exp()))
                .collect(),
        }
    }
}

/// `D_n(s) = T_n(2s−1) − T_{n+2}(2s−1)` (eq. 9), for plots and tests.
pub fn shape_function(n: usize, s: f64) -> f64 {
    let u = 2.0 * s - 1.0;
    chebyshev_t(n, u) - chebyshev_t(n + 2, u)
}

/// Perimeter of an ellipse with full axes `d` and `b` (Ramanujan's second formula, C5).
pub fn ellipse_perimeter(d: f64, b: f64) -> f64 {
    let a = 0.5 * d.abs();
    let c = 0.5 * b.abs();
    let sum = a + c;
    if sum == 0.0 {
        return 0.0;
    }
    let h = ((a - c) / sum).powi(2);
    PI * sum * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()))
}

/// Dimensionless sectional quantities at one station (lengths in units of L).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Section {
    /// Height d/L.
    pub d: f64,
    /// Full width b/L.
    pub b: f64,
    /// Area A/L² = π d b/4 (C5).
    pub area: f64,
    /// Second moment I/L⁴ = π d b³/64 (C5).
    pub inertia: f64,
    /// Added mass m_a/(ρL²) = π d²/4 (C6).
    pub added_mass: f64,
}

impl Section {
    pub fn new(d: f64, b: f64) -> Self {
        Self {
            d,
            b,
            area: 0.25 * PI * d * b,
            inertia: PI * d * b * b * b / 64.0,
            added_mass: 0.25 * PI * d * d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> ShapeParams {
        ShapeParams {
            tail_height: 0.08,
            width: 0.12,
            coefficients: [0.2, -0.1, 0.05],
        }
    }

    #[test]
    fn ends_of_the_body() {
        let p = example();
        assert_eq!(p.height(0.0), 0.0);
        assert!((p.height(1.0) - p.tail_height).abs() < 1e-15);
        assert!(p.width_at(1.0).abs() < 1e-15);
        assert_eq!(p.width_at(0.0), 0.0);
    }

    #[test]
    fn naca_maximum_is_0_994_b() {
        let p = example();
        let (mut best, mut at) = (0.0, 0.0);
        for i in 0..=100_000 {
            let s = i as f64 / 100_000.0;
            let b = p.width_at(s.sqrt());
            if b > best {
                best = b;
                at = s;
            }
        }
        assert!((best / p.width - 0.994).abs() < 1e-3, "{}", best / p.width);
        assert!((at - 0.30).abs() < 0.01, "{at}");
    }

    #[test]
    fn ramanujan_perimeter_limits() {
        assert!((ellipse_perimeter(2.0, 2.0) - 2.0 * PI).abs() < 1e-14);
        // Degenerate ellipse (a flat plate of width 2): perimeter 4; Ramanujan II gives 14π/11 = 3.9984.
        assert!((ellipse_perimeter(2.0, 0.0) - 4.0).abs() < 2e-3);
    }
}
