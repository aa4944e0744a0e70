//! Evaluate a fixed set of random feasible swimmers repeatedly (for profilers):
//! `profile_eval [REPS=20] [SET=200]`. Under callgrind, `--toggle-collect='*run_loop*'` counts
//! the evaluations only. A sampling profiler also sees the set being drawn (about 1.5 s for
//! 300 swimmers here, mostly infeasible ones, many sampled in f64): delay it (`perf record -D`)
//! or the f64 muscle kernel shows up as a tenth of the profile though the set never uses it.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swimopt::model::Model;
use swimopt::swimmer_problem::SwimmerBounds;

fn main() {
    let model = Model::paper();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let size: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let mut set = Vec::new();
    while set.len() < size {
        let m = 10f64.powf(rng.random_range(-3.0..6.0));
        let xi = SwimmerBounds::default().sample_variables(&mut rng);
        if matches!(model.evaluate(m, &xi), Ok(o) if o.feasible) {
            set.push((m, xi));
        }
    }
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let t = std::time::Instant::now();
    let acc = run_loop(&model, &set, reps);
    let per = t.elapsed().as_secs_f64() / (reps * set.len()) as f64;
    println!("{acc} {:.2} us/eval", per * 1e6);
}

#[inline(never)]
fn run_loop(model: &Model, set: &[(f64, [f64; 9])], reps: usize) -> f64 {
    let mut acc = 0.0;
    for _ in 0..reps {
        for (m, xi) in set {
            acc += model.evaluate(*m, xi).map(|o| o.speed).unwrap_or(0.0);
        }
    }
    acc
}
