//! The pipeline engine end to end: the built `swimopt` binary on temporary projects with the
//! engine's toy stages. Tests assert *what re-ran* (from the run records), never timings.
//! [`config`]: `pipeline.yaml` itself (the project's, malformed ones, typos).

mod config;

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::thread::sleep;
use std::time::Duration;

use crate::harness::{Project, BIN};

use crate::harness::TOY;

fn records(store: &Path) -> Vec<Value> {
    crate::harness::record_paths(store)
        .iter()
        .map(|p| serde_json::from_str(&fs::read_to_string(p).unwrap()).unwrap())
        .collect()
}

fn last_record(store: &Path) -> Value {
    records(store).pop().expect("a run record")
}

fn with_status(rec: &Value, status: &str) -> BTreeSet<String> {
    rec["instances"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["status"] == status)
        .map(|e| e["id"].as_str().unwrap().to_string())
        .collect()
}

fn executed(store: &Path) -> BTreeSet<String> {
    with_status(&last_record(store), "executed")
}

fn set(ids: &[&str]) -> BTreeSet<String> {
    ids.iter().map(|s| s.to_string()).collect()
}

use crate::harness::TOY_SWEEPS as SWEEPS;
const MERGES: &[&str] = &["toy_merge[m=0.1]", "toy_merge[m=1]", "toy_merge[m=10]"];

fn all_ids() -> BTreeSet<String> {
    let mut s = set(&SWEEPS);
    s.extend(set(MERGES));
    s.extend(set(&["toy_summary", "toy_fig"]));
    s
}

/// (instance id, artefact file) → bytes, for the instances of the latest run record.
fn artefacts(store: &Path) -> BTreeMap<(String, String), Vec<u8>> {
    let rec = last_record(store);
    let mut out = BTreeMap::new();
    for e in rec["instances"].as_array().unwrap() {
        let fp = e["fingerprint"].as_str().unwrap();
        for name in e["artefacts"].as_object().unwrap().keys() {
            let bytes = fs::read(store.join("objects").join(fp).join(name)).unwrap();
            out.insert((e["id"].as_str().unwrap().to_string(), name.clone()), bytes);
        }
    }
    out
}

/// Every path below `dir` whose name marks a temporary file or staging directory.
fn temp_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(rd) = fs::read_dir(dir) else {
        return out;
    };
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.contains(".tmp") || name.starts_with(".trash") {
            out.push(e.path());
        }
        if e.file_type().unwrap().is_dir() {
            out.extend(temp_files(&e.path()));
        }
    }
    out
}

#[test]
fn a_second_run_with_nothing_changed_executes_nothing() {
    let p = Project::new(TOY);
    p.ok(&["run"]);
    assert_eq!(executed(&p.store()), all_ids());
    p.ok(&["run"]);
    let rec = last_record(&p.store());
    assert_eq!(with_status(&rec, "executed"), set(&[]));
    assert_eq!(with_status(&rec, "fresh"), all_ids());
    assert_eq!(rec["status"], "ok");
    let st = String::from_utf8(p.ok(&["status"]).stdout).unwrap();
    assert_eq!(
        st.lines().filter(|l| l.starts_with("fresh")).count(),
        11,
        "{st}"
    );
}

#[test]
fn a_figure_setting_reruns_only_that_figure() {
    let p = Project::new(TOY);
    p.ok(&["run"]);
    p.write(&format!("{TOY}figures: {{toy_fig: {{title: restyled}}}}\n"));
    let st = String::from_utf8(p.ok(&["status"]).stdout).unwrap();
    let fig = st.lines().find(|l| l.contains("toy_fig")).unwrap();
    assert!(fig.starts_with("stale"), "{st}");
    assert!(
        fig.ends_with("param figures.toy_fig.title: \"toy\" → \"restyled\""),
        "{st}"
    );
    assert_eq!(
        st.lines().filter(|l| l.starts_with("fresh")).count(),
        10,
        "{st}"
    );
    p.ok(&["run"]);
    assert_eq!(executed(&p.store()), set(&["toy_fig"]));
    let svg = fs::read_to_string(p.path().join("figures/toy_fig.svg")).unwrap();
    assert!(svg.contains("<title>restyled</title>"));
}

#[test]
fn a_model_constant_reruns_the_sweep_and_everything_downstream() {
    let p = Project::new(TOY);
    p.ok(&["run"]);
    p.write(&format!("{TOY}model: {{F0: 120000.0}}\n"));
    let st = String::from_utf8(p.ok(&["status"]).stdout).unwrap();
    assert!(st.contains("param model.F0: 150000.0 → 120000.0"), "{st}");
    assert!(st.contains("pending  toy_summary"), "{st}");
    p.ok(&["run"]);
    assert_eq!(executed(&p.store()), all_ids());
    let rec = last_record(&p.store());
    let sweep = &rec["instances"][0];
    assert_eq!(sweep["reasons"][0]["path"], "model.F0");
}

