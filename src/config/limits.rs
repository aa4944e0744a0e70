//! The documented maxima of every size a user can set (README, "Limits"): counts that multiply
//! into memory or run time. A value above its maximum is a configuration error naming the field
//! (exit status 2) before anything is allocated or run. The maxima are far above the paper's
//! settings (40 masses, 4 seeds, μ = λ = 500, 500 generations) and keep the worst case bounded on
//! one machine: `masses.b_to: 1000000000` asked for an 8 GiB list, `run --jobs 50000` for 50 000
//! threads.

use super::resolve::ResolvedConfig;
use super::schema::RawConfig;

/// Body masses of a study (`masses.list`, or what the generator gives).
pub const MAX_MASSES: usize = 10_000;
/// Seeds of a study.
pub const MAX_SEEDS: usize = 1_000;
/// Sweep instances (masses × seeds).
pub const MAX_SWEEPS: usize = 100_000;
/// Population of any optimiser (`optimiser.population`, `stages.nsga2.population`,
/// `stages.alternatives.population`, `stages.sensitivity.population`, `optimise --population`).
pub const MAX_POPULATION: usize = 100_000;
/// Generations of any optimiser run.
pub const MAX_GENERATIONS: usize = 1_000_000;
/// Evaluations of the feasible random start of a CMA-ES run (`stages.alternatives.start_attempts`,
/// `stages.sensitivity.start_attempts`).
pub const MAX_START_ATTEMPTS: usize = 10_000_000;
/// Entries of a list of generations or orders.
pub const MAX_LIST: usize = 1_000;
/// Sample points along the body (`stages.similarity.samples`).
pub const MAX_SAMPLES: usize = 100_000;
/// Shapes per mass in Fig. 4.
pub const MAX_SHAPES_PER_MASS: usize = 1_000;
/// Chebyshev order of Fig. S4 (the model's own limit for `model.N`).
pub const MAX_ORDER: usize = 400;
/// Parallel stage instances of a local run (`executor.jobs`, `run --jobs`): one thread each.
pub const MAX_JOBS: usize = 256;
/// Worker threads of `optimise --threads`.
pub const MAX_THREADS: usize = 1_024;
/// Dimension of a test problem (`optimise --dim`).
pub const MAX_DIM: usize = 10_000;
/// Evaluation budget of `optimise --evaluations`.
pub const MAX_EVALUATIONS: usize = 10_000_000_000;
/// Memory an optimiser's state may take (`optimise`: population × dimension² matrices) \[bytes\].
pub const MAX_OPTIMISER_BYTES: u64 = 4 << 30;
/// Slurm array tasks at once (`executor.array_limit`; Slurm's own MaxArraySize is at most
/// 4 000 001).
pub const MAX_ARRAY_LIMIT: usize = 4_000_000;
/// CPUs per Slurm job.
pub const MAX_CPUS_PER_TASK: usize = 10_000;
/// Toy stage rows and steps (engine tests).
pub const MAX_TOY_ROWS: usize = 10_000_000;
/// Toy stage sleep per step \[ms\].
pub const MAX_TOY_SLEEP_MS: u64 = 60_000;

/// A value above its maximum.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Exceeded {
    /// Dotted field path.
    pub path: String,
    /// The value, as text.
    pub value: String,
    /// What the maximum is.
    pub message: String,
}

fn at_most(path: &str, x: usize, max: usize) -> Result<(), Exceeded> {
    if x <= max {
        Ok(())
    } else {
        Err(Exceeded {
            path: path.to_string(),
            value: x.to_string(),
            message: format!("must be at most {max} (README, \"Limits\")"),
        })
    }
}

fn list_at_most(path: &str, len: usize, max: usize) -> Result<(), Exceeded> {
    if len <= max {
        Ok(())
    } else {
        Err(Exceeded {
            path: path.to_string(),
            value: format!("a list of {len} entries"),
            message: format!("may list at most {max} entries (README, \"Limits\")"),
        })
    }
}

/// The number of masses the `masses:` section gives, computed without building the list.
pub fn mass_count(raw: &RawConfig) -> u128 {
    let m = &raw.masses;
    if !m.list.is_empty() {
        return m.list.len() as u128;
    }
    let decades = (i64::from(m.b_to) - i64::from(m.b_from) + 1).max(0) as u128;
    decades * m.log10_a.len() as u128
}

/// Checks on the raw config, before the masses are generated.
pub fn check_raw(raw: &RawConfig) -> Result<(), Exceeded> {
    let n = mass_count(raw);
    if n > MAX_MASSES as u128 {
        let how = if raw.masses.list.is_empty() {
            format!(
                "`log10_a` ({} values) × b = {} ..= {}",
                raw.masses.log10_a.len(),
                raw.masses.b_from,
                raw.masses.b_to
            )
        } else {
            "`list`".to_string()
        };
        return Err(Exceeded {
            path: "masses".into(),
            value: format!("{n} masses"),
            message: format!(
                "{how} give too many masses: at most {MAX_MASSES} (README, \"Limits\")"
            ),
        });
    }
    if let Some(s) = &raw.seeds {
        list_at_most("seeds", s.len(), MAX_SEEDS)?;
    }
    Ok(())
}

