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
#[derive(Debug, Clone, Copy)]
pub struct Station {
    /// Complex amplitude of the bending moment M̂ [N m].
    pub moment: C64,
    /// Complex amplitude of the curvature rate iωH'' [1/(m s)].
    pub curvature_rate: C64,
    /// Half width b/2 [m].
    pub half_width: f64,
    /// Muscle area per side A_m = μ0 A/2 [m²].
    pub muscle_area: f64,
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
}

/// Phase tables for a half period: `cos φ_k`, `sin φ_k`, `φ_k = 2πk/Nt`, `k < Nt/2`.
#[derive(Debug, Clone)]
pub struct PhaseTable {
    pub n_full: usize,
    pub cos: Vec<f64>,
    pub sin: Vec<f64>,
}

impl PhaseTable {
    pub fn new(n_full: usize) -> Self {
        let n_half = n_full.div_ceil(2).max(1);
        let n = if n_full % 2 == 0 { n_half } else { n_full };
        let phi = |k: usize| 2.0 * PI * k as f64 / n_full as f64;
        Self {
            n_full,
            cos: (0..n).map(|k| phi(k).cos()).collect(),
            sin: (0..n).map(|k| phi(k).sin()).collect(),
        }
    }

    fn len(&self) -> usize {
        self.cos.len()
    }

    /// Angular spacing of the samples.
    fn spacing(&self) -> f64 {
        2.0 * PI / self.n_full as f64
    }

    /// Period over which the samples repeat (π when only half is stored).
    fn period(&self) -> f64 {
        self.spacing() * self.len() as f64
    }
}

/// `|μ|` and `P_musc/P-scale` at one phase.
#[inline]
fn sample(st: &Station, hc: &HillConstants, c: f64, s: f64) -> (f64, f64) {
    let m = st.moment.re * c - st.moment.im * s;
    let rate = st.curvature_rate.re * c - st.curvature_rate.im * s;
    let v_r = m.signum() * st.half_width * rate / hc.v_max;
    let f = hill_force(v_r, hc.g);
    let am = m.abs();
    (am / f, am * hill_power(v_r) / f)
}

/// Phase (mod π) at which the curvature rate vanishes (the kink of |μ|, C15).
fn kink_phase(st: &Station) -> f64 {
    (0.5 * PI - st.curvature_rate.arg()).rem_euclid(PI)
}

/// Sample one station (C15): max |μ| and the mean powers.
pub fn sample_station(
    st: &Station,
    hc: &HillConstants,
    phases: &PhaseTable,
    with_power: bool,
) -> StationMuscle {
    let n = phases.len();
    let mu_scale = 1.0 / (st.half_width * hc.f0 * st.muscle_area);
    let mut best_k = 0;
    let mut best = f64::NEG_INFINITY;
    let mut power_sum = 0.0;
    let mut values = [0.0f64; 3];
    let mut first_two = [0.0f64; 2];
    let mut prev = [0.0f64; 2];
    for k in 0..n {
        let (mu, p) = sample(st, hc, phases.cos[k], phases.sin[k]);
        power_sum += p;
        if k < 2 {
            first_two[k] = mu;
        }
        if mu > best {
            best = mu;
            best_k = k;
            values = [if k == 0 { f64::NAN } else { prev[1] }, mu, f64::NAN];
        } else if k == best_k + 1 {
            values[2] = mu;
        }
        prev = [prev[1], mu];
    }
    // Neighbours across the wrap of the (half-)period.
    if best_k == 0 {
        values[0] = prev[1];
    }
    if best_k + 1 == n {
        values[2] = first_two[0];
    }
    let dphi = phases.spacing();
    let mut mu_max = best;
    // Exact kink: v = 0 there, so F_fib = F0 and |μ| = |M| mu_scale.
    let phi_k = kink_phase(st);
    let m_kink = (st.moment * C64::from_polar(1.0, phi_k)).re.abs();
    mu_max = mu_max.max(m_kink);
    let phi_best = best_k as f64 * dphi;
    let period = phases.period();
    let dist = (phi_k - phi_best).rem_euclid(period);
    let kink_near = dist <= dphi || period - dist <= dphi;
    if !kink_near && n >= 3 {
        let (ym, y0, yp) = (values[0], values[1], values[2]);
        let denom = ym - 2.0 * y0 + yp;
        if denom < 0.0 {
            let p = 0.5 * (ym - yp) / denom;
            if p.abs() <= 1.0 {
                mu_max = mu_max.max(y0 - 0.25 * (ym - yp) * p);
            }
        }
    }
    let p_scale = hc.v_max / st.half_width;
    StationMuscle {
        mu_max: mu_max * mu_scale,
        p_musc: if with_power {
            power_sum / n as f64 * p_scale
        } else {
            0.0
        },
        p_mech: 0.5 * (st.moment * st.curvature_rate.conj()).re,
        vr_max: st.half_width * st.curvature_rate.norm() / hc.v_max,
    }
}

/// max_t |μ| at a station from `n` equally spaced phases plus the exact kink (the refinement
/// of C15, without parabola).
pub fn station_mu_max_dense(st: &Station, hc: &HillConstants, n: usize) -> f64 {
    let mu_scale = 1.0 / (st.half_width * hc.f0 * st.muscle_area);
    let mut best = 0.0f64;
    for k in 0..n {
        let phi = PI * k as f64 / n as f64;
        let (mu, _) = sample(st, hc, phi.cos(), phi.sin());
        best = best.max(mu);
    }
    let phi_k = kink_phase(st);
    best = best.max((st.moment * C64::from_polar(1.0, phi_k)).re.abs());
    best * mu_scale
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn half_period_sampling_equals_full_period() {
        let st = Station {
            moment: C64::new(0.3, -1.1),
            curvature_rate: C64::new(-2.0, 0.7),
            half_width: 0.05,
            muscle_area: 1e-4,
        };
        let hc = HillConstants {
            f0: 150e3,
            v_max: 5.0,
            g: 4.0,
        };
        let half = sample_station(&st, &hc, &PhaseTable::new(64), true);
        // Full period by brute force.
        let mut p = 0.0;
        for k in 0..64 {
            let phi = 2.0 * PI * k as f64 / 64.0;
            p += sample(&st, &hc, phi.cos(), phi.sin()).1;
        }
        let p = p / 64.0 * hc.v_max / st.half_width;
        assert!((half.p_musc - p).abs() < 1e-13 * p);
        let dense = station_mu_max_dense(&st, &hc, 200_000);
        assert!(
            (half.mu_max - dense).abs() < 2e-4 * dense,
            "{} vs {}",
            half.mu_max,
            dense
        );
    }
}
