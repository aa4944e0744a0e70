//! The convergence study (ESM 1.3.1: "convergence tests have been done for several different
//! masses m, with respect to population size n_pop and number of generations n_gen"), issue 21
//! point 5. Off in the paper's `pipeline:`; the `convergence` profile runs it.
//!
//! * `convergence_run[m,pop,gen,seed]`: one MO-CMA-ES run for each mass of
//!   `stages.convergence.masses`, each `[n_pop, n_gen]` of `settings` and each of `seeds`. It
//!   *is* the sweep ([`super::sweep::Sweep`]'s computation, the same random stream
//!   `derived_seed("sweep", seed, m.to_bits())`) with `optimiser.population` = n_pop and
//!   `optimiser.generations` = n_gen and no population samples; every other optimiser setting
//!   is `optimiser:`'s. So at the paper's setting it reproduces the study's own `sweep[m,seed]`
//!   bit for bit. Artefacts: the sweep's `population` and `generations`.
//! * `convergence`: per mass, setting and seed count k of `seed_counts`, the front of the first
//!   k seeds' runs merged (the rules of `merge` and `front`: `stages.merge.dedupe`,
//!   `stages.front.feasibility_tolerance`), its U-optimal U, COT-optimal COT, size and
//!   hypervolume in minimised (−Ũ, COT~) against **one reference point per mass** (`fixed` →
//!   the point; `nadir_margin` → the nadir of every front of the mass, all settings and seed
//!   counts, plus `margin` times their joint extent), and the relative gap of the paper's
//!   setting (`paper_setting`) to the largest one run (most evaluations per run, then the
//!   larger population; the most seeds). Schemas: docs/stages.md.

use super::common::{f64s, fail, FrameBuilder};
use super::front::{pareto_front, reference_point};
use super::merge::merge_frames;
use crate::config::schema::{ConvergenceStage, Optimiser, ReferencePoint, SweepStage};
use crate::config::{mass_label, ResolvedConfig};
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use polars_core::prelude::DataFrame;
use serde_json::{json, Value};
use std::collections::BTreeMap;

/// `convergence_run[m=…,pop=…,gen=…,seed=…]` id.
pub fn run_id(m: f64, pop: usize, gen: usize, seed: u64) -> String {
    InstanceSpec::new("convergence_run", &run_keys(m, pop, gen, seed)).id
}

fn run_keys(m: f64, pop: usize, gen: usize, seed: u64) -> [(&'static str, String); 4] {
    [
        ("m", mass_label(m)),
        ("pop", pop.to_string()),
        ("gen", gen.to_string()),
        ("seed", seed.to_string()),
    ]
}

/// The convergence study's MO-CMA-ES runs.
pub struct ConvergenceRun;

impl Stage<ResolvedConfig> for ConvergenceRun {
    crate::stage_kind!("convergence_run");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let c = &cfg.stages.convergence;
        let mut sweep: SweepStage = cfg.stages.sweep.clone();
        sweep.sample_generations.clear();
        let mut v = Vec::new();
        for &m in &c.masses {
            for &[pop, gen] in &c.settings {
                let mut opt: Optimiser = cfg.optimiser.clone();
                opt.population = pop;
                opt.generations = gen;
                for &seed in &c.seeds {
                    v.push(
                        InstanceSpec::new("convergence_run", &run_keys(m, pop, gen, seed))
                            .value("m", m)
                            .param(cfg, "model")
                            .param(cfg, "bounds")
                            .value("optimiser", &opt)
                            .value("stages.sweep", &sweep)
                            .seed(seed),
                    );
                }
            }
        }
        v
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let mut out = super::sweep::Sweep.run(ctx, inputs)?;
        out.frames
            .retain(|k, _| k == "population" || k == "generations");
        Ok(out)
    }
}

/// One (mass, setting, seed count) of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub m: f64,
    pub population: usize,
    pub generations: usize,
    pub seeds: usize,
    /// Evaluations of the k runs together (their feasible starts included).
    pub evaluations: u64,
    /// U of the front's U-optimal organism \[m/s\] (NaN for an empty front).
    pub u_max: f64,
    /// COT of its COT-optimal organism (NaN for an empty front).
    pub cot_min: f64,
    /// Hypervolume against the mass's common reference point (0 for an empty front).
    pub hypervolume: f64,
    pub front_size: usize,
}

impl Point {
    fn to_json(&self) -> Value {
        let num = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
        json!({
            "population": self.population,
            "generations": self.generations,
            "seeds": self.seeds,
            "evaluations": self.evaluations,
            "U_max": num(self.u_max),
            "COT_min": num(self.cot_min),
            "hypervolume": num(self.hypervolume),
            "front_size": self.front_size,
        })
    }
}

