//! The resolved, validated config: a profile applied to the base, every value range-checked.

use super::error::{brief, closest, ConfigError, Location};
use super::schema::*;
use super::validate::{validate, Issue, MAX_QUOTED};
use crate::model::ModelConstants;
use serde::Serialize;
use serde_json::Value;
use std::path::Path;

/// The figure kinds of the study, in the order `figures/README.md` lists them; all but the last
/// (the convergence study's, `figs_convergence`) are in [`default_pipeline`].
pub const FIGURE_KINDS: [&str; 10] = [
    "fig2",
    "fig3",
    "fig4",
    "fig5",
    "figs12",
    "figs4",
    "figs6",
    "figs8",
    "figs9",
    "figs_convergence",
];

/// The stage kinds of the study when `pipeline:` is not given: the computing stages, the
/// paper's figures and the report.
pub fn default_pipeline() -> Vec<String> {
    let computing = [
        "sweep",
        "merge",
        "front",
        "alternatives",
        "nsga2",
        "sensitivity",
        "allometry",
        "similarity",
    ];
    let figures = &FIGURE_KINDS[..FIGURE_KINDS.len() - 1];
    computing
        .iter()
        .chain(figures)
        .chain(&["report"])
        .map(|s| s.to_string())
        .collect()
}

/// The seeds when `seeds:` is not given (the paper's 4 runs per mass).
pub const DEFAULT_SEEDS: &[u64] = &[1, 2, 3, 4];

/// A validated config with one profile applied. Stages read their parameters from its JSON form
/// (see [`ResolvedConfig::select`]) so that exactly what they read enters their fingerprints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedConfig {
    /// The profile applied, if any.
    pub profile: Option<String>,
    /// The stage kinds of the study.
    pub pipeline: Vec<String>,
    /// Model constants.
    pub model: ModelConstants,
    /// The optimisation box.
    pub bounds: Bounds,
    /// Body masses m \[kg\], ascending.
    pub masses: Vec<f64>,
    /// Sweep seeds.
    pub seeds: Vec<u64>,
    /// Optimiser settings.
    pub optimiser: Optimiser,
    /// Per-stage settings.
    pub stages: Stages,
    /// Per-figure settings.
    pub figures: Figures,
    /// Toy-stage settings.
    pub toy: Toy,
    /// Execution settings.
    pub executor: Executor,
    /// [`ResolvedConfig::to_json`], computed once: every declared parameter of every instance
    /// is read from it.
    #[serde(skip)]
    json: JsonCache,
}

/// A lazily computed JSON form; not part of the config's value (equal configs compare equal
/// whether or not it was computed).
#[derive(Debug, Clone, Default)]
struct JsonCache(std::sync::OnceLock<Value>);

impl PartialEq for JsonCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl ResolvedConfig {
    /// The whole config as JSON (field names as in `pipeline.yaml`; `masses` is the resolved list).
    pub fn to_json(&self) -> Value {
        self.json_ref().clone()
    }

    fn json_ref(&self) -> &Value {
        self.json.0.get_or_init(|| {
            serde_json::to_value(self).expect("a resolved config always serialises")
        })
    }

    /// The value at a dotted path (`model.F0`, `figures.fig3`), or `None`. The JSON form is
    /// computed once (every instance's every parameter is read through here: serialising the
    /// whole config each time, with a list of 10 000 masses, made planning quadratic).
    pub fn select(&self, path: &str) -> Option<Value> {
        let mut v = self.json_ref();
        for seg in path.split('.') {
            v = v.get(seg)?;
        }
        Some(v.clone())
    }

    /// The mass with this label ([`mass_label`]), if it is one of the config's masses.
    pub fn mass_by_label(&self, label: &str) -> Option<f64> {
        self.masses
            .iter()
            .copied()
            .find(|&m| mass_label(m) == label)
    }
}

