//! Canvases: the print resolution and panel sizes, grids of panels, panel tags "(a)", "(b)" …
//! and titles.

use super::text::{font, FONT_FAMILY, FONT_LABEL, FONT_TAG};
use crate::figures::FigureError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Print resolution the pixel sizes are designed for (also written into the PNG `pHYs` chunk).
pub const DPI: u32 = 300;
/// Canvas of a single-panel figure, 8 × 6 in at 300 dpi.
pub const SINGLE_PANEL: (u32, u32) = (2400, 1800);
/// One panel of a multi-panel grid, 4.5 × 3.5 in at 300 dpi.
pub const GRID_PANEL: (u32, u32) = (1350, 1050);

/// Split a canvas into `rows × cols` equal panels, row by row.
pub fn panel_grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: usize,
    cols: usize,
) -> Vec<DrawingArea<DB, Shift>> {
    root.split_evenly((rows, cols))
}

/// Canvas size of a `rows × cols` grid of [`GRID_PANEL`]s.
pub fn grid_size(rows: u32, cols: u32) -> (u32, u32) {
    (GRID_PANEL.0 * cols, GRID_PANEL.1 * rows)
}

/// The tag of panel `i`: `(a)`, `(b)`, … `(z)`, then `(27)` ….
pub fn tag(i: usize) -> String {
    match u8::try_from(i).ok().filter(|&i| i < 26) {
        Some(i) => format!("({})", (b'a' + i) as char),
        None => format!("({})", i + 1),
    }
}

/// Write the tag of panel `i` in the top-left corner of `area`.
pub fn panel_tag<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    i: usize,
) -> Result<(), FigureError> {
    let style = (FONT_FAMILY, FONT_TAG, FontStyle::Bold).into_font();
    area.draw(&Text::new(tag(i), (24, 16), style))?;
    Ok(())
}

/// Write a title centred at the top of `area`.
pub fn title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
) -> Result<(), FigureError> {
    let (w, _) = area.dim_in_pixel();
    let style = font(FONT_LABEL).pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Top,
    ));
    area.draw(&Text::new(text.to_string(), (w as i32 / 2, 14), style))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panel_tags() {
        assert_eq!(tag(0), "(a)");
        assert_eq!(tag(5), "(f)");
        assert_eq!(tag(26), "(27)");
    }
}
