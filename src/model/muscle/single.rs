//! The f32 sampling kernel ([`Precision::Single`](super::Precision::Single), an evaluation's
//! default): the per-phase relations of `double` (eqs. 5–7, S.12, S.13; MODEL.md C7, C15) in
//! single precision, [`SINGLE_BLOCK`] stations per vector, used where every station's
//! max|v_r| is at most [`SINGLE_VELOCITY_LIMIT`](super::SINGLE_VELOCITY_LIMIT).
//!
//! Each lane's moment amplitude is scaled by an exact power of two into f32's range, the
//! samples, sums and maxima are taken in f32 and scaled back in f64; the refinement of the
//! maximum and the outputs are `block`'s, in f64. mu_max and P_musc stay within 1e-6 relative
//! of the f64 kernel (tested; docs/model.md gives the measurements).

use super::block::{block_results, BlockColumns};
use super::dispatch::single_phase_loop;
use super::{HillConstants, PhaseTable, StationResults, SINGLE_BLOCK};

/// The Hill constants of [`kernel_single`], each rounded to f32 once from its f64 value.
#[derive(Debug, Clone, Copy)]
pub(super) struct SingleConstants {
    /// `(p, q)` of `force_ratio` (`double`) when shortening and when lengthening.
    shortening: (f32, f32),
    lengthening: (f32, f32),
}

impl SingleConstants {
    pub(super) fn new(g: f64) -> Self {
        Self {
            shortening: (g as f32, -1.0),
            lengthening: ((-7.56 * g) as f32, (-(13.608 * g + 0.8)) as f32),
        }
    }
}

/// One value per lane of a [`SINGLE_BLOCK`].
pub(super) type Lanes = [f32; SINGLE_BLOCK];

/// `f(l)` for every lane. A plain loop, not `std::array::from_fn`: that one is not always
/// inlined (with one codegen unit it was not), and out of line it is compiled for the baseline
/// CPU, where each `mul_add` in `f` is a call to the C library's `fma` (4.9× slower in all).
#[inline(always)]
fn lanes(mut f: impl FnMut(usize) -> f32) -> Lanes {
    let mut out = [0.0; SINGLE_BLOCK];
    for (l, value) in out.iter_mut().enumerate() {
        *value = f(l);
    }
    out
}

/// `2^y` for `y ≤ 0` in f32: [`exp2_nonpositive`]'s reduction with a degree-6 Chebyshev
/// interpolant of `2^f` on |f| ≤ 1/2 (error 2e-9, below f32's ulp; mpmath `chebyfit`).
/// Arguments below −126 are clamped (the result, ~1e-38, is negligible beside P_fib's 0.01).
///
/// [`exp2_nonpositive`]: super::exp2_nonpositive
#[inline(always)]
pub fn exp2_nonpositive_single(y: f32) -> f32 {
    exp2_single_in_range(if y > -126.0 { y } else { -126.0 })
}

/// [`exp2_nonpositive_single`] for `−126 ≤ y ≤ 0` (no clamp).
#[inline(always)]
fn exp2_single_in_range(y: f32) -> f32 {
    const SHIFT: f32 = 12_582_912.0; // 1.5 · 2^23: y + SHIFT rounds y to an integer
    let t = y + SHIFT;
    let n = t - SHIFT;
    let f = y - n;
    const C: [f32; 7] = [
        1.0,
        std::f32::consts::LN_2, // the fit rounds to it
        0.240_226_5,
        0.055_503_27,
        0.009_618_057,
        0.001_340_043,
        0.000_154_614_44,
    ];
    let f2 = f * f;
    let q0 = C[3].mul_add(f, C[2]).mul_add(f2, C[1].mul_add(f, C[0]));
    let q1 = C[6].mul_add(f2, C[5].mul_add(f, C[4]));
    let p = q1.mul_add(f2 * f2, q0);
    // 2^n from the exponent bits: the low bits of t hold n + 1.5·2^23.
    let bits = (t.to_bits().wrapping_sub(SHIFT.to_bits()).wrapping_add(127)) << 23;
    p * f32::from_bits(bits)
}

