//! A job folder's files as the server reads them: never through a symbolic link, so that
//! nothing planted in a job's folder takes a read (a run's inputs, a fetch) out of it.

use std::io::Read;
use std::path::{Path, PathBuf};

/// Opens `path` for reading, refusing a symbolic link at its last component (`O_NOFOLLOW`)
/// and anything but a regular file.
pub fn open_no_follow(path: &Path) -> std::io::Result<std::fs::File> {
    let mut o = std::fs::OpenOptions::new();
    o.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NOFOLLOW);
    }
    let f = o.open(path)?;
    if !f.metadata()?.is_file() {
        return Err(std::io::Error::other("not a regular file"));
    }
    Ok(f)
}

/// The whole of a file, read as [`open_no_follow`] opens it.
pub fn read_no_follow(path: &Path) -> std::io::Result<Vec<u8>> {
    let mut data = Vec::new();
    open_no_follow(path)?.read_to_end(&mut data)?;
    Ok(data)
}

/// The regular files under `dir` (relative to `root`), sorted; symbolic links, to files or
/// folders, are passed over, never followed.
pub fn list_files(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)?.flatten().collect();
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let p = e.path();
        // The entry's own type: a symlink is a symlink here, whatever it points at.
        let Ok(ft) = e.file_type() else { continue };
        if ft.is_symlink() {
            tracing::warn!(path = %p.display(), "a symbolic link in a job's folder: passed over");
        } else if ft.is_dir() {
            list_files(root, &p, out)?;
        } else if ft.is_file() {
            out.push(p.strip_prefix(root).map(Path::to_path_buf).unwrap_or(p));
        }
    }
    Ok(())
}

/// The bytes under `dir`, links counted as themselves (never followed).
pub fn folder_bytes(dir: &Path) -> u64 {
    let mut total = 0;
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    for e in entries.flatten() {
        let Ok(ft) = e.file_type() else { continue };
        if ft.is_dir() {
            total += folder_bytes(&e.path());
        } else if let Ok(m) = e.metadata() {
            total += m.len();
        }
    }
    total
}
