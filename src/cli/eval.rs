//! `swimopt eval`: evaluate swimmers given as JSON lines (C20 outputs out, one line each).

use super::exit::Outcome;
use anyhow::Context;
use clap::Args;
use serde_json::{Map, Value};
use std::collections::HashMap;
use std::io::{BufRead, BufWriter, Write};
use std::path::PathBuf;
use swimopt::model::{
    EvalError, Model, ModelConstants, Outputs, FLAG_NAMES, N_VARIABLES, OUTPUT_NAMES,
};

/// Evaluate swimmers: one JSON object per input line, one per output line.
///
/// Each input line is `{"m": 1.0, "xi": [Re, hT_over_L, R0, R1, D_over_L, B_over_L, C0, C1, C2]}`
/// with optional `"id"` (echoed) and `"params"` (model constants overriding the paper's, keyed as
/// in pipeline.yaml's `model:` section, e.g. `{"F0": 2e5}`). Each output line holds every C20
/// output under its C20 name (non-finite values as null), `"ok": true`, and `"feasible"`.
/// A bad line (not JSON, a missing or unknown key, a wrong length or type, a non-finite or
/// out-of-range value) gives `{"ok": false, "error": "line N: ..."}`; the other lines are still
/// evaluated and the exit status is 1 at the end. A valid swimmer that cannot swim (no
/// admissible steady-swimming root, a degenerate shape) gives `{"ok": false, "feasible": false,
/// "error": "<reason>"}` and does not change the exit status. Blank lines are skipped.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// Read JSON lines from FILE instead of standard input.
    #[arg(long, value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Write to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Also output the distributions along the body (x/L, d/L, b/L, r/L, |H|/L, max_t |μ|,
    /// max_t |v_r|) under "fields".
    #[arg(long)]
    pub fields: bool,
}

pub fn run(args: EvalArgs) -> anyhow::Result<Outcome> {
    let reader: Box<dyn BufRead> = match &args.input {
        Some(p) => Box::new(std::io::BufReader::new(
            std::fs::File::open(p).with_context(|| format!("cannot open input {}", p.display()))?,
        )),
        None => Box::new(std::io::BufReader::new(std::io::stdin())),
    };
    let writer: Box<dyn Write> = match &args.output {
        Some(p) => Box::new(
            std::fs::File::create(p)
                .with_context(|| format!("cannot create output {}", p.display()))?,
        ),
        None => Box::new(std::io::stdout().lock()),
    };
    let mut out = BufWriter::new(writer);
    let mut models: HashMap<String, Model> = HashMap::new();
    let mut failures = 0usize;
    for (index, line) in reader.lines().enumerate() {
        let number = index + 1;
        let line = match line {
            Ok(l) => l,
            Err(e) => {
                failures += 1;
                write_line(
                    &mut out,
                    &error_object(None, number, &format!("cannot read: {e}")),
                )?;
                continue;
            }
        };
        if line.trim().is_empty() {
            continue;
        }
        let result = evaluate_line(&line, args.fields, &mut models);
        let object = match result {
            Ok(obj) => {
                if obj.get("ok") != Some(&Value::Bool(true)) {
                    failures += 1;
                }
                obj
            }
            Err((id, msg)) => {
                failures += 1;
                error_object(id, number, &msg)
            }
        };
        write_line(&mut out, &object)?;
    }
    out.flush().context("cannot write output")?;
    if failures > 0 {
        eprintln!("swimopt eval: {failures} line(s) could not be evaluated");
    }
    Ok(Outcome::failed_if(failures > 0))
}

fn write_line(out: &mut impl Write, v: &Map<String, Value>) -> anyhow::Result<()> {
    serde_json::to_writer(&mut *out, v).context("cannot write output")?;
    out.write_all(b"\n").context("cannot write output")?;
    Ok(())
}

fn error_object(id: Option<Value>, line: usize, msg: &str) -> Map<String, Value> {
    let mut m = Map::new();
    if let Some(id) = id {
        m.insert("id".into(), id);
    }
    m.insert("ok".into(), Value::Bool(false));
    m.insert("feasible".into(), Value::Bool(false));
    m.insert("error".into(), Value::String(format!("line {line}: {msg}")));
    m
}

