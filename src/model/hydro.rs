//! Lighthill slender-body hydrodynamics with recoil (paper eq. 2, §2(b); ESM 1.2.2, S.9;
//! MODEL.md C6, C11, C14).
//!
//! With `H = Ĥ + Y + xΦ`, `f[φ] = −ω²ρAφ + (iω + U∂x)(m_a(iω + U∂x)φ)` and
//! `F[φ] = ∫f[φ]dx`, `M[φ] = ∫x f[φ]dx`, the recoil solves (S.9)
//! `[F[1] F[x]; M[1] M[x]](Y, Φ)ᵀ = −(F[Ĥ], M[Ĥ])ᵀ`. After integration by parts (C11) every entry
//! divided by `ρU²L` (forces) or `ρU²L²` (moments) is a quadratic polynomial in the reduced
//! frequency `σ̃ = ωL/U`, built here from integrals over the body.
//!
//! Mean thrust (Lighthill, C14): `F_T = ¼ m_a(L)(ω²|H(L)|² − U²|H'(L)|²)` with the total H.
//! By Cramer's rule `(F_T − F_D)/(ρU²L²) = G(σ̃)/|Δ₂(σ̃)|²` with `G` a real polynomial of degree
//! 6 (`det(S.9) = σ̃²Δ₂`; the double root at σ̃ = 0 is divided out), whose real roots give every
//! steady-swimming state for the given Re (C14).
//!
//! Conventions here: lengths in units of L, `s = x/L`, motion amplitudes over L, `Ψ = LΦ` (so
//! the recoil is `Y + sΨ`), `m̃ = m_a/(ρL²)`, `Ã = A/L²`.

use super::poly::{self, RealPoly};
use nalgebra::Complex;

type C64 = Complex<f64>;
type Quad = [C64; 3];

const I: C64 = C64 { re: 0.0, im: 1.0 };

/// The S.9 entries as quadratics in σ̃ (index = power of σ̃), dimensionless.
#[derive(Debug, Clone, Copy)]
pub struct RecoilSystem {
    pub f_one: Quad,
    pub f_x: Quad,
    pub f_v: Quad,
    pub m_one: Quad,
    pub m_x: Quad,
    pub m_v: Quad,
}

/// Body integrals that enter the recoil system (all `∫₀¹ … ds`).
#[derive(Debug, Clone, Copy)]
pub struct BodyIntegrals {
    /// `∫(Ã + m̃)`, `∫s(Ã + m̃)`, `∫s²(Ã + m̃)`.
    pub mass: [f64; 3],
    /// `∫m̃`.
    pub added_mass: f64,
    /// `m̃(1)`: added mass at the trailing edge.
    pub added_mass_tail: f64,
}

/// Motion integrals: `∫(Ã+m̃)Ĥ`, `∫s(Ã+m̃)Ĥ`, `∫m̃Ĥ`, `∫m̃Ĥ'`, `∫s m̃Ĥ'`, and `Ĥ(1)`, `Ĥ'(1)`.
#[derive(Debug, Clone, Copy)]
pub struct MotionIntegrals {
    pub mass_h: C64,
    pub mass_s_h: C64,
    pub added_h: C64,
    pub added_hs: C64,
    pub added_s_hs: C64,
    pub tail: C64,
    pub tail_slope: C64,
}

impl RecoilSystem {
    /// Build the S.9 entries (C11).
    pub fn new(b: &BodyIntegrals, m: &MotionIntegrals) -> Self {
        let mt = b.added_mass_tail;
        let zero = C64::default();
        let re = |v: f64| C64::new(v, 0.0);
        // F[φ]/(ρU²L) = m̃(1)φ'(1) + iσ̃(∫m̃φ' + m̃(1)φ(1)) − σ̃²∫(Ã+m̃)φ.
        let f_one = [zero, I * mt, re(-b.mass[0])];
        let f_x = [re(mt), I * (b.added_mass + mt), re(-b.mass[1])];
        let f_v = [m.tail_slope * mt, I * (m.added_hs + m.tail * mt), -m.mass_h];
        // M[φ]/(ρU²L²) = m̃(1)φ'(1) − ∫m̃φ' + iσ̃(∫s m̃φ' + m̃(1)φ(1) − ∫m̃φ) − σ̃²∫s(Ã+m̃)φ.
        let m_one = [zero, I * (mt - b.added_mass), re(-b.mass[1])];
        let m_x = [re(mt - b.added_mass), I * mt, re(-b.mass[2])];
        let m_v = [
            m.tail_slope * mt - m.added_hs,
            I * (m.added_s_hs + m.tail * mt - m.added_h),
            -m.mass_s_h,
        ];
        Self {
            f_one,
            f_x,
            f_v,
            m_one,
            m_x,
            m_v,
        }
    }

