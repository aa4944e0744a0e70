//! The artefact store: one directory per instance fingerprint, written atomically.
//!
//! Layout (under the store root, `.swimopt/` by default):
//! ```text
//! objects/<fingerprint>/manifest.json       fingerprint + parts, artefact hashes, timings, host
//! objects/<fingerprint>/<name>.parquet      one DataFrame per artefact (a single row group)
//! objects/<fingerprint>/<name>.json         small JSON artefacts (canonical)
//! objects/<fingerprint>/publish/<rel path>  files published outside the store (figures)
//! locks/<fingerprint>.lock                  per-instance lock (flock)
//! store.lock                                shared by runs, exclusive for gc
//! runs/<timestamp>-<id>.json                run records
//! ```
//! An instance is staged in `objects/.tmp-<fingerprint>/` (every file fsynced, the manifest last)
//! and renamed into place in one step, then the parent directory is fsynced: a crash leaves the
//! old state or the new one. Only the holder of the instance lock stages or replaces it, so the
//! stale staging directory of a crashed run is removed by the next run that takes the lock.
//!
//! Each Parquet artefact has two hashes: `sha256` of the file as stored (integrity, checked on
//! every use) and `content_hash`, the SHA-256 of the same frame encoded without the footer's
//! key-value metadata (which holds the fingerprint). Dependants' fingerprints use the content
//! hash, so a recomputed instance with identical data leaves them fresh (early cutoff).

use super::atomic::{self, remove_dead_temps};
use super::fingerprint::{canonical_json, sha256_hex, FingerprintParts};
use super::stage::{Artefacts, InstanceSpec, Outputs};
use fs4::FileExt;
use fs4::TryLockError;
use polars_core::prelude::*;
use polars_io::prelude::{
    KeyValueMetadata, ParquetCompression, ParquetReader, ParquetWriter, SerReader,
};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Cursor};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Version of the manifest format.
pub const MANIFEST_FORMAT: u32 = 1;

/// A store error.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// A file-system operation failed.
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: io::Error,
    },
    /// A stored instance does not match its manifest.
    #[error("stored instance {id} is corrupt: {}", .problems.join("; "))]
    Corrupt { id: String, problems: Vec<String> },
    /// Parquet encoding or decoding failed.
    #[error("{file}: {source}")]
    Parquet {
        file: String,
        #[source]
        source: PolarsError,
    },
    /// An artefact name is not a plain file name.
    #[error("bad artefact name `{0}`: use [A-Za-z0-9_.-] and no leading dot")]
    BadName(String),
    /// A JSON file (manifest, record) cannot be parsed.
    #[error("{path}: {message}")]
    Json { path: String, message: String },
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Format of a stored artefact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArtefactFormat {
    /// A DataFrame.
    Parquet,
    /// A JSON document.
    Json,
    /// A file published outside the store.
    Published,
}

/// One artefact in a manifest (keyed by its file name inside the instance directory).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArtefactEntry {
    /// Its format.
    pub format: ArtefactFormat,
    /// SHA-256 of the stored file.
    pub sha256: String,
    /// SHA-256 of the content (see the module docs); what dependants' fingerprints use.
    pub content_hash: String,
    /// Size of the stored file \[bytes\].
    pub bytes: u64,
    /// Rows, for a DataFrame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows: Option<u64>,
    /// Where a published file goes, relative to the project root.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub publish_to: Option<String>,
}

/// Facts about how an instance was computed; not part of its fingerprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BuildInfo {
    /// swimopt version.
    pub swimopt_version: String,
    /// git commit of the checkout, if known.
    pub git_commit: Option<String>,
    /// Wall time of `run` \[s\].
    pub wall_s: f64,
    /// CPU time of `run` on its thread \[s\] (threads the stage spawns itself are not counted).
    pub cpu_s: f64,
    /// Model evaluations the stage reported.
    pub evaluations: u64,
    /// Host name.
    pub host: String,
    /// When it was stored [s since the Unix epoch].
    pub created_unix: u64,
}