/// [`kernel`] in f32 for a block of lanes: `(|M| F0/F_fib, |M| P_fib/(F_fib v_max))`.
/// Written stage by stage, each stage a loop over the lanes that LLVM compiles to one vector
/// instruction: as one loop body per lane (the form of [`kernel`]) it was left scalar at
/// eight lanes, and the whole evaluation ran 3× slower.
///
/// Its inputs have |v| ≤ [`SINGLE_VELOCITY_LIMIT`] (and for f32's rounding a little more),
/// so two of [`kernel`]'s guards cannot act and are left out: the denominator `1 + q v` is at
/// least `1 − 0.75` (its floor of 1e-300 is for v_r ≥ 1), and the exp's argument is above
/// −0.75·23·log₂e ≈ −25 (its clamp is at −126). The same bits either way. The cap of
/// `F0/F_fib` at 1e12 can act for a huge G and stays.
///
/// [`kernel`]: super::double::kernel
/// [`SINGLE_VELOCITY_LIMIT`]: super::SINGLE_VELOCITY_LIMIT
#[inline(always)]
pub(super) fn kernel_single(m: &Lanes, w: &Lanes, k: &SingleConstants) -> (Lanes, Lanes) {
    const SIGN: u32 = 1 << 31;
    let v = lanes(|l| f32::from_bits(w[l].to_bits() ^ (m[l].to_bits() & SIGN)));
    let (ps, qs) = k.shortening;
    let (pl, ql) = k.lengthening;
    let p = lanes(|l| if v[l] >= 0.0 { ps } else { pl });
    let q = lanes(|l| if v[l] >= 0.0 { qs } else { ql });
    let den = lanes(|l| q[l].mul_add(v[l], 1.0));
    let ratio = lanes(|l| p[l].mul_add(v[l], 1.0) / den[l]);
    let inv_f = lanes(|l| if ratio[l] < 1e12 { ratio[l] } else { 1e12 });
    // e^{−8v} or e^{23v} as one 2^y (see [`kernel`]).
    const A: f32 = (7.5 * std::f64::consts::LOG2_E) as f32;
    const B: f32 = (15.5 * std::f64::consts::LOG2_E) as f32;
    let e = lanes(|l| exp2_single_in_range(v[l] * (A - B.copysign(v[l]))));
    let power = lanes(|l| {
        if v[l] >= 0.0 {
            (-0.16f32).mul_add(e[l], 0.23)
        } else {
            0.06f32.mul_add(e[l], (-0.11f32).mul_add(v[l], 0.01))
        }
    });
    let mu = lanes(|l| m[l].abs() * inv_f[l]);
    let weighted = lanes(|l| mu[l] * power[l]);
    (mu, weighted)
}

/// `(2^-k, 2^k)` with `2^k ≤ max(|a|, |b|) < 2^{k+1}` (k clamped to ±1022; 1 for zero):
/// scaling by it is exact and brings a finite normal amplitude to [1, 2) (a subnormal one to
/// below 1, still far inside f32's range).
#[inline(always)]
pub(super) fn binary_scale(a: f64, b: f64) -> (f64, f64) {
    const EXPONENT: u64 = 0x7ff << 52;
    const LARGEST: f64 = f64::from_bits(2045 << 52); // 2^1022
    let magnitude = a.abs().max(b.abs());
    // 2^k from the exponent bits alone (0 for a subnormal, ∞ for ∞ or NaN), clamped by f64
    // selects: AVX2 has no 64-bit integer min or max, and as integers the lanes ran scalar.
    let power = f64::from_bits(magnitude.to_bits() & EXPONENT);
    let power = if power > f64::MIN_POSITIVE {
        power
    } else {
        f64::MIN_POSITIVE
    };
    let power = if power < LARGEST { power } else { LARGEST };
    let power = if magnitude == 0.0 { 1.0 } else { power };
    // 2^-k: the biased exponent e becomes 2046 − e.
    (f64::from_bits((2046 << 52) - power.to_bits()), power)
}

