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
        self.height_from(&ShapeBasis::at(sigma))
    }

    /// Full width `b(s)/L` at `s = σ²` (ESM 1.1, NACA-00 with the closing term).
    pub fn width_at(&self, sigma: f64) -> f64 {
        self.width_from(&ShapeBasis::at(sigma))
    }

    /// `d/L` from the basis values at a point (the same operations as [`Self::height`]).
    #[inline(always)]
    pub fn height_from(&self, p: &ShapeBasis) -> f64 {
        let [c0, c1, c2] = self.coefficients;
        self.tail_height * (p.sigma + c0 * p.d[0] + c1 * p.d[1] + c2 * p.d[2])
    }

    /// `b/L` from the basis values at a point (the same operations as [`Self::width_at`]).
    #[inline(always)]
    pub fn width_from(&self, p: &ShapeBasis) -> f64 {
        self.width / 0.1 * p.naca
    }

    /// Largest lateral dimension `D_L = max_x max(d, b)/L` on the uniform grid (C13), and the
    /// shape-integrity violation `viol_d = max_{x>0} (d0 − d)/D` (S.10, C18).
    #[inline(always)]
    pub fn grid_measures(&self, grid: &UniformGrid) -> (f64, f64) {
        // Plain comparisons instead of `f64::max` (the inputs are finite; `max`'s NaN rule
        // keeps the loop from vectorising), and multiplication by 1/D.
        #[inline(always)]
        fn larger(a: f64, b: f64) -> f64 {
            if b > a {
                b
            } else {
                a
            }
        }
        let [c0, c1, c2] = self.coefficients;
        let width = self.width / 0.1;
        let inv_tail = 1.0 / self.tail_height;
        let mut dl_max = [0.0f64; 4];
        let mut viol_d = [f64::NEG_INFINITY; 4];
        let g = &grid.columns;
        // Points 1.. in chunks of four (the uniform grid has 257 points: 1 + 64 × 4).
        let n = (g.sigma.len() - 1) / 4 * 4;
        let range = 1..1 + n;
        // D_n(s_i) and the minimum height d0(s_i)/D of S.10.
        let (sg, dn0, dn1, dn2, naca, d_min) = (
            &g.sigma[range.clone()],
            &g.shape_fn[0][range.clone()],
            &g.shape_fn[1][range.clone()],
            &g.shape_fn[2][range.clone()],
            &g.naca[range.clone()],
            &grid.d0[range],
        );
        for c in 0..n / 4 {
            for l in 0..4 {
                let i = 4 * c + l;
                let shape = sg[i] + c0 * dn0[i] + c1 * dn1[i] + c2 * dn2[i];
                let d = self.tail_height * shape;
                let b = width * naca[i];
                dl_max[l] = larger(larger(dl_max[l], d), b);
                viol_d[l] = larger(viol_d[l], d_min[i] - d * inv_tail);
            }
        }
        // d and b at point i (the operations of `height_from`, `width_from`).
        let at = |i: usize| {
            let shape =
                g.sigma[i] + c0 * g.shape_fn[0][i] + c1 * g.shape_fn[1][i] + c2 * g.shape_fn[2][i];
            (self.tail_height * shape, width * g.naca[i])
        };
        for i in 1 + n..g.sigma.len() {
            let (d, b) = at(i);
            dl_max[0] = larger(larger(dl_max[0], d), b);
            viol_d[0] = larger(viol_d[0], grid.d0[i] - d * inv_tail);
        }
        // The nose (i = 0) counts for D_L only.
        let (d, b) = at(0);
        dl_max[0] = larger(larger(dl_max[0], d), b);
        let max4 = |v: [f64; 4]| larger(larger(v[0], v[1]), larger(v[2], v[3]));
        (max4(dl_max), max4(viol_d))
    }
}

/// The σ-dependent factors of the shape at one point, precomputed for fixed grids:
/// `d/L = D (σ + Σ C_n D_n(σ²))` and `b/L = (B/0.1) naca(σ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeBasis {
    /// σ = √s.
    pub sigma: f64,
    /// `D_n(s) = T_n(2s−1) − T_{n+2}(2s−1)`, n = 0, 1, 2 (eq. 9).
    pub d: [f64; 3],
    /// The NACA-00 polynomial for `B/L = 0.1`.
    pub naca: f64,
}

/// [`ShapeBasis`] values at a set of points, one vector per factor.
#[derive(Debug, Clone, Default)]
pub struct BasisColumns {
    /// σ.
    pub sigma: Vec<f64>,
    /// The shape functions D_0, D_1, D_2 of eq. (9).
    pub shape_fn: [Vec<f64>; 3],
    /// The NACA-00 polynomial for `B/L = 0.1`.
    pub naca: Vec<f64>,
}

impl BasisColumns {
    pub fn new(basis: &[ShapeBasis]) -> Self {
        Self {
            sigma: basis.iter().map(|p| p.sigma).collect(),
            shape_fn: [0, 1, 2].map(|n| basis.iter().map(|p| p.d[n]).collect()),
            naca: basis.iter().map(|p| p.naca).collect(),
        }
    }
}

impl ShapeBasis {
    pub fn at(sigma: f64) -> Self {
        let s = sigma * sigma;
        let u = 2.0 * s - 1.0;
        // T_0..T_4 at u, for D_n = T_n − T_{n+2}.
        let t0 = 1.0;
        let t1 = u;
        let t2 = 2.0 * u * t1 - t0;
        let t3 = 2.0 * u * t2 - t1;
        let t4 = 2.0 * u * t3 - t2;
        let naca =
            0.2969 * sigma + s * (-0.1260 - 0.0021 + s * (-0.3516 + s * (0.2843 - 0.1015 * s)));
        Self {
            sigma,
            d: [t0 - t2, t1 - t3, t2 - t4],
            naca,
        }
    }
}

/// The uniform grid in s of C13/C18 with the minimum height `d0(s)/D` of S.10 precomputed.
#[derive(Debug, Clone)]
pub struct UniformGrid {
    /// The shape basis at `σ_i = √s_i`, `s_i = i/256`, one vector per factor (for vectorised
    /// loops).
    pub columns: BasisColumns,
    /// `d0(s_i)/D = d0_fraction (1 − e^{−d0_decay s_i})`.
    pub d0: Vec<f64>,
}

impl UniformGrid {
    pub fn new(d0_fraction: f64, d0_decay: f64) -> Self {
        let n = UNIFORM_GRID_POINTS - 1;
        let s: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
        let sigma: Vec<f64> = s.iter().map(|v| v.sqrt()).collect();
        let basis: Vec<ShapeBasis> = sigma.iter().map(|&v| ShapeBasis::at(v)).collect();
        Self {
            columns: BasisColumns::new(&basis),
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
#[inline(always)]
pub fn ellipse_perimeter(d: f64, b: f64) -> f64 {
    let a = 0.5 * d.abs();
    let c = 0.5 * b.abs();
    let sum = a + c;
    // At sum = 0 (a = c = 0) the formula gives π·0·(1 + 0) = 0 with any nonzero divisor: a
    // floored divisor (one `maxsd`) instead of an early return keeps loops over the nodes free
    // of branches, so that they vectorise.
    let divisor = if sum > f64::MIN_POSITIVE {
        sum
    } else {
        f64::MIN_POSITIVE
    };
    let h = ((a - c) / divisor).powi(2);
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
