//! `swimopt export DIR [--run RUN]`: a run's results as a tidy dataset that needs no swimopt to
//! read: one Parquet file per table across masses, a Frictionless `datapackage.json` (every
//! field's name, type, unit and description) and a short `README.md`.
//!
//! Tables (written when the run has the stage they come from):
//!
//! * `fronts` — every organism of every Π(m) (`front[m]`'s `front`), keyed by (`m`,
//!   `front_row`), with all variables and C20 outputs;
//! * `optima` — per mass the U-optimal and COT-optimal organism of Π(m) (`optimum` = `U` or
//!   `COT`), with the spread over seeds: `n_seeds` (0 when no spread is stored) and
//!   `<q>_seed_min`, `<q>_seed_max` for the quantities of Figs. 2 and S12
//!   ([`SPREAD_QUANTITIES`]), taken from `front[m]`'s `summary.json` `seed_spread` (keys
//!   `U-optimal <q>`, `COT-optimal <q>`) or, for a quantity it lacks, computed from its
//!   `seed_optima` frame; null where neither is stored;
//! * `seed_optima` — each seed's own U- and COT-optimal organism (`front[m]`'s `seed_optima`),
//!   when any front has them;
//! * `fits` — `allometry`'s power-law fits with their confidence intervals;
//! * `similarity` — `similarity`'s best match per outline;
//! * `claims` — the reproduction report's claims with verdict, rule, measurement, the quoted
//!   statement and the numbers behind the measurement (`report`).
//!
//! Provenance: every Parquet file's footer key-value metadata holds `swimopt.run_id`,
//! `swimopt.table` and `swimopt.sources` (a JSON object: instance id → fingerprint of every
//! instance the table was read from), and `datapackage.json` repeats them per resource and for
//! the whole package (`swimopt.instances`).

pub mod fields;

