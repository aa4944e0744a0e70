//! Results people can use (issue 24): `swimopt show`, `swimopt export` read back against the
//! store, the HTML pages' structure (parsed with html5ever: every figure present, every link
//! resolving, no external URL), and, opt-in (`make test-browser`), both pages rendered in a
//! real headless Chromium driven over the DevTools protocol.
//!
//! The study runs once per test process under the `test` profile in a temporary project (its
//! figures go to that project's `figures/`, never the repository's).

use polars::prelude::*;
use serde_json::{json, Value};
use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use swimopt::audit::export::export;
use swimopt::pipeline::fingerprint::{sha256_hex, FingerprintParts};
use swimopt::pipeline::record::{
    read_records, write_record, InstanceStatus, RecordEntry, RunRecord,
};
use swimopt::pipeline::stage::{InstanceSpec, Outputs};
use swimopt::pipeline::store::{parquet_metadata, read_parquet, BuildInfo, Store};

const BIN: &str = env!("CARGO_BIN_EXE_swimopt");

/// A fresh directory below the target's temporary directory.
fn scratch(name: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR"));
    static CLEAN: OnceLock<()> = OnceLock::new();
    CLEAN.get_or_init(|| {
        // Directories of earlier test processes that have ended.
        for e in fs::read_dir(root).into_iter().flatten().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some(pid) = name.strip_prefix("results-") {
                if !Path::new("/proc").join(pid).exists() {
                    let _ = fs::remove_dir_all(e.path());
                }
            }
        }
    });
    let d = root
        .join(format!("results-{}", std::process::id()))
        .join(name);
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn copy_dir(src: &Path, dst: &Path) {
    fs::create_dir_all(dst).unwrap();
    for e in fs::read_dir(src).unwrap().flatten() {
        let to = dst.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to);
        } else {
            fs::copy(e.path(), &to).unwrap();
        }
    }
}

/// A project with the repository's pipeline.yaml and data/.
fn project(name: &str) -> PathBuf {
    let d = scratch(name);
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    fs::copy(repo.join("pipeline.yaml"), d.join("pipeline.yaml")).unwrap();
    copy_dir(&repo.join("data"), &d.join("data"));
    d
}

fn swimopt(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(dir)
        .args(args)
        .env_remove("SWIMOPT_TEST_CODE_SALT")
        .output()
        .unwrap()
}

/// Run and expect exit status `code`; stdout.
fn expect(dir: &Path, args: &[&str], code: i32) -> String {
    let o = swimopt(dir, args);
    assert_eq!(
        o.status.code(),
        Some(code),
        "swimopt {args:?}:\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// The whole study under the `test` profile, run once.
fn study() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = project("study");
        expect(&d, &["run", "--profile", "test", "-q"], 0);
        d
    })
}

fn latest(dir: &Path) -> RunRecord {
    let (mut r, _) = read_records(&Store::at(&dir.join(".swimopt")));
    r.retain(|r| r.command == "run");
    r.pop().unwrap()
}

fn entry<'a>(r: &'a RunRecord, id: &str) -> &'a RecordEntry {
    r.instances.iter().find(|e| e.id == id).unwrap()
}

fn stored_frame(dir: &Path, fp: &str, name: &str) -> DataFrame {
    let p = dir
        .join(".swimopt/objects")
        .join(fp)
        .join(format!("{name}.parquet"));
    read_parquet(&fs::read(p).unwrap()).unwrap()
}

fn f64s(df: &DataFrame, c: &str) -> Vec<f64> {
    df.column(c)
        .unwrap()
        .cast(&DataType::Float64)
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect()
}

fn strs(df: &DataFrame, c: &str) -> Vec<String> {
    df.column(c)
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or("").to_string())
        .collect()
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

// ---------------------------------------------------------------------------------------------
// swimopt show

