//! The stations of one sampling call as columns, and a block's results (C15, C7): each lane's
//! maximum of |μ| refined by the exact kink (where the contraction velocity changes sign,
//! S.12's slope jump) and by a parabola through the three samples around the sampled maximum
//! where no kink lies between them, then scaled to mu_max, P_musc, P_mech = M ∂t h'' (exact),
//! max|v_r| and the local efficiency. Shared by the f64 and f32 kernels; the operations are
//! those of the one-station reference forms, in the same order, so the bits are theirs
//! (tested).

use super::double::at_phase;
use super::{
    HillConstants, PhaseTable, Station, StationMuscle, StationResults, SINGLE_BLOCK,
    SINGLE_VELOCITY_LIMIT,
};

/// The stations of one [`sample_station_columns`] call as columns (a structure of arrays), padded
/// with zero stations (no moment, no motion) to whole blocks, so that a block's values for
/// its lanes are one vector load each (read station by station, the lanes' set-up and results
/// were scalar code and cost a third of the sampling).
///
/// [`sample_station_columns`]: super::sample_station_columns
#[derive(Debug, Clone, Default)]
pub(super) struct StationColumns {
    pub(super) moment_re: Vec<f64>,
    pub(super) moment_im: Vec<f64>,
    pub(super) rate_re: Vec<f64>,
    pub(super) rate_im: Vec<f64>,
    /// ŵ of [`Station::velocity`].
    pub(super) velocity_re: Vec<f64>,
    pub(super) velocity_im: Vec<f64>,
    pub(super) half_width: Vec<f64>,
    pub(super) muscle_area: Vec<f64>,
}

impl StationColumns {
    #[inline(always)]
    pub(super) fn fill(&mut self, stations: &[Station], hc: &HillConstants) {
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
    ///
    /// [`Precision::Single`]: super::Precision::Single
    #[inline(always)]
    pub(super) fn single_precision_suffices(&self) -> bool {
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
    pub(super) fn block<const B: usize>(&self, start: usize) -> BlockColumns<'_, B> {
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
pub(super) struct BlockColumns<'a, const B: usize> {
    pub(super) moment_re: &'a [f64; B],
    pub(super) moment_im: &'a [f64; B],
    pub(super) rate_re: &'a [f64; B],
    pub(super) rate_im: &'a [f64; B],
    pub(super) velocity_re: &'a [f64; B],
    pub(super) velocity_im: &'a [f64; B],
    pub(super) half_width: &'a [f64; B],
    pub(super) muscle_area: &'a [f64; B],
}

/// Columns behind a [`StationResults`], owned (for the record form and the tests).
pub(super) struct OwnedResults {
    stations: usize,
    values: Vec<f64>,
}

impl OwnedResults {
    pub(super) fn new(stations: usize) -> Self {
        Self {
            stations,
            values: vec![0.0; 5 * stations],
        }
    }

    pub(super) fn results(&mut self) -> StationResults<'_> {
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

    pub(super) fn write_to(&self, out: &mut [StationMuscle]) {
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

/// The phase of each lane's first maximum over rows of `B` samples (one row per phase), by a
/// running select per lane (branch-free, so it vectorises). The phase is counted in `I`, an
/// integer as wide as `T` (u32 for f32, u64 for f64), so that each select is one vector
/// instruction (with 64-bit phases for f32 samples, the selects ran on halves of the vector).
#[inline(always)]
pub(super) fn first_maxima<T, I, const B: usize>(rows: &[T], lowest: T) -> [usize; B]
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

/// `sampled_maximum` and `station_result` for a block of `B` stations (a short block is
/// padded with zero stations, whose lanes are computed and dropped). The samples and phases
/// each lane needs are first gathered into arrays of `B` (loads only); then the arithmetic
/// runs as one branch-free loop over the lanes, which vectorises. One station at a time, the
/// divisions and square roots of each station formed a serial chain that cost a third of the
/// sampling. The operations are those of the scalar forms, in the same order, so the bits are
/// theirs (tested).
#[inline(always)]
pub(super) fn block_results<const B: usize>(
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
