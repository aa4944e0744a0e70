//! The noise rule of `swimopt diff` (docs/audit.md, "Noise"): is a metric's change between two
//! runs larger than what a rerun with other seeds would give?
//!
//! **Rule.** A metric that is finite in both runs *moved beyond noise* when it changed beyond
//! the tolerance (|new − old| > tol · max(|old|, |new|)) **and** |new − old| exceeds the noise
//! threshold, the larger of the two runs' noise widths:
//! 1. the seed spread's width max − min (`front[m]`'s `summary.seed_spread` for the per-mass
//!    metrics, `allometry`'s and `similarity`'s `seed_spread` frames for the exponents and S),
//!    for a run with at least two seeds; a run with one seed has no spread and contributes no
//!    width;
//! 2. for a metric with no seed spread in either run but a confidence interval (the allometric
//!    exponents of artefacts without `seed_spread`): the interval's width hi − lo;
//! 3. neither: no threshold; the verdict falls back to the tolerance (beyond noise = changed).
//!
//! A metric finite in one run only (e.g. a fit that became NaN because a transition region
//! moved) is not a number that moved: it gets no verdict ([`MetricDelta::only_in`]) and is
//! listed in a section of its own; it still counts as changed for the exit status.

use super::metrics::Metric;
use crate::stages::spread::Spread;
use serde::Serialize;

/// What the noise threshold of a metric row came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseSource {
    /// The larger seed-spread width of the runs with at least two seeds.
    SeedSpread,
    /// The larger confidence-interval width (no seed spread in either run).
    ConfidenceInterval,
    /// No spread and no interval: the tolerance alone decides.
    Tolerance,
}

impl NoiseSource {
    /// A short label for the tables.
    pub fn label(self) -> &'static str {
        match self {
            NoiseSource::SeedSpread => "seeds",
            NoiseSource::ConfidenceInterval => "CI",
            NoiseSource::Tolerance => "tol",
        }
    }
}

/// One metric in both runs.
#[derive(Debug, Clone, Serialize)]
pub struct MetricDelta {
    pub scope: String,
    pub mass: Option<f64>,
    pub name: String,
    pub old: Option<f64>,
    pub new: Option<f64>,
    pub old_ci: Option<(f64, f64)>,
    pub new_ci: Option<(f64, f64)>,
    /// new − old.
    pub abs: Option<f64>,
    /// (new − old)/|old|.
    pub rel: Option<f64>,
    /// Beyond the tolerance (or finite in one run only): the exit status.
    pub changed: bool,
    /// The seed spread in run A (old) and run B (new), if stored.
    pub spread_a: Option<Spread>,
    pub spread_b: Option<Spread>,
    /// The noise threshold the change was compared with (`None` with [`NoiseSource::Tolerance`]).
    pub noise: Option<f64>,
    pub noise_source: NoiseSource,
    /// Changed beyond the tolerance and beyond the noise threshold (module docs).
    pub beyond_noise: bool,
    /// `a` or `b` when the metric is finite in that run only (no verdict), else `None`.
    pub only_in: Option<&'static str>,
}

/// The width a spread contributes: max − min for two seeds or more, else nothing.
fn spread_width(s: Option<&Spread>) -> Option<f64> {
    s.filter(|s| s.n_seeds >= 2)
        .map(Spread::width)
        .filter(|w| w.is_finite())
}

fn ci_width(ci: Option<(f64, f64)>) -> Option<f64> {
    ci.map(|(lo, hi)| hi - lo).filter(|w| w.is_finite())
}

fn larger(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.max(y)),
        (x, y) => x.or(y),
    }
}

/// The noise threshold of a metric and where it came from.
pub fn threshold(a: Option<&Metric>, b: Option<&Metric>) -> (Option<f64>, NoiseSource) {
    let spread = larger(
        spread_width(a.and_then(|m| m.spread.as_ref())),
        spread_width(b.and_then(|m| m.spread.as_ref())),
    );
    if spread.is_some() {
        return (spread, NoiseSource::SeedSpread);
    }
    let ci = larger(
        ci_width(a.and_then(|m| m.ci)),
        ci_width(b.and_then(|m| m.ci)),
    );
    if ci.is_some() {
        return (ci, NoiseSource::ConfidenceInterval);
    }
    (None, NoiseSource::Tolerance)
}

