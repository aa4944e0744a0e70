//! Reading the report's inputs into a [`Study`]: every artefact the checks need, each read
//! tolerantly where a newer stage adds it (a frame or column missing from an older run leaves
//! its field empty, and the checks that need it say *not testable* or fall back, as their rules
//! state).

use super::checks::{
    CheckRow, CmaesCheck, DataPoint, EmpiricalFit, Fit, MassData, Match, MotionConvergence,
    Nsga2Comparison, Opt, Organism, OutlineData, SensitivityRun, Spread, Study, SweepRun,
    QUANTITIES,
};
use crate::config::schema::Bounds;
use crate::model::{muscle, Model, ModelConstants, VARIABLE_NAMES};
use crate::pipeline::frame::try_f64s;
use crate::pipeline::stage::{Artefacts, Inputs, StageError};
use crate::stages::common::{bools, fail, strs, swimmer_bounds, LOG10_RE};
use crate::stages::ids::input_mass;
use polars_core::prelude::DataFrame;
use std::collections::BTreeMap;

/// What the report reads besides its inputs: the run's settings and the data files.
pub struct Env<'a> {
    pub bounds: Bounds,
    pub constants: ModelConstants,
    pub rt_margin: f64,
    /// Outline files (stem, bytes) and the empirical data files (path, bytes).
    pub outlines: Vec<(&'a str, &'a [u8])>,
    pub data: Vec<(&'a str, &'a [u8])>,
    /// Sample points of the outlines (and of S).
    pub samples: usize,
}

/// A float column that must exist.
fn f64s(df: &DataFrame, col: &str) -> Result<Vec<f64>, StageError> {
    try_f64s(df, col).ok_or_else(|| fail(format!("no column `{col}`")))
}

fn u64s(df: &DataFrame, col: &str) -> Result<Vec<u64>, StageError> {
    Ok(f64s(df, col)?.into_iter().map(|v| v as u64).collect())
}

/// The organisms of a population-like frame (front, CMA-ES optima, seed optima); a quantity
/// the frame lacks is NaN.
pub fn organisms(df: &DataFrame) -> Result<Vec<Organism>, StageError> {
    let vars: Vec<Vec<f64>> = VARIABLE_NAMES
        .iter()
        .map(|n| f64s(df, n))
        .collect::<Result<_, _>>()?;
    let qs: Vec<Vec<f64>> = QUANTITIES
        .iter()
        .map(|n| try_f64s(df, n).unwrap_or_else(|| vec![f64::NAN; df.height()]))
        .collect();
    let feasible = bools(df, "feasible")?;
    Ok((0..df.height())
        .map(|i| Organism {
            xi: std::array::from_fn(|k| vars[k][i]),
            q: QUANTITIES
                .iter()
                .zip(&qs)
                .map(|(n, v)| (n.to_string(), v[i]))
                .collect(),
            feasible: feasible[i],
            lateral: Vec::new(),
        })
        .collect())
}

/// (generation, value) pairs of a logged column (empty when the log lacks it).
fn logged(log: &DataFrame, col: &str) -> Result<Vec<(u64, f64)>, StageError> {
    let Some(v) = try_f64s(log, col) else {
        return Ok(Vec::new());
    };
    Ok(u64s(log, "generation")?.into_iter().zip(v).collect())
}

/// A sweep instance's final population, logs and population samples.
fn sweep_run(a: &Artefacts) -> Result<SweepRun, StageError> {
    let pop = a.frame("population")?;
    let mut cols = vec![f64s(pop, LOG10_RE)?];
    for n in VARIABLE_NAMES.iter().skip(1) {
        cols.push(f64s(pop, n)?);
    }
    let feasible = bools(pop, "feasible")?;
    let log = a.frame("generations")?;
    let mut samples: BTreeMap<u64, (usize, usize)> = BTreeMap::new();
    if let Some(s) = a.frames.get("samples") {
        for (g, f) in u64s(s, "generation")?
            .into_iter()
            .zip(bools(s, "feasible")?)
        {
            let e = samples.entry(g).or_default();
            e.0 += 1;
            e.1 += usize::from(f);
        }
    }
    let hypervolume = logged(log, "hypervolume")?;
    Ok(SweepRun {
        seed: a.spec.seed.unwrap_or(0),
        feasible_coordinates: (0..pop.height())
            .filter(|&i| feasible[i])
            .map(|i| std::array::from_fn(|k| cols[k][i]))
            .collect(),
        population: pop.height(),
        generations: hypervolume.last().map_or(0, |x| x.0),
        hypervolume,
        u_max: logged(log, "u_max")?,
        cot_min: logged(log, "cot_min")?,
        samples: samples.into_iter().map(|(g, (n, f))| (g, n, f)).collect(),
    })
}

