//! Fig. 4: representative body shapes of Π(m), rank-ordered from the COT-optimal to the
//! U-optimal organism, for the masses of `figures.fig4.masses`: one row per mass, each shape
//! drawn in side view (height d(x), top) and top view (width b(x), bottom), filled with the
//! colour of its normalised speed Ũ = U/(0.50 m^0.27) (colour bar on the right).
//!
//! Every shape is drawn in units of the allometric length L_a = 0.443 m^0.321 of its mass, at
//! one scale per row (the scale bar left of the row is L_a), so a shape longer than L_a
//! appears longer than its neighbours. d and b are eq. (9) and the NACA-00 width (MODEL.md C4), the full
//! height and width, drawn symmetric about the body axis.

use super::stage::FigureStage;
use super::stage::{
    fig_err, front_at, mass_panels, per_mass_figure_spec, per_mass_fronts, Caption, FrontTable,
};
use super::style::{self, draw_rich, rich_width};
use super::{Figure, FigureError};
use crate::config::ResolvedConfig;
use crate::model::shape::ShapeParams;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, StageError};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Points along a shape outline.
const SAMPLES: usize = 81;

/// L_a = 0.443 m^0.321 \[m\] (the paper's Fig. 4 caption).
pub fn allometric_length(m: f64) -> f64 {
    0.443 * m.powf(0.321)
}

/// One drawn shape.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeDrawing {
    /// Row in `front[m]` (ascending U).
    pub row: usize,
    /// U [m/s], Ũ [–], COT [–].
    pub u: f64,
    pub u_norm: f64,
    pub cot: f64,
    /// L / L_a.
    pub length_ratio: f64,
    /// `(x/L_a, d/L_a)`: side view.
    pub side: Vec<(f64, f64)>,
    /// `(x/L_a, b/L_a)`: top view.
    pub top: Vec<(f64, f64)>,
}

/// The shapes of one mass.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeRow {
    pub m: f64,
    /// L_a \[m\].
    pub l_a: f64,
    pub shapes: Vec<ShapeDrawing>,
}

/// `k` rows of a front sorted by ascending U, evenly spread by rank from the first
/// (COT-optimal end) to the last (U-optimal); all rows when the front has at most `k`.
pub fn spread_rows(n: usize, k: usize) -> Vec<usize> {
    if n == 0 || k == 0 {
        return Vec::new();
    }
    if n <= k {
        return (0..n).collect();
    }
    if k == 1 {
        return vec![n - 1];
    }
    let mut v: Vec<usize> = (0..k)
        .map(|i| ((i * (n - 1)) as f64 / (k - 1) as f64).round() as usize)
        .collect();
    v.dedup();
    v
}

fn shape_of(f: &FrontTable, row: usize) -> Option<ShapeDrawing> {
    let get = |c: &str| f.at(c, Some(row));
    let p = ShapeParams {
        tail_height: get("D_over_L"),
        width: get("B_over_L"),
        coefficients: [get("C0"), get("C1"), get("C2")],
    };
    let ratio = get("L") / allometric_length(f.m);
    if !(ratio.is_finite() && ratio > 0.0 && p.tail_height.is_finite() && p.width.is_finite()) {
        return None;
    }
    let xs = (0..SAMPLES).map(|i| i as f64 / (SAMPLES - 1) as f64);
    let side = xs
        .clone()
        .map(|x| (x * ratio, p.height(x.sqrt()).max(0.0) * ratio))
        .collect();
    let top = xs
        .map(|x| (x * ratio, p.width_at(x.sqrt()).max(0.0) * ratio))
        .collect();
    Some(ShapeDrawing {
        row,
        u: get("U"),
        u_norm: get("U_norm"),
        cot: get("COT"),
        length_ratio: ratio,
        side,
        top,
    })
}

/// The shapes of Fig. 4 (pure): for each of `masses`, `per_mass` shapes of Π(m) spread by rank
/// ([`spread_rows`]). Every mass must have a front; `front` rows are in ascending U.
pub fn fig4_data(
    fronts: &[FrontTable],
    masses: &[f64],
    per_mass: usize,
) -> Result<Vec<ShapeRow>, FigureError> {
    masses
        .iter()
        .map(|&m| {
            let f = front_at(fronts, m, "Fig. 4")?;
            Ok(ShapeRow {
                m,
                l_a: allometric_length(m),
                shapes: spread_rows(f.len(), per_mass)
                    .into_iter()
                    .filter_map(|r| shape_of(f, r))
                    .collect(),
            })
        })
        .collect()
}