use super::runs::is_done;
use super::{io_err, AuditError};
use crate::pipeline::fingerprint::{canonical_json, sha256_hex};
use crate::pipeline::record::RunRecord;
use crate::pipeline::stage::Artefacts;
use crate::pipeline::store::{parquet_bytes, Store};
use fields::field_doc;
use polars_core::prelude::*;
use serde_json::{json, Map, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The quantities whose seed spread `optima` carries (those of Figs. 2 and S12), plus any other
/// organism quantity a front's `seed_spread` names.
pub const SPREAD_QUANTITIES: [&str; 12] = crate::stages::allometry::QUANTITIES;

/// The optima: (value of `optimum`, flag column of `front`, label in `seed_spread` keys).
const OPTIMA: [(&str, &str, &str); 2] = [
    ("U", "u_opt", "U-optimal"),
    ("COT", "cot_opt", "COT-optimal"),
];

/// One exported table.
#[derive(Debug, Clone)]
pub struct Table {
    /// File stem and resource name.
    pub name: &'static str,
    /// What a row is.
    pub description: &'static str,
    /// Columns that identify a row.
    pub primary_key: Vec<&'static str>,
    /// The rows.
    pub frame: DataFrame,
    /// Instance id → fingerprint of every instance it was read from.
    pub sources: BTreeMap<String, String>,
}

/// What [`export`] wrote.
#[derive(Debug, Clone)]
pub struct ExportSummary {
    /// The tables written: name and rows.
    pub tables: Vec<(String, usize)>,
    /// Tables not written, with the reason (their stage is not in the run).
    pub skipped: Vec<String>,
    /// Files written (relative to the export directory).
    pub files: Vec<String>,
}

fn other(e: impl std::fmt::Display) -> AuditError {
    AuditError::Other(e.to_string())
}

use crate::pipeline::frame::{try_bools as bool_col, try_f64s as f64_col, try_strs as str_col};

/// `df` with the columns `first` (those it has) moved to the front, the rest in their order.
fn reorder(df: &DataFrame, first: &[&str]) -> Result<DataFrame, AuditError> {
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    let mut order: Vec<String> = first
        .iter()
        .filter(|f| names.iter().any(|n| n == *f))
        .map(|f| f.to_string())
        .collect();
    order.extend(names.into_iter().filter(|n| !first.contains(&n.as_str())));
    df.select(order).map_err(other)
}

/// Stack frames by column name: the union of their columns in order of first appearance, a
/// column a frame lacks filled with nulls. A column must have one type in every frame.
fn stack(frames: &[(String, DataFrame)]) -> Result<Option<DataFrame>, AuditError> {
    let mut names: Vec<String> = Vec::new();
    let mut types: BTreeMap<String, (DataType, String)> = BTreeMap::new();
    for (src, df) in frames {
        for c in df.columns() {
            let n = c.name().to_string();
            match types.get(&n) {
                None => {
                    types.insert(n.clone(), (c.dtype().clone(), src.clone()));
                    names.push(n);
                }
                Some((t, first)) if t != c.dtype() => {
                    return Err(AuditError::Other(format!(
                        "column `{n}` is {t} in {first} but {} in {src}: cannot stack them",
                        c.dtype()
                    )))
                }
                Some(_) => {}
            }
        }
    }
    let mut out: Option<DataFrame> = None;
    for (_, df) in frames {
        let cols: Vec<Column> = names
            .iter()
            .map(|n| {
                df.column(n)
                    .cloned()
                    .unwrap_or_else(|_| Column::full_null(n.into(), df.height(), &types[n].0))
            })
            .collect();
        let aligned = DataFrame::new(df.height(), cols).map_err(other)?;
        match &mut out {
            None => out = Some(aligned),
            Some(o) => {
                o.vstack_mut(&aligned).map_err(other)?;
            }
        }
    }
    if let Some(o) = &mut out {
        o.rechunk_mut();
    }
    Ok(out)
}

/// The done instances of `record` of one kind, loaded (in the record's order).
fn load_kind(store: &Store, record: &RunRecord, kind: &str) -> Result<Vec<Artefacts>, AuditError> {
    let mut v = Vec::new();
    for e in record
        .instances
        .iter()
        .filter(|e| is_done(e) && e.kind == kind)
    {
        let fp = e
            .fingerprint
            .as_deref()
            .expect("done entries have fingerprints");
        let m = store.read_manifest(fp).map_err(|err| {
            AuditError::Lineage(format!(
                "{} of run {} is not in the store (removed by gc?): {err}",
                e.id, record.id
            ))
        })?;
        v.push(store.load(&m)?);
    }
    Ok(v)
}

fn mass(a: &Artefacts) -> f64 {
    crate::stages::ids::mass_param(&a.spec).unwrap_or(f64::NAN)
}

fn sources<'a>(of: impl IntoIterator<Item = &'a Artefacts>) -> BTreeMap<String, String> {
    of.into_iter()
        .map(|a| (a.spec.id.clone(), a.fingerprint.clone()))
        .collect()
}

/// `fronts`: every Π(m), with `front_row`.
fn fronts_table(fronts: &[Artefacts]) -> Result<Option<Table>, AuditError> {
    let mut frames = Vec::new();
    for a in fronts {
        let Some(df) = a.frames.get("front") else {
            continue;
        };
        let mut df = df.clone();
        let rows: Vec<u64> = (0..df.height() as u64).collect();
        df.with_column(Column::new("front_row".into(), rows))
            .map_err(other)?;
        frames.push((a.spec.id.clone(), reorder(&df, &["m", "front_row"])?));
    }
    Ok(stack(&frames)?.map(|frame| Table {
        name: "fronts",
        description: "every organism of every optimal population Pi(m) (the non-dominated \
                      feasible organisms of all seeds' MO-CMA-ES runs at mass m)",
        primary_key: vec!["m", "front_row"],
        frame,
        sources: sources(fronts.iter().filter(|a| a.frames.contains_key("front"))),
    }))
}

