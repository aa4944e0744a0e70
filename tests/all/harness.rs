//! What the integration tests share: the built binary, the project's pipeline.yaml, and
//! temporary projects to run it in.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `swimopt` binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_swimopt");

/// The repository's pipeline.yaml.
pub const PIPELINE: &str = include_str!("../../pipeline.yaml");

/// The repository root.
pub fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A `swimopt` command in `dir` that ignores the code-salt test hook of the environment.
pub fn swimopt_in(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.current_dir(dir)
        .args(args)
        .env_remove("SWIMOPT_TEST_CODE_SALT");
    c
}

/// Run `swimopt args` in `dir` and assert exit status 0 (stderr shown otherwise).
pub fn ok_in(dir: &Path, args: &[&str]) -> Output {
    let o = swimopt_in(dir, args).output().unwrap();
    expect_code(&o, args, 0);
    o
}

/// Copy the repository's `data/outlines/` into `dir/data/outlines/`.
pub fn copy_outlines(dir: &Path) {
    let src = repo_root().join("data/outlines");
    let dst = dir.join("data/outlines");
    fs::create_dir_all(&dst).unwrap();
    for e in fs::read_dir(src).unwrap().flatten() {
        fs::copy(e.path(), dst.join(e.file_name())).unwrap();
    }
}

/// Copy the directory `src` into `dst`, recursively.
pub fn copy_dir(src: &Path, dst: &Path) {
    fs::create_dir_all(dst).unwrap();
    for e in fs::read_dir(src).unwrap().flatten() {
        let to = dst.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to);
        } else {
            fs::copy(e.path(), to).unwrap();
        }
    }
}

/// A temporary project: the repository's pipeline.yaml and a copy of its data/outlines/.
pub fn study_project() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("pipeline.yaml"), PIPELINE).unwrap();
    copy_outlines(d.path());
    d
}

/// The repository's pipeline.yaml with its `pipeline: [...]` list replaced by `kinds`.
pub fn pipeline_with_kinds(kinds: &str) -> String {
    let start = PIPELINE.find("pipeline: [").unwrap();
    let end = start + PIPELINE[start..].find(']').unwrap() + 1;
    format!(
        "{}pipeline: [{kinds}]{}",
        &PIPELINE[..start],
        &PIPELINE[end..]
    )
}

/// Assert exit status `code`, showing stdout and stderr otherwise.
pub fn expect_code(o: &Output, args: &[&str], code: i32) {
    assert_eq!(
        o.status.code(),
        Some(code),
        "swimopt {args:?}:\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The entry with `"id": id` of a JSON array of objects (a run record's `instances`, a
/// provenance `lineage`).
pub fn entry<'v>(entries: &'v serde_json::Value, id: &str) -> &'v serde_json::Value {
    entries
        .as_array()
        .expect("an array of entries")
        .iter()
        .find(|e| e["id"] == id)
        .unwrap_or_else(|| panic!("no entry {id}"))
}

/// The run record files of the store at `store`, oldest first.
pub fn record_paths(store: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(store.join("runs"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

/// The fingerprint of instance `id` in a run record (JSON).
pub fn fingerprint_of(record: &serde_json::Value, id: &str) -> String {
    entry(&record["instances"], id)["fingerprint"]
        .as_str()
        .expect("a fingerprint")
        .to_string()
}

/// Column `c` of a frame, of type u32 without nulls.
pub fn u32s(df: &polars_core::prelude::DataFrame, c: &str) -> Vec<u32> {
    df.column(c)
        .unwrap_or_else(|e| panic!("column {c}: {e}"))
        .u32()
        .unwrap_or_else(|e| panic!("column {c}: {e}"))
        .into_no_null_iter()
        .collect()
}

/// The toy study (`src/stages/toy`): three masses, two seeds, the four toy stages.
pub const TOY: &str = "\
pipeline: [toy_sweep, toy_merge, toy_summary, toy_fig]
masses: {list: [0.1, 1.0, 10.0]}
seeds: [1, 2]
toy: {rows: 50}
";

/// [`TOY`]'s sweep instances.
pub const TOY_SWEEPS: [&str; 6] = [
    "toy_sweep[m=0.1,seed=1]",
    "toy_sweep[m=0.1,seed=2]",
    "toy_sweep[m=1,seed=1]",
    "toy_sweep[m=1,seed=2]",
    "toy_sweep[m=10,seed=1]",
    "toy_sweep[m=10,seed=2]",
];

/// A temporary project: a directory with a pipeline.yaml, run with the default store
/// `.swimopt/` inside it.
pub struct Project {
    dir: tempfile::TempDir,
}

impl Project {
    /// A project whose pipeline.yaml is `yaml`.
    pub fn new(yaml: &str) -> Project {
        let p = Project {
            dir: tempfile::tempdir().unwrap(),
        };
        p.write(yaml);
        p
    }

    /// The repository's pipeline.yaml with the given stage kinds, and the outlines.
    pub fn study(kinds: &str) -> Project {
        let p = Project::new(&pipeline_with_kinds(kinds));
        copy_outlines(p.path());
        p
    }

    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Replace pipeline.yaml.
    pub fn write(&self, yaml: &str) {
        fs::write(self.path().join("pipeline.yaml"), yaml).unwrap();
    }

    /// The current pipeline.yaml.
    pub fn yaml(&self) -> String {
        fs::read_to_string(self.path().join("pipeline.yaml")).unwrap()
    }

    /// The default store.
    pub fn store(&self) -> PathBuf {
        self.path().join(".swimopt")
    }

    /// A command in the project (see [`swimopt_in`]).
    pub fn cmd(&self, args: &[&str]) -> Command {
        swimopt_in(self.path(), args)
    }

    pub fn run(&self, args: &[&str]) -> Output {
        self.cmd(args).output().unwrap()
    }

    /// Run and expect exit status 0.
    pub fn ok(&self, args: &[&str]) -> Output {
        let o = self.run(args);
        expect_code(&o, args, 0);
        o
    }

    /// Run and expect exit status `code`; returns stdout.
    pub fn expect(&self, args: &[&str], code: i32) -> String {
        self.expect_both(args, code).0
    }

    /// Run and expect exit status `code`; returns stdout and stderr.
    pub fn expect_both(&self, args: &[&str], code: i32) -> (String, String) {
        let o = self.run(args);
        expect_code(&o, args, code);
        (
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    }

    /// The run records of the store, oldest first.
    pub fn records(&self) -> Vec<PathBuf> {
        record_paths(&self.store())
    }

    /// The newest run record.
    pub fn last_record(&self) -> serde_json::Value {
        let p = self.records().pop().expect("a run record");
        serde_json::from_str(&fs::read_to_string(p).unwrap()).unwrap()
    }
}