/// [`sample_block`] in f32, [`SINGLE_BLOCK`] stations per block. Each lane's moment is
/// scaled by a power of two into [1, 2) before rounding to f32, so the f32 samples have full
/// relative precision whatever the swimmer's size; the sums, the first maximum and the
/// parabola scale back exactly in f64.
///
/// [`sample_block`]: super::double::sample_block
#[inline(always)]
pub(super) fn sample_block_single(
    block: BlockColumns<'_, SINGLE_BLOCK>,
    hc: &HillConstants,
    constants: &SingleConstants,
    phases: &PhaseTable,
    scratch: &mut [f32],
    out: StationResults<'_>,
) {
    const B: usize = SINGLE_BLOCK;
    let n = phases.len();
    let (coef, mu) = scratch[..(n + 4) * B].split_at_mut(4 * B);
    let (mut scale, mut unscale) = ([1.0f64; B], [1.0f64; B]);
    for l in 0..B {
        (scale[l], unscale[l]) = binary_scale(block.moment_re[l], block.moment_im[l]);
    }
    for l in 0..B {
        let (mr, mi, scale) = (block.moment_re[l], block.moment_im[l], scale[l]);
        coef[l] = (mr * scale) as f32;
        coef[B + l] = (mi * scale) as f32;
        coef[2 * B + l] = block.velocity_re[l] as f32;
        coef[3 * B + l] = block.velocity_im[l] as f32;
    }
    let (sum, best_k) = single_phase_loop(coef, phases, constants, mu);
    let mut power_sum = [0.0; B];
    for l in 0..B {
        power_sum[l] = sum[l] as f64 * unscale[l];
    }
    // As rows, so that a gather checks only the phase against the row count.
    let (rows, _) = mu.as_chunks::<B>();
    let sample = |k: usize, l: usize| rows[k][l] as f64 * unscale[l];
    block_results(&block, hc, phases, best_k, power_sum, sample, out);
}

#[inline(always)]
pub(super) fn single_phase_loop_kernel(
    coef: &[f32],
    phases: &PhaseTable,
    constants: &SingleConstants,
    mu: &mut [f32],
) -> Lanes {
    const B: usize = SINGLE_BLOCK;
    let n = phases.len();
    let row = |r: usize| -> &Lanes { coef[r * B..r * B + B].try_into().unwrap() };
    let (mr, mi, wr, wi) = (row(0), row(1), row(2), row(3));
    // One running sum per lane in f32 (positive terms: ~3e-7 at most over 32; Kahan's sum
    // halved the error and cost 8 % of the sampling; an f64 sum broke the vectorisation).
    let mut sum = [0.0f32; B];
    let (cos, sin) = (&phases.cos_single[..n], &phases.sin_single[..n]);
    let mu = &mut mu[..n * B];
    for k in 0..n {
        let (c, s) = (cos[k], sin[k]);
        let m = lanes(|l| mr[l].mul_add(c, -(mi[l] * s)));
        let w = lanes(|l| wr[l].mul_add(c, -(wi[l] * s)));
        let (value, power) = kernel_single(&m, &w, constants);
        mu[k * B..k * B + B].copy_from_slice(&value);
        for l in 0..B {
            sum[l] += power[l];
        }
    }
    sum
}

/// [`first_maxima`] of f32 rows of [`SINGLE_BLOCK`] as AVX2 intrinsics: the same strict `>`
/// (NaN is never better, ties keep the first), so the same phases. LLVM split the generic form
/// into two 4-lane halves, 13 instructions per row; this is 5.
///
/// [`first_maxima`]: super::block::first_maxima
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) unsafe fn first_maxima_single_avx2(rows: &[f32]) -> [usize; SINGLE_BLOCK] {
    use std::arch::x86_64::{
        _mm256_add_epi32, _mm256_blendv_epi8, _mm256_blendv_ps, _mm256_castps_si256, _mm256_cmp_ps,
        _mm256_loadu_ps, _mm256_set1_epi32, _mm256_set1_ps, _mm256_setzero_si256,
        _mm256_storeu_si256, _CMP_GT_OQ,
    };
    let mut best = _mm256_set1_ps(f32::NEG_INFINITY);
    let mut best_k = _mm256_setzero_si256();
    let mut k = _mm256_setzero_si256();
    let one = _mm256_set1_epi32(1);
    let (rows, _) = rows.as_chunks::<SINGLE_BLOCK>();
    for row in rows {
        // SAFETY: a row holds SINGLE_BLOCK = 8 f32.
        let value = unsafe { _mm256_loadu_ps(row.as_ptr()) };
        let better = _mm256_cmp_ps::<_CMP_GT_OQ>(value, best);
        best = _mm256_blendv_ps(best, value, better);
        best_k = _mm256_blendv_epi8(best_k, k, _mm256_castps_si256(better));
        k = _mm256_add_epi32(k, one);
    }
    let mut phases = [0u32; SINGLE_BLOCK];
    // SAFETY: phases holds 8 u32.
    unsafe { _mm256_storeu_si256(phases.as_mut_ptr().cast(), best_k) };
    phases.map(|k| k as usize)
}
