//! Euler–Bernoulli beam: the bending moment the muscles must supply (paper eqs. 3–4; MODEL.md
//! C9, C10).
//!
//! `M'' = ρA ∂t²h + (EI h'')'' + (ν_b I ∂t h'')'' + F_L` is integrated twice from the nose with
//! `M(0) = M'(0) = 0` (C10):
//!
//! `M̂(x) = (E + iων_b) I H'' − ω²ρ ∫₀ˣ(x−ξ)AH dξ + iω ∫₀ˣ(x−ξ)G dξ + U ∫₀ˣ G dξ`,
//! `G = m_a(iωH + UH')`, `F_L = (iω + U∂x)G`.
//!
//! In units of L, with `σ̃ = ωL/U`, `f = −σ̃²ÃH̃ + iσ̃G̃`, `G̃ = m̃(iσ̃H̃ + H̃')` and
//! `C[g](s) = ∫₀ˢ g`, the dynamic part is `ρU²L³ C[C[f] + G̃]` (the double integral
//! `∫₀ˢ(s−s')f ds' = C[C[f]]`). `M(L) = 0` and `M'(L) = 0` are not imposed: they hold iff the
//! recoil satisfies (2), since `I(L) = I'(L) = 0` (C10), and are reported as residuals.

use super::chebyshev::{integral_from_start, times_u_plus_one, BodyGrid};
use nalgebra::Complex;

type C64 = Complex<f64>;

/// Inputs of the beam equation at the nodes (dimensionless in L, see the module doc).
pub struct BeamInput<'a> {
    /// Ã = A/L².
    pub area: &'a [f64],
    /// m̃ = m_a/(ρL²).
    pub added_mass: &'a [f64],
    /// Ĩ = I/L⁴.
    pub inertia: &'a [f64],
    /// Total motion H/L and its s-derivatives.
    pub h: &'a [C64],
    pub hs: &'a [C64],
    pub hss: &'a [C64],
    /// Reduced frequency σ̃ = ωL/U.
    pub reduced_frequency: f64,
    /// Complex bending stiffness factor `(E + iων_b) L³` [N m] (C9).
    pub stiffness: C64,
    /// Dynamic scale `ρU²L³` [N m].
    pub dynamic: f64,
}

/// Bending moment amplitudes at the nodes [N m] and the end residuals of the nose integration
/// `(|M(L)|, L|M'(L)|)` [N m].
pub fn bending_moment(
    grid: &BodyGrid,
    inp: &BeamInput<'_>,
    work: &mut Vec<C64>,
) -> (Vec<C64>, f64, f64) {
    let n = grid.k + 1;
    let i_sigma = C64::new(0.0, inp.reduced_frequency);
    let s2 = inp.reduced_frequency * inp.reduced_frequency;
    // G̃ and f at the nodes.
    let mut gt = vec![C64::default(); n];
    let mut f = vec![C64::default(); n];
    for j in 0..n {
        gt[j] = (i_sigma * inp.h[j] + inp.hs[j]) * inp.added_mass[j];
        f[j] = inp.h[j] * (-s2 * inp.area[j]) + i_sigma * gt[j];
    }
    // In Chebyshev coefficients of σ (C5): ∫₀ˢ g ds = ∫₀^σ g 2σ' dσ'. First C[f], then
    // C[C[f] + G̃], by FFT (O(K log K)); the series are not truncated between the two.
    let t = &grid.transform;
    let mut buf = std::mem::take(work);
    for (fj, &sg) in f.iter_mut().zip(&grid.sigma) {
        *fj *= 2.0 * sg;
    }
    let first = integral_from_start(&t.coefficients(&f, &mut buf));
    // Shear at the tail: ∫₀¹ f + G̃(1) (over ρU²L²); every T_n is 1 at the tail.
    let shear_tail = first.iter().fold(C64::default(), |a, &v| a + v) + gt[n - 1];
    let g_coeffs = t.coefficients(&gt, &mut buf);
    let mut inner = first;
    for (a, b) in inner.iter_mut().zip(&g_coeffs) {
        *a += b;
    }
    let second = integral_from_start(&times_u_plus_one(&inner));
    let dynamic = t.values(&second, &mut buf);
    *work = buf;
    let mut m: Vec<C64> = (0..n)
        .map(|j| inp.stiffness * (inp.hss[j] * inp.inertia[j]) + dynamic[j] * inp.dynamic)
        .collect();
    let end = m[n - 1];
    let shear = shear_tail * inp.dynamic;
    // Conditioning near the tail: M → 0 there like (L − x)², but the nose integral carries the
    // absolute round-off of everything integrated before it. Subtracting the linear function
    // through the computed end values M(L), M'(L) (both zero analytically, C10) turns the nose
    // integral into the equivalent integral from the tail for x → L, so the muscle activity at
    // the last stations keeps its relative accuracy. It changes M elsewhere only at round-off.
    // The residuals are reported from the raw nose integration.
    for (mj, &s) in m.iter_mut().zip(&grid.s) {
        *mj -= end + shear * (s - 1.0);
    }
    (m, end.norm(), shear.norm())
}
