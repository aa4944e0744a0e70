//! The shared look of every figure: sizes, colours, the embedded font, axes, legends, panels.
//!
//! * **Sizes** are in pixels of a 300 dpi print ([`DPI`]): a single panel is 8 × 6 in
//!   ([`SINGLE_PANEL`]), text sizes are points × 300/72 (ticks 10 pt, axis labels 12 pt).
//! * **Colours** follow the paper: U-optimal red, COT-optimal blue, the range of Π(m) a yellow
//!   band, the C_P^M optimum cyan, the C_P^T optimum green, fish magenta stars, cetaceans black
//!   stars. Other series cycle through [`SERIES`] (Okabe–Ito, colour-blind safe).
//! * **Axes** ([`Axis`]): log axes are drawn in log10 coordinates with ticks and labels exactly
//!   at decades (`10⁻³ … 10⁶`, Unicode superscripts) and light grid lines at 2…9 × 10ᵏ; linear
//!   axes take an explicit tick step. Data are given in physical units; [`Panel`] transforms
//!   them and drops points a log axis cannot show (≤ 0, NaN), splitting lines there.
//! * **Legends** ([`LegendPos::Auto`]) go into the corner of the plot that holds the fewest
//!   drawn data points, on a translucent white box.
//! * **Panels**: [`panel_grid`] splits a canvas into rows × columns, [`panel_tag`] writes
//!   "(a)", "(b)" … in the top-left corner of each.
//!
//! Text uses DejaVu Sans embedded in the binary ([`register_fonts`]), registered as plotters'
//! `sans-serif` family; symbols (μ, λ, subscripts ₚ, ₜ …) are Unicode characters of that font.
//!
//! By seam: `text` (the font, number labels, the `_{…}`/`^{…}` markup and its layout), `axes`
//! (scales, ticks, the plotters coordinate), `marks` (colours, line styles, markers), `legend`
//! (placement, symbols, the figure-wide strip), `panel` (a chart with two axes that draws data
//! in physical units) and `grid` (canvas sizes, panel grids, tags, titles).

mod axes;
mod grid;
mod legend;
mod marks;
mod panel;
mod text;

pub use axes::{Axis, AxisCoord, Scale};
pub use grid::{grid_size, panel_grid, panel_tag, tag, title, DPI, GRID_PANEL, SINGLE_PANEL};
pub use legend::{
    least_crowded_corner, legend_strip, legend_strip_height, LegendPos, LegendSymbol,
};
pub use marks::{
    Dash, LineStyle, Marker, MarkerShape, CETACEAN, COT_OPT, CP_M, CP_T, FISH, LINE_WIDTH,
    MARKER_SIZE, PARETO_BAND, REFERENCE, SERIES, THIN_LINE, U_OPT,
};
pub use panel::Panel;
pub use text::{
    decade_label, draw_rich, font, missing_glyphs, parse_markup, plain_text, register_fonts,
    rich_width, scientific, superscript, Script, FONT_FAMILY, FONT_LABEL, FONT_LEGEND, FONT_TAG,
    FONT_TICK,
};
