//! Output files that are exactly what the run says it wrote.
//!
//! Every file `vesicle` writes goes through [`write_file`] (or [`place_file`] for a file
//! rendered by another library into a [`staging_dir`]):
//! * a regular file (or a new path) is written to a uniquely named temporary file in the same
//!   folder (`.NAME.XXXXXX.tmp`, created exclusively, so neither a second run nor a user's
//!   `NAME.partial` is ever touched), fsynced, and renamed over the destination; a failed or
//!   interrupted run leaves the old file as it was;
//! * a symbolic link is followed: its target is replaced as above and the link stays a link;
//! * a character device or a FIFO (`/dev/stdout`, `/dev/null`, `/dev/full`, a named pipe) is
//!   written through, never replaced; its write errors (`/dev/full`: no space) are errors;
//! * anything else (a folder, a block device, a socket, a dangling link) is refused
//!   ([`OutputError::Refused`], the CLI's exit 2) before any work is written.
//!
//! Temporary files and folders are registered while they exist; [`install_signal_cleanup`]
//! removes them on SIGINT, SIGTERM and SIGHUP before the process exits with `128 + signal`.
//! On every other exit path they are removed when dropped.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A file could not be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OutputError {
    /// The destination is not something `vesicle` writes to (input error: exit 2).
    #[error("refusing to write {path}: {why}")]
    Refused {
        /// The destination as given.
        path: String,
        /// What it is.
        why: String,
    },
    /// The write failed (exit 1).
    #[error("cannot write {path}: {message}")]
    Io {
        /// The destination as given.
        path: String,
        /// The OS error.
        message: String,
    },
}

/// The temporary files and folders alive now (removed by the signal handler).
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|p| p.into_inner())
}

/// Unregisters a temporary path when dropped (the file itself is removed by its owner).
struct Registered(PathBuf);

impl Drop for Registered {
    fn drop(&mut self) {
        live().retain(|p| *p != self.0);
    }
}

fn remove_live() {
    for p in live().drain(..) {
        if p.is_dir() {
            let _ = std::fs::remove_dir_all(&p);
        } else {
            let _ = std::fs::remove_file(&p);
        }
    }
}

/// Installs the SIGINT/SIGTERM/SIGHUP handler: remove every live temporary path, then exit
/// with `128 + signal` (130 for Ctrl-C, 143 for SIGTERM). Call once, at start.
pub fn install_signal_cleanup() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            remove_live();
            std::process::exit(128 + sig);
        }
    });
}

/// What writing to a destination means.
#[derive(Debug, Clone, PartialEq)]
enum Target {
    /// Replace this regular file (or create it) through a temporary file.
    Replace(PathBuf),
    /// Open and write this device or FIFO.
    WriteThrough(PathBuf),
}

fn classify(path: &Path) -> Result<Target, OutputError> {
    use std::os::unix::fs::FileTypeExt;
    let refused = |why: &str| OutputError::Refused {
        path: path.display().to_string(),
        why: why.into(),
    };
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Ok(Target::Replace(path.to_path_buf()))
        }
        Err(e) => {
            return Err(OutputError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            })
        }
    };
    let ft = meta.file_type();
    if ft.is_symlink() {
        let target = std::fs::canonicalize(path)
            .map_err(|_| refused("a dangling symbolic link (its target does not exist)"))?;
        return match classify(&target)? {
            t @ Target::WriteThrough(_) => Ok(t),
            Target::Replace(_) => Ok(Target::Replace(target)),
        };
    }
    if ft.is_file() {
        Ok(Target::Replace(path.to_path_buf()))
    } else if ft.is_char_device() || ft.is_fifo() {
        Ok(Target::WriteThrough(path.to_path_buf()))
    } else if ft.is_dir() {
        Err(refused("a folder, not a file"))
    } else if ft.is_block_device() {
        Err(refused("a block device (vesicle never writes to disks)"))
    } else {
        Err(refused(
            "neither a regular file, a character device nor a FIFO",
        ))
    }
}

fn temp_in(dest: &Path) -> Result<(tempfile::NamedTempFile, Registered), std::io::Error> {
    use std::os::unix::fs::PermissionsExt;
    let dir = match dest.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    // Keep the destination's extension last: image encoders choose the format by it.
    let suffix = match dest.extension() {
        Some(ext) => format!(".tmp.{}", ext.to_string_lossy()),
        None => ".tmp".into(),
    };
    // The lock is held from creation to registration, so a signal never misses the file.
    let mut guard = live();
    let file = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(&suffix)
        // 0666 less the umask, like any new file; an existing file keeps its mode below.
        .permissions(std::fs::Permissions::from_mode(0o666))
        .tempfile_in(dir)?;
    guard.push(file.path().to_path_buf());
    let reg = Registered(file.path().to_path_buf());
    drop(guard);
    if let Ok(meta) = std::fs::metadata(dest) {
        file.as_file().set_permissions(meta.permissions())?;
    }
    Ok((file, reg))
}

fn sync_dir(dest: &Path) -> std::io::Result<()> {
    match dest.parent() {
        Some(d) if !d.as_os_str().is_empty() => std::fs::File::open(d)?.sync_all(),
        _ => std::fs::File::open(".")?.sync_all(),
    }
}

/// Writes `bytes` to `path` as the module documentation says.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let io = |e: std::io::Error| OutputError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    match classify(path)? {
        Target::WriteThrough(dev) => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(&dev)
                .map_err(io)?;
            f.write_all(bytes).and_then(|_| f.flush()).map_err(io)
        }
        Target::Replace(dest) => {
            let (mut tmp, _reg) = temp_in(&dest).map_err(io)?;
            tmp.write_all(bytes)
                .and_then(|_| tmp.flush())
                .and_then(|_| tmp.as_file().sync_all())
                .map_err(io)?;
            tmp.persist(&dest).map_err(|e| io(e.error))?;
            sync_dir(&dest).map_err(io)
        }
    }
}