/// Checks on the resolved config: every size against its maximum.
pub fn check(c: &ResolvedConfig) -> Result<(), Exceeded> {
    let sweeps = c.masses.len() * c.seeds.len();
    if sweeps > MAX_SWEEPS {
        return Err(Exceeded {
            path: "seeds".into(),
            value: format!("{} masses × {} seeds", c.masses.len(), c.seeds.len()),
            message: format!("give too many sweeps: at most {MAX_SWEEPS} (README, \"Limits\")"),
        });
    }
    let o = &c.optimiser;
    at_most("optimiser.population", o.population, MAX_POPULATION)?;
    at_most("optimiser.generations", o.generations, MAX_GENERATIONS)?;
    let s = &c.stages;
    list_at_most(
        "stages.sweep.sample_generations",
        s.sweep.sample_generations.len(),
        MAX_LIST,
    )?;
    for (i, &g) in s.sweep.sample_generations.iter().enumerate() {
        at_most(
            &format!("stages.sweep.sample_generations[{i}]"),
            g,
            MAX_GENERATIONS,
        )?;
    }
    let a = &s.alternatives;
    at_most(
        "stages.alternatives.population",
        a.population,
        MAX_POPULATION,
    )?;
    at_most(
        "stages.alternatives.generations",
        a.generations,
        MAX_GENERATIONS,
    )?;
    at_most(
        "stages.alternatives.start_attempts",
        a.start_attempts,
        MAX_START_ATTEMPTS,
    )?;
    at_most("stages.alternatives.budget", a.budget, MAX_EVALUATIONS)?;
    list_at_most(
        "stages.alternatives.objectives",
        a.objectives.len(),
        MAX_LIST,
    )?;
    list_at_most("stages.nsga2.masses", s.nsga2.masses.len(), MAX_MASSES)?;
    at_most(
        "stages.nsga2.population",
        s.nsga2.population,
        MAX_POPULATION,
    )?;
    at_most(
        "stages.nsga2.generations",
        s.nsga2.generations,
        MAX_GENERATIONS,
    )?;
    let v = &s.sensitivity;
    list_at_most("stages.sensitivity.masses", v.masses.len(), MAX_MASSES)?;
    at_most(
        "stages.sensitivity.population",
        v.population,
        MAX_POPULATION,
    )?;
    at_most(
        "stages.sensitivity.generations",
        v.generations,
        MAX_GENERATIONS,
    )?;
    at_most(
        "stages.sensitivity.start_attempts",
        v.start_attempts,
        MAX_START_ATTEMPTS,
    )?;
    at_most(
        "stages.similarity.samples",
        s.similarity.samples,
        MAX_SAMPLES,
    )?;
    list_at_most(
        "stages.similarity.species",
        s.similarity.species.len(),
        MAX_LIST,
    )?;
    let f = &c.figures;
    list_at_most("figures.fig3.masses", f.fig3.masses.len(), MAX_LIST)?;
    list_at_most("figures.fig4.masses", f.fig4.masses.len(), MAX_LIST)?;
    at_most(
        "figures.fig4.shapes_per_mass",
        f.fig4.shapes_per_mass,
        MAX_SHAPES_PER_MASS,
    )?;
    list_at_most("figures.fig5.species", f.fig5.species.len(), MAX_LIST)?;
    list_at_most("figures.figs4.orders", f.figs4.orders.len(), MAX_LIST)?;
    for (i, &n) in f.figs4.orders.iter().enumerate() {
        at_most(&format!("figures.figs4.orders[{i}]"), n, MAX_ORDER)?;
    }
    let e = &c.executor;
    at_most("executor.jobs", e.jobs, MAX_JOBS)?;
    at_most("executor.array_limit", e.array_limit, MAX_ARRAY_LIMIT)?;
    at_most("executor.cpus_per_task", e.cpus_per_task, MAX_CPUS_PER_TASK)?;
    let t = &c.toy;
    at_most("toy.rows", t.rows, MAX_TOY_ROWS)?;
    at_most("toy.steps", t.steps, MAX_TOY_ROWS)?;
    if t.sleep_ms > MAX_TOY_SLEEP_MS {
        return Err(Exceeded {
            path: "toy.sleep_ms".into(),
            value: t.sleep_ms.to_string(),
            message: format!("must be at most {MAX_TOY_SLEEP_MS} (README, \"Limits\")"),
        });
    }
    list_at_most("toy.fail_masses", t.fail_masses.len(), MAX_MASSES)?;
    list_at_most("toy.panic_masses", t.panic_masses.len(), MAX_MASSES)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mass_count_is_computed_without_the_list() {
        let mut raw = RawConfig::default();
        assert_eq!(mass_count(&raw), 40);
        raw.masses.b_to = i32::MAX;
        raw.masses.b_from = i32::MIN;
        assert_eq!(mass_count(&raw), 4 * (1u128 << 32));
        let e = check_raw(&raw).unwrap_err();
        assert_eq!(e.path, "masses");
        raw.masses.b_from = 5;
        raw.masses.b_to = 1;
        assert_eq!(mass_count(&raw), 0);
    }
}
