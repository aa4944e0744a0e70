//! The report's documents: `report.json` (the claims, the verdict counts, the CMA-ES check per
//! mass, what the run covered) and `REPORT.md`, and the `claims` frame.

use super::checks::{sig, Claim, Opt, Study, Verdict};
use crate::pipeline::stage::StageError;
use crate::stages::common::FrameBuilder;
use polars_core::prelude::DataFrame;
use serde_json::{json, Value};
use std::collections::BTreeMap;

/// Statements of the paper this run cannot check, with why: they need data or runs the
/// project does not have. Listed in the report so that its silence on them is explicit; they
/// carry no verdict.
pub const NOT_CHECKED: &[(&str, &str, &str)] = &[
    (
        "§5",
        "the slopes of the predicted [stride length] scaling agree to within ~10%",
        "needs the results of the more sophisticated hydrodynamic model [7]",
    ),
    (
        "ESM 6.1",
        "Some of our results (figure 3 in particular) are somewhat different from the findings of a numerical study of the hydrodynamics of mackerel and lamprey swimming",
        "needs the CFD results of Borazjani & Sotiropoulos (2010)",
    ),
    (
        "ESM 6.1",
        "U-optimal is closer to lamprey",
        "data/ holds no lamprey outline (the mackerel half is the claim `mackerel_cot_optimal`)",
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

/// `cmaes_check` (interface 4): per mass, Π's max U [m/s] and min COT against the best of the
/// independent and the polishing CMA-ES runs (`check`), or, for a run without `check` frames,
/// against the best of all the single-objective runs (`optima`).
pub fn cmaes_check(study: &Study) -> Vec<Value> {
    study
        .masses
        .iter()
        .filter_map(|d| {
            let (pu, cu, pc, cc) = match &d.check {
                Some(c) => {
                    let get = |r: &Option<super::checks::CheckRow>| {
                        r.as_ref().map_or((f64::NAN, f64::NAN), |r| (r.pi, r.best))
                    };
                    let ((pu, cu), (pc, cc)) = (get(&c.u), get(&c.cot));
                    (pu, cu, pc, cc)
                }
                None => {
                    let alt = |name: &str| {
                        d.alternatives
                            .get(name)
                            .filter(|o| o.feasible)
                            .map_or(f64::NAN, |o| o.get(name))
                    };
                    if d.alternatives.is_empty() {
                        return None;
                    }
                    (d.opt_value(Opt::U, "U"), alt("U"), d.opt_value(Opt::Cot, "COT"), alt("COT"))
                }
            };
            Some(json!({"m": d.m, "pi_U_max": pu, "cmaes_U_max": cu, "pi_COT_min": pc, "cmaes_COT_min": cc}))
        })
        .collect()
}

/// `report.json`: the claims, the verdict counts, the CMA-ES check and what the run covered.
pub fn report_json(study: &Study, claims: &[Claim], fingerprint: &str) -> Value {
    json!({
        "paper": "Tokić & Yue 2012, Proc. R. Soc. B 279, 3065-3074",
        "fingerprint": fingerprint,
        "masses": study.masses.iter().map(|d| d.m).collect::<Vec<_>>(),
        "summary": summary(claims),
        "claims": claims,
        "cmaes_check": cmaes_check(study),
        "not_checked": NOT_CHECKED.iter().map(|(section, statement, why)| json!({"section": section, "statement": statement, "why": why})).collect::<Vec<_>>(),
    })
}

/// The `claims` frame: one row per claim.
pub fn claims_frame(claims: &[Claim]) -> Result<DataFrame, StageError> {
    let col = |f: &dyn Fn(&Claim) -> String| claims.iter().map(f).collect::<Vec<_>>();
    FrameBuilder::new()
        .str("id", col(&|c| c.id.to_string()))
        .str("section", col(&|c| c.section.to_string()))
        .str("verdict", col(&|c| c.verdict.label().to_string()))
        .str("rule", col(&|c| c.rule.clone()))
        .str("measured", col(&|c| c.measured.clone()))
        .str(
            "cause",
            col(&|c| {
                c.why_differs
                    .as_ref()
                    .map_or("", |w| w.cause.key())
                    .to_string()
            }),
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

fn rt(r: Option<[f64; 2]>) -> String {
    r.map_or("none".into(), |r| {
        format!("[{}, {}] kg", sig(r[0]), sig(r[1]))
    })
}

/// The heading, the run and the verdict counts.
fn header(study: &Study, claims: &[Claim], fingerprint: &str, md: &mut String) {
    md.push_str("# Reproduction report: Tokić & Yue (2012)\n\n");
    md.push_str(
        "Each claim of the paper (§4, §5, Appendix A, ESM) that the run can speak to, checked \
         against this run's artefacts. Every verdict is computed by the rule stated with its \
         claim (`src/figures/report/checks/`); none is typed by hand. Verdicts: *reproduced*, \
         *partly*, *not reproduced*, *not testable* (the run cannot decide; the reason is given). \
         Under every *partly* and *not reproduced* claim, *why it differs* names the cause: a \
         property of the model as specified, the optimiser's convergence, a difference of mass \
         range or species, or unknown.\n\n",
    );
    let n_front: usize = study.masses.iter().map(|d| d.front.len()).sum();
    let n_runs: usize = study.masses.iter().map(|d| d.sweeps.len()).sum();
    md.push_str(&format!(
        "Run: {} masses from {} to {} kg, {} organisms in the fronts Π(m), {} sweep runs. \
         Fingerprint `{}`.\n\n",
        study.masses.len(),
        study.masses.first().map_or("-".into(), |d| sig(d.m)),
        study.masses.last().map_or("-".into(), |d| sig(d.m)),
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
}

/// `REPORT.md`.
pub fn render_markdown(study: &Study, claims: &[Claim], fingerprint: &str) -> String {
    let mut md = String::new();
    header(study, claims, fingerprint, &mut md);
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
        if let Some(w) = &c.why_differs {
            md.push_str(&format!(
                "**Why it differs — {}.** {}\n\n",
                w.cause.label(),
                w.evidence
            ));
        }
    }
    md.push_str("## Statements not checked\n\nThese need data or runs the project does not have; they carry no verdict.\n\n");
    for (section, statement, why) in NOT_CHECKED {
        md.push_str(&format!("- ({section}) \"{statement}\": {why}.\n"));
    }
    md.push('\n');
    fits_appendix(study, &mut md);
    md
}

/// The appendix table of the allometric fits.
fn fits_appendix(study: &Study, md: &mut String) {
    md.push_str("## Appendix: allometric fits q = a m^b\n\n");
    if study.fits.is_empty() {
        md.push_str("No allometry fits in this run.\n");
        return;
    }
    md.push_str(&format!(
        "Transition regions (Re within {} % below Re_cr): (R_T)_U-opt = {}, (R_T)_COT-opt = {}.\n\n",
        sig(100.0 * study.rt_margin),
        rt(study.rt_u),
        rt(study.rt_cot)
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
