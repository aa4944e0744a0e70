//! Axes: a label with units, a scale (linear or log10), the range and the ticks, all in plot
//! coordinates (log10 of the value on a log axis), and the plotters coordinate they map to.

use super::text::decade_label;
use crate::figures::FigureError;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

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

    pub(super) fn coord(&self) -> AxisCoord {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
