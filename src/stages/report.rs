//! `report`: the reproduction report (issue 8). Every claim of the paper's §4, §5, Appendix A
//! and ESM that the run can speak to, checked against the run's artefacts by a small pure
//! function with a stated rule ([`checks`]); the stage only loads the artefacts into a
//! [`checks::Study`], runs the checks and writes `figures/REPORT.md` and `figures/report.json`
//! (published under `figures.out_dir`; also stored as the `claims` frame and `report` JSON).
//!
//! Inputs: `allometry` (transition regions, fits, empirical-law comparison), `similarity`
//! (best matches), every `front[m]` (Π), every `alternatives[m]` (the CMA-ES optima), every
//! `sweep[m, seed]` (final populations for Fig. S7, hypervolume logs) and the `nsga2[m]`
//! instances, each only when its kind is in `pipeline:`.

pub mod checks;

use super::common::{bools, f64s, fail, strs, swimmer_bounds, u64s, FrameBuilder, LOG10_RE};
use crate::config::schema::Bounds;
use crate::config::ResolvedConfig;
use crate::model::{muscle, ModelConstants, VARIABLE_NAMES};
use crate::pipeline::stage::{Artefacts, Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::ids::{per_mass_id, per_mass_inputs, sweep_id};
use checks::{
    Claim, EmpiricalFit, Fit, MassData, Match, Nsga2Comparison, Organism, Study, SweepRun, Verdict,
};
use polars::prelude::DataFrame;
use serde_json::{json, Value};
use std::collections::BTreeMap;

/// The report stage.
pub struct Report;

impl Stage<ResolvedConfig> for Report {
    crate::stage_kind!("report");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let has = |k: &str| cfg.pipeline.iter().any(|p| p == k);
        let mut s = InstanceSpec::new("report", &[])
            .param(cfg, "model")
            .param(cfg, "bounds")
            .param(cfg, "figures.out_dir");
        for kind in ["allometry", "similarity"] {
            if has(kind) {
                s = s.input(kind);
            }
        }
        for &m in &cfg.masses {
            for kind in ["front", "alternatives"] {
                if has(kind) {
                    s = s.input(per_mass_id(kind, m));
                }
            }
            if has("sweep") {
                for &seed in &cfg.seeds {
                    s = s.input(sweep_id(m, seed));
                }
            }
        }
        if has("nsga2") {
            s = per_mass_inputs(s, "nsga2", &cfg.stages.nsga2.masses);
        }
        vec![s]
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let constants: ModelConstants = ctx.param("model")?;
        let bounds: Bounds = ctx.param("bounds")?;
        let out_dir: String = ctx.param("figures.out_dir")?;
        let study = load(inputs, &bounds, &constants)?;
        let claims = checks::all(&study);
        let doc = report_json(&study, &claims, ctx.fingerprint());
        let md = render_markdown(&study, &claims, ctx.fingerprint());
        let mut json_bytes = serde_json::to_vec_pretty(&doc).map_err(fail)?;
        json_bytes.push(b'\n');
        Ok(Outputs::default()
            .frame("claims", claims_frame(&claims)?)
            .json("report", doc)
            .publish(&format!("{out_dir}/REPORT.md"), md.into_bytes())
            .publish(&format!("{out_dir}/report.json"), json_bytes))
    }
}

fn mass_of(a: &Artefacts) -> Result<f64, StageError> {
    a.spec
        .params
        .get("m")
        .and_then(|v| v.as_f64())
        .ok_or_else(|| fail(format!("{} has no mass parameter", a.spec.id)))
}

/// The organisms of a population-like frame (front, CMA-ES optima).
pub fn organisms(df: &DataFrame) -> Result<Vec<Organism>, StageError> {
    let vars: Vec<Vec<f64>> = VARIABLE_NAMES
        .iter()
        .map(|n| f64s(df, n))
        .collect::<Result<_, _>>()?;
    let qs: Vec<Vec<f64>> = checks::QUANTITIES
        .iter()
        .map(|n| f64s(df, n))
        .collect::<Result<_, _>>()?;
    let feasible = bools(df, "feasible")?;
    Ok((0..df.height())
        .map(|i| Organism {
            xi: std::array::from_fn(|k| vars[k][i]),
            q: checks::QUANTITIES
                .iter()
                .zip(&qs)
                .map(|(n, v)| (n.to_string(), v[i]))
                .collect(),
            feasible: feasible[i],
        })
        .collect())
}

