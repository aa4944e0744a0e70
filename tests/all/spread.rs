//! Issue 21 points 3–5: the seed spread of every per-mass result (`front[m]`'s `seed_optima` and
//! `summary.seed_spread`), the noise-aware `swimopt diff`, the convergence study and the figures
//! that show them. Hand-made populations for the rules, and the built binary on small configs.

use polars_core::prelude::*;
use polars_io::prelude::{ParquetReader, SerReader};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use swimopt::config::schema::ReferencePoint;
use swimopt::figures::fig2::{with_seed_spread, MassAxisData, PanelSeries, SeedRanges};
use swimopt::stages::front::pareto_front;
use swimopt::stages::spread::{front_metrics, seed_spread};

use crate::harness::{BIN, PIPELINE};

/// A merged population by hand: (seed, U, COT, L, feasible). U_norm = U, COT_norm = COT.
fn population(rows: &[(u64, f64, f64, f64, bool)]) -> DataFrame {
    df!(
        "seed" => rows.iter().map(|r| r.0).collect::<Vec<u64>>(),
        "id" => (0..rows.len() as u32).collect::<Vec<u32>>(),
        "U" => rows.iter().map(|r| r.1).collect::<Vec<f64>>(),
        "COT" => rows.iter().map(|r| r.2).collect::<Vec<f64>>(),
        "U_norm" => rows.iter().map(|r| r.1).collect::<Vec<f64>>(),
        "COT_norm" => rows.iter().map(|r| r.2).collect::<Vec<f64>>(),
        "L" => rows.iter().map(|r| r.3).collect::<Vec<f64>>(),
        "viol_max" => rows.iter().map(|r| if r.4 { -1.0 } else { 1.0 }).collect::<Vec<f64>>(),
        "ok" => rows.iter().map(|_| true).collect::<Vec<bool>>(),
    )
    .unwrap()
}

#[test]
fn two_seeds_give_their_own_optima_and_the_spread_of_every_metric() {
    let pop = population(&[
        (1, 1.0, 1.0, 0.10, true),  // seed 1: COT-optimal
        (1, 2.0, 3.0, 0.20, true),  // seed 1: U-optimal
        (1, 5.0, 0.1, 0.90, false), // infeasible: never optimal
        (2, 1.5, 0.8, 0.15, true),  // seed 2: COT-optimal, and Π's
        (2, 1.8, 2.0, 0.30, true),  // seed 2: U-optimal
        (2, 1.6, 2.5, 0.40, true),  // dominated in seed 2
    ]);
    let r = ReferencePoint::default();
    let (front, summary) = pareto_front(&pop, 0.0, &r).unwrap();
    let s = seed_spread(&pop, 0.0, &r).unwrap();
    assert_eq!(s.seeds, vec![1, 2]);
    // seed_optima: one row per (seed, optimum), the population's columns plus `optimum`.
    let ids = crate::harness::u32s(&s.optima, "id");
    let optimum: Vec<&str> = s
        .optima
        .column("optimum")
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|v| v.unwrap())
        .collect();
    assert_eq!(ids, vec![1, 0, 4, 3]);
    assert_eq!(optimum, vec!["U", "COT", "U", "COT"]);
    assert!(s.optima.column("u_opt").is_err() && s.optima.column("seed").is_ok());
    // Spreads: U-optimal U over {2.0, 1.8}, its L over {0.20, 0.30}; COT-optimal COT over
    // {1.0, 0.8}; each from two seeds.
    let get = |k: &str| s.spread[k];
    assert_eq!((get("U-optimal U").min, get("U-optimal U").max), (1.8, 2.0));
    assert_eq!((get("U-optimal L").min, get("U-optimal L").max), (0.2, 0.3));
    assert_eq!(
        (get("COT-optimal COT").min, get("COT-optimal COT").max),
        (0.8, 1.0)
    );
    assert_eq!((get("Π min U").min, get("Π max U").max), (1.0, 2.0));
    assert_eq!(get("front size").min, 2.0);
    assert!(s.spread.values().all(|x| x.n_seeds == 2));
    // Π's own value of a per-mass metric lies in the seeds' range where Π takes it from a seed.
    let union: BTreeMap<String, f64> = front_metrics(
        &front,
        Some((summary["hypervolume"].as_f64().unwrap(), 3.0)),
    )
    .into_iter()
    .collect();
    assert_eq!(union["U-optimal U"], 2.0);
    assert_eq!(union["COT-optimal COT"], 0.8);
    // Every metric of the union has a spread (the same names, the diff's).
    let mut a: Vec<&String> = union.keys().collect();
    let mut b: Vec<&String> = s.spread.keys().collect();
    a.sort();
    b.sort();
    assert_eq!(a, b);
    // A seed's hypervolume is Π's rule applied to its own front (its own nadir-based
    // reference): seed 2 alone, its front (−1.5, 0.8), (−1.8, 2.0).
    let seed2 = pop
        .filter(&pop.column("seed").unwrap().u64().unwrap().equal(2))
        .unwrap();
    let (_, s2) = pareto_front(&seed2, 0.0, &r).unwrap();
    let hv = get("front hypervolume");
    let hv2 = s2["hypervolume"].as_f64().unwrap();
    assert!(
        hv2 > 0.0 && (hv.min == hv2 || hv.max == hv2),
        "{hv:?} {hv2}"
    );
    // The summary form.
    let j = s.spread_json();
    assert_eq!(
        j["U-optimal U"],
        serde_json::json!({"min": 1.8, "max": 2.0, "n_seeds": 2})
    );
}

