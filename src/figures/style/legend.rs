//! Legends: where a panel's legend goes (the corner hiding the fewest data points), the
//! symbol in front of each label, and the figure-wide legend strip of multi-panel figures.

use super::marks::{band_style, marker_element, Dash, LineStyle, Marker};
use super::text::{draw_rich, rich_width, FONT_LEGEND};
use crate::figures::FigureError;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendPos {
    /// The corner of the plot area with the fewest drawn data points under the legend box.
    Auto,
    UpperLeft,
    UpperRight,
    LowerLeft,
    LowerRight,
}

/// The corner (never `Auto`) where a box covering the fractions `box_frac` (width, height) of
/// the plot area holds the fewest of `points` (plot coordinates); ties go to upper right, upper
/// left, lower right, lower left.
pub fn least_crowded_corner(
    points: &[(f64, f64)],
    x_range: (f64, f64),
    y_range: (f64, f64),
    box_frac: (f64, f64),
) -> LegendPos {
    let fx = |x: f64| (x - x_range.0) / (x_range.1 - x_range.0);
    let fy = |y: f64| (y - y_range.0) / (y_range.1 - y_range.0);
    let corners = [
        (LegendPos::UpperRight, true, true),
        (LegendPos::UpperLeft, false, true),
        (LegendPos::LowerRight, true, false),
        (LegendPos::LowerLeft, false, false),
    ];
    let count = |right: bool, upper: bool| {
        points
            .iter()
            .filter(|&&(x, y)| {
                let (u, v) = (fx(x), fy(y));
                let in_x = if right {
                    u >= 1.0 - box_frac.0
                } else {
                    u <= box_frac.0
                };
                let in_y = if upper {
                    v >= 1.0 - box_frac.1
                } else {
                    v <= box_frac.1
                };
                in_x && in_y
            })
            .count()
    };
    corners
        .iter()
        .min_by_key(|&&(_, r, u)| count(r, u))
        .map(|c| c.0)
        .unwrap_or(LegendPos::UpperRight)
}

/// What a legend row shows in front of its label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegendSymbol {
    Line(LineStyle),
    Marker(Marker),
    LineWithMarker(LineStyle, Marker),
    Band(RGBColor),
}

pub(super) const LEGEND_SYMBOL_W: i32 = 80;
pub(super) const LEGEND_PAD: i32 = 22;
pub(super) const LEGEND_MARGIN: i32 = 24;

/// Height of a [`legend_strip`] with `rows` rows.
pub fn legend_strip_height(rows: u32) -> u32 {
    (FONT_LEGEND * 1.6).round() as u32 * rows + 2 * LEGEND_PAD as u32
}

/// A figure-wide legend: the entries side by side, centred, wrapped into as many rows as the
/// width of `area` needs (use with a strip split off the canvas, [`legend_strip_height`]).
/// Multi-panel figures use this instead of a legend inside every panel.
pub fn legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(LegendSymbol, String)],
) -> Result<(), FigureError> {
    let (w, _) = area.dim_in_pixel();
    let gap = 2 * LEGEND_PAD + 20;
    let mut widths = Vec::with_capacity(entries.len());
    for (_, label) in entries {
        widths.push(LEGEND_SYMBOL_W + LEGEND_PAD + rich_width(area, label, FONT_LEGEND)? as i32);
    }
    // Greedy rows.
    let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
    let mut used = 0;
    for (i, &ew) in widths.iter().enumerate() {
        let need = if used == 0 { ew } else { used + gap + ew };
        if need > w as i32 - 2 * LEGEND_PAD && used > 0 {
            rows.push(vec![i]);
            used = ew;
        } else {
            if let Some(r) = rows.last_mut() {
                r.push(i);
            }
            used = need;
        }
    }
    let row_h = (FONT_LEGEND * 1.6).round() as i32;
    for (r, row) in rows.iter().enumerate() {
        let total: i32 = row.iter().map(|&i| widths[i]).sum::<i32>() + gap * (row.len() as i32 - 1);
        let mut x = (w as i32 - total) / 2;
        let mid = LEGEND_PAD + r as i32 * row_h + row_h / 2;
        for &i in row {
            let (symbol, label) = &entries[i];
            draw_legend_row(area, *symbol, label, (x, mid))?;
            x += widths[i] + gap;
        }
    }
    Ok(())
}

/// Draw a legend row: its symbol with its left end at `(x, mid)` (area pixels), and its
/// marked-up label after it.
pub(super) fn draw_legend_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    symbol: LegendSymbol,
    label: &str,
    (x, mid): (i32, i32),
) -> Result<(), FigureError> {
    draw_legend_symbol(area, symbol, (x, mid))?;
    // The embedded font's baseline sits half a size below the text's top; this centres the
    // lower-case letters on the symbol.
    let text_top = mid - (FONT_LEGEND * 0.25).round() as i32;
    draw_rich(
        area,
        (x + LEGEND_SYMBOL_W + LEGEND_PAD, text_top),
        label,
        FONT_LEGEND,
        false,
    )
}

/// Draw a legend symbol with its left end at `(x, mid)` (area pixels).
fn draw_legend_symbol<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    symbol: LegendSymbol,
    (x, mid): (i32, i32),
) -> Result<(), FigureError> {
    let line = |style: LineStyle| -> Result<(), FigureError> {
        let pts = vec![(x, mid), (x + LEGEND_SYMBOL_W, mid)];
        let (d, g) = style.dash_lengths();
        if style.dash == Dash::Solid {
            area.draw(&PathElement::new(pts, style.shape()))?;
        } else {
            area.draw(&DashedPathElement::new(pts, d, g, style.shape()))?;
        }
        Ok(())
    };
    match symbol {
        LegendSymbol::Line(style) => line(style)?,
        LegendSymbol::Marker(m) => {
            area.draw(&marker_element((x + LEGEND_SYMBOL_W / 2, mid), m))?;
        }
        LegendSymbol::LineWithMarker(style, m) => {
            line(style)?;
            area.draw(&marker_element((x + LEGEND_SYMBOL_W / 2, mid), m))?;
        }
        LegendSymbol::Band(colour) => {
            area.draw(&Rectangle::new(
                [(x, mid - 16), (x + LEGEND_SYMBOL_W, mid + 16)],
                band_style(colour),
            ))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_avoids_the_data() {
        // A falling line fills upper left and lower right.
        let pts: Vec<(f64, f64)> = (0..=10).map(|i| (i as f64, 10.0 - i as f64)).collect();
        let pos = least_crowded_corner(&pts, (0.0, 10.0), (0.0, 10.0), (0.4, 0.35));
        assert_eq!(pos, LegendPos::UpperRight);
        let rising: Vec<(f64, f64)> = (0..=10).map(|i| (i as f64, i as f64)).collect();
        let pos = least_crowded_corner(&rising, (0.0, 10.0), (0.0, 10.0), (0.4, 0.35));
        assert_eq!(pos, LegendPos::UpperLeft);
    }
}
