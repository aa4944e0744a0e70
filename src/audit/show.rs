//! `swimopt show ID [ARTEFACT]`: one stored instance of a run, found by its instance id or a
//! fingerprint prefix; its artefacts listed (name, kind, rows, columns, size, SHA-256) or one
//! of them read (a table as CSV or JSON records, a JSON document, a published file's bytes).
//!
//! An id names an instance of the run (`front[m=1]`, `allometry`, or a stage kind that has one
//! instance); a prefix of at least [`MIN_PREFIX`] hex digits names an instance of the run with
//! that fingerprint, else any instance in the store with it (one computed by an earlier run or
//! by `run-instance`).

use super::runs::is_done;
use super::AuditError;
use crate::pipeline::record::RunRecord;
use crate::pipeline::store::{read_parquet, ArtefactEntry, ArtefactFormat, Manifest, Store};
use polars_core::prelude::*;
use serde_json::Value;
use std::io::Write;
use std::path::PathBuf;

/// The fewest hex digits a fingerprint prefix may have.
pub const MIN_PREFIX: usize = 8;

/// A stored instance found by [`locate`].
#[derive(Debug, Clone)]
pub struct Located {
    /// Its manifest (id, kind, parameters, artefacts).
    pub manifest: Manifest,
    /// Whether the run given to [`locate`] holds it (false: found in the store by fingerprint).
    pub in_run: bool,
}

/// What an artefact is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArtefactKind {
    /// A DataFrame (Parquet).
    Table,
    /// A JSON document.
    Json,
    /// A file published outside the store (a figure, a report).
    File,
}

impl ArtefactKind {
    /// Lower-case name (`table`, `json`, `file`).
    pub fn name(self) -> &'static str {
        match self {
            ArtefactKind::Table => "table",
            ArtefactKind::Json => "json",
            ArtefactKind::File => "file",
        }
    }
}

/// One artefact of an instance, as `show` lists it.
#[derive(Debug, Clone)]
pub struct ArtefactInfo {
    /// The name to ask for: the file stem of a table or JSON document (`front`, `summary`), the
    /// published path of a file (`figures/fig2.png`).
    pub name: String,
    /// Its kind.
    pub kind: ArtefactKind,
    /// Rows and columns of a table.
    pub rows: Option<usize>,
    pub columns: Option<usize>,
    /// Size of the stored file \[bytes\].
    pub bytes: u64,
    /// SHA-256 of the stored file.
    pub sha256: String,
    /// The stored file.
    pub path: PathBuf,
}

fn is_hex(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_hexdigit())
}

/// Find `key` (an instance id, a stage kind with one instance, or a fingerprint prefix) in
/// `record`, then (a fingerprint prefix only) in the whole store.
pub fn locate(store: &Store, record: &RunRecord, key: &str) -> Result<Located, AuditError> {
    let done: Vec<_> = record.instances.iter().filter(|e| is_done(e)).collect();
    let manifest = |fp: &str| -> Result<Manifest, AuditError> {
        store.read_manifest(fp).map_err(|e| {
            AuditError::Lineage(format!(
                "{key} (fingerprint {fp}) of run {} is not in the store (removed by gc?): {e}",
                record.id
            ))
        })
    };
    if let Some(e) = done.iter().find(|e| e.id == key) {
        let fp = e
            .fingerprint
            .as_deref()
            .expect("done entries have fingerprints");
        return Ok(Located {
            manifest: manifest(fp)?,
            in_run: true,
        });
    }
    if let Some(e) = record.instances.iter().find(|e| e.id == key) {
        return Err(AuditError::Unknown(format!(
            "{key} is in run {} but was {:?}, so nothing of it is stored for that run{}",
            record.id,
            e.status,
            e.error
                .as_deref()
                .map(|m| format!(" ({m})"))
                .unwrap_or_default()
        )));
    }
    let of_kind: Vec<&str> = done
        .iter()
        .filter(|e| e.kind == key)
        .map(|e| e.id.as_str())
        .collect();
    match of_kind.as_slice() {
        [] => {}
        [one] => return locate(store, record, one),
        many => {
            return Err(AuditError::Unknown(format!(
                "stage kind `{key}` has {} instances in run {}: {}; give one id",
                many.len(),
                record.id,
                many.join(", ")
            )))
        }
    }
    if is_hex(key) && key.len() >= MIN_PREFIX {
        let key = key.to_ascii_lowercase();
        let mut fps: Vec<String> = done
            .iter()
            .filter_map(|e| e.fingerprint.clone())
            .filter(|f| f.starts_with(&key))
            .collect();
        fps.dedup();
        let in_run = !fps.is_empty();
        if !in_run {
            fps = store
                .objects_list()?
                .into_iter()
                .filter(|f| f.starts_with(&key))
                .collect();
        }
        return match fps.as_slice() {
            [fp] => Ok(Located {
                manifest: manifest(fp)?,
                in_run,
            }),
            [] => Err(AuditError::Unknown(format!(
                "no stored instance has a fingerprint starting with {key}"
            ))),
            many => Err(AuditError::Unknown(format!(
                "{} stored instances have fingerprints starting with {key}; give more digits",
                many.len()
            ))),
        };
    }
    let suggestion = crate::config::error::closest(key, done.iter().map(|e| e.id.as_str()))
        .map(|s| format!(" (did you mean `{s}`?)"))
        .unwrap_or_default();
    Err(AuditError::Unknown(format!(
        "no instance `{key}` in run {}{suggestion}: give an instance id such as `{}`, or at least \
         {MIN_PREFIX} hex digits of a fingerprint",
        record.id,
        done.last().map(|e| e.id.as_str()).unwrap_or("allometry")
    )))
}