    /// Solve (S.9) at σ̃: the recoil `(Y, Ψ)` (over L).
    pub fn solve(&self, sigma: f64) -> (C64, C64) {
        let e = |q: &Quad| poly::eval_complex(q, sigma);
        let (a, b, c, d) = (e(&self.f_one), e(&self.f_x), e(&self.m_one), e(&self.m_x));
        let (fv, mv) = (e(&self.f_v), e(&self.m_v));
        let det = a * d - b * c;
        let y = (-fv * d + b * mv) / det;
        let psi = (-a * mv + c * fv) / det;
        (y, psi)
    }

    /// Residuals of (S.9) at σ̃ for a given recoil, relative to the imposed-motion terms.
    pub fn residual(&self, sigma: f64, y: C64, psi: C64) -> f64 {
        let e = |q: &Quad| poly::eval_complex(q, sigma);
        let fr = e(&self.f_v) + y * e(&self.f_one) + psi * e(&self.f_x);
        let mr = e(&self.m_v) + y * e(&self.m_one) + psi * e(&self.m_x);
        let scale = e(&self.f_v).norm().max(e(&self.m_v).norm()).max(1e-300);
        fr.norm().max(mr.norm()) / scale
    }
}

/// The steady-swimming polynomial (C14): numerators of the total tail motion and `G(σ̃)`.
#[derive(Debug, Clone)]
pub struct SteadySwimming {
    /// `Δ₂(σ̃) = det(S.9)/σ̃²`.
    pub delta2: poly::ComplexPoly,
    /// `F_T/(ρU²L²) = thrust_num(σ̃)/(σ̃²|Δ₂|²)` before the σ̃² division (degree 8).
    pub thrust_num: RealPoly,
    /// `G(σ̃)` of degree ≤ 6: `(F_T − F_D)/(ρU²L²) = G/|Δ₂|²`.
    pub g: RealPoly,
    /// Relative size of the two low-order coefficients that were divided out (should be
    /// round-off: this checks the analytic cancellation).
    pub division_remainder: f64,
}

impl SteadySwimming {
    /// `drag = ½ S̃ C_D` (so that `F_D/(ρU²L²) = drag`).
    pub fn new(
        sys: &RecoilSystem,
        added_mass_tail: f64,
        tail: C64,
        tail_slope: C64,
        drag: f64,
    ) -> Self {
        // Fixed-size arrays: every product of two quadratics has 5 coefficients.
        let product = |a: &Quad, b: &Quad| {
            let mut out = [C64::default(); 5];
            poly::mul_into(a, b, &mut out);
            out
        };
        let difference = |a: [C64; 5], b: [C64; 5]| {
            let mut out = a;
            for (o, b) in out.iter_mut().zip(b) {
                *o -= b;
            }
            out
        };
        let det = difference(product(&sys.f_one, &sys.m_x), product(&sys.f_x, &sys.m_one));
        let delta2 = poly::ComplexPoly::from_slice(&det[2..]);
        let ny = difference(product(&sys.f_x, &sys.m_v), product(&sys.f_v, &sys.m_x));
        let npsi = difference(product(&sys.m_one, &sys.f_v), product(&sys.f_one, &sys.m_v));
        // σ̃²Δ₂·H(1) = det·Ĥ(1) + NY + NΨ; σ̃²Δ₂·H'(1) = det·Ĥ'(1) + NΨ (divisible by σ̃).
        let (mut p1, mut p2) = (det, det);
        for k in 0..5 {
            p1[k] = (det[k] * tail + ny[k]) + npsi[k];
            p2[k] = det[k] * tail_slope + npsi[k];
        }
        // F_T/(ρU²L²) = ¼ m̃(1) (|P1|² − |P2/σ̃|²)/(σ̃²|Δ₂|²).
        let (mut q, mut q2) = ([0.0; 9], [0.0; 7]);
        poly::abs_squared_into(&p1, &mut q);
        poly::abs_squared_into(&p2[1..], &mut q2);
        for (k, v) in q2.iter().enumerate() {
            q[k] -= v;
        }
        let thrust_num: RealPoly = q.iter().map(|v| 0.25 * added_mass_tail * v).collect();
        let mag = thrust_num
            .iter()
            .fold(0.0f64, |m, c| m.max(c.abs()))
            .max(1e-300);
        let division_remainder = thrust_num[0].abs().max(thrust_num[1].abs()) / mag;
        let mut g = RealPoly::from_slice(&thrust_num[2..]);
        let mut d2 = [0.0; 5];
        poly::abs_squared_into(&delta2, &mut d2);
        for (k, v) in d2.iter().enumerate() {
            g[k] -= drag * v;
        }
        Self {
            delta2,
            thrust_num,
            g,
            division_remainder,
        }
    }