/// The manifest of a stored instance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: u32,
    /// The fingerprint (hash of `parts`).
    pub fingerprint: String,
    /// Its parts.
    pub parts: FingerprintParts,
    /// The instance.
    pub spec: InstanceSpec,
    /// Artefacts by file name.
    pub artefacts: BTreeMap<String, ArtefactEntry>,
    /// How it was built.
    pub build: BuildInfo,
}

impl Manifest {
    /// File name → content hash (what dependants' fingerprints record).
    pub fn content_hashes(&self) -> BTreeMap<String, String> {
        self.artefacts
            .iter()
            .map(|(k, e)| (k.clone(), e.content_hash.clone()))
            .collect()
    }
}

/// What the store holds for a fingerprint.
#[derive(Debug, Clone)]
pub enum Lookup {
    /// Nothing.
    Missing,
    /// A complete instance whose every artefact matches its manifest.
    Valid(Box<Manifest>),
    /// Something that fails verification (never used).
    Corrupt(Vec<String>),
}

/// A held lock; released on drop.
#[derive(Debug)]
pub struct Lock {
    _file: File,
}

/// The artefact store.
#[derive(Debug, Clone)]
pub struct Store {
    root: PathBuf,
}

impl Store {
    /// Open (and create) the store at `root`.
    pub fn open(root: &Path) -> Result<Store, StoreError> {
        let s = Store::at(root);
        s.create()?;
        Ok(s)
    }

    /// The store at `root`, without creating anything (reading a store that does not exist
    /// finds nothing).
    pub fn at(root: &Path) -> Store {
        Store {
            root: root.to_path_buf(),
        }
    }

    /// Create the store's directories.
    pub fn create(&self) -> Result<(), StoreError> {
        for sub in ["objects", "locks", "runs"] {
            let p = self.root.join(sub);
            fs::create_dir_all(&p).map_err(io_err(&p))?;
        }
        Ok(())
    }

    /// The root directory.
    pub fn root(&self) -> &Path {
        &self.root
    }

    fn objects(&self) -> PathBuf {
        self.root.join("objects")
    }

    /// The directory of a stored instance.
    pub fn object_dir(&self, fp: &str) -> PathBuf {
        self.objects().join(fp)
    }

    /// The run-record directory.
    pub fn runs_dir(&self) -> PathBuf {
        self.root.join("runs")
    }

    /// Look an instance up and verify every artefact's hash.
    pub fn lookup(&self, fp: &str) -> Lookup {
        let dir = self.object_dir(fp);
        match fs::symlink_metadata(&dir) {
            Err(_) => return Lookup::Missing,
            // A file, a symlink, anything but a directory: not an object (moved aside by commit).
            Ok(md) if !md.is_dir() => {
                return Lookup::Corrupt(vec![format!(
                    "{} is not an object directory",
                    dir.display()
                )])
            }
            Ok(_) => {}
        }
        let m = match self.read_manifest(fp) {
            Ok(m) => m,
            Err(e) => return Lookup::Corrupt(vec![e.to_string()]),
        };
        let mut problems = Vec::new();
        if m.fingerprint != fp || m.parts.hash() != fp {
            problems.push("manifest.json: fingerprint does not match".to_string());
        }
        for (name, e) in &m.artefacts {
            match fs::read(dir.join(name)) {
                Ok(bytes) if sha256_hex(&bytes) == e.sha256 => {}
                Ok(_) => problems.push(format!("{name}: content hash does not match the manifest")),
                Err(err) => problems.push(format!("{name}: {err}")),
            }
        }
        if problems.is_empty() {
            Lookup::Valid(Box::new(m))
        } else {
            Lookup::Corrupt(problems)
        }
    }

