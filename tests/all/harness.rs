//! What the integration tests share: the built binary, the project's pipeline.yaml, and
//! temporary projects to run it in.

use std::fs;
use std::path::Path;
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

/// Copy the repository's `data/outlines/` into `dir/data/outlines/`.
pub fn copy_outlines(dir: &Path) {
    let src = repo_root().join("data/outlines");
    let dst = dir.join("data/outlines");
    fs::create_dir_all(&dst).unwrap();
    for e in fs::read_dir(src).unwrap().flatten() {
        fs::copy(e.path(), dst.join(e.file_name())).unwrap();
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
