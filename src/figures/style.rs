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

use super::FigureError;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::register_font;
use std::sync::OnceLock;

/// Print resolution the pixel sizes are designed for (also written into the PNG `pHYs` chunk).
pub const DPI: u32 = 300;
/// Canvas of a single-panel figure, 8 × 6 in at 300 dpi.
pub const SINGLE_PANEL: (u32, u32) = (2400, 1800);
/// One panel of a multi-panel grid, 4.5 × 3.5 in at 300 dpi.
pub const GRID_PANEL: (u32, u32) = (1350, 1050);

/// Font family name under which DejaVu Sans is registered.
pub const FONT_FAMILY: &str = "sans-serif";
/// Tick labels (10 pt).
pub const FONT_TICK: f64 = 42.0;
/// Axis labels (12 pt).
pub const FONT_LABEL: f64 = 50.0;
/// Legend entries and annotations (9.5 pt).
pub const FONT_LEGEND: f64 = 40.0;
/// Panel tags "(a)" (13 pt, bold).
pub const FONT_TAG: f64 = 54.0;

/// Width of data lines (≈ 1.2 pt).
pub const LINE_WIDTH: u32 = 5;
/// Width of reference lines (empirical laws, thresholds).
pub const THIN_LINE: u32 = 3;
/// Marker radius in pixels.
pub const MARKER_SIZE: u32 = 11;

/// U-optimal organisms (red).
pub const U_OPT: RGBColor = RGBColor(215, 25, 28);
/// COT-optimal organisms (blue).
pub const COT_OPT: RGBColor = RGBColor(30, 80, 220);
/// Range of the Pareto-optimal population Π(m) (yellow band).
pub const PARETO_BAND: RGBColor = RGBColor(255, 221, 51);
/// C_P^M-optimal organisms (cyan).
pub const CP_M: RGBColor = RGBColor(0, 190, 215);
/// C_P^T-optimal organisms (green).
pub const CP_T: RGBColor = RGBColor(0, 150, 50);
/// Empirical fish data (magenta stars).
pub const FISH: RGBColor = RGBColor(205, 0, 205);
/// Empirical cetacean data (black stars).
pub const CETACEAN: RGBColor = RGBColor(0, 0, 0);
/// Neutral reference lines (thresholds such as Re_cr).
pub const REFERENCE: RGBColor = RGBColor(90, 90, 90);
/// Colour cycle for other series (Okabe–Ito).
pub const SERIES: [RGBColor; 7] = [
    RGBColor(0, 0, 0),
    RGBColor(230, 159, 0),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
];
const GRID_BOLD: RGBColor = RGBColor(200, 200, 200);
const GRID_LIGHT: RGBColor = RGBColor(232, 232, 232);

/// Register DejaVu Sans (regular, bold, oblique) as the `sans-serif` family. Idempotent.
pub fn register_fonts() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        register_font(FONT_FAMILY, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && register_font(FONT_FAMILY, FontStyle::Bold, dejavu::sans::bold()).is_ok()
            && register_font(FONT_FAMILY, FontStyle::Italic, dejavu::sans::oblique()).is_ok()
            && register_font(FONT_FAMILY, FontStyle::Oblique, dejavu::sans::oblique()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(FigureError::Font)
    }
}

/// Characters of `text` (markup removed) that the embedded font has no glyph for; a figure's
/// labels should give an empty list (tested per figure), else they show as boxes.
pub fn missing_glyphs(text: &str) -> Vec<char> {
    use ab_glyph::Font;
    let Ok(f) = ab_glyph::FontRef::try_from_slice(dejavu::sans::regular()) else {
        return plain_text(text).chars().collect();
    };
    let mut missing: Vec<char> = plain_text(text)
        .chars()
        .filter(|&c| !c.is_whitespace() && f.glyph_id(c).0 == 0)
        .collect();
    missing.dedup();
    missing
}

/// A text style of the embedded family at `size` pixels.
pub fn font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().into()
}

/// `n` written with Unicode superscript digits (`-3` → `⁻³`).
pub fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut out = String::new();
    if n < 0 {
        out.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        if let Some(d) = c.to_digit(10) {
            out.push(DIGITS[d as usize]);
        }
    }
    out
}

/// The label of the decade `10^k`: `10⁻³`, `10⁰`, `10⁶`.
pub fn decade_label(k: i32) -> String {
    format!("10{}", superscript(k))
}