    /// Read a manifest (unverified).
    pub fn read_manifest(&self, fp: &str) -> Result<Manifest, StoreError> {
        let p = self.object_dir(fp).join("manifest.json");
        let text = fs::read_to_string(&p).map_err(io_err(&p))?;
        serde_json::from_str(&text).map_err(|e| StoreError::Json {
            path: p.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Load a stored instance's DataFrames and JSON documents, verifying each file again.
    pub fn load(&self, m: &Manifest) -> Result<Artefacts, StoreError> {
        let dir = self.object_dir(&m.fingerprint);
        let mut frames = BTreeMap::new();
        let mut json = BTreeMap::new();
        for (name, e) in &m.artefacts {
            if e.format == ArtefactFormat::Published {
                continue;
            }
            let p = dir.join(name);
            let bytes = fs::read(&p).map_err(io_err(&p))?;
            if sha256_hex(&bytes) != e.sha256 {
                return Err(StoreError::Corrupt {
                    id: m.spec.id.clone(),
                    problems: vec![format!("{name}: content hash does not match the manifest")],
                });
            }
            match e.format {
                ArtefactFormat::Parquet => {
                    let df = read_parquet(&bytes).map_err(|source| StoreError::Parquet {
                        file: p.display().to_string(),
                        source,
                    })?;
                    frames.insert(name.trim_end_matches(".parquet").to_string(), df);
                }
                ArtefactFormat::Json => {
                    let v: Value =
                        serde_json::from_slice(&bytes).map_err(|err| StoreError::Json {
                            path: p.display().to_string(),
                            message: err.to_string(),
                        })?;
                    json.insert(name.trim_end_matches(".json").to_string(), v);
                }
                ArtefactFormat::Published => {}
            }
        }
        Ok(Artefacts {
            spec: m.spec.clone(),
            fingerprint: m.fingerprint.clone(),
            frames,
            json,
        })
    }

    /// Store an instance's outputs atomically. The caller holds the instance's lock.
    pub fn commit(
        &self,
        _lock: &Lock,
        spec: &InstanceSpec,
        parts: &FingerprintParts,
        outputs: &Outputs,
        build: BuildInfo,
    ) -> Result<Manifest, StoreError> {
        let fp = parts.hash();
        let tmp = self.objects().join(format!(".tmp-{fp}"));
        remove_any(&tmp)?;
        fs::create_dir_all(&tmp).map_err(io_err(&tmp))?;
        let mut artefacts = BTreeMap::new();
        for (name, df) in &outputs.frames {
            check_name(name)?;
            let file = format!("{name}.parquet");
            let kv = vec![
                ("swimopt.fingerprint".to_string(), fp.clone()),
                ("swimopt.instance".to_string(), spec.id.clone()),
                ("swimopt.artefact".to_string(), name.clone()),
                (
                    "swimopt.version".to_string(),
                    env!("CARGO_PKG_VERSION").to_string(),
                ),
            ];
            let perr = |source| StoreError::Parquet {
                file: file.clone(),
                source,
            };
            let content = parquet_bytes(df, None).map_err(perr)?;
            let stored = parquet_bytes(df, Some(kv)).map_err(|source| StoreError::Parquet {
                file: file.clone(),
                source,
            })?;
            write_synced(&tmp.join(&file), &stored)?;
            artefacts.insert(
                file,
                ArtefactEntry {
                    format: ArtefactFormat::Parquet,
                    sha256: sha256_hex(&stored),
                    content_hash: sha256_hex(&content),
                    bytes: stored.len() as u64,
                    rows: Some(df.height() as u64),
                    publish_to: None,
                },
            );
        }
        for (name, v) in &outputs.json {
            check_name(name)?;
            let file = format!("{name}.json");
            let bytes = format!("{}\n", canonical_json(v)).into_bytes();
            write_synced(&tmp.join(&file), &bytes)?;
            let h = sha256_hex(&bytes);
            artefacts.insert(
                file,
                ArtefactEntry {
                    format: ArtefactFormat::Json,
                    sha256: h.clone(),
                    content_hash: h,
                    bytes: bytes.len() as u64,
                    rows: None,
                    publish_to: None,
                },
            );
        }
        for (rel, bytes) in &outputs.publish {
            check_rel_path(rel)?;
            let file = format!("publish/{rel}");
            let p = tmp.join(&file);
            let parent = p.parent().expect("publish path has a parent");
            fs::create_dir_all(parent).map_err(io_err(parent))?;
            write_synced(&p, bytes)?;
            fsync_dir(parent)?;
            let h = sha256_hex(bytes);
            artefacts.insert(
                file,
                ArtefactEntry {
                    format: ArtefactFormat::Published,
                    sha256: h.clone(),
                    content_hash: h,
                    bytes: bytes.len() as u64,
                    rows: None,
                    publish_to: Some(rel.clone()),
                },
            );
        }
        let manifest = Manifest {
            format: MANIFEST_FORMAT,
            fingerprint: fp.clone(),
            parts: parts.clone(),
            spec: spec.clone(),
            artefacts,
            build,
        };
        let text = serde_json::to_string_pretty(&manifest).expect("manifest serialises");
        write_synced(&tmp.join("manifest.json"), text.as_bytes())?;
        if tmp.join("publish").exists() {
            fsync_dir(&tmp.join("publish"))?;
        }
        fsync_dir(&tmp)?;
        let dest = self.object_dir(&fp);
        if fs::symlink_metadata(&dest).is_ok() {
            // A corrupt old copy, or anything else at its path (a file, a symlink): move it
            // aside, then drop it.
            let trash = self.objects().join(format!(".trash-{fp}"));
            remove_any(&trash)?;
            fs::rename(&dest, &trash).map_err(io_err(&dest))?;
            remove_any(&trash)?;
        }
        fs::rename(&tmp, &dest).map_err(io_err(&dest))?;
        fsync_dir(&self.objects())?;
        Ok(manifest)
    }

    /// Copy a stored instance's published files to `project_root`, where missing or different.
    /// Returns the paths (relative) written.
    pub fn publish(&self, m: &Manifest, project_root: &Path) -> Result<Vec<String>, StoreError> {
        let mut written = Vec::new();
        for (name, e) in &m.artefacts {
            let Some(rel) = &e.publish_to else { continue };
            let dest = project_root.join(rel);
            if let Some(parent) = dest.parent() {
                remove_dead_temps(parent);
            }
            if let Ok(bytes) = fs::read(&dest) {
                if sha256_hex(&bytes) == e.sha256 {
                    continue;
                }
            }
            let src = self.object_dir(&m.fingerprint).join(name);
            let bytes = fs::read(&src).map_err(io_err(&src))?;
            if sha256_hex(&bytes) != e.sha256 {
                return Err(StoreError::Corrupt {
                    id: m.spec.id.clone(),
                    problems: vec![format!("{name}: content hash does not match the manifest")],
                });
            }
            if let Some(parent) = dest.parent() {
                fs::create_dir_all(parent).map_err(io_err(parent))?;
            }
            write_atomic(&dest, &bytes)?;
            written.push(rel.clone());
        }
        Ok(written)
    }

    fn lock_file(&self, fp: &str) -> Result<File, StoreError> {
        let p = self.root.join("locks").join(format!("{fp}.lock"));
        OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&p)
            .map_err(io_err(&p))
    }

    /// Take an instance's lock, waiting for another holder; `None` if `cancel` is set first.
    pub fn lock_instance(&self, fp: &str, cancel: &AtomicBool) -> Result<Option<Lock>, StoreError> {
        let file = self.lock_file(fp)?;
        loop {
            match FileExt::try_lock(&file) {
                Ok(()) => return Ok(Some(Lock { _file: file })),
                Err(TryLockError::WouldBlock) => {
                    if cancel.load(Ordering::Relaxed) {
                        return Ok(None);
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
                Err(TryLockError::Error(e)) => return Err(io_err(&self.root)(e)),
            }
        }
    }

    /// Take an instance's lock if nobody holds it.
    pub fn try_lock_instance(&self, fp: &str) -> Result<Option<Lock>, StoreError> {
        let file = self.lock_file(fp)?;
        match FileExt::try_lock(&file) {
            Ok(()) => Ok(Some(Lock { _file: file })),
            Err(TryLockError::WouldBlock) => Ok(None),
            Err(TryLockError::Error(e)) => Err(io_err(&self.root)(e)),
        }
    }

    /// The store-wide lock: shared for runs, exclusive for gc. Blocks.
    pub fn lock_store(&self, exclusive: bool) -> Result<Lock, StoreError> {
        let p = self.root.join("store.lock");
        let file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&p)
            .map_err(io_err(&p))?;
        let r = if exclusive {
            FileExt::lock(&file)
        } else {
            FileExt::lock_shared(&file)
        };
        r.map_err(io_err(&p))?;
        Ok(Lock { _file: file })
    }

    /// Remove staging and trash directories left by crashed runs (those whose lock is free),
    /// and temporary files of killed processes.
    pub fn clean_stale(&self) -> Result<Vec<String>, StoreError> {
        remove_dead_temps(&self.runs_dir());
        let mut removed = Vec::new();
        let objects = self.objects();
        for entry in fs::read_dir(&objects).map_err(io_err(&objects))? {
            let entry = entry.map_err(io_err(&objects))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let fp = match name
                .strip_prefix(".tmp-")
                .or_else(|| name.strip_prefix(".trash-"))
            {
                Some(fp) => fp.to_string(),
                None => continue,
            };
            if let Some(_lock) = self.try_lock_instance(&fp)? {
                remove_any(&entry.path())?;
                removed.push(name);
            }
        }
        Ok(removed)
    }

    /// Fingerprints of every stored instance.
    pub fn objects_list(&self) -> Result<Vec<String>, StoreError> {
        let objects = self.objects();
        let mut v = Vec::new();
        for entry in fs::read_dir(&objects).map_err(io_err(&objects))? {
            let entry = entry.map_err(io_err(&objects))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if !name.starts_with('.') {
                v.push(name);
            }
        }
        v.sort();
        Ok(v)
    }

    /// Remove a stored instance (under its lock, via a rename so that it disappears at once).
    pub fn remove(&self, fp: &str) -> Result<(), StoreError> {
        let dir = self.object_dir(fp);
        if fs::symlink_metadata(&dir).is_err() {
            return Ok(());
        }
        let trash = self.objects().join(format!(".trash-{fp}"));
        remove_any(&trash)?;
        fs::rename(&dir, &trash).map_err(io_err(&dir))?;
        fsync_dir(&self.objects())?;
        remove_any(&trash)?;
        Ok(())
    }

    /// Remove every stored instance not in `keep`; returns (fingerprint, bytes) removed, or
    /// that would be with `dry_run`. The caller holds the exclusive store lock.
    pub fn gc(
        &self,
        keep: &BTreeSet<String>,
        dry_run: bool,
    ) -> Result<Vec<(String, u64)>, StoreError> {
        let mut out = Vec::new();
        for fp in self.objects_list()? {
            if keep.contains(&fp) {
                continue;
            }
            let size = dir_size(&self.object_dir(&fp));
            if !dry_run {
                self.remove(&fp)?;
                let lock = self.root.join("locks").join(format!("{fp}.lock"));
                let _ = fs::remove_file(lock);
            }
            out.push((fp, size));
        }
        if !dry_run {
            self.clean_stale()?;
        }
        Ok(out)
    }
}

/// Remove whatever is at `p` (a directory tree, a file, a symlink, not what it points to);
/// nothing there is fine.
fn remove_any(p: &Path) -> Result<(), StoreError> {
    let r = match fs::symlink_metadata(p) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => Err(e),
        Ok(md) if md.is_dir() => fs::remove_dir_all(p),
        Ok(_) => fs::remove_file(p),
    };
    r.map_err(io_err(p))
}

fn dir_size(dir: &Path) -> u64 {
    let mut total = 0;
    if let Ok(rd) = fs::read_dir(dir) {
        for e in rd.flatten() {
            match e.file_type() {
                Ok(t) if t.is_dir() => total += dir_size(&e.path()),
                Ok(_) => total += e.metadata().map(|m| m.len()).unwrap_or(0),
                Err(_) => {}
            }
        }
    }
    total
}

fn check_name(name: &str) -> Result<(), StoreError> {
    let ok = !name.is_empty()
        && !name.starts_with('.')
        && name != "manifest"
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if ok {
        Ok(())
    } else {
        Err(StoreError::BadName(name.to_string()))
    }
}

fn check_rel_path(rel: &str) -> Result<(), StoreError> {
    let p = Path::new(rel);
    let ok = !rel.is_empty()
        && p.is_relative()
        && rel.split('/').all(|seg| {
            !seg.is_empty()
                && seg != ".."
                && seg != "."
                && !seg.starts_with('.')
                && seg
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
        });
    if ok {
        Ok(())
    } else {
        Err(StoreError::BadName(rel.to_string()))
    }
}

/// Encode a DataFrame as Parquet (zstd, one row group, statistics on), optionally with footer
/// key-value metadata.
pub fn parquet_bytes(df: &DataFrame, kv: Option<Vec<(String, String)>>) -> PolarsResult<Vec<u8>> {
    let mut df = df.clone();
    df.rechunk_mut();
    let mut buf = Vec::new();
    let mut w = ParquetWriter::new(&mut buf)
        .with_compression(ParquetCompression::Zstd(None))
        .set_parallel(false);
    if let Some(kv) = kv {
        w = w.with_key_value_metadata(Some(KeyValueMetadata::from_static(kv)));
    }
    w.finish(&mut df)?;
    Ok(buf)
}

/// Decode a Parquet file.
pub fn read_parquet(bytes: &[u8]) -> PolarsResult<DataFrame> {
    ParquetReader::new(Cursor::new(bytes.to_vec())).finish()
}

/// The footer key-value metadata of a Parquet file.
pub fn parquet_metadata(bytes: &[u8]) -> PolarsResult<BTreeMap<String, String>> {
    let mut r = ParquetReader::new(Cursor::new(bytes.to_vec()));
    let md = r.get_metadata()?;
    let mut out = BTreeMap::new();
    if let Some(kv) = &md.key_value_metadata {
        for item in kv {
            out.insert(item.key.clone(), item.value.clone().unwrap_or_default());
        }
    }
    Ok(out)
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    atomic::write_synced(path, bytes).map_err(io_err(path))
}

fn fsync_dir(dir: &Path) -> Result<(), StoreError> {
    atomic::fsync_dir(dir).map_err(io_err(dir))
}

/// [`atomic::write_atomic`] with the path in the error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    atomic::write_atomic(path, bytes).map_err(io_err(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_bit_for_bit_through_parquet() {
        let xs: Vec<f64> = vec![
            0.1,
            1.0 / 3.0,
            f64::MIN_POSITIVE,
            5e-324,
            -0.0,
            f64::MAX,
            std::f64::consts::PI,
            1e300,
        ];
        let df = df!("x" => &xs, "i" => &[1i64, 2, 3, 4, 5, 6, 7, 8]).unwrap();
        let bytes = parquet_bytes(&df, Some(vec![("k".into(), "v".into())])).unwrap();
        let back = read_parquet(&bytes).unwrap();
        let ys: Vec<f64> = back
            .column("x")
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect();
        let a: Vec<u64> = xs.iter().map(|x| x.to_bits()).collect();
        let b: Vec<u64> = ys.iter().map(|x| x.to_bits()).collect();
        assert_eq!(a, b);
        assert_eq!(parquet_metadata(&bytes).unwrap()["k"], "v");
        // The content encoding (no metadata) is deterministic.
        assert_eq!(
            parquet_bytes(&df, None).unwrap(),
            parquet_bytes(&df, None).unwrap()
        );
    }
}
