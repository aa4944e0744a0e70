//! Standard test problems, each with a configurable dimension.
//!
//! * ZDT1, ZDT2, ZDT3, ZDT6: Zitzler, Deb & Thiele 2000, box `[0, 1]^n` (n = 30 for ZDT1–3 and
//!   10 for ZDT6 by default, as in that paper).
//! * DTLZ2 with two objectives: Deb, Thiele, Laumanns & Zitzler 2002, box `[0, 1]^n`,
//!   `g = Σ_{i≥2} (x_i − ½)²`; default n = 11 (k = 10, their recommendation).
//! * Sphere, ellipsoid (condition 1e6: `Σ 10^{6(i−1)/(n−1)} x_i²`) and Rosenbrock
//!   (`Σ 100(x_{i+1} − x_i²)² + (1 − x_i)²`), box `[−100, 100]^n`; optima 0 at the origin
//!   (sphere, ellipsoid) and at `(1, …, 1)` (Rosenbrock). The box is wide on purpose: these are
//!   unconstrained benchmarks, and with a tight box (we tried `[−5, 5]`) CMA-ES's adapted
//!   distribution on the ellipsoid (axis ratio 1e3) reaches the bounds, where the paper's weak
//!   box penalty (α = 1e-6) leaves the clipped coordinate flat and the mean can stall outside.

use std::f64::consts::PI;

use super::problem::{Evaluation, Problem};

/// Which test function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TestFunction {
    Zdt1,
    Zdt2,
    Zdt3,
    Zdt6,
    Dtlz2,
    Sphere,
    Ellipsoid,
    Rosenbrock,
}

impl TestFunction {
    /// Every test function with its command-line name.
    pub const ALL: [(&'static str, TestFunction); 8] = [
        ("zdt1", TestFunction::Zdt1),
        ("zdt2", TestFunction::Zdt2),
        ("zdt3", TestFunction::Zdt3),
        ("zdt6", TestFunction::Zdt6),
        ("dtlz2", TestFunction::Dtlz2),
        ("sphere", TestFunction::Sphere),
        ("ellipsoid", TestFunction::Ellipsoid),
        ("rosenbrock", TestFunction::Rosenbrock),
    ];

    /// Looks a function up by its (lower-case) name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|&(_, f)| f)
    }

    /// The default dimension (see the module doc).
    pub fn default_dim(self) -> usize {
        match self {
            Self::Zdt1 | Self::Zdt2 | Self::Zdt3 => 30,
            Self::Zdt6 | Self::Sphere | Self::Ellipsoid | Self::Rosenbrock => 10,
            Self::Dtlz2 => 11,
        }
    }

    /// Number of objectives.
    pub fn n_objectives(self) -> usize {
        match self {
            Self::Sphere | Self::Ellipsoid | Self::Rosenbrock => 1,
            _ => 2,
        }
    }

    /// Smallest valid dimension.
    pub fn min_dim(self) -> usize {
        match self {
            Self::Rosenbrock | Self::Zdt1 | Self::Zdt2 | Self::Zdt3 | Self::Zdt6 | Self::Dtlz2 => 2,
            _ => 1,
        }
    }
}

