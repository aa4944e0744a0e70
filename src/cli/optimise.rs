//! `swimopt optimise`: run one optimiser on one problem and write the final non-dominated set
//! (or, for CMA-ES, the best point) as CSV. Thin: argument checks, problem construction,
//! progress display and file output; the optimisation is `swimopt::optim::driver::run`.
//!
//! Exit codes: 0 ok, 1 the run itself failed (e.g. no feasible start), 2 bad arguments.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::exit::{Outcome, Usage};
use anyhow::{bail, Context};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;
use swimopt::config::limits::{
    MAX_DIM, MAX_EVALUATIONS, MAX_OPTIMISER_BYTES, MAX_POPULATION, MAX_THREADS,
};
use swimopt::model::{Model, FLAG_NAMES, OUTPUT_NAMES, VARIABLE_NAMES};
use swimopt::optim::cmaes::{CmaEs, CmaEsParams};
use swimopt::optim::constraints::Member;
use swimopt::optim::driver::{self, Budget, Control, GenerationRecord, Optimiser};
use swimopt::optim::mocmaes::{MoCmaEs, MoCmaEsParams};
use swimopt::optim::nsga2::{Nsga2, Nsga2Params};
use swimopt::optim::problems::{TestFunction, TestProblem};
use swimopt::optim::Problem;
use swimopt::swimmer_problem::{SwimmerObjective, SwimmerProblem};

/// Which optimiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Algorithm {
    /// MO-CMA-ES (Igel, Hansen & Roth 2007), the paper's optimiser.
    #[value(name = "mo-cma-es")]
    MoCmaEs,
    /// NSGA-II (Deb et al. 2002).
    #[value(name = "nsga2")]
    Nsga2,
    /// CMA-ES (Hansen), single-objective problems only.
    #[value(name = "cma-es")]
    CmaEs,
}

#[derive(Args, Debug, Clone)]
pub struct OptimiseArgs {
    /// Problem: zdt1, zdt2, zdt3, zdt6, dtlz2 (2 objectives), sphere, ellipsoid, rosenbrock
    /// (1 objective), or swimmer (with --mass).
    #[arg(long)]
    pub problem: String,
    /// Optimiser.
    #[arg(long, value_enum, default_value = "mo-cma-es")]
    pub algorithm: Algorithm,
    /// Population size (μ = λ for MO-CMA-ES, N for NSGA-II, λ for CMA-ES).
    #[arg(long, default_value_t = 100)]
    pub population: usize,
    /// Evaluation budget (the feasible start always completes).
    #[arg(long, default_value_t = 25_000)]
    pub evaluations: usize,
    /// Seed of the ChaCha12 generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output CSV: header f1,f2 (or f1), then x1..xn.
    #[arg(long)]
    pub output: PathBuf,
    /// Dimension of a test problem (default: the problem's standard one).
    #[arg(long)]
    pub dim: Option<usize>,
    /// Worker threads for the evaluations (default: rayon's choice). The result does not depend
    /// on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Body mass m (kg) of the swimmer problem.
    #[arg(long, allow_negative_numbers = true)]
    pub mass: Option<f64>,
    /// Optional per-generation log (CSV: generation, evaluations, hypervolume, front size, σ).
    #[arg(long)]
    pub log: Option<PathBuf>,
}

/// Builds the named problem. The swimmer is plugged in here by the model work: return its
/// `Box<dyn Problem>` from the `"swimmer"` arm.
pub fn build_problem(name: &str, args: &OptimiseArgs) -> Result<Box<dyn Problem>, Usage> {
    if name == "swimmer" {
        return Ok(Box::new(SwimmerProblem::paper(swimmer_mass(args)?)));
    }
    let Some(f) = TestFunction::from_name(name) else {
        let names: Vec<&str> = TestFunction::ALL.iter().map(|(n, _)| *n).collect();
        return Err(Usage(format!(
            "unknown problem `{name}` (expected one of {}, swimmer)",
            names.join(", ")
        )));
    };
    if let Some(d) = args.dim {
        if d < f.min_dim() {
            return Err(Usage(format!(
                "--dim {d} is too small for {name} (minimum {})",
                f.min_dim()
            )));
        }
    }
    Ok(Box::new(TestProblem::new(f, args.dim)))
}