/// The row of one metric: `a` in the old run, `b` in the new (at least one present).
pub fn delta(a: Option<&Metric>, b: Option<&Metric>, tol: f64) -> MetricDelta {
    let any = a.or(b).expect("one of them");
    let (old, new) = (a.map(|m| m.value), b.map(|m| m.value));
    let fin = |v: Option<f64>| v.filter(|x| x.is_finite());
    let (noise, noise_source) = threshold(a, b);
    let (abs, rel, changed, beyond, only_in) = match (fin(old), fin(new)) {
        (Some(o), Some(n)) => {
            let d = n - o;
            let rel = if o != 0.0 {
                Some(d / o.abs())
            } else if d == 0.0 {
                Some(0.0)
            } else {
                None
            };
            let changed = d.abs() > tol * o.abs().max(n.abs());
            let beyond = changed && noise.is_none_or(|w| d.abs() > w);
            (Some(d), rel, changed, beyond, None)
        }
        (None, None) => (None, None, false, false, None),
        (Some(_), None) => (None, None, true, false, Some("a")),
        (None, Some(_)) => (None, None, true, false, Some("b")),
    };
    MetricDelta {
        scope: any.scope.clone(),
        mass: any.mass,
        name: any.name.clone(),
        old,
        new,
        old_ci: a.and_then(|m| m.ci),
        new_ci: b.and_then(|m| m.ci),
        abs,
        rel,
        changed,
        spread_a: a.and_then(|m| m.spread),
        spread_b: b.and_then(|m| m.spread),
        noise,
        noise_source,
        beyond_noise: beyond,
        only_in,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(v: f64, spread: Option<(f64, f64, usize)>) -> Metric {
        Metric {
            scope: "m=1".into(),
            mass: Some(1.0),
            name: "U-optimal U".into(),
            value: v,
            ci: None,
            spread: spread.map(|(min, max, n_seeds)| Spread { min, max, n_seeds }),
        }
    }

    #[test]
    fn a_change_beyond_the_larger_seed_spread_is_beyond_noise_and_one_within_it_is_not() {
        // Run A's seeds span 0.98..1.02 (width 0.04), run B's 1.09..1.11 (width 0.02).
        let a = m(1.02, Some((0.98, 1.02, 3)));
        let up = m(1.10, Some((1.09, 1.11, 3)));
        let d = delta(Some(&a), Some(&up), 0.0);
        assert!(d.changed && d.beyond_noise, "{d:?}");
        assert_eq!(d.noise_source, NoiseSource::SeedSpread);
        assert!((d.noise.unwrap() - 0.04).abs() < 1e-12);
        // The same move in the other direction is beyond noise too.
        let d = delta(Some(&up), Some(&a), 0.0);
        assert!(d.changed && d.beyond_noise, "{d:?}");
        // A move smaller than the larger width (0.04): changed, within noise, both ways.
        let near = m(1.05, Some((1.00, 1.05, 3)));
        for (x, y) in [(&a, &near), (&near, &a)] {
            let d = delta(Some(x), Some(y), 0.0);
            assert!(d.changed && !d.beyond_noise, "{d:?}");
        }
        // Above one run's width (0.02) but below the other's (0.04): within noise.
        let b = m(1.05, Some((1.04, 1.06, 3)));
        assert!(!delta(Some(&a), Some(&b), 0.0).beyond_noise);
    }

    #[test]
    fn a_single_seed_has_no_spread_and_falls_back_to_the_tolerance() {
        let one = |v: f64| m(v, Some((v, v, 1)));
        let d = delta(Some(&one(1.0)), Some(&one(1.001)), 0.0);
        assert_eq!(d.noise_source, NoiseSource::Tolerance);
        assert!(d.noise.is_none() && d.beyond_noise);
        let d = delta(Some(&one(1.0)), Some(&one(1.001)), 1e-2);
        assert!(!d.changed && !d.beyond_noise);
        // One run with a spread: its width is the threshold.
        let d = delta(Some(&one(1.0)), Some(&m(1.001, Some((0.99, 1.01, 4)))), 0.0);
        assert_eq!(d.noise_source, NoiseSource::SeedSpread);
        assert!(d.changed && !d.beyond_noise);
        // No spread stored at all (older artefacts): the tolerance.
        let d = delta(Some(&m(1.0, None)), Some(&m(2.0, None)), 0.0);
        assert_eq!(d.noise_source, NoiseSource::Tolerance);
        assert!(d.beyond_noise);
    }

    #[test]
    fn an_exponent_is_judged_by_its_confidence_interval() {
        let e = |v: f64, half: f64| Metric {
            scope: "overall".into(),
            mass: None,
            name: "exponent U (u_opt, all)".into(),
            value: v,
            ci: Some((v - half, v + half)),
            spread: None,
        };
        let d = delta(Some(&e(0.30, 0.05)), Some(&e(0.35, 0.02)), 0.0);
        assert_eq!(d.noise_source, NoiseSource::ConfidenceInterval);
        assert!((d.noise.unwrap() - 0.10).abs() < 1e-12);
        assert!(d.changed && !d.beyond_noise);
        assert!(delta(Some(&e(0.30, 0.05)), Some(&e(0.45, 0.02)), 0.0).beyond_noise);
    }

    #[test]
    fn a_metric_finite_in_one_run_only_has_no_verdict() {
        let d = delta(Some(&m(f64::NAN, None)), Some(&m(1.0, None)), 0.5);
        assert!(d.changed && !d.beyond_noise);
        assert_eq!(d.only_in, Some("b"));
        let d = delta(Some(&m(1.0, None)), None, 0.0);
        assert_eq!(d.only_in, Some("a"));
        let d = delta(Some(&m(f64::NAN, None)), Some(&m(f64::NAN, None)), 0.0);
        assert!(!d.changed && d.only_in.is_none());
    }

    #[test]
    fn a_metric_changes_beyond_a_relative_tolerance_only() {
        let m = |v| m(v, None);
        let d = delta(Some(&m(2.0)), Some(&m(2.001)), 1e-3);
        assert!(!d.changed);
        assert!((d.rel.unwrap() - 5e-4).abs() < 1e-12);
        assert!(delta(Some(&m(2.0)), Some(&m(2.01)), 1e-3).changed);
        assert!(delta(Some(&m(2.0)), Some(&m(2.0 + 1e-15)), 0.0).changed);
    }
}
