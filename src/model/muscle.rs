//! Hill-type muscle model (paper §2(d), eqs. 5–7; ESM 3.2, S.12, S.13; MODEL.md C7, C8, C15).
//!
//! At a station x with bending moment `M(t) = Re[M̂ e^{iωt}]` and curvature rate
//! `∂t h''(t) = Re[iωH'' e^{iωt}]`:
//! * muscle force `F_musc = M/(b/2)` (positive: right side active, C7),
//! * contraction velocity (eq. 5, positive = shortening) `v = sgn(M)(b/2)∂t h''`, `v_r = v/v_max`,
//! * active fraction (eq. 6) `μ = F_musc/(F_fib(v_r) A_m)` with `A_m = μ0 A/2`,
//! * metabolic power per length `P_musc = A_m|μ|P_fib = |F_musc| P_fib/F_fib` (C7).
//!
//! `|μ|(t)` and `P_musc(t)` have period T/2 (both M and ∂t h'' change sign after half a
//! period), so only half the phases are sampled. `|μ|` has kinks where `v` changes sign (S.12
//! has a slope jump at `v_r = 0`); the exact kink times are candidates for its maximum (C15).
//!
//! The phase samples are computed in f64 ([`Precision::Double`], C15 as written) or in f32
//! ([`Precision::Single`], eight stations per vector, an evaluation's default) where
//! max|v_r| ≤ 0.75: within 1e-6 relative of f64 for mu_max and P_musc, where issue 2 allows
//! 1e-4 (docs/model.md).

use nalgebra::Complex;
use std::f64::consts::PI;

type C64 = Complex<f64>;

/// Hill's force–velocity relation `F_fib/F0` (S.12), `v_r > 0` shortening. Extrapolated as
/// written beyond `|v_r| = 1` and floored at `1e-12` (C8).
#[inline]
pub fn hill_force(v_r: f64, g: f64) -> f64 {
    let f = if v_r >= 0.0 {
        (1.0 - v_r) / (1.0 + g * v_r)
    } else {
        1.8 - 0.8 * (1.0 + v_r) / (1.0 - 7.56 * g * v_r)
    };
    f.max(1e-12)
}

/// Metabolic power of a fibre `P_fib/(F0 v_max)` (S.13), per unit fibre volume (C7).
#[inline]
pub fn hill_power(v_r: f64) -> f64 {
    if v_r >= 0.0 {
        0.23 - 0.16 * (-8.0 * v_r).exp()
    } else {
        0.01 - 0.11 * v_r + 0.06 * (23.0 * v_r).exp()
    }
}

/// Local mechanical efficiency of a fibre at constant velocity, `v_r F_fib/P_fib` (dimensionless).
pub fn instantaneous_efficiency(v_r: f64, g: f64) -> f64 {
    v_r * hill_force(v_r, g) / hill_power(v_r)
}

/// Maximum over the cycle-averaged local efficiency `η_M' = mean(P_mech)/mean(P_musc)` the model
/// allows for a sinusoidal moment and curvature rate (ESM 3.3), over the amplitude ratio
/// `k = max|v_r| ∈ (0, 1]` and the phase lag Δ between moment and curvature rate. Returns
/// `(η_max, k, Δ)`. Used to check the ESM's 44.6 %.
pub fn maximum_local_efficiency(g: f64) -> (f64, f64, f64) {
    // mean over θ ∈ (−π/2, π/2) (where M > 0) by a fine midpoint rule.
    let eta = |k: f64, delta: f64| -> f64 {
        let n = 4000;
        let (mut mech, mut musc) = (0.0, 0.0);
        for i in 0..n {
            let theta = -0.5 * PI + PI * (i as f64 + 0.5) / n as f64;
            let m = theta.cos();
            let v = k * (theta + delta).cos();
            mech += m * v;
            musc += m * hill_power(v) / hill_force(v, g);
        }
        mech / musc
    };
    let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
    for ik in 1..=100 {
        let k = ik as f64 / 100.0;
        for id in -40..=40 {
            let d = id as f64 * PI / 80.0;
            let e = eta(k, d);
            if e > best.0 {
                best = (e, k, d);
            }
        }
    }
    // Local refinement by coordinate search.
    let (mut e, mut k, mut d) = best;
    let mut step = (0.01, PI / 80.0);
    for _ in 0..60 {
        let mut improved = false;
        for (dk, dd) in [(step.0, 0.0), (-step.0, 0.0), (0.0, step.1), (0.0, -step.1)] {
            let (kk, dn) = ((k + dk).clamp(1e-6, 1.0), d + dd);
            let en = eta(kk, dn);
            if en > e {
                (e, k, d) = (en, kk, dn);
                improved = true;
            }
        }
        if !improved {
            step = (step.0 * 0.5, step.1 * 0.5);
        }
    }
    (e, k, d)
}

/// Per-station scales: everything the muscle sampling needs at one x.
#[derive(Debug, Clone, Copy, Default)]
pub struct Station {
    /// Complex amplitude of the bending moment M̂ [N m].
    pub moment: C64,
    /// Complex amplitude of the curvature rate iωH'' [1/(m s)].
    pub curvature_rate: C64,
    /// Half width b/2 \[m\].
    pub half_width: f64,
    /// Muscle area per side A_m = μ0 A/2 \[m²\].
    pub muscle_area: f64,
}

impl Station {
    /// `(b/2)·iωH''/v_max`: the amplitude of the contraction velocity over v_max before the sign
    /// of M (eq. 5).
    #[inline(always)]
    pub fn velocity(&self, v_max: f64) -> C64 {
        self.curvature_rate * (self.half_width / v_max)
    }
}

/// Constants of the Hill model used in the sampling.
#[derive(Debug, Clone, Copy)]
pub struct HillConstants {
    /// F0 [N/m²].
    pub f0: f64,
    /// v_max [1/s].
    pub v_max: f64,
    /// G of S.12.
    pub g: f64,
}

/// Sampled muscle quantities at one station.
#[derive(Debug, Clone, Copy, Default)]
pub struct StationMuscle {
    /// max_t |μ| (samples, kinks, parabola; C15).
    pub mu_max: f64,
    /// Period mean of P_musc [W/m] (periodic trapezoidal rule, C15).
    pub p_musc: f64,
    /// Period mean of P_mech = M ∂t h'' [W/m] (exact, C7).
    pub p_mech: f64,
    /// max_t |v_r| = (b/2)ω|H''|/v_max (exact, C15).
    pub vr_max: f64,
    /// The local muscle efficiency P_mech/P_musc (0 where P_musc ≤ 0).
    pub efficiency: f64,
}

/// Phase tables for a half period: `cos φ_k`, `sin φ_k`, `φ_k = 2πk/Nt`, `k < Nt/2`.
#[derive(Debug, Clone)]
pub struct PhaseTable {
    pub n_full: usize,
    pub cos: Vec<f64>,
    pub sin: Vec<f64>,
    /// `cos` and `sin` rounded to f32 (for [`Precision::Single`]).
    pub cos_single: Vec<f32>,
    pub sin_single: Vec<f32>,
}

impl PhaseTable {
    pub fn new(n_full: usize) -> Self {
        let n_half = n_full.div_ceil(2).max(1);
        let n = if n_full.is_multiple_of(2) {
            n_half
        } else {
            n_full
        };
        let phi = |k: usize| 2.0 * PI * k as f64 / n_full as f64;
        let cos: Vec<f64> = (0..n).map(|k| phi(k).cos()).collect();
        let sin: Vec<f64> = (0..n).map(|k| phi(k).sin()).collect();
        Self {
            n_full,
            cos_single: cos.iter().map(|&c| c as f32).collect(),
            sin_single: sin.iter().map(|&s| s as f32).collect(),
            cos,
            sin,
        }
    }

    /// Number of stored phases.
    pub fn len(&self) -> usize {
        self.cos.len()
    }

    /// Never true: a table holds at least one phase.
    pub fn is_empty(&self) -> bool {
        self.cos.is_empty()
    }

    /// Whether only half a period is stored (Nt even).
    pub fn is_half(&self) -> bool {
        self.cos.len() < self.n_full
    }
}