/// Checks, before any work, that `path` is something [`write_file`] would write to.
pub fn check_destination(path: &Path) -> Result<(), OutputError> {
    classify(path).map(|_| ())
}

/// A registered temporary folder inside `dir` (created if missing), removed when dropped or
/// on a signal: where a library that writes files by path (the figure renderer) writes them
/// before [`place_file`] moves each into place.
pub struct StagingDir {
    dir: tempfile::TempDir,
    _reg: Registered,
}

impl StagingDir {
    /// The folder.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

/// Creates a [`StagingDir`] in `dir`.
pub fn staging_dir(dir: &Path) -> Result<StagingDir, OutputError> {
    let io = |e: std::io::Error| OutputError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    let mut guard = live();
    let tmp = tempfile::Builder::new()
        .prefix(".vesicle-staging.")
        .tempdir_in(dir)
        .map_err(io)?;
    guard.push(tmp.path().to_path_buf());
    let reg = Registered(tmp.path().to_path_buf());
    drop(guard);
    Ok(StagingDir {
        dir: tmp,
        _reg: reg,
    })
}

/// Moves the finished file `staged` (in a [`StagingDir`] on the same file system) to `dest`
/// with the rules of [`write_file`]: fsync, then rename over a regular file (or a link's
/// target), or copy through to a device or FIFO.
pub fn place_file(staged: &Path, dest: &Path) -> Result<(), OutputError> {
    let io = |e: std::io::Error| OutputError::Io {
        path: dest.display().to_string(),
        message: e.to_string(),
    };
    match classify(dest)? {
        Target::WriteThrough(_) => {
            let bytes = std::fs::read(staged).map_err(io)?;
            write_file(dest, &bytes)
        }
        Target::Replace(target) => {
            let f = std::fs::File::open(staged).map_err(io)?;
            f.sync_all().map_err(io)?;
            if let Ok(meta) = std::fs::metadata(&target) {
                std::fs::set_permissions(staged, meta.permissions()).map_err(io)?;
            }
            std::fs::rename(staged, &target).map_err(io)?;
            sync_dir(&target).map_err(io)
        }
    }
}

/// Whether the process was started with stdout closed (`vesicle run S >&-`).
///
/// The Rust runtime reopens a closed standard descriptor on `/dev/null` before `main`, so
/// writes to it succeed in silence. It opens it read-write, which a shell redirection
/// (`>/dev/null`, write-only) never does: fd 1 on `/dev/null` with `O_RDWR` is that reopened
/// descriptor. Linux only (`/proc/self`); elsewhere this is always `false`.
pub fn stdout_was_closed() -> bool {
    let Ok(target) = std::fs::read_link("/proc/self/fd/1") else {
        return false;
    };
    if target != Path::new("/dev/null") {
        return false;
    }
    let Ok(info) = std::fs::read_to_string("/proc/self/fdinfo/1") else {
        return false;
    };
    info.lines()
        .find_map(|l| l.strip_prefix("flags:"))
        .and_then(|f| u32::from_str_radix(f.trim(), 8).ok())
        .is_some_and(|flags| flags & 0o3 == 0o2)
}

/// Writes `text` to stdout and flushes; a closed or failing stdout is an error naming it.
pub fn write_stdout(text: &str) -> Result<(), OutputError> {
    let io = |e: std::io::Error| OutputError::Io {
        path: "stdout".into(),
        message: e.to_string(),
    };
    if stdout_was_closed() {
        return Err(OutputError::Io {
            path: "stdout".into(),
            message: "stdout is closed, nothing was written (give --out FILE or an open stdout)"
                .into(),
        });
    }
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .map_err(io)
}

/// Writes a line to stderr, ignoring failure: where stderr itself is gone there is no one
/// left to tell, and the exit code still says what happened.
pub fn note(line: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{line}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_a_regular_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out.json");
        let partial = dir.path().join("out.json.partial");
        std::fs::write(&out, "old").unwrap();
        std::fs::write(&partial, "mine").unwrap();
        write_file(&out, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "new");
        assert_eq!(std::fs::read_to_string(&partial).unwrap(), "mine");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
        assert!(!live().iter().any(|p| p.starts_with(dir.path())));
    }

    #[test]
    fn follows_a_symlink_and_keeps_it() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.json");
        let link = dir.path().join("link.json");
        std::fs::write(&target, "old").unwrap();
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_file(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
    }

    #[test]
    fn refuses_a_folder_and_a_dangling_link() {
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(
            write_file(dir.path(), b"x"),
            Err(OutputError::Refused { .. })
        ));
        let link = dir.path().join("dangling");
        std::os::unix::fs::symlink(dir.path().join("nowhere"), &link).unwrap();
        assert!(matches!(
            write_file(&link, b"x"),
            Err(OutputError::Refused { .. })
        ));
    }

    #[test]
    fn a_full_device_is_an_error_and_stays_a_device() {
        let full = Path::new("/dev/full");
        if !full.exists() {
            return;
        }
        let e = write_file(full, b"x").unwrap_err();
        assert!(matches!(e, OutputError::Io { .. }), "{e}");
        use std::os::unix::fs::FileTypeExt;
        let ft = std::fs::symlink_metadata(full).unwrap().file_type();
        assert!(ft.is_char_device());
    }
}
