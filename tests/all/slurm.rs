//! The Slurm executor against a fake Slurm: `tests/slurm/fake-slurm.sh`, linked as `sbatch`,
//! `squeue` and `scontrol` into a directory put first on PATH, records each call and each
//! submitted script and prints job ids from 1000. The tests check the generated scripts, the
//! array indices of the missing instances, the dependency, resubmission after a partial store
//! and `swimopt status`; one runs the generated scripts themselves (as Slurm would, task by
//! task) and compares the artefacts with a local run's. The real single-node Slurm test is
//! `tests/slurm/run-real.sh` (`make test-slurm`).

use serde_json::Value;
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::harness::BIN;

use crate::harness::TOY;

use crate::harness::TOY_SWEEPS as SWEEPS;

/// A temporary project with a fake Slurm on PATH.
struct Cluster {
    dir: tempfile::TempDir,
}

impl Cluster {
    fn new(yaml: &str) -> Cluster {
        let c = Cluster {
            dir: tempfile::tempdir().unwrap(),
        };
        fs::create_dir_all(c.project()).unwrap();
        fs::create_dir_all(c.bin()).unwrap();
        fs::create_dir_all(c.slurm()).unwrap();
        fs::write(c.project().join("pipeline.yaml"), yaml).unwrap();
        let shim = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/slurm/fake-slurm.sh");
        for name in ["sbatch", "squeue", "scontrol"] {
            std::os::unix::fs::symlink(&shim, c.bin().join(name)).unwrap();
        }
        c
    }

    fn project(&self) -> PathBuf {
        self.dir.path().join("project")
    }
    fn bin(&self) -> PathBuf {
        self.dir.path().join("bin")
    }
    /// The fake Slurm's records.
    fn slurm(&self) -> PathBuf {
        self.dir.path().join("fake-slurm")
    }
    fn store(&self) -> PathBuf {
        self.project().join(".swimopt")
    }

    fn path_env(&self) -> String {
        format!(
            "{}:{}",
            self.bin().display(),
            std::env::var("PATH").unwrap_or_default()
        )
    }

    fn run(&self, args: &[&str]) -> Output {
        Command::new(BIN)
            .current_dir(self.project())
            .args(args)
            .env("PATH", self.path_env())
            .env("FAKE_SLURM_DIR", self.slurm())
            .env_remove("SWIMOPT_TEST_CODE_SALT")
            .output()
            .unwrap()
    }