/// A sweep instance's final population (feasible members' optimiser coordinates) and its
/// hypervolume log.
fn sweep_run(a: &Artefacts) -> Result<SweepRun, StageError> {
    let pop = a.frame("population")?;
    let mut cols = vec![f64s(pop, LOG10_RE)?];
    for n in VARIABLE_NAMES.iter().skip(1) {
        cols.push(f64s(pop, n)?);
    }
    let feasible = bools(pop, "feasible")?;
    let log = a.frame("generations")?;
    Ok(SweepRun {
        seed: a.spec.seed.unwrap_or(0),
        feasible_coordinates: (0..pop.height())
            .filter(|&i| feasible[i])
            .map(|i| std::array::from_fn(|k| cols[k][i]))
            .collect(),
        population: pop.height(),
        hypervolume: u64s(log, "generation")?
            .into_iter()
            .zip(f64s(log, "hypervolume")?)
            .collect(),
    })
}

/// The per-mass record of `m` (keyed by its bits: the inputs carry the config's exact masses).
fn slot(map: &mut BTreeMap<u64, MassData>, m: f64) -> &mut MassData {
    map.entry(m.to_bits()).or_insert_with(|| MassData {
        m,
        ..Default::default()
    })
}

/// Read every input into a [`Study`].
pub fn load(
    inputs: &Inputs,
    bounds: &Bounds,
    constants: &ModelConstants,
) -> Result<Study, StageError> {
    let mut per_mass: BTreeMap<u64, MassData> = BTreeMap::new();
    for a in inputs.of_kind("front") {
        let m = mass_of(a)?;
        let df = a.frame("front")?;
        let d = slot(&mut per_mass, m);
        d.front = organisms(df)?;
        d.u_opt = bools(df, "u_opt")?.iter().position(|&b| b);
        d.cot_opt = bools(df, "cot_opt")?.iter().position(|&b| b);
    }
    for a in inputs.of_kind("alternatives") {
        let m = mass_of(a)?;
        let df = a.frame("optima")?;
        let d = slot(&mut per_mass, m);
        d.alternatives = strs(df, "objective")?
            .into_iter()
            .zip(organisms(df)?)
            .collect();
    }
    for a in inputs.of_kind("sweep") {
        let m = mass_of(a)?;
        let d = slot(&mut per_mass, m);
        d.sweeps.push(sweep_run(a)?);
    }
    let mut masses: Vec<MassData> = per_mass.into_values().collect();
    masses.sort_by(|a, b| a.m.total_cmp(&b.m));

    let mut study = Study {
        masses,
        bounds: {
            let b = swimmer_bounds(bounds);
            std::array::from_fn(|k| [b.lower[k], b.upper[k]])
        },
        eta_local_bound: muscle::maximum_local_efficiency(constants.hill_g).0,
        ..Default::default()
    };
    if let Some(a) = inputs.of_kind("allometry").next() {
        let t = a.frame("transitions")?;
        let (opt, found, lo, hi) = (
            strs(t, "optimum")?,
            bools(t, "found")?,
            f64s(t, "m_lo")?,
            f64s(t, "m_hi")?,
        );
        for i in 0..t.height() {
            let rt = found[i].then_some([lo[i], hi[i]]);
            match opt[i].as_str() {
                "u_opt" => study.rt_u = rt,
                "cot_opt" => study.rt_cot = rt,
                _ => {}
            }
        }
        let f = a.frame("fits")?;
        let (o, q, sg, n) = (
            strs(f, "optimum")?,
            strs(f, "quantity")?,
            strs(f, "segment")?,
            u64s(f, "n")?,
        );
        let (e, elo, ehi, pre, r2) = (
            f64s(f, "exponent")?,
            f64s(f, "exponent_lo")?,
            f64s(f, "exponent_hi")?,
            f64s(f, "prefactor")?,
            f64s(f, "r2")?,
        );
        study.fits = (0..f.height())
            .map(|i| Fit {
                optimum: o[i].clone(),
                quantity: q[i].clone(),
                segment: sg[i].clone(),
                n: n[i],
                exponent: e[i],
                exponent_lo: elo[i],
                exponent_hi: ehi[i],
                prefactor: pre[i],
                r2: r2[i],
            })
            .collect();
        let em = a.frame("empirical")?;
        let (o, sg, q, law) = (
            strs(em, "optimum")?,
            strs(em, "segment")?,
            strs(em, "quantity")?,
            strs(em, "law")?,
        );
        let (le, e, elo, ehi, r) = (
            f64s(em, "law_exponent")?,
            f64s(em, "exponent")?,
            f64s(em, "exponent_lo")?,
            f64s(em, "exponent_hi")?,
            f64s(em, "mean_log10_ratio")?,
        );
        study.empirical = (0..em.height())
            .map(|i| EmpiricalFit {
                optimum: o[i].clone(),
                segment: sg[i].clone(),
                quantity: q[i].clone(),
                law: law[i].clone(),
                law_exponent: le[i],
                exponent: e[i],
                exponent_lo: elo[i],
                exponent_hi: ehi[i],
                mean_log10_ratio: r[i],
            })
            .collect();
    }
    if let Some(a) = inputs.of_kind("similarity").next() {
        let df = a.frame("matches")?;
        let (outline, species, s, m, row) = (
            strs(df, "outline")?,
            strs(df, "species")?,
            f64s(df, "S")?,
            f64s(df, "m")?,
            u64s(df, "front_row")?,
        );
        study.matches = (0..df.height())
            .map(|i| Match {
                outline: outline[i].clone(),
                species: species[i].clone(),
                s: s[i],
                m: m[i],
                front_row: row[i],
                front_size: study
                    .masses
                    .iter()
                    .find(|d| d.m == m[i])
                    .map_or(0, |d| d.front.len() as u64),
            })
            .collect();
    }
    for a in inputs.of_kind("nsga2") {
        let m = mass_of(a)?;
        let df = a.frame("comparison")?;
        let (alg, ev, hv) = (
            strs(df, "algorithm")?,
            u64s(df, "evaluations")?,
            f64s(df, "hypervolume")?,
        );
        let at = |name: &str| alg.iter().position(|a| a == name);
        if let (Some(i), Some(j)) = (at("mo-cma-es"), at("nsga2")) {
            study.nsga2.push(Nsga2Comparison {
                m,
                mocmaes_evaluations: ev[i],
                mocmaes_hypervolume: hv[i],
                nsga2_evaluations: ev[j],
                nsga2_hypervolume: hv[j],
            });
        }
    }
    study.nsga2.sort_by(|a, b| a.m.total_cmp(&b.m));
    Ok(study)
}

