//! `swimopt diff RUN_A RUN_B`: which instances changed between two runs and why (the engine's
//! dirty reasons between their recorded fingerprint parts), which parameters changed (old →
//! new), and how the study's metrics ([`super::metrics`]) moved.
//!
//! **Significance.** Metric rows are sorted by whether they changed beyond the tolerance, then
//! by |relative change| (a metric present in one run only counts as infinitely changed), then
//! by scope and name. A metric *changed* when exactly one of the values is finite or, both
//! finite, |new − old| > tolerance · max(|old|, |new|) (`--tolerance` is relative, default 0:
//! any bit counts). **Exit status**: 1 when a metric changed, or, when neither run has
//! any metric (no `front`, `allometry` or `similarity`), when an instance's artefacts changed
//! or an instance was added or removed; else 0.

use super::metrics::{run_metrics, Metric};
use super::runs::is_done;
use super::AuditError;
use crate::pipeline::fingerprint::{canonical_json, DirtyReason};
use crate::pipeline::record::{RecordEntry, RunRecord};
use crate::pipeline::store::Store;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write;

/// A run as the diff shows it.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    pub id: String,
    pub started_utc: String,
    pub profile: Option<String>,
    pub config_hash: String,
    pub git_commit: Option<String>,
    pub git_dirty: Option<bool>,
    pub swimopt_version: String,
}

impl From<&RunRecord> for RunSummary {
    fn from(r: &RunRecord) -> Self {
        Self {
            id: r.id.clone(),
            started_utc: r.started_utc.clone(),
            profile: r.profile.clone(),
            config_hash: r.config_hash.clone(),
            git_commit: r.git_commit.clone(),
            git_dirty: r.git_dirty,
            swimopt_version: r.swimopt_version.clone(),
        }
    }
}

/// What happened to one instance id between the runs.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Change {
    /// Another fingerprint in B.
    Changed,
    /// Only in B.
    Added,
    /// Only in A.
    Removed,
}

/// One instance that differs.
#[derive(Debug, Clone, Serialize)]
pub struct InstanceChange {
    pub id: String,
    pub kind: String,
    pub change: Change,
    /// Why its fingerprint changed (the engine's dirty reasons, B against A).
    pub reasons: Vec<String>,
    /// Its artefacts' contents differ (false: same outputs, e.g. an early cutoff upstream).
    pub content_changed: bool,
    pub old_fingerprint: Option<String>,
    pub new_fingerprint: Option<String>,
}

/// A changed parameter and the instances that read it.
#[derive(Debug, Clone, Serialize)]
pub struct ParamChange {
    pub path: String,
    pub old: Option<Value>,
    pub new: Option<Value>,
    pub instances: Vec<String>,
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
    /// Beyond the tolerance.
    pub changed: bool,
}

/// The diff of two runs.
#[derive(Debug, Clone, Serialize)]
pub struct Diff {
    pub run_a: RunSummary,
    pub run_b: RunSummary,
    pub tolerance: f64,
    /// Modules whose code fingerprints differ between the runs' binaries.
    pub code_modules: Vec<String>,
    pub params: Vec<ParamChange>,
    pub instances: Vec<InstanceChange>,
    /// Instances in both runs with the same fingerprint.
    pub unchanged: usize,
    pub metrics: Vec<MetricDelta>,
    /// Anything changed (the exit status; see the module docs).
    pub changed: bool,
    /// Print only the metrics that changed (the counts still cover all).
    #[serde(skip)]
    pub only_changed: bool,
    /// The metrics of each run (for the overlay figures).
    #[serde(skip)]
    pub metrics_a: BTreeMap<(String, String), Metric>,
    #[serde(skip)]
    pub metrics_b: BTreeMap<(String, String), Metric>,
}

fn content(e: &RecordEntry) -> BTreeMap<&String, &String> {
    e.artefacts
        .iter()
        .map(|(k, a)| (k, &a.content_hash))
        .collect()
}

