//! Write `tests/golden/optimised.json`: swimmers taken from the non-dominated fronts Π(m) of a
//! paper-profile run, for the muscle-sampling convergence test (`tests/model.rs`). Optimised
//! swimmers are the hard case for max|μ|: they reach |μ| = 1 at several places along the body.
//!
//! `cargo run --release --example optimised_swimmers -- RUN_RECORD.json STORE_DIR > tests/golden/optimised.json`
//! Per mass: the U-optimal and COT-optimal members and three members evenly spaced between
//! them in U.
use serde_json::{json, Value};
use swimopt::pipeline::store::read_parquet;
use swimopt::stages::common::variable_columns;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (record, store) = (&args[1], &args[2]);
    let run: Value = serde_json::from_str(&std::fs::read_to_string(record).unwrap()).unwrap();
    // The nine variable columns of a front (Re as log10_Re).
    let columns = variable_columns();
    let mut cases = Vec::new();
    for inst in run["instances"].as_array().unwrap() {
        if inst["kind"] != "front" {
            continue;
        }
        let fp = inst["fingerprint"].as_str().unwrap();
        let bytes = std::fs::read(format!("{store}/objects/{fp}/front.parquet")).unwrap();
        let df = read_parquet(&bytes).unwrap();
        let col = |name: &str| -> Vec<f64> {
            df.column(name)
                .unwrap()
                .f64()
                .unwrap()
                .into_no_null_iter()
                .collect()
        };
        let m = col("m")[0];
        let speed = col("U");
        let mut order: Vec<usize> = (0..speed.len()).collect();
        order.sort_by(|&a, &b| speed[a].total_cmp(&speed[b]));
        let vars: Vec<Vec<f64>> = columns.iter().map(|c| col(c)).collect();
        for q in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let i = order[((order.len() - 1) as f64 * q).round() as usize];
            let mut xi: Vec<f64> = vars.iter().map(|v| v[i]).collect();
            xi[0] = 10f64.powf(xi[0]);
            cases.push(json!({"m": m, "xi": xi}));
        }
    }
    let doc = json!({
        "description": "Swimmers from the non-dominated fronts of a paper-profile run (5 per mass: U-optimal, COT-optimal and 3 between, by U), for the muscle-sampling convergence test. Produced by examples/optimised_swimmers.rs.",
        "source_run": run["id"],
        "source_commit": run["git_commit"],
        "cases": cases,
    });
    println!("{}", serde_json::to_string_pretty(&doc).unwrap());
}