/// The seed spread (min, max, n_seeds) of quantity `q` of one optimum of one front.
fn spread(
    a: &Artefacts,
    opt: (&str, &str, &str),
    q: &str,
) -> (Option<f64>, Option<f64>, Option<u64>) {
    let (value, _, label) = opt;
    if let Some(s) = a
        .json
        .get("summary")
        .and_then(|s| s.get("seed_spread"))
        .and_then(|s| s.get(format!("{label} {q}")))
    {
        let num = |k: &str| s.get(k).and_then(Value::as_f64);
        return (
            num("min"),
            num("max"),
            s.get("n_seeds").and_then(Value::as_u64),
        );
    }
    let Some(df) = a.frames.get("seed_optima") else {
        return (None, None, None);
    };
    let (Some(which), Some(vals)) = (str_col(df, "optimum"), f64_col(df, q)) else {
        return (None, None, None);
    };
    let seeds = f64_col(df, "seed").unwrap_or_default();
    let rows: Vec<usize> = (0..df.height()).filter(|&i| which[i] == value).collect();
    let n: BTreeSet<u64> = rows
        .iter()
        .filter_map(|&i| seeds.get(i))
        .map(|s| s.to_bits())
        .collect();
    let finite: Vec<f64> = rows
        .iter()
        .map(|&i| vals[i])
        .filter(|v| v.is_finite())
        .collect();
    if finite.is_empty() {
        return (None, None, (!rows.is_empty()).then_some(n.len() as u64));
    }
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (Some(lo), Some(hi), Some(n.len() as u64))
}

/// The quantities of the spread columns: [`SPREAD_QUANTITIES`], then any other documented
/// organism quantity a `seed_spread` names.
fn spread_quantities(fronts: &[Artefacts]) -> Vec<String> {
    let mut qs: Vec<String> = SPREAD_QUANTITIES.iter().map(|s| s.to_string()).collect();
    for a in fronts {
        let Some(obj) = a
            .json
            .get("summary")
            .and_then(|s| s.get("seed_spread"))
            .and_then(Value::as_object)
        else {
            continue;
        };
        for key in obj.keys() {
            let q = OPTIMA
                .iter()
                .find_map(|(_, _, label)| key.strip_prefix(&format!("{label} ")));
            if let Some(q) = q {
                let known = field_doc("optima", &format!("{q}_seed_min")).is_some();
                if known && !qs.iter().any(|x| x == q) {
                    qs.push(q.to_string());
                }
            }
        }
    }
    qs
}

/// `optima`: the two optima of every Π(m), with the seed spread.
fn optima_table(fronts: &[Artefacts]) -> Result<Option<Table>, AuditError> {
    let qs = spread_quantities(fronts);
    let mut frames = Vec::new();
    for a in fronts {
        let Some(df) = a.frames.get("front") else {
            continue;
        };
        for opt in OPTIMA {
            let Some(row) = bool_col(df, opt.1).and_then(|f| f.iter().position(|&b| b)) else {
                continue;
            };
            let mut one = df.slice(row as i64, 1).drop_many(["u_opt", "cot_opt"]);
            one.with_column(Column::new("optimum".into(), [opt.0]))
                .map_err(other)?;
            one.with_column(Column::new("front_row".into(), [row as u64]))
                .map_err(other)?;
            let mut one = reorder(&one, &["m", "optimum", "front_row"])?;
            let mut n_seeds: u64 = 0;
            let mut cols = Vec::new();
            for q in &qs {
                let (lo, hi, n) = spread(a, opt, q);
                n_seeds = n_seeds.max(n.unwrap_or(0));
                cols.push(Column::new(format!("{q}_seed_min").into(), [lo]));
                cols.push(Column::new(format!("{q}_seed_max").into(), [hi]));
            }
            one.with_column(Column::new("n_seeds".into(), [n_seeds]))
                .map_err(other)?;
            for c in cols {
                one.with_column(c).map_err(other)?;
            }
            frames.push((a.spec.id.clone(), one));
        }
    }
    Ok(stack(&frames)?.map(|frame| Table {
        name: "optima",
        description: "the U-optimal (largest U) and COT-optimal (smallest COT) organism of each \
                      Pi(m), with the spread of that optimum over the seeds' own fronts",
        primary_key: vec!["m", "optimum"],
        frame,
        sources: sources(fronts.iter().filter(|a| a.frames.contains_key("front"))),
    }))
}

