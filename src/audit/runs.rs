//! Naming runs: `latest`, `latest~N` (N runs before the latest), a run id or a unique prefix
//! of one, or a git revision (anything `git rev-parse` resolves) whose commit a run record holds
//! (the latest such run). `latest`, `latest~N` and git revisions count only the records of
//! `swimopt run` (not the one-instance records of `run-instance`, which a cluster executor
//! writes by the hundred); an id names any record.

use super::AuditError;
use crate::pipeline::record::{read_records, RunRecord};
use crate::pipeline::store::Store;
use std::path::Path;
use std::process::Command;

/// The run records of a store, oldest first.
pub struct Runs {
    /// The records, oldest first.
    pub records: Vec<RunRecord>,
    /// Unreadable record files.
    pub warnings: Vec<String>,
}

impl Runs {
    /// Read every record of `store`.
    pub fn read(store: &Store) -> Runs {
        let (records, warnings) = read_records(store);
        Runs { records, warnings }
    }

    /// The records of `swimopt run`, oldest first.
    fn runs(&self) -> Vec<&RunRecord> {
        self.records.iter().filter(|r| r.command == "run").collect()
    }

    /// The latest record of `swimopt run`, or an error naming the store.
    pub fn latest(&self, store: &Store) -> Result<&RunRecord, AuditError> {
        self.runs()
            .last()
            .copied()
            .ok_or_else(|| AuditError::NoRuns(store.root().display().to_string()))
    }

    /// Resolve a run name (see the module docs); git revisions are resolved in `git_dir`.
    pub fn resolve(
        &self,
        store: &Store,
        name: &str,
        git_dir: &Path,
    ) -> Result<&RunRecord, AuditError> {
        let runs = self.runs();
        let n = runs.len();
        if self.records.is_empty() {
            return Err(AuditError::NoRuns(store.root().display().to_string()));
        }
        let unknown = |hint: String| AuditError::UnknownRun {
            name: name.to_string(),
            hint,
        };
        if let Some(rest) = name.strip_prefix("latest") {
            let back = if rest.is_empty() {
                0
            } else if let Some(k) = rest.strip_prefix('~') {
                k.parse::<usize>()
                    .map_err(|_| unknown("write latest~N with a whole number N".into()))?
            } else {
                usize::MAX
            };
            if back != usize::MAX {
                return if back < n {
                    Ok(runs[n - 1 - back])
                } else {
                    Err(unknown(format!(
                        "the store holds only {n} run(s) of `swimopt run`"
                    )))
                };
            }
        }
        if let Some(r) = self.records.iter().find(|r| r.id == name) {
            return Ok(r);
        }
        let prefixed: Vec<&RunRecord> = self
            .records
            .iter()
            .filter(|r| r.id.starts_with(name))
            .collect();
        if prefixed.len() == 1 {
            return Ok(prefixed[0]);
        }
        if prefixed.len() > 1 {
            return Err(unknown(format!(
                "{} run ids start with it; give more characters",
                prefixed.len()
            )));
        }
        if let Some(commit) = rev_parse(git_dir, name) {
            return runs
                .iter()
                .rev()
                .find(|r| r.git_commit.as_deref() == Some(commit.as_str()))
                .copied()
                .ok_or_else(|| unknown(format!("no run record holds its commit {commit}")));
        }
        Err(unknown(format!(
            "not `latest`, `latest~N`, a run id (latest: {}) or a git revision",
            self.records[self.records.len() - 1].id
        )))
    }

    /// The latest record in which the instance with fingerprint `fp` was executed or fresh.
    pub fn latest_with(&self, fp: &str) -> Option<&RunRecord> {
        self.records.iter().rev().find(|r| {
            r.instances
                .iter()
                .any(|e| e.fingerprint.as_deref() == Some(fp) && is_done(e))
        })
    }
}

/// Was the entry's instance in the store at the end of its run?
pub fn is_done(e: &crate::pipeline::record::RecordEntry) -> bool {
    use crate::pipeline::record::InstanceStatus;
    matches!(e.status, InstanceStatus::Executed | InstanceStatus::Fresh)
}

fn rev_parse(dir: &Path, rev: &str) -> Option<String> {
    if rev.starts_with('-') {
        return None;
    }
    let o = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(["rev-parse", "--verify", "--quiet"])
        .arg(format!("{rev}^{{commit}}"))
        .output()
        .ok()?;
    let s = String::from_utf8_lossy(&o.stdout).trim().to_string();
    (o.status.success() && !s.is_empty()).then_some(s)
}