/// A test problem instance: a [`TestFunction`] in a given dimension.
#[derive(Debug, Clone, PartialEq)]
pub struct TestProblem {
    function: TestFunction,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl TestProblem {
    /// `function` in dimension `dim` (`None`: the default dimension). Panics below
    /// [`TestFunction::min_dim`]; callers validate user input first.
    pub fn new(function: TestFunction, dim: Option<usize>) -> Self {
        let n = dim.unwrap_or(function.default_dim());
        assert!(
            n >= function.min_dim(),
            "{function:?} needs dim >= {}",
            function.min_dim()
        );
        let (lo, hi) = match function.n_objectives() {
            1 => (-100.0, 100.0),
            _ => (0.0, 1.0),
        };
        Self {
            function,
            lower: vec![lo; n],
            upper: vec![hi; n],
        }
    }

    /// The function.
    pub fn function(&self) -> TestFunction {
        self.function
    }

    /// The raw objective values at `x`.
    pub fn objectives(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        match self.function {
            TestFunction::Zdt1 | TestFunction::Zdt2 | TestFunction::Zdt3 => {
                let f1 = x[0];
                let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (n - 1) as f64;
                let r = f1 / g;
                let h = match self.function {
                    TestFunction::Zdt1 => 1.0 - r.sqrt(),
                    TestFunction::Zdt2 => 1.0 - r * r,
                    _ => 1.0 - r.sqrt() - r * (10.0 * PI * f1).sin(),
                };
                vec![f1, g * h]
            }
            TestFunction::Zdt6 => {
                let f1 = 1.0 - (-4.0 * x[0]).exp() * (6.0 * PI * x[0]).sin().powi(6);
                let g = 1.0 + 9.0 * (x[1..].iter().sum::<f64>() / (n - 1) as f64).powf(0.25);
                let r = f1 / g;
                vec![f1, g * (1.0 - r * r)]
            }
            TestFunction::Dtlz2 => {
                let g: f64 = x[1..].iter().map(|v| (v - 0.5) * (v - 0.5)).sum();
                let t = x[0] * PI / 2.0;
                vec![(1.0 + g) * t.cos(), (1.0 + g) * t.sin()]
            }
            TestFunction::Sphere => vec![x.iter().map(|v| v * v).sum()],
            TestFunction::Ellipsoid => {
                let denom = (n.max(2) - 1) as f64;
                vec![x
                    .iter()
                    .enumerate()
                    .map(|(i, v)| 10f64.powf(6.0 * i as f64 / denom) * v * v)
                    .sum()]
            }
            TestFunction::Rosenbrock => vec![x
                .windows(2)
                .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
                .sum()],
        }
    }
}

impl Problem for TestProblem {
    fn dim(&self) -> usize {
        self.lower.len()
    }
    fn n_objectives(&self) -> usize {
        self.function.n_objectives()
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation::feasible(self.objectives(x))
    }
}

/// Points of the true Pareto front of a 2-objective test function, `f2` as a function of
/// `f1` on its Pareto-optimal `f1` set (used by tests and reference hypervolumes).
pub fn true_front_f2(function: TestFunction, f1: f64) -> f64 {
    match function {
        TestFunction::Zdt1 => 1.0 - f1.sqrt(),
        TestFunction::Zdt2 | TestFunction::Zdt6 => 1.0 - f1 * f1,
        TestFunction::Zdt3 => 1.0 - f1.sqrt() - f1 * (10.0 * PI * f1).sin(),
        TestFunction::Dtlz2 => (1.0 - f1 * f1).max(0.0).sqrt(),
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn optima_have_the_known_values() {
        let z = TestProblem::new(TestFunction::Zdt1, Some(5));
        assert_eq!(z.objectives(&[0.25, 0.0, 0.0, 0.0, 0.0]), vec![0.25, 0.5]);
        let d = TestProblem::new(TestFunction::Dtlz2, Some(4));
        let f = d.objectives(&[1.0 / 3.0, 0.5, 0.5, 0.5]);
        assert!((f[0] * f[0] + f[1] * f[1] - 1.0).abs() < 1e-12);
        let r = TestProblem::new(TestFunction::Rosenbrock, Some(10));
        assert_eq!(r.objectives(&[1.0; 10]), vec![0.0]);
        let e = TestProblem::new(TestFunction::Ellipsoid, Some(10));
        assert!(
            (e.objectives(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])[0] - 1e6).abs()
                < 1e-6
        );
        let z6 = TestProblem::new(TestFunction::Zdt6, None);
        let mut x = vec![0.0; 10];
        x[0] = 0.5;
        let f = z6.objectives(&x);
        assert!((f[1] - true_front_f2(TestFunction::Zdt6, f[0])).abs() < 1e-12);
    }
}