/// The largest setting: most evaluations per run (n_pop n_gen), then the larger n_pop; with the
/// largest seed count.
pub fn largest_setting(c: &ConvergenceStage) -> Option<[usize; 3]> {
    let &[pop, gen] = c.settings.iter().max_by_key(|&&[p, g]| (p * g, p))?;
    Some([pop, gen, *c.seed_counts.iter().max()?])
}

/// The relative gap of the paper's setting `p` to the largest `l`, positive when the paper's is
/// worse: (U_l − U_p)/U_l, (COT_p − COT_l)/COT_l, (HV_l − HV_p)/HV_l.
pub fn gap(p: &Point, l: &Point) -> [f64; 3] {
    [
        (l.u_max - p.u_max) / l.u_max,
        (p.cot_min - l.cot_min) / l.cot_min,
        (l.hypervolume - p.hypervolume) / l.hypervolume,
    ]
}

/// A run's final population and evaluations.
struct Run<'a> {
    population: &'a DataFrame,
    evaluations: u64,
}

fn read_run(a: &crate::pipeline::stage::Artefacts) -> Result<Run<'_>, StageError> {
    let g = a.frame("generations")?;
    let evaluations = g
        .column("evaluations")?
        .u64()?
        .into_no_null_iter()
        .last()
        .unwrap_or(0);
    Ok(Run {
        population: a.frame("population")?,
        evaluations,
    })
}

/// The study's points of one mass from its runs, keyed by (n_pop, n_gen, seed).
pub fn mass_points(
    m: f64,
    c: &ConvergenceStage,
    runs: &BTreeMap<(usize, usize, u64), (&DataFrame, u64)>,
    dedupe: bool,
    tol: f64,
    reference: &ReferencePoint,
) -> Result<(Vec<Point>, [f64; 2]), StageError> {
    let mut fronts = Vec::new();
    for &[pop, gen] in &c.settings {
        for &k in &c.seed_counts {
            let mut frames = Vec::new();
            let mut evaluations = 0;
            for &seed in &c.seeds[..k] {
                let (df, e) = runs.get(&(pop, gen, seed)).ok_or_else(|| {
                    fail(format!("convergence: no run {}", run_id(m, pop, gen, seed)))
                })?;
                frames.push(*df);
                evaluations += e;
            }
            let merged = merge_frames(&frames, dedupe)?;
            let (front, summary) = pareto_front(&merged, tol, reference)?;
            fronts.push(((pop, gen, k, evaluations), front, summary));
        }
    }
    let mut all: Vec<[f64; 2]> = Vec::new();
    for (_, f, _) in &fronts {
        let (u, c) = (f64s(f, "U_norm")?, f64s(f, "COT_norm")?);
        all.extend(u.iter().zip(&c).map(|(&u, &c)| [-u, c]));
    }
    let r = if all.is_empty() {
        [f64::NAN; 2]
    } else {
        reference_point(&all, reference)
    };
    let mut points = Vec::new();
    for ((population, generations, seeds, evaluations), f, summary) in fronts {
        let (u, c) = (f64s(&f, "U_norm")?, f64s(&f, "COT_norm")?);
        let pts: Vec<[f64; 2]> = u.iter().zip(&c).map(|(&u, &c)| [-u, c]).collect();
        let hv = if pts.is_empty() {
            0.0
        } else {
            crate::optim::pareto::hypervolume_2d(&pts, r)
        };
        let extreme = |k: &str, q: &str| summary[k][q].as_f64().unwrap_or(f64::NAN);
        points.push(Point {
            m,
            population,
            generations,
            seeds,
            evaluations,
            u_max: extreme("u_opt", "U"),
            cot_min: extreme("cot_opt", "COT"),
            hypervolume: hv,
            front_size: f.height(),
        });
    }
    Ok((points, r))
}

/// The convergence study's summary stage.
pub struct Convergence;

