//! Marks: the paper's colours, line widths and dash patterns, marker shapes and sizes, and the
//! plotters elements they are drawn as.

use plotters::prelude::*;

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
    pub(super) fn shape(&self) -> ShapeStyle {
        self.colour.stroke_width(self.width)
    }
    pub(super) fn dash_lengths(&self) -> (u32, u32) {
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

pub(super) fn band_style(colour: RGBColor) -> ShapeStyle {
    colour.mix(0.6).filled()
}

const OPEN_MARKER_WIDTH: u32 = 4;

/// A marker as a plotters element at `c` (what `Panel::markers` and the legends draw).
pub(super) fn marker_element<'b, C, DB>(c: C, m: Marker) -> DynElement<'b, DB, C>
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