/// `2^y` for `y ≤ 0`, written without branches so that loops over phases vectorise:
/// `y = n + f` with `n` the nearest integer (so `f = y − n` is exact and `|f| ≤ 1/2`), a
/// degree-11 polynomial for `2^f` and `2^n` from the exponent bits. Agrees with the C library's
/// `exp2` to a few ulp (tested); arguments below −1022 are clamped (the result is then
/// ~2e-308, negligible here). Taking `e^x` as `2^{x log₂e}` with `log₂e` folded into the
/// caller's constants needs no Cody–Waite reduction: three fewer multiply–adds per sample.
#[inline(always)]
pub fn exp2_nonpositive(y: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52: y + SHIFT rounds y to an integer
    let y = at_least(y, -1022.0);
    let t = y + SHIFT;
    let n = t - SHIFT;
    let f = y - n;
    // 2^f on |f| ≤ 1/2 by the degree-11 Chebyshev interpolant (near-minimax, error 3e-18;
    // mpmath `chebyfit` at 50 digits, coefficients rounded to f64), evaluated in pairs
    // (a dependency chain of depth 5 instead of 11).
    const C: [f64; 12] = [
        1.0,
        std::f64::consts::LN_2, // the fit rounds to it
        0.24022650695910158,
        0.055504108664821625,
        0.009618129107587256,
        0.001333355814640647,
        0.00015403530463724353,
        1.5252733841556773e-5,
        1.3215432535912375e-6,
        1.0178057087733941e-7,
        7.074194297288521e-9,
        4.4558179083360645e-10,
    ];
    let f2 = f * f;
    let f4 = f2 * f2;
    let pair = |a: f64, b: f64| b.mul_add(f, a);
    let q0 = pair(C[2], C[3]).mul_add(f2, pair(C[0], C[1]));
    let q1 = pair(C[6], C[7]).mul_add(f2, pair(C[4], C[5]));
    let q2 = pair(C[10], C[11]).mul_add(f2, pair(C[8], C[9]));
    let p = q2.mul_add(f4, q1).mul_add(f4, q0);
    // 2^n: n is an integer in [−1022, 0]; the low bits of t hold n + 1.5·2^52.
    let bits = ((t.to_bits() as i64 - SHIFT.to_bits() as i64 + 1023) as u64) << 52;
    p * f64::from_bits(bits)
}

/// `Re((a + ib) e^{iφ}) = a cos φ − b sin φ`, as one fused multiply–add (the same bits wherever
/// a phase value is computed: the loops and the recomputed neighbours of a maximum).
#[inline(always)]
fn at_phase(a: f64, b: f64, cos: f64, sin: f64) -> f64 {
    a.mul_add(cos, -(b * sin))
}

/// `max(x, lo)` as one instruction (x86 `maxpd`): `lo` if `x` is NaN.
#[inline(always)]
fn at_least(x: f64, lo: f64) -> f64 {
    if x > lo {
        x
    } else {
        lo
    }
}

/// `min(x, hi)` as one instruction (x86 `minpd`): `hi` if `x` is NaN.
#[inline(always)]
fn at_most(x: f64, hi: f64) -> f64 {
    if x < hi {
        x
    } else {
        hi
    }
}

/// The shared first half of [`kernel`] and [`kernel_mu`], from `M` and `w = (b/2)∂t h''/v_max`
/// (the station's scale is folded into the rate's amplitude, [`Station::velocity`]):
/// `v = sgn(M) w`, whether it is shortening, and `F0/F_fib = (1 + p v)/(1 + q v)` (S.12
/// rearranged, both branches as one rational function; the floor of C8 becomes a cap of 1e12,
/// which also covers `1 + q v ≤ 0`, i.e. `v_r ≥ 1`).
#[inline(always)]
fn force_ratio(m: f64, w: f64, g: f64) -> (f64, bool, f64) {
    // sgn(M) by the sign bit: at M = ±0 both outputs of the kernel are 0 either way.
    const SIGN: u64 = 1 << 63;
    let v = f64::from_bits(w.to_bits() ^ (m.to_bits() & SIGN));
    let shortening = v >= 0.0;
    let p = if shortening { g } else { -7.56 * g };
    let q = if shortening {
        -1.0
    } else {
        -(13.608 * g + 0.8)
    };
    let den = q.mul_add(v, 1.0);
    let inv_f = at_most(p.mul_add(v, 1.0) / at_least(den, 1e-300), 1e12);
    (v, shortening, inv_f)
}

/// Per-phase muscle kernel: `(|M|/F_fib·F0, |M| P_fib/(F_fib v_max))`, selected without
/// branches.
#[inline(always)]
fn kernel(m: f64, w: f64, g: f64) -> (f64, f64) {
    let (v, shortening, inv_f) = force_ratio(m, w, g);
    // One exp for both branches: e^{−8 v} when shortening, e^{23 v} when lengthening, i.e.
    // 2^{v (7.5 − 15.5 sgn v) log₂e} (at v = ±0 both give 1).
    const A: f64 = 7.5 * std::f64::consts::LOG2_E;
    const B: f64 = 15.5 * std::f64::consts::LOG2_E;
    let e = exp2_nonpositive(v * (A - B.copysign(v)));
    let power = if shortening {
        (-0.16f64).mul_add(e, 0.23)
    } else {
        0.06f64.mul_add(e, (-0.11f64).mul_add(v, 0.01))
    };
    let mu = m.abs() * inv_f;
    (mu, mu * power)
}

/// `|M|/F_fib·F0` alone: the first half of [`kernel`] (no exp), with the same operations so that
/// both give the same bits.
#[inline(always)]
fn kernel_mu(m: f64, w: f64, g: f64) -> f64 {
    m.abs() * force_ratio(m, w, g).2
}

/// Number of independent partial sums/maxima: fixed in the source (not left to the vectoriser),
/// so the scalar and AVX2 builds add in the same order and give the same bits.
const LANES: usize = 4;

/// `Σ v` as [`LANES`] interleaved partial sums, combined pairwise.
#[cfg(test)]
#[inline(always)]
fn lane_sum(v: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    let chunks = v.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for l in 0..LANES {
            acc[l] += c[l];
        }
    }
    for (l, &x) in rest.iter().enumerate() {
        acc[l] += x;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// `max v` (≥ 0) by [`LANES`] partial maxima.
#[inline(always)]
fn lane_max(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; LANES];
    let chunks = v.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for l in 0..LANES {
            acc[l] = acc[l].max(c[l]);
        }
    }
    for (l, &x) in rest.iter().enumerate() {
        acc[l] = acc[l].max(x);
    }
    acc[0].max(acc[1]).max(acc[2].max(acc[3]))
}

/// Index and value of the first maximum of `v` (`(0, −∞)` if no value exceeds −∞; NaN is
/// never chosen), by [`LANES`] running maxima with their indices (as f64, so the selects
/// vectorise): `position(max)` mispredicts its exit at a random place on every call, and a
/// single running maximum is a serial chain with a branch.
#[inline(always)]
pub(super) fn lane_argmax(v: &[f64]) -> (usize, f64) {
    let mut best = [f64::NEG_INFINITY; LANES];
    let mut index = [0.0f64; LANES];
    let chunks = v.chunks_exact(LANES);
    let rest = chunks.remainder();
    for (c, chunk) in chunks.enumerate() {
        for l in 0..LANES {
            let k = (c * LANES + l) as f64;
            let better = chunk[l] > best[l];
            best[l] = if better { chunk[l] } else { best[l] };
            index[l] = if better { k } else { index[l] };
        }
    }
    let full = v.len() - rest.len();
    for (l, &x) in rest.iter().enumerate() {
        if x > best[l] {
            best[l] = x;
            index[l] = (full + l) as f64;
        }
    }
    // Largest value; on ties the smallest index (the first occurrence).
    let mut k = 0;
    for l in 1..LANES {
        if best[l] > best[k] || (best[l] == best[k] && index[l] < index[k]) {
            k = l;
        }
    }
    (index[k] as usize, best[k])
}

/// The per-phase kernel over a table: `mu[i]`, `power[i]` ([`kernel`]) and `Σ power` (the
/// maximum comes from [`lane_argmax`] over `mu`).
#[cfg(test)]
#[inline(always)]
fn phase_loop_kernel(
    cos: &[f64],
    sin: &[f64],
    k: [f64; 5],
    mu: &mut [f64],
    power: &mut [f64],
) -> f64 {
    let [mr, mi, wr, wi, g] = k;
    let n = mu.len();
    let (cos, sin, power) = (&cos[..n], &sin[..n], &mut power[..n]);
    for i in 0..n {
        let (c, s) = (cos[i], sin[i]);
        let m = at_phase(mr, mi, c, s);
        let w = at_phase(wr, wi, c, s);
        let (a, p) = kernel(m, w, g);
        mu[i] = a;
        power[i] = p;
    }
    lane_sum(power)
}