/// The per-mass record of `m` (keyed by its bits: the inputs carry the config's exact masses).
fn slot(map: &mut BTreeMap<u64, MassData>, m: f64) -> &mut MassData {
    map.entry(m.to_bits()).or_insert_with(|| MassData {
        m,
        ..Default::default()
    })
}

/// Π(m), its optima, the seeds' own optima and the seed spread of `front[m]`.
fn load_front(a: &Artefacts, d: &mut MassData) -> Result<(), StageError> {
    let df = a.frame("front")?;
    d.front = organisms(df)?;
    d.u_opt = bools(df, "u_opt")?.iter().position(|&b| b);
    d.cot_opt = bools(df, "cot_opt")?.iter().position(|&b| b);
    if let Some(so) = a.frames.get("seed_optima") {
        let (seed, opt) = (u64s(so, "seed")?, strs(so, "optimum")?);
        for ((s, o), org) in seed.into_iter().zip(opt).zip(organisms(so)?) {
            let o = if o == "U" { Opt::U } else { Opt::Cot };
            d.seed_optima.push((s, o, org));
        }
    }
    if let Some(sp) = a
        .json
        .get("summary")
        .and_then(|s| s.get("seed_spread"))
        .and_then(|s| s.as_object())
    {
        // An entry without `n_seeds` is left out: like one with fewer than two seeds, it
        // gives no spread.
        for (k, v) in sp {
            if let Some(s) = Spread::from_json(v) {
                d.seed_spread.insert(k.clone(), s);
            }
        }
    }
    Ok(())
}

/// The `check` frame of `alternatives[m]` (interface 1), when present.
fn load_check(df: &DataFrame) -> Result<CmaesCheck, StageError> {
    let q = strs(df, "quantity")?;
    let num = |c: &str| f64s(df, c);
    let (pi, ind, pol, best) = (
        num("pi")?,
        num("independent")?,
        num("polish")?,
        num("best")?,
    );
    let (gi, gp, gb) = (
        num("gain_independent")?,
        num("gain_polish")?,
        num("gain_best")?,
    );
    let (ei, ep) = (
        u64s(df, "independent_evaluations")?,
        u64s(df, "polish_evaluations")?,
    );
    let (fi, fp) = (
        bools(df, "independent_feasible")?,
        bools(df, "polish_feasible")?,
    );
    let row = |i: usize| CheckRow {
        pi: pi[i],
        independent: ind[i],
        polish: pol[i],
        best: best[i],
        gain_independent: gi[i],
        gain_polish: gp[i],
        gain_best: gb[i],
        independent_evaluations: ei[i],
        polish_evaluations: ep[i],
        independent_feasible: fi[i],
        polish_feasible: fp[i],
    };
    let at = |name: &str| q.iter().position(|x| x == name).map(row);
    Ok(CmaesCheck {
        u: at("U"),
        cot: at("COT"),
    })
}

/// The actual lateral motion |H(x)|/L of both optima of every mass (the model's fields).
fn lateral_motion(masses: &mut [MassData], constants: &ModelConstants) -> Result<(), StageError> {
    use rayon::prelude::*;
    let model = Model::new(constants.clone()).map_err(fail)?;
    masses.par_iter_mut().for_each(|d| {
        let m = d.m;
        for i in [d.u_opt, d.cot_opt].into_iter().flatten() {
            let o = &mut d.front[i];
            if let Ok((_, f)) = model.evaluate_with_fields(m, &o.xi) {
                o.lateral = f.x_over_l.into_iter().zip(f.h_over_l).collect();
            }
        }
    });
    Ok(())
}

