//! A panel: one chart on a drawing area with two axes; data go in physical units (points an
//! axis cannot show are dropped, lines split there), labels accept the markup of
//! `text`, and the legend goes where it hides the fewest drawn points.

use super::axes::{Axis, AxisCoord, Scale};
use super::legend::{
    draw_legend_row, least_crowded_corner, LegendPos, LegendSymbol, LEGEND_MARGIN, LEGEND_PAD,
    LEGEND_SYMBOL_W,
};
use super::marks::{band_style, marker_element, Dash, LineStyle, Marker};
use super::text::{draw_rich, font, rich_width, FONT_LABEL, FONT_LEGEND, FONT_TICK};
use crate::figures::FigureError;
use plotters::coord::Shift;
use plotters::prelude::*;

const GRID_BOLD: RGBColor = RGBColor(200, 200, 200);
const GRID_LIGHT: RGBColor = RGBColor(232, 232, 232);

/// A chart on one drawing area with two [`Axis`]es; data go in physical units. Axis labels,
/// legend labels and [`Panel::text`] accept the `_{…}`/`^{…}` markup of [`parse_markup`].
///
/// [`parse_markup`]: super::parse_markup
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
        // One element per point, as `draw_series` would draw them (it also allots a series
        // annotation, which no figure uses).
        let area = self.chart.plotting_area();
        for &c in &pts {
            area.draw(&marker_element(c, marker))?;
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
            draw_legend_row(self.area, *symbol, label, (x0 + LEGEND_PAD, mid))?;
        }
        Ok(())
    }

    /// The legend rows collected so far (for a figure-wide [`legend_strip`]).
    ///
    /// [`legend_strip`]: super::legend_strip
    pub fn legend_entries(&self) -> &[(LegendSymbol, String)] {
        &self.legend
    }

    /// The underlying plotters chart, for drawing not covered above (plot coordinates).
    pub fn chart(&mut self) -> &mut ChartContext<'a, DB, Cartesian2d<AxisCoord, AxisCoord>> {
        &mut self.chart
    }
}
