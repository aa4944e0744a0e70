//! Hardening the edges (issue 25): one regression test per defect found by the fault campaign.
//! Each test drives the built `swimopt` binary on a temporary project (the engine's toy stages)
//! and asserts behaviour: exit statuses, what is written where, what is kept in the store.
//! docs/reliability.md lists the guarantees these tests hold the store to.

use serde_json::Value;
use std::fs;
use std::io::Read;
use std::os::unix::fs::FileTypeExt;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::thread::sleep;
use std::time::{Duration, Instant};

use crate::harness::{Project, BIN};

const TOY: &str = "\
pipeline: [toy_sweep, toy_merge, toy_summary, toy_fig]
masses: {list: [0.1, 1.0, 10.0]}
seeds: [1, 2]
toy: {rows: 20}
";

/// A good swimmer for `eval`.
const SWIMMER: &str = r#"{"m": 1.0, "xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0, 0]}"#;

fn object_dirs(p: &Project) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(p.store().join("objects"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

/// Wait for `child` at most `limit`; kill it (and fail) if it is still running then.
fn wait_at_most(mut child: Child, limit: Duration, what: &str) -> std::process::ExitStatus {
    let t0 = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after {limit:?}");
        }
        sleep(Duration::from_millis(20));
    }
}

fn executed(rec: &Value) -> Vec<String> {
    rec["instances"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["status"] == "executed")
        .map(|e| e["id"].as_str().unwrap().to_string())
        .collect()
}

fn mkfifo(p: &Path) {
    let c = std::ffi::CString::new(p.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0, "mkfifo");
}

fn file_type(p: &Path) -> fs::FileType {
    fs::symlink_metadata(p).unwrap().file_type()
}

// 1. ------------------------------------------------------------------------------------------

#[test]
fn eval_input_that_is_a_directory_ends_with_one_error_not_endless_output() {
    let dir = tempfile::tempdir().unwrap();
    // --input DIR: the input cannot be read at all: a usage error, at once.
    let child = Command::new(BIN)
        .args(["eval", "--input"])
        .arg(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait_at_most(child, Duration::from_secs(10), "eval --input DIR");
    assert_eq!(status.code(), Some(2));
    // Standard input that is a directory: every read fails the same way. One error line, then
    // the input ends with exit 1.
    let out_path = dir.path().join("out.jsonl");
    let child = Command::new(BIN)
        .arg("eval")
        .stdin(fs::File::open(dir.path()).unwrap())
        .stdout(fs::File::create(&out_path).unwrap())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let status = wait_at_most(child, Duration::from_secs(10), "eval < DIR");
    assert_eq!(status.code(), Some(1));
    let text = fs::read_to_string(&out_path).unwrap();
    assert_eq!(text.lines().count(), 1, "{}", &text[..text.len().min(500)]);
    let v: Value = serde_json::from_str(text.trim()).unwrap();
    assert_eq!(v["ok"], false);
    assert!(v["error"].as_str().unwrap().contains("cannot read"), "{v}");
}

// 2. ------------------------------------------------------------------------------------------

fn optimise(dir: &Path, output: &Path, log: Option<&Path>) -> Output {
    let mut c = Command::new(BIN);
    c.current_dir(dir).args([
        "optimise",
        "--problem",
        "zdt1",
        "--population",
        "8",
        "--evaluations",
        "200",
        "--output",
    ]);
    c.arg(output);
    if let Some(l) = log {
        c.arg("--log").arg(l);
    }
    c.output().unwrap()
}

#[test]
fn optimise_writes_through_fifos_and_symlinks_and_refuses_a_directory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A symlink to an existing file: the file gets the front, the link stays a link.
    fs::write(d.join("target.csv"), "old\n").unwrap();
    std::os::unix::fs::symlink("target.csv", d.join("link.csv")).unwrap();
    // A dangling symlink: its target is created, as `>` in a shell does.
    std::os::unix::fs::symlink("made.csv", d.join("dangling.csv")).unwrap();
    let o = optimise(d, &d.join("link.csv"), Some(&d.join("dangling.csv")));
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    assert!(file_type(&d.join("link.csv")).is_symlink());
    assert!(fs::read_to_string(d.join("target.csv"))
        .unwrap()
        .starts_with("f1,f2,x1"));
    assert!(file_type(&d.join("dangling.csv")).is_symlink());
    assert!(fs::read_to_string(d.join("made.csv"))
        .unwrap()
        .starts_with("generation,"));
    // A FIFO: written through, still a FIFO afterwards.
    let fifo = d.join("fifo");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut s = String::new();
            fs::File::open(fifo)
                .unwrap()
                .read_to_string(&mut s)
                .unwrap();
            s
        })
    };
    let o = optimise(d, &fifo, None);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    // (Checked before joining: had it been replaced, the reader would wait forever.)
    assert!(file_type(&fifo).is_fifo(), "the FIFO was replaced");
    assert!(reader.join().unwrap().starts_with("f1,f2,x1"));
    // A directory: refused with exit 2, nothing created in it.
    fs::create_dir(d.join("out")).unwrap();
    let o = optimise(d, &d.join("out"), None);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert_eq!(fs::read_dir(d.join("out")).unwrap().count(), 0);
    // A device that is full (only reached once the FIFO and link checks above hold, so a
    // regression cannot replace it): a message and exit 1, the device untouched.
    if Path::new("/dev/full").exists() {
        let o = optimise(d, Path::new("/dev/full"), None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains("/dev/full") && !err.contains("points written"),
            "{err}"
        );
        assert!(file_type(Path::new("/dev/full")).is_char_device());
    }
}

