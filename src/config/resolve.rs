//! The resolved, validated config: a profile applied to the base, every value range-checked.

use super::error::{brief, closest, ConfigError, Location};
use super::schema::*;
use crate::model::ModelConstants;
use serde::Serialize;
use serde_json::Value;
use std::path::Path;

/// The stage kinds of the study when `pipeline:` is not given.
pub const DEFAULT_PIPELINE: &[&str] = &[
    "sweep",
    "merge",
    "front",
    "alternatives",
    "nsga2",
    "sensitivity",
    "allometry",
    "similarity",
    "fig2",
    "fig3",
    "fig4",
    "fig5",
    "figs12",
    "figs4",
    "figs6",
    "figs8",
    "figs9",
    "report",
];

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
        pipeline: raw
            .pipeline
            .unwrap_or_else(|| DEFAULT_PIPELINE.iter().map(|s| s.to_string()).collect()),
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

/// One validation failure, with a path relative to the config root.
#[derive(Debug)]
struct Issue {
    path: String,
    value: String,
    message: String,
}

/// Longest bad value quoted in a message \[bytes\].
const MAX_QUOTED: usize = 200;

fn issue(path: &str, value: impl Serialize, message: impl Into<String>) -> Issue {
    Issue {
        path: path.to_string(),
        value: brief(
            &serde_json::to_string(&value).unwrap_or_else(|_| "?".into()),
            MAX_QUOTED,
        ),
        message: brief(&message.into(), 4 * MAX_QUOTED),
    }
}

impl From<super::limits::Exceeded> for Issue {
    fn from(e: super::limits::Exceeded) -> Issue {
        Issue {
            path: e.path,
            value: e.value,
            message: e.message,
        }
    }
}

fn positive(path: &str, x: f64) -> Result<(), Issue> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(issue(path, x, "must be a finite number > 0"))
    }
}

fn within(path: &str, x: f64, lo: f64, hi: f64) -> Result<(), Issue> {
    if x.is_finite() && x >= lo && x <= hi {
        Ok(())
    } else {
        Err(issue(path, x, format!("must lie in [{lo}, {hi}]")))
    }
}

fn at_least(path: &str, x: usize, min: usize) -> Result<(), Issue> {
    if x >= min {
        Ok(())
    } else {
        Err(issue(path, x, format!("must be at least {min}")))
    }
}

fn interval(path: &str, r: [f64; 2], positive_lo: bool) -> Result<(), Issue> {
    if !(r[0].is_finite() && r[1].is_finite()) {
        return Err(issue(path, r, "bounds must be finite"));
    }
    if r[0] >= r[1] {
        return Err(issue(
            path,
            r,
            "the lower bound must be below the upper bound",
        ));
    }
    if positive_lo && r[0] <= 0.0 {
        return Err(issue(path, r, "the lower bound must be > 0"));
    }
    Ok(())
}

/// Each mass of `list` must be one of the config's masses, when stage `kind` is in the
/// pipeline (a setting of a stage that does not run is not checked against the masses).
fn masses_in(path: &str, list: &[f64], cfg: &ResolvedConfig) -> Result<(), Issue> {
    let kind = path.split('.').nth(1).unwrap_or("");
    if !cfg.pipeline.iter().any(|k| k == kind) {
        return Ok(());
    }
    for (i, &m) in list.iter().enumerate() {
        if cfg.mass_by_label(&mass_label(m)).is_none() {
            return Err(issue(
                &format!("{path}[{i}]"),
                m,
                "must be one of the masses of `masses`",
            ));
        }
    }
    Ok(())
}