/// `a·10ᵏ` for annotations (`5e5` → `5·10⁵`); plain decimal for 0.01 ≤ |v| < 1e4.
pub fn scientific(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let k = v.abs().log10().floor() as i32;
    if (-2..4).contains(&k) {
        return format!("{}", (v * 1e6).round() / 1e6);
    }
    let a = v / 10f64.powi(k);
    let a_round = (a * 100.0).round() / 100.0;
    if (a_round - 1.0).abs() < 1e-9 {
        decade_label(k)
    } else {
        format!("{a_round}·{}", decade_label(k))
    }
}

/// Scale of an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log10,
}

/// One axis: label (with units), scale, range and ticks, all in plot coordinates (log10 of the
/// value for a log axis).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Axis label with units, e.g. `"m [kg]"`.
    pub label: String,
    pub scale: Scale,
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
    minor: Vec<f64>,
    decimals: usize,
}

/// The plotters coordinate every [`Axis`] maps to: linear in plot coordinates, with the
/// axis's ticks as bold key points and its minor grid as light points.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisCoord {
    lo: f64,
    hi: f64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for AxisCoord {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let f = (v - self.lo) / (self.hi - self.lo);
        let span = (limit.1 - limit.0) as f64;
        let px = limit.0 as f64 + span * f;
        // Far outside the range: clamp instead of overflowing i32.
        px.clamp(-1e7, 1e7).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

impl Axis {
    /// A log axis spanning the decades `10^lo … 10^hi` (`lo < hi`). Every decade is labelled
    /// when there are at most 10, else every 2nd, 3rd … so that at most 10 labels remain (the
    /// others get grid lines); with at most 8 decades, 2…9 × 10ᵏ get light grid lines.
    pub fn log_decades(label: &str, lo: i32, hi: i32) -> Result<Self, FigureError> {
        if lo >= hi {
            return Err(FigureError::InvalidInput(format!(
                "log axis `{label}`: decades {lo}..{hi} are empty"
            )));
        }
        let span = (hi - lo) as usize;
        let every = span.div_ceil(10).max(1) as i32;
        let mut ticks = Vec::new();
        let mut minor = Vec::new();
        for k in lo..=hi {
            // Labelled decades are multiples of `every`, so 10⁰ is labelled when in range.
            if k.rem_euclid(every) == 0 {
                ticks.push(k as f64);
            } else {
                minor.push(k as f64);
            }
            if span <= 8 && k < hi {
                minor.extend((2..=9).map(|j| k as f64 + (j as f64).log10()));
            }
        }
        Ok(Self {
            label: label.to_string(),
            scale: Scale::Log10,
            lo: lo as f64,
            hi: hi as f64,
            ticks,
            minor,
            decimals: 0,
        })
    }

    /// The smallest decade-aligned log axis holding every positive finite value of `values`.
    pub fn log_covering(
        label: &str,
        values: impl IntoIterator<Item = f64>,
    ) -> Result<Self, FigureError> {
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.into_iter().filter(|v| v.is_finite() && *v > 0.0) {
            min = min.min(v);
            max = max.max(v);
        }
        if !min.is_finite() {
            return Err(FigureError::InvalidInput(format!(
                "log axis `{label}`: no positive finite value"
            )));
        }
        let lo = min.log10().floor() as i32;
        let mut hi = max.log10().ceil() as i32;
        if hi <= lo {
            hi = lo + 1;
        }
        Self::log_decades(label, lo, hi)
    }

    /// A linear axis on `[lo, hi]` with ticks at multiples of `step`.
    pub fn linear(label: &str, lo: f64, hi: f64, step: f64) -> Result<Self, FigureError> {
        if !(lo.is_finite() && hi.is_finite() && lo < hi && step > 0.0) {
            return Err(FigureError::InvalidInput(format!(
                "linear axis `{label}`: bad range {lo}..{hi} or step {step}"
            )));
        }
        if (hi - lo) / step > 50.0 {
            return Err(FigureError::InvalidInput(format!(
                "linear axis `{label}`: step {step} gives too many ticks"
            )));
        }
        let first = (lo / step).ceil() as i64;
        let last = (hi / step + 1e-9).floor() as i64;
        let ticks: Vec<f64> = (first..=last).map(|i| i as f64 * step).collect();
        // As many decimals as the step needs (0.25 → 2), at most 6.
        let decimals = (0..=6)
            .find(|&d| {
                let scaled = step * 10f64.powi(d);
                (scaled - scaled.round()).abs() < 1e-9 * scaled.max(1.0)
            })
            .unwrap_or(6) as usize;
        Ok(Self {
            label: label.to_string(),
            scale: Scale::Linear,
            lo,
            hi,
            ticks,
            minor: Vec::new(),
            decimals,
        })
    }

    /// A value in plot coordinates; `None` if the axis cannot show it.
    pub fn to_plot(&self, v: f64) -> Option<f64> {
        match self.scale {
            Scale::Linear => v.is_finite().then_some(v),
            Scale::Log10 => (v.is_finite() && v > 0.0).then(|| v.log10()),
        }
    }

    /// The plot-coordinate range.
    pub fn plot_range(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// Labelled tick positions (plot coordinates).
    pub fn ticks(&self) -> &[f64] {
        &self.ticks
    }

    /// The label at a tick (plot coordinates).
    pub fn tick_label(&self, p: f64) -> String {
        match self.scale {
            Scale::Log10 => decade_label(p.round() as i32),
            Scale::Linear => format!("{:.*}", self.decimals, p),
        }
    }

    fn coord(&self) -> AxisCoord {
        let light = if self.minor.is_empty() {
            self.ticks.clone()
        } else {
            self.minor.clone()
        };
        AxisCoord {
            lo: self.lo,
            hi: self.hi,
            bold: self.ticks.clone(),
            light,
        }
    }
}

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
}

/// Colour, width and dash pattern of a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineStyle {
    pub colour: RGBColor,
    pub width: u32,
    pub dash: Dash,
}

