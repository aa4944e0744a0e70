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

use super::chebyshev::{times_u_plus_one_into, BodyGrid};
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

/// Buffers of [`bending_moment`], reused between evaluations (they only grow).
#[derive(Debug, Default)]
pub struct BeamWork {
    /// G̃ at the nodes.
    gt: Vec<C64>,
    /// 2σ f at the nodes.
    f: Vec<C64>,
    /// Chebyshev coefficients of the latest transform.
    coeffs: Vec<C64>,
    /// C[f], then C[f] + G̃.
    first: Vec<C64>,
    /// (u + 1)(C[f] + G̃).
    inner: Vec<C64>,
    /// C[C[f] + G̃].
    second: Vec<C64>,
    /// Its node values.
    dynamic: Vec<C64>,
    /// The FFT's buffer.
    fft: Vec<C64>,
}

/// Bending moment amplitudes at the nodes [N m], written into `moment`, and the end residuals
/// of the nose integration `(|M(L)|, L|M'(L)|)` [N m]. Inlined, so that its loops are
/// compiled into the evaluation's AVX2 build.
#[inline(always)]
pub fn bending_moment(
    grid: &BodyGrid,
    inp: &BeamInput<'_>,
    work: &mut BeamWork,
    moment: &mut Vec<C64>,
) -> (f64, f64) {
    let n = grid.k + 1;
    let i_sigma = C64::new(0.0, inp.reduced_frequency);
    let s2 = inp.reduced_frequency * inp.reduced_frequency;
    let BeamWork {
        gt,
        f,
        coeffs,
        first,
        inner,
        second,
        dynamic,
        fft,
    } = work;
    // G̃ and f at the nodes; f times 2σ, since in Chebyshev coefficients of σ (C5)
    // ∫₀ˢ g ds = ∫₀^σ g 2σ' dσ'.
    // Reused buffers: every entry is written.
    gt.resize(n, C64::default());
    f.resize(n, C64::default());
    // Zipped slices, not indices: without bounds checks the loops vectorise.
    let motion = inp.h[..n].iter().zip(&inp.hs[..n]);
    for (g, ((&h, &hs), &m)) in gt.iter_mut().zip(motion.zip(&inp.added_mass[..n])) {
        *g = (i_sigma * h + hs) * m;
    }
    let load = inp.h[..n]
        .iter()
        .zip(&inp.area[..n])
        .zip(gt.iter().zip(&grid.sigma[..n]));
    for (fj, ((&h, &a), (&g, &sg))) in f.iter_mut().zip(load) {
        *fj = (h * (-s2 * a) + i_sigma * g) * (2.0 * sg);
    }
    // First C[f], then C[C[f] + G̃], by FFT (O(K log K)); the series are not truncated between
    // the two.
    let t = &grid.transform;
    t.coefficients(f, fft, coeffs);
    t.integral_from_start_into(coeffs, first);
    // Shear at the tail: ∫₀¹ f + G̃(1) (over ρU²L²); every T_n is 1 at the tail.
    let shear_tail = first.iter().fold(C64::default(), |a, &v| a + v) + gt[n - 1];
    t.coefficients(gt, fft, coeffs);
    for (a, b) in first.iter_mut().zip(coeffs.iter()) {
        *a += b;
    }
    times_u_plus_one_into(first, inner);
    t.integral_from_start_into(inner, second);
    t.values(second, fft, dynamic);
    // The raw nose integration at a node from its curvature, I and dynamic part.
    let raw = |hss: C64, i: f64, dy: C64| inp.stiffness * (hss * i) + dy * inp.dynamic;
    let end = raw(inp.hss[n - 1], inp.inertia[n - 1], dynamic[n - 1]);
    let shear = shear_tail * inp.dynamic;
    // Conditioning near the tail: M → 0 there like (L − x)², but the nose integral carries the
    // absolute round-off of everything integrated before it. Subtracting the linear function
    // through the computed end values M(L), M'(L) (both zero analytically, C10) turns the nose
    // integral into the equivalent integral from the tail for x → L, so the muscle activity at
    // the last stations keeps its relative accuracy. It changes M elsewhere only at round-off.
    // The residuals are reported from the raw nose integration.
    moment.resize(n, C64::default());
    let parts = inp.hss[..n]
        .iter()
        .zip(&inp.inertia[..n])
        .zip(&dynamic[..n]);
    for (mj, (((&hss, &i), &dy), &s)) in moment.iter_mut().zip(parts.zip(&grid.s[..n])) {
        *mj = raw(hss, i, dy) - (end + shear * (s - 1.0));
    }
    (end.norm(), shear.norm())
}