fn delta(a: Option<&Metric>, b: Option<&Metric>, tol: f64) -> MetricDelta {
    let any = a.or(b).expect("one of them");
    let (old, new) = (a.map(|m| m.value), b.map(|m| m.value));
    let fin = |v: Option<f64>| v.filter(|x| x.is_finite());
    let (abs, rel, changed) = match (fin(old), fin(new)) {
        (Some(o), Some(n)) => {
            let d = n - o;
            let rel = if o != 0.0 {
                Some(d / o.abs())
            } else if d == 0.0 {
                Some(0.0)
            } else {
                None
            };
            (Some(d), rel, d.abs() > tol * o.abs().max(n.abs()))
        }
        (None, None) => (None, None, false),
        _ => (None, None, true),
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
    }
}

/// Compare run `a` (old) with run `b` (new).
pub fn diff(
    store: &Store,
    a: &RunRecord,
    b: &RunRecord,
    tolerance: f64,
) -> Result<Diff, AuditError> {
    let done = |r: &RunRecord| -> BTreeMap<String, RecordEntry> {
        r.instances
            .iter()
            .filter(|e| is_done(e))
            .map(|e| (e.id.clone(), e.clone()))
            .collect()
    };
    let (ea, eb) = (done(a), done(b));
    let mut instances = Vec::new();
    let mut params: BTreeMap<String, ParamChange> = BTreeMap::new();
    let mut unchanged = 0;
    // In B's topological order, then what A alone had.
    let order: Vec<&RecordEntry> = b
        .instances
        .iter()
        .filter(|e| eb.contains_key(&e.id))
        .chain(
            a.instances
                .iter()
                .filter(|e| ea.contains_key(&e.id) && !eb.contains_key(&e.id)),
        )
        .collect();
    for e in order {
        match (ea.get(&e.id), eb.get(&e.id)) {
            (Some(x), Some(y)) if x.fingerprint == y.fingerprint => unchanged += 1,
            (Some(x), Some(y)) => {
                let reasons = match (&x.parts, &y.parts) {
                    (Some(px), Some(py)) => py.dirty_reasons(px),
                    _ => Vec::new(),
                };
                for r in &reasons {
                    if let DirtyReason::Param { path, old, new } = r {
                        params
                            .entry(format!("{path}\u{0}{}\u{0}{}", show(old), show(new)))
                            .or_insert_with(|| ParamChange {
                                path: path.clone(),
                                old: old.clone(),
                                new: new.clone(),
                                instances: Vec::new(),
                            })
                            .instances
                            .push(e.id.clone());
                    }
                }
                instances.push(InstanceChange {
                    id: e.id.clone(),
                    kind: e.kind.clone(),
                    change: Change::Changed,
                    reasons: reasons.iter().map(|r| r.to_string()).collect(),
                    content_changed: content(x) != content(y),
                    old_fingerprint: x.fingerprint.clone(),
                    new_fingerprint: y.fingerprint.clone(),
                });
            }
            (x, y) => instances.push(InstanceChange {
                id: e.id.clone(),
                kind: e.kind.clone(),
                change: if x.is_none() {
                    Change::Added
                } else {
                    Change::Removed
                },
                reasons: Vec::new(),
                content_changed: true,
                old_fingerprint: x.and_then(|e| e.fingerprint.clone()),
                new_fingerprint: y.and_then(|e| e.fingerprint.clone()),
            }),
        }
    }
    let (ma, mb) = (run_metrics(store, a)?, run_metrics(store, b)?);
    let mut keys: Vec<&(String, String)> = ma.keys().chain(mb.keys()).collect();
    keys.sort();
    keys.dedup();
    let mut metrics: Vec<MetricDelta> = keys
        .into_iter()
        .map(|k| delta(ma.get(k), mb.get(k), tolerance))
        .collect();
    let weight = |d: &MetricDelta| match (d.old, d.new) {
        (Some(o), Some(n)) if o.is_finite() && n.is_finite() => {
            d.rel.map(f64::abs).unwrap_or(f64::INFINITY)
        }
        (Some(o), Some(n)) if o.is_nan() && n.is_nan() => 0.0,
        _ => f64::INFINITY,
    };
    metrics.sort_by(|x, y| {
        y.changed
            .cmp(&x.changed)
            .then(weight(y).total_cmp(&weight(x)))
            .then(mass_order(x).total_cmp(&mass_order(y)))
            .then(x.name.cmp(&y.name))
    });
    let mut code_modules: Vec<String> = a
        .code_fingerprints
        .keys()
        .chain(b.code_fingerprints.keys())
        .filter(|g| a.code_fingerprints.get(*g) != b.code_fingerprints.get(*g))
        .cloned()
        .collect();
    code_modules.sort();
    code_modules.dedup();
    let changed = if ma.is_empty() && mb.is_empty() {
        instances.iter().any(|i| i.content_changed)
    } else {
        metrics.iter().any(|m| m.changed)
    };
    Ok(Diff {
        run_a: a.into(),
        run_b: b.into(),
        tolerance,
        code_modules,
        params: params.into_values().collect(),
        instances,
        unchanged,
        metrics,
        changed,
        only_changed: false,
        metrics_a: ma,
        metrics_b: mb,
    })
}

