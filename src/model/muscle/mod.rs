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
//!
//! This file holds the public surface: the per-station inputs and outputs, the phase table,
//! the entry points and the kink of C15. The rest, by seam:
//! * `physics`: Hill's force–velocity and power relations (S.12, S.13) and the model's bound
//!   on the local efficiency (ESM 3.3);
//! * `double`: the f64 sampling kernel (eqs. 5–7 with S.12/S.13 per phase, C15 as written);
//! * `single`: the same kernel in f32, eight stations per vector ([`Precision::Single`]);
//! * `block`: the stations of a call as columns, and a block's refinement of the maximum (the
//!   kink and the parabola of C15) and its outputs (C7);
//! * `dispatch`: the run-time choice of the AVX2+FMA build or the portable one, and of the
//!   precision per call;
//! * `reference` (tests only): the one-station forms the block kernels must reproduce bit for
//!   bit, and `tests`.

mod block;
mod dispatch;
mod double;
mod physics;
#[cfg(test)]
mod reference;
mod single;
#[cfg(test)]
mod tests;

pub use dispatch::sample_station_columns;
pub use double::exp2_nonpositive;
pub(super) use double::lane_argmax;
pub use physics::{hill_force, hill_power, instantaneous_efficiency, maximum_local_efficiency};
pub use single::exp2_nonpositive_single;

use block::{OwnedResults, StationColumns};
use dispatch::mu_loop;
use nalgebra::Complex;
use std::f64::consts::PI;

type C64 = Complex<f64>;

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

/// Stations sampled together in f64, one per lane ([`sample_station_columns`]).
pub const STATION_BLOCK: usize = 4;

/// Stations sampled together in f32 (eight lanes of AVX2).
pub const SINGLE_BLOCK: usize = 8;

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

/// `[Re M̂, Im M̂, Re ŵ, Im ŵ, G]` of a station for the one-station loops
/// (ŵ: [`Station::velocity`]).
#[inline(always)]
fn kernel_coefficients(st: &Station, hc: &HillConstants) -> [f64; 5] {
    let w = st.velocity(hc.v_max);
    [st.moment.re, st.moment.im, w.re, w.im, hc.g]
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