/// The swimmer problem for `--mass`: the paper's, or with `--config FILE` the study's `model:`
/// constants and `bounds:` box (its base config).
fn swimmer_problem(args: &OptimiseArgs, config: Option<&Path>) -> anyhow::Result<SwimmerProblem> {
    let m = swimmer_mass(args)?;
    let Some(file) = config else {
        return Ok(SwimmerProblem::paper(m));
    };
    let registry = swimopt::study::registry();
    let cfg = swimopt::config::load(file, None, &registry.kinds())?;
    let model = Model::new(cfg.model).map_err(|e| Usage(format!("{}: {e}", file.display())))?;
    Ok(SwimmerProblem::new(
        model,
        m,
        swimopt::stages::common::swimmer_bounds(&cfg.bounds),
        SwimmerObjective::SpeedAndCost,
    ))
}

/// The sizes against their documented maxima (config::limits) and the memory the optimiser's
/// state implies: MO-CMA-ES keeps a covariance matrix and its Cholesky factor per parent and
/// per offspring (2 μ · 2 n² numbers), CMA-ES one matrix and its eigen decomposition (3 n²)
/// plus λ points, NSGA-II 2 N points.
fn check_sizes(args: &OptimiseArgs) -> Result<(), Usage> {
    let over = |opt: &str, x: usize, max: usize| {
        Usage(format!(
            "{opt} {x}: must be at most {max} (README, \"Limits\")"
        ))
    };
    if args.population > MAX_POPULATION {
        return Err(over("--population", args.population, MAX_POPULATION));
    }
    if args.evaluations > MAX_EVALUATIONS {
        return Err(over("--evaluations", args.evaluations, MAX_EVALUATIONS));
    }
    if let Some(t) = args.threads.filter(|&t| t > MAX_THREADS) {
        return Err(over("--threads", t, MAX_THREADS));
    }
    if let Some(d) = args.dim.filter(|&d| d > MAX_DIM) {
        return Err(over("--dim", d, MAX_DIM));
    }
    let n = args.dim.unwrap_or(30) as u64;
    let p = args.population as u64;
    let numbers = match args.algorithm {
        Algorithm::MoCmaEs => 4 * p * n * n,
        Algorithm::CmaEs => 3 * n * n + p * n,
        Algorithm::Nsga2 => 2 * p * n,
    };
    let bytes = numbers.saturating_mul(8);
    if bytes > MAX_OPTIMISER_BYTES {
        return Err(Usage(format!(
            "--population {} with --dim {n}: the optimiser's state needs about {:.1} GiB of \
             memory, more than the limit of {} GiB (README, \"Limits\")",
            args.population,
            bytes as f64 / (1u64 << 30) as f64,
            MAX_OPTIMISER_BYTES >> 30
        )));
    }
    Ok(())
}

pub fn run(args: OptimiseArgs, config: Option<&Path>) -> anyhow::Result<Outcome> {
    check_sizes(&args)?;
    if config.is_some() && args.problem != "swimmer" {
        return Err(Usage(format!(
            "--config applies to --problem swimmer (its model constants and bounds); {} has none",
            args.problem
        ))
        .into());
    }
    if args.problem == "swimmer" {
        // Built here (not through the boxed trait object) so the front can list every C20
        // output of each organism.
        let problem = swimmer_problem(&args, config)?;
        let describe = |x: &[f64]| -> Vec<f64> {
            let xi = SwimmerProblem::variables(x);
            let mut row: Vec<f64> = xi.to_vec();
            match problem.outputs(x) {
                Ok(o) => {
                    row.extend(o.values());
                    row.extend([
                        o.n_roots as f64,
                        o.n_admissible_roots as f64,
                        o.stable as u8 as f64,
                        o.feasible as u8 as f64,
                    ]);
                }
                Err(_) => row.extend(std::iter::repeat_n(
                    f64::NAN,
                    OUTPUT_NAMES.len() + FLAG_NAMES.len(),
                )),
            }
            row
        };
        let header: Vec<String> = VARIABLE_NAMES
            .iter()
            .chain(OUTPUT_NAMES)
            .chain(FLAG_NAMES)
            .map(|s| s.to_string())
            .collect();
        return run_with_problem_described(&problem, &args, Some((&header, &describe)));
    }
    let problem = build_problem(&args.problem, &args)?;
    run_with_problem(problem.as_ref(), &args)
}

