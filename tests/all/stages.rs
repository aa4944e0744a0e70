//! The study's stages (issue 5) through the built binary on the `test` profile of the real
//! `pipeline.yaml`, plus the front and allometry rules on hand-made data. Every Parquet
//! artefact is read back twice: with polars, and with the small independent footer reader
//! below (Thrift compact protocol, written from the Parquet format specification), which must
//! agree on the column names and the row count.

use polars_core::prelude::*;
use polars_io::prelude::{ParquetReader, SerReader};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use swimopt::config::schema::ReferencePoint;
use swimopt::model::{FLAG_NAMES, OUTPUT_NAMES, VARIABLE_NAMES};
use swimopt::stages::front::pareto_front;

use crate::harness::{expect_code, study_project as project, swimopt_in};

fn run(dir: &Path, args: &[&str], threads: &str) {
    let o = swimopt_in(dir, args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap();
    expect_code(&o, args, 0);
}

/// `swimopt run --profile test --only <only> -q <extra>` with `threads` rayon threads.
fn run_test_profile(dir: &Path, only: &[&str], extra: &[&str], threads: &str) {
    let mut args = vec!["run", "--profile", "test", "--only"];
    args.extend(only);
    args.push("-q");
    args.extend(extra);
    run(dir, &args, threads);
}

/// Instance id → its object directory in the store.
fn objects(dir: &Path) -> BTreeMap<String, PathBuf> {
    let mut out = BTreeMap::new();
    for e in fs::read_dir(dir.join(".swimopt/objects"))
        .unwrap()
        .flatten()
    {
        let man = e.path().join("manifest.json");
        if let Ok(s) = fs::read_to_string(&man) {
            let v: Value = serde_json::from_str(&s).unwrap();
            out.insert(v["spec"]["id"].as_str().unwrap().to_string(), e.path());
        }
    }
    out
}

// ---- a minimal Parquet footer reader (FileMetaData: schema names and num_rows) ----

struct Thrift<'a> {
    b: &'a [u8],
    p: usize,
}

impl Thrift<'_> {
    fn byte(&mut self) -> u8 {
        self.p += 1;
        self.b[self.p - 1]
    }
    fn varint(&mut self) -> u64 {
        let (mut v, mut s) = (0u64, 0);
        loop {
            let b = self.byte();
            v |= u64::from(b & 0x7f) << s;
            if b & 0x80 == 0 {
                return v;
            }
            s += 7;
        }
    }
    fn zigzag(&mut self) -> i64 {
        let v = self.varint();
        (v >> 1) as i64 ^ -((v & 1) as i64)
    }
    fn binary(&mut self) -> &[u8] {
        let n = self.varint() as usize;
        self.p += n;
        &self.b[self.p - n..self.p]
    }
    /// Field header: (field id, type), type 0 = stop.
    fn field(&mut self, last: &mut i16) -> (i16, u8) {
        let h = self.byte();
        let t = h & 0x0f;
        if t == 0 {
            return (0, 0);
        }
        let delta = (h >> 4) as i16;
        *last = if delta == 0 {
            self.zigzag() as i16
        } else {
            *last + delta
        };
        (*last, t)
    }
    fn list_header(&mut self) -> (usize, u8) {
        let h = self.byte();
        let n = (h >> 4) as usize;
        let n = if n == 15 { self.varint() as usize } else { n };
        (n, h & 0x0f)
    }
    fn skip(&mut self, t: u8) {
        match t {
            1 | 2 => {}
            3 => self.p += 1,
            4..=6 => {
                self.varint();
            }
            7 => self.p += 8,
            8 => {
                self.binary();
            }
            9 | 10 => {
                let (n, et) = self.list_header();
                for _ in 0..n {
                    if et == 1 || et == 2 {
                        self.p += 1;
                    } else {
                        self.skip(et);
                    }
                }
            }
            11 => {
                let n = self.varint() as usize;
                if n > 0 {
                    let kv = self.byte();
                    for _ in 0..n {
                        self.skip(kv >> 4);
                        self.skip(kv & 0x0f);
                    }
                }
            }
            12 => {
                let mut last = 0;
                loop {
                    let (_, t) = self.field(&mut last);
                    if t == 0 {
                        break;
                    }
                    self.skip(t);
                }
            }
            _ => panic!("unknown thrift type {t}"),
        }
    }
}

