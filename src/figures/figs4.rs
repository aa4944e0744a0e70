//! ESM Fig. S4: convergence of the corrected motion representation (S.8) with the order N of
//! the Chebyshev expansion.
//!
//! For each N the corrected imposed motion `Ĥ(s) = Σ_n R_n B_n(s)` is built from the three
//! corrected basis motions of [`crate::model::motion::basis_motion`] (S.3–S.8, MODEL.md C12),
//! and `max_s |χ(s)|` is taken on a uniform grid for χ = Ĥ and its first four s-derivatives
//! (the fourth from the Chebyshev coefficients of the third, d/ds = 2 d/du). `|Ĥ|` is the
//! amplitude of the time-harmonic motion, so `max_s |χ|` is `max_{x,t}` of the real motion.
//! The figure shows the ESM's relative difference
//! `Δ_χ(N) = (max χ^N − max χ^{N−1}) / max χ^N` (its absolute value, on a log axis; exact zeros
//! cannot be shown and leave a gap).

use super::stage::FigureStage;
use super::stage::{single_panel_spec, Caption};
use super::style::{self, Axis, LegendPos, LineStyle, Marker, MarkerShape, Panel};
use super::{Figure, FigureError};
use crate::config::ResolvedConfig;
use crate::model::chebyshev::{clenshaw, derivative_coefficients};
use crate::model::constants::CorrectionConstants;
use crate::model::motion::{basis_motion, envelope_coefficients, envelope_minimum, MotionSettings};
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, StageError};
use nalgebra::Complex;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};

type C64 = Complex<f64>;

/// Number of derivatives shown besides the motion itself.
pub const N_DERIVATIVES: usize = 4;

/// Inputs of Fig. S4.
#[derive(Debug, Clone, PartialEq)]
pub struct S4Params {
    /// Smallest N with a Δ (the maximum at N − 1 is computed too); at least 5 (the S.7 fix
    /// changes four coefficients, so N − 1 ≥ 4).
    pub n_min: usize,
    /// Largest N.
    pub n_max: usize,
    /// Envelope coefficients `(R0, R1)`; `R2 = 1 − R0 − R1` (C2). Must give `r > 0`.
    pub r0_r1: (f64, f64),
    /// Body wavelength λ_b/L.
    pub wavelength: f64,
    /// α of S.5.
    pub alpha: f64,
    /// Integration constants of the correction (C12 item 5).
    pub constants: CorrectionConstants,
    /// Points of the uniform grid in s on which maxima are taken.
    pub grid: usize,
}

impl Default for S4Params {
    /// A (sub)carangiform envelope, `r(0) = 0.1 ĥ_T`, `r(L) = ĥ_T`, with the paper's
    /// λ_b/L = 1 and α = 35, N = 5 … 60.
    fn default() -> Self {
        Self {
            n_min: 5,
            n_max: 60,
            r0_r1: (0.4, 0.45),
            wavelength: 1.0,
            alpha: 35.0,
            constants: CorrectionConstants::Mid,
            grid: 2001,
        }
    }
}

/// Series of Fig. S4.
#[derive(Debug, Clone, PartialEq)]
pub struct S4Data {
    pub params: S4Params,
    /// The orders N (n_min ..= n_max).
    pub orders: Vec<usize>,
    /// `maxima[k][i]` = `max_s |d^k Ĥ/ds^k|` at order `orders[i]` (k = 0..=4), over ĥ_T.
    pub maxima: [Vec<f64>; N_DERIVATIVES + 1],
    /// `delta[k][i]` = `|Δ_χ|` for χ = d^k Ĥ/ds^k at order `orders[i]`.
    pub delta: [Vec<f64>; N_DERIVATIVES + 1],
}