/// The validated `--mass` of the swimmer problem.
fn swimmer_mass(args: &OptimiseArgs) -> Result<f64, Usage> {
    let Some(m) = args.mass else {
        return Err(Usage("--problem swimmer needs --mass M (kg)".into()));
    };
    if !(m > 0.0 && m.is_finite()) {
        return Err(Usage(format!(
            "--mass must be a positive number of kg, got {m}"
        )));
    }
    Ok(m)
}

/// Extra CSV columns for each written point: a header and a function of the point.
type Describe<'a> = (&'a [String], &'a dyn Fn(&[f64]) -> Vec<f64>);

fn make_optimiser(
    problem: &dyn Problem,
    args: &OptimiseArgs,
) -> anyhow::Result<Box<dyn Optimiser + Send>> {
    let n = problem.dim();
    let m = problem.n_objectives();
    let rng = ChaCha12Rng::seed_from_u64(args.seed);
    let need = |want_multi: bool| -> anyhow::Result<()> {
        match (want_multi, m) {
            (true, 1) => Err(Usage(format!(
                "{} needs a multi-objective problem; {} has one objective (use --algorithm cma-es)",
                args.algorithm
                    .to_possible_value()
                    .map_or("this algorithm".to_string(), |v| v.get_name().to_string()),
                args.problem
            ))
            .into()),
            (false, k) if k != 1 => Err(Usage(format!(
                "cma-es needs a single-objective problem; {} has {k} objectives",
                args.problem
            ))
            .into()),
            _ => Ok(()),
        }
    };
    Ok(match args.algorithm {
        Algorithm::MoCmaEs => {
            need(true)?;
            Box::new(MoCmaEs::new(
                problem,
                MoCmaEsParams::new(n, args.population),
                rng,
            )?)
        }
        Algorithm::Nsga2 => {
            need(true)?;
            if args.population < 2 {
                bail!(Usage("--population must be at least 2 for nsga2".into()));
            }
            Box::new(Nsga2::new(problem, Nsga2Params::new(args.population), rng)?)
        }
        Algorithm::CmaEs => {
            need(false)?;
            if args.population < 2 {
                bail!(Usage(
                    "--population (λ) must be at least 2 for cma-es".into()
                ));
            }
            Box::new(CmaEs::new(
                problem,
                CmaEsParams::with_lambda(n, args.population),
                rng,
            )?)
        }
    })
}

/// Runs the chosen optimiser on an already built problem (the hook for problems built
/// elsewhere) and writes the output files.
pub fn run_with_problem(problem: &dyn Problem, args: &OptimiseArgs) -> anyhow::Result<Outcome> {
    run_with_problem_described(problem, args, None)
}

