//! Regenerate `tests/golden/model.json`: 12 fixed swimmers spanning m = 1e-3 … 1e6 kg with every
//! output of this implementation. Run only when a model change is intended, and say so in the
//! commit: `cargo run --release --example golden > tests/golden/model.json`.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Map, Value};
use swimopt::model::{Model, FLAG_NAMES, OUTPUT_NAMES};

fn main() {
    let model = Model::paper();
    let mut rng = ChaCha8Rng::seed_from_u64(20120807);
    let masses = [
        1e-3, 1e-2, 0.1, 0.5, 1.0, 3.16, 10.0, 100.0, 1e3, 1e4, 1e5, 1e6,
    ];
    let mut cases = Vec::new();
    for &m in &masses {
        // The first feasible random swimmer of the C19 box at this mass.
        loop {
            let xi = [
                10f64.powf(rng.random_range(3.0..8.0)),
                rng.random_range(0.01..0.2),
                rng.random_range(-0.5..1.0),
                rng.random_range(-0.5..0.5),
                rng.random_range(0.05..0.3),
                rng.random_range(0.05..0.3),
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
            ];
            let Ok(o) = model.evaluate(m, &xi) else {
                continue;
            };
            if !o.feasible {
                continue;
            }
            let mut out = Map::new();
            for (n, v) in OUTPUT_NAMES.iter().zip(o.values()) {
                out.insert((*n).into(), json!(v));
            }
            let flags = [
                json!(o.n_roots),
                json!(o.n_admissible_roots),
                json!(o.stable),
                json!(o.feasible),
            ];
            for (n, v) in FLAG_NAMES.iter().zip(flags) {
                out.insert((*n).into(), v);
            }
            cases.push(json!({"m": m, "xi": xi, "outputs": Value::Object(out)}));
            break;
        }
    }
    let doc = json!({
        "description": "Every output of swimopt's model for 12 fixed feasible swimmers (paper constants). Produced by examples/golden.rs; a regression reference for this implementation, not an independent one.",
        "cases": cases,
    });
    println!("{}", serde_json::to_string_pretty(&doc).unwrap());
}