/// Statements of the paper this run cannot check, with why: they need data or runs the
/// project does not have. Listed in the report so that its silence on them is explicit; they
/// carry no verdict.
pub const NOT_CHECKED: &[(&str, &str, &str)] = &[
    (
        "§4, Fig. 2d",
        "The obtained tail-beat period T in the laminar regime seems to be slightly greater than the measured one (but of the same order)",
        "needs measured tail-beat periods of fish; data/ holds none",
    ),
    (
        "ESM 6.2, Fig. S12a",
        "The comparison of our predictions for U/L values closely match those found in nature",
        "needs the empirical U/L data of Fig. S12a; data/ holds none (only the laws U = 0.50 m^0.27, COT = 0.33 m^-0.24, L = 0.443 m^0.321 are known)",
    ),
    (
        "§5",
        "the slopes of the predicted [stride length] scaling agree to within ~10%",
        "needs the results of the more sophisticated hydrodynamic model [7]",
    ),
    (
        "ESM 1.3.1",
        "Sensitivity analysis was also performed, where only some optimisation variables were included in the optimisation, and the results were shown to be robust",
        "needs optimisations over subsets of the variables, which the pipeline does not run",
    ),
    (
        "ESM 6.1",
        "Some of our results (figure 3 in particular) are somewhat different from the findings of a numerical study of the hydrodynamics of mackerel and lamprey swimming",
        "needs the CFD results of Borazjani & Sotiropoulos (2010)",
    ),
    (
        "§5, Fig. 5",
        "Despite the relative simplicity of the present model … we obtain a good match",
        "the paper states no threshold on S; the best S of every outline is in the similarity stage's `matches`",
    ),
];

/// Counts of each verdict, by its report.json key.
pub fn summary(claims: &[Claim]) -> BTreeMap<&'static str, usize> {
    Verdict::ALL
        .iter()
        .map(|v| (v.key(), claims.iter().filter(|c| c.verdict == *v).count()))
        .collect()
}

/// `report.json`: the claims, the verdict counts and what the run covered.
pub fn report_json(study: &Study, claims: &[Claim], fingerprint: &str) -> Value {
    json!({
        "paper": "Tokić & Yue 2012, Proc. R. Soc. B 279, 3065-3074",
        "fingerprint": fingerprint,
        "masses": study.masses.iter().map(|d| d.m).collect::<Vec<_>>(),
        "summary": summary(claims),
        "claims": claims,
        "not_checked": NOT_CHECKED.iter().map(|(section, statement, why)| json!({"section": section, "statement": statement, "why": why})).collect::<Vec<_>>(),
    })
}