fn info(store: &Store, m: &Manifest, file: &str, e: &ArtefactEntry) -> ArtefactInfo {
    let path = store.object_dir(&m.fingerprint).join(file);
    let (name, kind) = match e.format {
        ArtefactFormat::Parquet => (file.trim_end_matches(".parquet"), ArtefactKind::Table),
        ArtefactFormat::Json => (file.trim_end_matches(".json"), ArtefactKind::Json),
        ArtefactFormat::Published => (e.publish_to.as_deref().unwrap_or(file), ArtefactKind::File),
    };
    let columns = (kind == ArtefactKind::Table)
        .then(|| {
            std::fs::read(&path)
                .ok()
                .and_then(|b| read_parquet(&b).ok())
                .map(|df| df.width())
        })
        .flatten();
    ArtefactInfo {
        name: name.to_string(),
        kind,
        rows: e.rows.map(|r| r as usize),
        columns,
        bytes: e.bytes,
        sha256: e.sha256.clone(),
        path,
    }
}

/// Every artefact of a stored instance, tables first, then JSON documents, then published files.
pub fn artefacts(store: &Store, m: &Manifest) -> Vec<ArtefactInfo> {
    let mut v: Vec<ArtefactInfo> = m
        .artefacts
        .iter()
        .map(|(file, e)| info(store, m, file, e))
        .collect();
    v.sort_by(|a, b| (a.kind as u8, &a.name).cmp(&(b.kind as u8, &b.name)));
    v
}