fn mass_order(d: &MetricDelta) -> f64 {
    d.mass.unwrap_or(f64::INFINITY)
}

fn show(v: &Option<Value>) -> String {
    v.as_ref()
        .map(canonical_json)
        .unwrap_or_else(|| "(absent)".into())
}

/// A number for the tables: 6 significant digits.
pub fn num(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(x) if x.is_nan() => "NaN".into(),
        Some(0.0) => "0".into(),
        Some(x) if (1e-3..1e6).contains(&x.abs()) => {
            let decimals = (5 - x.abs().log10().floor() as i32).max(0) as usize;
            format!("{x:.decimals$}")
        }
        Some(x) => format!("{x:.5e}"),
    }
}

fn pct(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(x) => format!("{:+.3}%", 100.0 * x),
    }
}

fn value_ci(v: Option<f64>, ci: Option<(f64, f64)>) -> String {
    match ci {
        Some((lo, hi)) if v.is_some() => {
            format!("{} [{}, {}]", num(v), num(Some(lo)), num(Some(hi)))
        }
        _ => num(v),
    }
}

fn run_line(r: &RunSummary) -> String {
    format!(
        "{} ({}, profile {}, commit {}{})",
        r.id,
        r.started_utc,
        r.profile.as_deref().unwrap_or("-"),
        r.git_commit
            .as_deref()
            .map(|c| &c[..c.len().min(12)])
            .unwrap_or("unknown"),
        if r.git_dirty == Some(true) {
            ", dirty"
        } else {
            ""
        }
    )
}

impl Diff {
    fn rows(&self) -> Vec<[String; 6]> {
        self.metrics
            .iter()
            .filter(|m| m.changed || !self.only_changed)
            .map(|m| {
                [
                    m.scope.clone(),
                    format!("{}{}", if m.changed { "* " } else { "  " }, m.name),
                    value_ci(m.old, m.old_ci),
                    value_ci(m.new, m.new_ci),
                    num(m.abs),
                    pct(m.rel),
                ]
            })
            .collect()
    }

    /// The summary lines shared by the text and Markdown forms.
    fn head(&self, md: bool) -> String {
        let mut s = String::new();
        let b = if md { "- " } else { "" };
        let _ = writeln!(s, "{b}A: {}", run_line(&self.run_a));
        let _ = writeln!(s, "{b}B: {}", run_line(&self.run_b));
        if self.run_a.config_hash != self.run_b.config_hash {
            let _ = writeln!(
                s,
                "{b}config: {} → {}",
                &self.run_a.config_hash[..12.min(self.run_a.config_hash.len())],
                &self.run_b.config_hash[..12.min(self.run_b.config_hash.len())]
            );
        }
        if !self.code_modules.is_empty() {
            let _ = writeln!(s, "{b}code changed: {}", self.code_modules.join(", "));
        }
        s
    }