    fn ok(&self, args: &[&str]) -> Output {
        let o = self.run(args);
        assert_eq!(
            o.status.code(),
            Some(0),
            "swimopt {args:?} failed:\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        o
    }

    /// The fake Slurm's calls, one per line.
    fn calls(&self) -> Vec<String> {
        fs::read_to_string(self.slurm().join("calls.log"))
            .map(|s| s.lines().map(str::to_string).collect())
            .unwrap_or_default()
    }

    fn sbatch_calls(&self) -> Vec<String> {
        self.calls()
            .into_iter()
            .filter(|c| c.starts_with("sbatch "))
            .collect()
    }

    /// The script submitted as job `id`.
    fn job(&self, id: u32) -> String {
        fs::read_to_string(self.slurm().join(format!("job-{id}.sh"))).unwrap()
    }

    /// Run a submitted script with bash, as a Slurm node would.
    fn exec_job(&self, id: u32, task: Option<usize>) {
        let mut c = Command::new("bash");
        c.arg(self.slurm().join(format!("job-{id}.sh")))
            .current_dir(self.dir.path())
            .env_remove("SWIMOPT_TEST_CODE_SALT");
        if let Some(t) = task {
            c.env("SLURM_ARRAY_TASK_ID", t.to_string());
        }
        let o = c.output().unwrap();
        assert!(
            o.status.success(),
            "job {id} task {task:?} failed:\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }

    fn submissions(&self) -> Vec<Value> {
        let mut dirs: Vec<PathBuf> = fs::read_dir(self.store().join("slurm"))
            .map(|rd| rd.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        dirs.sort();
        dirs.iter()
            .map(|d| {
                serde_json::from_str(&fs::read_to_string(d.join("submission.json")).unwrap())
                    .unwrap()
            })
            .collect()
    }
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}
fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The `#SBATCH` directives of a script, in order.
fn directives(script: &str) -> Vec<String> {
    script
        .lines()
        .filter_map(|l| l.strip_prefix("#SBATCH "))
        .map(str::to_string)
        .collect()
}

fn directive<'a>(ds: &'a [String], key: &str) -> Option<&'a str> {
    ds.iter().find_map(|d| d.strip_prefix(&format!("{key}=")))
}

/// id → fingerprint from `swimopt status --json`.
fn fingerprints(c: &Cluster, profile_args: &[&str]) -> BTreeMap<String, String> {
    let mut args = vec!["status", "--json"];
    args.extend_from_slice(profile_args);
    let v: Value = serde_json::from_slice(&c.ok(&args).stdout).unwrap();
    v.as_array()
        .unwrap()
        .iter()
        .filter_map(|e| Some((e["id"].as_str()?.into(), e["fingerprint"].as_str()?.into())))
        .collect()
}

/// instance id → its artefacts (sha256 and content hash of every file) from a store's manifests.
fn stored_artefacts(store: &Path) -> BTreeMap<String, Value> {
    let mut out = BTreeMap::new();
    for e in fs::read_dir(store.join("objects")).unwrap().flatten() {
        let p = e.path().join("manifest.json");
        if !p.is_file() {
            continue;
        }
        let m: Value = serde_json::from_str(&fs::read_to_string(p).unwrap()).unwrap();
        out.insert(
            m["spec"]["id"].as_str().unwrap().to_string(),
            m["artefacts"].clone(),
        );
    }
    out
}

#[test]
fn dry_run_prints_the_scripts_and_submits_nothing() {
    let c = Cluster::new(TOY);
    let o = c.ok(&[
        "run",
        "--executor",
        "slurm",
        "--dry-run",
        "--partition",
        "short",
        "--time",
        "00:10:00",
        "--array-limit",
        "2",
    ]);
    let out = stdout(&o);
    let ds = directives(&out);
    assert_eq!(directive(&ds, "--array"), Some("0-5%2"), "{out}");
    assert_eq!(
        ds.iter().filter(|d| *d == "--partition=short").count(),
        2,
        "both jobs on the partition:\n{out}"
    );
    assert_eq!(ds.iter().filter(|d| *d == "--time=00:10:00").count(), 2);
    assert_eq!(
        directive(&ds, "--dependency"),
        Some("afterok:<array job id>")
    );
    // The list: every sweep with its index and fingerprint.
    let fp = fingerprints(&c, &[]);
    for (i, id) in SWEEPS.iter().enumerate() {
        let line = format!("{i}\t{}\t{id}", fp[*id]);
        assert!(out.lines().any(|l| l == line), "no `{line}` in\n{out}");
    }
    assert!(c.calls().is_empty(), "a dry run calls no Slurm command");
    assert!(
        !c.store().join("slurm").exists(),
        "a dry run writes nothing"
    );
}

#[test]
fn local_only_options_are_refused_without_the_slurm_executor() {
    let c = Cluster::new(TOY);
    let o = c.run(&["run", "--dry-run"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("need the Slurm executor"),
        "{}",
        stderr(&o)
    );
    let o = c.run(&["run", "--executor", "slurm", "--time", "25:00", "--dry-run"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--time \"25:00\""), "{}", stderr(&o));
}

/// `executor.kind: slurm` in the config: one array of the 6 sweeps and a dependent job; the
/// scripts, run task by task as Slurm would, give the artefacts of a local run bit for bit.
#[test]
fn the_submitted_scripts_reproduce_a_local_run() {
    let yaml = format!(
        "{TOY}executor: {{kind: slurm, partition: batch, array_limit: 3, cpus_per_task: 2}}\n"
    );
    let c = Cluster::new(&yaml);
    let o = c.ok(&["run"]);
    let calls = c.sbatch_calls();
    assert_eq!(calls.len(), 2, "{calls:?}\n{}", stderr(&o));
    assert!(calls.iter().all(|l| l.starts_with("sbatch --parsable ")));
    let array = c.job(1000);
    let ds = directives(&array);
    assert_eq!(directive(&ds, "--array"), Some("0-5%3"), "{array}");
    assert_eq!(directive(&ds, "--partition"), Some("batch"));
    assert_eq!(directive(&ds, "--cpus-per-task"), Some("2"));
    assert!(directive(&ds, "--dependency").is_none());
    let down = c.job(1001);
    let dd = directives(&down);
    assert_eq!(
        directive(&dd, "--dependency"),
        Some("afterok:1000"),
        "{down}"
    );
    assert!(down.contains(" run --executor local"), "{down}");

    // The record of the submission and its list file.
    let subs = c.submissions();
    assert_eq!(subs.len(), 1);
    let s = &subs[0];
    assert_eq!(
        (s["array_job"].as_str(), s["downstream_job"].as_str()),
        (Some("1000"), Some("1001"))
    );
    let fp = fingerprints(&c, &[]);
    let tasks: Vec<(u64, String, String)> = s["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            (
                t["index"].as_u64().unwrap(),
                t["id"].as_str().unwrap().into(),
                t["fingerprint"].as_str().unwrap().into(),
            )
        })
        .collect();
    let want: Vec<(u64, String, String)> = SWEEPS
        .iter()
        .enumerate()
        .map(|(i, id)| (i as u64, id.to_string(), fp[*id].clone()))
        .collect();
    assert_eq!(tasks, want);
    assert_eq!(
        s["downstream"].as_array().unwrap().len(),
        5,
        "3 merges, summary, fig"
    );

    // Run the array in a scrambled order, then the dependent job.
    for t in [4, 0, 5, 2, 1, 3] {
        c.exec_job(1000, Some(t));
    }
    let st = stdout(&c.ok(&["status"]));
    for id in SWEEPS {
        assert!(
            st.lines().any(|l| l.starts_with("fresh") && l.contains(id)),
            "{st}"
        );
    }
    c.exec_job(1001, None);
    let local = Cluster::new(TOY);
    local.ok(&["run", "-q"]);
    let a = stored_artefacts(&c.store());
    let b = stored_artefacts(&local.store());
    assert_eq!(a.len(), 6 + 3 + 2);
    assert_eq!(
        a, b,
        "the Slurm scripts' artefacts differ from a local run's"
    );
    // Now everything is fresh: nothing more is submitted.
    let o = c.ok(&["run"]);
    assert!(stderr(&o).contains("nothing to submit"), "{}", stderr(&o));
    assert_eq!(c.sbatch_calls().len(), 2);
}

#[test]
fn resubmission_sends_only_what_is_still_missing() {
    let c = Cluster::new(TOY);
    // Two sweeps are already in the store (say, tasks of an earlier submission that finished).
    c.ok(&["run-instance", SWEEPS[1]]);
    c.ok(&["run-instance", SWEEPS[4]]);
    c.ok(&["run", "--executor", "slurm"]);
    let ds = directives(&c.job(1000));
    assert_eq!(directive(&ds, "--array"), Some("0,2-3,5"));
    let subs = c.submissions();
    let ids: Vec<&str> = subs[0]["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, [SWEEPS[0], SWEEPS[2], SWEEPS[3], SWEEPS[5]]);
    // The list file still maps every sweep, so indices keep their meaning.
    let dir = c
        .store()
        .join("slurm")
        .join(subs[0]["id"].as_str().unwrap());
    let list = fs::read_to_string(dir.join("instances.tsv")).unwrap();
    assert_eq!(list.lines().count(), 6);
    assert!(
        dir.join("logs").is_dir(),
        "Slurm needs the log directory to exist"
    );

    // All sweeps stored now: only the downstream job, with no dependency.
    c.ok(&["run", "--only", "toy_sweep"]);
    c.ok(&["run", "--executor", "slurm"]);
    let calls = c.sbatch_calls();
    assert_eq!(calls.len(), 3, "{calls:?}");
    let down = c.job(1002);
    let dd = directives(&down);
    assert!(directive(&dd, "--dependency").is_none(), "{down}");
    assert!(directive(&dd, "--array").is_none());

    // `--only` reaches both jobs: only toy_merge[m=1] and its sweeps.
    let p = Cluster::new(TOY);
    p.ok(&["run-instance", SWEEPS[2]]);
    p.ok(&["run", "--executor", "slurm", "--only", "toy_merge[m=1]"]);
    assert_eq!(directive(&directives(&p.job(1000)), "--array"), Some("1"));
    assert!(
        p.job(1001).contains("--only 'toy_merge[m=1]'"),
        "{}",
        p.job(1001)
    );
}

#[test]
fn status_shows_submitted_work_and_active_jobs_block_a_resubmission() {
    let c = Cluster::new(TOY);
    c.ok(&["run", "--executor", "slurm", "--array-limit", "1"]);
    fs::write(
        c.slurm().join("squeue.out"),
        "1000_0|RUNNING|None\n1000_[1-5%1]|PENDING|JobArrayTaskLimit\n1001|PENDING|Dependency\n",
    )
    .unwrap();
    let st = stdout(&c.ok(&["status"]));
    let line = |job: &str| {
        st.lines()
            .find(|l| l.trim_start().starts_with(&format!("{job} ")))
            .unwrap_or_else(|| panic!("no line for job {job} in\n{st}"))
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    };
    assert_eq!(
        line("1000_0"),
        format!("1000_0 {} RUNNING store: missing", SWEEPS[0])
    );
    assert_eq!(
        line("1000_3"),
        format!(
            "1000_3 {} PENDING (JobArrayTaskLimit) store: missing",
            SWEEPS[3]
        )
    );
    assert_eq!(
        line("1001"),
        "1001 downstream (5 instances) PENDING (Dependency)"
    );
    assert!(c
        .calls()
        .iter()
        .any(|l| l.starts_with("squeue -h -r -j 1000,1001")));

    // While the jobs are queued, a second submission is refused (it would compute them twice).
    let o = c.run(&["run", "--executor", "slurm"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("still has jobs queued or running"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("1000_0") && stderr(&o).contains("1001"));
    assert_eq!(c.sbatch_calls().len(), 2);

    // The jobs left the queue; scontrol still knows two tasks; task 0's sweep is stored.
    fs::write(c.slurm().join("squeue.out"), "").unwrap();
    fs::write(
        c.slurm().join("scontrol.out"),
        "JobId=1002 ArrayJobId=1000 ArrayTaskId=0 JobState=COMPLETED Reason=None\n\
         JobId=1003 ArrayJobId=1000 ArrayTaskId=1 JobState=FAILED Reason=NonZeroExitCode\n",
    )
    .unwrap();
    c.ok(&["run-instance", SWEEPS[0]]);
    let st = stdout(&c.ok(&["status"]));
    let norm: Vec<String> = st
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect();
    assert!(
        norm.contains(&format!("1000_0 {} COMPLETED store: fresh", SWEEPS[0])),
        "{st}"
    );
    assert!(
        norm.contains(&format!(
            "1000_1 {} FAILED (NonZeroExitCode) store: missing",
            SWEEPS[1]
        )),
        "{st}"
    );
    assert!(
        norm.contains(&format!(
            "1000_2 {} unknown to Slurm (ended) store: missing",
            SWEEPS[2]
        )),
        "{st}"
    );

    // Resubmitting sends the 5 sweeps still missing.
    c.ok(&["run", "--executor", "slurm", "--array-limit", "2"]);
    assert_eq!(
        directive(&directives(&c.job(1002)), "--array"),
        Some("1-5%2")
    );
}

#[test]
fn a_failing_sbatch_is_reported_with_its_message() {
    let c = Cluster::new(TOY);
    fs::write(c.slurm().join("sbatch-fails"), "").unwrap();
    let o = c.run(&["run", "--executor", "slurm", "--partition", "nope"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("Invalid partition name"),
        "{}",
        stderr(&o)
    );
}
