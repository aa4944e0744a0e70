//! Validation of a resolved configuration (the second layer of [`super`]): every field's
//! range, list and name, section by section in the file's order, each failure an [`Issue`]
//! naming the field path and the bad value. [`super::resolve`] turns an issue into a
//! `ConfigError` with the file and line.

use super::error::{brief, closest};
use super::resolve::{mass_label, ResolvedConfig};
use super::schema::*;
use serde::Serialize;
use std::path::Path;

/// One validation failure, with a path relative to the config root.
#[derive(Debug)]
pub(super) struct Issue {
    pub(super) path: String,
    pub(super) value: String,
    pub(super) message: String,
}

/// Longest bad value quoted in a message \[bytes\].
pub(super) const MAX_QUOTED: usize = 200;

pub(super) fn issue(path: &str, value: impl Serialize, message: impl Into<String>) -> Issue {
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
    let variables = crate::config::schema::variable_columns();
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
            if !variables.contains(&v.as_str()) {
                let hint = closest(v, variables.iter().copied())
                    .map(|h| format!("; did you mean `{h}`?"))
                    .unwrap_or_default();
                return Err(issue(
                    &format!("{path}[{i}]"),
                    v,
                    format!("unknown variable (known: {}){hint}", variables.join(", ")),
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

/// Validate a resolved config against the registered stage `kinds`: the first failure, section
/// by section in the file's order (a profile's override is named by the caller).
pub(super) fn validate(c: &ResolvedConfig, kinds: &[&str]) -> Result<(), Issue> {
    pipeline(c, kinds)?;
    model(c)?;
    bounds(&c.bounds)?;
    masses(c)?;
    seeds(c)?;
    optimiser(&c.optimiser)?;
    stages(c)?;
    figures(c)?;
    executor(&c.executor)?;
    toy(c)
}

/// `pipeline`: known stage kinds, each once.
fn pipeline(c: &ResolvedConfig, kinds: &[&str]) -> Result<(), Issue> {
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
    Ok(())
}

/// `model`: the model's own validation, so the two can never disagree.
fn model(c: &ResolvedConfig) -> Result<(), Issue> {
    if let Err(e) = c.model.validate() {
        let path = format!("model.{}", e.key);
        // Integer constants (N, Nt) read back as integers.
        return Err(if e.value.fract() == 0.0 && e.value.abs() < 1e15 {
            issue(&path, e.value as i64, e.reason)
        } else {
            issue(&path, e.value, e.reason)
        });
    }
    Ok(())
}

/// `bounds`: each variable's interval.
fn bounds(b: &Bounds) -> Result<(), Issue> {
    interval("bounds.log10_Re", b.log10_re, false)?;
    interval("bounds.hT_over_L", b.ht_over_l, true)?;
    interval("bounds.R0", b.r0, false)?;
    interval("bounds.R1", b.r1, false)?;
    interval("bounds.D_over_L", b.d_over_l, true)?;
    interval("bounds.B_over_L", b.b_over_l, true)?;
    interval("bounds.C0", b.c0, false)?;
    interval("bounds.C1", b.c1, false)?;
    interval("bounds.C2", b.c2, false)?;
    Ok(())
}

/// `masses`: finite, positive, with distinct labels.
fn masses(c: &ResolvedConfig) -> Result<(), Issue> {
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
    Ok(())
}

/// `seeds`: at least one, each once.
fn seeds(c: &ResolvedConfig) -> Result<(), Issue> {
    if c.seeds.is_empty() {
        return Err(issue("seeds", &c.seeds, "must list at least one seed"));
    }
    for (i, s) in c.seeds.iter().enumerate() {
        if c.seeds[..i].contains(s) {
            return Err(issue(&format!("seeds[{i}]"), s, "listed twice"));
        }
    }
    Ok(())
}

/// `optimiser`: MO-CMA-ES's population, generations, σ0 and reference point.
fn optimiser(o: &Optimiser) -> Result<(), Issue> {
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
    Ok(())
}

/// `stages`: each stage's settings.
fn stages(c: &ResolvedConfig) -> Result<(), Issue> {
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
    alternatives(&s.alternatives)?;
    nsga2(&s.nsga2, c)?;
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
    validate_convergence(&s.convergence)
}

/// `stages.alternatives`: the single-objective CMA-ES runs.
fn alternatives(a: &AlternativesStage) -> Result<(), Issue> {
    for (i, obj) in a.objectives.iter().enumerate() {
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
    at_least("stages.alternatives.generations", a.generations, 1)?;
    if !(a.sigma0 > 0.0 && a.sigma0 <= 1.0) {
        return Err(issue(
            "stages.alternatives.sigma0",
            a.sigma0,
            "must lie in (0, 1]",
        ));
    }
    if !(a.warm_sigma0 > 0.0 && a.warm_sigma0 <= 1.0) {
        return Err(issue(
            "stages.alternatives.warm_sigma0",
            a.warm_sigma0,
            "must lie in (0, 1]",
        ));
    }
    if a.restarts > 30 {
        return Err(issue(
            "stages.alternatives.restarts",
            a.restarts,
            "must be at most 30 (λ doubles with each restart; `budget` ends them)",
        ));
    }
    if a.population == 1 {
        return Err(issue(
            "stages.alternatives.population",
            a.population,
            "must be 0 (the default λ = 10) or at least 2",
        ));
    }
    at_least("stages.alternatives.budget", a.budget, 1)?;
    if !(a.box_penalty > 0.0 && a.box_penalty <= 1e12) {
        return Err(issue(
            "stages.alternatives.box_penalty",
            a.box_penalty,
            "must lie in (0, 1e12]",
        ));
    }
    at_least("stages.alternatives.start_attempts", a.start_attempts, 1)?;
    Ok(())
}

/// `stages.nsga2`: the NSGA-II cross-check.
fn nsga2(n: &Nsga2Stage, c: &ResolvedConfig) -> Result<(), Issue> {
    masses_in("stages.nsga2.masses", &n.masses, c)?;
    at_least("stages.nsga2.population", n.population, 4)?;
    at_least("stages.nsga2.generations", n.generations, 1)?;
    within("stages.nsga2.crossover_prob", n.crossover_prob, 0.0, 1.0)?;
    within("stages.nsga2.crossover_eta", n.crossover_eta, 0.0, 1000.0)?;
    within("stages.nsga2.mutation_eta", n.mutation_eta, 0.0, 1000.0)?;
    Ok(())
}

/// `figures`: the output directory, sizes and each figure's settings.
fn figures(c: &ResolvedConfig) -> Result<(), Issue> {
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
    Ok(())
}

/// `executor`: the Slurm partition and time limit.
fn executor(e: &Executor) -> Result<(), Issue> {
    if let Err(m) = slurm_partition(&e.partition) {
        return Err(issue("executor.partition", &e.partition, m));
    }
    if let Err(m) = slurm_time(&e.time) {
        return Err(issue("executor.time", &e.time, m));
    }
    Ok(())
}

/// `toy`: the engine demonstration's settings.
fn toy(c: &ResolvedConfig) -> Result<(), Issue> {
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