/// `max_i |μ|` over a table ([`kernel_mu`]), `mu` as scratch.
#[inline(always)]
fn mu_loop_kernel(cos: &[f64], sin: &[f64], k: [f64; 5], mu: &mut [f64]) -> f64 {
    let [mr, mi, wr, wi, g] = k;
    let n = mu.len();
    let (cos, sin) = (&cos[..n], &sin[..n]);
    for i in 0..n {
        let (c, s) = (cos[i], sin[i]);
        mu[i] = kernel_mu(at_phase(mr, mi, c, s), at_phase(wr, wi, c, s), g);
    }
    lane_max(mu)
}

/// Whether the AVX2 builds of the loops may be used (checked once per call; the check is a
/// cached load).
#[inline(always)]
fn use_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The loop of [`station_mu_max_dense`], dispatched like [`sample_station_columns`].
fn mu_loop(cos: &[f64], sin: &[f64], k: [f64; 5], mu: &mut [f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { mu_loop_avx2(cos, sin, k, mu) };
    }
    mu_loop_kernel(cos, sin, k, mu)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn mu_loop_avx2(cos: &[f64], sin: &[f64], k: [f64; 5], mu: &mut [f64]) -> f64 {
    mu_loop_kernel(cos, sin, k, mu)
}

/// `|M|/F_fib·F0` and `|M| P_fib/(F_fib v_max)` at one phase (reference form, for tests).
#[cfg(test)]
fn sample(st: &Station, hc: &HillConstants, c: f64, s: f64) -> (f64, f64) {
    let m = st.moment.re * c - st.moment.im * s;
    let rate = st.curvature_rate.re * c - st.curvature_rate.im * s;
    let v_r = m.signum() * st.half_width * rate / hc.v_max;
    let f = hill_force(v_r, hc.g);
    let am = m.abs();
    (am / f, am * hill_power(v_r) / f)
}

/// `|Re(M̂ e^{iφ})|` at the kink phase, where the curvature rate `Re(V̂ e^{iφ})` vanishes:
/// `e^{iφ} = ±i conj(V̂)/|V̂|`, so the value is `|Im(M̂ conj V̂)|/|V̂|` (no trigonometry).
fn kink_moment(st: &Station) -> f64 {
    let v = st.curvature_rate;
    let n2 = v.norm_sqr();
    if n2 == 0.0 {
        return 0.0;
    }
    (st.moment * v.conj()).im.abs() / n2.sqrt()
}

/// The arithmetic of the phase samples (C15: 127 stations × 32 phases, half of an
/// evaluation's time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// f64, four stations per vector: C15 as written, the reference.
    Double,
    /// f32, eight stations per vector (an evaluation's default): each moment amplitude is
    /// scaled by a power of two into f32's range, the sums and maxima are taken in f32 and
    /// scaled back in f64. Used where every station's max|v_r| is at most
    /// [`SINGLE_VELOCITY_LIMIT`] (else the call is sampled in f64): mu_max and P_musc are then
    /// within 1e-6 relative of [`Precision::Double`] (measured: 4.4e-7 and 5.5e-7 on random
    /// stations, the f32 phase sum being half of the latter; issue 2 allows 1e-4).
    Single,
}

/// Largest max|v_r| = |ŵ| ([`Station::velocity`]) that [`Precision::Single`] samples in f32.
/// F_fib ∝ 1 − v_r when shortening, and v_r carries f32's rounding of the phase and the
/// amplitudes (~6e-8): near v_r = 1 that is amplified without bound (1.6e-4 at max|v_r| ≤ 1.2,
/// measured), at v_r ≤ 0.75 by 3× at most. Optimised swimmers have max|v_r| ≤ 0.22
/// (`tests/golden/optimised.json`).
pub const SINGLE_VELOCITY_LIMIT: f64 = 0.75;

// kernel_single leaves out the guards that this limit makes idle (see there).
const _: () = assert!(SINGLE_VELOCITY_LIMIT <= 0.75);

/// Reused buffers of [`sample_station_columns`] (sized on use).
#[derive(Debug, Clone, Default)]
pub struct SampleScratch {
    double: Vec<f64>,
    single: Vec<f32>,
    columns: StationColumns,
}

/// The stations of one [`sample_station_columns`] call as columns (a structure of arrays), padded
/// with zero stations (no moment, no motion) to whole blocks, so that a block's values for
/// its lanes are one vector load each (read station by station, the lanes' set-up and results
/// were scalar code and cost a third of the sampling).
#[derive(Debug, Clone, Default)]
struct StationColumns {
    moment_re: Vec<f64>,
    moment_im: Vec<f64>,
    rate_re: Vec<f64>,
    rate_im: Vec<f64>,
    /// ŵ of [`Station::velocity`].
    velocity_re: Vec<f64>,
    velocity_im: Vec<f64>,
    half_width: Vec<f64>,
    muscle_area: Vec<f64>,
}

impl StationColumns {
    #[inline(always)]
    fn fill(&mut self, stations: &[Station], hc: &HillConstants) {
        let len = stations.len().div_ceil(SINGLE_BLOCK) * SINGLE_BLOCK;
        #[inline(always)]
        fn column_of(
            column: &mut Vec<f64>,
            stations: &[Station],
            len: usize,
            f: impl Fn(&Station) -> f64,
        ) {
            column.clear();
            column.extend(stations.iter().map(f));
            column.resize(len, 0.0);
        }
        column_of(&mut self.moment_re, stations, len, |st| st.moment.re);
        column_of(&mut self.moment_im, stations, len, |st| st.moment.im);
        column_of(&mut self.rate_re, stations, len, |st| st.curvature_rate.re);
        column_of(&mut self.rate_im, stations, len, |st| st.curvature_rate.im);
        column_of(&mut self.half_width, stations, len, |st| st.half_width);
        column_of(&mut self.muscle_area, stations, len, |st| st.muscle_area);
        self.velocity_re.resize(len, 0.0);
        self.velocity_im.resize(len, 0.0);
        // Station::velocity, column by column (the same operations).
        let velocity = self.velocity_re.iter_mut().zip(self.velocity_im.iter_mut());
        let rate = self.rate_re.iter().zip(&self.rate_im).zip(&self.half_width);
        for ((wr, wi), ((&vr, &vi), &half_width)) in velocity.zip(rate) {
            let t = half_width / hc.v_max;
            *wr = vr * t;
            *wi = vi * t;
        }
    }

    /// Whether [`Precision::Single`] may sample these stations (see
    /// [`SINGLE_VELOCITY_LIMIT`]; the padding passes).
    /// (`&`, not `&&`: no branches, so the loop vectorises.)
    #[inline(always)]
    fn single_precision_suffices(&self) -> bool {
        const LIMIT: f64 = SINGLE_VELOCITY_LIMIT * SINGLE_VELOCITY_LIMIT;
        let velocity = self.velocity_re.iter().zip(&self.velocity_im);
        let moment = self.moment_re.iter().zip(&self.moment_im);
        let mut ok = true;
        for ((&wr, &wi), (&mr, &mi)) in velocity.zip(moment) {
            ok &= (wr * wr + wi * wi <= LIMIT) & mr.is_finite() & mi.is_finite();
        }
        ok
    }

    /// The columns of the block of `B` stations from station `start`.
    #[inline(always)]
    fn block<const B: usize>(&self, start: usize) -> BlockColumns<'_, B> {
        fn lanes<const B: usize>(column: &[f64], start: usize) -> &[f64; B] {
            column[start..start + B].try_into().unwrap()
        }
        BlockColumns {
            moment_re: lanes(&self.moment_re, start),
            moment_im: lanes(&self.moment_im, start),
            rate_re: lanes(&self.rate_re, start),
            rate_im: lanes(&self.rate_im, start),
            velocity_re: lanes(&self.velocity_re, start),
            velocity_im: lanes(&self.velocity_im, start),
            half_width: lanes(&self.half_width, start),
            muscle_area: lanes(&self.muscle_area, start),
        }
    }
}

/// One block's lanes of [`StationColumns`].
#[derive(Clone, Copy)]
struct BlockColumns<'a, const B: usize> {
    moment_re: &'a [f64; B],
    moment_im: &'a [f64; B],
    rate_re: &'a [f64; B],
    rate_im: &'a [f64; B],
    velocity_re: &'a [f64; B],
    velocity_im: &'a [f64; B],
    half_width: &'a [f64; B],
    muscle_area: &'a [f64; B],
}