#[test]
fn one_seed_has_a_zero_width_spread() {
    let pop = population(&[(7, 1.0, 1.0, 0.1, true), (7, 2.0, 3.0, 0.2, true)]);
    let s = seed_spread(&pop, 0.0, &ReferencePoint::default()).unwrap();
    assert_eq!(s.seeds, vec![7]);
    assert!(!s.spread.is_empty());
    for (k, x) in &s.spread {
        assert_eq!(x.n_seeds, 1, "{k}");
        assert_eq!(x.width(), 0.0, "{k}");
    }
    // Nothing feasible: no optimum, front metrics NaN (no seed counted), hypervolume 0.
    let none = population(&[(1, 1.0, 1.0, 0.1, false)]);
    let s = seed_spread(&none, 0.0, &ReferencePoint::default()).unwrap();
    assert_eq!(s.optima.height(), 0);
    assert!(s.optima.column("optimum").is_ok());
    assert_eq!(s.spread["U-optimal U"].n_seeds, 0);
    assert_eq!(s.spread["front hypervolume"].max, 0.0);
}

#[test]
fn the_mass_axis_figures_draw_whiskers_only_for_two_seeds_or_more() {
    let mut data = MassAxisData {
        m_range: [1e-3, 1e3],
        panels: vec![PanelSeries {
            quantity: "U".into(),
            ..Default::default()
        }],
        rt_u: None,
        rt_cot: None,
    };
    let ranges = vec![
        SeedRanges {
            m: 1.0,
            u_opt: BTreeMap::from([("U".to_string(), (0.9, 1.1, 3))]),
            cot_opt: BTreeMap::from([("U".to_string(), (0.4, 0.4, 1))]),
        },
        SeedRanges {
            m: 1e5, // outside the mass range
            u_opt: BTreeMap::from([("U".to_string(), (1.0, 2.0, 3))]),
            cot_opt: BTreeMap::new(),
        },
    ];
    with_seed_spread(&mut data, &ranges);
    assert_eq!(data.panels[0].u_spread, vec![(1.0, 0.9, 1.1)]);
    assert!(data.panels[0].cot_spread.is_empty(), "one seed: no whisker");
}

// ---- the built binary on small configs ----

/// A temporary project: the repository's pipeline.yaml with `pipeline:` set to `kinds` and
/// the profile `profile` (YAML lines, indented as a profile) added, and its data/outlines/.
struct Project {
    dir: tempfile::TempDir,
}

