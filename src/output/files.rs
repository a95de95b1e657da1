//! Writing outputs: regular files atomically (a temporary file beside the target, then a
//! rename), FIFOs and devices in place, `-` as standard output, and names made safe for
//! files.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// The path that names standard output where a command writes one file (`--csv -`); the
/// command line writes it (the library writes files only).
pub const STDOUT: &str = "-";

/// Whether `path` is `-`, standard output.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == STDOUT
}

/// The path a chain of symbolic links ends at (`path` itself if it is none); the end may
/// not exist yet.
fn resolve_links(path: &Path) -> std::io::Result<std::path::PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// Whether writing `path` makes or replaces a regular file (a new path, a regular file, or
/// a symbolic link to either): false for a FIFO, a device or a socket, which
/// [`write_atomic`] writes in place, and for `-`.
pub fn is_regular_or_new(path: &Path) -> bool {
    if is_stdout(path) {
        return false;
    }
    match resolve_links(path).and_then(std::fs::metadata) {
        Ok(m) => m.is_file(),
        Err(_) => true,
    }
}

/// Writes `bytes` to `path`. A new path or a regular file is written atomically: a
/// temporary file beside it, flushed, then renamed over the target, so that a reader never
/// sees a half-written file. A symbolic link is followed: its target is written, the link
/// stays. Anything else (a FIFO, a character device) is opened and written in place, never
/// replaced; a directory is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let target = resolve_links(path).map_err(io)?;
    match std::fs::metadata(&target) {
        Ok(m) if m.is_dir() => {
            return Err(Error::BadPath {
                path: path.to_path_buf(),
                message: "is a directory, not a file".into(),
            })
        }
        Ok(m) if !m.is_file() => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(&target)
                .map_err(io)?;
            return f.write_all(bytes).and_then(|()| f.flush()).map_err(io);
        }
        _ => {}
    }
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = target.file_name().ok_or_else(|| Error::BadPath {
        path: path.to_path_buf(),
        message: "not a file name".into(),
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, &target)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// A name made safe as a file name or job name: ASCII letters, digits, `-` and `_` kept,
/// every other character `_` (`athlete/sj_bw` → `athlete_sj_bw`).
pub fn safe_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