/// The `claims` frame: one row per claim.
pub fn claims_frame(claims: &[Claim]) -> Result<DataFrame, StageError> {
    FrameBuilder::new()
        .str("id", claims.iter().map(|c| c.id.to_string()).collect())
        .str(
            "section",
            claims.iter().map(|c| c.section.to_string()).collect(),
        )
        .str(
            "verdict",
            claims
                .iter()
                .map(|c| c.verdict.label().to_string())
                .collect(),
        )
        .str("rule", claims.iter().map(|c| c.rule.clone()).collect())
        .str(
            "measured",
            claims.iter().map(|c| c.measured.clone()).collect(),
        )
        .build()
}

/// At most `n` characters, cut at a character boundary with an ellipsis.
fn short(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let cut: String = s.chars().take(n).collect();
        format!("{cut} …")
    }
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// `REPORT.md`.
pub fn render_markdown(study: &Study, claims: &[Claim], fingerprint: &str) -> String {
    use checks::sig;
    let mut md = String::new();
    md.push_str("# Reproduction report: Tokić & Yue (2012)\n\n");
    md.push_str(
        "Each claim of the paper (§4, §5, Appendix A, ESM) that the run can speak to, checked \
         against this run's artefacts. Every verdict is computed by the rule stated with its \
         claim (`src/stages/report/checks.rs`); none is typed by hand. Verdicts: *reproduced*, \
         *partly*, *not reproduced*, *not testable* (the run cannot decide; the reason is given).\n\n",
    );
    let ms: Vec<f64> = study.masses.iter().map(|d| d.m).collect();
    let n_front: usize = study.masses.iter().map(|d| d.front.len()).sum();
    let n_runs: usize = study.masses.iter().map(|d| d.sweeps.len()).sum();
    md.push_str(&format!(
        "Run: {} masses from {} to {} kg, {} organisms in the fronts Π(m), {} sweep runs. \
         Fingerprint `{}`.\n\n",
        ms.len(),
        ms.first().map_or("-".into(), |&m| sig(m)),
        ms.last().map_or("-".into(), |&m| sig(m)),
        n_front,
        n_runs,
        fingerprint
    ));
    let s = summary(claims);
    md.push_str(&format!(
        "**Summary: {} claims — {} reproduced, {} partly, {} not reproduced, {} not testable.**\n\n",
        claims.len(),
        s["reproduced"],
        s["partly"],
        s["not_reproduced"],
        s["not_testable"]
    ));
    md.push_str("| # | claim | section | verdict | measured |\n|---|---|---|---|---|\n");
    for (i, c) in claims.iter().enumerate() {
        md.push_str(&format!(
            "| {} | `{}` | {} | **{}** | {} |\n",
            i + 1,
            c.id,
            cell(c.section),
            c.verdict.label(),
            cell(&short(&c.measured, 200))
        ));
    }
    md.push('\n');
    for (i, c) in claims.iter().enumerate() {
        md.push_str(&format!("## {}. `{}` ({})\n\n", i + 1, c.id, c.section));
        md.push_str(&format!("> \"{}\" ({})\n\n", c.statement, c.section));
        md.push_str(&format!("- **Rule:** {}\n", c.rule));
        md.push_str(&format!("- **Measured:** {}\n", c.measured));
        md.push_str(&format!("- **Verdict:** {}\n\n", c.verdict.label()));
    }
    md.push_str("## Statements not checked\n\nThese need data or runs the project does not have; they carry no verdict.\n\n");
    for (section, statement, why) in NOT_CHECKED {
        md.push_str(&format!("- ({section}) \"{statement}\": {why}.\n"));
    }
    md.push('\n');
    md.push_str("## Appendix: allometric fits q = a m^b\n\n");
    if study.fits.is_empty() {
        md.push_str("No allometry fits in this run.\n");
    } else {
        md.push_str(&format!(
            "Transition regions: (R_T)_U-opt = {}, (R_T)_COT-opt = {}.\n\n",
            study.rt_u.map_or("none".into(), |r| format!(
                "[{}, {}] kg",
                sig(r[0]),
                sig(r[1])
            )),
            study.rt_cot.map_or("none".into(), |r| format!(
                "[{}, {}] kg",
                sig(r[0]),
                sig(r[1])
            ))
        ));
        md.push_str("| optimum | quantity | segment | n | b | b interval | a | R² |\n|---|---|---|---|---|---|---|---|\n");
        for f in &study.fits {
            md.push_str(&format!(
                "| {} | {} | {} | {} | {} | [{}, {}] | {} | {} |\n",
                f.optimum,
                f.quantity,
                f.segment,
                f.n,
                sig(f.exponent),
                sig(f.exponent_lo),
                sig(f.exponent_hi),
                sig(f.prefactor),
                sig(f.r2)
            ));
        }
    }
    md
}