/// Sample one station (C15): max |μ| (samples, the exact kink, and a parabola through the
/// three samples around the sampled maximum when no kink lies between them) and the mean
/// powers.
pub fn sample_station(
    st: &Station,
    hc: &HillConstants,
    phases: &PhaseTable,
    precision: Precision,
    scratch: &mut SampleScratch,
) -> StationMuscle {
    let mut out = [StationMuscle::default()];
    sample_stations(
        std::slice::from_ref(st),
        hc,
        phases,
        precision,
        scratch,
        &mut out,
    );
    out[0]
}

/// [`sample_station`] for every station of `stations` into `out` (a convenience form of
/// [`sample_station_columns`], which the evaluation uses).
pub fn sample_stations(
    stations: &[Station],
    hc: &HillConstants,
    phases: &PhaseTable,
    precision: Precision,
    scratch: &mut SampleScratch,
    out: &mut [StationMuscle],
) {
    let mut columns = OwnedResults::new(stations.len());
    sample_station_columns(stations, hc, phases, precision, scratch, columns.results());
    columns.write_to(&mut out[..stations.len()]);
}

/// Columns behind a [`StationResults`], owned (for the record form and the tests).
struct OwnedResults {
    stations: usize,
    values: Vec<f64>,
}

impl OwnedResults {
    fn new(stations: usize) -> Self {
        Self {
            stations,
            values: vec![0.0; 5 * stations],
        }
    }

    fn results(&mut self) -> StationResults<'_> {
        let n = self.stations;
        let (mu_max, rest) = self.values.split_at_mut(n);
        let (p_musc, rest) = rest.split_at_mut(n);
        let (p_mech, rest) = rest.split_at_mut(n);
        let (vr_max, efficiency) = rest.split_at_mut(n);
        StationResults {
            mu_max,
            p_musc,
            p_mech,
            vr_max,
            efficiency,
        }
    }

    fn write_to(&self, out: &mut [StationMuscle]) {
        let n = self.stations;
        for (j, o) in out[..n].iter_mut().enumerate() {
            let v = |c: usize| self.values[c * n + j];
            *o = StationMuscle {
                mu_max: v(0),
                p_musc: v(1),
                p_mech: v(2),
                vr_max: v(3),
                efficiency: v(4),
            };
        }
    }
}

/// Where [`sample_station_columns`] writes: one column per quantity of [`StationMuscle`],
/// each as long as the stations.
#[derive(Debug)]
pub struct StationResults<'a> {
    /// [`StationMuscle::mu_max`] of each station.
    pub mu_max: &'a mut [f64],
    /// [`StationMuscle::p_musc`] [W/m].
    pub p_musc: &'a mut [f64],
    /// [`StationMuscle::p_mech`] [W/m].
    pub p_mech: &'a mut [f64],
    /// [`StationMuscle::vr_max`].
    pub vr_max: &'a mut [f64],
    /// [`StationMuscle::efficiency`].
    pub efficiency: &'a mut [f64],
}

impl StationResults<'_> {
    /// Stations `start..start + len` (the columns' own length where shorter).
    #[inline(always)]
    fn block(&mut self, start: usize, len: usize) -> StationResults<'_> {
        let end = (start + len).min(self.mu_max.len());
        StationResults {
            mu_max: &mut self.mu_max[start..end],
            p_musc: &mut self.p_musc[start..end],
            p_mech: &mut self.p_mech[start..end],
            vr_max: &mut self.vr_max[start..end],
            efficiency: &mut self.efficiency[start..end],
        }
    }

    /// Writes the lanes of a block (the first `self`'s length of them).
    #[inline(always)]
    fn store<const B: usize>(self, lanes: [&[f64; B]; 5]) {
        let columns = [
            self.mu_max,
            self.p_musc,
            self.p_mech,
            self.vr_max,
            self.efficiency,
        ];
        for (column, values) in columns.into_iter().zip(lanes) {
            // LLVM makes this a call to memcpy (even a whole block's fixed-size copy, merged
            // with the short block's): five calls per block, 0.6 % of the instructions.
            column.copy_from_slice(&values[..column.len()]);
        }
    }
}

