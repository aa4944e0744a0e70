//! `swimopt eval`: evaluate swimmers given as JSON lines (C20 outputs out, one line each).

use super::exit::{Outcome, Usage};
use super::output::{open_stream, OutputError};
use anyhow::Context;
use clap::Args;
use serde_json::{Map, Value};
use std::collections::HashMap;
use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};
use swimopt::config::error::brief;
use swimopt::config::schema::ModelOverride;
use swimopt::model::{
    EvalError, Model, ModelConstants, Outputs, FLAG_NAMES, N_VARIABLES, OUTPUT_NAMES,
};

/// Longest input line \[bytes\]: a swimmer is a few hundred; a longer line is reported and
/// skipped without being held in memory.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// Longest bad value quoted in an error line \[bytes\].
const MAX_QUOTED: usize = 100;

/// Evaluate swimmers: one JSON object per input line, one per output line.
///
/// Each input line is `{"m": 1.0, "xi": [Re, hT_over_L, R0, R1, D_over_L, B_over_L, C0, C1, C2]}`
/// with optional `"id"` (echoed) and `"params"` (model constants overriding the paper's, keyed as
/// in pipeline.yaml's `model:` section, e.g. `{"F0": 2e5}`). Each output line holds every C20
/// output under its C20 name (non-finite values as null), `"ok": true`, and `"feasible"`.
/// A bad line (not JSON, a missing or unknown key, a wrong length or type, a non-finite or
/// out-of-range value, a blank line, a line over 1 MiB) gives `{"ok": false, "error": "line N:
/// ..."}`; the other lines are still evaluated and the exit status is 1 at the end: there is
/// always one output line per input line. A valid swimmer that cannot swim (no admissible
/// steady-swimming root, a degenerate shape) gives `{"ok": false, "feasible": false, "error":
/// "<reason>"}` and does not change the exit status. A byte-order mark before the first line is
/// ignored. An input that cannot be read (a directory) ends with one error line and exit 1.
/// With `--config FILE`, the study's `model:` constants are the defaults that `"params"`
/// override.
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

/// The model constants of `--config FILE` (its base config), or the paper's without it.
fn base_constants(config: Option<&Path>) -> anyhow::Result<ModelConstants> {
    let Some(file) = config else {
        return Ok(ModelConstants::default());
    };
    let registry = swimopt::study::registry();
    Ok(swimopt::config::load(file, None, &registry.kinds())?.model)
}

/// One line of input, read with a bound on its length.
pub enum Line {
    /// A line (without its end of line), maybe not UTF-8.
    Bytes(Vec<u8>),
    /// A line longer than the bound (skipped to its end).
    TooLong(usize),
}

/// Read the next line of at most `max` bytes from `r` (`None` at the end of the input). A
/// longer line is consumed to its end without being kept. An I/O error is returned as is: the
/// caller ends the input there (a directory gives the same error on every read).
pub fn read_bounded_line(r: &mut impl BufRead, max: usize) -> std::io::Result<Option<Line>> {
    let mut buf = Vec::new();
    let mut len = 0usize;
    let mut any = false;
    loop {
        let chunk = match r.fill_buf() {
            Ok(c) => c,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if chunk.is_empty() {
            break;
        }
        any = true;
        let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i, true),
            None => (chunk.len(), false),
        };
        if len + take <= max {
            buf.extend_from_slice(&chunk[..take]);
        }
        len += take;
        r.consume(take + usize::from(done));
        if done {
            break;
        }
    }
    if !any {
        return Ok(None);
    }
    if buf.last() == Some(&b'\r') && len <= max {
        buf.pop();
    }
    Ok(Some(if len > max {
        Line::TooLong(len)
    } else {
        Line::Bytes(buf)
    }))
}