/// `seed_optima`: each seed's own optima, when stored.
fn seed_optima_table(fronts: &[Artefacts]) -> Result<Option<Table>, AuditError> {
    let with: Vec<&Artefacts> = fronts
        .iter()
        .filter(|a| a.frames.contains_key("seed_optima"))
        .collect();
    let frames: Vec<(String, DataFrame)> = with
        .iter()
        .map(|a| {
            reorder(&a.frames["seed_optima"], &["m", "optimum", "seed"])
                .map(|d| (a.spec.id.clone(), d))
        })
        .collect::<Result<_, _>>()?;
    Ok(stack(&frames)?.map(|frame| Table {
        name: "seed_optima",
        description: "each seed's own U-optimal and COT-optimal organism at each mass (the \
                      optima of the front of that seed's run alone)",
        primary_key: vec!["m", "optimum", "seed"],
        frame,
        sources: sources(with.iter().copied()),
    }))
}

/// `fits`, `similarity`: one frame of one instance.
fn single_table(
    of: &[Artefacts],
    frame: &str,
    name: &'static str,
    description: &'static str,
    primary_key: Vec<&'static str>,
) -> Option<Table> {
    let a = of.first()?;
    Some(Table {
        name,
        description,
        primary_key,
        frame: a.frames.get(frame)?.clone(),
        sources: sources([a]),
    })
}

/// `claims`: the report's `claims` frame with each claim's statement and numbers (from its
/// `report` JSON).
fn claims_table(report: &[Artefacts]) -> Result<Option<Table>, AuditError> {
    let Some(a) = report.first() else {
        return Ok(None);
    };
    let Some(df) = a.frames.get("claims") else {
        return Ok(None);
    };
    let ids = str_col(df, "id").ok_or_else(|| other("report's claims have no `id` column"))?;
    let by_id: BTreeMap<&str, &Value> = a
        .json
        .get("report")
        .and_then(|r| r.get("claims"))
        .and_then(Value::as_array)
        .map(|cs| {
            cs.iter()
                .filter_map(|c| Some((c.get("id")?.as_str()?, c)))
                .collect()
        })
        .unwrap_or_default();
    let statement: Vec<Option<String>> = ids
        .iter()
        .map(|i| {
            by_id
                .get(i.as_str())
                .and_then(|c| c.get("statement")?.as_str().map(str::to_string))
        })
        .collect();
    let numbers: Vec<Option<String>> = ids
        .iter()
        .map(|i| {
            by_id
                .get(i.as_str())
                .and_then(|c| c.get("numbers"))
                .map(canonical_json)
        })
        .collect();
    let mut frame = df.clone();
    frame
        .with_column(Column::new("statement".into(), statement))
        .map_err(other)?;
    frame
        .with_column(Column::new("numbers".into(), numbers))
        .map_err(other)?;
    Ok(Some(Table {
        name: "claims",
        description: "the reproduction report: one row per claim of the paper with the \
                      computed verdict",
        primary_key: vec!["id"],
        frame,
        sources: sources([a]),
    }))
}