// 3. ------------------------------------------------------------------------------------------

#[test]
fn gc_stops_at_an_unreadable_run_record_and_removes_nothing() {
    let p = Project::new(TOY);
    p.expect_both(&["run", "-q"], 0);
    let before = object_dirs(&p);
    let record = p.records().pop().unwrap();
    let text = fs::read(&record).unwrap();
    fs::write(&record, &text[..text.len() / 2]).unwrap();
    let (out, err) = p.expect_both(&["gc"], 1);
    assert_eq!(out, "");
    let name = record.file_name().unwrap().to_string_lossy().into_owned();
    assert!(err.contains(&name), "the message names the record: {err}");
    assert!(err.contains("--ignore-unreadable-records"), "{err}");
    assert_eq!(object_dirs(&p), before, "nothing removed");
    p.expect_both(&["gc", "--dry-run"], 1);
    // With the flag typed, the record is ignored (and its instances are garbage).
    let (out, _) = p.expect_both(&["gc", "--ignore-unreadable-records"], 0);
    assert_eq!(out.lines().count(), before.len(), "{out}");
    assert_eq!(object_dirs(&p), Vec::<String>::new());
}

// 4. ------------------------------------------------------------------------------------------

#[test]
fn anything_at_an_objects_path_that_is_not_an_object_is_moved_aside_and_recomputed() {
    let p = Project::new(TOY);
    p.expect_both(&["run", "-q"], 0);
    let objects = object_dirs(&p);
    let (a, b) = (&objects[0], &objects[1]);
    let dir_a = p.store().join("objects").join(a);
    let dir_b = p.store().join("objects").join(b);
    fs::remove_dir_all(&dir_a).unwrap();
    fs::write(&dir_a, "not an object").unwrap();
    fs::remove_dir_all(&dir_b).unwrap();
    std::os::unix::fs::symlink("/nonexistent/swimopt-object", &dir_b).unwrap();
    p.expect_both(&["run", "-q"], 0);
    assert_eq!(executed(&p.last_record()).len(), 2, "both recomputed");
    assert!(dir_a.join("manifest.json").is_file());
    assert!(file_type(&dir_b).is_dir());
    assert_eq!(object_dirs(&p), objects);
    p.expect_both(&["run", "-q"], 0);
    assert_eq!(executed(&p.last_record()), Vec::<String>::new());
    // A leftover staging or trash entry that is a plain file does not break the store either.
    fs::write(p.store().join("objects").join(format!(".trash-{a}")), "x").unwrap();
    fs::write(p.store().join("objects").join(format!(".tmp-{b}")), "x").unwrap();
    p.expect_both(&["run", "-q"], 0);
    p.expect_both(&["gc"], 0);
}