impl LineStyle {
    /// A solid data line.
    pub fn solid(colour: RGBColor) -> Self {
        Self {
            colour,
            width: LINE_WIDTH,
            dash: Dash::Solid,
        }
    }
    /// A dashed data line.
    pub fn dashed(colour: RGBColor) -> Self {
        Self {
            colour,
            width: LINE_WIDTH,
            dash: Dash::Dashed,
        }
    }
    /// A thin reference line.
    pub fn thin(colour: RGBColor, dash: Dash) -> Self {
        Self {
            colour,
            width: THIN_LINE,
            dash,
        }
    }
    fn shape(&self) -> ShapeStyle {
        self.colour.stroke_width(self.width)
    }
    fn dash_lengths(&self) -> (u32, u32) {
        match self.dash {
            Dash::Solid => (0, 0),
            Dash::Dashed => (6 * self.width, 4 * self.width),
            Dash::Dotted => (self.width, 2 * self.width),
        }
    }
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerShape {
    FilledCircle,
    OpenCircle,
    Star,
    FilledSquare,
}

/// Shape, colour and radius (pixels) of a marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    pub shape: MarkerShape,
    pub colour: RGBColor,
    pub size: u32,
}

impl Marker {
    pub fn new(shape: MarkerShape, colour: RGBColor) -> Self {
        Self {
            shape,
            colour,
            size: MARKER_SIZE,
        }
    }
}

/// The ten vertices of a five-pointed star of outer radius `r` around the origin (pixels).
fn star_vertices(r: u32) -> Vec<(i32, i32)> {
    let (outer, inner) = (r as f64 * 1.25, r as f64 * 0.5);
    (0..10)
        .map(|i| {
            let a = std::f64::consts::PI * (i as f64 / 5.0 - 0.5);
            let rad = if i % 2 == 0 { outer } else { inner };
            (
                (rad * a.cos()).round() as i32,
                (rad * a.sin()).round() as i32,
            )
        })
        .collect()
}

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

/// Vertical position of a run of text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Script {
    Normal,
    Sub,
    Super,
}

/// Split light markup into runs: `_{…}` is a subscript, `^{…}` a superscript, everything else
/// normal text (`"C_{P}^{M}"` → C, P below, M above). Unbalanced braces are kept as text.
pub fn parse_markup(text: &str) -> Vec<(Script, String)> {
    let mut runs: Vec<(Script, String)> = Vec::new();
    let mut push = |script: Script, s: &str| {
        if s.is_empty() {
            return;
        }
        match runs.last_mut() {
            Some((sc, t)) if *sc == script => t.push_str(s),
            _ => runs.push((script, s.to_string())),
        }
    };
    let mut rest = text;
    while !rest.is_empty() {
        let next = rest.find(['_', '^']);
        let Some(i) = next else {
            push(Script::Normal, rest);
            break;
        };
        let script = if rest[i..].starts_with('_') {
            Script::Sub
        } else {
            Script::Super
        };
        let after = &rest[i + 1..];
        match (after.starts_with('{'), after.find('}')) {
            (true, Some(close)) => {
                push(Script::Normal, &rest[..i]);
                let inner = &after[1..close];
                // Digits and signs have real Unicode sub/superscripts, which kern better.
                match unicode_script(script, inner) {
                    Some(u) => push(Script::Normal, &u),
                    None => push(script, inner),
                }
                rest = &after[close + 1..];
            }
            _ => {
                push(Script::Normal, &rest[..i + 1]);
                rest = after;
            }
        }
    }
    runs
}