impl Project {
    fn new(kinds: &str, profile: &str) -> Project {
        let dir = tempfile::tempdir().unwrap();
        let start = PIPELINE.find("pipeline: [").unwrap();
        let end = start + PIPELINE[start..].find(']').unwrap() + 1;
        let yaml = format!(
            "{}pipeline: [{kinds}]{}",
            &PIPELINE[..start],
            &PIPELINE[end..]
        );
        let yaml = yaml.replacen("\nprofiles:\n", &format!("\nprofiles:\n{profile}"), 1);
        fs::write(dir.path().join("pipeline.yaml"), yaml).unwrap();
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/outlines");
        let dst = dir.path().join("data/outlines");
        fs::create_dir_all(&dst).unwrap();
        for e in fs::read_dir(src).unwrap().flatten() {
            fs::copy(e.path(), dst.join(e.file_name())).unwrap();
        }
        Project { dir }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn set_yaml(&self, from: &str, to: &str) {
        let p = self.path().join("pipeline.yaml");
        let y = fs::read_to_string(&p).unwrap();
        assert!(y.contains(from), "{from}");
        fs::write(&p, y.replacen(from, to, 1)).unwrap();
    }

    fn run(&self, args: &[&str]) -> Output {
        Command::new(BIN)
            .current_dir(self.path())
            .args(args)
            .env_remove("SWIMOPT_TEST_CODE_SALT")
            .output()
            .unwrap()
    }

    fn expect(&self, args: &[&str], code: i32) -> String {
        let o = self.run(args);
        crate::harness::expect_code(&o, args, code);
        String::from_utf8(o.stdout).unwrap()
    }

    fn diff(&self, args: &[&str], code: i32) -> Value {
        let mut a = vec!["diff", "--format", "json", "--no-figures"];
        a.extend_from_slice(args);
        serde_json::from_str(&self.expect(&a, code)).unwrap()
    }

    /// Instance id → its object directory.
    fn objects(&self) -> BTreeMap<String, PathBuf> {
        let mut out = BTreeMap::new();
        for e in fs::read_dir(self.path().join(".swimopt/objects"))
            .unwrap()
            .flatten()
        {
            if let Ok(s) = fs::read_to_string(e.path().join("manifest.json")) {
                let v: Value = serde_json::from_str(&s).unwrap();
                out.insert(v["spec"]["id"].as_str().unwrap().to_string(), e.path());
            }
        }
        out
    }
}

fn json_file(p: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(p).unwrap()).unwrap()
}

fn parquet(p: &Path) -> DataFrame {
    ParquetReader::new(fs::File::open(p).unwrap())
        .finish()
        .unwrap()
}

/// Three seeds at four masses with small runs: the path of the `quick` profile (fronts with a
/// seed spread, allometry fits, the diff) in seconds.
const SPREAD3: &str = "  spread3:
    masses: {list: [0.01, 0.1, 1.0, 10.0]}
    seeds: [1, 2, 3]
    optimiser: {population: 40, generations: 40}
    stages: {sweep: {sample_generations: [1]}}
    figures: {out_dir: out}
";

fn spread3() -> Project {
    Project::new("sweep, merge, front, allometry", SPREAD3)
}

#[test]
fn the_front_stores_each_seeds_optima_and_a_spread_for_every_diff_metric() {
    let p = spread3();
    p.expect(&["run", "--profile", "spread3", "-q"], 0);
    let dir = &p.objects()["front[m=1]"];
    let summary = json_file(&dir.join("summary.json"));
    assert_eq!(summary["seeds"], serde_json::json!([1, 2, 3]));
    let spread = summary["seed_spread"].as_object().unwrap();
    let optima = parquet(&dir.join("seed_optima.parquet"));
    let front = parquet(&dir.join("front.parquet"));
    let seeds: Vec<u64> = optima
        .column("seed")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert_eq!(seeds, vec![1, 1, 2, 2, 3, 3], "two optima per seed");
    // Π's U-optimal U is the fastest of the seeds' own U-optima, its COT-optimal COT the
    // cheapest of theirs.
    let union: BTreeMap<String, f64> = front_metrics(&front, None).into_iter().collect();
    assert_eq!(
        spread["U-optimal U"]["max"].as_f64(),
        Some(union["U-optimal U"])
    );
    assert_eq!(
        spread["COT-optimal COT"]["min"].as_f64(),
        Some(union["COT-optimal COT"])
    );
    // The diff reports exactly these names for the mass, each with both runs' spreads.
    let d = p.diff(&["latest", "latest"], 0);
    let rows: Vec<&Value> = d["metrics"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["scope"] == "m=1")
        .collect();
    let mut names: Vec<&str> = rows.iter().map(|m| m["name"].as_str().unwrap()).collect();
    names.sort_unstable();
    let mut keys: Vec<&str> = spread.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(names, keys);
    for q in [
        "L",
        "D_over_L",
        "B_over_L",
        "U_over_L",
        "stride_over_L",
        "vr_max",
    ] {
        for o in ["U-optimal", "COT-optimal"] {
            assert!(names.contains(&format!("{o} {q}").as_str()), "{o} {q}");
        }
    }
    let row = rows.iter().find(|m| m["name"] == "U-optimal U").unwrap();
    assert_eq!(row["spread_a"]["n_seeds"], 3);
    assert_eq!(row["spread_b"], row["spread_a"]);
    assert_eq!(row["beyond_noise"], false);
    assert_eq!(d["seed_spread"], serde_json::json!({"a": true, "b": true}));
}

