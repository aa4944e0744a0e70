//! Optimiser overhead: one MO-CMA-ES generation (sampling, selection by non-dominated sorting
//! and greedy hypervolume reduction, step-size and Cholesky updates) at μ = λ = 500, n = 9,
//! two objectives, without the objective evaluations (they are computed in the untimed setup).
//! Target ≤ 2 ms (issue 3).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use swimopt::optim::driver::{self, Budget, Control, Optimiser};
use swimopt::optim::mocmaes::{MoCmaEs, MoCmaEsParams};
use swimopt::optim::problems::{TestFunction, TestProblem};

fn bench(c: &mut Criterion) {
    let problem = TestProblem::new(TestFunction::Zdt1, Some(9));
    let mut state = MoCmaEs::with_seed(&problem, MoCmaEsParams::new(9, 500), 1).unwrap();
    // Warm up to a realistic, partly converged population (50 generations).
    let budget = Budget {
        max_evaluations: usize::MAX,
        max_generations: Some(50),
    };
    driver::run(&mut state, &problem, budget, &mut |_| Control::Continue).unwrap();
    c.bench_function(
        "mo-cma-es generation overhead (mu=lambda=500, n=9, m=2)",
        |b| {
            b.iter_batched(
                || {
                    let mut s = state.clone();
                    let xs = s.ask(&problem).unwrap();
                    let evals = driver::evaluate_batch(&problem, &xs);
                    (s, evals)
                },
                |(mut s, evals)| {
                    s.tell(evals).unwrap();
                    let next = s.ask(&problem).unwrap();
                    (s, next)
                },
                BatchSize::SmallInput,
            )
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