/// Each entry of `list` must be one of the outline files `known` (stems in `data/outlines/`).
fn known_outlines(path: &str, list: &[String], known: &[&str]) -> Result<(), Issue> {
    for (i, name) in list.iter().enumerate() {
        if !known.contains(&name.as_str()) {
            let hint = closest(name, known.iter().copied())
                .map(|h| format!("; did you mean `{h}`?"))
                .unwrap_or_default();
            return Err(issue(
                &format!("{path}[{i}]"),
                name,
                format!(
                    "no outline `data/outlines/{}.csv` (known: {}){hint}",
                    brief(name, 60),
                    known.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// `stages.sensitivity`: its masses are the study's, every subset a non-empty list of distinct
/// variable columns, the objectives `U` or `COT`.
fn sensitivity_settings(s: &SensitivityStage, c: &ResolvedConfig) -> Result<(), Issue> {
    const VARIABLES: [&str; 9] = [
        "log10_Re",
        "hT_over_L",
        "R0",
        "R1",
        "D_over_L",
        "B_over_L",
        "C0",
        "C1",
        "C2",
    ];
    masses_in("stages.sensitivity.masses", &s.masses, c)?;
    if s.subsets.is_empty() {
        return Err(issue(
            "stages.sensitivity.subsets",
            &s.subsets,
            "must name at least one subset",
        ));
    }
    for (name, vars) in &s.subsets {
        let path = format!("stages.sensitivity.subsets.{name}");
        if vars.is_empty() {
            return Err(issue(&path, vars, "must list at least one variable"));
        }
        for (i, v) in vars.iter().enumerate() {
            if !VARIABLES.contains(&v.as_str()) {
                let hint = closest(v, VARIABLES.iter().copied())
                    .map(|h| format!("; did you mean `{h}`?"))
                    .unwrap_or_default();
                return Err(issue(
                    &format!("{path}[{i}]"),
                    v,
                    format!("unknown variable (known: {}){hint}", VARIABLES.join(", ")),
                ));
            }
            if vars[..i].contains(v) {
                return Err(issue(&format!("{path}[{i}]"), v, "listed twice"));
            }
        }
    }
    if s.objectives.is_empty() {
        return Err(issue(
            "stages.sensitivity.objectives",
            &s.objectives,
            "must list `U` and/or `COT`",
        ));
    }
    for (i, o) in s.objectives.iter().enumerate() {
        if o != "U" && o != "COT" {
            return Err(issue(
                &format!("stages.sensitivity.objectives[{i}]"),
                o,
                "unknown objective (known: U, COT)",
            ));
        }
    }
    at_least("stages.sensitivity.generations", s.generations, 1)?;
    if !(s.sigma0 > 0.0 && s.sigma0 <= 1.0) {
        return Err(issue(
            "stages.sensitivity.sigma0",
            s.sigma0,
            "must lie in (0, 1]",
        ));
    }
    if s.restarts > 10 {
        return Err(issue(
            "stages.sensitivity.restarts",
            s.restarts,
            "must be at most 10 (λ doubles with each restart)",
        ));
    }
    at_least("stages.sensitivity.start_attempts", s.start_attempts, 1)
}

/// A Slurm partition name: empty (the default partition) or letters, digits, `_`, `-`, `.`
/// (one name or a comma-separated list, as `sbatch --partition` takes).
pub fn slurm_partition(p: &str) -> Result<(), String> {
    let ok = p.split(',').all(|n| {
        !n.is_empty()
            && n.chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
    });
    if p.is_empty() || ok {
        Ok(())
    } else {
        Err("must be a partition name (letters, digits, `_`, `-`, `.`; several separated by commas)".into())
    }
}

/// A Slurm wall-time limit: empty (the partition's default) or `[D-]HH:MM:SS` with minutes and
/// seconds below 60 and a non-zero total.
pub fn slurm_time(t: &str) -> Result<(), String> {
    if t.is_empty() {
        return Ok(());
    }
    let bad =
        || "must be a wall time `HH:MM:SS` or `D-HH:MM:SS` (e.g. 02:00:00), not zero".to_string();
    let (days, hms) = match t.split_once('-') {
        Some((d, rest)) => (Some(d), rest),
        None => (None, t),
    };
    let num = |s: &str| -> Option<u64> {
        (!s.is_empty() && s.len() <= 6 && s.chars().all(|c| c.is_ascii_digit()))
            .then(|| s.parse().ok())
            .flatten()
    };
    let d = match days {
        Some(d) => num(d).ok_or_else(bad)?,
        None => 0,
    };
    let parts: Vec<&str> = hms.split(':').collect();
    let [h, m, s] = parts.as_slice() else {
        return Err(bad());
    };
    let (h, m, s) = (
        num(h).ok_or_else(bad)?,
        num(m).ok_or_else(bad)?,
        num(s).ok_or_else(bad)?,
    );
    if m >= 60 || s >= 60 || (days.is_some() && h >= 24) || d + h + m + s == 0 {
        return Err(bad());
    }
    Ok(())
}

fn validate(c: &ResolvedConfig, kinds: &[&str]) -> Result<(), Issue> {
    // pipeline
    if c.pipeline.is_empty() {
        return Err(issue(
            "pipeline",
            &c.pipeline,
            "must list at least one stage kind",
        ));
    }
    for (i, k) in c.pipeline.iter().enumerate() {
        if !kinds.contains(&k.as_str()) {
            let hint = closest(k, kinds.iter().copied())
                .map(|s| format!("; did you mean `{s}`?"))
                .unwrap_or_default();
            return Err(issue(
                &format!("pipeline[{i}]"),
                k,
                format!("unknown stage kind (known: {}){hint}", kinds.join(", ")),
            ));
        }
        if c.pipeline[..i].contains(k) {
            return Err(issue(&format!("pipeline[{i}]"), k, "listed twice"));
        }
    }
    // model: the model's own validation, so the two can never disagree.
    if let Err(e) = c.model.validate() {
        let path = format!("model.{}", e.key);
        // Integer constants (N, Nt) read back as integers.
        return Err(if e.value.fract() == 0.0 && e.value.abs() < 1e15 {
            issue(&path, e.value as i64, e.reason)
        } else {
            issue(&path, e.value, e.reason)
        });
    }
    // bounds
    let b = &c.bounds;
    interval("bounds.log10_Re", b.log10_re, false)?;
    interval("bounds.hT_over_L", b.ht_over_l, true)?;
    interval("bounds.R0", b.r0, false)?;
    interval("bounds.R1", b.r1, false)?;
    interval("bounds.D_over_L", b.d_over_l, true)?;
    interval("bounds.B_over_L", b.b_over_l, true)?;
    interval("bounds.C0", b.c0, false)?;
    interval("bounds.C1", b.c1, false)?;
    interval("bounds.C2", b.c2, false)?;
    // masses
    if c.masses.is_empty() {
        return Err(issue(
            "masses",
            &c.masses,
            "no masses: `b_from` > `b_to` or an empty `log10_a`",
        ));
    }
    for (i, &x) in c.masses.iter().enumerate() {
        if !(x.is_finite() && x > 0.0) {
            return Err(issue(
                &format!("masses.list[{i}]"),
                x,
                "a mass must be a finite number > 0 [kg]",
            ));
        }
        if i > 0 && mass_label(c.masses[i - 1]) == mass_label(x) {
            return Err(issue(
                "masses",
                &c.masses,
                format!("two masses share the label m={}", mass_label(x)),
            ));
        }
    }
    // seeds
    if c.seeds.is_empty() {
        return Err(issue("seeds", &c.seeds, "must list at least one seed"));
    }
    for (i, s) in c.seeds.iter().enumerate() {
        if c.seeds[..i].contains(s) {
            return Err(issue(&format!("seeds[{i}]"), s, "listed twice"));
        }
    }
    // optimiser
    let o = &c.optimiser;
    at_least("optimiser.population", o.population, 2)?;
    at_least("optimiser.generations", o.generations, 1)?;
    if !(o.sigma0 > 0.0 && o.sigma0 <= 1.0) {
        return Err(issue(
            "optimiser.sigma0",
            o.sigma0,
            "must lie in (0, 1] (normalised coordinates)",
        ));
    }
    within(
        "optimiser.reference_point.margin",
        o.reference_point.margin,
        0.0,
        100.0,
    )?;
    for (i, x) in o.reference_point.point.iter().enumerate() {
        if !x.is_finite() {
            return Err(issue(
                &format!("optimiser.reference_point.point[{i}]"),
                x,
                "must be finite",
            ));
        }
    }
    // stages
    let s = &c.stages;
    at_least("stages.sweep.log_every", s.sweep.log_every, 1)?;
    for (i, &g) in s.sweep.sample_generations.iter().enumerate() {
        if g == 0 {
            return Err(issue(
                &format!("stages.sweep.sample_generations[{i}]"),
                g,
                "generations count from 1",
            ));
        }
    }
    within(
        "stages.front.feasibility_tolerance",
        s.front.feasibility_tolerance,
        0.0,
        1.0,
    )?;
    for (i, obj) in s.alternatives.objectives.iter().enumerate() {
        const OBJ: &[&str] = &["C_P_M", "C_P_T", "U", "COT"];
        if !OBJ.contains(&obj.as_str()) {
            let hint = closest(obj, OBJ.iter().copied())
                .map(|h| format!("; did you mean `{h}`?"))
                .unwrap_or_default();
            return Err(issue(
                &format!("stages.alternatives.objectives[{i}]"),
                obj,
                format!("unknown objective (known: C_P_M, C_P_T, U, COT){hint}"),
            ));
        }
    }
    at_least(
        "stages.alternatives.generations",
        s.alternatives.generations,
        1,
    )?;
    if !(s.alternatives.sigma0 > 0.0 && s.alternatives.sigma0 <= 1.0) {
        return Err(issue(
            "stages.alternatives.sigma0",
            s.alternatives.sigma0,
            "must lie in (0, 1]",
        ));
    }
    if !(s.alternatives.warm_sigma0 > 0.0 && s.alternatives.warm_sigma0 <= 1.0) {
        return Err(issue(
            "stages.alternatives.warm_sigma0",
            s.alternatives.warm_sigma0,
            "must lie in (0, 1]",
        ));
    }
    if s.alternatives.restarts > 30 {
        return Err(issue(
            "stages.alternatives.restarts",
            s.alternatives.restarts,
            "must be at most 30 (λ doubles with each restart; `budget` ends them)",
        ));
    }
    if s.alternatives.population == 1 {
        return Err(issue(
            "stages.alternatives.population",
            s.alternatives.population,
            "must be 0 (the default λ = 10) or at least 2",
        ));
    }
    at_least("stages.alternatives.budget", s.alternatives.budget, 1)?;
    if !(s.alternatives.box_penalty > 0.0 && s.alternatives.box_penalty <= 1e12) {
        return Err(issue(
            "stages.alternatives.box_penalty",
            s.alternatives.box_penalty,
            "must lie in (0, 1e12]",
        ));
    }
    at_least(
        "stages.alternatives.start_attempts",
        s.alternatives.start_attempts,
        1,
    )?;
    masses_in("stages.nsga2.masses", &s.nsga2.masses, c)?;
    at_least("stages.nsga2.population", s.nsga2.population, 4)?;
    at_least("stages.nsga2.generations", s.nsga2.generations, 1)?;
    within(
        "stages.nsga2.crossover_prob",
        s.nsga2.crossover_prob,
        0.0,
        1.0,
    )?;
    within(
        "stages.nsga2.crossover_eta",
        s.nsga2.crossover_eta,
        0.0,
        1000.0,
    )?;
    within(
        "stages.nsga2.mutation_eta",
        s.nsga2.mutation_eta,
        0.0,
        1000.0,
    )?;
    sensitivity_settings(&s.sensitivity, c)?;
    positive("stages.allometry.Re_cr", s.allometry.re_cr)?;
    if !(s.allometry.rt_margin >= 0.0 && s.allometry.rt_margin < 1.0) {
        return Err(issue(
            "stages.allometry.rt_margin",
            s.allometry.rt_margin,
            "must lie in [0, 1)",
        ));
    }
    if !(s.allometry.confidence > 0.0 && s.allometry.confidence < 1.0) {
        return Err(issue(
            "stages.allometry.confidence",
            s.allometry.confidence,
            "must lie in (0, 1)",
        ));
    }
    within(
        "stages.similarity.kinematics_weight",
        s.similarity.kinematics_weight,
        0.0,
        1.0,
    )?;
    at_least("stages.similarity.samples", s.similarity.samples, 10)?;
    known_outlines(
        "stages.similarity.species",
        &s.similarity.species,
        &OUTLINES,
    )?;
    validate_convergence(&s.convergence)?;
    // figures
    let f = &c.figures;
    if f.out_dir.is_empty()
        || Path::new(&f.out_dir).is_absolute()
        || f.out_dir.split('/').any(|p| p == "..")
    {
        return Err(issue(
            "figures.out_dir",
            &f.out_dir,
            "must be a directory below the project root (a relative path, not `.`, no `..`)",
        ));
    }
    if let Some(seg) = f.out_dir.split('/').find(|seg| {
        seg.starts_with('.')
            || !seg
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
    }) {
        return Err(issue(
            "figures.out_dir",
            &f.out_dir,
            format!(
                "`{seg}`: each directory name must use [A-Za-z0-9_.-] and not start with a dot \
                 (the names published files may have)"
            ),
        ));
    }
    for (k, x) in [("width_px", f.width_px), ("height_px", f.height_px)] {
        if !(100..=20000).contains(&x) {
            return Err(issue(
                &format!("figures.{k}"),
                x,
                "must lie in [100, 20000] px",
            ));
        }
    }
    interval("figures.fig2.m_range", f.fig2.m_range, true)?;
    interval("figures.figs12.m_range", f.figs12.m_range, true)?;
    interval("figures.figs9.re_range", f.figs9.re_range, true)?;
    masses_in("figures.fig3.masses", &f.fig3.masses, c)?;
    masses_in("figures.fig4.masses", &f.fig4.masses, c)?;
    at_least("figures.fig4.shapes_per_mass", f.fig4.shapes_per_mass, 1)?;
    positive("figures.figs4.mass", f.figs4.mass)?;
    for (k, x) in [("figs6", f.figs6.mass), ("figs8", f.figs8.mass)] {
        masses_in(&format!("figures.{k}.mass"), &[x], c).map_err(|mut i| {
            i.path = format!("figures.{k}.mass");
            i
        })?;
    }
    if f.figs4.orders.is_empty() || f.figs4.orders.contains(&0) {
        return Err(issue(
            "figures.figs4.orders",
            &f.figs4.orders,
            "must be a non-empty list of orders >= 1",
        ));
    }
    positive("figures.toy_fig.scale", f.toy_fig.scale)?;
    // executor
    let e = &c.executor;
    if let Err(m) = slurm_partition(&e.partition) {
        return Err(issue("executor.partition", &e.partition, m));
    }
    if let Err(m) = slurm_time(&e.time) {
        return Err(issue("executor.time", &e.time, m));
    }
    // toy
    at_least("toy.rows", c.toy.rows, 1)?;
    at_least("toy.steps", c.toy.steps, 1)?;
    if !c.toy.merge_threshold.is_finite() {
        return Err(issue(
            "toy.merge_threshold",
            c.toy.merge_threshold,
            "must be finite",
        ));
    }
    Ok(())
}

/// `stages.convergence`: masses positive with distinct labels; settings with n_pop ≥ 2 and
/// n_gen ≥ 1, none twice; seeds distinct; seed counts in 1..=|seeds|; the paper setting among
/// the settings and seed counts.
fn validate_convergence(c: &ConvergenceStage) -> Result<(), Issue> {
    const P: &str = "stages.convergence";
    if c.masses.is_empty() {
        return Err(issue(
            &format!("{P}.masses"),
            &c.masses,
            "must list at least one mass",
        ));
    }
    for (i, &m) in c.masses.iter().enumerate() {
        positive(&format!("{P}.masses[{i}]"), m)?;
        if c.masses[..i]
            .iter()
            .any(|&x| mass_label(x) == mass_label(m))
        {
            return Err(issue(
                &format!("{P}.masses[{i}]"),
                m,
                "listed twice (same label)",
            ));
        }
    }
    if c.settings.is_empty() {
        return Err(issue(
            &format!("{P}.settings"),
            &c.settings,
            "must list at least one [n_pop, n_gen]",
        ));
    }
    for (i, st) in c.settings.iter().enumerate() {
        let path = format!("{P}.settings[{i}]");
        if st[0] < 2 || st[1] < 1 {
            return Err(issue(
                &path,
                st,
                "must be [n_pop, n_gen] with n_pop ≥ 2 and n_gen ≥ 1",
            ));
        }
        if c.settings[..i].contains(st) {
            return Err(issue(&path, st, "listed twice"));
        }
    }
    if c.seeds.is_empty() {
        return Err(issue(
            &format!("{P}.seeds"),
            &c.seeds,
            "must list at least one seed",
        ));
    }
    for (i, s) in c.seeds.iter().enumerate() {
        if c.seeds[..i].contains(s) {
            return Err(issue(&format!("{P}.seeds[{i}]"), s, "listed twice"));
        }
    }
    if c.seed_counts.is_empty() {
        return Err(issue(
            &format!("{P}.seed_counts"),
            &c.seed_counts,
            "must list at least one count",
        ));
    }
    for (i, &k) in c.seed_counts.iter().enumerate() {
        let path = format!("{P}.seed_counts[{i}]");
        if k == 0 || k > c.seeds.len() {
            return Err(issue(
                &path,
                k,
                format!("must lie in [1, {}] (the number of `seeds`)", c.seeds.len()),
            ));
        }
        if c.seed_counts[..i].contains(&k) {
            return Err(issue(&path, k, "listed twice"));
        }
    }
    let [pop, gen, k] = c.paper_setting;
    if !c.settings.contains(&[pop, gen]) || !c.seed_counts.contains(&k) {
        return Err(issue(
            &format!("{P}.paper_setting"),
            c.paper_setting,
            "must be [n_pop, n_gen, seeds] with [n_pop, n_gen] one of `settings` and seeds one \
             of `seed_counts`",
        ));
    }
    Ok(())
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