/// (leaf column names, num_rows) from a Parquet file's footer.
fn parquet_footer(bytes: &[u8]) -> (Vec<String>, i64) {
    let n = bytes.len();
    assert_eq!(&bytes[..4], b"PAR1");
    assert_eq!(&bytes[n - 4..], b"PAR1");
    let len = u32::from_le_bytes(bytes[n - 8..n - 4].try_into().unwrap()) as usize;
    let mut t = Thrift {
        b: &bytes[n - 8 - len..n - 8],
        p: 0,
    };
    let (mut names, mut rows) = (Vec::new(), -1);
    let mut last = 0;
    loop {
        let (id, ty) = t.field(&mut last);
        match (id, ty) {
            (_, 0) => break,
            (2, 9) => {
                let (count, _) = t.list_header();
                for k in 0..count {
                    let mut l = 0;
                    loop {
                        let (fid, ft) = t.field(&mut l);
                        if ft == 0 {
                            break;
                        }
                        if fid == 4 && ft == 8 {
                            let s = String::from_utf8(t.binary().to_vec()).unwrap();
                            if k > 0 {
                                names.push(s);
                            }
                        } else {
                            t.skip(ft);
                        }
                    }
                }
            }
            (3, 6) => rows = t.zigzag(),
            (_, ty) => t.skip(ty),
        }
    }
    (names, rows)
}

/// Reads a Parquet artefact with both readers, checks they agree, returns polars' frame.
fn read_both(path: &Path) -> DataFrame {
    let bytes = fs::read(path).unwrap();
    let df = ParquetReader::new(std::io::Cursor::new(bytes.clone()))
        .finish()
        .unwrap();
    let (names, rows) = parquet_footer(&bytes);
    let polars_names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(names, polars_names, "{}", path.display());
    assert_eq!(rows, df.height() as i64, "{}", path.display());
    df
}