/// Every table of `record` that its stages provide, and the reasons for those left out.
pub fn tables(store: &Store, record: &RunRecord) -> Result<(Vec<Table>, Vec<String>), AuditError> {
    let mut fronts = load_kind(store, record, "front")?;
    fronts.sort_by(|a, b| mass(a).total_cmp(&mass(b)));
    let allometry = load_kind(store, record, "allometry")?;
    let similarity = load_kind(store, record, "similarity")?;
    let report = load_kind(store, record, "report")?;
    let candidates: Vec<(&str, &str, Option<Table>)> = vec![
        ("fronts", "has no front instance", fronts_table(&fronts)?),
        ("optima", "has no front instance", optima_table(&fronts)?),
        (
            "seed_optima",
            "has no front instance with a seed_optima frame",
            seed_optima_table(&fronts)?,
        ),
        (
            "fits",
            "has no allometry instance",
            single_table(
                &allometry,
                "fits",
                "fits",
                "every allometric power law q = a m^b fitted to the optima, with its \
                 confidence interval",
                vec!["optimum", "quantity", "segment"],
            ),
        ),
        (
            "similarity",
            "has no similarity instance",
            single_table(
                &similarity,
                "matches",
                "similarity",
                "for each outline of a real swimmer, its best-matching optimal organism and \
                 their shape similarity S",
                vec!["outline"],
            ),
        ),
        ("claims", "has no report instance", claims_table(&report)?),
    ];
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    for (name, why, t) in candidates {
        match t {
            Some(t) => out.push(t),
            None => skipped.push(format!("{name}: run {} {why}", record.id)),
        }
    }
    Ok((out, skipped))
}

/// The Frictionless type of a column.
fn field_type(t: &DataType) -> &'static str {
    match t {
        DataType::Boolean => "boolean",
        DataType::String => "string",
        t if t.is_float() => "number",
        t if t.is_integer() => "integer",
        _ => "any",
    }
}

/// The Table Schema of `t`; a column the dictionary does not know is an error (the dictionary
/// must document every field).
fn schema(t: &Table) -> Result<Value, AuditError> {
    let mut fields = Vec::new();
    for c in t.frame.columns() {
        let name = c.name().to_string();
        let d = field_doc(t.name, &name).ok_or_else(|| {
            AuditError::Other(format!(
                "table {}: column `{name}` has no entry in the export's data dictionary \
                 (src/audit/export/fields.rs)",
                t.name
            ))
        })?;
        let mut f = Map::new();
        f.insert("name".into(), json!(name));
        f.insert("type".into(), json!(field_type(c.dtype())));
        if let Some(u) = d.unit {
            f.insert("unit".into(), json!(u));
        }
        f.insert("description".into(), json!(d.description));
        fields.push(Value::Object(f));
    }
    Ok(json!({
        "fields": fields,
        "primaryKey": t.primary_key,
        "missingValues": [""],
    }))
}

/// The provenance every file carries.
fn provenance(record: &RunRecord) -> Value {
    json!({
        "run_id": record.id,
        "started_utc": record.started_utc,
        "profile": record.profile,
        "config_hash": record.config_hash,
        "git_commit": record.git_commit,
        "git_dirty": record.git_dirty,
        "swimopt_version": record.swimopt_version,
    })
}

fn readme(record: &RunRecord, written: &[(Table, u64)]) -> String {
    let mut s = format!(
        "# swimopt results: run {}\n\n\
         Optimal shape and motion of undulatory swimmers (Tokić & Yue 2012, Proc. R. Soc. B \
         279:3065–3074), reproduced by swimopt {} (profile `{}`, git commit {}{}). Exported by \
         `swimopt export` from the artefact store; every file reads without swimopt.\n\n\
         | file | rows | what a row is |\n|---|---:|---|\n",
        record.id,
        record.swimopt_version,
        record.profile.as_deref().unwrap_or("-"),
        record.git_commit.as_deref().unwrap_or("unknown"),
        if record.git_dirty == Some(true) {
            ", with uncommitted changes"
        } else {
            ""
        }
    );
    for (t, _) in written {
        s.push_str(&format!(
            "| `{}.parquet` | {} | {} |\n",
            t.name,
            t.frame.height(),
            t.description
        ));
    }
    s.push_str(
        "\n`datapackage.json` (a Frictionless Data Package) gives every column's type, unit and \
         description. Column names of organism quantities are MODEL.md C20's (`U` [m/s], `COT`, \
         `L` [m], `mu_max` …); masses `m` are in kg. Missing values are null; a quantity the \
         model could not compute is NaN.\n\n\
         Provenance: each Parquet file's key-value metadata holds `swimopt.run_id` and \
         `swimopt.sources` (instance id → fingerprint of every stored instance it was read \
         from); `datapackage.json` repeats them. `swimopt provenance` and `swimopt verify` \
         trace a fingerprint back to its data files and seeds in the store that made it.\n\n\
         ```python\nimport polars as pl\n\
         optima = pl.read_parquet(\"optima.parquet\")\n\
         print(optima.filter(pl.col(\"optimum\") == \"U\").select(\"m\", \"U\", \"U_seed_min\", \"U_seed_max\", \"L\"))\n\
         ```\n",
    );
    s
}