/// `max_s |d^k Ĥ/ds^k|`, k = 0..=4, of the corrected motion of order `n`.
fn maxima_at(p: &S4Params, n: usize) -> [f64; N_DERIVATIVES + 1] {
    let settings = MotionSettings {
        order: n,
        wavelength: p.wavelength,
        alpha: p.alpha,
        correct: true,
        constants: p.constants,
    };
    let r = envelope_coefficients(p.r0_r1.0, p.r0_r1.1);
    let basis: Vec<_> = (0..3).map(|j| basis_motion(j, &settings)).collect();
    let combine = |pick: &dyn Fn(usize) -> Vec<C64>| -> Vec<C64> {
        let mut out: Vec<C64> = Vec::new();
        for (j, &rj) in r.iter().enumerate() {
            let c = pick(j);
            if out.len() < c.len() {
                out.resize(c.len(), C64::default());
            }
            for (o, v) in out.iter_mut().zip(c) {
                *o += v * rj;
            }
        }
        out
    };
    let d0 = combine(&|j| basis[j].coeffs.clone());
    let d1 = combine(&|j| basis[j].d1.clone());
    let d2 = combine(&|j| basis[j].d2.clone());
    let d3 = combine(&|j| basis[j].d3.clone());
    let d4: Vec<C64> = derivative_coefficients(&d3)
        .into_iter()
        .map(|v| v * 2.0)
        .collect();
    let series = [d0, d1, d2, d3, d4];
    let mut out = [0.0; N_DERIVATIVES + 1];
    for (o, c) in out.iter_mut().zip(&series) {
        *o = (0..p.grid)
            .map(|i| {
                let s = i as f64 / (p.grid - 1) as f64;
                clenshaw(c, 2.0 * s - 1.0).norm()
            })
            .fold(0.0, f64::max);
    }
    out
}

/// Compute the Fig. S4 series (pure; ~0.1 s for the defaults).
pub fn s4_data(p: &S4Params) -> Result<S4Data, FigureError> {
    let bad = |m: String| Err(FigureError::InvalidInput(format!("Fig. S4: {m}")));
    if p.n_min < 5 || p.n_max < p.n_min || p.n_max > 400 {
        return bad(format!(
            "orders {}..={} (need 5 ≤ n_min ≤ n_max ≤ 400)",
            p.n_min, p.n_max
        ));
    }
    if !(p.wavelength.is_finite() && p.wavelength > 0.0 && p.alpha.is_finite() && p.alpha > 0.0) {
        return bad(format!(
            "λ_b/L = {} and α = {} must be positive",
            p.wavelength, p.alpha
        ));
    }
    if p.grid < 3 {
        return bad(format!("grid of {} points", p.grid));
    }
    let r = envelope_coefficients(p.r0_r1.0, p.r0_r1.1);
    if !r.iter().all(|v| v.is_finite()) || envelope_minimum(r) <= 0.0 {
        return bad(format!("envelope R = {r:?} is not positive on [0, 1]"));
    }
    let all: Vec<[f64; N_DERIVATIVES + 1]> =
        (p.n_min - 1..=p.n_max).map(|n| maxima_at(p, n)).collect();
    let orders: Vec<usize> = (p.n_min..=p.n_max).collect();
    let maxima = std::array::from_fn(|k| all[1..].iter().map(|m| m[k]).collect());
    let delta = std::array::from_fn(|k| {
        all.windows(2)
            .map(|w| ((w[1][k] - w[0][k]) / w[1][k]).abs())
            .collect()
    });
    Ok(S4Data {
        params: p.clone(),
        orders,
        maxima,
        delta,
    })
}

/// Legend labels of χ = ĥ and its derivatives (markup of [`style::parse_markup`]).
pub const CHI_LABELS: [&str; N_DERIVATIVES + 1] = [
    "χ = ĥ",
    "χ = dĥ/ds",
    "χ = d²ĥ/ds²",
    "χ = d³ĥ/ds³",
    "χ = d⁴ĥ/ds⁴",
];
/// Axis labels.
pub const X_LABEL: &str = "Chebyshev order N";
pub const Y_LABEL: &str = "|Δ_{χ}|";

/// The renderer of Fig. S4.
#[derive(Debug, Clone)]
pub struct FigS4 {
    pub data: S4Data,
    /// Canvas size \[px\] (default [`style::SINGLE_PANEL`]).
    pub size: (u32, u32),
}

impl FigS4 {
    pub fn new(data: S4Data) -> Self {
        Self {
            data,
            size: style::SINGLE_PANEL,
        }
    }
}