// 5. ------------------------------------------------------------------------------------------

#[test]
fn sizes_beyond_their_documented_maximum_exit_2_naming_the_field() {
    for (yaml, field) in [
        (
            "optimiser: {population: 1000000000000}",
            "optimiser.population",
        ),
        (
            "optimiser: {generations: 1000000000000000}",
            "optimiser.generations",
        ),
        (
            "profiles: {big: {masses: {list: [], b_to: 1000000000}}}",
            "profiles.big.masses",
        ),
        (
            "stages: {nsga2: {population: 100000000}}",
            "stages.nsga2.population",
        ),
        (
            "stages: {similarity: {samples: 1000000000}}",
            "stages.similarity.samples",
        ),
        ("executor: {jobs: 50000}", "executor.jobs"),
        (
            "profiles: {big: {toy: {rows: 1000000000000}}}",
            "profiles.big.toy.rows",
        ),
        (
            "profiles: {big: {optimiser: {population: 10000000}}}",
            "profiles.big.optimiser.population",
        ),
    ] {
        let p = Project::new(&format!("{TOY}{yaml}\n"));
        let child = p
            .cmd(&["status"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{yaml}: {err}");
        assert!(
            err.contains(field) && err.contains("at most"),
            "{yaml}: {err}"
        );
    }
    let p = Project::new(TOY);
    let (_, err) = p.expect_both(&["run", "--jobs", "50000"], 2);
    assert!(err.contains("--jobs") && err.contains("at most"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for (args, option) in [
        (&["--problem", "zdt1", "--dim", "100000"][..], "--dim"),
        (
            &["--problem", "zdt1", "--population", "100000000"][..],
            "--population",
        ),
        (
            &["--problem", "zdt1", "--threads", "100000"][..],
            "--threads",
        ),
        (
            &["--problem", "zdt1", "--evaluations", "100000000000000"][..],
            "--evaluations",
        ),
        (
            &[
                "--problem",
                "zdt1",
                "--dim",
                "1000",
                "--population",
                "50000",
            ][..],
            "memory",
        ),
    ] {
        let (_, err) = p.expect_both(
            &[&["optimise", "--output", "front.csv"][..], args].concat(),
            2,
        );
        assert!(err.contains(option), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

// 6. ------------------------------------------------------------------------------------------

#[test]
fn a_full_stdout_gives_a_message_and_exit_1_not_a_panic() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let p = Project::new(TOY);
    p.expect_both(&["run", "-q"], 0);
    p.expect_both(&["run", "-q"], 0);
    for args in [
        &["status"][..],
        &["status", "--json"],
        &["dag"],
        &["provenance", "toy_fig"],
        &["diff", "--no-figures"],
        &["verify"],
        &["gc", "--dry-run"],
    ] {
        let out = p
            .cmd(args)
            .stdout(
                fs::OpenOptions::new()
                    .write(true)
                    .open("/dev/full")
                    .unwrap(),
            )
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        // `gc --dry-run` has nothing to list here (both runs are recorded): nothing is written.
        let want = if args[0] == "gc" { 0 } else { 1 };
        assert_eq!(out.status.code(), Some(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        if want == 1 {
            assert!(err.contains("standard output"), "{args:?}: {err}");
        }
    }
}

// 7. ------------------------------------------------------------------------------------------

#[test]
fn verify_lists_every_missing_or_garbage_manifest_and_exits_1() {
    let p = Project::new(TOY);
    p.expect_both(&["run", "-q"], 0);
    let rec = p.last_record();
    let fp_of = |id: &str| crate::harness::fingerprint_of(&rec, id);
    let objects = p.store().join("objects");
    let gone = fp_of("toy_sweep[m=0.1,seed=1]");
    let garbage = fp_of("toy_sweep[m=1,seed=2]");
    let summary = fp_of("toy_summary");
    fs::remove_dir_all(objects.join(&gone)).unwrap();
    fs::write(objects.join(&garbage).join("manifest.json"), "{ not json").unwrap();
    // A flipped artefact still counts too.
    let merge = fp_of("toy_merge[m=10]");
    let pq = objects.join(&merge).join("population.parquet");
    let mut bytes = fs::read(&pq).unwrap();
    bytes[10] ^= 0xff;
    fs::write(&pq, bytes).unwrap();
    let (out, _) = p.expect_both(&["verify"], 1);
    let mismatches: Vec<&str> = out.lines().filter(|l| l.starts_with("MISMATCH")).collect();
    assert!(out.contains(&gone), "{out}");
    assert!(out.contains(&garbage), "{out}");
    assert!(out.contains("population.parquet"), "{out}");
    assert!(mismatches.len() >= 3, "{out}");
    assert!(out.lines().last().unwrap().starts_with("FAILED"), "{out}");
    // Naming a figure whose lineage has the missing input: the same, exit 1.
    let (out, _) = p.expect_both(&["verify", "toy_fig"], 1);
    assert!(out.contains(&gone) && out.contains(&garbage), "{out}");
    // The summary itself is intact and is still checked.
    assert!(!out.contains(&format!("{summary}/")), "{out}");
}

// 8. ------------------------------------------------------------------------------------------

#[test]
fn figure_out_dir_is_normalised_or_rejected_and_unknown_species_are_rejected_at_load() {
    for (given, published) in [
        ("figs/", "figs"),
        ("./figs", "figs"),
        ("figs//x", "figs/x"),
        ("./a/./b/", "a/b"),
    ] {
        let p = Project::new(&format!("{TOY}figures: {{out_dir: '{given}'}}\n"));
        p.expect_both(&["run", "-q"], 0);
        assert!(
            p.path().join(published).join("toy_fig.svg").is_file(),
            "{given}"
        );
    }
    for bad in [".", "./", "", "/abs", "a/../b", "my figs", ".hidden"] {
        let p = Project::new(&format!("{TOY}figures: {{out_dir: '{bad}'}}\n"));
        let (_, err) = p.expect_both(&["status"], 2);
        assert!(err.contains("figures.out_dir"), "{bad:?}: {err}");
    }
    let p = Project::new(&format!(
        "{TOY}stages: {{similarity: {{species: [krm_atlantic_cod_39cm, krm_atlantic_cod]}}}}\n"
    ));
    let (_, err) = p.expect_both(&["status"], 2);
    assert!(err.contains("stages.similarity.species[1]"), "{err}");
    assert!(
        err.contains("krm_atlantic_cod_39cm"),
        "the closest outline: {err}"
    );
    let p = Project::new(&format!(
        "{TOY}stages: {{similarity: {{species: [krm_atlantic_cod_39cm]}}}}\n"
    ));
    p.expect_both(&["status"], 0);
}

// 9. ------------------------------------------------------------------------------------------

#[test]
fn eval_and_optimise_honour_config_or_reject_it() {
    let dir = tempfile::tempdir().unwrap();
    let eval = |args: &[&str]| -> (i32, String, String) {
        let mut child = Command::new(BIN)
            .current_dir(dir.path())
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        use std::io::Write;
        // A command rejected before it reads its input closes the pipe: not an error here.
        let _ = child
            .stdin
            .take()
            .unwrap()
            .write_all(format!("{SWIMMER}\n").as_bytes());
        let o = child.wait_with_output().unwrap();
        (
            o.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    // A config that does not exist: exit 2 naming it.
    let (code, _, err) = eval(&["--config", "nope.yaml", "eval"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("nope.yaml"), "{err}");
    // The study's model constants apply.
    fs::write(dir.path().join("weak.yaml"), "model: {F0: 75000.0}\n").unwrap();
    let (code, plain, _) = eval(&["eval"]);
    assert_eq!(code, 0);
    let (code, weak, err) = eval(&["--config", "weak.yaml", "eval"]);
    assert_eq!(code, 0, "{err}");
    let mu = |s: &str| -> f64 {
        let v: Value = serde_json::from_str(s.trim()).unwrap();
        v["mu_max"].as_f64().unwrap()
    };
    let ratio = mu(&weak) / mu(&plain);
    assert!(
        (ratio - 2.0).abs() < 1e-9,
        "μ_max = stress/F0: ratio {ratio}"
    );
    // A line's own params still win over the config's.
    let line =
        r#"{"m": 1.0, "xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0, 0], "params": {"F0": 150000.0}}"#;
    fs::write(dir.path().join("in.jsonl"), format!("{line}\n")).unwrap();
    let (_, own, _) = eval(&["--config", "weak.yaml", "eval", "--input", "in.jsonl"]);
    assert_eq!(mu(&own), mu(&plain));
    // A bad config is a configuration error.
    fs::write(dir.path().join("bad.yaml"), "model: {F0: -1}\n").unwrap();
    let (code, _, err) = eval(&["--config", "bad.yaml", "eval"]);
    assert_eq!(code, 2);
    assert!(err.contains("model.F0"), "{err}");
    // optimise: a test problem has no model: --config is refused; a missing one is named.
    for args in [
        &[
            "--config",
            "weak.yaml",
            "optimise",
            "--problem",
            "zdt1",
            "--output",
            "f.csv",
        ][..],
        &[
            "--config",
            "nope.yaml",
            "optimise",
            "--problem",
            "swimmer",
            "--mass",
            "1",
            "--output",
            "f.csv",
        ],
        &["--store", "st", "eval"],
    ] {
        let (code, _, err) = eval(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("--config") || err.contains("nope.yaml") || err.contains("--store"),
            "{err}"
        );
    }
}

// 10. -----------------------------------------------------------------------------------------

#[test]
fn eval_writes_one_line_per_input_line_and_accepts_a_byte_order_mark() {
    let dir = tempfile::tempdir().unwrap();
    let input = format!("\u{feff}{SWIMMER}\n\n   \n{SWIMMER}\n");
    fs::write(dir.path().join("in.jsonl"), input).unwrap();
    let o = Command::new(BIN)
        .args(["eval", "--input"])
        .arg(dir.path().join("in.jsonl"))
        .output()
        .unwrap();
    let lines: Vec<Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4, "{lines:?}");
    assert_eq!(lines[0]["ok"], true, "{}", lines[0]);
    assert_eq!(lines[1]["ok"], false);
    assert!(lines[1]["error"].as_str().unwrap().starts_with("line 2: "));
    assert!(lines[2]["error"].as_str().unwrap().starts_with("line 3: "));
    assert_eq!(lines[3]["ok"], true);
    assert_eq!(o.status.code(), Some(1), "a blank line is a bad line");
    // An over-long line is one error line, and the next line is still read.
    let long = format!(
        "{{\"m\": 1.0, \"id\": \"{}\"}}\n{SWIMMER}\n",
        "x".repeat(3 << 20)
    );
    fs::write(dir.path().join("long.jsonl"), long).unwrap();
    let o = Command::new(BIN)
        .args(["eval", "--input"])
        .arg(dir.path().join("long.jsonl"))
        .output()
        .unwrap();
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert!(text.len() < 2000, "the error does not echo the line");
    assert!(lines[0]["error"].as_str().unwrap().contains("longer than"));
    assert_eq!(lines[1]["ok"], true);
}

// 11. -----------------------------------------------------------------------------------------

#[test]
fn verify_with_an_unknown_profile_is_a_usage_error_before_any_work() {
    let p = Project::new(&format!("{TOY}profiles: {{small: {{toy: {{rows: 5}}}}}}\n"));
    p.expect_both(&["run", "-q"], 0);
    let (out, err) = p.expect_both(&["verify", "--profile", "nope", "--recompute", "1"], 2);
    assert_eq!(out, "", "no work done");
    assert!(
        err.contains("no profile `nope`") && err.contains("small"),
        "{err}"
    );
}

// 12. -----------------------------------------------------------------------------------------

/// Not a timing test: the limits are 10 to 20 times what the fixed code needs on a loaded
/// 2-core machine; the quadratic code took 48 s and 122 s there.
#[test]
fn planning_40000_instances_and_rejecting_deep_yaml_take_seconds() {
    let masses: Vec<String> = (1..=10_000).map(|i| i.to_string()).collect();
    let p = Project::new(&format!(
        "pipeline: [toy_sweep, toy_merge, toy_summary]\nmasses: {{list: [{}]}}\nseeds: [1, 2, 3]\n",
        masses.join(", ")
    ));
    let child = p
        .cmd(&["dag", "--format", "dot"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.lines().filter(|l| !l.contains("->")).count(),
        40_001 + 4
    );
    assert!(t0.elapsed() < Duration::from_secs(20), "{:?}", t0.elapsed());

    let deep = format!("pipeline: {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
    let p = Project::new(&deep);
    let child = p
        .cmd(&["dag"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("nested more than 64") && err.contains("line 1"),
        "{err}"
    );
    assert!(err.len() < 1000, "{err}");
    assert!(t0.elapsed() < Duration::from_secs(20), "{:?}", t0.elapsed());
}

// 13. -----------------------------------------------------------------------------------------

#[test]
fn sigterm_and_sighup_cancel_a_run_with_a_record_and_exit_143_or_129() {
    for (signal, code) in [(libc::SIGTERM, 143), (libc::SIGHUP, 129)] {
        let p = Project::new(&TOY.replace("toy: {rows: 20}", "toy: {rows: 20, sleep_ms: 25}"));
        let child = p
            .cmd(&["run", "--jobs", "1", "-q"])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let objects = p.store().join("objects");
        let t0 = Instant::now();
        while fs::read_dir(&objects)
            .map(|rd| {
                rd.flatten()
                    .all(|e| e.file_name().to_string_lossy().starts_with('.'))
            })
            .unwrap_or(true)
        {
            assert!(t0.elapsed() < Duration::from_secs(60));
            sleep(Duration::from_millis(5));
        }
        // SAFETY: signalling our own child.
        unsafe { libc::kill(child.id() as i32, signal) };
        let out = child.wait_with_output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(code),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(p.last_record()["status"], "cancelled");
        p.expect_both(&["run", "-q"], 0);
    }
}

#[test]
fn extreme_masses_get_short_finite_ids() {
    let p = Project::new(
        "pipeline: [toy_sweep]\nseeds: [1]\nmasses: {list: [1e-310, 1e300, 0.001778]}\n",
    );
    let (out, _) = p.expect_both(&["dag"], 0);
    assert!(out.contains("toy_sweep[m=1e-310,seed=1]"), "{out}");
    assert!(out.contains("toy_sweep[m=1e300,seed=1]"), "{out}");
    assert!(out.contains("toy_sweep[m=0.001778,seed=1]"), "{out}");
    assert!(
        !out.contains("NaN") && out.lines().all(|l| l.len() < 60),
        "{out}"
    );
}

#[test]
fn error_messages_abbreviate_huge_bad_values_and_name_exact_lines() {
    // Two masses with one label among 50 000: the message does not list them all.
    let mut masses: Vec<String> = (1..=50_000).map(|i| format!("{i}.0")).collect();
    masses.push("1.00001".into());
    let p = Project::new(&format!(
        "pipeline: [toy_sweep]\nmasses: {{list: [{}]}}\n",
        masses.join(", ")
    ));
    let (_, err) = p.expect_both(&["status"], 2);
    assert!(
        err.len() < 1000 && err.contains("masses"),
        "{} bytes",
        err.len()
    );
    let p = Project::new(&format!("pipeline: [{}]\n", "x".repeat(1 << 20)));
    let (_, err) = p.expect_both(&["status"], 2);
    assert!(err.len() < 1000, "{} bytes", err.len());
    // A huge bad value in an eval line.
    let dir = tempfile::tempdir().unwrap();
    let line = format!("{{\"m\": 1.0, \"xi\": \"{}\"}}\n", "9".repeat(500_000));
    fs::write(dir.path().join("in.jsonl"), line).unwrap();
    let o = Command::new(BIN)
        .args(["eval", "--input"])
        .arg(dir.path().join("in.jsonl"))
        .output()
        .unwrap();
    assert!(o.stdout.len() < 1000, "{} bytes", o.stdout.len());
    // A duplicate key and a NUL byte are reported at their own line.
    let p =
        Project::new("pipeline: [toy_sweep]\nseeds: [1]\ntoy:\n  rows: 3\n  steps: 2\n  rows: 4\n");
    let (_, err) = p.expect_both(&["status"], 2);
    assert!(err.contains("line 6") && err.contains("rows"), "{err}");
    let p = Project::new("pipeline: [toy_sweep]\nseeds: [1]\ntoy:\n  rows: 3\n  steps: \u{0}2\n");
    let (_, err) = p.expect_both(&["status"], 2);
    assert!(err.contains("line 5, column 10"), "{err}");
    // A byte-order mark is accepted, as everywhere.
    let p = Project::new("\u{feff}pipeline: [toy_sweep]\nseeds: [1]\n");
    p.expect_both(&["status"], 0);
}

#[test]
fn run_instance_of_a_stage_kind_asks_for_an_instance() {
    let p = Project::new(TOY);
    let (_, err) = p.expect_both(&["run-instance", "toy_sweep"], 2);
    assert!(!err.contains("did you mean `toy_sweep`"), "{err}");
    assert!(
        err.contains("toy_sweep[m=0.1,seed=1]"),
        "an example instance: {err}"
    );
}

#[test]
fn provenance_of_a_non_figure_file_says_so_without_reading_it_all() {
    let p = Project::new(TOY);
    p.expect_both(&["run", "-q"], 0);
    // 1 GiB of zeros, sparse: reading it all would take a second and 1 GiB of memory.
    let big = p.path().join("big.bin");
    fs::File::create(&big).unwrap().set_len(1 << 30).unwrap();
    let child = p
        .cmd(&["provenance", "big.bin"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait_at_most(child, Duration::from_secs(30), "provenance big.bin");
    assert_eq!(status.code(), Some(2));
    let (_, err) = p.expect_both(&["provenance", "pipeline.yaml"], 2);
    assert!(err.contains("not a figure file"), "{err}");
}

#[test]
fn a_store_that_is_a_file_or_a_dangling_symlink_is_a_usage_error() {
    let p = Project::new(TOY);
    fs::write(p.path().join("file"), "x").unwrap();
    std::os::unix::fs::symlink("/nonexistent/swimopt-store", p.path().join("dangling")).unwrap();
    for store in ["file", "dangling"] {
        for cmd in [&["run", "-q"][..], &["status"], &["gc"], &["verify"]] {
            let (_, err) = p.expect_both(&[&["--store", store][..], cmd].concat(), 2);
            assert!(err.contains(store), "{cmd:?}: {err}");
        }
    }
}

#[test]
fn the_ro_crate_has_no_singleton_arrays() {
    let p = Project::new(TOY);
    p.expect_both(&["run", "-q"], 0);
    p.expect_both(&["provenance", "--export", "ro-crate", "crate"], 0);
    let text = fs::read_to_string(p.path().join("crate/ro-crate-metadata.json")).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let mut singletons = Vec::new();
    for e in doc["@graph"].as_array().unwrap() {
        for (k, v) in e.as_object().unwrap() {
            if !k.starts_with('@') && v.as_array().is_some_and(|a| a.len() == 1) {
                singletons.push(format!("{} {k}", e["@id"]));
            }
        }
    }
    assert_eq!(singletons, Vec::<String>::new());
    // The runs' results are still there, as single values.
    let actions: Vec<&Value> = doc["@graph"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["@type"] == "CreateAction")
        .collect();
    assert!(actions.iter().all(|a| a.get("result").is_some()));
}
