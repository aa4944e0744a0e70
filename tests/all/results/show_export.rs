//! `swimopt show` and `swimopt export`, read back against the store.

use super::*;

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
    let png = swimopt(d, &["show", "fig2", "figures/test/fig2.png"]).stdout;
    assert_eq!(png, fs::read(d.join("figures/test/fig2.png")).unwrap());

    // Errors name what exists (exit 2).
    let o = swimopt(d, &["show", "front[m=2]"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `front[m=1]`"));
    let o = swimopt(d, &["show", "front"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("front[m=0.01], front[m=1]"));
    let o = swimopt(d, &["show", "front[m=1]", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("it has: front, seed_optima, summary"));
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
        .args(["show", "fig2", "figures/test/fig2.png"])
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
        serde_json::from_str(&fs::read_to_string(d.join("figures/test/report.json")).unwrap())
            .unwrap();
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

/// A `front[m]`'s artefacts: `front`, `seed_optima` from `rows` and the `summary`.
fn with_seed_optima(
    front: DataFrame,
    m: f64,
    rows: &[(u64, &str, f64, f64)],
    summary: Value,
) -> Outputs {
    Outputs::default()
        .frame("front", front)
        .frame("seed_optima", seed_optima_frame(m, rows))
        .json("summary", summary)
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
    f64_options(df, c)[i]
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
        with_seed_optima(
            front_frame(1.0, &[0.5, 1.0], &[0.21, 0.4], &[0.3, 0.33]),
            1.0,
            &[
                (1, "U", 1.0, 0.4),
                (1, "COT", 0.5, 0.21),
                (2, "U", 0.9, 0.38),
            ],
            json!({"m": 1.0, "size": 2, "seed_spread": spread}),
        ),
    );
    // m = 10: seed_optima only: the spread is computed from it.
    let b = commit(
        &store,
        10.0,
        with_seed_optima(
            front_frame(10.0, &[1.0, 2.0, 3.0], &[0.1, 0.2, 0.3], &[1.0, 1.1, 1.2]),
            10.0,
            &[
                (1, "U", 3.0, 0.3),
                (2, "U", 2.5, 0.28),
                (3, "U", f64::NAN, 0.2),
                (1, "COT", 1.0, 0.1),
                (2, "COT", 1.1, 0.12),
            ],
            json!({"m": 10.0, "size": 3}),
        ),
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