    /// `|Δ₂(σ̃)|²`.
    pub fn delta2_norm_sqr(&self, sigma: f64) -> f64 {
        poly::eval_complex(&self.delta2, sigma).norm_sqr()
    }

    /// `(F_T − F_D)/(ρU²L²)` at σ̃ from the polynomials.
    pub fn net_force(&self, sigma: f64) -> f64 {
        poly::eval(&self.g, sigma) / self.delta2_norm_sqr(sigma)
    }

    /// Thrust log-slope `σ̃ F_T'/F_T` at σ̃ (C14: a stability indicator).
    pub fn thrust_log_slope(&self, sigma: f64) -> f64 {
        let (qv, qd) = poly::eval_with_derivative(&self.thrust_num[2..], sigma);
        let d2 = poly::abs_squared(&self.delta2);
        let (dv, dd) = poly::eval_with_derivative(&d2, sigma);
        sigma * (qd / qv - dd / dv)
    }
}

/// Mean Lighthill thrust over `ρU²L²` for total tail amplitude `H(1)` and slope `H'(1)` (over L).
pub fn thrust(added_mass_tail: f64, sigma: f64, tail: C64, tail_slope: C64) -> f64 {
    0.25 * added_mass_tail * (sigma * sigma * tail.norm_sqr() - tail_slope.norm_sqr())
}

/// Lighthill's mean rate of working over `ρU³L²`:
/// `P_hydro = U m_a(L) mean[∂t h (∂t h + U ∂x h)]_{x=L}` (C16).
pub fn hydro_power(added_mass_tail: f64, sigma: f64, tail: C64, tail_slope: C64) -> f64 {
    let ht = I * sigma * tail;
    let w = ht + tail_slope;
    0.5 * added_mass_tail * (ht * w.conj()).re
}

/// Classified real roots of the steady-swimming equation.
#[derive(Debug, Clone, PartialEq)]
pub struct RootSet {
    /// All distinct positive real roots σ̃ of `G`.
    pub roots: Vec<f64>,
    /// Those with `σ̃ > 2π/(λ_b/L)` (slip U/c < 1) and an upward crossing (C14).
    pub admissible: Vec<f64>,
    /// Upward crossings regardless of slip.
    pub upward: Vec<f64>,
}

/// Find and classify every positive real root of `G` (C14).
pub fn steady_roots(ss: &SteadySwimming, wavelength: f64) -> RootSet {
    let g = poly::trim(ss.g.clone(), 1e-14);
    if g.len() < 2 {
        return RootSet {
            roots: vec![],
            admissible: vec![],
            upward: vec![],
        };
    }
    let hi = poly::fujiwara_bound(&g);
    let roots: Vec<f64> = poly::real_roots_in(&g, 0.0, hi)
        .into_iter()
        .filter(|&r| r > 0.0)
        .collect();
    let dg = poly::derivative(&g);
    let sigma_min = 2.0 * std::f64::consts::PI / wavelength;
    let upward: Vec<f64> = roots
        .iter()
        .copied()
        .filter(|&r| poly::eval(&dg, r) > 0.0)
        .collect();
    let admissible = upward.iter().copied().filter(|&r| r > sigma_min).collect();
    RootSet {
        roots,
        admissible,
        upward,
    }
}