fn columns(df: &DataFrame) -> Vec<String> {
    df.get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// The documented columns of a population table (docs/stages.md).
fn population_columns() -> Vec<String> {
    let mut v: Vec<String> = ["seed", "m", "index", "log10_Re"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    v.extend(VARIABLE_NAMES.iter().map(|s| s.to_string()));
    v.extend(
        OUTPUT_NAMES
            .iter()
            .filter(|n| **n != "m" && !VARIABLE_NAMES.contains(n))
            .map(|s| s.to_string()),
    );
    v.extend(FLAG_NAMES.iter().map(|s| s.to_string()));
    v.push("ok".into());
    v.push("error".into());
    v
}

fn strs(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

#[test]
fn the_test_profile_produces_the_documented_artefacts() {
    let p = project();
    run_test_profile(
        p.path(),
        &[
            "allometry",
            "similarity",
            "alternatives",
            "nsga2",
            "sensitivity",
        ],
        &[],
        "2",
    );
    let obj = objects(p.path());
    for m in ["0.01", "1"] {
        check_sweep(&obj, m);
        let front = check_merge_and_front(&obj, m);
        check_alternatives(&obj, m, &front);
    }
    check_allometry(&obj);
    check_nsga2(&obj);
    check_sensitivity(&obj);
    check_similarity(&obj);
}

type Objects = BTreeMap<String, PathBuf>;

/// `sweep[m,seed=1]`: population, generations (whose last record is the final population's
/// ends) and samples.
fn check_sweep(obj: &Objects, m: &str) {
    let pop_cols = population_columns();
    let sweep = &obj[&format!("sweep[m={m},seed=1]")];
    let pop = read_both(&sweep.join("population.parquet"));
    assert_eq!(columns(&pop), pop_cols);
    assert_eq!(pop.height(), 8);
    let gens = read_both(&sweep.join("generations.parquet"));
    assert_eq!(
        columns(&gens),
        strs(&[
            "generation",
            "evaluations",
            "hypervolume",
            "front_size",
            "mean_sigma",
            "min_sigma",
            "max_sigma",
            "u_max",
            "cot_min"
        ])
    );
    assert_eq!(gens.height(), 5, "generations 0..=4");
    // The last logged generation is the final population: its u_max and cot_min are the
    // largest U and smallest COT of the population's feasible members.
    let last = |c: &str| gens.column(c).unwrap().f64().unwrap().get(4).unwrap();
    let feasible = pop.column("feasible").unwrap().bool().unwrap();
    let col = |c: &str| pop.column(c).unwrap().f64().unwrap().clone();
    let (u, cot) = (col("U"), col("COT"));
    let (mut u_max, mut cot_min) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..pop.height() {
        if feasible.get(i).unwrap() {
            u_max = u_max.max(u.get(i).unwrap());
            cot_min = cot_min.min(cot.get(i).unwrap());
        }
    }
    assert!(
        u_max.is_finite(),
        "the test profile's population has a feasible member"
    );
    assert!(
        (last("u_max") - u_max).abs() <= 1e-12 * u_max,
        "{} {u_max}",
        last("u_max")
    );
    assert!((last("cot_min") - cot_min).abs() <= 1e-12 * cot_min);
    let samples = read_both(&sweep.join("samples.parquet"));
    assert_eq!(
        columns(&samples),
        strs(&[
            "generation",
            "index",
            "U",
            "COT",
            "U_norm",
            "COT_norm",
            "feasible"
        ])
    );
    assert_eq!(samples.height(), 2 * 8, "generations 1 and 4");
}

/// `merge[m]` and `front[m]`; returns Π(m).
fn check_merge_and_front(obj: &Objects, m: &str) -> DataFrame {
    let pop_cols = population_columns();
    let merged = read_both(&obj[&format!("merge[m={m}]")].join("population.parquet"));
    assert_eq!(columns(&merged), pop_cols);

    let dir = &obj[&format!("front[m={m}]")];
    let front = read_both(&dir.join("front.parquet"));
    let mut fc = pop_cols.clone();
    fc.push("u_opt".into());
    fc.push("cot_opt".into());
    assert_eq!(columns(&front), fc);
    assert!(front.height() >= 1);
    for c in ["u_opt", "cot_opt"] {
        let n = front.column(c).unwrap().bool().unwrap().sum().unwrap();
        assert_eq!(n, 1, "{c}");
    }
    let viol = front.column("viol_max").unwrap().f64().unwrap();
    assert!(viol.into_no_null_iter().all(|v| v <= 0.0));
    let summary: Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for k in [
        "hypervolume",
        "reference",
        "size",
        "n_feasible",
        "u_opt",
        "cot_opt",
        "m",
    ] {
        assert!(summary.get(k).is_some(), "summary lacks {k}");
    }
    assert_eq!(summary["size"].as_u64().unwrap(), front.height() as u64);
    front
}

/// `alternatives[m]`: optima, the check against Π(m) (interface 1) and the runs.
fn check_alternatives(obj: &Objects, m: &str, front: &DataFrame) {
    let pop_cols = population_columns();
    let alt = &obj[&format!("alternatives[m={m}]")];
    let optima = read_both(&alt.join("optima.parquet"));
    let mut oc = pop_cols.clone();
    oc.extend(strs(&[
        "objective",
        "generations",
        "evaluations",
        "stop",
        "start",
    ]));
    assert_eq!(columns(&optima), oc);
    assert_eq!(optima.height(), 4, "C_P_M, C_P_T, U, COT");
    let check = read_both(&alt.join("check.parquet"));
    assert_eq!(
        columns(&check),
        strs(&[
            "quantity",
            "pi",
            "independent",
            "polish",
            "best",
            "gain_independent",
            "gain_polish",
            "gain_best",
            "independent_evaluations",
            "polish_evaluations",
            "independent_feasible",
            "polish_feasible"
        ])
    );
    assert_eq!(check.height(), 2, "U and COT");
    let f = |c: &str| -> Vec<f64> {
        check
            .column(c)
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect()
    };
    let u_opt = front.column("u_opt").unwrap().bool().unwrap();
    let cot_opt = front.column("cot_opt").unwrap().bool().unwrap();
    let at = |flag: &BooleanChunked, c: &str| {
        let i = (0..front.height()).find(|&i| flag.get(i).unwrap()).unwrap();
        front.column(c).unwrap().f64().unwrap().get(i).unwrap()
    };
    assert_eq!(f("pi"), vec![at(u_opt, "U"), at(cot_opt, "COT")]);
    // The polish starts from Π's end and reports the best feasible point it saw, the start
    // included: it can never be worse than Π.
    for g in f("gain_polish") {
        assert!(g >= 0.0, "the polish reported worse than its start: {g}");
    }
    let (ind, pol, best) = (f("independent"), f("polish"), f("best"));
    assert!(best[0] >= pol[0] && (ind[0].is_nan() || best[0] >= ind[0]));
    assert!(best[1] <= pol[1] && (ind[1].is_nan() || best[1] <= ind[1]));
    let evals = check.column("polish_evaluations").unwrap().u64().unwrap();
    assert!(evals.into_no_null_iter().all(|e| e > 0));
    let runs = read_both(&alt.join("runs.parquet"));
    assert_eq!(
        columns(&runs),
        strs(&[
            "objective",
            "kind",
            "regime",
            "lambda",
            "sigma0",
            "generations",
            "evaluations",
            "stop",
            "value",
            "feasible"
        ])
    );
    // The `optima` evaluations are those of every run of the objective.
    let run_evals: u64 = runs
        .column("evaluations")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .sum();
    let opt_evals: u64 = optima
        .column("evaluations")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .sum();
    assert_eq!(run_evals, opt_evals);
}

fn check_allometry(obj: &Objects) {
    let a = &obj["allometry"];
    let optima = read_both(&a.join("optima.parquet"));
    assert_eq!(
        columns(&optima),
        strs(&["m", "quantity", "u_opt", "cot_opt", "min", "max"])
    );
    assert_eq!(optima.height(), 2 * 12);
    let tr = read_both(&a.join("transitions.parquet"));
    assert_eq!(
        columns(&tr),
        strs(&["optimum", "found", "m_lo", "m_hi", "n_masses"])
    );
    let fits = read_both(&a.join("fits.parquet"));
    assert_eq!(
        columns(&fits),
        strs(&[
            "optimum",
            "quantity",
            "segment",
            "n",
            "m_min",
            "m_max",
            "exponent",
            "exponent_lo",
            "exponent_hi",
            "prefactor",
            "prefactor_lo",
            "prefactor_hi",
            "r2"
        ])
    );
    let emp = read_both(&a.join("empirical.parquet"));
    assert_eq!(
        columns(&emp),
        strs(&[
            "optimum",
            "segment",
            "quantity",
            "law",
            "law_prefactor",
            "law_exponent",
            "exponent",
            "exponent_lo",
            "exponent_hi",
            "law_exponent_in_ci",
            "mean_log10_ratio"
        ])
    );
}

fn check_nsga2(obj: &Objects) {
    let n2 = &obj["nsga2[m=1]"];
    let nf = read_both(&n2.join("front.parquet"));
    let mut fc = population_columns();
    fc.extend(strs(&["u_opt", "cot_opt"]));
    assert_eq!(columns(&nf), fc);
    let ng = read_both(&n2.join("generations.parquet"));
    assert_eq!(ng.width(), 7);
    let cmp = read_both(&n2.join("comparison.parquet"));
    assert_eq!(
        columns(&cmp),
        strs(&[
            "algorithm",
            "evaluations",
            "front_size",
            "hypervolume",
            "reference_0",
            "reference_1",
            "u_max",
            "cot_min"
        ])
    );
    let algorithms: Vec<&str> = cmp
        .column("algorithm")
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|a| a.unwrap_or(""))
        .collect();
    assert_eq!(algorithms, ["mo-cma-es", "nsga2_equal", "nsga2"]);
    let evals: Vec<u64> = cmp
        .column("evaluations")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert!(
        evals[1] <= evals[0] && evals[1] <= evals[2],
        "the snapshot within MO-CMA-ES's evaluations and before the end: {evals:?}"
    );
}

fn check_sensitivity(obj: &Objects) {
    let sens = read_both(&obj["sensitivity[m=1]"].join("runs.parquet"));
    let mut sc = population_columns();
    sc.extend(strs(&[
        "subset",
        "variables",
        "objective",
        "pi",
        "value",
        "shortfall",
        "variable_shift",
        "evaluations",
    ]));
    assert_eq!(columns(&sens), sc);
    assert_eq!(sens.height(), 6, "3 subsets × 2 objectives");
}

fn check_similarity(obj: &Objects) {
    let sim = obj
        .get("similarity")
        .unwrap_or_else(|| panic!("no similarity in {:?}", obj.keys()));
    let matches = read_both(&sim.join("matches.parquet"));
    assert_eq!(
        columns(&matches),
        strs(&[
            "outline",
            "species",
            "scientific_name",
            "specimen_length_m",
            "m_specimen",
            "m_lo",
            "m_hi",
            "n_masses",
            "n_organisms",
            "S",
            "m",
            "front_row",
            "D_over_L",
            "B_over_L",
            "C0",
            "C1",
            "C2",
            "U",
            "COT",
            "Re"
        ])
    );
    assert_eq!(matches.height(), 16, "every shipped outline");
    let s = matches.column("S").unwrap().f64().unwrap();
    assert!(s.into_no_null_iter().all(|v| v.is_finite() && v <= 1.0));
    let profiles = read_both(&sim.join("profiles.parquet"));
    assert_eq!(
        columns(&profiles),
        strs(&[
            "outline",
            "x_over_L",
            "outline_height_over_L",
            "organism_height_over_L"
        ])
    );
    assert_eq!(
        profiles.height(),
        16 * 21,
        "stages.similarity.samples = 20 on `test`"
    );
    let pairs = read_both(&sim.join("pairs.parquet"));
    assert_eq!(
        columns(&pairs),
        strs(&[
            "species",
            "outline_a",
            "outline_b",
            "S_a_ref_b",
            "S_b_ref_a",
            "best_S_a",
            "best_S_b",
            "best_S_spread"
        ])
    );
    assert_eq!(
        pairs.height(),
        5,
        "mackerel, largemouth bass, sandfish, skipjack, striped bass"
    );
}

#[test]
fn sweep_artefacts_are_bit_identical_with_one_or_two_jobs() {
    let mut bytes = Vec::new();
    for (jobs, threads) in [("1", "1"), ("2", "2")] {
        let p = project();
        run_test_profile(p.path(), &["sweep"], &["--jobs", jobs], threads);
        let mut files = BTreeMap::new();
        for (id, dir) in objects(p.path()) {
            for name in [
                "population.parquet",
                "generations.parquet",
                "samples.parquet",
            ] {
                files.insert((id.clone(), name), fs::read(dir.join(name)).unwrap());
            }
        }
        assert_eq!(files.len(), 2 * 3);
        bytes.push(files);
    }
    assert!(
        bytes[0] == bytes[1],
        "artefacts differ between --jobs 1 and --jobs 2"
    );
}

/// A population table with only the columns the front reads, plus an id.
fn hand_made(rows: &[(f64, f64, f64, bool)]) -> DataFrame {
    let u: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let cot: Vec<f64> = rows.iter().map(|r| r.1).collect();
    df!(
        "id" => (0..rows.len() as u32).collect::<Vec<u32>>(),
        "U" => u.clone(),
        "COT" => cot.clone(),
        "U_norm" => u.iter().map(|v| v / 2.0).collect::<Vec<f64>>(),
        "COT_norm" => cot.iter().map(|v| v * 3.0).collect::<Vec<f64>>(),
        "viol_max" => rows.iter().map(|r| r.2).collect::<Vec<f64>>(),
        "ok" => rows.iter().map(|r| r.3).collect::<Vec<bool>>(),
    )
    .unwrap()
}

#[test]
fn the_front_is_the_known_feasible_non_dominated_set() {
    let pop = hand_made(&[
        (1.0, 1.0, -0.1, true),                     // 0: on Π
        (2.0, 2.0, 0.0, true),                      // 1: on Π
        (1.5, 2.5, -1.0, true),                     // 2: dominated by 1
        (3.0, 4.0, -0.2, true),                     // 3: on Π (fastest)
        (0.5, 0.5, -0.3, true),                     // 4: on Π (cheapest)
        (10.0, 0.1, 0.5, true),                     // 5: dominates all but infeasible
        (f64::NAN, f64::NAN, f64::INFINITY, false), // 6: unevaluable
        (2.0, 2.0, -0.5, true),                     // 7: duplicate of 1 (dropped)
        (0.9, 1.0, -0.1, true),                     // 8: dominated by 0
    ]);
    let r = ReferencePoint::default();
    let (front, summary) = pareto_front(&pop, 0.0, &r).unwrap();
    let ids = crate::harness::u32s(&front, "id");
    assert_eq!(ids, vec![4, 0, 1, 3], "sorted by ascending U");
    let u_opt: Vec<bool> = front
        .column("u_opt")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .map(|b| b.unwrap())
        .collect();
    let cot_opt: Vec<bool> = front
        .column("cot_opt")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .map(|b| b.unwrap())
        .collect();
    assert_eq!(u_opt, vec![false, false, false, true]);
    assert_eq!(cot_opt, vec![true, false, false, false]);
    assert_eq!(summary["n_feasible"], 7);
    assert_eq!(summary["size"], 4);
    // Normalised points (−U/2, 3 COT): (−0.25, 1.5), (−0.5, 3), (−1, 6), (−1.5, 12); nadir
    // (−0.25, 12), extents (1.25, 10.5): reference (−0.125, 13.05).
    let reference: Vec<f64> = summary["reference"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!((reference[0] + 0.125).abs() < 1e-12 && (reference[1] - 13.05).abs() < 1e-12);
    let hv =
        0.125 * (13.05 - 1.5) + 0.25 * (13.05 - 3.0) + 0.5 * (13.05 - 6.0) + 0.5 * (13.05 - 12.0);
    assert!((summary["hypervolume"].as_f64().unwrap() - hv).abs() < 1e-12);

    // With a tolerance the infeasible organism 5 (violation 0.5) enters and dominates all.
    let (front, _) = pareto_front(&pop, 0.5, &r).unwrap();
    assert_eq!(front.height(), 1);
    // Nothing feasible: an empty front with zero hypervolume.
    let none = hand_made(&[(1.0, 1.0, 0.1, true), (f64::NAN, 1.0, -1.0, true)]);
    let (front, summary) = pareto_front(&none, 0.0, &r).unwrap();
    assert_eq!(front.height(), 0);
    assert_eq!(summary["hypervolume"], 0.0);
}