#[test]
fn early_cutoff_an_unchanged_output_leaves_its_dependants_fresh() {
    let p = Project::new(TOY);
    p.ok(&["run"]);
    // Every y is >= 0, so lowering the threshold changes the merges' parameters, not their output.
    p.write(&TOY.replace("toy: {rows: 50}", "toy: {rows: 50, merge_threshold: -2.0}"));
    p.ok(&["run"]);
    let rec = last_record(&p.store());
    assert_eq!(with_status(&rec, "executed"), set(MERGES));
    assert!(with_status(&rec, "fresh").contains("toy_summary"));
    assert!(with_status(&rec, "fresh").contains("toy_fig"));
}

#[test]
fn a_code_change_in_the_figure_module_reruns_only_the_figure() {
    let p = Project::new(TOY);
    p.ok(&["run"]);
    let o = p
        .cmd(&["run"])
        .env("SWIMOPT_TEST_CODE_SALT", "stages::toy::fig=edited")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(executed(&p.store()), set(&["toy_fig"]));
    let rec = last_record(&p.store());
    let fig = crate::harness::entry(&rec["instances"], "toy_fig");
    assert_eq!(fig["reasons"][0]["reason"], "code");
    assert_eq!(fig["reasons"][0]["module"], "stages::toy::fig");
    // A module in every toy stage's closure reruns them all.
    let o = p
        .cmd(&["run"])
        .env("SWIMOPT_TEST_CODE_SALT", "pipeline::frame=edited")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(executed(&p.store()), all_ids());
}

#[test]
fn jobs_1_and_jobs_2_give_bit_identical_artefacts() {
    let a = Project::new(TOY);
    let b = Project::new(TOY);
    a.ok(&["run", "--jobs", "1"]);
    b.ok(&["run", "--jobs", "2"]);
    let (x, y) = (artefacts(&a.store()), artefacts(&b.store()));
    assert!(x.len() >= 12);
    assert_eq!(x, y);
    assert_eq!(
        fs::read(a.path().join("figures/toy_fig.svg")).unwrap(),
        fs::read(b.path().join("figures/toy_fig.svg")).unwrap()
    );
}