/// Read every input into a [`Study`].
pub fn load(inputs: &Inputs, env: &Env) -> Result<Study, StageError> {
    let mut per_mass: BTreeMap<u64, MassData> = BTreeMap::new();
    for a in inputs.of_kind("front") {
        load_front(a, slot(&mut per_mass, input_mass(a)?))?;
    }
    for a in inputs.of_kind("alternatives") {
        let d = slot(&mut per_mass, input_mass(a)?);
        let df = a.frame("optima")?;
        d.alternatives = strs(df, "objective")?
            .into_iter()
            .zip(organisms(df)?)
            .collect();
        d.check = a.frames.get("check").map(load_check).transpose()?;
    }
    for a in inputs.of_kind("sweep") {
        slot(&mut per_mass, input_mass(a)?)
            .sweeps
            .push(sweep_run(a)?);
    }
    let mut masses: Vec<MassData> = per_mass.into_values().collect();
    masses.sort_by(|a, b| a.m.total_cmp(&b.m));
    lateral_motion(&mut masses, &env.constants)?;
    let b = swimmer_bounds(&env.bounds);
    let mut study = Study {
        masses,
        bounds: std::array::from_fn(|k| [b.lower[k], b.upper[k]]),
        eta_local_bound: muscle::maximum_local_efficiency(env.constants.hill_g).0,
        d0_fraction: env.constants.d0_fraction,
        d0_decay: env.constants.d0_decay,
        re_cr: env.constants.re_cr,
        rt_margin: env.rt_margin,
        ..Default::default()
    };
    if let Some(a) = inputs.of_kind("allometry").next() {
        load_allometry(a, &mut study)?;
    }
    if let Some(a) = inputs.of_kind("similarity").next() {
        load_matches(a.frame("matches")?, &mut study)?;
    }
    for a in inputs.of_kind("nsga2") {
        if let Some(c) = load_nsga2(a)? {
            study.nsga2.push(c);
        }
    }
    study.nsga2.sort_by(|a, b| a.m.total_cmp(&b.m));
    for a in inputs.of_kind("sensitivity") {
        load_sensitivity(a, &mut study)?;
    }
    study.outlines = load_outlines(env)?;
    study.data = load_data(env)?;
    study.motion_convergence = motion_convergence(&env.constants)?;
    Ok(study)
}