fn run_with_problem_described(
    problem: &dyn Problem,
    args: &OptimiseArgs,
    describe: Option<Describe<'_>>,
) -> anyhow::Result<Outcome> {
    if args.population == 0 {
        bail!(Usage("--population must be at least 1".into()));
    }
    if args.evaluations == 0 {
        bail!(Usage("--evaluations must be at least 1".into()));
    }
    if args.threads == Some(0) {
        bail!(Usage("--threads must be at least 1".into()));
    }
    let mut opt = make_optimiser(problem, args)?;
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = args.threads {
            b = b.num_threads(t);
        }
        b.build().context("cannot start the worker threads")?
    };

    let tty = std::io::stderr().is_terminal();
    let bar = if tty {
        let b = ProgressBar::new(args.evaluations as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} evaluations {msg} [{elapsed_precise}]",
            )
            .expect("static template"),
        );
        Some(b)
    } else {
        None
    };
    let mut log_rows: Vec<GenerationRecord> = Vec::new();
    let mut next_plain = 0usize;
    let mut observer = |r: &GenerationRecord| {
        let msg = if r.hypervolume.is_nan() {
            format!(
                "gen {} best {:.6e} sigma {:.3e}",
                r.generation, r.best_fitness, r.mean_sigma
            )
        } else {
            format!(
                "gen {} hv {:.6} front {}",
                r.generation, r.hypervolume, r.front_size
            )
        };
        match &bar {
            Some(b) => {
                b.set_position(r.evaluations.min(args.evaluations) as u64);
                b.set_message(msg);
            }
            None => {
                if r.evaluations >= next_plain {
                    eprintln!("swimopt optimise: {} evaluations, {msg}", r.evaluations);
                    next_plain = r.evaluations + args.evaluations.div_ceil(10);
                }
            }
        }
        log_rows.push(r.clone());
        Control::Continue
    };
    let budget = Budget {
        max_evaluations: args.evaluations,
        max_generations: None,
    };
    let start = Instant::now();
    let outcome = pool.install(|| driver::run(opt.as_mut(), problem, budget, &mut observer));
    let elapsed = start.elapsed().as_secs_f64();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let outcome = match outcome {
        Ok(o) => o,
        Err(e) => {
            eprintln!("swimopt optimise: the run failed: {e}");
            return Ok(Outcome::Failure);
        }
    };
    let members = match args.algorithm {
        Algorithm::CmaEs => opt.population(),
        _ => {
            let mut f = driver::final_front(&opt.population());
            f.sort_by(|a, b| a.evaluation.objectives[0].total_cmp(&b.evaluation.objectives[0]));
            f
        }
    };
    write_front(
        &args.output,
        &members,
        problem.n_objectives(),
        problem.dim(),
        describe,
    )?;
    if let Some(path) = &args.log {
        write_log(path, &log_rows)?;
    }
    eprintln!(
        "swimopt optimise: {} generations, {} evaluations in {:.2} s ({:.0} evaluations/s), stop: {:?}; {} points written to {}",
        outcome.generations,
        outcome.evaluations,
        elapsed,
        outcome.evaluations as f64 / elapsed.max(1e-9),
        outcome.stop,
        members.len(),
        args.output.display()
    );
    Ok(Outcome::Success)
}

fn write_front(
    path: &Path,
    members: &[Member],
    m: usize,
    n: usize,
    describe: Option<Describe<'_>>,
) -> anyhow::Result<()> {
    let mut s = String::new();
    let head: Vec<String> = (1..=m)
        .map(|k| format!("f{k}"))
        .chain((1..=n).map(|k| format!("x{k}")))
        .chain(describe.iter().flat_map(|(h, _)| h.iter().cloned()))
        .collect();
    s.push_str(&head.join(","));
    s.push('\n');
    for mem in members {
        let row: Vec<String> = mem
            .evaluation
            .objectives
            .iter()
            .chain(&mem.x)
            .copied()
            .chain(describe.iter().flat_map(|(_, f)| f(&mem.x)))
            .map(|v| format!("{v}"))
            .collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    super::output::write_file(path, s.as_bytes())
}

fn write_log(path: &Path, rows: &[GenerationRecord]) -> anyhow::Result<()> {
    let mut s = String::from("generation,evaluations,hypervolume,front_size,mean_sigma,min_sigma,max_sigma,best_fitness\n");
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            r.generation,
            r.evaluations,
            r.hypervolume,
            r.front_size,
            r.mean_sigma,
            r.min_sigma,
            r.max_sigma,
            r.best_fitness
        ));
    }
    super::output::write_file(path, s.as_bytes())
}