#[test]
fn a_seeds_only_change_moves_few_metrics_beyond_noise_and_a_model_change_many() {
    let p = spread3();
    p.expect(&["run", "--profile", "spread3", "-q"], 0);
    p.set_yaml(
        "    seeds: [1, 2, 3]\n    optimiser: {population: 40",
        "    seeds: [4, 5, 6]\n    optimiser: {population: 40",
    );
    p.expect(&["run", "--profile", "spread3", "-q"], 0);
    // Other seeds: nearly every number changes (exit 1), few beyond the seed spread.
    let d = p.diff(&[], 1);
    let c = &d["counts"];
    let (beyond, total) = (
        c["beyond_noise"].as_u64().unwrap(),
        c["total"].as_u64().unwrap(),
    );
    let changed = beyond + c["within_noise"].as_u64().unwrap();
    eprintln!("seeds-only change: {beyond} of {total} metrics beyond noise, {changed} changed");
    assert!(changed > total / 2, "{c}");
    assert!(beyond * 10 <= total, "more than 10 % beyond noise: {c}");
    // The text headline counts them; --only-changed lists only those rows.
    let table = p.expect(&["diff", "--no-figures", "--only-changed"], 1);
    assert!(
        table.contains(&format!("{beyond} of {total} metrics moved beyond noise")),
        "{table}"
    );
    assert!(!table.contains("metrics changed within noise"), "{table}");
    // The same seeds under a changed model: most metrics move beyond noise.
    p.set_yaml("  nu_b: 10000.0 ", "  nu_b: 100.0 ");
    p.expect(&["run", "--profile", "spread3", "-q"], 0);
    let d = p.diff(&[], 1);
    let c = &d["counts"];
    eprintln!("nu_b 1e4 -> 1e2: {c}");
    assert!(
        c["beyond_noise"].as_u64().unwrap() > 2 * beyond,
        "a model change should move more than other seeds do: {c}"
    );
}

#[test]
fn a_single_seed_run_has_no_spread_and_the_diff_says_so() {
    let p = Project::new(
        "sweep, merge, front",
        &SPREAD3
            .replace("spread3", "one")
            .replace("[1, 2, 3]", "[1]"),
    );
    p.expect(&["run", "--profile", "one", "-q"], 0);
    p.set_yaml("    seeds: [1]\n", "    seeds: [2]\n");
    p.expect(&["run", "--profile", "one", "-q"], 0);
    let d = p.diff(&[], 1);
    assert_eq!(
        d["seed_spread"],
        serde_json::json!({"a": false, "b": false})
    );
    for m in d["metrics"].as_array().unwrap() {
        assert_eq!(m["noise_source"], "tolerance", "{m}");
        assert_eq!(m["beyond_noise"], m["changed"], "{m}");
        assert!(m["spread_a"]["n_seeds"].as_u64().unwrap() <= 1, "{m}");
    }
    let table = p.expect(&["diff", "--no-figures"], 1);
    assert!(table.contains("noise: run A has no seed spread"), "{table}");
}

const CONVERGENCE: &str = "  conv:
    masses: {list: [1.0]}
    seeds: [1]
    optimiser: {population: 8, generations: 4}
    stages:
      sweep: {sample_generations: [1, 4]}
      convergence: {masses: [1.0], settings: [[8, 4], [6, 3]], seeds: [1, 2],
                    seed_counts: [1, 2], paper_setting: [6, 3, 2]}
    figures: {out_dir: out}
";

