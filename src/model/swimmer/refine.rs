//! The refinement of max|μ| between the nodes (C15), the muscle station at a section (C7) and
//! the parabolic refinement of node maxima, with [`MuSearch`], how the muscle sampling is done.

use super::{Model, C64};
use crate::model::chebyshev::{barycentric_pair, pair_columns, PairColumns};
use crate::model::muscle::{lane_argmax, station_mu_max_dense, HillConstants, Precision, Station};
use crate::model::shape::{Section, ShapeBasis, ShapeParams};

/// Number of points in σ at which a local maximum of |μ| is refined, and the phases per period
/// there (C15).
const REFINE_POINTS: usize = 21;
pub(super) const REFINE_PHASES: usize = 128;

impl Model {
    /// max|μ| with the refinement of C15: every local maximum over the nodes within 2 % of the
    /// largest is re-evaluated on a grid of [`REFINE_POINTS`] points between its neighbours
    /// (barycentric interpolation of M̂ and H'' in σ), with 128 phases per period plus the exact
    /// kink. With [`MuSearch::Exhaustive`] every grid point is evaluated (C15 as written); with
    /// [`MuSearch::Hierarchical`] only 10 of the 21 (every fourth point, then ±2 and ±1 around
    /// the best so far), which finds the same grid maximum whenever the values along the grid
    /// are unimodal (docs/model.md; `tests/model.rs` measures the difference).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn refine_mu(
        &self,
        shape: &ShapeParams,
        moment: &[C64],
        hss: &[C64],
        mu_node: &[f64],
        omega: f64,
        length: f64,
        hill: &HillConstants,
        search: MuSearch,
        scratch: &mut Vec<f64>,
    ) -> f64 {
        let grid = &self.grid;
        let last = grid.k;
        let best = mu_node[1..last].iter().fold(0.0f64, |m, &v| m.max(v));
        let mut result = best;
        // The phase samples' buffer, then M̂ and H'' as columns for the interpolation.
        let phases = self.refine_phases.len();
        scratch.resize(phases + 4 * moment.len(), 0.0);
        let (scratch, columns) = scratch.split_at_mut(phases);
        let at = RefineInputs {
            shape,
            values: pair_columns(moment, hss, columns),
            omega,
            length,
            hill,
        };
        for j in 1..last {
            let v = mu_node[j];
            let is_local_max = v >= mu_node[j - 1] && v >= mu_node[j + 1];
            if !is_local_max || v < 0.98 * best {
                continue;
            }
            let (a, b) = (grid.sigma[j - 1], grid.sigma[j + 1]);
            let sigma_at = |i: usize| a + (b - a) * i as f64 / (REFINE_POINTS - 1) as f64;
            match search {
                MuSearch::Exhaustive => {
                    for i in 0..REFINE_POINTS {
                        let v = self.refine_point(&at, j, sigma_at(i), scratch);
                        result = result.max(v);
                    }
                }
                MuSearch::Hierarchical => {
                    // Every fourth point, then ±2 and ±1 around the best so far; ties keep
                    // the first (lowest i), as a scan would. One call site, so that the
                    // point's evaluation is inlined into the vector build.
                    let mut values = [f64::NAN; REFINE_POINTS];
                    let mut best_i: usize = 0;
                    const COARSE: usize = REFINE_POINTS.div_ceil(4);
                    for stage in 0..3 {
                        let mut points = [None; COARSE];
                        if stage == 0 {
                            for (k, p) in points.iter_mut().enumerate() {
                                *p = Some(4 * k).filter(|&i| i < REFINE_POINTS);
                            }
                        } else {
                            let (centre, step) = (best_i, [2, 1][stage - 1]);
                            points[0] = centre.checked_sub(step);
                            points[1] = Some(centre + step).filter(|&i| i < REFINE_POINTS);
                        }
                        for i in points.into_iter().flatten() {
                            if values[i].is_nan() {
                                values[i] = self.refine_point(&at, j, sigma_at(i), scratch);
                            }
                            let (v, b) = (values[i], values[best_i]);
                            if b.is_nan() || v > b || (v == b && i < best_i) {
                                best_i = i;
                            }
                        }
                    }
                    result = result.max(values[best_i]);
                }
            }
        }
        result
    }

    /// max_t |μ| at σ = `sg` of the refinement grid around node `j` (0 where b = 0 or outside
    /// the body).
    #[inline(always)]
    fn refine_point(&self, at: &RefineInputs<'_>, j: usize, sg: f64, scratch: &mut [f64]) -> f64 {
        if sg <= 0.0 || sg >= 1.0 {
            return 0.0;
        }
        let grid = &self.grid;
        let basis = ShapeBasis::at(sg);
        let sec = Section::new(at.shape.height_from(&basis), at.shape.width_from(&basis));
        if sec.b <= 0.0 || sec.area <= 0.0 {
            return 0.0;
        }
        // sg lies between the neighbours of node j (the last point may round an ulp past
        // σ_{j+1}; no other node is that close), so only these three can equal it.
        let bracket = j - 1..j + 2;
        let (nodes, weights) = (&grid.sigma, &grid.barycentric);
        let [m_hat, curv] = barycentric_pair(nodes, weights, at.values, sg, bracket);
        let st = muscle_station(m_hat, curv, &sec, at.omega, at.length, self.constants.mu0);
        station_mu_max_dense(&st, at.hill, &self.refine_phases, scratch)
    }
}