/// A mass as written in instance ids: 4 significant digits, shortest decimal form
/// (`0.001778`, `1`, `5623000`).
pub fn mass_label(m: f64) -> String {
    if !m.is_finite() || m == 0.0 {
        return format!("{m}");
    }
    let e = m.abs().log10().floor() as i32;
    if !(-9..=15).contains(&e) {
        // Far outside any body mass: `1e-310`, `1.234e300` (the decimal form had 301 digits,
        // and 10^313 overflowed to NaN for subnormal masses).
        let s = format!("{m:.3e}");
        let (mantissa, exponent) = s.split_once('e').expect("exponent form");
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let k = 3 - e;
    let r = if k >= 0 {
        let s = 10f64.powi(k);
        (m * s).round() / s
    } else {
        let s = 10f64.powi(-k);
        (m / s).round() * s
    };
    format!("{r}")
}

/// Load `file` (a path), apply `profile`, validate against the registered stage `kinds`.
pub fn load(
    file: &Path,
    profile: Option<&str>,
    kinds: &[&str],
) -> Result<ResolvedConfig, ConfigError> {
    let name = file.display().to_string();
    let text = std::fs::read_to_string(file).map_err(|source| ConfigError::Io {
        file: name.clone(),
        source,
    })?;
    load_str(&text, &name, profile, kinds)
}

/// Like [`load`], from text; `file` is only used in messages.
pub fn load_str(
    text: &str,
    file: &str,
    profile: Option<&str>,
    kinds: &[&str],
) -> Result<ResolvedConfig, ConfigError> {
    let text = super::text::strip_bom(text);
    super::text::check(text).map_err(|t| ConfigError::Schema {
        at: Box::new(Location {
            file: file.to_string(),
            line: Some(t.line),
            column: Some(t.column),
        }),
        path: "(document)".into(),
        message: t.message,
        suggestion: None,
    })?;
    let raw: RawConfig = serde_norway::from_str(text).map_err(|e| schema_error(&e, text, file))?;
    let invalid = |issue: Issue, prefix: &str| {
        let path = format!("{prefix}{}", issue.path);
        ConfigError::Invalid {
            at: Box::new(Location {
                file: file.to_string(),
                line: locate(text, &path),
                column: None,
            }),
            path,
            value: issue.value,
            message: issue.message,
        }
    };
    // The base first, then every profile (so a broken profile is reported whichever is run).
    let base = resolved(raw.clone(), None, kinds).map_err(|i| invalid(i, ""))?;
    let mut selected = None;
    for (pname, p) in &raw.profiles {
        let mut r = raw.clone();
        p.apply(&mut r);
        let resolved = resolved(r, Some(pname.clone()), kinds);
        if let Err(issue) = &resolved {
            let set = serde_json::to_value(p).unwrap_or(Value::Null);
            let prefix = if sets(&set, &issue.path) {
                format!("profiles.{pname}.")
            } else {
                String::new()
            };
            return Err(invalid(
                Issue {
                    path: issue.path.clone(),
                    value: issue.value.clone(),
                    message: issue.message.clone(),
                },
                &prefix,
            ));
        }
        if Some(pname.as_str()) == profile {
            selected = resolved.ok();
        }
    }
    match profile {
        None => Ok(base),
        Some(name) => selected.ok_or_else(|| {
            let available: Vec<String> = raw.profiles.keys().cloned().collect();
            ConfigError::UnknownProfile {
                file: file.to_string(),
                name: name.to_string(),
                suggestion: closest(name, available.iter().map(|s| s.as_str())),
                available,
            }
        }),
    }
}

/// Check the sizes, generate the masses, validate: a raw config (with a profile applied) resolved.
fn resolved(
    raw: RawConfig,
    profile: Option<String>,
    kinds: &[&str],
) -> Result<ResolvedConfig, Issue> {
    super::limits::check_raw(&raw).map_err(Issue::from)?;
    let c = finish(raw, profile);
    validate(&c, kinds)?;
    super::limits::check(&c).map_err(Issue::from)?;
    Ok(c)
}

/// `figures.out_dir` without empty and `.` segments (`figs/`, `./figs`, `figs//x` →
/// `figs`, `figs`, `figs/x`); `validate` rejects what is left if it is not a plain relative
/// path (`.` alone becomes empty and is rejected).
pub fn normalise_out_dir(dir: &str) -> String {
    let segs: Vec<&str> = dir
        .split('/')
        .filter(|s| !s.is_empty() && *s != ".")
        .collect();
    if dir.starts_with('/') {
        // Absolute: left for validate to reject as written.
        return dir.to_string();
    }
    segs.join("/")
}

fn finish(raw: RawConfig, profile: Option<String>) -> ResolvedConfig {
    let mut masses: Vec<f64> = if raw.masses.list.is_empty() {
        let mut v = Vec::new();
        for b in raw.masses.b_from..=raw.masses.b_to {
            for a in &raw.masses.log10_a {
                v.push(10f64.powf(a + b as f64));
            }
        }
        v
    } else {
        raw.masses.list.clone()
    };
    masses.sort_by(|a, b| a.total_cmp(b));
    ResolvedConfig {
        profile,
        pipeline: raw.pipeline.unwrap_or_else(default_pipeline),
        model: raw.model,
        bounds: raw.bounds,
        masses,
        seeds: raw.seeds.unwrap_or_else(|| DEFAULT_SEEDS.to_vec()),
        optimiser: raw.optimiser,
        stages: raw.stages,
        figures: Figures {
            out_dir: normalise_out_dir(&raw.figures.out_dir),
            ..raw.figures
        },
        toy: raw.toy,
        executor: raw.executor,
        json: JsonCache::default(),
    }
}

impl crate::pipeline::study_config::StudyConfig for ResolvedConfig {
    fn stage_kinds(&self) -> &[String] {
        &self.pipeline
    }
    fn profile(&self) -> Option<&str> {
        self.profile.as_deref()
    }
    fn to_json(&self) -> Value {
        ResolvedConfig::to_json(self)
    }
    fn select(&self, path: &str) -> Option<Value> {
        ResolvedConfig::select(self, path)
    }
    fn default_jobs(&self) -> usize {
        self.executor.jobs
    }
}

/// Does the profile's override JSON set the field at `path` (or a parent of it)?
fn sets(set: &Value, path: &str) -> bool {
    let mut v = set;
    for seg in path.split('.') {
        let key = seg.split('[').next().unwrap_or(seg);
        match v.get(key) {
            Some(next) => v = next,
            None => return false,
        }
        if !v.is_object() {
            return true;
        }
    }
    true
}

/// Turn a serde_norway error into a typed error with file, line, field path and suggestion.
fn schema_error(e: &serde_norway::Error, text: &str, file: &str) -> ConfigError {
    let loc = e.location();
    let full = brief(&e.to_string(), 4 * MAX_QUOTED);
    let msg = match full.rfind(" at line ") {
        Some(i) => &full[..i],
        None => full.as_str(),
    };
    let (mut path, message) = match msg.split_once(": ") {
        Some((p, m)) if !p.is_empty() && !p.contains(char::is_whitespace) => {
            (p.to_string(), m.to_string())
        }
        _ => (String::new(), msg.to_string()),
    };
    let ticks: Vec<&str> = message.split('`').skip(1).step_by(2).collect();
    let mut suggestion = None;
    if (message.starts_with("unknown field") || message.starts_with("unknown variant"))
        && !ticks.is_empty()
    {
        let bad = ticks[0];
        suggestion = closest(bad, ticks[1..].iter().copied());
        if message.starts_with("unknown field") {
            path = if path.is_empty() {
                bad.to_string()
            } else {
                format!("{path}.{bad}")
            };
        }
    }
    if path.is_empty() {
        path = "(document)".into();
    }
    let mut line = loc.as_ref().map(|l| l.line());
    let mut column = loc.as_ref().map(|l| l.column());
    if let (Some(key), Some(l), Some(c)) = (
        message
            .strip_prefix("duplicate field `")
            .and_then(|r| r.split('`').next()),
        line,
        column,
    ) {
        // The parser names the mapping's first key; the second occurrence is the duplicate.
        if let Some(dup) = duplicate_key_line(text, l, c, key) {
            (line, column) = (Some(dup.0), Some(dup.1));
        }
    }
    ConfigError::Schema {
        at: Box::new(Location {
            file: file.to_string(),
            line,
            column,
        }),
        path,
        message,
        suggestion,
    }
}

/// Where `key` occurs a second time in the mapping whose first key is at (`line`, `column`)
/// (1-based): the same line for a flow mapping, else the following lines at the same indentation.
fn duplicate_key_line(text: &str, line: usize, column: usize, key: &str) -> Option<(usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let first = lines.get(line.checked_sub(1)?)?;
    let is_key = |t: &str| {
        let t = t.trim_start_matches(['"', '\'']);
        t.strip_prefix(key).is_some_and(|r| {
            r.trim_start_matches(['"', '\''])
                .trim_start()
                .starts_with(':')
        })
    };
    let start: usize = first.char_indices().nth(column - 1).map(|(b, _)| b)?;
    let before = &first[..start];
    if before.contains('{') {
        // Flow style: the second `key:` after the first on this line.
        let mut seen = 0;
        for (b, _) in first.char_indices().skip(column - 1) {
            let t = &first[b..];
            let boundary = b == start || matches!(first[..b].chars().last(), Some(',' | ' ' | '{'));
            if boundary && is_key(t) {
                seen += 1;
                if seen == 2 {
                    return Some((line, first[..b].chars().count() + 1));
                }
            }
        }
        return None;
    }
    let indent = column - 1;
    for (i, l) in lines.iter().enumerate().skip(line) {
        let t = l.trim_start_matches(' ');
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let ind = l.len() - t.len();
        if ind < indent {
            break;
        }
        if ind == indent && is_key(t) {
            return Some((i + 1, indent + 1));
        }
    }
    None
}

/// The 1-based line of the key at a dotted `path` in block-style YAML (list indices ignored);
/// the deepest key found when the full path is not (e.g. flow style).
pub fn locate(text: &str, path: &str) -> Option<usize> {
    let lines: Vec<&str> = text.lines().collect();
    let mut start = 0;
    let mut parent_indent: isize = -1;
    let mut found = None;
    for seg in path.split('.') {
        let key = seg.split('[').next().unwrap_or(seg);
        if key.is_empty() {
            continue;
        }
        let mut child_indent: Option<isize> = None;
        let mut hit = None;
        for (i, line) in lines.iter().enumerate().skip(start) {
            let t = line.trim_start();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            let ind = (line.len() - t.len()) as isize;
            if ind <= parent_indent {
                break;
            }
            let ci = *child_indent.get_or_insert(ind);
            if ind != ci {
                continue;
            }
            let unquoted = t.trim_start_matches(['"', '\'']);
            if let Some(rest) = unquoted.strip_prefix(key) {
                if rest
                    .trim_start_matches(['"', '\''])
                    .trim_start()
                    .starts_with(':')
                {
                    hit = Some((i, ind));
                    break;
                }
            }
        }
        match hit {
            Some((i, ind)) => {
                found = Some(i + 1);
                start = i + 1;
                parent_indent = ind;
            }
            None => break,
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::super::validate::slurm_time;
    use super::*;

    const KINDS: &[&str] = &["toy_sweep", "toy_merge"];

    #[test]
    fn the_default_masses_are_the_papers_40() {
        let c = load_str("pipeline: [toy_sweep]\n", "p.yaml", None, KINDS).unwrap();
        assert_eq!(c.masses.len(), 40);
        assert_eq!(mass_label(c.masses[0]), "0.001");
        assert_eq!(mass_label(c.masses[1]), "0.001778");
        assert_eq!(mass_label(c.masses[39]), "5623000");
    }

    #[test]
    fn the_executor_section_takes_slurm_settings_and_rejects_bad_ones() {
        use crate::config::schema::ExecutorKind;
        let text = "pipeline: [toy_sweep]\nexecutor:\n  kind: slurm\n  partition: short\n  array_limit: 8\n  time: 1-02:30:00\n  cpus_per_task: 4\n";
        let c = load_str(text, "p.yaml", None, KINDS).unwrap();
        assert_eq!(c.executor.kind, ExecutorKind::Slurm);
        assert_eq!(
            (
                c.executor.partition.as_str(),
                c.executor.array_limit,
                c.executor.time.as_str()
            ),
            ("short", 8, "1-02:30:00")
        );
        assert_eq!(c.executor.cpus_per_task, 4);
        let base = load_str("pipeline: [toy_sweep]\n", "p.yaml", None, KINDS).unwrap();
        assert_eq!(
            base.executor.kind,
            ExecutorKind::Local,
            "local is the default"
        );
        for (yaml, path, needle) in [
            (
                "executor: {time: '2:61:00'}",
                "executor.time",
                "\"2:61:00\"",
            ),
            ("executor: {time: '90'}", "executor.time", "\"90\""),
            (
                "executor: {time: '00:00:00'}",
                "executor.time",
                "\"00:00:00\"",
            ),
            (
                "executor: {partition: 'a b'}",
                "executor.partition",
                "\"a b\"",
            ),
            (
                "profiles:\n  c:\n    executor: {time: 'soon'}",
                "profiles.c.executor.time",
                "\"soon\"",
            ),
        ] {
            let e = load_str(
                &format!("pipeline: [toy_sweep]\n{yaml}\n"),
                "p.yaml",
                None,
                KINDS,
            )
            .unwrap_err();
            let s = e.to_string();
            assert_eq!(e.path(), Some(path), "{s}");
            assert!(s.contains(needle) && s.starts_with("p.yaml"), "{s}");
        }
        let e = load_str(
            "pipeline: [toy_sweep]\nexecutor: {kind: slurn}\n",
            "p.yaml",
            None,
            KINDS,
        )
        .unwrap_err();
        assert!(e.to_string().contains("slurm"), "{e}");
        for ok in ["00:10:00", "48:00:00", "7-00:00:00"] {
            assert_eq!(slurm_time(ok), Ok(()), "{ok}");
        }
    }

    #[test]
    fn locate_finds_nested_keys() {
        let text = "a:\n  b: 1\n  c:\n    b: 2\n    d: 3\nprofiles:\n  q:\n    c:\n      d: 4\n";
        assert_eq!(locate(text, "a.b"), Some(2));
        assert_eq!(locate(text, "a.c.d"), Some(5));
        assert_eq!(locate(text, "profiles.q.c.d"), Some(9));
        assert_eq!(locate(text, "a.c.zz"), Some(3));
    }

    #[test]
    fn a_typo_names_the_path_line_and_closest_key() {
        let text =
            "pipeline: [toy_sweep]\nprofiles:\n  quick:\n    optimiser:\n      populaton: 3\n";
        let e = load_str(text, "p.yaml", None, KINDS).unwrap_err();
        let s = e.to_string();
        assert_eq!(e.path(), Some("profiles.quick.optimiser.populaton"), "{s}");
        assert!(s.contains("line 5"), "{s}");
        assert!(s.contains("did you mean `population`"), "{s}");
    }

    #[test]
    fn an_out_of_range_profile_value_names_the_profile_path() {
        let text =
            "pipeline: [toy_sweep]\nprofiles:\n  quick:\n    optimiser:\n      population: 1\n";
        let e = load_str(text, "p.yaml", Some("quick"), KINDS).unwrap_err();
        let s = e.to_string();
        assert_eq!(e.path(), Some("profiles.quick.optimiser.population"), "{s}");
        assert!(s.contains("line 5") && s.contains("got 1"), "{s}");
    }
}