/// `text` in Unicode sub- or superscript characters, if it has only digits, `+`, `-`, `−`.
fn unicode_script(script: Script, text: &str) -> Option<String> {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    const SUB: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    let (digits, minus, plus) = match script {
        Script::Super => (SUP, '⁻', '⁺'),
        Script::Sub => (SUB, '₋', '₊'),
        Script::Normal => return None,
    };
    if text.is_empty() {
        return None;
    }
    text.chars()
        .map(|c| match c {
            '0'..='9' => c.to_digit(10).map(|d| digits[d as usize]),
            '-' | '−' => Some(minus),
            '+' => Some(plus),
            _ => None,
        })
        .collect()
}

/// Text without its markup (what a reader of the SVG source or a test sees).
pub fn plain_text(text: &str) -> String {
    parse_markup(text).into_iter().map(|(_, t)| t).collect()
}

const SCRIPT_SCALE: f64 = 0.7;

fn run_style(script: Script, size: f64, vertical: bool) -> TextStyle<'static> {
    let s = match script {
        Script::Normal => size,
        _ => size * SCRIPT_SCALE,
    };
    let style = font(s);
    if vertical {
        style.transform(FontTransform::Rotate270)
    } else {
        style
    }
}

/// Downward shift of a run's top; stacked scripts (C_P^M) are pulled further apart.
fn run_shift(script: Script, size: f64, stacked: bool) -> i32 {
    let f = match (script, stacked) {
        (Script::Normal, _) => 0.0,
        (Script::Sub, false) => 0.35,
        (Script::Super, false) => -0.05,
        (Script::Sub, true) => 0.42,
        (Script::Super, true) => -0.14,
    };
    (f * size).round() as i32
}

/// Advance of one run; sub- and superscripts get a little space after them, as small glyphs
/// such as `f` otherwise touch the next normal-size glyph.
fn run_advance<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    script: Script,
    run: &str,
    size: f64,
) -> Result<i32, FigureError> {
    let w = area
        .estimate_text_size(run, &run_style(script, size, false))?
        .0 as i32;
    let gap = match script {
        Script::Normal => 0,
        _ => (0.05 * size).round() as i32,
    };
    Ok(w + gap)
}

/// A run of text: script, text, offset along the line, stacked with its neighbour.
type PlacedRun = (Script, String, i32, bool);

/// Place the runs of marked-up `text`: (script, run, offset along the text), and the total
/// advance. A subscript directly followed by a superscript (or the reverse) is stacked, as in
/// C_P^M.
fn layout_runs<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
) -> Result<(Vec<PlacedRun>, i32), FigureError> {
    let mut placed: Vec<PlacedRun> = Vec::new();
    let mut along = 0i32;
    let mut last_script: Option<(Script, i32, i32)> = None;
    for (script, run) in parse_markup(text) {
        let w = run_advance(area, script, &run, size)?;
        match (script, last_script) {
            (Script::Sub | Script::Super, Some((prev, start, pw))) if prev != script => {
                if let Some(last) = placed.last_mut() {
                    last.3 = true;
                }
                placed.push((script, run, start, true));
                along = start + pw.max(w);
                last_script = None;
            }
            (Script::Normal, _) => {
                placed.push((script, run, along, false));
                along += w;
                last_script = None;
            }
            _ => {
                placed.push((script, run, along, false));
                last_script = Some((script, along, w));
                along += w;
            }
        }
    }
    Ok((placed, along))
}

/// Width in pixels of marked-up `text` at `size`.
pub fn rich_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
) -> Result<u32, FigureError> {
    Ok(layout_runs(area, text, size)?.1.max(0) as u32)
}

/// Draw marked-up `text` ([`parse_markup`]) with the top-left corner of its first letter at
/// `pos` (area pixels). `vertical` writes it bottom to top, starting at `pos`.
pub fn draw_rich<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pos: (i32, i32),
    text: &str,
    size: f64,
    vertical: bool,
) -> Result<(), FigureError> {
    for (script, run, along, stacked) in layout_runs(area, text, size)?.0 {
        let style = run_style(script, size, vertical);
        let shift = run_shift(script, size, stacked);
        let at = if vertical {
            (pos.0 + shift, pos.1 - along)
        } else {
            (pos.0 + along, pos.1 + shift)
        };
        area.draw(&Text::new(keep_edge_spaces(&run), at, style))?;
    }
    Ok(())
}

/// Leading and trailing spaces as no-break spaces: SVG viewers drop them at the ends of a
/// `<text>` element, which would glue a run to the subscript before it ("D_L= 0.1").
fn keep_edge_spaces(run: &str) -> String {
    let core = run.trim_matches(' ');
    let lead = run.len() - run.trim_start_matches(' ').len();
    let trail = run.len() - run.trim_end_matches(' ').len();
    if core.is_empty() {
        return "\u{a0}".repeat(run.len());
    }
    format!("{}{core}{}", "\u{a0}".repeat(lead), "\u{a0}".repeat(trail))
}