pub fn run(args: EvalArgs, config: Option<&Path>) -> anyhow::Result<Outcome> {
    let base = base_constants(config)?;
    let mut reader: Box<dyn BufRead> = match &args.input {
        Some(p) => {
            if p.is_dir() {
                return Err(Usage(format!("--input {}: is a directory", p.display())).into());
            }
            Box::new(std::io::BufReader::new(
                std::fs::File::open(p)
                    .with_context(|| format!("cannot open input {}", p.display()))?,
            ))
        }
        None => Box::new(std::io::BufReader::new(std::io::stdin())),
    };
    let (writer, what): (Box<dyn Write>, String) = match &args.output {
        Some(p) => (Box::new(open_stream(p)?), p.display().to_string()),
        None => (
            Box::new(std::io::stdout().lock()),
            "standard output".to_string(),
        ),
    };
    let mut out = BufWriter::new(writer);
    let mut models: HashMap<String, Model> = HashMap::new();
    let mut failures = 0usize;
    let failed_write = |source| OutputError {
        what: what.clone(),
        source,
    };
    let mut number = 0usize;
    loop {
        number += 1;
        let line = match read_bounded_line(&mut reader, MAX_LINE_BYTES) {
            Ok(None) => break,
            Ok(Some(Line::TooLong(n))) => Err(format!(
                "the line is {n} bytes, longer than {MAX_LINE_BYTES}"
            )),
            Ok(Some(Line::Bytes(b))) => {
                String::from_utf8(b).map_err(|e| format!("not UTF-8 text: {}", e.utf8_error()))
            }
            Err(e) => {
                // The same error would come again on every read: the input ends here.
                failures += 1;
                write_line(
                    &mut out,
                    &error_object(None, number, &format!("cannot read: {e}; input ends here")),
                )
                .map_err(failed_write)?;
                break;
            }
        };
        let line = match line {
            Ok(l) => l,
            Err(msg) => {
                failures += 1;
                write_line(&mut out, &error_object(None, number, &msg)).map_err(failed_write)?;
                continue;
            }
        };
        let text = if number == 1 {
            line.strip_prefix('\u{feff}').unwrap_or(&line)
        } else {
            &line
        };
        if text.trim().is_empty() {
            failures += 1;
            write_line(
                &mut out,
                &error_object(None, number, "a blank line: expected a JSON object"),
            )
            .map_err(failed_write)?;
            continue;
        }
        let result = evaluate_line(text, args.fields, &base, &mut models);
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
        write_line(&mut out, &object).map_err(failed_write)?;
    }
    out.flush().map_err(failed_write)?;
    if failures > 0 {
        eprintln!("swimopt eval: {failures} line(s) could not be evaluated");
        Ok(Outcome::Failure)
    } else {
        Ok(Outcome::Success)
    }
}

fn write_line(out: &mut impl Write, v: &Map<String, Value>) -> std::io::Result<()> {
    serde_json::to_writer(&mut *out, v)?;
    out.write_all(b"\n")
}

/// A JSON value as quoted in an error, cut to [`MAX_QUOTED`] bytes.
fn quote(v: &Value) -> String {
    brief(&v.to_string(), MAX_QUOTED)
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
    base: &ModelConstants,
    models: &mut HashMap<String, Model>,
) -> Result<Map<String, Value>, LineError> {
    let value: Value = serde_json::from_str(line)
        .map_err(|e| (None, brief(&format!("not valid JSON: {e}"), 4 * MAX_QUOTED)))?;
    let obj = value
        .as_object()
        .ok_or_else(|| (None, "expected a JSON object".to_string()))?;
    let id = obj.get("id").cloned();
    let fail = |msg: String| (id.clone(), msg);
    for key in obj.keys() {
        if !matches!(key.as_str(), "m" | "xi" | "id" | "params") {
            return Err(fail(format!(
                "unknown key \"{}\" (expected m, xi, id, params)",
                brief(key, MAX_QUOTED)
            )));
        }
    }
    let mass = match obj.get("m") {
        None => return Err(fail("missing key \"m\" (body mass in kg)".into())),
        Some(v) => v
            .as_f64()
            .ok_or_else(|| fail(format!("m must be a number, got {}", quote(v))))?,
    };
    let xi_value = obj
        .get("xi")
        .ok_or_else(|| fail("missing key \"xi\" (the 9 variables)".into()))?;
    let xi_array = xi_value.as_array().ok_or_else(|| {
        fail(format!(
            "xi must be an array of {N_VARIABLES} numbers, got {}",
            quote(xi_value)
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
            .ok_or_else(|| fail(format!("xi[{i}] must be a number, got {}", quote(v))))?;
    }
    let params_key = match obj.get("params") {
        None | Some(Value::Null) => String::new(),
        Some(p @ Value::Object(_)) => p.to_string(),
        Some(p) => return Err(fail(format!("params must be an object, got {}", quote(p)))),
    };
    if !models.contains_key(&params_key) {
        let mut constants = base.clone();
        if !params_key.is_empty() {
            let o: ModelOverride = serde_json::from_str(&params_key)
                .map_err(|e| fail(brief(&format!("params: {e}"), 4 * MAX_QUOTED)))?;
            o.apply(&mut constants);
        }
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
