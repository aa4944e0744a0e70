//! Run records: one JSON file per `swimopt run` in `<store>/runs/`, naming every instance with
//! its fingerprint and parts, its artefact hashes and whether it was executed or fresh, plus the
//! profile, the config hash, the code fingerprints and the git commit. `status` and the next run
//! read them for dirty reasons, `gc` for what to keep, and `diff`/`provenance` later.

use super::fingerprint::{DirtyReason, FingerprintParts};
use super::store::{ArtefactEntry, Store, StoreError};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;
use std::process::Command;
use std::time::{SystemTime, UNIX_EPOCH};

/// Format version of run records.
pub const RECORD_FORMAT: u32 = 1;

/// What happened to an instance in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InstanceStatus {
    /// Computed in this run.
    Executed,
    /// Reused from the store (including one a concurrent run had just computed).
    Fresh,
    /// Its stage failed.
    Failed,
    /// Not run because an input failed.
    Skipped,
    /// Not run (or stopped) because of Ctrl-C.
    Cancelled,
}

/// One instance in a run record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordEntry {
    /// Instance id.
    pub id: String,
    /// Stage kind.
    pub kind: String,
    /// What happened.
    pub status: InstanceStatus,
    /// Its fingerprint (absent when it could not be computed).
    pub fingerprint: Option<String>,
    /// The fingerprint's parts.
    pub parts: Option<FingerprintParts>,
    /// Artefacts by file name.
    pub artefacts: BTreeMap<String, ArtefactEntry>,
    /// Why it was executed.
    pub reasons: Vec<DirtyReason>,
    /// The error, for a failed instance.
    pub error: Option<String>,
    /// Wall time of its computation in this run \[s\] (0 when fresh).
    pub wall_s: f64,
    /// CPU time of the thread that ran the stage \[s\]. Work the stage hands to the shared rayon
    /// pool (a sweep's evaluations) runs on other threads and is not included, so for
    /// optimisation stages this is far below their real CPU cost.
    pub cpu_s: f64,
    /// Evaluations reported.
    pub evaluations: u64,
}

/// A run record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// [`RECORD_FORMAT`].
    pub format: u32,
    /// The run id (the record's file stem).
    pub id: String,
    /// The subcommand (`run`, `run-instance`).
    pub command: String,
    /// Start, UTC (ISO 8601).
    pub started_utc: String,
    /// Wall time \[s\].
    pub wall_s: f64,
    /// `ok`, `failed` or `cancelled`.
    pub status: String,
    /// The profile, if any.
    pub profile: Option<String>,
    /// The config file as given.
    pub config_file: String,
    /// SHA-256 of the resolved config (canonical JSON).
    pub config_hash: String,
    /// Code fingerprints (token hashes) of every module of the binary.
    pub code_fingerprints: BTreeMap<String, String>,
    /// swimopt version.
    pub swimopt_version: String,
    /// git commit, when known.
    pub git_commit: Option<String>,
    /// Uncommitted changes to tracked files, when known.
    pub git_dirty: Option<bool>,
    /// Host name.
    pub host: String,
    /// Parallel instances.
    pub jobs: usize,
    /// Every instance of the run's selection, in topological order.
    pub instances: Vec<RecordEntry>,
}

impl RunRecord {
    /// Ids of the instances executed in this run.
    pub fn executed(&self) -> Vec<&str> {
        self.instances
            .iter()
            .filter(|e| e.status == InstanceStatus::Executed)
            .map(|e| e.id.as_str())
            .collect()
    }
}

/// A new run id: `YYYYMMDDTHHMMSS.mmmZ-<8 hex>` (sorts by time).
pub fn new_run_id() -> (String, String) {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    let secs = now.as_secs();
    let (y, mo, d, h, mi, s) = civil(secs);
    let iso = format!("{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}Z");
    let id = format!(
        "{y:04}{mo:02}{d:02}T{h:02}{mi:02}{s:02}.{:03}Z-{:08x}",
        now.subsec_millis(),
        rand::random::<u32>()
    );
    (id, iso)
}

