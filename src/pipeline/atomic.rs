//! Files written so that a crash at any instant leaves the old content or the new, never a
//! mix: the bytes go to a temporary file beside the target (`.<name>.tmp-<host>-<pid>`), are
//! fsynced, renamed over the target, and the directory is fsynced. Temporaries of writers that
//! died mid-write are removed by the next writer in the same directory (this host's only: on a
//! store shared by cluster nodes another node's process id says nothing here).
//!
//! Every atomic write of the crate (store, run records, published figures, sidecars, the CLI's
//! output files, RO-Crate metadata) goes through [`write_atomic`].

use super::host::host_name;
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically (see the module documentation). Errors carry no path:
/// callers add it.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = parent_dir(path);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(
        ".{name}.tmp-{}-{}",
        temp_host(),
        std::process::id()
    ));
    let written = write_synced(&tmp, bytes).and_then(|()| fs::rename(&tmp, path));
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written?;
    fsync_dir(&dir)?;
    remove_dead_temps(&dir);
    Ok(())
}

/// Create `path` with `bytes` and fsync it.
pub fn write_synced(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut f = File::create(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// Fsync a directory (so that a rename inside it is durable).
pub fn fsync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

/// The directory a path is in (`.` for a bare file name).
fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// This host's name as it appears in temporary file names (no `/`).
pub fn temp_host() -> String {
    host_name()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Remove `.<name>.tmp-<host>-<pid>` files of [`write_atomic`] whose process is gone (killed
/// mid-write). Only this host's: on a store shared by cluster nodes, another node's process id
/// says nothing here.
pub fn remove_dead_temps(dir: &Path) {
    let Ok(rd) = fs::read_dir(dir) else { return };
    let here = temp_host();
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if !name.starts_with('.') {
            continue;
        }
        let Some((_, owner)) = name.rsplit_once(".tmp-") else {
            continue;
        };
        // `<host>-<pid>`, or a bare `<pid>` from before hosts were recorded.
        let pid = match owner.rsplit_once('-') {
            Some((host, pid)) if host == here => pid,
            Some(_) => continue,
            None => owner,
        };
        let Ok(pid) = pid.parse::<i32>() else {
            continue;
        };
        if pid != std::process::id() as i32 && !process_alive(pid) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Whether a process with this id exists on this host.
pub fn process_alive(pid: i32) -> bool {
    // SAFETY: signal 0 only checks for existence and permission.
    let rc = unsafe { libc::kill(pid, 0) };
    rc == 0 || io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_temporaries_are_removed_only_for_this_host() {
        let dir = tempfile::tempdir().unwrap();
        // Beyond any pid_max: no such process.
        let dead = 2_000_000_000;
        let files = [
            format!(".r.json.tmp-{}-{dead}", temp_host()),
            format!(".r.json.tmp-{dead}"),
            format!(".r.json.tmp-other-node-{dead}"),
            format!(".r.json.tmp-{}-{}", temp_host(), std::process::id()),
        ];
        for f in &files {
            fs::write(dir.path().join(f), b"x").unwrap();
        }
        remove_dead_temps(dir.path());
        let left: Vec<bool> = files.iter().map(|f| dir.path().join(f).exists()).collect();
        assert_eq!(
            left,
            [false, false, true, true],
            "removed: this host's dead writer and the host-less form; kept: another node's \
             (its pid means nothing here) and a live writer's"
        );
        write_atomic(&dir.path().join("r.json"), b"{}").unwrap();
        assert_eq!(fs::read(dir.path().join("r.json")).unwrap(), b"{}");
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.csv");
        fs::write(&target, b"old").unwrap();
        // A directory in the way of the rename: the write fails.
        let blocked = dir.path().join("sub");
        fs::create_dir(&blocked).unwrap();
        fs::write(blocked.join("x"), b"x").unwrap();
        assert!(write_atomic(&blocked, b"new").is_err());
        assert_eq!(fs::read(&target).unwrap(), b"old");
        let temps: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(temps.is_empty(), "{temps:?}");
    }
}
