//! Small statistics for the allometry fits: ln Γ, the regularised incomplete beta function, the
//! Student t distribution and its quantile, and the ordinary least-squares line with its
//! t-based confidence intervals. Written from the textbook definitions (Stirling's series, the
//! continued fraction of I_x(a, b) evaluated by the modified Lentz method, bisection on the
//! CDF); accuracy ~1e-10, checked against tabulated t quantiles in the tests.

/// ln Γ(x) for x > 0: the recursion Γ(x) = Γ(x + 1)/x up to x ≥ 7, then Stirling's series to
/// the x⁻⁷ term (error < 3e-11).
pub fn ln_gamma(x: f64) -> f64 {
    let mut x = x;
    let mut shift = 0.0;
    while x < 7.0 {
        shift -= x.ln();
        x += 1.0;
    }
    let x2 = x * x;
    let series = 1.0 / (12.0 * x) - 1.0 / (360.0 * x * x2) + 1.0 / (1260.0 * x * x2 * x2)
        - 1.0 / (1680.0 * x * x2 * x2 * x2);
    shift + (x - 0.5) * x.ln() - x + 0.5 * (2.0 * std::f64::consts::PI).ln() + series
}

/// The continued fraction of I_x(a, b) (modified Lentz), valid for x < (a + 1)/(a + b + 2).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for k in 1..500 {
        let m = k as f64;
        let m2 = 2.0 * m;
        for num in [
            m * (b - m) * x / ((a + m2 - 1.0) * (a + m2)),
            -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0)),
        ] {
            d = 1.0 + num * d;
            if d.abs() < TINY {
                d = TINY;
            }
            c = 1.0 + num / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// The regularised incomplete beta function I_x(a, b), 0 ≤ x ≤ 1.
pub fn inc_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(b, a, 1.0 - x) / b
    }
}

/// P(T ≤ t) for Student's t with `nu` degrees of freedom.
pub fn t_cdf(t: f64, nu: f64) -> f64 {
    let tail = 0.5 * inc_beta(nu / 2.0, 0.5, nu / (nu + t * t));
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The quantile t_p(ν), 0 < p < 1 (bisection on [`t_cdf`]).
pub fn t_quantile(p: f64, nu: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -t_quantile(1.0 - p, nu);
    }
    let mut hi = 1.0;
    while t_cdf(hi, nu) < p && hi < 1e12 {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, nu) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-13 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// An ordinary least-squares line y = a + b x with `confidence` intervals from the t
/// distribution with n − 2 degrees of freedom.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineFit {
    pub n: usize,
    pub intercept: f64,
    pub slope: f64,
    /// Half-widths of the confidence intervals (NaN for n < 3).
    pub intercept_half_width: f64,
    pub slope_half_width: f64,
    /// Coefficient of determination (NaN when y is constant).
    pub r2: f64,
}

/// The least-squares line through `(x, y)`; `None` for fewer than two points or constant x.
pub fn fit_line(x: &[f64], y: &[f64], confidence: f64) -> Option<LineFit> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = x.iter().sum::<f64>() / nf;
    let my = y.iter().sum::<f64>() / nf;
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ssr: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    let sst: f64 = y.iter().map(|b| (b - my) * (b - my)).sum();
    let (ih, sh) = if n >= 3 {
        let s2 = ssr / (nf - 2.0);
        let t = t_quantile(0.5 + confidence / 2.0, nf - 2.0);
        (
            t * (s2 * (1.0 / nf + mx * mx / sxx)).sqrt(),
            t * (s2 / sxx).sqrt(),
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    Some(LineFit {
        n,
        intercept,
        slope,
        intercept_half_width: ih,
        slope_half_width: sh,
        r2: if sst > 0.0 { 1.0 - ssr / sst } else { f64::NAN },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_gamma_matches_factorials() {
        for (x, f) in [(1.0, 1.0f64), (2.0, 1.0), (5.0, 24.0), (10.0, 362880.0)] {
            assert!((ln_gamma(x) - f.ln()).abs() < 1e-10, "{x}");
        }
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-10);
    }

    #[test]
    fn t_quantiles_match_the_tables() {
        // Two-sided 95 % values t_0.975(ν) (any statistics table).
        for (nu, t) in [
            (1.0, 12.706_204_736),
            (2.0, 4.302_652_730),
            (5.0, 2.570_581_836),
            (10.0, 2.228_138_852),
            (30.0, 2.042_272_456),
            (1000.0, 1.962_339_081),
        ] {
            assert!(
                (t_quantile(0.975, nu) - t).abs() < 1e-7,
                "{nu}: {}",
                t_quantile(0.975, nu)
            );
        }
        assert!((t_quantile(0.995, 4.0) - 4.604_094_871).abs() < 1e-7);
        assert_eq!(t_quantile(0.5, 3.0), 0.0);
    }

    #[test]
    fn an_exact_line_has_zero_width_and_unit_r2() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y: Vec<f64> = x.iter().map(|v| 2.0 - 0.5 * v).collect();
        let f = fit_line(&x, &y, 0.95).unwrap();
        assert!((f.slope + 0.5).abs() < 1e-14 && (f.intercept - 2.0).abs() < 1e-14);
        assert!(f.slope_half_width < 1e-12 && (f.r2 - 1.0).abs() < 1e-14);
    }
}