impl Figure for FigS4 {
    fn name(&self) -> &str {
        "figs4"
    }

    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let d = &self.data;
        let n_hi = (d.params.n_max as f64 / 10.0).ceil() * 10.0;
        let x = Axis::linear(X_LABEL, 0.0, n_hi, 10.0)?;
        let y = Axis::log_covering(Y_LABEL, d.delta.iter().flatten().copied())?;
        let mut panel = Panel::new(root, x, y)?;
        for (k, series) in d.delta.iter().enumerate() {
            let colour = style::SERIES[k % style::SERIES.len()];
            let pts: Vec<(f64, f64)> = d
                .orders
                .iter()
                .zip(series)
                .map(|(&n, &v)| (n as f64, v))
                .collect();
            let line = LineStyle::solid(colour);
            let mut marker = Marker::new(MarkerShape::FilledCircle, colour);
            marker.size = 9;
            panel.line(&pts, line, None)?;
            panel.markers(&pts, marker, None)?;
            panel.legend_entry(
                style::LegendSymbol::LineWithMarker(line, marker),
                CHI_LABELS[k],
            );
        }
        panel.legend(LegendPos::Auto)?;
        Ok(())
    }
}

/// The `figs4` stage: Fig. S4 from the model constants (no upstream instance).
pub struct FigS4Stage;

impl FigureStage for FigS4Stage {
    type Drawing = FigS4;
    crate::stage_kind!("figs4");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        single_panel_spec(cfg, "figs4").param(cfg, "model")
    }
    fn draw(&self, ctx: &Ctx, _inputs: &Inputs) -> Result<(FigS4, Caption), StageError> {
        use super::stage::{fig_err, single_panel_size, Caption};
        let orders: Vec<usize> = ctx.param("figures.figs4.orders")?;
        let model: crate::model::ModelConstants = ctx.param("model")?;
        let (Some(&n_min), Some(&n_max)) = (orders.iter().min(), orders.iter().max()) else {
            return Err(StageError::Param {
                path: "figures.figs4.orders".into(),
                message: "empty".into(),
            });
        };
        let params = S4Params {
            n_min,
            n_max,
            wavelength: model.lambda_b_over_l,
            alpha: model.alpha,
            constants: model.correction_constants,
            ..S4Params::default()
        };
        let mut fig = FigS4::new(s4_data(&params).map_err(fig_err)?);
        fig.size = single_panel_size(ctx)?;
        let caption = Caption {
            name: "figs4".into(),
            title: "Fig. S4: convergence of the corrected motion with the Chebyshev order N".into(),
            text: format!(
                "|Δ_χ(N)| = |max χ^N − max χ^(N−1)| / max χ^N for χ = ĥ and its first four \
                 s-derivatives, N = {n_min} … {n_max}, for the envelope R = (0.4, 0.45, 0.15), \
                 λ_b/L = {}, α = {} and the `{:?}` correction constants (maxima on 2001 points). \
                 Every Δ falls below 10⁻⁶ by N ≈ 27; beyond N ≈ 33 round-off dominates.",
                model.lambda_b_over_l, model.alpha, model.correction_constants
            ),
            panels: vec!["single panel: |Δ_χ| against N, one line per χ".into()],
            differences: vec![
                "The ESM does not give the envelope of its example; ours is a (sub)carangiform \
                 one. Every N from the smallest to the largest of `figures.figs4.orders` is \
                 computed; `figures.figs4.mass` is not used (the motion is scale-free)."
                    .into(),
            ],
        };
        Ok((fig, caption))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_parameters_are_errors_not_panics() {
        let p = S4Params::default();
        for bad in [
            S4Params {
                n_min: 4,
                ..p.clone()
            },
            S4Params {
                n_max: 3,
                ..p.clone()
            },
            S4Params {
                alpha: f64::NAN,
                ..p.clone()
            },
            S4Params {
                r0_r1: (0.0, 1.0),
                ..p.clone()
            },
            S4Params {
                grid: 1,
                ..p.clone()
            },
        ] {
            assert!(matches!(s4_data(&bad), Err(FigureError::InvalidInput(_))));
        }
    }

    #[test]
    fn labels_have_glyphs_in_the_embedded_font() {
        for l in CHI_LABELS.iter().chain([&X_LABEL, &Y_LABEL]) {
            assert_eq!(style::missing_glyphs(l), Vec::<char>::new(), "{l}");
        }
    }
}