    /// Plain text (`--format table`).
    pub fn to_table(&self) -> String {
        let mut s = self.head(false);
        let _ = writeln!(s, "\nparameters changed ({}):", self.params.len());
        for p in &self.params {
            let _ = writeln!(
                s,
                "  {}: {} → {}  ({} instances)",
                p.path,
                show(&p.old),
                show(&p.new),
                p.instances.len()
            );
        }
        let _ = writeln!(
            s,
            "\ninstances changed ({}, {} unchanged):",
            self.instances.len(),
            self.unchanged
        );
        for i in &self.instances {
            let what = match i.change {
                Change::Changed if !i.content_changed => "changed (same artefacts)",
                Change::Changed => "changed",
                Change::Added => "added",
                Change::Removed => "removed",
            };
            let _ = writeln!(s, "  {}  {what}", i.id);
            for r in &i.reasons {
                let _ = writeln!(s, "      {r}");
            }
        }
        let n = self.metrics.iter().filter(|m| m.changed).count();
        let _ = writeln!(
            s,
            "\nmetrics ({n} of {} changed beyond tolerance {}; * = changed):",
            self.metrics.len(),
            self.tolerance
        );
        let header = ["scope", "  metric", "old", "new", "abs", "rel"].map(String::from);
        let rows = self.rows();
        let mut w = [0usize; 6];
        for r in std::iter::once(&header).chain(&rows) {
            for (k, c) in r.iter().enumerate() {
                w[k] = w[k].max(c.chars().count());
            }
        }
        for r in std::iter::once(&header).chain(&rows) {
            let mut line = String::from(" ");
            for (k, c) in r.iter().enumerate() {
                let pad = w[k] - c.chars().count();
                if k >= 2 {
                    line.push_str(&format!(" {}{c}", " ".repeat(pad)));
                } else {
                    line.push_str(&format!(" {c}{}", " ".repeat(pad)));
                }
            }
            let _ = writeln!(s, "{}", line.trim_end());
        }
        let _ = writeln!(
            s,
            "\n{}",
            if self.changed {
                "CHANGED"
            } else {
                "IDENTICAL within tolerance"
            }
        );
        s
    }