#[test]
fn the_convergence_study_summarises_every_setting_against_one_reference_point() {
    let p = Project::new(
        "sweep, convergence_run, convergence, figs_convergence, figures_readme",
        CONVERGENCE,
    );
    p.expect(&["run", "--profile", "conv", "-q"], 0);
    let obj = p.objects();
    // At the study's own optimiser setting a convergence run is the sweep, bit for bit.
    // (The Parquet files differ only in their instance metadata.)
    let a = parquet(&obj["sweep[m=1,seed=1]"].join("population.parquet"));
    let b = parquet(&obj["convergence_run[m=1,pop=8,gen=4,seed=1]"].join("population.parquet"));
    assert_eq!(a.height(), 8);
    assert!(a.equals_missing(&b), "the convergence run is not the sweep");
    assert_eq!(
        obj.keys()
            .filter(|k| k.starts_with("convergence_run["))
            .count(),
        4,
        "2 settings × 2 seeds"
    );
    let dir = &obj["convergence"];
    let settings = parquet(&dir.join("settings.parquet"));
    assert_eq!(settings.height(), 4, "2 settings × 2 seed counts");
    let s = json_file(&dir.join("summary.json"));
    assert_eq!(
        s["paper_setting"],
        serde_json::json!({"population": 6, "generations": 3, "seeds": 2})
    );
    assert_eq!(
        s["largest_setting"],
        serde_json::json!({"population": 8, "generations": 4, "seeds": 2})
    );
    let m = &s["masses"][0];
    assert_eq!(m["m"], 1.0);
    assert_eq!(m["settings"].as_array().unwrap().len(), 4);
    // The gap is the documented relative shortfall of the paper setting to the largest.
    let (pp, lp) = (&m["paper"], &m["largest"]);
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap();
    let gap_u = (f(lp, "U_max") - f(pp, "U_max")) / f(lp, "U_max");
    assert!((f(&m["gap"], "U_max") - gap_u).abs() < 1e-12, "{m}");
    let gap_hv = (f(lp, "hypervolume") - f(pp, "hypervolume")) / f(lp, "hypervolume");
    assert!((f(&m["gap"], "hypervolume") - gap_hv).abs() < 1e-12, "{m}");
    // One reference point for the mass: every front lies inside it, so every hypervolume is
    // positive, and merging a second seed never lowers it.
    let hv: Vec<f64> = settings
        .column("hypervolume")
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert!(hv.iter().all(|&h| h > 0.0), "{hv:?}");
    assert!(hv[1] >= hv[0] && hv[3] >= hv[2], "{hv:?}");
    // The figure, in the profile's own directory, and its caption in its README.
    for f in ["figs_convergence.png", "figs_convergence.svg", "README.md"] {
        assert!(p.path().join("out").join(f).is_file(), "{f}");
    }
    assert!(!p.path().join("figures").exists());
    let readme = fs::read_to_string(p.path().join("out/README.md")).unwrap();
    assert!(readme.contains("Convergence study"), "{readme}");
}

#[test]
fn the_paper_profile_does_not_run_the_convergence_study_and_its_profile_does() {
    let kinds = |profile: &str| -> Vec<String> {
        let c = swimopt::config::load_str(
            PIPELINE,
            "pipeline.yaml",
            Some(profile),
            &swimopt::study::registry().kinds(),
        )
        .unwrap();
        c.pipeline
    };
    let paper = kinds("paper");
    for k in ["convergence_run", "convergence", "figs_convergence"] {
        assert!(!paper.iter().any(|p| p == k), "{k} in paper");
        assert!(
            kinds("convergence").iter().any(|p| p == k),
            "{k} not in convergence"
        );
    }
    let c = swimopt::config::load_str(
        PIPELINE,
        "pipeline.yaml",
        Some("convergence"),
        &swimopt::study::registry().kinds(),
    )
    .unwrap();
    assert_ne!(c.figures.out_dir, "figures");
    assert!(c.figures.out_dir.starts_with("figures/"));
    let bad = PIPELINE.replacen(
        "paper_setting: [500, 500, 4]",
        "paper_setting: [500, 400, 4]",
        1,
    );
    let e = swimopt::config::load_str(
        &bad,
        "pipeline.yaml",
        None,
        &swimopt::study::registry().kinds(),
    )
    .unwrap_err();
    assert_eq!(e.path(), Some("stages.convergence.paper_setting"), "{e}");
}

#[test]
fn the_quick_profile_runs_three_seeds() {
    let c = swimopt::config::load_str(
        PIPELINE,
        "pipeline.yaml",
        Some("quick"),
        &swimopt::study::registry().kinds(),
    )
    .unwrap();
    assert_eq!(c.seeds.len(), 3);
}