/// What [`Model::refine_point`] needs of one evaluation: the shape, the bending moment M̂ [N m]
/// and curvature H''·L at the nodes (in this order, as columns), ω [1/s], L [m] and the Hill
/// constants.
#[derive(Clone, Copy)]
struct RefineInputs<'a> {
    shape: &'a ShapeParams,
    values: PairColumns<'a>,
    omega: f64,
    length: f64,
    hill: &'a HillConstants,
}

/// How the muscle sampling of C15 is computed: the refinement of max|μ| (`Model::refine_mu`, C15)
/// and the precision of the phase samples ([`Precision`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuSearch {
    /// Every point of the 21-point grid, phase samples in f64 (C15 as written): the reference.
    Exhaustive,
    /// 10 of the 21 points (the same maximum for unimodal values) and phase samples in f32
    /// (the default; within 1e-4 of the reference, issue 2's criterion, measured in
    /// `tests/model.rs`).
    Hierarchical,
}

impl MuSearch {
    /// The precision of the phase samples.
    pub(super) fn precision(self) -> Precision {
        match self {
            MuSearch::Exhaustive => Precision::Double,
            MuSearch::Hierarchical => Precision::Single,
        }
    }
}

/// The muscle station at a section (C7): bending moment `m_hat` [N m], curvature rate
/// `iω H''/L` from the curvature `curv` = H''·L of the motion over L [1/(m s)], half width
/// `b/2` [m] and muscle area `A_m = μ0 A/2` [m²].
#[inline(always)]
pub(super) fn muscle_station(
    m_hat: C64,
    curv: C64,
    sec: &Section,
    omega: f64,
    length: f64,
    mu0: f64,
) -> Station {
    let rate_scale = omega / length;
    Station {
        moment: m_hat,
        curvature_rate: C64::new(-curv.im * rate_scale, curv.re * rate_scale),
        half_width: 0.5 * sec.b * length,
        muscle_area: 0.5 * mu0 * sec.area * length * length,
    }
}

/// Maximum of node values refined by a parabola through the three nodes around the discrete
/// maximum (abscissa σ; C15).
#[inline(always)]
pub(super) fn refine_parabola(x: &[f64], v: &[f64]) -> f64 {
    if v.len() < 3 {
        return f64::NEG_INFINITY;
    }
    // The first maximum over the interior nodes (index 0 there is node 1).
    let (inner, best) = lane_argmax(&v[1..v.len() - 1]);
    let jm = inner + 1;
    if jm <= 1 || jm + 2 >= v.len() {
        return best;
    }
    let (x0, x1, x2) = (x[jm - 1], x[jm], x[jm + 1]);
    let (y0, y1, y2) = (v[jm - 1], v[jm], v[jm + 1]);
    // Vertex of the interpolating parabola (unequal spacing).
    let d01 = (y1 - y0) / (x1 - x0);
    let d12 = (y2 - y1) / (x2 - x1);
    let a = (d12 - d01) / (x2 - x0);
    if a >= 0.0 {
        return best;
    }
    let xv = 0.5 * (x0 + x1) - d01 / (2.0 * a);
    if xv < x0 || xv > x2 {
        return best;
    }
    let yv = y1 + d01 * (xv - x1) + a * (xv - x0) * (xv - x1);
    best.max(yv)
}
