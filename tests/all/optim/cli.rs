//! `swimopt optimise`, and constraint handling (C19) through the optimisers.

use super::*;

// ---------------------------------------------------------------------------------------------
// `swimopt optimise`.
// ---------------------------------------------------------------------------------------------

fn swimopt(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_swimopt"))
        .args(args)
        .output()
        .unwrap()
}

fn temp_path(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("swimopt-optim-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn cli_writes_the_front_as_csv() {
    let out = temp_path("front.csv");
    let zdt1 = |out: &std::path::Path, more: &str| {
        let mut args: Vec<&str> =
            "optimise --problem zdt1 --population 20 --evaluations 2000 --seed 1 --dim 5"
                .split(' ')
                .chain(more.split(' '))
                .collect();
        args.extend(["--output", out.to_str().unwrap()]);
        swimopt(&args)
    };
    let o = zdt1(&out, "--algorithm mo-cma-es --threads 2");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "f1,f2,x1,x2,x3,x4,x5");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(!rows.is_empty() && rows.len() <= 20);
    assert!(rows.iter().all(|r| r.len() == 7));
    // Same seed, one thread: the same file.
    let out1 = temp_path("front1.csv");
    let o = zdt1(&out1, "--threads 1");
    assert!(o.status.success());
    assert_eq!(std::fs::read_to_string(&out1).unwrap(), text);
    for alg in [("nsga2", "zdt2"), ("cma-es", "sphere")] {
        let o = swimopt(&[
            "optimise",
            "--problem",
            alg.1,
            "--algorithm",
            alg.0,
            "--population",
            "10",
            "--evaluations",
            "500",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{alg:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("f1,x1,"));
    std::fs::remove_file(&out).ok();
    std::fs::remove_file(&out1).ok();
}

#[test]
fn cli_rejects_bad_arguments_with_status_2() {
    let out = temp_path("bad.csv");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--problem", "zdt9"], "unknown problem"),
        (
            vec!["--problem", "zdt1", "--algorithm", "simplex"],
            "invalid value",
        ),
        (vec!["--problem", "zdt1", "--population", "0"], "population"),
        (vec!["--problem", "zdt1", "--dim", "1"], "too small"),
        (
            vec!["--problem", "sphere", "--algorithm", "nsga2"],
            "multi-objective",
        ),
        (
            vec!["--problem", "zdt1", "--algorithm", "cma-es"],
            "single-objective",
        ),
        (vec!["--problem", "swimmer"], "--mass"),
        (
            vec!["--problem", "swimmer", "--mass", "-1.0"],
            "positive number of kg",
        ),
    ] {
        let mut full = vec!["optimise", "--output", o];
        full.extend(args.iter().copied());
        let r = swimopt(&full);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

// ---------------------------------------------------------------------------------------------
// Constraint handling (C19) through the optimisers.
// ---------------------------------------------------------------------------------------------

/// ZDT1 (n = 5) with an inequality constraint `x1 ≥ 0.3` (violation 0.3 − x1), unevaluable
/// points where `x2 > 0.8`, and the cheap integrity constraint `x3 < 0.9`.
struct Constrained {
    inner: TestProblem,
    inadmissible_evaluated: AtomicUsize,
    infeasible_everywhere: bool,
}

impl Constrained {
    fn new(infeasible_everywhere: bool) -> Self {
        Self {
            inner: TestProblem::new(TestFunction::Zdt1, Some(5)),
            inadmissible_evaluated: AtomicUsize::new(0),
            infeasible_everywhere,
        }
    }
}

impl Problem for Constrained {
    fn dim(&self) -> usize {
        5
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn lower(&self) -> &[f64] {
        self.inner.lower()
    }
    fn upper(&self) -> &[f64] {
        self.inner.upper()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        if !self.is_admissible(x) {
            self.inadmissible_evaluated.fetch_add(1, Ordering::Relaxed);
        }
        if x[1] > 0.8 {
            return Evaluation::unevaluable(2);
        }
        let mut e = self.inner.evaluate(x);
        e.violation = if self.infeasible_everywhere {
            1.0 + x[0]
        } else {
            0.3 - x[0]
        };
        e
    }
    fn is_admissible(&self, x: &[f64]) -> bool {
        x[2] < 0.9
    }
}

#[test]
fn constraints_are_respected_by_every_multi_objective_optimiser() {
    use swimopt::optim::nsga2::{Nsga2, Nsga2Params};
    let problem = Constrained::new(false);
    let budget = Budget {
        max_evaluations: 4_000,
        max_generations: None,
    };
    let mut mo = MoCmaEs::with_seed(&problem, MoCmaEsParams::new(5, 20), 3).unwrap();
    let mut first_population = None;
    driver::run(&mut mo, &problem, budget, &mut |r| {
        if r.generation == 0 {
            first_population = Some(r.front_size);
        }
        Control::Continue
    })
    .unwrap();
    let mut ns = Nsga2::with_seed(&problem, Nsga2Params::new(20), 3).unwrap();
    driver::run(&mut ns, &problem, budget, &mut |_| Control::Continue).unwrap();
    for pop in [mo.population(), ns.population()] {
        assert_eq!(pop.len(), 20);
        // Every survivor is evaluable, and the final front is feasible and near x1 ≥ 0.3.
        assert!(pop
            .iter()
            .all(|m| m.evaluation.evaluable && m.fitness.iter().all(|&f| f < UNEVALUABLE)));
        let front = driver::final_front(&pop);
        assert!(!front.is_empty());
        assert!(front.iter().all(|m| m.x[0] >= 0.3 && m.x[2] < 0.9));
    }
    // Offspring are resampled until admissible, so (with the cap of 100 never hit here) no
    // inadmissible point is ever evaluated.
    assert_eq!(problem.inadmissible_evaluated.load(Ordering::Relaxed), 0);
}

#[test]
fn an_infeasible_start_is_a_typed_error_or_falls_back() {
    let problem = Constrained::new(true);
    let mut p = MoCmaEsParams::new(5, 10);
    p.init.attempts_per_point = 5;
    let mut mo = MoCmaEs::with_seed(&problem, p.clone(), 1).unwrap();
    let budget = Budget {
        max_evaluations: 1_000,
        max_generations: None,
    };
    let err = driver::run(&mut mo, &problem, budget, &mut |_| Control::Continue).unwrap_err();
    assert_eq!(
        err,
        OptimError::InfeasibleStart {
            needed: 10,
            found: 0,
            attempts: 50
        }
    );
    p.init.fallback = InitFallback::LeastViolating;
    let mut mo = MoCmaEs::with_seed(&problem, p, 1).unwrap();
    driver::run(&mut mo, &problem, budget, &mut |_| Control::Continue).unwrap();
    // The least-violating points are those with small x1: the population drifts to x1 = 0.
    let pop = mo.population();
    assert_eq!(pop.len(), 10);
    assert!(pop.iter().all(|m| m.evaluation.evaluable));
    assert!(pop.iter().map(|m| m.x[0]).fold(0.0, f64::max) < 0.05);
}

#[test]
fn mocmaes_options_individual_success_and_deap_covariance_also_converge() {
    use swimopt::optim::mocmaes::{CovarianceVariant, SuccessRule};
    let problem = TestProblem::new(TestFunction::Zdt1, Some(5));
    for (success, covariance) in [
        (SuccessRule::IndividualBased, CovarianceVariant::Paper),
        (SuccessRule::PopulationBased, CovarianceVariant::DeapShark),
    ] {
        let mut p = MoCmaEsParams::new(5, 10);
        p.success = success;
        p.covariance = covariance;
        let mut mo = MoCmaEs::with_seed(&problem, p, 5).unwrap();
        let front = final_objectives(&mut mo, &problem, 10_010);
        let hv = pareto::hypervolume_2d(&front, [11.0, 11.0]);
        eprintln!("{success:?} {covariance:?}: gap {}", OPT_HV10[0].1 - hv);
        assert!(
            OPT_HV10[0].1 - hv < 0.05,
            "{success:?} {covariance:?}: {hv}"
        );
    }
}

/// The per-generation log: one record per generation from the initial population on, with
/// consistent counters and step-size statistics, and a hypervolume (fixed log reference) that
/// ends far above where it started.
#[test]
fn mocmaes_generation_log_is_consistent() {
    use swimopt::optim::mocmaes::LogReference;
    let problem = TestProblem::new(TestFunction::Zdt2, Some(5));
    let mut p = MoCmaEsParams::new(5, 20);
    p.log_reference = LogReference::Fixed([11.0, 11.0]);
    let mut opt = MoCmaEs::with_seed(&problem, p, 9).unwrap();
    let mut log = Vec::new();
    let budget = Budget {
        max_evaluations: 100_000,
        max_generations: Some(100),
    };
    let out = driver::run(&mut opt, &problem, budget, &mut |r| {
        log.push(r.clone());
        Control::Continue
    })
    .unwrap();
    assert_eq!(out.stop, driver::StopReason::MaxGenerations);
    assert_eq!(log.len(), 101);
    for (g, r) in log.iter().enumerate() {
        assert_eq!(r.generation, g);
        assert_eq!(r.evaluations, 20 * (g + 1));
        assert!(r.min_sigma <= r.mean_sigma && r.mean_sigma <= r.max_sigma && r.min_sigma > 0.0);
        assert!(r.front_size >= 1 && r.front_size <= 20);
        assert!(r.hypervolume > 0.0 && r.hypervolume <= 121.0);
    }
    assert!(log[100].hypervolume > log[0].hypervolume + 1.0);
    // The observer can stop a run.
    let mut opt = MoCmaEs::with_seed(&problem, MoCmaEsParams::new(5, 20), 9).unwrap();
    let out = driver::run(&mut opt, &problem, budget, &mut |r| {
        if r.generation == 3 {
            Control::Stop
        } else {
            Control::Continue
        }
    })
    .unwrap();
    assert_eq!(
        (out.stop, out.generations),
        (driver::StopReason::Observer, 3)
    );
}