/// What a legend row shows in front of its label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegendSymbol {
    Line(LineStyle),
    Marker(Marker),
    LineWithMarker(LineStyle, Marker),
    Band(RGBColor),
}

const LEGEND_SYMBOL_W: i32 = 80;
const LEGEND_PAD: i32 = 22;
const LEGEND_MARGIN: i32 = 24;

/// A chart on one drawing area with two [`Axis`]es; data go in physical units. Axis labels,
/// legend labels and [`Panel::text`] accept the `_{…}`/`^{…}` markup of [`parse_markup`].
pub struct Panel<'a, DB: DrawingBackend> {
    area: &'a DrawingArea<DB, Shift>,
    chart: ChartContext<'a, DB, Cartesian2d<AxisCoord, AxisCoord>>,
    x: Axis,
    y: Axis,
    drawn: Vec<(f64, f64)>,
    legend: Vec<(LegendSymbol, String)>,
}

impl<'a, DB: DrawingBackend + 'a> Panel<'a, DB> {
    /// Build the chart with mesh, tick labels and axis labels.
    pub fn new(area: &'a DrawingArea<DB, Shift>, x: Axis, y: Axis) -> Result<Self, FigureError> {
        let mut chart = ChartBuilder::on(area)
            .margin_top(70)
            .margin_right(60)
            .margin_left(20)
            .margin_bottom(20)
            .x_label_area_size(150)
            .y_label_area_size(200)
            .build_cartesian_2d(x.coord(), y.coord())?;
        let (xa, ya) = (x.clone(), y.clone());
        let xf = move |v: &f64| xa.tick_label(*v);
        let yf = move |v: &f64| ya.tick_label(*v);
        chart
            .configure_mesh()
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(font(FONT_TICK))
            .axis_style(BLACK.stroke_width(3))
            .bold_line_style(GRID_BOLD.stroke_width(2))
            .light_line_style(GRID_LIGHT.stroke_width(1))
            .set_all_tick_mark_size(14)
            .draw()?;
        let panel = Self {
            area,
            chart,
            x,
            y,
            drawn: Vec::new(),
            legend: Vec::new(),
        };
        panel.draw_axis_labels()?;
        Ok(panel)
    }

    /// The plot area in `area` pixels: (left, top, right, bottom).
    fn plot_rect(&self) -> (i32, i32, i32, i32) {
        let (xr, yr) = self.chart.plotting_area().get_pixel_range();
        let (bx, by) = self.area.get_base_pixel();
        (xr.start - bx, yr.start - by, xr.end - bx, yr.end - by)
    }

    fn draw_axis_labels(&self) -> Result<(), FigureError> {
        let (l, t, r, b) = self.plot_rect();
        let wx = rich_width(self.area, &self.x.label, FONT_LABEL)? as i32;
        draw_rich(
            self.area,
            ((l + r - wx) / 2, b + 80),
            &self.x.label,
            FONT_LABEL,
            false,
        )?;
        let wy = rich_width(self.area, &self.y.label, FONT_LABEL)? as i32;
        draw_rich(
            self.area,
            (l - 190, (t + b + wy) / 2),
            &self.y.label,
            FONT_LABEL,
            true,
        )?;
        Ok(())
    }

    /// The panel's axes.
    pub fn axes(&self) -> (&Axis, &Axis) {
        (&self.x, &self.y)
    }

    /// Physical point → plot coordinates (`None` if an axis cannot show it).
    pub fn to_plot(&self, p: (f64, f64)) -> Option<(f64, f64)> {
        Some((self.x.to_plot(p.0)?, self.y.to_plot(p.1)?))
    }

    /// Physical point → pixel in the panel's area, the frame [`Panel::text`] offsets are in.
    pub fn pixel(&self, p: (f64, f64)) -> Option<(i32, i32)> {
        let q = self.to_plot(p)?;
        let (px, py) = self.chart.backend_coord(&q);
        let (bx, by) = self.area.get_base_pixel();
        Some((px - bx, py - by))
    }

    /// Pixel rectangle `(left, top, right, bottom)` of the plotting area (inside the axes).
    pub fn plot_pixels(&self) -> (i32, i32, i32, i32) {
        let (x0, x1) = self.x.plot_range();
        let (y0, y1) = self.y.plot_range();
        let (bx, by) = self.area.get_base_pixel();
        let (l, t) = self.chart.backend_coord(&(x0, y1));
        let (r, b) = self.chart.backend_coord(&(x1, y0));
        (l - bx, t - by, r - bx, b - by)
    }

    /// Width in pixels of `text` (markup) at the legend font size.
    pub fn text_width(&self, text: &str) -> Result<i32, FigureError> {
        Ok(rich_width(self.area, text, FONT_LEGEND)? as i32)
    }

    fn add_legend(&mut self, symbol: LegendSymbol, label: Option<&str>) {
        if let Some(l) = label {
            self.legend.push((symbol, l.to_string()));
        }
    }

    /// Add a legend row without drawing data (e.g. a line drawn with markers separately).
    pub fn legend_entry(&mut self, symbol: LegendSymbol, label: &str) {
        self.add_legend(symbol, Some(label));
    }

    /// Draw a line through `points` (physical units), split where a point cannot be shown.
    pub fn line(
        &mut self,
        points: &[(f64, f64)],
        style: LineStyle,
        label: Option<&str>,
    ) -> Result<(), FigureError> {
        self.line_inner(points, style, true)?;
        self.add_legend(LegendSymbol::Line(style), label);
        Ok(())
    }

    fn line_inner(
        &mut self,
        points: &[(f64, f64)],
        style: LineStyle,
        record: bool,
    ) -> Result<(), FigureError> {
        let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for &p in points {
            match self.to_plot(p) {
                Some(q) => {
                    if let Some(s) = segments.last_mut() {
                        s.push(q);
                    }
                }
                None => segments.push(Vec::new()),
            }
        }
        segments.retain(|s| s.len() >= 2);
        for seg in segments {
            if record {
                self.drawn.extend(seg.iter().copied());
            }
            let shape = style.shape();
            let (dash, gap) = style.dash_lengths();
            if style.dash == Dash::Solid {
                self.chart.draw_series(LineSeries::new(seg, shape))?;
            } else {
                self.chart
                    .draw_series(DashedLineSeries::new(seg, dash, gap, shape))?;
            }
        }
        Ok(())
    }

    /// Draw markers at `points` (physical units); points an axis cannot show are skipped.
    pub fn markers(
        &mut self,
        points: &[(f64, f64)],
        marker: Marker,
        label: Option<&str>,
    ) -> Result<(), FigureError> {
        let pts: Vec<(f64, f64)> = points.iter().filter_map(|&p| self.to_plot(p)).collect();
        self.drawn.extend(pts.iter().copied());
        let (size, colour) = (marker.size, marker.colour);
        let at = |c: &(f64, f64)| EmptyElement::at(*c);
        let chart = &mut self.chart;
        match marker.shape {
            MarkerShape::FilledCircle => {
                chart.draw_series(
                    pts.iter()
                        .map(|c| at(c) + Circle::new((0, 0), size, colour.filled())),
                )?;
            }
            MarkerShape::OpenCircle => {
                chart.draw_series(pts.iter().map(|c| {
                    at(c)
                        + Circle::new((0, 0), size, WHITE.filled())
                        + Circle::new((0, 0), size, colour.stroke_width(OPEN_MARKER_WIDTH))
                }))?;
            }
            MarkerShape::Star => {
                chart.draw_series(
                    pts.iter()
                        .map(|c| at(c) + Polygon::new(star_vertices(size), colour.filled())),
                )?;
            }
            MarkerShape::FilledSquare => {
                let r = size as i32;
                chart.draw_series(
                    pts.iter()
                        .map(|c| at(c) + Rectangle::new([(-r, -r), (r, r)], colour.filled())),
                )?;
            }
        }
        self.add_legend(LegendSymbol::Marker(marker), label);
        Ok(())
    }

    /// Fill the area between `lower` and `upper` (physical units, same abscissae in the same
    /// order), e.g. the range of Π(m). Points an axis cannot show are skipped.
    pub fn band(
        &mut self,
        lower: &[(f64, f64)],
        upper: &[(f64, f64)],
        colour: RGBColor,
        label: Option<&str>,
    ) -> Result<(), FigureError> {
        let mut poly: Vec<(f64, f64)> = lower.iter().filter_map(|&p| self.to_plot(p)).collect();
        poly.extend(upper.iter().rev().filter_map(|&p| self.to_plot(p)));
        if poly.len() >= 3 {
            self.drawn.extend(poly.iter().copied());
            self.chart
                .draw_series(std::iter::once(Polygon::new(poly, band_style(colour))))?;
        }
        self.add_legend(LegendSymbol::Band(colour), label);
        Ok(())
    }

    /// A vertical reference line at `x` (physical units) across the whole plot; it does not
    /// count as data for the legend placement.
    pub fn vline(
        &mut self,
        x: f64,
        style: LineStyle,
        label: Option<&str>,
    ) -> Result<(), FigureError> {
        if self.x.to_plot(x).is_some() {
            let (y0, y1) = self.y.plot_range();
            let pts = [(x, self.y_inverse(y0)), (x, self.y_inverse(y1))];
            self.line_inner(&pts, style, false)?;
        }
        self.add_legend(LegendSymbol::Line(style), label);
        Ok(())
    }

    fn y_inverse(&self, p: f64) -> f64 {
        match self.y.scale {
            Scale::Linear => p,
            Scale::Log10 => 10f64.powf(p),
        }
    }

    /// Write marked-up `text` with its top-left corner at the physical point `at`, offset by
    /// `offset` pixels (right, down). Nothing is drawn if an axis cannot show `at`.
    pub fn text(
        &mut self,
        at: (f64, f64),
        offset: (i32, i32),
        text: &str,
    ) -> Result<(), FigureError> {
        let Some(p) = self.to_plot(at) else {
            return Ok(());
        };
        let (px, py) = self.chart.backend_coord(&p);
        let (bx, by) = self.area.get_base_pixel();
        draw_rich(
            self.area,
            (px - bx + offset.0, py - by + offset.1),
            text,
            FONT_LEGEND,
            false,
        )
    }

    /// Draw the legend of the labelled series (nothing if none was labelled) in the plot
    /// corner `pos`; [`LegendPos::Auto`] picks the corner hiding the fewest data points.
    pub fn legend(&mut self, pos: LegendPos) -> Result<(), FigureError> {
        if self.legend.is_empty() {
            return Ok(());
        }
        let row_h = (FONT_LEGEND * 1.45).round() as i32;
        let mut text_w = 0;
        for (_, label) in &self.legend {
            text_w = text_w.max(rich_width(self.area, label, FONT_LEGEND)? as i32);
        }
        let box_w = LEGEND_PAD * 3 + LEGEND_SYMBOL_W + text_w;
        let box_h = LEGEND_PAD * 2 + row_h * self.legend.len() as i32;
        let (l, t, r, b) = self.plot_rect();
        let pos = match pos {
            LegendPos::Auto => {
                let frac = (
                    (box_w + LEGEND_MARGIN) as f64 / (r - l).max(1) as f64,
                    (box_h + LEGEND_MARGIN) as f64 / (b - t).max(1) as f64,
                );
                least_crowded_corner(&self.drawn, self.x.plot_range(), self.y.plot_range(), frac)
            }
            p => p,
        };
        let x0 = match pos {
            LegendPos::UpperLeft | LegendPos::LowerLeft => l + LEGEND_MARGIN,
            _ => r - LEGEND_MARGIN - box_w,
        };
        let y0 = match pos {
            LegendPos::LowerLeft | LegendPos::LowerRight => b - LEGEND_MARGIN - box_h,
            _ => t + LEGEND_MARGIN,
        };
        self.area.draw(&Rectangle::new(
            [(x0, y0), (x0 + box_w, y0 + box_h)],
            WHITE.mix(0.88).filled(),
        ))?;
        self.area.draw(&Rectangle::new(
            [(x0, y0), (x0 + box_w, y0 + box_h)],
            RGBColor(120, 120, 120).stroke_width(2),
        ))?;
        for (i, (symbol, label)) in self.legend.iter().enumerate() {
            let top = y0 + LEGEND_PAD + i as i32 * row_h;
            let mid = top + row_h / 2;
            let sx = x0 + LEGEND_PAD;
            draw_legend_symbol(self.area, *symbol, (sx, mid))?;
            // The embedded font's baseline sits half a size below the text's top; this centres
            // the lower-case letters on the symbol.
            let text_top = mid - (FONT_LEGEND * 0.25).round() as i32;
            draw_rich(
                self.area,
                (sx + LEGEND_SYMBOL_W + LEGEND_PAD, text_top),
                label,
                FONT_LEGEND,
                false,
            )?;
        }
        Ok(())
    }

    /// The legend rows collected so far (for a figure-wide [`legend_strip`]).
    pub fn legend_entries(&self) -> &[(LegendSymbol, String)] {
        &self.legend
    }

    /// The underlying plotters chart, for drawing not covered above (plot coordinates).
    pub fn chart(&mut self) -> &mut ChartContext<'a, DB, Cartesian2d<AxisCoord, AxisCoord>> {
        &mut self.chart
    }
}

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
            draw_legend_symbol(area, *symbol, (x, mid))?;
            let text_top = mid - (FONT_LEGEND * 0.25).round() as i32;
            draw_rich(
                area,
                (x + LEGEND_SYMBOL_W + LEGEND_PAD, text_top),
                label,
                FONT_LEGEND,
                false,
            )?;
            x += widths[i] + gap;
        }
    }
    Ok(())
}