#[test]
fn show_lists_an_instance_and_prints_its_artefacts_in_every_format() {
    let d = study();
    let r = latest(d);
    let fp = entry(&r, "front[m=1]").fingerprint.clone().unwrap();
    let listing = expect(d, &["show", "front[m=1]"], 0);
    assert!(listing.contains(&fp), "{listing}");
    let front = stored_frame(d, &fp, "front");
    let line = listing.lines().find(|l| l.starts_with("front ")).unwrap();
    let cells: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(cells[1], "table");
    assert_eq!(cells[2], front.height().to_string());
    assert_eq!(cells[3], front.width().to_string());
    let stored = d.join(".swimopt/objects").join(&fp).join("front.parquet");
    assert_eq!(cells[4], fs::metadata(&stored).unwrap().len().to_string());
    assert_eq!(cells[5], sha256_hex(&fs::read(&stored).unwrap()));
    assert!(listing
        .lines()
        .any(|l| l.starts_with("summary ") && l.contains(" json ")));

    // CSV (the default): header = the columns, every number reads back bit for bit.
    let csv = expect(d, &["show", "front[m=1]", "front"], 0);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let names: Vec<String> = front
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    assert_eq!(header, names);
    let u_col = header.iter().position(|h| *h == "U").unwrap();
    let u: Vec<f64> = lines
        .map(|l| l.split(',').nth(u_col).unwrap().parse().unwrap())
        .collect();
    assert!(same_bits(&u, &f64s(&front, "U")));

    // JSON records, by fingerprint prefix; a JSON document; the stored path.
    let text = expect(d, &["show", &fp[..10], "front", "--format", "json"], 0);
    let js: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(js.as_array().unwrap().len(), front.height());
    // Keys in column order, not sorted.
    let first = text.lines().nth(1).unwrap();
    let at: Vec<usize> = names
        .iter()
        .map(|n| first.find(&format!("\"{n}\": ")).unwrap())
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{first}");
    assert_eq!(
        js[0]["U"].as_f64().unwrap().to_bits(),
        f64s(&front, "U")[0].to_bits()
    );
    let summary: Value =
        serde_json::from_str(&expect(d, &["show", "front[m=1]", "summary"], 0)).unwrap();
    assert_eq!(summary["size"].as_u64().unwrap() as usize, front.height());
    let path = expect(d, &["show", "front[m=1]", "front.parquet", "--path"], 0);
    assert_eq!(
        fs::canonicalize(d.join(path.trim())).unwrap(),
        fs::canonicalize(&stored).unwrap()
    );
    // A kind with one instance; a published file's bytes.
    assert!(expect(d, &["show", "allometry"], 0).contains("fits"));
    let png = swimopt(d, &["show", "fig2", "figures/fig2.png"]).stdout;
    assert_eq!(png, fs::read(d.join("figures/fig2.png")).unwrap());

    // Errors name what exists (exit 2).
    let o = swimopt(d, &["show", "front[m=2]"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `front[m=1]`"));
    let o = swimopt(d, &["show", "front"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("front[m=0.01], front[m=1]"));
    let o = swimopt(d, &["show", "front[m=1]", "nope"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("it has: front, summary"));
    let o = swimopt(d, &["show", "front[m=1]", "summary", "--format", "csv"]);
    assert_eq!(o.status.code(), Some(2));
    let o = swimopt(d, &["show", "front[m=1]", "--run", "nosuchrun"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn show_ends_quietly_on_a_closed_pipe() {
    let d = study();
    let mut child = Command::new(BIN)
        .current_dir(d)
        .args(["show", "fig2", "figures/fig2.png"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(o.status.signal(), Some(libc::SIGPIPE), "{:?}", o.status);
}

// ---------------------------------------------------------------------------------------------
// swimopt export

fn read_export(dir: &Path, name: &str) -> (DataFrame, BTreeMap<String, String>) {
    let bytes = fs::read(dir.join(format!("{name}.parquet"))).unwrap();
    (
        read_parquet(&bytes).unwrap(),
        parquet_metadata(&bytes).unwrap(),
    )
}

#[test]
fn export_reads_back_against_the_store() {
    let d = study();
    let r = latest(d);
    let out = scratch("export");
    expect(d, &["export", out.to_str().unwrap()], 0);
    let fronts: Vec<&RecordEntry> = r.instances.iter().filter(|e| e.kind == "front").collect();
    assert_eq!(fronts.len(), 2);
    let fp = |id: &str| entry(&r, id).fingerprint.clone().unwrap();

    // Every file carries the run id and its sources' fingerprints.
    let pkg: Value =
        serde_json::from_str(&fs::read_to_string(out.join("datapackage.json")).unwrap()).unwrap();
    let names: Vec<&str> = pkg["resources"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .filter(|n| *n != "seed_optima")
        .collect();
    // (`seed_optima` too once the front stage stores it: tested on synthetic fronts below.)
    assert_eq!(names, ["fronts", "optima", "fits", "similarity", "claims"]);
    for res in pkg["resources"].as_array().unwrap() {
        let name = res["name"].as_str().unwrap();
        let bytes = fs::read(out.join(res["path"].as_str().unwrap())).unwrap();
        assert_eq!(res["hash"], json!(format!("sha256:{}", sha256_hex(&bytes))));
        let (df, kv) = read_export(&out, name);
        assert_eq!(kv["swimopt.run_id"], r.id);
        let sources: BTreeMap<String, String> =
            serde_json::from_str(&kv["swimopt.sources"]).unwrap();
        assert!(!sources.is_empty());
        for (id, f) in &sources {
            assert_eq!(*f, fp(id), "{name}: {id}");
        }
        assert_eq!(res["swimopt"]["sources"], json!(sources));
        assert_eq!(res["swimopt"]["run_id"], json!(r.id));
        // The schema lists every column in order, each with a type and a description, and a
        // unit for every organism quantity.
        let fields = res["schema"]["fields"].as_array().unwrap();
        let cols: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|n| n.to_string())
            .collect();
        let listed: Vec<&str> = fields.iter().map(|f| f["name"].as_str().unwrap()).collect();
        assert_eq!(listed, cols, "{name}");
        for (f, c) in fields.iter().zip(df.columns()) {
            let ty = f["type"].as_str().unwrap();
            let want = match c.dtype() {
                DataType::Float64 => "number",
                DataType::Boolean => "boolean",
                DataType::String => "string",
                _ => "integer",
            };
            assert_eq!(ty, want, "{name}.{}", c.name());
            assert!(f["description"].as_str().is_some_and(|s| s.len() > 5));
        }
        for q in ["U", "COT", "L", "mu_max", "m"] {
            if let Some(f) = fields.iter().find(|f| f["name"] == q) {
                assert!(f["unit"].is_string(), "{name}.{q} has no unit");
            }
        }
    }
    assert_eq!(pkg["swimopt"]["run"]["run_id"], json!(r.id));

    // fronts: every organism of every Π(m), values as stored.
    let (all, _) = read_export(&out, "fronts");
    let mut rows = 0;
    for e in &fronts {
        let f = stored_frame(d, e.fingerprint.as_deref().unwrap(), "front");
        let m = f64s(&f, "m")[0];
        let mine: Vec<usize> = f64s(&all, "m")
            .iter()
            .enumerate()
            .filter(|(_, x)| x.to_bits() == m.to_bits())
            .map(|(i, _)| i)
            .collect();
        assert_eq!(mine.len(), f.height());
        let rows_of = |c: &str| -> Vec<f64> { mine.iter().map(|&i| f64s(&all, c)[i]).collect() };
        for c in ["U", "COT", "L", "Re", "C0", "viol_max"] {
            assert!(same_bits(&rows_of(c), &f64s(&f, c)), "{} {c}", e.id);
        }
        assert_eq!(
            rows_of("front_row"),
            (0..f.height()).map(|i| i as f64).collect::<Vec<_>>()
        );
        rows += f.height();
    }
    assert_eq!(all.height(), rows);

    // optima: the flagged rows of each front; no seed spread is stored by this front stage
    // unless it writes seed_optima, and then the spread columns are filled.
    let (opt, _) = read_export(&out, "optima");
    assert_eq!(opt.height(), 4);
    for e in &fronts {
        let f = stored_frame(d, e.fingerprint.as_deref().unwrap(), "front");
        let m = f64s(&f, "m")[0];
        for (which, flag) in [("U", "u_opt"), ("COT", "cot_opt")] {
            let row = f
                .column(flag)
                .unwrap()
                .bool()
                .unwrap()
                .iter()
                .position(|b| b == Some(true))
                .unwrap();
            let i = (0..opt.height())
                .find(|&i| {
                    f64s(&opt, "m")[i].to_bits() == m.to_bits() && strs(&opt, "optimum")[i] == which
                })
                .unwrap();
            for c in ["U", "COT", "L", "T", "mu_max"] {
                assert_eq!(f64s(&opt, c)[i].to_bits(), f64s(&f, c)[row].to_bits());
            }
            assert_eq!(f64s(&opt, "front_row")[i], row as f64);
        }
    }
    assert!(opt.column("U_seed_min").is_ok() && opt.column("n_seeds").is_ok());

    // fits, similarity, claims: the stored frames, column for column.
    let (fits, _) = read_export(&out, "fits");
    assert!(fits.equals_missing(&stored_frame(d, &fp("allometry"), "fits")));
    let (sim, _) = read_export(&out, "similarity");
    assert!(sim.equals_missing(&stored_frame(d, &fp("similarity"), "matches")));
    let (claims, _) = read_export(&out, "claims");
    let stored = stored_frame(d, &fp("report"), "claims");
    assert_eq!(strs(&claims, "id"), strs(&stored, "id"));
    assert_eq!(strs(&claims, "verdict"), strs(&stored, "verdict"));
    let report: Value =
        serde_json::from_str(&fs::read_to_string(d.join("figures/report.json")).unwrap()).unwrap();
    assert_eq!(
        strs(&claims, "statement")[0],
        report["claims"][0]["statement"].as_str().unwrap()
    );
    let readme = fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains(&r.id) && readme.contains("optima.parquet"));
}

// A synthetic store: fronts with and without `seed_optima` and `seed_spread` (CONTEXT.md
// interface 2), exported through the library.

fn front_frame(m: f64, u: &[f64], cot: &[f64], l: &[f64]) -> DataFrame {
    let n = u.len();
    let u_opt: Vec<bool> = (0..n).map(|i| i == n - 1).collect();
    let cot_opt: Vec<bool> = (0..n).map(|i| i == 0).collect();
    DataFrame::new_infer_height(vec![
        Column::new("seed".into(), vec![1u64; n]),
        Column::new("m".into(), vec![m; n]),
        Column::new("L".into(), l.to_vec()),
        Column::new("U".into(), u.to_vec()),
        Column::new("COT".into(), cot.to_vec()),
        Column::new("feasible".into(), vec![true; n]),
        Column::new("u_opt".into(), u_opt),
        Column::new("cot_opt".into(), cot_opt),
    ])
    .unwrap()
}

fn seed_optima_frame(m: f64, rows: &[(u64, &str, f64, f64)]) -> DataFrame {
    DataFrame::new_infer_height(vec![
        Column::new("seed".into(), rows.iter().map(|r| r.0).collect::<Vec<_>>()),
        Column::new("m".into(), vec![m; rows.len()]),
        Column::new("U".into(), rows.iter().map(|r| r.2).collect::<Vec<_>>()),
        Column::new("COT".into(), rows.iter().map(|r| r.3).collect::<Vec<_>>()),
        Column::new(
            "optimum".into(),
            rows.iter().map(|r| r.1).collect::<Vec<_>>(),
        ),
    ])
    .unwrap()
}

fn commit(store: &Store, m: f64, outputs: Outputs) -> RecordEntry {
    let spec = InstanceSpec::new("front", &[("m", swimopt::config::mass_label(m))]).value("m", m);
    let parts = FingerprintParts {
        engine: 1,
        kind: "front".into(),
        params: spec.params.clone().into_iter().collect(),
        seed: None,
        inputs: BTreeMap::new(),
        code: BTreeMap::new(),
        data: BTreeMap::new(),
    };
    let fp = parts.hash();
    let lock = store
        .lock_instance(&fp, &std::sync::atomic::AtomicBool::new(false))
        .unwrap()
        .unwrap();
    let build = BuildInfo {
        swimopt_version: "test".into(),
        git_commit: None,
        wall_s: 0.0,
        cpu_s: 0.0,
        evaluations: 0,
        host: "test".into(),
        created_unix: 0,
    };
    let man = store.commit(&lock, &spec, &parts, &outputs, build).unwrap();
    RecordEntry {
        id: spec.id.clone(),
        kind: "front".into(),
        status: InstanceStatus::Executed,
        fingerprint: Some(fp),
        parts: Some(parts),
        artefacts: man.artefacts.clone(),
        reasons: Vec::new(),
        error: None,
        wall_s: 0.0,
        cpu_s: 0.0,
        evaluations: 0,
    }
}

fn synthetic_run(store: &Store, entries: Vec<RecordEntry>) -> RunRecord {
    let r = RunRecord {
        format: 1,
        id: "20260101T000000.000Z-00000001".into(),
        command: "run".into(),
        started_utc: "2026-01-01T00:00:00Z".into(),
        wall_s: 0.0,
        status: "ok".into(),
        profile: Some("synthetic".into()),
        config_file: "pipeline.yaml".into(),
        config_hash: "0".repeat(64),
        code_fingerprints: BTreeMap::new(),
        swimopt_version: "test".into(),
        git_commit: None,
        git_dirty: None,
        host: "test".into(),
        jobs: 1,
        instances: entries,
    };
    write_record(store, &r).unwrap();
    r
}

fn col_at(df: &DataFrame, c: &str, m: f64, opt: &str) -> Option<f64> {
    let i = (0..df.height()).find(|&i| f64s(df, "m")[i] == m && strs(df, "optimum")[i] == opt)?;
    df.column(c)
        .unwrap()
        .cast(&DataType::Float64)
        .unwrap()
        .f64()
        .unwrap()
        .get(i)
}

#[test]
fn export_carries_the_seed_spread_of_fronts_that_store_it() {
    let dir = scratch("synthetic");
    let store = Store::open(&dir.join("store")).unwrap();
    // m = 1: a seed_spread in the summary (it wins) and seed_optima.
    let spread = json!({
        "U-optimal U": {"min": 0.8, "max": 1.2, "n_seeds": 3},
        "COT-optimal COT": {"min": 0.2, "max": 0.25, "n_seeds": 3},
        "U-optimal L": {"min": 0.3, "max": 0.35, "n_seeds": 3},
    });
    let a = commit(
        &store,
        1.0,
        Outputs::default()
            .frame(
                "front",
                front_frame(1.0, &[0.5, 1.0], &[0.21, 0.4], &[0.3, 0.33]),
            )
            .frame(
                "seed_optima",
                seed_optima_frame(
                    1.0,
                    &[
                        (1, "U", 1.0, 0.4),
                        (1, "COT", 0.5, 0.21),
                        (2, "U", 0.9, 0.38),
                    ],
                ),
            )
            .json(
                "summary",
                json!({"m": 1.0, "size": 2, "seed_spread": spread}),
            ),
    );
    // m = 10: seed_optima only: the spread is computed from it.
    let b = commit(
        &store,
        10.0,
        Outputs::default()
            .frame(
                "front",
                front_frame(10.0, &[1.0, 2.0, 3.0], &[0.1, 0.2, 0.3], &[1.0, 1.1, 1.2]),
            )
            .frame(
                "seed_optima",
                seed_optima_frame(
                    10.0,
                    &[
                        (1, "U", 3.0, 0.3),
                        (2, "U", 2.5, 0.28),
                        (3, "U", f64::NAN, 0.2),
                        (1, "COT", 1.0, 0.1),
                        (2, "COT", 1.1, 0.12),
                    ],
                ),
            )
            .json("summary", json!({"m": 10.0, "size": 3})),
    );
    // m = 100: neither.
    let c = commit(
        &store,
        100.0,
        Outputs::default()
            .frame("front", front_frame(100.0, &[4.0], &[0.05], &[2.0]))
            .json("summary", json!({"m": 100.0, "size": 1})),
    );
    let run = synthetic_run(&store, vec![c, a, b]);
    let out = dir.join("export");
    let s = export(&store, &run, &out).unwrap();
    assert_eq!(
        s.tables,
        [
            ("fronts".to_string(), 6),
            ("optima".into(), 6),
            ("seed_optima".into(), 8)
        ]
    );
    assert_eq!(s.skipped.len(), 3, "{:?}", s.skipped);
    let (opt, kv) = read_export(&out, "optima");
    // Ascending mass; from the summary where it has the key, else from seed_optima.
    assert_eq!(f64s(&opt, "m"), [1.0, 1.0, 10.0, 10.0, 100.0, 100.0]);
    assert_eq!(col_at(&opt, "U_seed_min", 1.0, "U"), Some(0.8));
    assert_eq!(col_at(&opt, "U_seed_max", 1.0, "U"), Some(1.2));
    assert_eq!(col_at(&opt, "L_seed_max", 1.0, "U"), Some(0.35));
    assert_eq!(col_at(&opt, "COT_seed_min", 1.0, "COT"), Some(0.2));
    assert_eq!(col_at(&opt, "n_seeds", 1.0, "U"), Some(3.0));
    // Not in the summary's seed_spread: from seed_optima (seed 1 and 2 at the U end).
    assert_eq!(col_at(&opt, "COT_seed_max", 1.0, "U"), Some(0.4));
    assert_eq!(col_at(&opt, "U_seed_min", 10.0, "U"), Some(2.5));
    assert_eq!(col_at(&opt, "U_seed_max", 10.0, "U"), Some(3.0));
    assert_eq!(col_at(&opt, "n_seeds", 10.0, "U"), Some(3.0));
    assert_eq!(col_at(&opt, "COT_seed_min", 10.0, "COT"), Some(0.1));
    assert_eq!(col_at(&opt, "COT_seed_max", 10.0, "COT"), Some(0.12));
    assert_eq!(col_at(&opt, "n_seeds", 10.0, "COT"), Some(2.0));
    // No spread stored: null, not zero.
    assert_eq!(col_at(&opt, "U_seed_min", 100.0, "U"), None);
    assert_eq!(col_at(&opt, "n_seeds", 100.0, "COT"), Some(0.0));
    assert_eq!(col_at(&opt, "U", 100.0, "U"), Some(4.0));
    assert_eq!(kv["swimopt.run_id"], run.id);
    let (so, _) = read_export(&out, "seed_optima");
    assert_eq!(&so.get_column_names()[..3], ["m", "optimum", "seed"]);
    let pkg: Value =
        serde_json::from_str(&fs::read_to_string(out.join("datapackage.json")).unwrap()).unwrap();
    let fields = &pkg["resources"][1]["schema"]["fields"];
    let u_min = fields
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == "U_seed_min")
        .unwrap();
    assert_eq!(u_min["unit"], "m/s");
    // Without seed_optima anywhere, no seed_optima table and the spread columns are null.
    let dir2 = scratch("synthetic-bare");
    let store2 = Store::open(&dir2.join("store")).unwrap();
    let e = commit(
        &store2,
        1.0,
        Outputs::default()
            .frame(
                "front",
                front_frame(1.0, &[1.0, 2.0], &[0.1, 0.2], &[0.3, 0.4]),
            )
            .json("summary", json!({"m": 1.0})),
    );
    let run2 = synthetic_run(&store2, vec![e]);
    let s2 = export(&store2, &run2, &dir2.join("export")).unwrap();
    assert_eq!(
        s2.tables.iter().map(|t| t.0.as_str()).collect::<Vec<_>>(),
        ["fronts", "optima"]
    );
    assert!(!dir2.join("export/seed_optima.parquet").exists());
    let (o2, _) = read_export(&dir2.join("export"), "optima");
    assert_eq!(o2.column("U_seed_max").unwrap().null_count(), 2);
}

// ---------------------------------------------------------------------------------------------
// HTML structure, with html5ever's tokenizer.

#[derive(Debug, Clone)]
struct Element {
    name: String,
    attrs: BTreeMap<String, String>,
    /// (name, id) of every open ancestor, outermost first.
    ancestors: Vec<(String, String)>,
}

#[derive(Debug, Default)]
struct Scan {
    elements: Vec<Element>,
    errors: Vec<String>,
    /// Text inside `<style>`.
    style: String,
}

impl Scan {
    fn all(&self, name: &str) -> Vec<&Element> {
        self.elements.iter().filter(|e| e.name == name).collect()
    }
    fn ids(&self) -> BTreeSet<&str> {
        self.elements
            .iter()
            .filter_map(|e| e.attrs.get("id").map(String::as_str))
            .collect()
    }
    fn inside<'a>(&'a self, name: &str, ancestor_id: &str) -> Vec<&'a Element> {
        self.elements
            .iter()
            .filter(|e| e.name == name && e.ancestors.iter().any(|(_, id)| id == ancestor_id))
            .collect()
    }
}

#[derive(Default)]
struct Sink {
    scan: RefCell<Scan>,
    open: RefCell<Vec<(String, String)>>,
}

const VOID: [&str; 13] = [
    "area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track",
    "wbr",
];

impl html5ever::tokenizer::TokenSink for Sink {
    type Handle = ();
    fn process_token(
        &self,
        token: html5ever::tokenizer::Token,
        line: u64,
    ) -> html5ever::tokenizer::TokenSinkResult<()> {
        use html5ever::tokenizer::{TagKind, Token};
        let mut scan = self.scan.borrow_mut();
        let mut open = self.open.borrow_mut();
        match token {
            Token::TagToken(t) => {
                let name = t.name.to_string();
                match t.kind {
                    TagKind::StartTag => {
                        let attrs: BTreeMap<String, String> = t
                            .attrs
                            .iter()
                            .map(|a| {
                                let n = match &a.name.prefix {
                                    Some(p) => format!("{p}:{}", a.name.local),
                                    None => a.name.local.to_string(),
                                };
                                (n, a.value.to_string())
                            })
                            .collect();
                        let id = attrs.get("id").cloned().unwrap_or_default();
                        scan.elements.push(Element {
                            name: name.clone(),
                            attrs,
                            ancestors: open.clone(),
                        });
                        if !t.self_closing && !VOID.contains(&name.as_str()) {
                            open.push((name, id));
                        }
                    }
                    TagKind::EndTag => match open.pop() {
                        Some((n, _)) if n == name => {}
                        other => scan
                            .errors
                            .push(format!("line {line}: </{name}> closes {other:?}")),
                    },
                }
            }
            Token::CharacterTokens(s) if open.last().is_some_and(|(n, _)| n == "style") => {
                scan.style.push_str(&s);
            }
            Token::ParseError(e) => scan.errors.push(format!("line {line}: {e}")),
            _ => {}
        }
        html5ever::tokenizer::TokenSinkResult::Continue
    }
}

fn scan_html(html: &str) -> Scan {
    use html5ever::tendril::StrTendril;
    use html5ever::tokenizer::{BufferQueue, Tokenizer, TokenizerOpts};
    let input = BufferQueue::default();
    input.push_back(StrTendril::from_slice(html));
    let tok = Tokenizer::new(Sink::default(), TokenizerOpts::default());
    let _ = tok.feed(&input);
    tok.end();
    let mut scan = tok.sink.scan.take();
    let open = tok.sink.open.take();
    if !open.is_empty() {
        scan.errors.push(format!("unclosed at the end: {open:?}"));
    }
    scan
}

/// A self-contained page: parses without an error, every element closed, every local link
/// resolving (anchors to ids, files relative to the page), no external URL, script, frame or
/// style sheet.
fn check_self_contained(page: &Path, scan: &Scan) {
    assert!(
        scan.errors.is_empty(),
        "{}: {:?}",
        page.display(),
        &scan.errors[..scan.errors.len().min(5)]
    );
    let ids = scan.ids();
    assert_eq!(
        ids.len(),
        scan.elements
            .iter()
            .filter(|e| e.attrs.contains_key("id"))
            .count(),
        "duplicate ids"
    );
    for bad in ["script", "iframe", "link", "object", "embed", "base"] {
        assert!(scan.all(bad).is_empty(), "{}: has <{bad}>", page.display());
    }
    assert!(!scan.style.contains("url(") && !scan.style.contains("@import"));
    let dir = page.parent().unwrap();
    for e in &scan.elements {
        for (k, v) in &e.attrs {
            if k == "xmlns" || k.starts_with("xmlns:") {
                continue;
            }
            let lower = v.to_ascii_lowercase();
            assert!(
                !lower.contains("http://")
                    && !lower.contains("https://")
                    && !lower.starts_with("//"),
                "{}: external URL in <{} {k}=\"{v}\">",
                page.display(),
                e.name
            );
            if matches!(k.as_str(), "href" | "src" | "xlink:href") {
                if let Some(anchor) = v.strip_prefix('#') {
                    assert!(ids.contains(anchor), "{}: no id `{anchor}`", page.display());
                } else {
                    assert!(!v.contains(':'), "{}: non-local link {v}", page.display());
                    assert!(
                        dir.join(v).is_file(),
                        "{}: {v} does not resolve",
                        page.display()
                    );
                }
            }
        }
    }
}

#[test]
fn index_html_shows_every_figure_claim_and_instance_and_is_self_contained() {
    let d = study();
    let r = latest(d);
    let page = d.join("figures/index.html");
    let html = fs::read_to_string(&page).unwrap();
    let scan = scan_html(&html);
    check_self_contained(&page, &scan);
    // Every figure: its inline SVG (with its drawing, without the embedded metadata), its
    // linked PNG, SVG and sidecar, its caption and provenance.
    let figures: Vec<&RecordEntry> = r
        .instances
        .iter()
        .filter(|e| swimopt::figures::readme::FIGURE_KINDS.contains(&e.kind.as_str()))
        .collect();
    assert_eq!(figures.len(), 9);
    let fig_elements = scan.all("figure");
    assert_eq!(fig_elements.len(), figures.len());
    for e in &figures {
        let id = format!("fig-{}", e.kind);
        let svgs = scan.inside("svg", &id);
        assert!(!svgs.is_empty(), "{id}: no inline SVG");
        assert!(
            scan.inside("path", &id).len()
                + scan.inside("circle", &id).len()
                + scan.inside("polyline", &id).len()
                > 5
        );
        assert!(scan.inside("metadata", &id).is_empty());
        let hrefs: BTreeSet<&str> = scan
            .inside("a", &id)
            .iter()
            .filter_map(|a| a.attrs.get("href").map(String::as_str))
            .collect();
        for f in [
            format!("{}.png", e.kind),
            format!("{}.svg", e.kind),
            format!("{}.provenance.json", e.kind),
        ] {
            assert!(hrefs.contains(f.as_str()), "{id}: no link to {f}");
        }
        let fp = e.fingerprint.as_deref().unwrap();
        let start = html.find(&format!("id=\"{id}\"")).unwrap();
        let end = html[start..].find("</figure>").unwrap() + start;
        let block = &html[start..end];
        assert!(block.contains(fp), "{id}: no fingerprint");
        assert!(
            block.contains(&r.id) && block.contains(r.git_commit.as_deref().unwrap_or("unknown"))
        );
        let caption: Value = serde_json::from_str(
            &fs::read_to_string(d.join(".swimopt/objects").join(fp).join("caption.json")).unwrap(),
        )
        .unwrap();
        let title = caption["title"].as_str().unwrap();
        assert!(
            block.contains(&swimopt::figures::html::text(title)),
            "{id}: no title"
        );
    }
    // Every claim of the report, with its verdict.
    let report: Value =
        serde_json::from_str(&fs::read_to_string(d.join("figures/report.json")).unwrap()).unwrap();
    let claims = report["claims"].as_array().unwrap();
    let rows: Vec<&Element> = scan
        .all("tr")
        .into_iter()
        .filter(|t| t.attrs.get("id").is_some_and(|i| i.starts_with("claim-")))
        .collect();
    assert_eq!(rows.len(), claims.len());
    for c in claims {
        let v = c["verdict"].as_str().unwrap();
        let id = c["id"].as_str().unwrap();
        let start = html
            .find(&format!(
                "id=\"{}\"",
                swimopt::figures::html::anchor("claim-", id)
            ))
            .unwrap();
        let row = &html[start..start + html[start..].find("</tr>").unwrap()];
        assert!(row.contains(&format!("v-{v}")), "claim {id}");
    }
    // The run summary and every instance of the DAG.
    assert!(
        html.contains(&r.id) && html.contains("model evaluations") && html.contains("CPU time")
    );
    for e in &r.instances {
        assert!(
            scan.ids()
                .contains(swimopt::figures::html::anchor("i-", &e.id).as_str()),
            "{}",
            e.id
        );
    }
    assert_eq!(
        scan.inside("rect", "dag").len(),
        r.instances
            .iter()
            .map(|e| &e.kind)
            .collect::<BTreeSet<_>>()
            .len()
    );
}

#[test]
fn a_partial_run_leaves_index_html_alone() {
    let d = project("partial");
    expect(
        &d,
        &["run", "--profile", "test", "-q", "--only", "figs4"],
        0,
    );
    assert!(d.join("figures/figs4.png").is_file());
    assert!(!d.join("figures/index.html").exists());
}

/// A second run of the study with the muscle stress F0 lowered (it moves mu_max, so Fig. 2's
/// drawing changes), in a copy of the study's project.
fn changed_study() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = scratch("changed");
        copy_dir(study(), &d);
        let yaml = fs::read_to_string(d.join("pipeline.yaml")).unwrap();
        let changed = yaml.replacen("  F0: 150000.0 ", "  F0: 120000.0 ", 1);
        assert_ne!(yaml, changed);
        fs::write(d.join("pipeline.yaml"), changed).unwrap();
        expect(&d, &["run", "--profile", "test", "-q"], 0);
        d
    })
}

#[test]
fn diff_html_puts_changed_metrics_first_and_shows_each_changed_figure_three_ways() {
    let d = changed_study();
    let o = swimopt(d, &["diff", "--format", "html", "-o", "out/diff.html"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.stdout.is_empty());
    let page = d.join("out/diff.html");
    let html = fs::read_to_string(&page).unwrap();
    let scan = scan_html(&html);
    check_self_contained(&page, &scan);
    let diff: Value =
        serde_json::from_str(&expect(d, &["diff", "--format", "json", "--no-figures"], 1)).unwrap();
    // One row per metric, the significant ones first.
    let metrics = diff["metrics"].as_array().unwrap();
    let rows: Vec<&Element> = scan
        .all("tr")
        .into_iter()
        .filter(|t| {
            t.ancestors
                .iter()
                .any(|(n, id)| n == "section" && id == "metrics")
        })
        .skip(1)
        .collect();
    assert_eq!(rows.len(), metrics.len());
    let flags: Vec<bool> = rows
        .iter()
        .map(|t| t.attrs.get("class").is_some_and(|c| c == "beyond"))
        .collect();
    // Beyond noise where the diff judges noise (issue 21), else changed beyond the tolerance.
    let significant = |m: &Value| m.get("beyond_noise").unwrap_or(&m["changed"]) == true;
    let n_changed = metrics.iter().filter(|m| significant(m)).count();
    assert!(n_changed > 0);
    assert_eq!(flags.iter().filter(|&&f| f).count(), n_changed);
    assert!(
        flags.windows(2).all(|w| w[0] || !w[1]),
        "a changed metric after an unchanged one"
    );
    // Every figure whose drawing changed: A | B | overlay, the overlay made of the two.
    let changed_figs: Vec<&str> = diff["instances"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|i| swimopt::figures::readme::FIGURE_KINDS.contains(&i["kind"].as_str().unwrap()))
        .map(|i| i["kind"].as_str().unwrap())
        .collect();
    assert!(changed_figs.contains(&"fig2"));
    let rows: Vec<&Element> = scan
        .all("div")
        .into_iter()
        .filter(|e| e.attrs.get("class").is_some_and(|c| c == "figure-diff"))
        .collect();
    assert!(!rows.is_empty());
    for row in &rows {
        let id = &row.attrs["id"];
        let name = id.strip_prefix("fig-").unwrap();
        assert!(changed_figs.contains(&name));
        assert_eq!(scan.inside("svg", id).len(), 3, "{id}: A, B and overlay");
        let uses: Vec<&str> = scan
            .inside("use", id)
            .iter()
            .map(|u| u.attrs["href"].as_str())
            .collect();
        assert_eq!(uses, [format!("#dA-{name}"), format!("#dB-{name}")]);
    }
    assert!(html.contains("id=\"fig-fig2\""));
    assert!(html.contains("id=\"data-overlay\""));
    // The parameter that changed.
    assert!(html.contains("model.F0") && html.contains("150000.0") && html.contains("120000.0"));
}

// ---------------------------------------------------------------------------------------------
// A real browser (opt-in: `make test-browser`).

/// The Chrome DevTools protocol over `--remote-debugging-pipe` (fd 3: commands in, fd 4:
/// replies and events out, each message JSON ending in a NUL byte).
mod cdp {
    use serde_json::{json, Value};
    use std::io::{Read, Write};
    use std::os::fd::AsRawFd;
    use std::os::unix::process::CommandExt;
    use std::process::{Child, Command, Stdio};
    use std::sync::mpsc::{channel, Receiver};
    use std::time::{Duration, Instant};

    pub struct Browser {
        child: Child,
        to: std::io::PipeWriter,
        from: Receiver<Value>,
        next: u64,
        /// Events received while waiting for replies.
        pub events: Vec<Value>,
        _profile: tempfile::TempDir,
        pub log: std::path::PathBuf,
    }

    const TIMEOUT: Duration = Duration::from_secs(90);

    impl Browser {
        /// Start Chromium and wait until it answers. Headless Chromium here occasionally dies
        /// at start-up before reading a command (its crash handler's lines in the log); that
        /// is retried, twice at most, so that only the pages decide the test.
        pub fn launch(exe: &str, log: &std::path::Path) -> Browser {
            let mut last = String::new();
            for attempt in 1..=3 {
                let mut b = Browser::start(exe, log);
                match b.try_call(None, "Browser.getVersion", json!({})) {
                    Ok(v) => {
                        eprintln!("browser: {} (start attempt {attempt})", v["product"]);
                        return b;
                    }
                    Err(e) => {
                        last = format!("{e}: {}", std::fs::read_to_string(log).unwrap_or_default());
                        eprintln!("browser: start attempt {attempt} failed: {e}");
                    }
                }
            }
            panic!("Chromium did not start: {last}");
        }

        fn start(exe: &str, log: &std::path::Path) -> Browser {
            let profile = tempfile::tempdir().unwrap();
            let (child_in, to) = std::io::pipe().unwrap();
            let (mut from_child, child_out) = std::io::pipe().unwrap();
            let (a, b) = (child_in.as_raw_fd(), child_out.as_raw_fd());
            let mut cmd = Command::new(exe);
            cmd.args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-extensions",
                "--hide-scrollbars",
                "--mute-audio",
                "--remote-debugging-pipe",
            ])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .arg("about:blank")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(log).unwrap());
            // SAFETY: only async-signal-safe calls (fcntl, dup2) between fork and exec. The
            // pipe ends are first moved above fd 10 so that dup2 onto 3 and 4 cannot clobber
            // one with the other.
            unsafe {
                cmd.pre_exec(move || {
                    let a2 = libc::fcntl(a, libc::F_DUPFD_CLOEXEC, 10);
                    let b2 = libc::fcntl(b, libc::F_DUPFD_CLOEXEC, 10);
                    if a2 < 0 || b2 < 0 || libc::dup2(a2, 3) < 0 || libc::dup2(b2, 4) < 0 {
                        return Err(std::io::Error::last_os_error());
                    }
                    Ok(())
                });
            }
            let child = cmd.spawn().expect("start Chromium");
            drop(child_in);
            drop(child_out);
            let (tx, from) = channel();
            std::thread::spawn(move || {
                let mut buf = Vec::new();
                let mut chunk = [0u8; 1 << 16];
                loop {
                    let n = match from_child.read(&mut chunk) {
                        Ok(0) | Err(_) => return,
                        Ok(n) => n,
                    };
                    buf.extend_from_slice(&chunk[..n]);
                    while let Some(i) = buf.iter().position(|&c| c == 0) {
                        let msg: Vec<u8> = buf.drain(..=i).collect();
                        if let Ok(v) = serde_json::from_slice::<Value>(&msg[..msg.len() - 1]) {
                            if tx.send(v).is_err() {
                                return;
                            }
                        }
                    }
                }
            });
            Browser {
                child,
                to,
                from,
                next: 0,
                events: Vec::new(),
                _profile: profile,
                log: log.to_path_buf(),
            }
        }

        /// Send a command (to a page session, if given) and wait for its reply.
        pub fn call(&mut self, session: Option<&str>, method: &str, params: Value) -> Value {
            self.try_call(session, method, params)
                .unwrap_or_else(|e| panic!("{e}; log {}", self.log.display()))
        }

        fn try_call(
            &mut self,
            session: Option<&str>,
            method: &str,
            params: Value,
        ) -> Result<Value, String> {
            self.next += 1;
            let id = self.next;
            let mut msg = json!({"id": id, "method": method, "params": params});
            if let Some(s) = session {
                msg["sessionId"] = json!(s);
            }
            let mut bytes = serde_json::to_vec(&msg).unwrap();
            bytes.push(0);
            self.to
                .write_all(&bytes)
                .map_err(|e| format!("{method}: writing to Chromium: {e}"))?;
            let t0 = Instant::now();
            loop {
                let left = TIMEOUT.checked_sub(t0.elapsed()).unwrap_or_default();
                let v = self
                    .from
                    .recv_timeout(left)
                    .map_err(|e| format!("{method}: no reply from Chromium ({e})"))?;
                if v.get("id").and_then(Value::as_u64) == Some(id) {
                    if let Some(err) = v.get("error") {
                        return Err(format!("{method}: {err}"));
                    }
                    return Ok(v["result"].clone());
                }
                self.events.push(v);
            }
        }

        /// Wait for an event (already received or to come).
        pub fn wait_event(&mut self, session: &str, method: &str) -> Value {
            let is = |v: &Value| v["method"] == method && v["sessionId"] == session;
            if let Some(v) = self.events.iter().find(|v| is(v)) {
                return v.clone();
            }
            let t0 = Instant::now();
            loop {
                let left = TIMEOUT.checked_sub(t0.elapsed()).unwrap_or_default();
                let v = self
                    .from
                    .recv_timeout(left)
                    .unwrap_or_else(|e| panic!("waiting for {method}: {e}"));
                let hit = is(&v);
                self.events.push(v.clone());
                if hit {
                    return v;
                }
            }
        }

        /// Take what has arrived so far without waiting.
        pub fn drain(&mut self) {
            while let Ok(v) = self.from.try_recv() {
                self.events.push(v);
            }
        }
    }

    impl Drop for Browser {
        fn drop(&mut self) {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// What the page reports about itself once loaded.
const PAGE_PROBE: &str = r#"(async () => {
  const imgs = Array.from(document.images);
  await Promise.all(imgs.map(i => i.complete ? null : new Promise(r => { i.onload = i.onerror = r; })));
  const box = e => { const r = e.getBoundingClientRect(); return {x: r.x + scrollX, y: r.y + scrollY, w: r.width, h: r.height}; };
  const figures = Array.from(document.querySelectorAll('figure, div.figure-diff')).map(f => ({
    id: f.id, box: box(f),
    svgs: Array.from(f.querySelectorAll(':scope svg')).filter(s => !s.parentElement.closest('svg')).map(s => ({
      box: box(s), shapes: s.querySelectorAll('path, polyline, polygon, line, circle, rect, text, use').length })),
  }));
  const hrefs = Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href'));
  const linked = await Promise.all(hrefs.filter(h => /\.(png|svg)$/.test(h)).map(h => new Promise(r => {
    const i = new Image(); i.onload = () => r({href: h, ok: i.naturalWidth > 0}); i.onerror = () => r({href: h, ok: false}); i.src = h; })));
  return {
    title: document.title,
    broken: imgs.filter(i => i.naturalWidth === 0).map(i => i.src),
    figures, linked, height: document.documentElement.scrollHeight,
  };
})()"#;

/// Render `page` in Chromium: no console error, no failed load, every image and linked figure
/// loads, every figure's SVGs are drawn; screenshots of the top and of each figure into
/// `shots` as `<stem>-*.png`. Returns the figure ids seen.
fn check_in_browser(b: &mut cdp::Browser, page: &Path, shots: &Path, stem: &str) -> Vec<String> {
    let target = b.call(None, "Target.createTarget", json!({"url": "about:blank"}));
    let tid = target["targetId"].as_str().unwrap().to_string();
    let s = b.call(
        None,
        "Target.attachToTarget",
        json!({"targetId": tid, "flatten": true}),
    )["sessionId"]
        .as_str()
        .unwrap()
        .to_string();
    let s = s.as_str();
    for m in [
        "Page.enable",
        "Runtime.enable",
        "Log.enable",
        "Network.enable",
    ] {
        b.call(Some(s), m, json!({}));
    }
    b.call(
        Some(s),
        "Emulation.setDeviceMetricsOverride",
        json!({"width": 1400, "height": 1000, "deviceScaleFactor": 1, "mobile": false}),
    );
    let url = format!("file://{}", fs::canonicalize(page).unwrap().display());
    b.call(Some(s), "Page.navigate", json!({"url": url}));
    b.wait_event(s, "Page.loadEventFired");
    let probe = b.call(
        Some(s),
        "Runtime.evaluate",
        json!({"expression": PAGE_PROBE, "awaitPromise": true, "returnByValue": true}),
    );
    let v = probe["result"]["value"].clone();
    assert!(
        v.is_object(),
        "{}: the probe failed: {probe}",
        page.display()
    );
    std::thread::sleep(std::time::Duration::from_millis(300));
    b.drain();
    let problems: Vec<String> = b
        .events
        .iter()
        .filter(|e| e["sessionId"] == s)
        .filter_map(|e| match e["method"].as_str()? {
            "Runtime.consoleAPICalled"
                if matches!(e["params"]["type"].as_str(), Some("error" | "assert")) =>
            {
                Some(format!("console.error: {}", e["params"]["args"]))
            }
            "Runtime.exceptionThrown" => {
                Some(format!("exception: {}", e["params"]["exceptionDetails"]))
            }
            "Log.entryAdded" if e["params"]["entry"]["level"] == "error" => {
                Some(format!("log error: {}", e["params"]["entry"]["text"]))
            }
            "Network.loadingFailed" => Some(format!("failed load: {}", e["params"])),
            _ => None,
        })
        .collect();
    assert!(problems.is_empty(), "{}: {problems:#?}", page.display());
    assert_eq!(v["broken"], json!([]), "{}: broken images", page.display());
    for l in v["linked"].as_array().unwrap() {
        assert_eq!(
            l["ok"],
            true,
            "{}: linked image {} does not load",
            page.display(),
            l["href"]
        );
    }
    let shot = |b: &mut cdp::Browser, name: &str, x: f64, y: f64, w: f64, h: f64| -> Vec<u8> {
        let r = b.call(
            Some(s),
            "Page.captureScreenshot",
            json!({"format": "png", "captureBeyondViewport": true,
                   "clip": {"x": x, "y": y, "width": w.max(1.0), "height": h.max(1.0), "scale": 1}}),
        );
        use base64::Engine;
        let png = base64::engine::general_purpose::STANDARD
            .decode(r["data"].as_str().unwrap())
            .unwrap();
        fs::write(shots.join(format!("{stem}-{name}.png")), &png).unwrap();
        png
    };
    shot(b, "top", 0.0, 0.0, 1400.0, 1000.0);
    let mut ids = Vec::new();
    for f in v["figures"].as_array().unwrap() {
        let id = f["id"].as_str().unwrap().to_string();
        let svgs = f["svgs"].as_array().unwrap();
        assert!(!svgs.is_empty(), "{}: {id} has no SVG", page.display());
        for (k, g) in svgs.iter().enumerate() {
            let (w, h) = (
                g["box"]["w"].as_f64().unwrap(),
                g["box"]["h"].as_f64().unwrap(),
            );
            assert!(
                w > 100.0 && h > 50.0,
                "{}: {id} SVG {k} is {w} x {h} px",
                page.display()
            );
            assert!(
                g["shapes"].as_u64().unwrap() >= 2,
                "{}: {id} SVG {k} is empty",
                page.display()
            );
        }
        let bx = &f["box"];
        let num = |k: &str| bx[k].as_f64().unwrap();
        shot(b, &id, num("x"), num("y"), num("w"), num("h").min(6000.0));
        // The rendered drawing of each SVG has ink, not only background.
        for (k, g) in svgs.iter().enumerate() {
            let gb = &g["box"];
            let gn = |k: &str| gb[k].as_f64().unwrap();
            let png = shot(
                b,
                &format!("{id}-svg{k}"),
                gn("x"),
                gn("y"),
                gn("w"),
                gn("h").min(6000.0),
            );
            let ink = ink_fraction(&png);
            assert!(
                ink > 0.002,
                "{}: {id} SVG {k} renders blank ({ink})",
                page.display()
            );
            let _ = fs::remove_file(shots.join(format!("{stem}-{id}-svg{k}.png")));
        }
        ids.push(id);
    }
    b.call(None, "Target.closeTarget", json!({"targetId": tid}));
    ids
}

/// The fraction of pixels of a PNG that are neither white nor black (drawn ink).
fn ink_fraction(png: &[u8]) -> f64 {
    let mut r = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px = &buf[..info.buffer_size()];
    let n = px.len() / ch;
    let inked = px
        .chunks(ch)
        .filter(|p| {
            let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
            let white = r > 245 && g > 245 && b > 245;
            let black = r < 10 && g < 10 && b < 10;
            !white && !black
        })
        .count();
    inked as f64 / n.max(1) as f64
}

/// `make test-browser`: the quick profile's `index.html` and the diff page of a seeds-only
/// change (every figure redrawn), in headless Chromium (`SWIMOPT_CHROMIUM`, default
/// `chromium`). Screenshots go to `SWIMOPT_BROWSER_SHOTS` (default `target/browser-screenshots`).
/// `SWIMOPT_BROWSER_PAGES` (paths separated by `:`) checks those pages instead.
#[test]
#[ignore = "needs Chromium: make test-browser"]
fn pages_render_in_a_real_browser() {
    let exe = std::env::var("SWIMOPT_CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let shots = std::env::var("SWIMOPT_BROWSER_SHOTS")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("target/browser-screenshots")
        });
    let _ = fs::remove_dir_all(&shots);
    fs::create_dir_all(&shots).unwrap();
    let pages: Vec<(PathBuf, String)> = match std::env::var("SWIMOPT_BROWSER_PAGES") {
        Ok(list) => list
            .split(':')
            .enumerate()
            .map(|(i, p)| (PathBuf::from(p), format!("page{i}")))
            .collect(),
        Err(_) => {
            let d = project("browser");
            expect(&d, &["run", "--profile", "quick", "-q"], 0);
            // The quick profile's seeds, each one up ([1] → [2], [1, 2, 3] → [2, 3, 4]).
            let yaml = fs::read_to_string(d.join("pipeline.yaml")).unwrap();
            let quick = yaml.find("\n  quick:").unwrap();
            let at = quick + yaml[quick..].find("\n    seeds: [").unwrap() + "\n    seeds: [".len();
            let end = at + yaml[at..].find(']').unwrap();
            let shifted: Vec<String> = yaml[at..end]
                .split(',')
                .map(|x| (x.trim().parse::<u64>().unwrap() + 1).to_string())
                .collect();
            let mut changed = yaml.clone();
            changed.replace_range(at..end, &shifted.join(", "));
            fs::write(d.join("pipeline.yaml"), changed).unwrap();
            expect(&d, &["run", "--profile", "quick", "-q"], 0);
            let o = swimopt(
                &d,
                &[
                    "diff",
                    "--format",
                    "html",
                    "-o",
                    "diff.html",
                    "--no-figures",
                ],
            );
            assert_eq!(
                o.status.code(),
                Some(1),
                "{}",
                String::from_utf8_lossy(&o.stderr)
            );
            vec![
                (d.join("figures/quick/index.html"), "index".to_string()),
                (d.join("diff.html"), "diff".to_string()),
            ]
        }
    };
    let mut b = cdp::Browser::launch(&exe, &shots.join("chromium.log"));
    for (page, stem) in &pages {
        // The parser's checks first (as `make test` runs them on the test profile's pages).
        check_self_contained(page, &scan_html(&fs::read_to_string(page).unwrap()));
        let ids = check_in_browser(&mut b, page, &shots, stem);
        eprintln!(
            "{}: {} figures rendered: {}",
            page.display(),
            ids.len(),
            ids.join(", ")
        );
        if stem == "index" {
            assert_eq!(ids.len(), 9);
        }
        if stem == "diff" {
            assert!(ids.len() >= 5, "{ids:?}");
        }
    }
    eprintln!("screenshots in {}", shots.display());
}
