//! `swimopt diff RUN_A RUN_B`: which instances changed between two runs and why (the engine's
//! dirty reasons between their recorded fingerprint parts), which parameters changed (old →
//! new), and how the study's metrics ([`super::metrics`]) moved.
//!
//! **Noise** ([`super::noise`], docs/audit.md): each metric row carries the seed spread of
//! run A and of run B and a verdict: *beyond noise* when the change exceeds the tolerance and
//! the larger of the two runs' spread widths (a run with one seed has none; without any spread
//! the confidence interval's width, else the tolerance alone decides). Rows beyond noise come
//! first, then those that changed within noise, then the unchanged, each by |relative change|,
//! then by mass and name. A metric finite in one run only is listed in its own section
//! ([`Diff::one_run_only`]). **Exit status**: 1 when a metric changed beyond the tolerance
//! (whether or not beyond noise, so a bit-identity check still fails on any bit) or is finite
//! in one run only, or, when neither run has any metric (no `front`, `allometry` or
//! `similarity`), when an instance's artefacts changed or an instance was added or removed;
//! else 0.

use super::metrics::{run_metrics, Metric};
pub use super::noise::{MetricDelta, NoiseSource};
use super::runs::is_done;
use super::AuditError;
use crate::pipeline::fingerprint::{canonical_json, DirtyReason};
use crate::pipeline::record::{RecordEntry, RunRecord};
use crate::pipeline::store::Store;
use crate::stages::spread::Spread;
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

/// How many metrics fall in each class.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct MetricCounts {
    pub total: usize,
    pub beyond_noise: usize,
    pub within_noise: usize,
    pub unchanged: usize,
    pub one_run_only: usize,
}

/// Whether each run has a seed spread (two seeds or more) for its per-mass metrics.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct RunsHaveSpread {
    pub a: bool,
    pub b: bool,
}

fn has_spread(ms: &BTreeMap<(String, String), Metric>) -> bool {
    ms.values()
        .any(|m| m.spread.is_some_and(|s| s.n_seeds >= 2))
}

fn has_per_mass(ms: &BTreeMap<(String, String), Metric>) -> bool {
    ms.values().any(|m| m.mass.is_some())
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
    /// The metrics finite in both runs or in neither, sorted (module docs).
    pub metrics: Vec<MetricDelta>,
    /// The metrics finite in one run only (`only_in` says which).
    pub one_run_only: Vec<MetricDelta>,
    /// How many metrics fall in each class.
    pub counts: MetricCounts,
    /// Per run, whether any per-mass metric has a seed spread of two seeds or more.
    pub seed_spread: RunsHaveSpread,
    /// Anything changed (the exit status; see the module docs).
    pub changed: bool,
    /// Print only the metrics that moved beyond noise (the counts still cover all).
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
    let (mut metrics, mut one_run_only): (Vec<MetricDelta>, Vec<MetricDelta>) = keys
        .into_iter()
        .map(|k| super::noise::delta(ma.get(k), mb.get(k), tolerance))
        .partition(|d| d.only_in.is_none());
    let class = |d: &MetricDelta| match (d.beyond_noise, d.changed) {
        (true, _) => 0,
        (false, true) => 1,
        _ => 2,
    };
    let weight = |d: &MetricDelta| match d.rel {
        Some(r) => r.abs(),
        None if d.abs.is_some_and(|x| x != 0.0) => f64::INFINITY,
        None => 0.0,
    };
    metrics.sort_by(|x, y| {
        class(x)
            .cmp(&class(y))
            .then(weight(y).total_cmp(&weight(x)))
            .then(mass_order(x).total_cmp(&mass_order(y)))
            .then(x.name.cmp(&y.name))
    });
    one_run_only.sort_by(|x, y| {
        mass_order(x)
            .total_cmp(&mass_order(y))
            .then(x.scope.cmp(&y.scope))
            .then(x.name.cmp(&y.name))
    });
    let counts = MetricCounts {
        total: metrics.len() + one_run_only.len(),
        beyond_noise: metrics.iter().filter(|m| class(m) == 0).count(),
        within_noise: metrics.iter().filter(|m| class(m) == 1).count(),
        unchanged: metrics.iter().filter(|m| class(m) == 2).count(),
        one_run_only: one_run_only.len(),
    };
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
        metrics.iter().any(|m| m.changed) || !one_run_only.is_empty()
    };
    let seed_spread = RunsHaveSpread {
        a: has_spread(&ma),
        b: has_spread(&mb),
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
        one_run_only,
        counts,
        seed_spread,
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
    v.map_or_else(|| "-".into(), crate::figures::html::num)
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

fn spread_cell(s: Option<Spread>) -> String {
    match s {
        None => "-".into(),
        Some(s) if s.n_seeds == 0 => "none".into(),
        Some(s) if s.n_seeds == 1 => "1 seed".into(),
        Some(s) => format!("{}..{} ({})", num(Some(s.min)), num(Some(s.max)), s.n_seeds),
    }
}

fn noise_cell(d: &MetricDelta) -> String {
    match d.noise {
        Some(w) => format!("{} {}", num(Some(w)), d.noise_source.label()),
        None => d.noise_source.label().into(),
    }
}

/// The metric sections: (title, rows). Rows beyond noise; with `all`, also those changed within
/// noise and the unchanged.
type Section<'a> = (String, Vec<&'a MetricDelta>);

const METRIC_HEADER: [&str; 9] = [
    "scope", "metric", "old", "new", "abs", "rel", "spread A", "spread B", "noise",
];

fn metric_cells(m: &MetricDelta) -> Vec<String> {
    vec![
        m.scope.clone(),
        m.name.clone(),
        value_ci(m.old, m.old_ci),
        value_ci(m.new, m.new_ci),
        num(m.abs),
        pct(m.rel),
        spread_cell(m.spread_a),
        spread_cell(m.spread_b),
        noise_cell(m),
    ]
}