/// Viridis-like colour map on [0, 1].
pub fn colour_map(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 6] = [
        (68.0, 1.0, 84.0),
        (65.0, 68.0, 135.0),
        (42.0, 120.0, 142.0),
        (34.0, 168.0, 132.0),
        (122.0, 209.0, 81.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The renderer of Fig. 4.
#[derive(Debug, Clone)]
pub struct Fig4 {
    pub rows: Vec<ShapeRow>,
}

const ROW_H: i32 = 500;
const LEFT: i32 = 420;
const BAR_W: i32 = 420;
const TOP: i32 = 110;
const WIDTH: u32 = 2700;

impl Fig4 {
    fn u_range(&self) -> (f64, f64) {
        let v: Vec<f64> = self
            .rows
            .iter()
            .flat_map(|r| r.shapes.iter().map(|s| s.u_norm))
            .filter(|v| v.is_finite())
            .collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi - lo < 1e-9 {
            (lo - 0.05, hi + 0.05)
        } else {
            (lo, hi)
        }
    }
    fn columns(&self) -> usize {
        self.rows
            .iter()
            .map(|r| r.shapes.len())
            .max()
            .unwrap_or(1)
            .max(1)
    }
}

impl Figure for Fig4 {
    fn name(&self) -> &str {
        "fig4"
    }

    fn size(&self) -> (u32, u32) {
        (
            WIDTH,
            (TOP + ROW_H * self.rows.len().max(1) as i32 + 60) as u32,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let cols = self.columns() as i32;
        let cell_w = (WIDTH as i32 - LEFT - BAR_W) / cols;
        let (u_lo, u_hi) = self.u_range();
        let t = |u: f64| (u - u_lo) / (u_hi - u_lo);

        draw_rich(
            root,
            (LEFT, 30),
            "side view d(x) above, top view b(x) below; rank from COT-optimal (left) to U-optimal (right); bar: L_{a} = 0.443 m^{0.321}",
            style::FONT_LEGEND,
            false,
        )?;
        for (ri, row) in self.rows.iter().enumerate() {
            let y0 = TOP + ri as i32 * ROW_H;
            let mid_side = y0 + ROW_H / 4 + 20;
            let mid_top = y0 + 3 * ROW_H / 4;
            // One scale [px per L_a] per row: its longest shape fits a cell, its deepest a
            // quarter row; the scale bar shows L_a.
            let max_ratio = row
                .shapes
                .iter()
                .map(|s| s.length_ratio)
                .fold(0.2f64, f64::max);
            let max_depth = row
                .shapes
                .iter()
                .flat_map(|s| s.side.iter().chain(&s.top).map(|p| p.1))
                .fold(0.02f64, f64::max);
            let scale = (0.9 * cell_w as f64 / max_ratio).min(0.42 * ROW_H as f64 / max_depth);
            let bar = (scale.round() as i32).min(LEFT - 60);
            let by = y0 + ROW_H / 2 + 110;
            root.draw(&PathElement::new(
                vec![(30, by), (30 + bar, by)],
                BLACK.stroke_width(5),
            ))?;
            for x in [30, 30 + bar] {
                root.draw(&PathElement::new(
                    vec![(x, by - 12), (x, by + 12)],
                    BLACK.stroke_width(4),
                ))?;
            }
            draw_rich(root, (30, by + 20), "L_{a}", style::FONT_LEGEND, false)?;
            draw_rich(
                root,
                (30, y0 + ROW_H / 2 - 60),
                &format!("m = {} kg", style::scientific(row.m)),
                style::FONT_LABEL,
                false,
            )?;
            draw_rich(
                root,
                (30, y0 + ROW_H / 2 + 10),
                &format!("L_{{a}} = {:.3} m", row.l_a),
                style::FONT_LEGEND,
                false,
            )?;
            style::panel_tag(&root.clone().shrink((0, y0 - 10), (LEFT, 80)), ri)?;
            for (ci, s) in row.shapes.iter().enumerate() {
                let x0 = LEFT
                    + ci as i32 * cell_w
                    + ((cell_w as f64 - s.length_ratio * scale) / 2.0) as i32;
                let colour = colour_map(t(s.u_norm));
                for (pts, mid) in [(&s.side, mid_side), (&s.top, mid_top)] {
                    let px = |x: f64| x0 + (x * scale).round() as i32;
                    let half = |v: f64| (v * scale / 2.0).round() as i32;
                    let mut poly: Vec<(i32, i32)> =
                        pts.iter().map(|&(x, v)| (px(x), mid - half(v))).collect();
                    poly.extend(pts.iter().rev().map(|&(x, v)| (px(x), mid + half(v))));
                    root.draw(&Polygon::new(poly.clone(), colour.filled()))?;
                    poly.push(poly[0]);
                    root.draw(&PathElement::new(poly, BLACK.stroke_width(2)))?;
                }
                let label = format!("U = {} m/s", significant(s.u));
                let w = rich_width(root, &label, style::FONT_TICK)? as i32;
                draw_rich(
                    root,
                    (
                        LEFT + ci as i32 * cell_w + (cell_w - w) / 2,
                        y0 + ROW_H - 70,
                    ),
                    &label,
                    style::FONT_TICK,
                    false,
                )?;
            }
        }

        // Colour bar.
        let (cx, cy0) = (WIDTH as i32 - BAR_W + 90, TOP + 40);
        let cy1 = (TOP + ROW_H * self.rows.len().max(1) as i32 - 80).max(cy0 + 300);
        let steps = 100;
        for k in 0..steps {
            let f0 = k as f64 / steps as f64;
            let ya = cy1 - ((cy1 - cy0) as f64 * (k + 1) as f64 / steps as f64) as i32;
            let yb = cy1 - ((cy1 - cy0) as f64 * f0) as i32;
            root.draw(&Rectangle::new(
                [(cx, ya), (cx + 60, yb)],
                colour_map(f0 + 0.5 / steps as f64).filled(),
            ))?;
        }
        root.draw(&Rectangle::new(
            [(cx, cy0), (cx + 60, cy1)],
            BLACK.stroke_width(2),
        ))?;
        for k in 0..=4 {
            let f = k as f64 / 4.0;
            let y = cy1 - ((cy1 - cy0) as f64 * f) as i32;
            root.draw(&PathElement::new(
                vec![(cx + 60, y), (cx + 76, y)],
                BLACK.stroke_width(3),
            ))?;
            draw_rich(
                root,
                (cx + 86, y - 22),
                &significant(u_lo + f * (u_hi - u_lo)),
                style::FONT_TICK,
                false,
            )?;
        }
        draw_rich(
            root,
            (cx - 80, (cy0 + cy1) / 2 + 300),
            "Ũ = U/(0.50 m^{0.27}) [–]",
            style::FONT_LABEL,
            true,
        )?;
        Ok(())
    }
}

/// Three significant digits, without exponent for 10⁻³ ≤ |v| < 10⁴.
fn significant(v: f64) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    let digits = (2 - a.log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.digits$}")
}

const COLUMNS: [&str; 8] = [
    "L", "U_norm", "D_over_L", "B_over_L", "C0", "C1", "C2", "Re",
];

/// The `fig4` stage.
pub struct Fig4Stage;

impl FigureStage for Fig4Stage {
    type Drawing = Fig4;
    crate::stage_kind!("fig4");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        per_mass_figure_spec(cfg, "fig4", &cfg.figures.fig4.masses)
    }
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(Fig4, Caption), StageError> {
        let k: usize = ctx.param("figures.fig4.shapes_per_mass")?;
        let (masses, fronts) = per_mass_fronts(ctx, inputs, "fig4", &COLUMNS)?;
        let fig = Fig4 {
            rows: fig4_data(&fronts, &masses, k).map_err(fig_err)?,
        };
        let list: Vec<String> = masses.iter().map(|&m| style::scientific(m)).collect();
        let caption = Caption {
            name: "fig4".into(),
            title: "Fig. 4: representative body shapes of Π(m)".into(),
            text: format!(
                "Up to {k} shapes of Π(m) per mass (m = {} kg), evenly spread by rank from the \
                 COT-optimal (left) to the U-optimal (right) organism; side view (height d(x)) \
                 above, top view (width b(x)) below, in units of the \
                 allometric length L_a = 0.443 m^0.321 (one scale per mass, shown by the bar \
                 left of the row); fill colour: normalised \
                 speed Ũ = U/(0.50 m^0.27); the speed U of each organism below it.",
                list.join(", ")
            ),
            panels: mass_panels(&masses),
            differences: vec![
                "Colour is Ũ (one colour bar for all masses) rather than U, whose range spans \
                 decades across the masses."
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
    fn rows_spread_from_cot_to_u_optimal() {
        assert_eq!(spread_rows(10, 3), vec![0, 5, 9]);
        assert_eq!(spread_rows(2, 5), vec![0, 1]);
        assert_eq!(spread_rows(7, 1), vec![6]);
        assert!(spread_rows(0, 3).is_empty());
    }

    #[test]
    fn colours_and_labels() {
        assert_eq!(colour_map(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour_map(1.0), RGBColor(253, 231, 37));
        assert_eq!(significant(0.01234), "0.0123");
        assert_eq!(significant(12.345), "12.3");
        for l in ["Ũ = U/(0.50 m^{0.27}) [–]", "L_{a} = 0.443 m^{0.321}"] {
            assert_eq!(style::missing_glyphs(l), Vec::<char>::new(), "{l}");
        }
    }
}