fn band_style(colour: RGBColor) -> ShapeStyle {
    colour.mix(0.6).filled()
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

const OPEN_MARKER_WIDTH: u32 = 4;

/// A marker as a plotters element at `c` (the same shapes as [`Panel::markers`] draws).
fn marker_element<'b, C, DB>(c: C, m: Marker) -> DynElement<'b, DB, C>
where
    C: Clone + 'b,
    DB: DrawingBackend + 'b,
{
    let at = EmptyElement::at(c);
    match m.shape {
        MarkerShape::FilledCircle => {
            (at + Circle::new((0, 0), m.size, m.colour.filled())).into_dyn()
        }
        MarkerShape::OpenCircle => (at
            + Circle::new((0, 0), m.size, WHITE.filled())
            + Circle::new((0, 0), m.size, m.colour.stroke_width(OPEN_MARKER_WIDTH)))
        .into_dyn(),
        MarkerShape::Star => {
            (at + Polygon::new(star_vertices(m.size), m.colour.filled())).into_dyn()
        }
        MarkerShape::FilledSquare => {
            let r = m.size as i32;
            (at + Rectangle::new([(-r, -r), (r, r)], m.colour.filled())).into_dyn()
        }
    }
}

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
    fn decade_labels_use_superscripts() {
        assert_eq!(decade_label(-3), "10⁻³");
        assert_eq!(decade_label(0), "10⁰");
        assert_eq!(decade_label(12), "10¹²");
        assert_eq!(scientific(5e5), "5·10⁵");
        assert_eq!(scientific(1e-6), "10⁻⁶");
        assert_eq!(scientific(0.25), "0.25");
    }

    #[test]
    fn log_axes_tick_at_decades() {
        let a = Axis::log_decades("Re", 2, 9).unwrap();
        assert_eq!(a.ticks(), &[2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        assert_eq!(a.tick_label(5.0), "10⁵");
        assert_eq!(a.minor.len(), 7 * 8);
        let wide = Axis::log_decades("Δ", -16, 0).unwrap();
        assert!(wide.ticks().len() <= 10);
        assert!(wide.ticks().iter().all(|t| t.fract() == 0.0));
        assert!(wide.ticks().contains(&0.0), "10⁰ is labelled");
        let c = Axis::log_covering("m", [3e-3, 0.0, -1.0, f64::NAN, 2e5]).unwrap();
        assert_eq!(c.plot_range(), (-3.0, 6.0));
        assert_eq!(c.to_plot(100.0), Some(2.0));
        assert_eq!(c.to_plot(0.0), None);
        assert!(Axis::log_covering("m", [0.0]).is_err());
        assert!(Axis::log_decades("m", 3, 3).is_err());
    }

    #[test]
    fn linear_axes_take_the_step() {
        let a = Axis::linear("N", 0.0, 60.0, 10.0).unwrap();
        assert_eq!(a.ticks().len(), 7);
        assert_eq!(a.tick_label(20.0), "20");
        let b = Axis::linear("s", 0.0, 1.0, 0.25).unwrap();
        assert_eq!(b.tick_label(0.5), "0.50");
        assert!(Axis::linear("s", 1.0, 0.0, 0.1).is_err());
    }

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

    #[test]
    fn markup_splits_sub_and_superscripts() {
        let runs = parse_markup("C_{P}^{M} [–]");
        assert_eq!(
            runs,
            vec![
                (Script::Normal, "C".to_string()),
                (Script::Sub, "P".to_string()),
                (Script::Super, "M".to_string()),
                (Script::Normal, " [–]".to_string()),
            ]
        );
        assert_eq!(plain_text("(R_{T})_{U-opt}"), "(RT)U-opt");
        assert_eq!(plain_text("U [m s^{-1}], x_{2}"), "U [m s⁻¹], x₂");
        assert_eq!(
            parse_markup("a_b"),
            vec![(Script::Normal, "a_b".to_string())]
        );
        assert_eq!(
            parse_markup("x^{2"),
            vec![(Script::Normal, "x^{2".to_string())]
        );
    }

    #[test]
    fn edge_spaces_survive_svg() {
        assert_eq!(keep_edge_spaces(" = 0.1"), "\u{a0}= 0.1");
        assert_eq!(keep_edge_spaces("a b "), "a b\u{a0}");
        assert_eq!(keep_edge_spaces("  "), "\u{a0}\u{a0}");
    }

    #[test]
    fn panel_tags() {
        assert_eq!(tag(0), "(a)");
        assert_eq!(tag(5), "(f)");
        assert_eq!(tag(26), "(27)");
    }
}