impl Stage<ResolvedConfig> for Convergence {
    crate::stage_kind!("convergence");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let c = &cfg.stages.convergence;
        let mut s = InstanceSpec::new("convergence", &[])
            .param(cfg, "stages.convergence")
            .param(cfg, "stages.merge.dedupe")
            .param(cfg, "stages.front.feasibility_tolerance")
            .param(cfg, "optimiser.reference_point");
        for &m in &c.masses {
            for &[pop, gen] in &c.settings {
                for &seed in &c.seeds {
                    s = s.input(run_id(m, pop, gen, seed));
                }
            }
        }
        vec![s]
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let c: ConvergenceStage = ctx.param("stages.convergence")?;
        let dedupe: bool = ctx.param("stages.merge.dedupe")?;
        let tol: f64 = ctx.param("stages.front.feasibility_tolerance")?;
        let reference: ReferencePoint = ctx.param("optimiser.reference_point")?;
        let mut loaded = Vec::new();
        for &m in &c.masses {
            for &[pop, gen] in &c.settings {
                for &seed in &c.seeds {
                    let r = read_run(inputs.get(&run_id(m, pop, gen, seed))?)?;
                    loaded.push((mass_label(m), pop, gen, seed, r));
                }
            }
        }
        let paper = c.paper_setting;
        let largest = largest_setting(&c).ok_or_else(|| fail("convergence: no setting"))?;
        let mut rows: Vec<Point> = Vec::new();
        let mut masses = Vec::new();
        for &m in &c.masses {
            let runs: BTreeMap<(usize, usize, u64), (&DataFrame, u64)> = loaded
                .iter()
                .filter(|l| l.0 == mass_label(m))
                .map(|(_, p, g, s, r)| ((*p, *g, *s), (r.population, r.evaluations)))
                .collect();
            let (points, r) = mass_points(m, &c, &runs, dedupe, tol, &reference)?;
            let find = |[p, g, k]: [usize; 3]| {
                points
                    .iter()
                    .find(|x| (x.population, x.generations, x.seeds) == (p, g, k))
            };
            let (pp, lp) = (find(paper), find(largest));
            let num = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
            let gap_json = match (pp, lp) {
                (Some(p), Some(l)) => {
                    let g = gap(p, l);
                    json!({"U_max": num(g[0]), "COT_min": num(g[1]), "hypervolume": num(g[2])})
                }
                _ => Value::Null,
            };
            masses.push(json!({
                "m": m,
                "reference": [num(r[0]), num(r[1])],
                "settings": points.iter().map(Point::to_json).collect::<Vec<_>>(),
                "paper": pp.map(Point::to_json),
                "largest": lp.map(Point::to_json),
                "gap": gap_json,
            }));
            rows.extend(points);
        }
        let setting =
            |[p, g, k]: [usize; 3]| json!({"population": p, "generations": g, "seeds": k});
        let summary = json!({
            "objectives": ["-U_norm", "COT_norm"],
            "paper_setting": setting(paper),
            "largest_setting": setting(largest),
            "gap_sign": "positive = the paper setting is worse than the largest: (U_l - U_p)/U_l, (COT_p - COT_l)/COT_l, (HV_l - HV_p)/HV_l",
            "masses": masses,
        });
        let is =
            |x: &Point, [p, g, k]: [usize; 3]| (x.population, x.generations, x.seeds) == (p, g, k);
        let frame = FrameBuilder::new()
            .column_of("m", &rows, |x| x.m)
            .column_of("population", &rows, |x| x.population as u64)
            .column_of("generations", &rows, |x| x.generations as u64)
            .column_of("seeds", &rows, |x| x.seeds as u64)
            .column_of("evaluations", &rows, |x| x.evaluations)
            .column_of("U_max", &rows, |x| x.u_max)
            .column_of("COT_min", &rows, |x| x.cot_min)
            .column_of("hypervolume", &rows, |x| x.hypervolume)
            .column_of("front_size", &rows, |x| x.front_size as u64)
            .column_of("paper", &rows, |x| is(x, paper))
            .column_of("largest", &rows, |x| is(x, largest))
            .build()?;
        Ok(Outputs::default()
            .frame("settings", frame)
            .json("summary", summary))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(pop: usize, gen: usize, k: usize, u: f64, cot: f64, hv: f64) -> Point {
        Point {
            m: 1.0,
            population: pop,
            generations: gen,
            seeds: k,
            evaluations: (pop * gen * k) as u64,
            u_max: u,
            cot_min: cot,
            hypervolume: hv,
            front_size: 1,
        }
    }

    #[test]
    fn the_largest_setting_has_the_most_evaluations_per_run_and_seeds() {
        let c = ConvergenceStage::default();
        assert_eq!(largest_setting(&c), Some([1000, 1000, 8]));
        let c = ConvergenceStage {
            settings: vec![[100, 400], [400, 100], [50, 50]],
            seed_counts: vec![2, 1],
            ..ConvergenceStage::default()
        };
        assert_eq!(
            largest_setting(&c),
            Some([400, 100, 2]),
            "ties: larger n_pop"
        );
    }

    #[test]
    fn the_gap_is_positive_when_the_paper_setting_falls_short() {
        let p = point(500, 500, 4, 0.9, 1.1, 0.8);
        let l = point(1000, 1000, 8, 1.0, 1.0, 1.0);
        let g = gap(&p, &l);
        for (x, want) in g.iter().zip([0.1, 0.1, 0.2]) {
            assert!((x - want).abs() < 1e-12, "{g:?}");
        }
        assert_eq!(gap(&l, &l), [0.0; 3]);
    }
}