/// [`sample_station`] for every station of `stations`, into columns. An AVX2+FMA build of the
/// same code is chosen at run time where the CPU has it; every fused multiply–add is an
/// explicit `mul_add` (correctly rounded in both builds) and sums are in source order, so both
/// give identical bits. One call covers the whole body, so that build sets up its constants
/// once.
pub fn sample_station_columns(
    stations: &[Station],
    hc: &HillConstants,
    phases: &PhaseTable,
    precision: Precision,
    scratch: &mut SampleScratch,
    out: StationResults<'_>,
) {
    let columns = [
        &out.mu_max,
        &out.p_musc,
        &out.p_mech,
        &out.vr_max,
        &out.efficiency,
    ];
    assert!(
        columns.iter().all(|c| c.len() == stations.len()),
        "every result column needs one entry per station ({})",
        stations.len()
    );
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        // SAFETY: the CPU supports AVX2 (checked just above).
        unsafe { sample_stations_avx2(stations, hc, phases, precision, scratch, out) };
        return;
    }
    sample_stations_kernel(stations, hc, phases, precision, scratch, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn sample_stations_avx2(
    stations: &[Station],
    hc: &HillConstants,
    phases: &PhaseTable,
    precision: Precision,
    scratch: &mut SampleScratch,
    out: StationResults<'_>,
) {
    sample_stations_kernel(stations, hc, phases, precision, scratch, out);
}

/// Stations sampled together in f64, one per lane ([`sample_station_columns`]).
pub const STATION_BLOCK: usize = 4;

/// Stations sampled together in f32 (eight lanes of AVX2).
pub const SINGLE_BLOCK: usize = 8;

#[inline(always)]
fn sample_stations_kernel(
    stations: &[Station],
    hc: &HillConstants,
    phases: &PhaseTable,
    precision: Precision,
    scratch: &mut SampleScratch,
    mut out: StationResults<'_>,
) {
    let n = phases.len();
    let columns = &mut scratch.columns;
    columns.fill(stations, hc);
    if precision == Precision::Single && columns.single_precision_suffices() {
        const B: usize = SINGLE_BLOCK;
        let constants = SingleConstants::new(hc.g);
        scratch.single.resize(B * (n + 4), 0.0);
        for start in (0..stations.len()).step_by(B) {
            let (block, o) = (columns.block::<B>(start), out.block(start, B));
            sample_block_single(block, hc, &constants, phases, &mut scratch.single, o);
        }
    } else {
        const B: usize = STATION_BLOCK;
        scratch.double.resize(B * n, 0.0);
        for start in (0..stations.len()).step_by(B) {
            let (block, o) = (columns.block::<B>(start), out.block(start, B));
            sample_block(block, hc, phases, &mut scratch.double, o);
        }
    }
}

/// [`STATION_BLOCK`] stations at once, a station per lane, phases in the outer loop: the
/// same operations in the same order as one station at a time (the phase sums in four
/// interleaved partial sums, the first maximum), so the bits are those of the per-station
/// form (tested), but no scalar tail or branch sits between the stations' phase loops.
#[inline(always)]
fn sample_block(
    block: BlockColumns<'_, STATION_BLOCK>,
    hc: &HillConstants,
    phases: &PhaseTable,
    scratch: &mut [f64],
    out: StationResults<'_>,
) {
    const B: usize = STATION_BLOCK;
    let n = phases.len();
    // A short block (the last) is padded with zero stations: their lanes compute zeros.
    let mu = &mut scratch[..n * B];
    let (mr, mi) = (block.moment_re, block.moment_im);
    let (wr, wi) = (block.velocity_re, block.velocity_im);
    let g = hc.g;
    // mu[k·B + l]: |M| F0/F_fib of lane l at phase k (|μ| before its scale).
    let mut acc = [[0.0f64; B]; LANES];
    let (cos, sin) = (&phases.cos[..n], &phases.sin[..n]);
    for k in 0..n {
        let (c, s) = (cos[k], sin[k]);
        let row = &mut mu[k * B..k * B + B];
        let a = &mut acc[k % LANES];
        for l in 0..B {
            let m = at_phase(mr[l], mi[l], c, s);
            let w = at_phase(wr[l], wi[l], c, s);
            let (value, power) = kernel(m, w, g);
            row[l] = value;
            a[l] += power;
        }
    }
    // The first maximum, in a second pass: a running select inside the loop above is kept in
    // memory and compiled to a masked store, which stalls the next phase's load.
    let best_k = first_maxima::<f64, u64, B>(mu, f64::NEG_INFINITY);
    let mut power_sum = [0.0; B];
    for (l, sum) in power_sum.iter_mut().enumerate() {
        *sum = (acc[0][l] + acc[1][l]) + (acc[2][l] + acc[3][l]);
    }
    // As rows, so that a gather checks only the phase against the row count.
    let (rows, _) = mu.as_chunks::<B>();
    block_results(
        &block,
        hc,
        phases,
        best_k,
        power_sum,
        |k, l| rows[k][l],
        out,
    );
}

/// The phase of each lane's first maximum over rows of `B` samples (one row per phase), by a
/// running select per lane (branch-free, so it vectorises). The phase is counted in `I`, an
/// integer as wide as `T` (u32 for f32, u64 for f64), so that each select is one vector
/// instruction (with 64-bit phases for f32 samples, the selects ran on halves of the vector).
#[inline(always)]
fn first_maxima<T, I, const B: usize>(rows: &[T], lowest: T) -> [usize; B]
where
    T: Copy + PartialOrd,
    I: Copy + Default + std::ops::Add<Output = I> + From<u8> + TryInto<usize>,
{
    let mut best = [lowest; B];
    let mut best_k = [I::default(); B];
    let mut k = I::default();
    for row in rows.chunks_exact(B) {
        for l in 0..B {
            let better = row[l] > best[l];
            best[l] = if better { row[l] } else { best[l] };
            best_k[l] = if better { k } else { best_k[l] };
        }
        k = k + I::from(1);
    }
    best_k.map(|k| k.try_into().unwrap_or(0))
}

/// The Hill constants of [`kernel_single`], each rounded to f32 once from its f64 value.
#[derive(Debug, Clone, Copy)]
struct SingleConstants {
    /// `(p, q)` of [`force_ratio`] when shortening and when lengthening.
    shortening: (f32, f32),
    lengthening: (f32, f32),
}

impl SingleConstants {
    fn new(g: f64) -> Self {
        Self {
            shortening: (g as f32, -1.0),
            lengthening: ((-7.56 * g) as f32, (-(13.608 * g + 0.8)) as f32),
        }
    }
}

/// One value per lane of a [`SINGLE_BLOCK`].
type Lanes = [f32; SINGLE_BLOCK];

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
#[inline(always)]
fn kernel_single(m: &Lanes, w: &Lanes, k: &SingleConstants) -> (Lanes, Lanes) {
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
fn binary_scale(a: f64, b: f64) -> (f64, f64) {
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
#[inline(always)]
fn sample_block_single(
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

/// The phase loop of [`sample_block_single`]: the |μ| samples (before their scale) into `mu`
/// as rows of [`SINGLE_BLOCK`], each lane's sum of the power samples and the phase of its
/// first maximum. Compiled on its own (an AVX2 build where the CPU has it, never inlined into
/// its caller): inlined, its vectorisation depended on the code after it, and at one point
/// fell from eight lanes per instruction to four.
fn single_phase_loop(
    coef: &[f32],
    phases: &PhaseTable,
    constants: &SingleConstants,
    mu: &mut [f32],
) -> (Lanes, [usize; SINGLE_BLOCK]) {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked just above).
        return unsafe { single_phase_loop_avx2(coef, phases, constants, mu) };
    }
    let sum = single_phase_loop_kernel(coef, phases, constants, mu);
    let n = phases.len();
    (
        sum,
        first_maxima::<f32, u32, SINGLE_BLOCK>(&mu[..n * SINGLE_BLOCK], f32::NEG_INFINITY),
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
unsafe fn single_phase_loop_avx2(
    coef: &[f32],
    phases: &PhaseTable,
    constants: &SingleConstants,
    mu: &mut [f32],
) -> (Lanes, [usize; SINGLE_BLOCK]) {
    let sum = single_phase_loop_kernel(coef, phases, constants, mu);
    // SAFETY: the CPU supports AVX2 (this function's own target feature).
    (sum, unsafe {
        first_maxima_single_avx2(&mu[..phases.len() * SINGLE_BLOCK])
    })
}

/// [`first_maxima`] of f32 rows of [`SINGLE_BLOCK`] as AVX2 intrinsics: the same strict `>`
/// (NaN is never better, ties keep the first), so the same phases. LLVM split the generic form
/// into two 4-lane halves, 13 instructions per row; this is 5.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn first_maxima_single_avx2(rows: &[f32]) -> [usize; SINGLE_BLOCK] {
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

#[inline(always)]
fn single_phase_loop_kernel(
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

/// max_t |M|·F0/F_fib at a station (C15) from its samples (`sample(k)` at phase k, the first
/// maximum at `best_k`): the largest sample, the exact kink, and a parabola through the three
/// samples around the maximum when no kink lies between them. The reference of
/// [`block_results`], which computes it for a block's lanes at once.
#[cfg(test)]
fn sampled_maximum(
    st: &Station,
    phases: &PhaseTable,
    best_k: usize,
    sample: impl Fn(usize) -> f64,
) -> f64 {
    let n = phases.len();
    let mu_max = sample(best_k).max(kink_moment(st));
    if n < 3 {
        return mu_max;
    }
    // Neighbours across the wrap: the samples repeat after half a period with the rate negated
    // (the moment too), so |μ| repeats and the rate changes sign. The rate is recomputed for
    // the three samples only (for its sign: the kernel's scaled rate, [`Station::velocity`],
    // has the same sign but for round-off at a zero crossing).
    // (Selects, not `%` by the run-time n: an integer division per station.)
    let km = if best_k == 0 { n - 1 } else { best_k - 1 };
    let kp = if best_k + 1 == n { 0 } else { best_k + 1 };
    let wrap = phases.is_half();
    let v = st.curvature_rate;
    let rate_at = |k: usize, across: bool| {
        let r = at_phase(v.re, v.im, phases.cos[k], phases.sin[k]);
        if across && wrap {
            -r
        } else {
            r
        }
    };
    let r_m = rate_at(km, best_k == 0);
    let r_0 = rate_at(best_k, false);
    let r_p = rate_at(kp, best_k + 1 == n);
    let kink_between = (r_m <= 0.0) != (r_0 <= 0.0) || (r_0 <= 0.0) != (r_p <= 0.0);
    let (ym, y0, yp) = (sample(km), sample(best_k), sample(kp));
    let denom = ym - 2.0 * y0 + yp;
    let p = 0.5 * (ym - yp) / denom;
    let vertex = y0 - 0.25 * (ym - yp) * p;
    // Selects, not branches: the parabola's conditions are random from station to station.
    let use_vertex = !kink_between && denom < 0.0 && p.abs() <= 1.0;
    if use_vertex {
        mu_max.max(vertex)
    } else {
        mu_max
    }
}

/// The scaled outputs of one station from its sampled maximum and power sum (the reference of
/// [`block_results`]).
#[cfg(test)]
fn station_result(
    st: &Station,
    hc: &HillConstants,
    mu_max: f64,
    power_sum: f64,
    n: usize,
) -> StationMuscle {
    let kv = st.half_width / hc.v_max;
    let mu_scale = 1.0 / (st.half_width * hc.f0 * st.muscle_area);
    let p_musc = power_sum / n as f64 * (hc.v_max / st.half_width);
    let p_mech = 0.5 * (st.moment * st.curvature_rate.conj()).re;
    StationMuscle {
        mu_max: mu_max * mu_scale,
        p_musc,
        p_mech,
        vr_max: kv * st.curvature_rate.norm_sqr().sqrt(),
        efficiency: if p_musc > 0.0 { p_mech / p_musc } else { 0.0 },
    }
}

/// [`sampled_maximum`] and [`station_result`] for a block of `B` stations (a short block is
/// padded with zero stations, whose lanes are computed and dropped). The samples and phases
/// each lane needs are first gathered into arrays of `B` (loads only); then the arithmetic
/// runs as one branch-free loop over the lanes, which vectorises. One station at a time, the
/// divisions and square roots of each station formed a serial chain that cost a third of the
/// sampling. The operations are those of the scalar forms, in the same order, so the bits are
/// theirs (tested).
#[inline(always)]
fn block_results<const B: usize>(
    block: &BlockColumns<'_, B>,
    hc: &HillConstants,
    phases: &PhaseTable,
    best_k: [usize; B],
    power_sum: [f64; B],
    sample: impl Fn(usize, usize) -> f64,
    out: StationResults<'_>,
) {
    let n = phases.len();
    let wrap = phases.is_half();
    let zero = [0.0f64; B];
    let (mr, mi) = (block.moment_re, block.moment_im);
    let (vr, vi) = (block.rate_re, block.rate_im);
    let (half_width, muscle_area) = (block.half_width, block.muscle_area);
    // The three samples around each maximum and their phases; across the wrap of a half
    // period the rate changes sign (see sampled_maximum), applied as an exact factor −1.
    let (mut ym, mut y0, mut yp) = (zero, zero, zero);
    let (mut cos_m, mut sin_m, mut sign_m) = (zero, zero, zero);
    let (mut cos_0, mut sin_0) = (zero, zero);
    let (mut cos_p, mut sin_p, mut sign_p) = (zero, zero, zero);
    let (cos, sin) = (&phases.cos[..n], &phases.sin[..n]);
    for l in 0..B {
        let k = best_k[l].min(n - 1);
        let km = if k == 0 { n - 1 } else { k - 1 };
        let kp = if k + 1 == n { 0 } else { k + 1 };
        (ym[l], y0[l], yp[l]) = (sample(km, l), sample(k, l), sample(kp, l));
        (cos_m[l], sin_m[l]) = (cos[km], sin[km]);
        (cos_0[l], sin_0[l]) = (cos[k], sin[k]);
        (cos_p[l], sin_p[l]) = (cos[kp], sin[kp]);
        sign_m[l] = if k == 0 && wrap { -1.0 } else { 1.0 };
        sign_p[l] = if k + 1 == n && wrap { -1.0 } else { 1.0 };
    }
    let parabola = n >= 3;
    let (mut mu_max, mut p_musc, mut p_mech, mut vr_max) = (zero, zero, zero, zero);
    let mut efficiency = zero;
    for l in 0..B {
        // kink_moment: |Im(M̂ conj V̂)|/|V̂|, 0 where V̂ = 0.
        let n2 = vr[l] * vr[l] + vi[l] * vi[l];
        let norm = n2.sqrt();
        let cross = mr[l] * (-vi[l]) + mi[l] * vr[l];
        let kink = if n2 == 0.0 { 0.0 } else { cross.abs() / norm };
        let sampled = y0[l].max(kink);
        // The parabola through the three samples, where no kink lies between them.
        let r_m = at_phase(vr[l], vi[l], cos_m[l], sin_m[l]) * sign_m[l];
        let r_0 = at_phase(vr[l], vi[l], cos_0[l], sin_0[l]);
        let r_p = at_phase(vr[l], vi[l], cos_p[l], sin_p[l]) * sign_p[l];
        let kink_between = (r_m <= 0.0) != (r_0 <= 0.0) || (r_0 <= 0.0) != (r_p <= 0.0);
        let denom = ym[l] - 2.0 * y0[l] + yp[l];
        let p = 0.5 * (ym[l] - yp[l]) / denom;
        let vertex = y0[l] - 0.25 * (ym[l] - yp[l]) * p;
        let use_vertex = parabola && !kink_between && denom < 0.0 && p.abs() <= 1.0;
        let maximum = if use_vertex {
            sampled.max(vertex)
        } else {
            sampled
        };
        // station_result.
        let kv = half_width[l] / hc.v_max;
        let mu_scale = 1.0 / (half_width[l] * hc.f0 * muscle_area[l]);
        mu_max[l] = maximum * mu_scale;
        p_musc[l] = power_sum[l] / n as f64 * (hc.v_max / half_width[l]);
        p_mech[l] = 0.5 * (mr[l] * vr[l] - mi[l] * (-vi[l]));
        vr_max[l] = kv * norm;
        let ratio = p_mech[l] / p_musc[l];
        efficiency[l] = if p_musc[l] > 0.0 { ratio } else { 0.0 };
    }
    out.store([&mu_max, &p_musc, &p_mech, &vr_max, &efficiency]);
}

/// The phase loop one station at a time (the form the block sampling must reproduce bit for
/// bit; the maximum's refinement, [`sampled_maximum`], is shared).
#[cfg(test)]
fn sample_station_reference(
    st: &Station,
    hc: &HillConstants,
    phases: &PhaseTable,
    scratch: &mut [f64],
) -> StationMuscle {
    let n = phases.len();
    let (mu, rest) = scratch.split_at_mut(n);
    let power_buf = &mut rest[..n];
    let coeffs = kernel_coefficients(st, hc);
    let power_sum = phase_loop_kernel(&phases.cos, &phases.sin, coeffs, mu, power_buf);
    let mu_max = sampled_maximum(st, phases, lane_argmax(mu).0, |k| mu[k]);
    station_result(st, hc, mu_max, power_sum, n)
}

/// `[Re M̂, Im M̂, Re ŵ, Im ŵ, G]` of a station for the one-station loops
/// (ŵ: [`Station::velocity`]).
#[inline(always)]
fn kernel_coefficients(st: &Station, hc: &HillConstants) -> [f64; 5] {
    let w = st.velocity(hc.v_max);
    [st.moment.re, st.moment.im, w.re, w.im, hc.g]
}

/// max_t |μ| at a station from the phases of `table` plus the exact kink (the refinement of
/// C15, without parabola). `scratch` holds at least `table.len()` values.
pub fn station_mu_max_dense(
    st: &Station,
    hc: &HillConstants,
    table: &PhaseTable,
    scratch: &mut [f64],
) -> f64 {
    let coeffs = kernel_coefficients(st, hc);
    let sampled = mu_loop(&table.cos, &table.sin, coeffs, &mut scratch[..table.len()]);
    sampled.max(kink_moment(st)) / (st.half_width * hc.f0 * st.muscle_area)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Hill constants of the paper (F0 = 150 kPa, v_max = 5 /s, G = 4).
    fn paper_hill() -> HillConstants {
        HillConstants {
            f0: 150e3,
            v_max: 5.0,
            g: 4.0,
        }
    }

    /// Uniform numbers in [0, 1) from a 64-bit linear congruential generator (tests only).
    fn unit_random(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn hill_curves_at_known_points() {
        let g = 4.0;
        assert_eq!(hill_force(0.0, g), 1.0);
        assert!(
            (hill_force(-1e-15, g) - 1.0).abs() < 1e-12,
            "continuous at v_r = 0"
        );
        assert!((hill_force(0.5, g) - 0.5 / 3.0).abs() < 1e-15);
        assert!(
            (hill_force(1.0, g) - 1e-12).abs() < 1e-24,
            "floored at v_r = 1"
        );
        assert!(
            (hill_force(-1.0, g) - 1.8).abs() < 1e-15,
            "lengthening plateau 1.8 F0"
        );
        // Lengthening: 1.8 − 0.8 (0.5)/(1 + 15.12) at v_r = −0.5.
        assert!((hill_force(-0.5, g) - (1.8 - 0.4 / 16.12)).abs() < 1e-15);
        assert!((hill_power(0.0) - 0.07).abs() < 1e-15);
        assert!((hill_power(-1e-15) - 0.07).abs() < 1e-12);
        assert!((hill_power(1.0) - (0.23 - 0.16 * (-8.0f64).exp())).abs() < 1e-15);
        assert!((hill_power(-1.0) - (0.12 + 0.06 * (-23.0f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn avx2_and_baseline_loops_give_identical_bits() {
        // The dispatched loops (AVX2 where available) against the same code compiled for the
        // baseline target: sums and maxima are in source order, so the bits must agree.
        let table = PhaseTable::new(64);
        let n = table.len();
        let mut uniform = unit_random(0x2012u64);
        let mut next = || uniform() * 4.0 - 2.0;
        for _ in 0..500 {
            let hc = paper_hill();
            let st = Station {
                moment: C64::new(next(), next()),
                curvature_rate: C64::new(next(), next()),
                half_width: 0.01 + 1.5 * next().abs(),
                muscle_area: 1e-4,
            };
            let k = kernel_coefficients(&st, &hc);
            let (mut mu_a, mut mu_b, mut p_b) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            phase_loop_kernel(&table.cos, &table.sin, k, &mut mu_b, &mut p_b);
            let full_max = lane_max(&mu_b);
            // The whole station sampling, dispatched against the baseline build.
            let mut scratch = SampleScratch::default();
            for precision in [Precision::Double, Precision::Single] {
                let mut out_a = [StationMuscle::default()];
                let mut out_b = [StationMuscle::default()];
                sample_stations(&[st], &hc, &table, precision, &mut scratch, &mut out_a);
                let mut columns = OwnedResults::new(1);
                let results = columns.results();
                sample_stations_kernel(&[st], &hc, &table, precision, &mut scratch, results);
                columns.write_to(&mut out_b);
                for (x, y) in [
                    (out_a[0].mu_max, out_b[0].mu_max),
                    (out_a[0].p_musc, out_b[0].p_musc),
                    (out_a[0].p_mech, out_b[0].p_mech),
                    (out_a[0].vr_max, out_b[0].vr_max),
                ] {
                    assert_eq!(x.to_bits(), y.to_bits(), "{precision:?}");
                }
            }
            let c = mu_loop(&table.cos, &table.sin, k, &mut mu_a);
            let d = mu_loop_kernel(&table.cos, &table.sin, k, &mut mu_b);
            assert_eq!(c.to_bits(), d.to_bits());
            assert_eq!(
                c.to_bits(),
                full_max.to_bits(),
                "mu-only kernel = full kernel"
            );
        }
    }

    #[test]
    fn block_sampling_equals_one_station_at_a_time() {
        // Stations in lanes (with a padded last block) against the per-station form, bit for
        // bit, for whole-period and half-period tables; in f32, each station alone (in a
        // padded block) against the same station among others.
        let hc = paper_hill();
        let mut uniform = unit_random(0x5eedu64);
        let mut next = || uniform() * 2.0 - 1.0;
        for nt in [64, 63, 8, 3] {
            let table = PhaseTable::new(nt);
            for count in [1, 3, 4, 5, 11, 127] {
                let stations: Vec<Station> = (0..count)
                    .map(|_| Station {
                        moment: C64::new(next(), next()),
                        curvature_rate: C64::new(3.0 * next(), 3.0 * next()),
                        half_width: 0.5 + 0.45 * next(),
                        muscle_area: 1e-4 * (1.5 + next()),
                    })
                    .collect();
                let mut scratch = SampleScratch::default();
                let mut flat = vec![0.0; 2 * table.len()];
                for precision in [Precision::Double, Precision::Single] {
                    let mut out = vec![StationMuscle::default(); count];
                    sample_stations(&stations, &hc, &table, precision, &mut scratch, &mut out);
                    for (st, o) in stations.iter().zip(&out) {
                        let r = match precision {
                            Precision::Double => {
                                sample_station_reference(st, &hc, &table, &mut flat)
                            }
                            Precision::Single => {
                                sample_station(st, &hc, &table, precision, &mut scratch)
                            }
                        };
                        for (x, y) in [
                            (o.mu_max, r.mu_max),
                            (o.p_musc, r.p_musc),
                            (o.p_mech, r.p_mech),
                            (o.vr_max, r.vr_max),
                            (o.efficiency, r.efficiency),
                        ] {
                            assert_eq!(
                                x.to_bits(),
                                y.to_bits(),
                                "{precision:?}, Nt = {nt}, {count} stations"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn lane_argmax_is_the_first_maximum() {
        let cases: [&[f64]; 6] = [
            &[],
            &[3.0],
            &[1.0, 5.0, 2.0, 5.0, 0.0],
            &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
            &[9.0, 1.0, 1.0, 1.0, 9.0, 9.0, 1.0, 1.0],
        ];
        for v in cases {
            let expected = v
                .iter()
                .position(|&x| x == v.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
                .unwrap_or(0);
            assert_eq!(lane_argmax(v).0, expected, "{v:?}");
        }
        // Against a plain scan: ties (the first wins), NaN (never chosen), −∞, every length.
        let scan = |v: &[f64]| {
            let (mut jm, mut best) = (0, f64::NEG_INFINITY);
            for (j, &val) in v.iter().enumerate() {
                if val > best {
                    (best, jm) = (val, j);
                }
            }
            (jm, best)
        };
        let mut next = unit_random(0xfa57);
        for len in 0..40 {
            for _ in 0..200 {
                let v: Vec<f64> = (0..len)
                    .map(|_| match (next() * 7.0) as u32 {
                        0 => f64::NAN,
                        1 => f64::NEG_INFINITY,
                        k => k as f64,
                    })
                    .collect();
                let (j, best) = lane_argmax(&v);
                let (js, bs) = scan(&v);
                assert_eq!((j, best.to_bits()), (js, bs.to_bits()), "{v:?}");
            }
        }
    }

    #[test]
    fn binary_scale_is_the_clamped_power_of_two_below_the_amplitude() {
        // From the biased exponent e of max(|a|, |b|), clamped to [1, 2045], 1023 for zero.
        let reference = |a: f64, b: f64| {
            let magnitude = a.abs().max(b.abs());
            let e = ((magnitude.to_bits() >> 52) & 0x7ff).clamp(1, 2045);
            let e = if magnitude == 0.0 { 1023 } else { e };
            (f64::from_bits((2046 - e) << 52), f64::from_bits(e << 52))
        };
        let special = [
            0.0,
            -0.0,
            5e-324,
            1e-310,
            f64::MIN_POSITIVE,
            1.0,
            1.5,
            2.0 - f64::EPSILON,
            2.0,
            1e300,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        let mut next = unit_random(0xb175);
        let random = (0..2000).map(|_| {
            let sign = if next() < 0.5 { -1.0 } else { 1.0 };
            sign * (next() * 1400.0 - 700.0).exp2()
        });
        let values: Vec<f64> = special
            .iter()
            .flat_map(|&x| [x, -x])
            .chain(random)
            .collect();
        for (i, &a) in values.iter().enumerate() {
            for &b in values[i % 7..].iter().step_by(97).chain(&special) {
                let (scale, unscale) = binary_scale(a, b);
                let (rs, ru) = reference(a, b);
                assert_eq!(
                    (scale.to_bits(), unscale.to_bits()),
                    (rs.to_bits(), ru.to_bits())
                );
                assert_eq!(scale * unscale, 1.0, "{a:e} {b:e}");
                let magnitude = a.abs().max(b.abs());
                if magnitude >= f64::MIN_POSITIVE && magnitude < 2f64.powi(1023) {
                    let scaled = magnitude * scale;
                    assert!((1.0..2.0).contains(&scaled), "{a:e} {b:e}: {scaled}");
                }
            }
        }
    }

    #[test]
    fn first_maxima_of_f32_rows_agree_with_the_intrinsics_form() {
        // Rows of 8 lanes with few distinct values (ties), NaN and −∞, 0 … 40 rows: the AVX2
        // form must pick each lane's first maximum exactly as the generic one does.
        #[cfg(target_arch = "x86_64")]
        if use_avx2() {
            let mut next = unit_random(0x5eed);
            for rows in 0..41 {
                for _ in 0..100 {
                    let v: Vec<f32> = (0..rows * SINGLE_BLOCK)
                        .map(|_| match (next() * 6.0) as u32 {
                            0 => f32::NAN,
                            1 => f32::NEG_INFINITY,
                            k => k as f32,
                        })
                        .collect();
                    let generic = first_maxima::<f32, u32, SINGLE_BLOCK>(&v, f32::NEG_INFINITY);
                    // SAFETY: the CPU supports AVX2 (checked above).
                    let fast = unsafe { first_maxima_single_avx2(&v) };
                    assert_eq!(generic, fast, "{v:?}");
                }
            }
        }
    }

    #[test]
    fn block_results_equal_the_scalar_forms() {
        // Random stations (some without motion, so without kink) and random samples, the
        // maximum at every phase in turn (both ends of the wrap included), in blocks of 8 and
        // 4 with a padded short block: the lanes' results against the per-station forms, bit
        // for bit.
        let hc = paper_hill();
        let mut next = unit_random(0xb10c_u64);
        fn check<const B: usize>(
            stations: &[Station],
            hc: &HillConstants,
            table: &PhaseTable,
            samples: &[f64],
            first: usize,
            power_sum: [f64; B],
        ) {
            let n = table.len();
            let mut columns = StationColumns::default();
            columns.fill(stations, hc);
            let best_k: [usize; B] = std::array::from_fn(|l| (first + 5 * l) % n);
            let sample = |k: usize, l: usize| samples[k * B + l];
            let mut results = OwnedResults::new(stations.len());
            let block = columns.block::<B>(0);
            block_results(
                &block,
                hc,
                table,
                best_k,
                power_sum,
                sample,
                results.results(),
            );
            let mut out = vec![StationMuscle::default(); stations.len()];
            results.write_to(&mut out);
            for (l, (st, o)) in stations.iter().zip(&out).enumerate() {
                let mu_max = sampled_maximum(st, table, best_k[l], |k| sample(k, l));
                let r = station_result(st, hc, mu_max, power_sum[l], n);
                for (x, y) in [
                    (o.mu_max, r.mu_max),
                    (o.p_musc, r.p_musc),
                    (o.p_mech, r.p_mech),
                    (o.vr_max, r.vr_max),
                    (o.efficiency, r.efficiency),
                ] {
                    assert_eq!(x.to_bits(), y.to_bits(), "Nt = {}, lane {l}", table.n_full);
                }
            }
        }
        let mut parabolas = 0;
        for nt in [64, 63, 8, 3, 2] {
            let table = PhaseTable::new(nt);
            let n = table.len();
            for count in [8, 5, 4, 3] {
                let stations: Vec<Station> = (0..count)
                    .map(|j| Station {
                        moment: C64::new(next() - 0.5, next() - 0.5),
                        curvature_rate: if j == 2 {
                            C64::default()
                        } else {
                            C64::new(6.0 * next() - 3.0, 6.0 * next() - 3.0)
                        },
                        half_width: 0.05 + 0.4 * next(),
                        muscle_area: 1e-4 * (0.5 + next()),
                    })
                    .collect();
                let samples: Vec<f64> = (0..8 * n).map(|_| next()).collect();
                for first in 0..n {
                    let power_sum: [f64; 8] = std::array::from_fn(|_| next());
                    if count <= 4 {
                        let four = power_sum[..4].try_into().unwrap();
                        check::<4>(&stations, &hc, &table, &samples, first, four);
                    }
                    check::<8>(&stations, &hc, &table, &samples, first, power_sum);
                    let st = &stations[0];
                    let k = first % n;
                    let with_vertex = sampled_maximum(st, &table, k, |k| samples[k * 8]);
                    if with_vertex > samples[k * 8].max(kink_moment(st)) {
                        parabolas += 1;
                    }
                }
            }
        }
        // The vertex branch is exercised, not only the samples and kinks.
        assert!(parabolas > 20, "{parabolas} maxima from the parabola");
    }

    #[test]
    fn half_period_sampling_equals_full_period() {
        let st = Station {
            moment: C64::new(0.3, -1.1),
            curvature_rate: C64::new(-2.0, 0.7),
            half_width: 0.05,
            muscle_area: 1e-4,
        };
        let hc = paper_hill();
        let mut scratch = SampleScratch::default();
        let half = sample_station(
            &st,
            &hc,
            &PhaseTable::new(64),
            Precision::Double,
            &mut scratch,
        );
        // Full period by brute force.
        let mut p = 0.0;
        for k in 0..64 {
            let phi = 2.0 * PI * k as f64 / 64.0;
            p += sample(&st, &hc, phi.cos(), phi.sin()).1;
        }
        let p = p / 64.0 * hc.v_max / st.half_width;
        assert!((half.p_musc - p).abs() < 1e-13 * p);
        // The rational form of the kernel and the fast exp agree with S.12/S.13 as written.
        for i in -2000..=2000 {
            let v = i as f64 / 1000.0;
            let (a, b) = kernel(1.0, v, 4.0);
            let f = hill_force(v, 4.0);
            assert!((a - 1.0 / f).abs() <= 1e-14 * a, "v = {v}");
            assert!((b - hill_power(v) / f).abs() <= 1e-14 * b, "v = {v}");
        }
        // 2^y to about an ulp (measured: 2.2e-16) on [−1000, 0]. e^x as the kernel takes it,
        // 2^{x log₂e}, adds the roundings of log₂e and of the product: |x|·ε relative, the
        // size of the error the argument carries already (x is computed from M and ∂t h'').
        for i in 0..=1_000_000 {
            let y = -(i as f64) / 1000.0;
            let rel = (exp2_nonpositive(y) - y.exp2()).abs() / y.exp2();
            assert!(rel <= 3e-16, "2^{y}: {rel:e}");
            let x = -(i as f64) / 10000.0;
            let rel = (exp2_nonpositive(x * std::f64::consts::LOG2_E) - x.exp()).abs() / x.exp();
            assert!(rel <= 3e-16 + x.abs() * f64::EPSILON, "e^{x}: {rel:e}");
        }
        let dense =
            station_mu_max_dense(&st, &hc, &PhaseTable::new(400_000), &mut vec![0.0; 200_000]);
        assert!(
            (half.mu_max - dense).abs() < 2e-4 * dense,
            "{} vs {}",
            half.mu_max,
            dense
        );
    }

    #[test]
    fn single_precision_exp_is_within_two_f32_ulps() {
        // 2^y in f32 against the f64 exp2, on [−126, 0] (below, the clamp's 2^−126 ≈ 1e-38).
        let mut worst = 0.0f64;
        for i in 0..=1_260_000 {
            let y = -(i as f64) / 10_000.0;
            // Against 2^y at the f32 argument the function is given (y rounded to f32).
            let exact = (y as f32 as f64).exp2();
            let rel = (exp2_nonpositive_single(y as f32) as f64 - exact).abs() / exact;
            worst = worst.max(rel);
        }
        assert!(worst <= 2.0 * f32::EPSILON as f64, "worst {worst:e}");
    }

    #[test]
    fn single_precision_sampling_is_within_1e6_of_double() {
        // Random stations with max|v_r| up to the limit and moments from 1e-9 to 1e9 N m: f32
        // against f64 for max|μ| and P_musc. Beyond the limit f64 is used: identical bits.
        let hc = paper_hill();
        let table = PhaseTable::new(64);
        let mut next = unit_random(0xf32u64);
        let mut scratch = SampleScratch::default();
        let (mut worst_mu, mut worst_p) = (0.0f64, 0.0f64);
        for _ in 0..200 {
            let stations: Vec<Station> = (0..127)
                .map(|_| {
                    let size = 10f64.powf(18.0 * next() - 9.0);
                    let vr = SINGLE_VELOCITY_LIMIT * next();
                    let turn = 2.0 * PI * next();
                    let half_width = 0.01 + next();
                    let rate = vr * hc.v_max / half_width;
                    Station {
                        moment: C64::new(next() - 0.5, next() - 0.5) * size,
                        curvature_rate: C64::new(rate * turn.cos(), rate * turn.sin()),
                        half_width,
                        muscle_area: 1e-4,
                    }
                })
                .collect();
            let mut single = vec![StationMuscle::default(); 127];
            let mut double = vec![StationMuscle::default(); 127];
            sample_stations(
                &stations,
                &hc,
                &table,
                Precision::Single,
                &mut scratch,
                &mut single,
            );
            sample_stations(
                &stations,
                &hc,
                &table,
                Precision::Double,
                &mut scratch,
                &mut double,
            );
            for (a, b) in single.iter().zip(&double) {
                worst_mu = worst_mu.max((a.mu_max - b.mu_max).abs() / b.mu_max);
                worst_p = worst_p.max((a.p_musc - b.p_musc).abs() / b.p_musc);
                assert_eq!(a.p_mech.to_bits(), b.p_mech.to_bits());
                assert_eq!(a.vr_max.to_bits(), b.vr_max.to_bits());
            }
        }
        eprintln!("f32 against f64 sampling: worst mu_max {worst_mu:.2e}, P_musc {worst_p:.2e}");
        assert!(
            worst_mu <= 1e-6 && worst_p <= 1e-6,
            "mu {worst_mu:e}, P {worst_p:e}"
        );
        // A station past the limit: the whole call is sampled in f64.
        let mut fast = Station {
            moment: C64::new(1.0, 0.5),
            curvature_rate: C64::new(0.0, 0.0),
            half_width: 0.5,
            muscle_area: 1e-4,
        };
        fast.curvature_rate.re = 1.01 * SINGLE_VELOCITY_LIMIT * hc.v_max / fast.half_width;
        let slow = Station {
            curvature_rate: C64::new(0.3, -0.2),
            ..fast
        };
        let mut single = [StationMuscle::default(); 2];
        let mut double = [StationMuscle::default(); 2];
        sample_stations(
            &[slow, fast],
            &hc,
            &table,
            Precision::Single,
            &mut scratch,
            &mut single,
        );
        sample_stations(
            &[slow, fast],
            &hc,
            &table,
            Precision::Double,
            &mut scratch,
            &mut double,
        );
        for (a, b) in single.iter().zip(&double) {
            assert_eq!(a.mu_max.to_bits(), b.mu_max.to_bits());
            assert_eq!(a.p_musc.to_bits(), b.p_musc.to_bits());
        }
    }
}
