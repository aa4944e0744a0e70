//! The f64 sampling kernel (eqs. 5–7 with S.12 and S.13 at every phase; MODEL.md C7, C8, C15
//! as written, [`Precision::Double`](super::Precision::Double)): per phase, the contraction
//! velocity `v_r = sgn(M)(b/2)∂t h''/v_max` (eq. 5), `|μ| ∝ |M|/F_fib(v_r)` (eq. 6) and
//! `P_musc ∝ |M| P_fib/F_fib` (C7), with the Hill relations in one branch-free rational form
//! and a polynomial exp, so that the loops over phases vectorise. [`STATION_BLOCK`] stations
//! share a vector; the dense one-station loop serves `station_mu_max_dense`.
//!
//! Invariants: every fused multiply–add is an explicit `mul_add` and sums and maxima are taken
//! in source order ([`LANES`] partial sums), so the AVX2 and portable builds (`dispatch`) give
//! the same bits; the block form gives the bits of the one-station reference (tested).

use super::block::{block_results, first_maxima, BlockColumns};
use super::{HillConstants, PhaseTable, StationResults, STATION_BLOCK};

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
pub(super) fn at_phase(a: f64, b: f64, cos: f64, sin: f64) -> f64 {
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
///
/// [`Station::velocity`]: super::Station::velocity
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
pub(super) fn kernel(m: f64, w: f64, g: f64) -> (f64, f64) {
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
pub(super) const LANES: usize = 4;

/// `max v` (≥ 0) by [`LANES`] partial maxima.
#[inline(always)]
pub(super) fn lane_max(v: &[f64]) -> f64 {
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
pub(in crate::model) fn lane_argmax(v: &[f64]) -> (usize, f64) {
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

/// `max_i |μ|` over a table ([`kernel_mu`]), `mu` as scratch.
#[inline(always)]
pub(super) fn mu_loop_kernel(cos: &[f64], sin: &[f64], k: [f64; 5], mu: &mut [f64]) -> f64 {
    let [mr, mi, wr, wi, g] = k;
    let n = mu.len();
    let (cos, sin) = (&cos[..n], &sin[..n]);
    for i in 0..n {
        let (c, s) = (cos[i], sin[i]);
        mu[i] = kernel_mu(at_phase(mr, mi, c, s), at_phase(wr, wi, c, s), g);
    }
    lane_max(mu)
}

/// [`STATION_BLOCK`] stations at once, a station per lane, phases in the outer loop: the
/// same operations in the same order as one station at a time (the phase sums in four
/// interleaved partial sums, the first maximum), so the bits are those of the per-station
/// form (tested), but no scalar tail or branch sits between the stations' phase loops.
#[inline(always)]
pub(super) fn sample_block(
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
    // The lanes' amplitudes as copies: read through the references, they were reloaded at
    // every phase once LLVM could not tell them apart from the stores into `scratch`, and the
    // loop was left scalar (whether it could depended on the order its inliner met these
    // functions in, which moved when the module was split into files).
    let (mr, mi) = (*block.moment_re, *block.moment_im);
    let (wr, wi) = (*block.velocity_re, *block.velocity_im);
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