/// The artefact called `name`: its listed name, its file name in the store (`front.parquet`),
/// or the file name of a published file (`fig2.png`).
pub fn find_artefact(store: &Store, m: &Manifest, name: &str) -> Result<ArtefactInfo, AuditError> {
    let all = artefacts(store, m);
    let file_name = |a: &ArtefactInfo| {
        a.path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let hits: Vec<&ArtefactInfo> = all
        .iter()
        .filter(|a| a.name == name || file_name(a) == name)
        .collect();
    match hits.as_slice() {
        [one] => Ok((*one).clone()),
        [] => Err(AuditError::Unknown(format!(
            "{} has no artefact `{name}`; it has: {}",
            m.spec.id,
            all.iter()
                .map(|a| a.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
        many => Err(AuditError::Unknown(format!(
            "`{name}` names {} artefacts of {}: {}",
            many.len(),
            m.spec.id,
            many.iter()
                .map(|a| a.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// Read a stored table (checked against its manifest hash).
pub fn read_table(a: &ArtefactInfo) -> Result<DataFrame, AuditError> {
    let bytes = read_checked(a)?;
    read_parquet(&bytes).map_err(|e| AuditError::Other(format!("{}: {e}", a.path.display())))
}

/// Read a stored file, checking its SHA-256 against the manifest.
pub fn read_checked(a: &ArtefactInfo) -> Result<Vec<u8>, AuditError> {
    let bytes = std::fs::read(&a.path).map_err(super::io_err(&a.path))?;
    if crate::pipeline::fingerprint::sha256_hex(&bytes) != a.sha256 {
        return Err(AuditError::Other(format!(
            "{}: its SHA-256 does not match the manifest (run `swimopt verify`)",
            a.path.display()
        )));
    }
    Ok(bytes)
}

/// A cell as CSV text: numbers in the shortest form that reads back to the same bits
/// (`0.1`, `1e-7`), `NaN`, `inf`, `-inf`; booleans `true`/`false`; null empty.
fn csv_cell(v: &AnyValue) -> String {
    match v {
        AnyValue::Null => String::new(),
        AnyValue::Float64(x) => format!("{x:?}"),
        AnyValue::Float32(x) => format!("{x:?}"),
        AnyValue::String(s) => s.to_string(),
        AnyValue::StringOwned(s) => s.to_string(),
        other => other.to_string(),
    }
}

/// A cell as JSON: non-finite numbers as null.
fn json_cell(v: &AnyValue) -> Value {
    let num = |x: f64| {
        serde_json::Number::from_f64(x)
            .map(Value::Number)
            .unwrap_or(Value::Null)
    };
    match v {
        AnyValue::Null => Value::Null,
        AnyValue::Boolean(b) => Value::Bool(*b),
        AnyValue::Float64(x) => num(*x),
        AnyValue::Float32(x) => num(*x as f64),
        AnyValue::UInt8(x) => (*x).into(),
        AnyValue::UInt16(x) => (*x).into(),
        AnyValue::UInt32(x) => (*x).into(),
        AnyValue::UInt64(x) => (*x).into(),
        AnyValue::Int8(x) => (*x).into(),
        AnyValue::Int16(x) => (*x).into(),
        AnyValue::Int32(x) => (*x).into(),
        AnyValue::Int64(x) => (*x).into(),
        AnyValue::String(s) => Value::String(s.to_string()),
        AnyValue::StringOwned(s) => Value::String(s.to_string()),
        other => Value::String(other.to_string()),
    }
}

/// Write `df` as CSV with a header line (RFC 4180 quoting where needed, `\n` terminator).
pub fn write_csv(df: &DataFrame, out: &mut impl Write) -> std::io::Result<()> {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(out);
    w.write_record(df.get_column_names().iter().map(|n| n.as_str()))?;
    let cols = df.columns();
    for i in 0..df.height() {
        w.write_record(
            cols.iter()
                .map(|c| c.get(i).map(|v| csv_cell(&v)).unwrap_or_default()),
        )?;
    }
    w.flush()
}

/// Write `df` as JSON records: an array of one object per row, keys in column order
/// (serde_json's map would sort them), one row per line.
pub fn write_json_records(df: &DataFrame, out: &mut impl Write) -> std::io::Result<()> {
    let cols = df.columns();
    let keys: Vec<String> = cols
        .iter()
        .map(|c| Value::String(c.name().to_string()).to_string())
        .collect();
    out.write_all(b"[")?;
    for i in 0..df.height() {
        out.write_all(if i == 0 { b"\n  {" } else { b",\n  {" })?;
        for (k, c) in cols.iter().enumerate() {
            let v = c.get(i).map(|v| json_cell(&v)).unwrap_or(Value::Null);
            let sep = if k == 0 { "" } else { ", " };
            write!(out, "{sep}{}: {v}", keys[k])?;
        }
        out.write_all(b"}")?;
    }
    out.write_all(if df.height() == 0 { b"]\n" } else { b"\n]\n" })
}

/// The listing `show ID` prints: a header naming the instance, then one line per artefact.
pub fn listing(located: &Located, record: &RunRecord, items: &[ArtefactInfo]) -> String {
    let m = &located.manifest;
    let mut s = format!(
        "instance  {}\nkind      {}\nfingerprint {}\nrun       {}{}\n\n",
        m.spec.id,
        m.spec.kind,
        m.fingerprint,
        record.id,
        if located.in_run {
            ""
        } else {
            " (not in this run: found in the store by fingerprint)"
        }
    );
    let header = ["name", "kind", "rows", "columns", "bytes", "sha256"].map(String::from);
    let opt = |v: Option<usize>| v.map(|x| x.to_string()).unwrap_or_else(|| "-".into());
    let rows: Vec<[String; 6]> = items
        .iter()
        .map(|a| {
            [
                a.name.clone(),
                a.kind.name().to_string(),
                opt(a.rows),
                opt(a.columns),
                a.bytes.to_string(),
                a.sha256.clone(),
            ]
        })
        .collect();
    let mut w = [0usize; 6];
    for r in std::iter::once(&header).chain(&rows) {
        for (k, c) in r.iter().enumerate() {
            w[k] = w[k].max(c.chars().count());
        }
    }
    for r in std::iter::once(&header).chain(&rows) {
        let mut line = String::new();
        for (k, c) in r.iter().enumerate() {
            let pad = " ".repeat(w[k] - c.chars().count());
            if (2..5).contains(&k) {
                line.push_str(&format!("{pad}{c}  "));
            } else {
                line.push_str(&format!("{c}{pad}  "));
            }
        }
        s.push_str(line.trim_end());
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_what_needs_quoting_and_numbers_read_back_bit_for_bit() {
        let df = DataFrame::new_infer_height(vec![
            Column::new("x".into(), vec![0.1, 1e-7, f64::NAN, 1.0 / 3.0]),
            Column::new("s".into(), vec!["a,b", "say \"hi\"", "plain", "two\nlines"]),
            Column::new("n".into(), vec![1u64, 2, 3, u64::MAX]),
        ])
        .unwrap();
        let mut out = Vec::new();
        write_csv(&df, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with("x,s,n\n0.1,\"a,b\",1\n1e-7,\"say \"\"hi\"\"\",2\n"));
        assert!(text.contains("NaN,plain,3\n"));
        assert!(text.contains("\"two\nlines\",18446744073709551615\n"));
        let third: f64 = text
            .lines()
            .nth(4)
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(third.to_bits(), (1.0f64 / 3.0).to_bits());
    }

    #[test]
    fn json_records_keep_the_column_order_and_turn_nan_into_null() {
        let df = DataFrame::new_infer_height(vec![
            Column::new("x".into(), vec![1.5, f64::NAN]),
            Column::new("ok".into(), vec![true, false]),
        ])
        .unwrap();
        let mut out = Vec::new();
        write_json_records(&df, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(
            text,
            "[\n  {\"x\": 1.5, \"ok\": true},\n  {\"x\": null, \"ok\": false}\n]\n"
        );
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            v,
            serde_json::json!([{"x": 1.5, "ok": true}, {"x": null, "ok": false}])
        );
    }
}