/// A Unix time as ISO 8601 UTC (`2026-12-13T04:35:50Z`).
pub fn iso8601_utc(secs: u64) -> String {
    let (y, mo, d, h, mi, s) = civil(secs);
    format!("{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}Z")
}

/// UTC calendar date and time of a Unix time.
fn civil(secs: u64) -> (i64, u32, u32, u32, u32, u32) {
    let days = (secs / 86400) as i64;
    let rem = secs % 86400;
    // Howard Hinnant's days-from-civil inverse.
    let z = days + 719468;
    let era = z.div_euclid(146097);
    let doe = z.rem_euclid(146097);
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = if m <= 2 { y + 1 } else { y };
    (
        y,
        m,
        d,
        (rem / 3600) as u32,
        (rem % 3600 / 60) as u32,
        (rem % 60) as u32,
    )
}

/// Seconds since the Unix epoch.
pub fn unix_now() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

/// The git commit and dirty flag of the checkout at `dir`, falling back to the commit the
/// binary was built from; `None` when neither is known (not a checkout, no git).
pub fn git_info(dir: &Path) -> (Option<String>, Option<bool>) {
    let run = |args: &[&str]| {
        Command::new("git")
            .arg("-C")
            .arg(dir)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match run(&["rev-parse", "HEAD"]) {
        Some(c) if !c.is_empty() => {
            let dirty =
                run(&["status", "--porcelain", "--untracked-files=no"]).map(|s| !s.is_empty());
            (Some(c), dirty)
        }
        _ => {
            let built = env!("SWIMOPT_BUILD_GIT_COMMIT");
            ((!built.is_empty()).then(|| built.to_string()), None)
        }
    }
}

/// Write a record atomically.
pub fn write_record(store: &Store, r: &RunRecord) -> Result<std::path::PathBuf, StoreError> {
    let p = store.runs_dir().join(format!("{}.json", r.id));
    let text = serde_json::to_string_pretty(r).expect("record serialises");
    super::atomic::write_atomic(&p, text.as_bytes()).map_err(|source| StoreError::Io {
        path: p.display().to_string(),
        source,
    })?;
    Ok(p)
}

/// Every run record, oldest first. Unreadable files are skipped (and returned as warnings).
pub fn read_records(store: &Store) -> (Vec<RunRecord>, Vec<String>) {
    let dir = store.runs_dir();
    let mut names: Vec<String> = fs::read_dir(&dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".json") && !n.starts_with('.'))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    for n in names {
        let p = dir.join(&n);
        match fs::read_to_string(&p)
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str::<RunRecord>(&t).map_err(|e| e.to_string()))
        {
            Ok(r) => out.push(r),
            Err(e) => warnings.push(format!("{}: {e}", p.display())),
        }
    }
    (out, warnings)
}

/// The latest recorded fingerprint parts of each instance id (for dirty reasons).
pub fn previous_builds(records: &[RunRecord]) -> BTreeMap<String, FingerprintParts> {
    let mut m = BTreeMap::new();
    for r in records {
        for e in &r.instances {
            if matches!(e.status, InstanceStatus::Executed | InstanceStatus::Fresh) {
                if let Some(p) = &e.parts {
                    m.insert(e.id.clone(), p.clone());
                }
            }
        }
    }
    m
}

/// Fingerprints any run record refers to (what `gc` keeps).
pub fn referenced(records: &[RunRecord]) -> BTreeSet<String> {
    records
        .iter()
        .flat_map(|r| r.instances.iter())
        .filter(|e| matches!(e.status, InstanceStatus::Executed | InstanceStatus::Fresh))
        .filter_map(|e| e.fingerprint.clone())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates_are_right() {
        assert_eq!(civil(0), (1970, 1, 1, 0, 0, 0));
        assert_eq!(civil(951782400), (2000, 2, 29, 0, 0, 0));
        assert_eq!(civil(1_800_000_000), (2027, 1, 15, 8, 0, 0));
    }
}