fn number(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

type LineError = (Option<Value>, String);

fn evaluate_line(
    line: &str,
    with_fields: bool,
    models: &mut HashMap<String, Model>,
) -> Result<Map<String, Value>, LineError> {
    let value: Value =
        serde_json::from_str(line).map_err(|e| (None, format!("not valid JSON: {e}")))?;
    let obj = value
        .as_object()
        .ok_or_else(|| (None, "expected a JSON object".to_string()))?;
    let id = obj.get("id").cloned();
    let fail = |msg: String| (id.clone(), msg);
    for key in obj.keys() {
        if !matches!(key.as_str(), "m" | "xi" | "id" | "params") {
            return Err(fail(format!(
                "unknown key \"{key}\" (expected m, xi, id, params)"
            )));
        }
    }
    let mass = match obj.get("m") {
        None => return Err(fail("missing key \"m\" (body mass in kg)".into())),
        Some(v) => v
            .as_f64()
            .ok_or_else(|| fail(format!("m must be a number, got {v}")))?,
    };
    let xi_value = obj
        .get("xi")
        .ok_or_else(|| fail("missing key \"xi\" (the 9 variables)".into()))?;
    let xi_array = xi_value.as_array().ok_or_else(|| {
        fail(format!(
            "xi must be an array of {N_VARIABLES} numbers, got {xi_value}"
        ))
    })?;
    if xi_array.len() != N_VARIABLES {
        return Err(fail(format!(
            "xi has {} values, expected {N_VARIABLES}",
            xi_array.len()
        )));
    }
    let mut xi = [0.0; N_VARIABLES];
    for (i, v) in xi_array.iter().enumerate() {
        xi[i] = v
            .as_f64()
            .ok_or_else(|| fail(format!("xi[{i}] must be a number, got {v}")))?;
    }
    let params_key = match obj.get("params") {
        None | Some(Value::Null) => String::new(),
        Some(p @ Value::Object(_)) => p.to_string(),
        Some(p) => return Err(fail(format!("params must be an object, got {p}"))),
    };
    if !models.contains_key(&params_key) {
        let constants: ModelConstants = if params_key.is_empty() {
            ModelConstants::default()
        } else {
            serde_json::from_str(&params_key).map_err(|e| fail(format!("params: {e}")))?
        };
        let model = Model::new(constants).map_err(|e| fail(format!("params: {e}")))?;
        models.insert(params_key.clone(), model);
    }
    let model = &models[&params_key];
    let mut m = Map::new();
    if let Some(id) = &id {
        m.insert("id".into(), id.clone());
    }
    let evaluation = if with_fields {
        model
            .evaluate_with_fields(mass, &xi)
            .map(|(o, f)| (o, Some(f)))
    } else {
        model.evaluate(mass, &xi).map(|o| (o, None))
    };
    match evaluation {
        Ok((outputs, fields)) => {
            m.insert("ok".into(), Value::Bool(true));
            insert_outputs(&mut m, &outputs);
            if let Some(f) = fields {
                m.insert(
                    "fields".into(),
                    serde_json::to_value(f).map_err(|e| fail(e.to_string()))?,
                );
            }
            Ok(m)
        }
        Err(e @ EvalError::InvalidInput { .. }) => Err(fail(e.to_string())),
        Err(e) => {
            // A valid swimmer that cannot swim (no admissible root, degenerate shape): a
            // result, not a bad line.
            m.insert("ok".into(), Value::Bool(false));
            m.insert("feasible".into(), Value::Bool(false));
            m.insert("m".into(), number(mass));
            m.insert("error".into(), Value::String(e.to_string()));
            Ok(m)
        }
    }
}

fn insert_outputs(m: &mut Map<String, Value>, o: &Outputs) {
    for (name, v) in OUTPUT_NAMES.iter().zip(o.values()) {
        m.insert((*name).into(), number(v));
    }
    let flags = [
        Value::from(o.n_roots),
        Value::from(o.n_admissible_roots),
        Value::Bool(o.stable),
        Value::Bool(o.feasible),
    ];
    for (name, v) in FLAG_NAMES.iter().zip(flags) {
        m.insert((*name).into(), v);
    }
}
