//! Where the CLI writes, in one place.
//!
//! * Standard output goes through [`outln!`] / [`out!`]: a failed write (a full disk,
//!   `> /dev/full`) is remembered instead of panicking as `println!` does, later writes are
//!   skipped, and [`finish`] reports it once at exit: exit status 1 with a message, as
//!   coreutils' `close_stdout` does. (A closed pipe never gets here: SIGPIPE keeps its default
//!   action, see `main.rs`.)
//! * Files the user names (`optimise --output`, `--log`, `eval --output`) are written through
//!   the path given: a symlink is followed (its target is written, the link stays), a device or
//!   a FIFO is opened and written like any stream, a regular file is replaced atomically (a
//!   temporary file beside the target, then a rename) keeping its permissions, a directory is a
//!   usage error. Before, a rename put a regular file in place of whatever was there (as root,
//!   in place of `/dev/full`).

use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::exit::Usage;

/// A failed write of output (exit status 1: the work could not be delivered).
#[derive(Debug, thiserror::Error)]
#[error("cannot write {what}: {source}")]
pub struct OutputError {
    /// The file, or "standard output".
    pub what: String,
    #[source]
    pub source: io::Error,
}

impl OutputError {
    fn at(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
        move |source| OutputError {
            what: path.display().to_string(),
            source,
        }
    }
}

/// The first failed write to standard output.
static STDOUT_FAILED: Mutex<Option<io::Error>> = Mutex::new(None);

/// Write to standard output, remembering the first failure (use [`outln!`] and [`out!`]).
pub fn print(args: fmt::Arguments) {
    let mut failed = STDOUT_FAILED.lock().unwrap_or_else(|e| e.into_inner());
    if failed.is_some() {
        return;
    }
    if let Err(e) = io::stdout().lock().write_fmt(args) {
        *failed = Some(e);
    }
}

/// `println!` that does not panic on a failed write.
macro_rules! outln {
    () => {
        $crate::cli::output::print(format_args!("\n"))
    };
    ($($t:tt)*) => {
        $crate::cli::output::print(format_args!("{}\n", format_args!($($t)*)))
    };
}

/// `print!` that does not panic on a failed write.
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cli::output::print(format_args!($($t)*))
    };
}

/// Flush standard output; the first write that failed, if any.
pub fn finish() -> Result<(), OutputError> {
    let mut failed = STDOUT_FAILED.lock().unwrap_or_else(|e| e.into_inner());
    let flushed = io::stdout().lock().flush();
    match failed.take().map_or(flushed, Err) {
        Ok(()) => Ok(()),
        Err(source) => Err(OutputError {
            what: "standard output".into(),
            source,
        }),
    }
}

/// Follow symlinks from `path` to the file they end at (which need not exist: `> dangling`
/// creates the target, as a shell does).
fn follow(path: &Path) -> anyhow::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = fs::read_link(&p).map_err(OutputError::at(&p))?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(Usage(format!(
        "{}: too many levels of symbolic links",
        path.display()
    ))
    .into())
}

/// Where an output named `path` goes, after the checks every output shares: the final target
/// (symlinks followed) and its metadata if it exists.
fn target(path: &Path) -> anyhow::Result<(PathBuf, Option<fs::Metadata>)> {
    let t = follow(path)?;
    match fs::metadata(&t) {
        Ok(m) if m.is_dir() => {
            Err(Usage(format!("{}: is a directory, not a file", path.display())).into())
        }
        Ok(m) => Ok((t, Some(m))),
        Err(_) => {
            let dir = match t.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            if !dir.is_dir() {
                return Err(Usage(format!(
                    "{}: the directory {} does not exist",
                    path.display(),
                    dir.display()
                ))
                .into());
            }
            Ok((t, None))
        }
    }
}

/// Write `bytes` to the file the user named (see the module docs).
pub fn write_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let (t, meta) = target(path)?;
    match meta {
        Some(m) if !m.is_file() => {
            // A device, a FIFO, a socket: write through it.
            let mut f = OpenOptions::new()
                .write(true)
                .open(&t)
                .map_err(OutputError::at(path))?;
            f.write_all(bytes).map_err(OutputError::at(path))?;
            f.flush().map_err(OutputError::at(path))?;
        }
        _ => {
            swimopt::pipeline::store::write_atomic(&t, bytes).map_err(|e| OutputError {
                what: path.display().to_string(),
                source: io::Error::other(e.to_string()),
            })?;
            if let Some(m) = meta {
                fs::set_permissions(&t, m.permissions()).map_err(OutputError::at(path))?;
            }
        }
    }
    Ok(())
}

/// Open the file the user named for streamed output (`eval --output`): written in place,
/// through symlinks, devices and FIFOs.
pub fn open_stream(path: &Path) -> anyhow::Result<File> {
    let (t, meta) = target(path)?;
    let regular = meta.as_ref().is_none_or(|m| m.is_file());
    Ok(OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(regular)
        .open(&t)
        .map_err(OutputError::at(path))?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_regular_file_keeps_its_permissions_and_a_symlink_stays() {
        use std::os::unix::fs::PermissionsExt;
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("f.csv");
        fs::write(&f, "old").unwrap();
        fs::set_permissions(&f, fs::Permissions::from_mode(0o600)).unwrap();
        std::os::unix::fs::symlink("f.csv", d.path().join("l.csv")).unwrap();
        write_file(&d.path().join("l.csv"), b"new").unwrap();
        assert_eq!(fs::read(&f).unwrap(), b"new");
        assert_eq!(
            fs::metadata(&f).unwrap().permissions().mode() & 0o777,
            0o600
        );
        assert!(fs::symlink_metadata(d.path().join("l.csv"))
            .unwrap()
            .file_type()
            .is_symlink());
        let e = write_file(d.path(), b"x").unwrap_err();
        assert!(e.downcast_ref::<Usage>().is_some(), "{e}");
        let e = write_file(&d.path().join("no/such/dir.csv"), b"x").unwrap_err();
        assert!(e.downcast_ref::<Usage>().is_some(), "{e}");
    }
}
