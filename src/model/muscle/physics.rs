//! Hill's muscle relations (ESM 3.2, S.12, S.13; MODEL.md C7, C8) and the bound they put on
//! the local muscle efficiency (ESM 3.3): the physics as written, one value at a time. The
//! sampling kernels (`double`, `single`) evaluate the same relations in a rearranged,
//! branch-free form and are tested against these.

use std::f64::consts::PI;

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
