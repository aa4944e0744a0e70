//! `cargo bench --bench eval`: median time of one swimmer evaluation on one core, over 1 000
//! fixed random feasible swimmers (issue 2's speed target: ≤ 5 µs, 20 µs at the very most).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use swimopt::model::Model;
use swimopt::swimmer_problem::SwimmerBounds;

/// 1 000 feasible swimmers drawn uniformly from the C19 box (log10 Re uniform), seed 2012.
fn feasible_swimmers(model: &Model) -> Vec<(f64, [f64; 9])> {
    let mut rng = ChaCha8Rng::seed_from_u64(2012);
    let mut out = Vec::new();
    while out.len() < 1000 {
        let m = 10f64.powf(rng.random_range(-3.0..6.0));
        let xi = SwimmerBounds::default().sample_variables(&mut rng);
        if let Ok(o) = model.evaluate(m, &xi) {
            if o.feasible {
                out.push((m, xi));
            }
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let model = Model::paper();
    let swimmers = feasible_swimmers(&model);
    let mut group = c.benchmark_group("eval");
    group.throughput(Throughput::Elements(swimmers.len() as u64));
    group.sample_size(20);
    group.bench_function("1000_feasible_swimmers", |b| {
        b.iter(|| {
            for (m, xi) in &swimmers {
                black_box(model.evaluate(*m, black_box(xi)).ok());
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
