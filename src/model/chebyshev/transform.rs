//! [`ChebyshevTransform`]: values ↔ coefficients on the Lobatto points by FFT (a DCT-I), and
//! the cumulative integral in coefficient space, for the O(K log K) path of ESM 1.2.1.

use super::integral_from_start_with;
use nalgebra::Complex;

/// Chebyshev transforms on the Lobatto points of [`lobatto_unit`](super::lobatto_unit)`(K)`
/// by FFT (a DCT-I as a complex FFT of size 2K), for cumulative integration in O(K log K).
#[derive(Clone)]
pub struct ChebyshevTransform {
    k: usize,
    fft: std::sync::Arc<dyn rustfft::Fft<f64>>,
    /// `(−1)^n/(K c_n)` (`c_0 = c_K = 2`, else 1): cosine sums to coefficients.
    coefficient_scale: Vec<f64>,
    /// `½·(1/(2k))`, `k ≥ 1` (entry 0 unused), for integrals of series up to degree K + 4.
    half_reciprocal: Vec<f64>,
}

impl std::fmt::Debug for ChebyshevTransform {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChebyshevTransform")
            .field("k", &self.k)
            .finish()
    }
}

impl ChebyshevTransform {
    pub fn new(k: usize) -> Self {
        let fft = rustfft::FftPlanner::new().plan_fft_forward(2 * k);
        let kf = k as f64;
        let coefficient_scale = (0..=k)
            .map(|n| {
                let c = if n == 0 || n == k { 2.0 } else { 1.0 };
                let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
                sign / (kf * c)
            })
            .collect();
        let half_reciprocal = (0..k + 6).map(|n| 0.5 * (1.0 / (2.0 * n as f64))).collect();
        Self {
            k,
            fft,
            coefficient_scale,
            half_reciprocal,
        }
    }

    /// The 2K-point buffer of the even extension (the first 2K entries of `buf`, followed by
    /// the FFT's scratch). `buf` only grows, so a reused buffer is not zeroed again: callers
    /// write every entry of the extension, and the scratch needs no initial value.
    fn extension<'b>(&self, buf: &'b mut Vec<Complex<f64>>) -> &'b mut [Complex<f64>] {
        let needed = 2 * self.k + self.fft.get_inplace_scratch_len();
        if buf.len() < needed {
            buf.resize(needed, Complex::default());
        }
        &mut buf[..2 * self.k]
    }

    /// Cosine sums `F_j = Σ_{n=0}^{K} e_n cos(nπj/K)`, `j = 0..=K`, of the `e_n` whose even
    /// extension (`e_0`, `e_n/2` at n and 2K − n, `e_K`) [`Self::extension`] holds: the DFT of
    /// the extension, in place; the sums are its first K+1 entries.
    fn cosine_sums<'b>(&self, buf: &'b mut [Complex<f64>]) -> &'b [Complex<f64>] {
        let (data, scratch) = buf.split_at_mut(2 * self.k);
        self.fft.process_with_scratch(data, scratch);
        &data[..=self.k]
    }

    /// Chebyshev coefficients (in u = 2y − 1) of the degree-K interpolant of node values, into
    /// `out` (its previous contents are dropped; `buf` is the FFT's buffer).
    #[inline(always)]
    pub fn coefficients(
        &self,
        values: &[Complex<f64>],
        buf: &mut Vec<Complex<f64>>,
        out: &mut Vec<Complex<f64>>,
    ) {
        let k = self.k;
        // Ascending nodes u_j = −cos(πj/K): T_n(u_j) = (−1)^n cos(nπj/K). The DFT of the even
        // extension of e = (f_0, 2f_1, …, 2f_{K−1}, f_K) gives 2 Σ''_j f_j cos(nπj/K); the
        // extension holds e_n/2 = f_n in the middle.
        let data = self.extension(buf);
        data[..=k].copy_from_slice(&values[..=k]);
        let (head, tail) = data.split_at_mut(k + 1);
        for (mirror, &v) in tail.iter_mut().zip(head[1..k].iter().rev()) {
            *mirror = v;
        }
        let sums = self.cosine_sums(buf);
        out.resize(k + 1, Complex::default());
        for ((o, &g), &scale) in out.iter_mut().zip(sums).zip(&self.coefficient_scale) {
            *o = g * scale;
        }
    }

    /// Node values of a series of any degree, into `out` (its previous contents are dropped):
    /// coefficients above K are folded back (T_{K+m} = T_{K−m} on the Lobatto points) and the
    /// cosine sum is taken.
    #[inline(always)]
    pub fn values(
        &self,
        coeffs: &[Complex<f64>],
        buf: &mut Vec<Complex<f64>>,
        out: &mut Vec<Complex<f64>>,
    ) {
        let k = self.k;
        let data = self.extension(buf);
        data[..=k].fill(Complex::default());
        for (n, &c) in coeffs.iter().enumerate() {
            let idx = if n <= k { n } else { 2 * k - n };
            data[idx] += c;
        }
        for (n, v) in data[..=k].iter_mut().enumerate() {
            if n % 2 == 1 {
                *v = -*v;
            }
        }
        let (head, tail) = data.split_at_mut(k + 1);
        for v in head[1..k].iter_mut() {
            *v *= 0.5;
        }
        for (mirror, &v) in tail.iter_mut().zip(head[1..k].iter().rev()) {
            *mirror = v;
        }
        out.clear();
        out.extend_from_slice(self.cosine_sums(buf));
    }

    /// [`integral_from_start`](super::integral_from_start) into `out`, for series of degree up
    /// to K + 4 (the reciprocals come from a table; the same values and operations, so the same
    /// bits).
    #[inline(always)]
    pub fn integral_from_start_into(&self, coeffs: &[Complex<f64>], out: &mut Vec<Complex<f64>>) {
        let table = &self.half_reciprocal;
        if coeffs.len() < table.len() {
            integral_from_start_with(coeffs, |k| table[k], out);
        } else {
            integral_from_start_with(coeffs, |k| 0.5 * (1.0 / (2.0 * k as f64)), out);
        }
    }
}
