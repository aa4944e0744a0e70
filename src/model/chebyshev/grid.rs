//! [`BodyGrid`]: the body discretisation of C5 (K+1 Lobatto points in `σ = √s`), its
//! quadrature weights and cumulative-integration matrix, with the blocked matrix product.

use super::{
    barycentric_weights, clenshaw_curtis_unit, cumulative_integration_matrix, lobatto_unit,
    ChebyshevTransform,
};
use nalgebra::Complex;

/// The body discretisation of C5: K+1 Chebyshev–Lobatto points in `σ = √s`, with the
/// Clenshaw–Curtis weights and the cumulative-integration matrix for integrals in `s`.
#[derive(Debug, Clone)]
pub struct BodyGrid {
    /// K.
    pub k: usize,
    /// σ_j ascending, σ_0 = 0, σ_K = 1.
    pub sigma: Vec<f64>,
    /// s_j = σ_j².
    pub s: Vec<f64>,
    /// Weights of `∫₀¹ g ds = Σ_j weight_j g(s_j)` (= 2σ_j w_j).
    pub weight: Vec<f64>,
    /// Row-major `(K+1)²` matrix: `(∫₀^{s_j} g ds) = Σ_i cumulative[j(K+1)+i] g(s_i)`.
    pub cumulative: Vec<f64>,
    /// The same matrix in blocks of four rows, column-major inside a block
    /// (`blocked[(b(K+1) + i)·4 + r]` = row `4b + r`, column i), rows padded with zeros.
    blocked: Vec<f64>,
    /// Barycentric weights of the σ nodes.
    pub barycentric: Vec<f64>,
    /// FFT-based Chebyshev transforms on the σ nodes.
    pub transform: ChebyshevTransform,
}

impl BodyGrid {
    pub fn new(k: usize) -> Self {
        let sigma = lobatto_unit(k);
        let s: Vec<f64> = sigma.iter().map(|v| v * v).collect();
        let w = clenshaw_curtis_unit(k);
        let weight: Vec<f64> = sigma.iter().zip(&w).map(|(&sg, &w)| 2.0 * sg * w).collect();
        let q = cumulative_integration_matrix(k);
        let mut cumulative = vec![0.0; (k + 1) * (k + 1)];
        for j in 0..=k {
            for i in 0..=k {
                cumulative[j * (k + 1) + i] = q[j][i] * 2.0 * sigma[i];
            }
        }
        let n = k + 1;
        let blocks = n.div_ceil(4);
        let mut blocked = vec![0.0; blocks * n * 4];
        for j in 0..n {
            for i in 0..n {
                blocked[((j / 4) * n + i) * 4 + j % 4] = cumulative[j * n + i];
            }
        }
        Self {
            k,
            sigma,
            s,
            weight,
            cumulative,
            blocked,
            barycentric: barycentric_weights(k),
            transform: ChebyshevTransform::new(k),
        }
    }

    /// `∫₀¹ g ds`.
    pub fn integrate<T>(&self, g: &[T]) -> T
    where
        T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T> + Default,
    {
        g.iter()
            .zip(&self.weight)
            .fold(T::default(), |acc, (&v, &w)| acc + v * w)
    }

    /// [`BodyGrid::integrate`] of several node-value sets in one pass: each sum in node order
    /// (the same bits), the sums' chains of additions side by side instead of one after the
    /// other.
    #[inline(always)]
    pub fn integrate_each<const K: usize>(&self, g: [&[f64]; K]) -> [f64; K] {
        let n = self.weight.len();
        let g = g.map(|values| &values[..n]);
        let mut acc = [0.0; K];
        for (j, &w) in self.weight.iter().enumerate() {
            for k in 0..K {
                acc[k] += g[k][j] * w;
            }
        }
        acc
    }

    /// `G_j = ∫₀^{s_j} g ds` at every node, written into `out`.
    ///
    /// The matrix is stored column-major in blocks of four rows, so each step multiplies four
    /// contiguous matrix entries by one complex value (it vectorises; an AVX2 build of the same
    /// code is chosen at run time where available). Each row is summed in index order without
    /// fused multiply–adds, so the result is bit-identical whichever path runs.
    pub fn cumulative_into(&self, g: &[Complex<f64>], out: &mut [Complex<f64>]) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                unsafe { cumulative_avx2(self, g, out) };
                return;
            }
        }
        cumulative_generic(self, g, out);
    }
}

#[inline(always)]
fn cumulative_kernel(grid: &BodyGrid, g: &[Complex<f64>], out: &mut [Complex<f64>]) {
    let n = grid.k + 1;
    let g = &g[..n];
    for (b, chunk) in out[..n].chunks_mut(4).enumerate() {
        let block = &grid.blocked[b * n * 4..(b + 1) * n * 4];
        let mut re = [0.0f64; 4];
        let mut im = [0.0f64; 4];
        for (col, v) in block.chunks_exact(4).zip(g) {
            for r in 0..4 {
                re[r] += col[r] * v.re;
                im[r] += col[r] * v.im;
            }
        }
        for (r, o) in chunk.iter_mut().enumerate() {
            *o = Complex::new(re[r], im[r]);
        }
    }
}

fn cumulative_generic(grid: &BodyGrid, g: &[Complex<f64>], out: &mut [Complex<f64>]) {
    cumulative_kernel(grid, g, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn cumulative_avx2(grid: &BodyGrid, g: &[Complex<f64>], out: &mut [Complex<f64>]) {
    cumulative_kernel(grid, g, out)
}