/// Write the tables of `record` into `dir` (created if needed; files of an earlier export
/// there are replaced).
pub fn export(store: &Store, record: &RunRecord, dir: &Path) -> Result<ExportSummary, AuditError> {
    let (tables, skipped) = tables(store, record)?;
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let prov = provenance(record);
    let mut written = Vec::new();
    let mut resources = Vec::new();
    let mut all_sources: BTreeMap<String, String> = BTreeMap::new();
    for t in tables {
        let schema = schema(&t)?;
        let kv = vec![
            ("swimopt.run_id".to_string(), record.id.clone()),
            ("swimopt.table".to_string(), t.name.to_string()),
            (
                "swimopt.sources".to_string(),
                canonical_json(&json!(t.sources)),
            ),
            ("swimopt.provenance".to_string(), canonical_json(&prov)),
        ];
        let bytes = parquet_bytes(&t.frame, Some(kv)).map_err(other)?;
        let file = format!("{}.parquet", t.name);
        let path: PathBuf = dir.join(&file);
        crate::pipeline::store::write_atomic(&path, &bytes)?;
        all_sources.extend(t.sources.clone());
        resources.push(json!({
            "name": t.name,
            "type": "table",
            "path": file,
            "format": "parquet",
            "mediatype": "application/vnd.apache.parquet",
            "hash": format!("sha256:{}", sha256_hex(&bytes)),
            "description": t.description,
            "schema": schema,
            "swimopt": {"run_id": record.id, "sources": t.sources},
        }));
        written.push((t, bytes.len() as u64));
    }
    let package = json!({
        "$schema": "https://datapackage.org/profiles/2.0/datapackage.json",
        "name": format!("swimopt-{}", record.id.to_ascii_lowercase()),
        "title": format!("swimopt results of run {}", record.id),
        "description": "Optimal shape and motion of undulatory swimming organisms over body \
                        mass (Tokić & Yue 2012), reproduced by swimopt: the optimal populations \
                        Pi(m), their U- and COT-optimal organisms with the seed spread, the \
                        allometric fits, shape similarity to real swimmers and the reproduction \
                        report's verdicts.",
        "created": record.started_utc,
        "sources": [{
            "title": "Tokić G., Yue D. K. P. (2012) Optimal shape and motion of undulatory \
                      swimming organisms. Proc. R. Soc. B 279:3065-3074",
            "path": "https://doi.org/10.1098/rspb.2012.0057",
        }],
        "resources": resources,
        "swimopt": {
            "run": prov,
            "instances": all_sources,
        },
    });
    let mut text = serde_json::to_string_pretty(&package).map_err(other)?;
    text.push('\n');
    let p = dir.join("datapackage.json");
    crate::pipeline::store::write_atomic(&p, text.as_bytes())?;
    let p = dir.join("README.md");
    crate::pipeline::store::write_atomic(&p, readme(record, &written).as_bytes())?;
    let mut files: Vec<String> = written
        .iter()
        .map(|(t, _)| format!("{}.parquet", t.name))
        .collect();
    files.extend(["datapackage.json".to_string(), "README.md".to_string()]);
    Ok(ExportSummary {
        tables: written
            .iter()
            .map(|(t, _)| (t.name.to_string(), t.frame.height()))
            .collect(),
        skipped,
        files,
    })
}
