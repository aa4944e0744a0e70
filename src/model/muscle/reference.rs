//! The reference forms of the muscle sampling (tests only): C15 one station at a time, with
//! S.12 and S.13 as written (`sample`) or with the kernel's operations in the kernel's order
//! (`phase_loop_kernel`, `sampled_maximum`, `station_result`), which the block kernels must
//! reproduce bit for bit.

use super::double::{at_phase, kernel, lane_argmax, LANES};
use super::{
    hill_force, hill_power, kernel_coefficients, kink_moment, HillConstants, PhaseTable, Station,
    StationMuscle,
};

/// `Σ v` as [`LANES`] interleaved partial sums, combined pairwise.
#[inline(always)]
pub(super) fn lane_sum(v: &[f64]) -> f64 {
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

/// The per-phase kernel over a table: `mu[i]`, `power[i]` ([`kernel`]) and `Σ power` (the
/// maximum comes from [`lane_argmax`] over `mu`).
#[inline(always)]
pub(super) fn phase_loop_kernel(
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

/// `|M|/F_fib·F0` and `|M| P_fib/(F_fib v_max)` at one phase (reference form, for tests).
pub(super) fn sample(st: &Station, hc: &HillConstants, c: f64, s: f64) -> (f64, f64) {
    let m = st.moment.re * c - st.moment.im * s;
    let rate = st.curvature_rate.re * c - st.curvature_rate.im * s;
    let v_r = m.signum() * st.half_width * rate / hc.v_max;
    let f = hill_force(v_r, hc.g);
    let am = m.abs();
    (am / f, am * hill_power(v_r) / f)
}

/// max_t |M|·F0/F_fib at a station (C15) from its samples (`sample(k)` at phase k, the first
/// maximum at `best_k`): the largest sample, the exact kink, and a parabola through the three
/// samples around the maximum when no kink lies between them. The reference of
/// [`block_results`], which computes it for a block's lanes at once.
pub(super) fn sampled_maximum(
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
pub(super) fn station_result(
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

/// The phase loop one station at a time (the form the block sampling must reproduce bit for
/// bit; the maximum's refinement, [`sampled_maximum`], is shared).
pub(super) fn sample_station_reference(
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