#[test]
fn parquet_artefacts_read_back_with_polars_and_carry_their_fingerprint() {
    use swimopt::pipeline::store::{parquet_metadata, read_parquet};
    let p = Project::new(TOY);
    p.ok(&["run"]);
    let rec = last_record(&p.store());
    let e = &rec["instances"][0];
    let fp = e["fingerprint"].as_str().unwrap();
    let bytes = fs::read(
        p.store()
            .join("objects")
            .join(fp)
            .join("population.parquet"),
    )
    .unwrap();
    let df = read_parquet(&bytes).unwrap();
    assert_eq!(df.height(), 50);
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(names, ["m", "seed", "i", "x", "y"]);
    let md = parquet_metadata(&bytes).unwrap();
    assert_eq!(md["swimopt.fingerprint"], fp);
    assert_eq!(md["swimopt.instance"], e["id"].as_str().unwrap());
    let manifest: Value = serde_json::from_str(
        &fs::read_to_string(p.store().join("objects").join(fp).join("manifest.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(manifest["fingerprint"], fp);
    assert_eq!(manifest["build"]["evaluations"], 52); // 4 steps of ceil(50/4)
}

#[test]
fn a_truncated_or_altered_artefact_is_detected_and_recomputed() {
    let p = Project::new(TOY);
    p.ok(&["run"]);
    let rec = last_record(&p.store());
    let fp_of = |id: &str| crate::harness::fingerprint_of(&rec, id);
    let before = artefacts(&p.store());
    // Flip one byte of a sweep, truncate a merge.
    let sweep = p
        .store()
        .join("objects")
        .join(fp_of(SWEEPS[2]))
        .join("population.parquet");
    let mut bytes = fs::read(&sweep).unwrap();
    bytes[20] ^= 0xff;
    fs::write(&sweep, bytes).unwrap();
    let merge = p
        .store()
        .join("objects")
        .join(fp_of(MERGES[0]))
        .join("population.parquet");
    let bytes = fs::read(&merge).unwrap();
    fs::write(&merge, &bytes[..bytes.len() / 2]).unwrap();
    let st = String::from_utf8(p.ok(&["status"]).stdout).unwrap();
    assert!(st.contains(&format!("corrupt  {}", SWEEPS[2])), "{st}");
    let o = p.ok(&["run"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("corrupt"), "{err}");
    assert_eq!(executed(&p.store()), set(&[SWEEPS[2], MERGES[0]]));
    assert_eq!(artefacts(&p.store()), before);
}

#[test]
fn sigkill_at_several_points_then_rerun_gives_the_uninterrupted_artefacts() {
    let reference = Project::new(TOY);
    reference.ok(&["run"]);
    let expected = artefacts(&reference.store());

    let slow = TOY.replace("toy: {rows: 50}", "toy: {rows: 50, sleep_ms: 25}");
    let p = Project::new(&slow);
    for delay_ms in [30, 120, 250, 400] {
        let mut child = p
            .cmd(&["run", "--jobs", "2", "-q"])
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        sleep(Duration::from_millis(delay_ms));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        // Whatever is in the store is complete: every stored instance verifies.
        let st = String::from_utf8(p.ok(&["status"]).stdout).unwrap();
        assert!(!st.contains("corrupt"), "{st}");
    }
    p.ok(&["run", "--jobs", "2"]);
    assert_eq!(last_record(&p.store())["status"], "ok");
    assert_eq!(artefacts(&p.store()), expected);
    assert_eq!(temp_files(&p.store()), Vec::<PathBuf>::new());
    assert_eq!(temp_files(&p.path().join("figures")), Vec::<PathBuf>::new());
}

#[test]
fn two_concurrent_runs_on_one_store_compute_each_instance_once() {
    let reference = Project::new(TOY);
    reference.ok(&["run"]);
    let expected = artefacts(&reference.store());

    let slow = TOY.replace("toy: {rows: 50}", "toy: {rows: 50, sleep_ms: 10}");
    let p = Project::new(&slow);
    let a = p.cmd(&["run", "--jobs", "2", "-q"]).spawn().unwrap();
    let b = p.cmd(&["run", "--jobs", "2", "-q"]).spawn().unwrap();
    for mut c in [a, b] {
        assert_eq!(c.wait().unwrap().code(), Some(0));
    }
    let recs = records(&p.store());
    assert_eq!(recs.len(), 2);
    let (x, y) = (
        with_status(&recs[0], "executed"),
        with_status(&recs[1], "executed"),
    );
    assert!(
        x.is_disjoint(&y),
        "computed twice: {:?}",
        x.intersection(&y).collect::<Vec<_>>()
    );
    let union: BTreeSet<String> = x.union(&y).cloned().collect();
    assert_eq!(union, all_ids());
    assert_eq!(artefacts(&p.store()), expected);
    p.ok(&["run"]);
    assert_eq!(executed(&p.store()), set(&[]));
}

#[test]
fn a_failing_stage_exits_1_and_skips_its_dependants_only() {
    let p = Project::new(&TOY.replace("toy: {rows: 50}", "toy: {rows: 50, fail_masses: [1.0]}"));
    let o = p.run(&["run", "--jobs", "1"]);
    assert_eq!(o.status.code(), Some(1));
    let rec = last_record(&p.store());
    assert_eq!(rec["status"], "failed");
    assert_eq!(
        with_status(&rec, "failed"),
        set(&["toy_sweep[m=1,seed=1]", "toy_sweep[m=1,seed=2]"])
    );
    assert_eq!(
        with_status(&rec, "skipped"),
        set(&["toy_merge[m=1]", "toy_summary", "toy_fig"])
    );
    assert!(with_status(&rec, "executed").contains("toy_merge[m=10]"));
}

#[test]
fn a_panicking_stage_fails_its_instance_not_the_run() {
    let p = Project::new(&TOY.replace("toy: {rows: 50}", "toy: {rows: 50, panic_masses: [10.0]}"));
    let o = p.run(&["run"]);
    assert_eq!(o.status.code(), Some(1));
    let rec = last_record(&p.store());
    assert_eq!(
        with_status(&rec, "failed"),
        set(&["toy_sweep[m=10,seed=1]", "toy_sweep[m=10,seed=2]"])
    );
    let e = rec["instances"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["status"] == "failed")
        .unwrap();
    assert!(e["error"]
        .as_str()
        .unwrap()
        .contains("stage panicked: toy panic requested"));
    assert!(with_status(&rec, "executed").contains("toy_merge[m=1]"));
}

#[test]
fn only_runs_the_named_stage_and_its_upstream() {
    let p = Project::new(TOY);
    p.ok(&["run", "--only", "toy_merge"]);
    let mut want = set(&SWEEPS);
    want.extend(set(MERGES));
    assert_eq!(executed(&p.store()), want);
    p.ok(&["run", "--only", "toy_sweep[m=1,seed=2]"]);
    assert_eq!(executed(&p.store()), set(&[]));
    let o = p.run(&["run", "--only", "toy_merj"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `toy_merge`"));
}

#[test]
fn run_instance_computes_one_instance_whose_inputs_are_stored() {
    let p = Project::new(TOY);
    let o = p.run(&["run-instance", "toy_merge[m=1]"]);
    assert_eq!(o.status.code(), Some(1), "inputs are not in the store yet");
    p.ok(&["run-instance", "toy_sweep[m=1,seed=1]"]);
    assert_eq!(executed(&p.store()), set(&["toy_sweep[m=1,seed=1]"]));
    // By fingerprint, as a Slurm array task would.
    let st = String::from_utf8(p.ok(&["status"]).stdout).unwrap();
    assert!(st.contains("fresh    toy_sweep[m=1,seed=1]"), "{st}");
    p.ok(&["run", "--only", "toy_sweep"]);
    let rec = last_record(&p.store());
    let fp = crate::harness::fingerprint_of(&rec, "toy_sweep[m=1,seed=2]");
    p.ok(&["run-instance", &fp[..16]]);
    assert_eq!(
        with_status(&last_record(&p.store()), "fresh"),
        set(&["toy_sweep[m=1,seed=2]"])
    );
    p.ok(&["run-instance", "toy_merge[m=1]"]);
    assert_eq!(executed(&p.store()), set(&["toy_merge[m=1]"]));
}

#[test]
fn gc_removes_what_no_run_record_refers_to() {
    let p = Project::new(TOY);
    p.ok(&["run"]);
    p.write(&format!("{TOY}model: {{F0: 120000.0}}\n"));
    p.ok(&["run"]);
    let dry = String::from_utf8(p.ok(&["gc", "--dry-run"]).stdout).unwrap();
    assert_eq!(dry, "", "both runs are recorded: nothing to collect");
    // Forget the first run: its instances become garbage, except the early-cut ones reused.
    let recs: Vec<PathBuf> = {
        let mut v: Vec<PathBuf> = fs::read_dir(p.store().join("runs"))
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .collect();
        v.sort();
        v
    };
    fs::remove_file(&recs[0]).unwrap();
    let dry = String::from_utf8(p.ok(&["gc", "--dry-run"]).stdout).unwrap();
    assert_eq!(dry.lines().count(), 11, "{dry}");
    let objects = fs::read_dir(p.store().join("objects")).unwrap().count();
    p.ok(&["gc"]);
    assert_eq!(
        fs::read_dir(p.store().join("objects")).unwrap().count(),
        objects - 11
    );
    p.ok(&["run"]);
    assert_eq!(executed(&p.store()), set(&[]));
}

#[test]
fn dag_prints_a_tree_dot_and_mermaid() {
    let p = Project::new(TOY);
    let text = String::from_utf8(p.ok(&["dag"]).stdout).unwrap();
    assert!(text.starts_with("toy_fig\n└── toy_summary\n"), "{text}");
    let dot = String::from_utf8(p.ok(&["dag", "--format", "dot"]).stdout).unwrap();
    assert!(
        dot.contains("\"toy_sweep[m=1,seed=1]\" -> \"toy_merge[m=1]\";"),
        "{dot}"
    );
    let mm = String::from_utf8(p.ok(&["dag", "--format", "mermaid"]).stdout).unwrap();
    assert!(mm.starts_with("flowchart LR\n"), "{mm}");
    assert!(mm.contains(" --> "), "{mm}");
}

#[test]
fn every_verb_has_help() {
    let p = Project::new(TOY);
    for verb in ["run", "status", "dag", "gc", "run-instance"] {
        let o = p.ok(&[verb, "--help"]);
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(
            text.contains("--config") && text.contains("--store"),
            "{verb}: {text}"
        );
    }
}

#[test]
fn status_json_lists_every_instance_with_its_state_and_fingerprint() {
    let p = Project::new(TOY);
    p.ok(&["run", "--only", "toy_sweep"]);
    let v: Value = serde_json::from_slice(&p.ok(&["status", "--json"]).stdout).unwrap();
    let v = v.as_array().unwrap();
    assert_eq!(v.len(), 11);
    assert!(v[..6]
        .iter()
        .all(|e| e["state"] == "fresh" && e["fingerprint"].is_string()));
    assert_eq!(v[6]["state"], "missing");
    assert_eq!(v[10]["state"], "pending");
    assert!(v[10]["fingerprint"].is_null());
}

#[test]
fn dag_and_status_create_no_store() {
    let p = Project::new(TOY);
    p.ok(&["dag"]);
    p.ok(&["status"]);
    assert!(!p.store().exists());
}

#[test]
fn the_store_can_live_elsewhere() {
    let p = Project::new(TOY);
    let other = tempfile::tempdir().unwrap();
    let dir = other.path().join("shared-store");
    p.ok(&["run", "--store", dir.to_str().unwrap()]);
    assert!(!p.store().exists());
    assert_eq!(executed(&dir), all_ids());
}

#[test]
fn ctrl_c_stops_cleanly_and_a_rerun_completes() {
    let reference = Project::new(TOY);
    reference.ok(&["run"]);
    let expected = artefacts(&reference.store());

    let slow = TOY.replace("toy: {rows: 50}", "toy: {rows: 50, sleep_ms: 25}");
    let p = Project::new(&slow);
    let child = p
        .cmd(&["run", "--jobs", "1"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once the first instance is stored (the handler is installed by then).
    let objects = p.store().join("objects");
    while fs::read_dir(&objects)
        .map(|rd| {
            rd.flatten()
                .all(|e| e.file_name().to_string_lossy().starts_with('.'))
        })
        .unwrap_or(true)
    {
        sleep(Duration::from_millis(5));
    }
    // SAFETY: sending SIGINT to our own child process.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rec = last_record(&p.store());
    assert_eq!(rec["status"], "cancelled");
    assert!(!with_status(&rec, "cancelled").is_empty());
    assert_eq!(temp_files(&p.store()), Vec::<PathBuf>::new());
    p.ok(&["run"]);
    assert_eq!(artefacts(&p.store()), expected);
}

#[test]
fn a_changed_data_file_reruns_only_the_instance_that_reads_it() {
    let yaml = format!("{TOY}figures: {{toy_fig: {{overlay: data/obs.csv}}}}\n");
    let p = Project::new(&yaml);
    let o = p.run(&["run"]);
    assert_eq!(o.status.code(), Some(1), "the data file is missing");
    assert!(String::from_utf8_lossy(&o.stderr).contains("data file data/obs.csv"));
    fs::create_dir_all(p.path().join("data")).unwrap();
    fs::write(p.path().join("data/obs.csv"), "m,U\n1,0.5\n").unwrap();
    p.ok(&["run"]);
    assert_eq!(executed(&p.store()), set(&["toy_fig"]));
    fs::write(p.path().join("data/obs.csv"), "m,U\n1,0.5\n10,1.1\n").unwrap();
    let st = String::from_utf8(p.ok(&["status"]).stdout).unwrap();
    assert!(st.contains("data file data/obs.csv changed"), "{st}");
    p.ok(&["run"]);
    assert_eq!(executed(&p.store()), set(&["toy_fig"]));
    let svg = fs::read_to_string(p.path().join("figures/toy_fig.svg")).unwrap();
    assert!(svg.contains("overlay: 4 lines"), "{svg}");
}

#[test]
fn leftovers_of_a_crash_mid_commit_are_cleaned_and_the_instance_recomputed() {
    let p = Project::new(TOY);
    p.ok(&["run"]);
    let expected = artefacts(&p.store());
    let rec = last_record(&p.store());
    let fp = rec["instances"][3]["fingerprint"]
        .as_str()
        .unwrap()
        .to_string();
    // A crash between staging and rename: the object is absent, its half-written staging
    // directory and a dead process's temporary record are left behind.
    let objects = p.store().join("objects");
    fs::remove_dir_all(objects.join(&fp)).unwrap();
    let staging = objects.join(format!(".tmp-{fp}"));
    fs::create_dir_all(&staging).unwrap();
    fs::write(staging.join("population.parquet"), b"PAR1 half").unwrap();
    let dead = p
        .store()
        .join("runs")
        .join(".20260101T000000.000Z-0.json.tmp-999999999");
    fs::write(&dead, b"{").unwrap();
    let st = String::from_utf8(p.ok(&["status"]).stdout).unwrap();
    assert!(st.contains("artefacts not in the store"), "{st}");
    p.ok(&["run"]);
    assert_eq!(
        executed(&p.store()),
        set(&[rec["instances"][3]["id"].as_str().unwrap()])
    );
    assert_eq!(artefacts(&p.store()), expected);
    assert_eq!(temp_files(&p.store()), Vec::<PathBuf>::new());
}