/// The allometry's transition regions, fits and empirical comparison.
fn load_allometry(a: &Artefacts, study: &mut Study) -> Result<(), StageError> {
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
    let num = |c: &str| f64s(f, c);
    let (e, elo, ehi, pre, r2) = (
        num("exponent")?,
        num("exponent_lo")?,
        num("exponent_hi")?,
        num("prefactor")?,
        num("r2")?,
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
    let num = |c: &str| f64s(em, c);
    let (le, e, elo, ehi, r) = (
        num("law_exponent")?,
        num("exponent")?,
        num("exponent_lo")?,
        num("exponent_hi")?,
        num("mean_log10_ratio")?,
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
    Ok(())
}

/// The similarity stage's best matches.
fn load_matches(df: &DataFrame, study: &mut Study) -> Result<(), StageError> {
    let (outline, species) = (strs(df, "outline")?, strs(df, "species")?);
    let (s, m, row) = (f64s(df, "S")?, f64s(df, "m")?, u64s(df, "front_row")?);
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
    Ok(())
}

/// One NSGA-II comparison; an older run without the `nsga2_equal` row (whose NSGA-II stopped at
/// MO-CMA-ES's evaluations) uses its `nsga2` row for both.
fn load_nsga2(a: &Artefacts) -> Result<Option<Nsga2Comparison>, StageError> {
    let df = a.frame("comparison")?;
    let alg = strs(df, "algorithm")?;
    let (ev, hv) = (u64s(df, "evaluations")?, f64s(df, "hypervolume")?);
    let at = |name: &str| alg.iter().position(|a| a == name);
    let (Some(i), Some(j)) = (at("mo-cma-es"), at("nsga2")) else {
        return Ok(None);
    };
    let k = at("nsga2_equal").unwrap_or(j);
    let ends = match (try_f64s(df, "u_max"), try_f64s(df, "cot_min")) {
        (Some(u), Some(c)) => (u[j], c[j]),
        _ => {
            let f = a.frame("front")?;
            let (u, c) = (f64s(f, "U")?, f64s(f, "COT")?);
            (
                u.iter().copied().fold(f64::NAN, f64::max),
                c.iter().copied().fold(f64::NAN, f64::min),
            )
        }
    };
    let setting = |k: &str| {
        a.spec
            .params
            .get("stages.nsga2")
            .and_then(|s| s.get(k))
            .and_then(|v| v.as_u64())
            .unwrap_or(0)
    };
    Ok(Some(Nsga2Comparison {
        m: input_mass(a)?,
        mocmaes_evaluations: ev[i],
        mocmaes_hypervolume: hv[i],
        nsga2_evaluations: ev[j],
        nsga2_hypervolume: hv[j],
        equal_evaluations: ev[k],
        equal_hypervolume: hv[k],
        population: setting("population"),
        generations: setting("generations"),
        nsga2_u_max: ends.0,
        nsga2_cot_min: ends.1,
    }))
}

/// The sensitivity runs of one mass.
fn load_sensitivity(a: &Artefacts, study: &mut Study) -> Result<(), StageError> {
    let m = input_mass(a)?;
    let df = a.frame("runs")?;
    let (subset, vars, obj) = (
        strs(df, "subset")?,
        strs(df, "variables")?,
        strs(df, "objective")?,
    );
    let (pi, value, short, shift) = (
        f64s(df, "pi")?,
        f64s(df, "value")?,
        f64s(df, "shortfall")?,
        f64s(df, "variable_shift")?,
    );
    let feasible = bools(df, "feasible")?;
    for i in 0..df.height() {
        study.sensitivity.push(SensitivityRun {
            m,
            subset: subset[i].clone(),
            variables: vars[i].clone(),
            objective: obj[i].clone(),
            pi: pi[i],
            value: value[i],
            shortfall: short[i],
            feasible: feasible[i],
            variable_shift: shift[i],
        });
    }
    Ok(())
}

/// The outlines, sampled at `env.samples + 1` points.
fn load_outlines(env: &Env) -> Result<Vec<OutlineData>, StageError> {
    use crate::stages::outlines::{outline_path, parse_outline};
    let n = env.samples.max(2);
    env.outlines
        .iter()
        .map(|&(stem, bytes)| {
            let o = parse_outline(&outline_path(stem), stem, bytes).map_err(fail)?;
            Ok(OutlineData {
                stem: stem.to_string(),
                fish: stem.starts_with("krm_"),
                height: (0..=n).map(|k| o.height_at(k as f64 / n as f64)).collect(),
                length_m: o.length_m,
                species: o.species,
            })
        })
        .collect()
}

/// The measured tail-beat periods and relative speeds of data/ (the figures' overlay loader).
fn load_data(env: &Env) -> Result<Vec<DataPoint>, StageError> {
    use crate::figures::empirical::{
        parse_catshark, parse_literature, Group, CATSHARK, LITERATURE,
    };
    let mut out = Vec::new();
    for &(path, bytes) in &env.data {
        let points = match path {
            p if p == CATSHARK => parse_catshark(path, bytes),
            p if p == LITERATURE => parse_literature(path, bytes),
            _ => continue,
        }
        .map_err(fail)?;
        out.extend(
            points
                .into_iter()
                .filter(|p| p.quantity == "T" || p.quantity == "U_over_L")
                .map(|p| DataPoint {
                    set: p.species,
                    fish: p.group == Group::Fish,
                    m: p.m,
                    quantity: p.quantity.to_string(),
                    value: p.value,
                    source: p.source,
                }),
        );
    }
    Ok(out)
}

/// ESM Fig. S4's series with the run's motion constants (`figures::figs4`).
fn motion_convergence(c: &ModelConstants) -> Result<Option<MotionConvergence>, StageError> {
    use crate::figures::figs4::{s4_data, S4Params};
    let p = S4Params {
        wavelength: c.lambda_b_over_l,
        alpha: c.alpha,
        constants: c.correction_constants,
        ..S4Params::default()
    };
    let d = s4_data(&p).map_err(fail)?;
    Ok(Some(MotionConvergence {
        orders: d.orders,
        delta: d.delta.to_vec(),
    }))
}

#[cfg(test)]
mod tests;
