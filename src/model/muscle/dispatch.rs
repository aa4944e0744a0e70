//! The run-time choices of the muscle sampling (C15): per call, the precision
//! ([`Precision::Single`] where every station allows it, else [`Precision::Double`]), and the
//! build: an AVX2+FMA build of the same code where the CPU has both, else the portable one.
//! Both builds give identical bits (every fused multiply–add is an explicit `mul_add`, sums
//! are in source order; tested). Three entry points are compiled twice: the whole sampling call
//! ([`sample_station_columns`], so that the AVX2 build sets up its constants once), the f32
//! phase loop (on its own, see [`single_phase_loop`]) and the dense |μ| loop of
//! `station_mu_max_dense`.

use super::block::first_maxima;
use super::double::{mu_loop_kernel, sample_block};
#[cfg(target_arch = "x86_64")]
use super::single::first_maxima_single_avx2;
use super::single::{sample_block_single, single_phase_loop_kernel, Lanes, SingleConstants};
use super::{
    HillConstants, PhaseTable, Precision, SampleScratch, Station, StationResults, SINGLE_BLOCK,
    STATION_BLOCK,
};

/// Whether the AVX2 builds of the loops may be used (checked once per call; the check is a
/// cached load).
#[inline(always)]
pub(super) fn use_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// [`sample_station`] for every station of `stations`, into columns. An AVX2+FMA build of the
/// same code is chosen at run time where the CPU has it; every fused multiply–add is an
/// explicit `mul_add` (correctly rounded in both builds) and sums are in source order, so both
/// give identical bits. One call covers the whole body, so that build sets up its constants
/// once.
///
/// [`sample_station`]: super::sample_station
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

#[inline(always)]
pub(super) fn sample_stations_kernel(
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

/// The loop of [`station_mu_max_dense`], dispatched like [`sample_station_columns`].
/// `#[inline]`: in one file with its caller, LLVM inlined it there.
///
/// [`station_mu_max_dense`]: super::station_mu_max_dense
#[inline]
pub(super) fn mu_loop(cos: &[f64], sin: &[f64], k: [f64; 5], mu: &mut [f64]) -> f64 {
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

/// The phase loop of [`sample_block_single`]: the |μ| samples (before their scale) into `mu`
/// as rows of [`SINGLE_BLOCK`], each lane's sum of the power samples and the phase of its
/// first maximum. Compiled on its own (an AVX2 build where the CPU has it, never inlined into
/// its caller): inlined, its vectorisation depended on the code after it, and at one point
/// fell from eight lanes per instruction to four.
pub(super) fn single_phase_loop(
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