    /// Markdown (`--format markdown`).
    pub fn to_markdown(&self) -> String {
        let mut s = String::from("## swimopt diff\n\n");
        s.push_str(&self.head(true));
        let _ = writeln!(s, "\n### Parameters changed ({})\n", self.params.len());
        if !self.params.is_empty() {
            s.push_str("| parameter | old | new | instances |\n|---|---|---|---|\n");
            for p in &self.params {
                let _ = writeln!(
                    s,
                    "| `{}` | `{}` | `{}` | {} |",
                    p.path,
                    show(&p.old),
                    show(&p.new),
                    p.instances.len()
                );
            }
        }
        let _ = writeln!(
            s,
            "\n### Instances changed ({}, {} unchanged)\n",
            self.instances.len(),
            self.unchanged
        );
        if !self.instances.is_empty() {
            s.push_str("| instance | change | why |\n|---|---|---|\n");
            for i in &self.instances {
                let change = format!("{:?}", i.change).to_lowercase();
                let _ = writeln!(
                    s,
                    "| `{}` | {}{} | {} |",
                    i.id,
                    change,
                    if i.content_changed {
                        ""
                    } else {
                        " (same artefacts)"
                    },
                    i.reasons.join("; ").replace('|', "\\|")
                );
            }
        }
        let n = self.metrics.iter().filter(|m| m.changed).count();
        let _ = writeln!(
            s,
            "\n### Metrics ({n} of {} changed beyond tolerance {})\n",
            self.metrics.len(),
            self.tolerance
        );
        let rows = self.rows();
        if !rows.is_empty() {
            s.push_str(
                "| scope | metric | old | new | abs | rel |\n|---|---|---:|---:|---:|---:|\n",
            );
            for r in rows {
                let name = r[1].trim_start_matches("* ").trim_start();
                let name = if r[1].starts_with('*') {
                    format!("**{name}**")
                } else {
                    name.to_string()
                };
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} |",
                    r[0], name, r[2], r[3], r[4], r[5]
                );
            }
        }
        let _ = writeln!(
            s,
            "\n**{}**",
            if self.changed {
                "Changed"
            } else {
                "Identical within tolerance"
            }
        );
        s
    }

    /// The overlay figure's series (`None` when neither run has a `front`).
    pub fn overlay(&self) -> Option<crate::figures::diff::DiffOverlay> {
        use crate::figures::diff::{DiffOverlay, QuantitySeries, RunSeries};
        let series = |ms: &BTreeMap<(String, String), Metric>, label: String| {
            let mut masses: Vec<(f64, &str)> = ms
                .values()
                .filter_map(|m| m.mass.map(|x| (x, m.scope.as_str())))
                .collect();
            masses.sort_by(|a, b| a.0.total_cmp(&b.0));
            masses.dedup();
            let q = |quantity: &str| {
                let get =
                    |scope: &str, name: String| ms.get(&(scope.to_string(), name)).map(|m| m.value);
                let mut s = QuantitySeries::default();
                for &(m, scope) in &masses {
                    let put = |v: &mut Vec<(f64, f64)>, name: String| {
                        if let Some(x) = get(scope, name) {
                            v.push((m, x));
                        }
                    };
                    put(&mut s.u_opt, format!("U-optimal {quantity}"));
                    put(&mut s.cot_opt, format!("COT-optimal {quantity}"));
                    put(&mut s.min, format!("Π min {quantity}"));
                    put(&mut s.max, format!("Π max {quantity}"));
                }
                s
            };
            RunSeries {
                label,
                u: q("U"),
                cot: q("COT"),
            }
        };
        let has = |ms: &BTreeMap<(String, String), Metric>| ms.values().any(|m| m.mass.is_some());
        if !has(&self.metrics_a) && !has(&self.metrics_b) {
            return None;
        }
        Some(DiffOverlay {
            old: series(&self.metrics_a, "A (old)".into()),
            new: series(&self.metrics_b, "B (new)".into()),
        })
    }

    /// JSON (`--format json`).
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).expect("the diff serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(v: f64) -> Metric {
        Metric {
            scope: "m=1".into(),
            mass: Some(1.0),
            name: "U-optimal U".into(),
            value: v,
            ci: None,
        }
    }

    #[test]
    fn a_metric_changes_beyond_a_relative_tolerance_only() {
        let d = delta(Some(&m(2.0)), Some(&m(2.001)), 1e-3);
        assert!(!d.changed);
        assert!((d.rel.unwrap() - 5e-4).abs() < 1e-12);
        assert!(delta(Some(&m(2.0)), Some(&m(2.01)), 1e-3).changed);
        assert!(delta(Some(&m(2.0)), Some(&m(2.0 + 1e-15)), 0.0).changed);
        assert!(!delta(Some(&m(f64::NAN)), Some(&m(f64::NAN)), 0.0).changed);
        assert!(delta(Some(&m(f64::NAN)), Some(&m(1.0)), 0.5).changed);
        assert!(delta(None, Some(&m(1.0)), 0.5).changed);
    }

    #[test]
    fn numbers_print_with_six_significant_digits() {
        assert_eq!(num(Some(1.2345678)), "1.23457");
        assert_eq!(num(Some(123.456789)), "123.457");
        assert_eq!(num(Some(1.5e-5)), "1.50000e-5");
        assert_eq!(num(None), "-");
    }
}