fn one_run_cells(m: &MetricDelta) -> Vec<String> {
    vec![
        m.scope.clone(),
        m.name.clone(),
        value_ci(m.old, m.old_ci),
        value_ci(m.new, m.new_ci),
        format!("only in {}", m.only_in.unwrap_or("?").to_uppercase()),
    ]
}

/// Aligned plain-text columns, two leading spaces; columns from `right_from` on right-aligned.
fn text_table(header: &[&str], rows: &[Vec<String>], right_from: usize) -> String {
    let mut w = vec![0usize; header.len()];
    let head: Vec<String> = header.iter().map(|h| h.to_string()).collect();
    for r in std::iter::once(&head).chain(rows) {
        for (k, c) in r.iter().enumerate() {
            w[k] = w[k].max(c.chars().count());
        }
    }
    let mut s = String::new();
    for r in std::iter::once(&head).chain(rows) {
        let mut line = String::from(" ");
        for (k, c) in r.iter().enumerate() {
            let pad = " ".repeat(w[k] - c.chars().count());
            if k >= right_from {
                line.push_str(&format!(" {pad}{c}"));
            } else {
                line.push_str(&format!(" {c}{pad}"));
            }
        }
        let _ = writeln!(s, "{}", line.trim_end());
    }
    s
}

fn md_table(header: &[&str], rows: &[Vec<String>], right_from: usize) -> String {
    let mut s = format!("| {} |\n|", header.join(" | "));
    for k in 0..header.len() {
        s.push_str(if k >= right_from { "---:|" } else { "---|" });
    }
    s.push('\n');
    for r in rows {
        let cells: Vec<String> = r.iter().map(|c| c.replace('|', "\\|")).collect();
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
    s
}

impl Diff {
    fn sections(&self) -> Vec<Section<'_>> {
        let of = |class: u8| -> Vec<&MetricDelta> {
            self.metrics
                .iter()
                .filter(|m| match class {
                    0 => m.beyond_noise,
                    1 => m.changed && !m.beyond_noise,
                    _ => !m.changed,
                })
                .collect()
        };
        let mut v = vec![("moved beyond noise".to_string(), of(0))];
        if !self.only_changed {
            v.push(("changed within noise".to_string(), of(1)));
            v.push(("unchanged".to_string(), of(2)));
        }
        v
    }

    /// The metrics headline: how many moved beyond noise.
    fn metrics_headline(&self) -> String {
        let c = &self.counts;
        format!(
            "{} of {} metrics moved beyond noise ({} changed within noise, {} unchanged, {} in \
             one run only; tolerance {})",
            c.beyond_noise, c.total, c.within_noise, c.unchanged, c.one_run_only, self.tolerance
        )
    }

    /// What the noise verdicts rest on, one line per run without a seed spread.
    fn noise_notes(&self) -> Vec<String> {
        let mut v = Vec::new();
        for (run, has, ms) in [
            ("A", self.seed_spread.a, &self.metrics_a),
            ("B", self.seed_spread.b, &self.metrics_b),
        ] {
            if has_per_mass(ms) && !has {
                v.push(format!(
                    "run {run} has no seed spread (one seed per mass, or artefacts without \
                     `seed_spread`)"
                ));
            }
        }
        if !v.is_empty() {
            v.push(
                "a metric with no spread in either run is judged by its confidence interval \
                 (exponents) or else by the tolerance alone (noise column `tol`)"
                    .into(),
            );
        }
        v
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
        let _ = writeln!(s, "{b}{}", self.metrics_headline());
        for n in self.noise_notes() {
            let _ = writeln!(s, "{b}noise: {n}");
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
        let _ = writeln!(s, "\nmetrics: {}", self.metrics_headline());
        for (title, rows) in self.sections() {
            let _ = writeln!(s, "\nmetrics {title} ({}):", rows.len());
            if !rows.is_empty() {
                let cells: Vec<Vec<String>> = rows.iter().map(|m| metric_cells(m)).collect();
                s.push_str(&text_table(&METRIC_HEADER, &cells, 2));
            }
        }
        let _ = writeln!(
            s,
            "\nmetrics in one run only ({}):",
            self.one_run_only.len()
        );
        if !self.one_run_only.is_empty() {
            let cells: Vec<Vec<String>> = self.one_run_only.iter().map(one_run_cells).collect();
            s.push_str(&text_table(
                &["scope", "metric", "old", "new", ""],
                &cells,
                2,
            ));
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
        for (title, rows) in self.sections() {
            let mut title = title;
            title[..1].make_ascii_uppercase();
            let _ = writeln!(s, "\n### Metrics {title} ({})\n", rows.len());
            if !rows.is_empty() {
                let cells: Vec<Vec<String>> = rows.iter().map(|m| metric_cells(m)).collect();
                s.push_str(&md_table(&METRIC_HEADER, &cells, 2));
            }
        }
        let _ = writeln!(
            s,
            "\n### Metrics in one run only ({})\n",
            self.one_run_only.len()
        );
        if !self.one_run_only.is_empty() {
            let cells: Vec<Vec<String>> = self.one_run_only.iter().map(one_run_cells).collect();
            s.push_str(&md_table(&["scope", "metric", "old", "new", ""], &cells, 2));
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

    #[test]
    fn numbers_print_with_six_significant_digits() {
        assert_eq!(num(Some(1.2345678)), "1.23457");
        assert_eq!(num(Some(123.456789)), "123.457");
        assert_eq!(num(Some(1.5e-5)), "1.50000e-5");
        assert_eq!(num(None), "-");
    }
}
