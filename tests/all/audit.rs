//! The audits end to end (issue 7): `provenance`, `verify`, `diff` and the RO-Crate export,
//! with the built binary on temporary projects (the engine's toy stages, and the study's
//! sweep → merge → front → allometry, similarity stages under the `test` profile).

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;
use std::process::Command;
use swimopt::pipeline::fingerprint::sha256_hex;

use crate::harness::{Project, BIN};

const TOY: &str = "\
pipeline: [toy_sweep, toy_merge, toy_summary, toy_fig]
masses: {list: [0.1, 1.0, 10.0]}
seeds: [1, 2]
toy: {rows: 50}
figures: {toy_fig: {overlay: data/overlay.csv}}
";

/// The toy project of these tests: `yaml` and the overlay data file its `toy_fig` reads.
fn toy_project(yaml: &str) -> Project {
    let p = Project::new(yaml);
    fs::create_dir_all(p.path().join("data")).unwrap();
    fs::write(p.path().join("data/overlay.csv"), "m,y\n1,2\n3,4\n").unwrap();
    p
}

fn ids(v: &Value) -> BTreeSet<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|n| n["id"].as_str().unwrap().to_string())
        .collect()
}

fn toy_ids() -> BTreeSet<String> {
    let mut s: BTreeSet<String> = ["toy_summary", "toy_fig"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for m in ["0.1", "1", "10"] {
        s.insert(format!("toy_merge[m={m}]"));
        for seed in [1, 2] {
            s.insert(format!("toy_sweep[m={m},seed={seed}]"));
        }
    }
    s
}

#[test]
fn provenance_of_a_figure_lists_every_upstream_instance_and_data_file() {
    let p = toy_project(TOY);
    p.expect(&["run"], 0);
    let out = p.expect(&["provenance", "figures/toy_fig.svg", "--json"], 0);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["instance"], "toy_fig");
    assert_eq!(ids(&v["lineage"]), toy_ids());
    let overlay = sha256_hex(&fs::read(p.path().join("data/overlay.csv")).unwrap());
    assert_eq!(v["data_files"]["data/overlay.csv"], overlay.as_str());
    // Every hash in the JSON is the hash of the stored file.
    let mut n_files = 0;
    for n in v["lineage"].as_array().unwrap() {
        let dir = p
            .store()
            .join("objects")
            .join(n["fingerprint"].as_str().unwrap());
        let manifest: Value =
            serde_json::from_str(&fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
        assert_eq!(manifest["spec"]["id"], n["id"]);
        for (name, a) in n["artefacts"].as_object().unwrap() {
            assert_eq!(
                a["sha256"],
                sha256_hex(&fs::read(dir.join(name)).unwrap()).as_str()
            );
            n_files += 1;
        }
        if n["id"].as_str().unwrap().starts_with("toy_sweep") {
            assert!(n["seed"].is_u64(), "{n}");
            assert!(n["params"]["model.F0"].is_number(), "{n}");
        }
    }
    assert_eq!(n_files, 6 + 3 + 1 + 3);
    assert_eq!(
        v["file_sha256"],
        sha256_hex(&fs::read(p.path().join("figures/toy_fig.svg")).unwrap()).as_str()
    );
    // By name, the same instance; the text tree names every instance and the data file.
    let by_name: Value =
        serde_json::from_str(&p.expect(&["provenance", "toy_fig", "--json"], 0)).unwrap();
    assert_eq!(by_name["fingerprint"], v["fingerprint"]);
    let text = p.expect(&["provenance", "toy_fig"], 0);
    for id in toy_ids() {
        assert!(text.contains(&id), "{id} missing from\n{text}");
    }
    assert!(text.contains("data  data/overlay.csv"), "{text}");
    let o = p.run(&["provenance", "toy_fgi"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `toy_fig`"));
}

#[test]
fn verify_names_a_flipped_byte_and_an_edited_figure() {
    let p = toy_project(TOY);
    p.expect(&["run"], 0);
    let ok = p.expect(&["verify", "figures/toy_fig.svg"], 0);
    assert!(ok.starts_with("ok 11 instances"), "{ok}");
    p.expect(&["verify"], 0);
    // Flip one byte of a sweep's population.
    let v: Value =
        serde_json::from_str(&p.expect(&["provenance", "toy_fig", "--json"], 0)).unwrap();
    let sweep = crate::harness::entry(&v["lineage"], "toy_sweep[m=1,seed=2]");
    let file = p
        .store()
        .join("objects")
        .join(sweep["fingerprint"].as_str().unwrap())
        .join("population.parquet");
    let mut bytes = fs::read(&file).unwrap();
    bytes[100] ^= 0x01;
    fs::write(&file, &bytes).unwrap();
    let out = p.expect(&["verify", "figures/toy_fig.svg"], 1);
    let mism: Vec<&str> = out.lines().filter(|l| l.starts_with("MISMATCH")).collect();
    assert_eq!(mism.len(), 1, "{out}");
    let rel = file.strip_prefix(p.path()).unwrap().display().to_string();
    assert!(mism[0].contains(&rel), "{out}");
    assert!(mism[0].contains("toy_sweep[m=1,seed=2]"), "{out}");
    bytes[100] ^= 0x01;
    fs::write(&file, &bytes).unwrap();
    p.expect(&["verify", "toy_fig"], 0);
    // An edited figure file and a changed data file are mismatches too.
    let svg = p.path().join("figures/toy_fig.svg");
    let text = fs::read_to_string(&svg)
        .unwrap()
        .replace("<title>toy", "<title>TOY");
    fs::write(&svg, text).unwrap();
    fs::write(p.path().join("data/overlay.csv"), "m,y\n").unwrap();
    let out = p.expect(&["verify", "figures/toy_fig.svg"], 1);
    assert!(
        out.contains("MISMATCH figures/toy_fig.svg: published file of toy_fig"),
        "{out}"
    );
    assert!(out.contains("overlay.csv: data file"), "{out}");
}

#[test]
fn verify_recompute_reproduces_upstream_instances_bit_for_bit() {
    let p = toy_project(TOY);
    p.expect(&["run"], 0);
    let out = p.expect(&["verify", "toy_fig", "--recompute", "1", "--seed", "7"], 0);
    let lines: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("recomputed"))
        .collect();
    assert_eq!(lines.len(), 1, "{out}");
    assert!(lines[0].ends_with("bit-identical"), "{out}");
    // Every upstream instance (10) reproduces; the store and the figure are untouched.
    let before = fs::read(p.path().join("figures/toy_fig.svg")).unwrap();
    let out = p.expect(&["verify", "toy_fig", "--recompute", "20"], 0);
    assert_eq!(
        out.lines().filter(|l| l.starts_with("recomputed")).count(),
        10,
        "{out}"
    );
    assert_eq!(
        fs::read(p.path().join("figures/toy_fig.svg")).unwrap(),
        before
    );
    assert_eq!(fs::read_dir(p.store().join("runs")).unwrap().count(), 1);
    // A changed config gives other fingerprints: reported, exit 1.
    p.write(&p.yaml().replace("rows: 50", "rows: 51"));
    let out = p.expect(&["verify", "toy_fig", "--recompute", "1"], 1);
    assert!(out.contains("NOT REPRODUCED"), "{out}");
    assert!(
        out.contains("param toy.rows: 50 → 51") || out.contains("another fingerprint"),
        "{out}"
    );
}

#[test]
fn the_study_stages_have_a_lineage_that_verifies_and_recomputes() {
    let p = Project::study("sweep, merge, front, allometry");
    p.expect(&["run", "--profile", "test"], 0);
    let v: Value =
        serde_json::from_str(&p.expect(&["provenance", "allometry", "--json"], 0)).unwrap();
    assert_eq!(v["lineage"].as_array().unwrap().len(), 7);
    assert_eq!(v["run"]["profile"], "test");
    let out = p.expect(
        &["verify", "allometry", "--recompute", "2", "--seed", "1"],
        0,
    );
    assert_eq!(
        out.lines().filter(|l| l.ends_with("bit-identical")).count(),
        2,
        "{out}"
    );
}

fn diff_json(p: &Project, args: &[&str], code: i32) -> Value {
    let mut a = vec!["diff", "--format", "json"];
    a.extend_from_slice(args);
    serde_json::from_str(&p.expect(&a, code)).unwrap()
}

fn changed_ids(d: &Value) -> BTreeSet<String> {
    ids(&d["instances"])
}

#[test]
fn diff_reports_exactly_the_changed_constant_its_instances_and_the_metric_deltas() {
    let p = Project::study("sweep, merge, front, allometry, similarity");
    p.expect(&["run", "--profile", "test"], 0);
    let yaml = p.yaml();
    assert!(yaml.contains("  F0: 150000.0 "));
    p.write(&yaml.replacen("  F0: 150000.0 ", "  F0: 120000.0 ", 1));
    p.expect(&["run", "--profile", "test"], 0);
    let d = diff_json(&p, &[], 1);
    // Exactly the one constant, read by the two sweeps.
    let params = d["params"].as_array().unwrap();
    assert_eq!(params.len(), 1, "{d:#}");
    assert_eq!(params[0]["path"], "model.F0");
    assert_eq!(params[0]["old"], 150000.0);
    assert_eq!(params[0]["new"], 120000.0);
    let sweeps: BTreeSet<String> = ["sweep[m=0.01,seed=1]", "sweep[m=1,seed=1]"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let readers: BTreeSet<String> = params[0]["instances"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert_eq!(readers, sweeps);
    // Every instance downstream of the sweeps changed; the sweeps only by that parameter, the
    // others only through their inputs.
    let mut all = sweeps.clone();
    for m in ["0.01", "1"] {
        all.insert(format!("merge[m={m}]"));
        all.insert(format!("front[m={m}]"));
    }
    all.insert("allometry".into());
    all.insert("similarity".into());
    assert_eq!(changed_ids(&d), all);
    for i in d["instances"].as_array().unwrap() {
        let reasons: Vec<&str> = i["reasons"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_str().unwrap())
            .collect();
        if i["kind"] == "sweep" {
            assert_eq!(reasons, vec!["param model.F0: 150000.0 → 120000.0"], "{i}");
            assert_eq!(i["content_changed"], true);
        } else {
            assert!(
                !reasons.is_empty() && reasons.iter().all(|r| r.starts_with("input ")),
                "{i}"
            );
        }
    }
    // Metric deltas: the ones that changed are non-zero, and μ_max (stress over F0) moved.
    let metrics = d["metrics"].as_array().unwrap();
    let moved: Vec<&Value> = metrics.iter().filter(|m| m["changed"] == true).collect();
    assert!(!moved.is_empty(), "{d:#}");
    for m in &moved {
        assert!(
            m["abs"].as_f64().is_some_and(|x| x != 0.0) || m["abs"].is_null(),
            "{m}"
        );
    }
    assert!(
        moved
            .iter()
            .any(|m| m["name"] == "U-optimal mu_max" && m["scope"] == "m=1"),
        "{d:#}"
    );
    // Sorted by significance: changed rows first, larger relative changes first.
    let first_unchanged = metrics
        .iter()
        .position(|m| m["changed"] == false)
        .unwrap_or(metrics.len());
    assert!(metrics[first_unchanged..]
        .iter()
        .all(|m| m["changed"] == false));
    let rels: Vec<f64> = metrics[..first_unchanged]
        .iter()
        .filter_map(|m| m["rel"].as_f64())
        .map(f64::abs)
        .collect();
    assert!(rels.windows(2).all(|w| w[0] >= w[1]), "{rels:?}");
    // Every kind's metrics are there.
    for name in [
        "front hypervolume",
        "COT-optimal Re",
        "U-optimal hT_total_over_L",
        "exponent U (u_opt, all)",
    ] {
        assert!(metrics.iter().any(|m| m["name"] == name), "{name}");
    }
    assert!(metrics
        .iter()
        .any(|m| m["name"].as_str().unwrap().starts_with("S Atlantic cod")));
    // Overlay figures.
    for f in ["fig2_diff.png", "fig2_diff.svg"] {
        assert!(p.path().join("figures/diff").join(f).is_file(), "{f}");
    }
    // A tolerance larger than the change: exit 0. Table and Markdown name the constant.
    diff_json(&p, &["--tolerance", "10"], 0);
    let table = p.expect(&["diff", "latest~1", "latest"], 1);
    assert!(
        table.contains("model.F0: 150000.0 → 120000.0  (2 instances)"),
        "{table}"
    );
    let md = p.expect(&["diff", "--format", "markdown", "--only-changed"], 1);
    assert!(
        md.contains("| `model.F0` | `150000.0` | `120000.0` | 2 |"),
        "{md}"
    );
    assert!(!md.contains("front hypervolume"), "{md}");
    // An unchanged rerun diffs as identical.
    p.expect(&["run", "--profile", "test"], 0);
    let d = diff_json(&p, &[], 0);
    assert!(d["instances"].as_array().unwrap().is_empty(), "{d:#}");
    assert!(d["params"].as_array().unwrap().is_empty());
    assert_eq!(d["unchanged"], 8);
    assert!(d["metrics"]
        .as_array()
        .unwrap()
        .iter()
        .all(|m| m["changed"] == false && m["abs"] == 0.0));
    // The first run against the last, by id prefix.
    let runs: Vec<String> = {
        let mut v: Vec<String> = fs::read_dir(p.store().join("runs"))
            .unwrap()
            .flatten()
            .map(|e| {
                e.file_name()
                    .to_string_lossy()
                    .trim_end_matches(".json")
                    .to_string()
            })
            .collect();
        v.sort();
        v
    };
    let d = diff_json(&p, &[&runs[0][..22], "latest"], 1);
    assert_eq!(d["params"].as_array().unwrap().len(), 1);
    let o = p.run(&["diff", "latest~5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("only 3 run(s)"));
}

#[test]
fn diff_without_metrics_counts_changed_artefacts_and_runs_are_named_by_git_revision() {
    let p = toy_project(TOY);
    let git = |args: &[&str]| {
        let o = Command::new("git")
            .current_dir(p.path())
            .args(["-c", "user.name=t", "-c", "user.email=t@example.org"])
            .args(args)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "git {args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    git(&["init", "-q"]);
    git(&["add", "pipeline.yaml"]);
    git(&["commit", "-qm", "one"]);
    p.expect(&["run"], 0);
    p.write(&format!("{TOY}model: {{F0: 120000.0}}\n"));
    git(&["commit", "-qam", "two"]);
    p.expect(&["run"], 0);
    let d = diff_json(&p, &["HEAD~1", "HEAD"], 1);
    assert_eq!(d["params"][0]["path"], "model.F0");
    assert!(d["metrics"].as_array().unwrap().is_empty());
    assert!(d["instances"]
        .as_array()
        .unwrap()
        .iter()
        .any(|i| i["id"] == "toy_fig"));
    assert!(!p.path().join("figures/diff").exists());
    p.expect(&["run"], 0);
    let d = diff_json(&p, &[], 0);
    // A run-instance record is not a run: `latest` still names the last `swimopt run`.
    p.expect(&["run-instance", "toy_merge[m=1]"], 0);
    let again = diff_json(&p, &[], 0);
    assert_eq!(again["run_b"]["id"], d["run_b"]["id"]);
    // A code change is named per instance and per module.
    let o = Command::new(BIN)
        .current_dir(p.path())
        .args(["run"])
        .env("SWIMOPT_TEST_CODE_SALT", "stages::toy::fig=edited")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let d = diff_json(&p, &[], 1);
    assert_eq!(changed_ids(&d), BTreeSet::from(["toy_fig".to_string()]));
    assert_eq!(
        d["instances"][0]["reasons"][0],
        "code of stages::toy::fig changed"
    );
    assert_eq!(d["code_modules"], serde_json::json!(["stages::toy::fig"]));
    let o = p.run(&["diff", "no-such-rev"]);
    assert_eq!(o.status.code(), Some(2));
}

/// A property's values: RO-Crate writes a single value without the array (RO-Crate 1.1).
fn one_or_many(v: &Value) -> Vec<&Value> {
    match v {
        Value::Array(a) => a.iter().collect(),
        Value::Null => Vec::new(),
        x => vec![x],
    }
}

/// Parse a crate and check it: the context, the root, every File present in the crate with its
/// sha256; returns the graph by @id.
fn check_crate(dir: &Path) -> BTreeMap<String, Value> {
    let v: Value =
        serde_json::from_str(&fs::read_to_string(dir.join("ro-crate-metadata.json")).unwrap())
            .unwrap();
    assert_eq!(v["@context"], "https://w3id.org/ro/crate/1.1/context");
    let graph: BTreeMap<String, Value> = v["@graph"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["@id"].as_str().unwrap().to_string(), e.clone()))
        .collect();
    assert_eq!(graph["ro-crate-metadata.json"]["about"]["@id"], "./");
    let root = &graph["./"];
    let profiles: Vec<&str> = root["conformsTo"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["@id"].as_str().unwrap())
        .collect();
    assert!(profiles.contains(&"https://w3id.org/ro/wfrun/workflow/0.5"));
    let parts: BTreeSet<&str> = root["hasPart"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["@id"].as_str().unwrap())
        .collect();
    for (k, e) in &graph {
        let is_file = e["@type"] == "File"
            || e["@type"]
                .as_array()
                .is_some_and(|t| t.iter().any(|x| x == "File"));
        if is_file {
            assert!(parts.contains(k.as_str()), "{k} not in hasPart");
            let bytes = fs::read(dir.join(k)).unwrap();
            assert_eq!(e["sha256"], sha256_hex(&bytes).as_str(), "{k}");
            assert_eq!(e["contentSize"], bytes.len().to_string().as_str());
        }
    }
    // Every reference resolves inside the graph (or is an absolute IRI).
    fn refs(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::Object(m) => {
                if m.len() == 1 {
                    if let Some(Value::String(s)) = m.get("@id") {
                        out.push(s.clone());
                    }
                }
                m.values().for_each(|x| refs(x, out));
            }
            Value::Array(a) => a.iter().for_each(|x| refs(x, out)),
            _ => {}
        }
    }
    let mut all = Vec::new();
    refs(&v["@graph"], &mut all);
    for r in all {
        assert!(
            graph.contains_key(&r) || r.starts_with("http"),
            "dangling {r}"
        );
    }
    graph
}

#[test]
fn the_ro_crate_references_every_figure_data_file_artefact_and_instance() {
    let p = toy_project(TOY);
    p.expect(&["run"], 0);
    p.expect(&["provenance", "--export", "ro-crate", "crate"], 0);
    let dir = p.path().join("crate");
    let graph = check_crate(&dir);
    // The figure and the data file, with the project's bytes.
    for rel in ["figures/toy_fig.svg", "data/overlay.csv"] {
        let e = &graph[rel];
        assert_eq!(
            e["sha256"],
            sha256_hex(&fs::read(p.path().join(rel)).unwrap()).as_str(),
            "{rel}"
        );
    }
    assert_eq!(graph["./"]["mainEntity"]["@id"], "pipeline.yaml");
    // One CreateAction per instance with instrument, object and result; the results are
    // exactly the stored artefacts.
    let v: Value =
        serde_json::from_str(&p.expect(&["provenance", "toy_fig", "--json"], 0)).unwrap();
    for n in v["lineage"].as_array().unwrap() {
        let fp = n["fingerprint"].as_str().unwrap();
        let a = &graph[&format!("#instance-{fp}")];
        assert_eq!(a["@type"], "CreateAction");
        assert_eq!(a["name"], n["id"]);
        assert!(graph.contains_key(a["instrument"]["@id"].as_str().unwrap()));
        assert!(!one_or_many(&a["object"]).is_empty(), "{a}");
        let results: BTreeSet<&str> = one_or_many(&a["result"])
            .iter()
            .map(|r| r["@id"].as_str().unwrap())
            .collect();
        assert_eq!(results.len(), n["artefacts"].as_object().unwrap().len());
        for (name, h) in n["artefacts"].as_object().unwrap() {
            let rel = match h["publish_to"].as_str() {
                Some(p) => p.to_string(),
                None => format!("artefacts/{fp}/{name}"),
            };
            assert!(
                results.contains(rel.as_str()),
                "{rel} not a result of {}",
                n["id"]
            );
            assert_eq!(graph[&rel]["sha256"], h["sha256"]);
        }
    }
    let actions = graph
        .values()
        .filter(|e| e["@type"] == "CreateAction")
        .count();
    assert_eq!(actions, 11 + 1);
    // Parameters are PropertyValues: the sweeps' F0 among them.
    assert!(graph.values().any(|e| e["@type"] == "PropertyValue"
        && e["name"] == "model.F0"
        && e["value"] == "150000.0"));
    // An unknown format is a usage error; a tampered artefact is refused, not exported.
    let o = p.run(&["provenance", "--export", "zip", "x"]);
    assert_eq!(o.status.code(), Some(2));
    let svg = p.path().join("figures/toy_fig.svg");
    let fig_fp = v["fingerprint"].as_str().unwrap();
    let stored = p
        .store()
        .join("objects")
        .join(fig_fp)
        .join("publish/figures/toy_fig.svg");
    let mut bytes = fs::read(&stored).unwrap();
    bytes[10] ^= 1;
    fs::write(&stored, bytes).unwrap();
    let o = p.run(&["provenance", "--export", "ro-crate", "crate2"]);
    // A corrupt store is a failure of the work (1), not a usage error (2).
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("swimopt verify"));
    assert!(svg.is_file());
}

#[test]
fn the_study_run_exports_with_every_outline() {
    let p = Project::study("sweep, merge, front, allometry, similarity");
    p.expect(&["run", "--profile", "test"], 0);
    p.expect(&["provenance", "--export", "ro-crate", "out/crate"], 0);
    let graph = check_crate(&p.path().join("out/crate"));
    let outlines = fs::read_dir(p.path().join("data/outlines"))
        .unwrap()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "csv"))
        .count();
    let in_crate = graph
        .keys()
        .filter(|k| k.starts_with("data/outlines/"))
        .count();
    assert!(outlines >= 16);
    assert_eq!(in_crate, outlines);
}

#[test]
fn provenance_and_verify_read_the_fingerprint_of_a_png_figure() {
    let p = toy_project(TOY);
    p.expect(&["run"], 0);
    let v: Value =
        serde_json::from_str(&p.expect(&["provenance", "toy_fig", "--json"], 0)).unwrap();
    let fp = v["fingerprint"].as_str().unwrap();
    // A PNG as a figure stage writes it (the provenance contract's text chunks).
    let mut png = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png, 2, 2);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.add_text_chunk("swimopt:fingerprint".into(), fp.into())
            .unwrap();
        enc.add_text_chunk("swimopt:instance".into(), "toy_fig".into())
            .unwrap();
        let mut w = enc.write_header().unwrap();
        w.write_image_data(&[0; 12]).unwrap();
    }
    let file = p.path().join("elsewhere/toy_fig.png");
    fs::create_dir_all(file.parent().unwrap()).unwrap();
    fs::write(&file, &png).unwrap();
    let from_png: Value =
        serde_json::from_str(&p.expect(&["provenance", "elsewhere/toy_fig.png", "--json"], 0))
            .unwrap();
    assert_eq!(from_png["fingerprint"], fp);
    assert_eq!(ids(&from_png["lineage"]), toy_ids());
    // The lineage verifies; the PNG is not the published SVG, so the SVG is checked in place.
    p.expect(&["verify", "elsewhere/toy_fig.png"], 0);
    // A PNG without the chunk is an error naming the file.
    fs::write(&file, &png[..33]).unwrap();
    let o = p.run(&["provenance", "elsewhere/toy_fig.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("elsewhere/toy_fig.png"));
}
