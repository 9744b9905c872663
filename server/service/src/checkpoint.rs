//! Checkpoint files (`OUT/checkpoints/ckpt_<step>.szc`): written atomically, read back with
//! every check a restart needs, listed and pruned.
//!
//! The format (version 2; docs/checkpoints.md describes it for other tools), all integers
//! little-endian:
//!
//! | bytes | what |
//! |---|---|
//! | 8 | magic `\x89SZC\r\n\x1a\n` (PNG's trick: a text-mode copy or a truncated transfer shows) |
//! | 4 | format version, u32 (2) |
//! | 4 | header length H, u32 |
//! | H | header: UTF-8 JSON ([`Header`]: scene and its CRC-32, backend, step, time, …) |
//! | 8 | engine state length E, u64 |
//! | E | the backend's state ([`surfzone_engine::Backend::checkpoint`]; the CPU's: postcard) |
//! | 8 | run state length R, u64 |
//! | R | the run loop's state (postcard: gauge clocks, output files' lengths, snapshot list, …) |
//! | 4 | CRC-32 (IEEE 802.3, as zlib's `crc32`) of every byte before it |
//!
//! Writing goes to `ckpt_<step>.szc.tmp`, which is flushed to disk (fsync) and then renamed
//! over the final name, and the folder is synced: a process killed at any point leaves either
//! the previous checkpoints alone or the new one whole. Readers ignore `.tmp` files.

use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The file's first bytes.
pub const MAGIC: [u8; 8] = *b"\x89SZC\r\n\x1a\n";
/// The format version this surfzone writes and reads.
pub const FORMAT_VERSION: u32 = 2;
/// The checkpoints' folder inside a run's output folder.
pub const DIR: &str = "checkpoints";

/// What a checkpoint says about itself (its JSON header).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format_version: u32,
    /// The surfzone that wrote it.
    pub surfzone_version: String,
    /// The scene file as the run was given it.
    pub scene: String,
    /// CRC-32 of the scene file's bytes, as 8 hex digits: a restart with another scene (or the
    /// same file edited) is refused.
    pub scene_crc32: String,
    /// `cpu` or `gpu`.
    pub backend: String,
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    pub n_particles: u64,
    /// When it was written (seconds since the Unix epoch).
    pub written_unix_s: u64,
}

impl Header {
    /// The header of a checkpoint of `backend`'s run at `step`/`time`, written now by this
    /// surfzone.
    pub fn now(scene: &Path, scene_crc32: String, backend: &str, step: u64, time: f64, n_particles: u64) -> Header {
        Header {
            format_version: FORMAT_VERSION,
            surfzone_version: env!("CARGO_PKG_VERSION").into(),
            scene: scene.display().to_string(),
            scene_crc32,
            backend: backend.into(),
            step,
            time,
            n_particles,
            written_unix_s: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        }
    }
}

/// A checkpoint read back and checked.
#[derive(Debug)]
pub struct Checkpoint {
    pub path: PathBuf,
    pub header: Header,
    pub engine: Vec<u8>,
    pub run: Vec<u8>,
}

/// CRC-32 of a file's bytes as 8 hex digits (the scene's identity in a checkpoint).
pub fn file_crc32(path: &Path) -> Result<String, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    Ok(format!("{:08x}", crc32fast::hash(&bytes)))
}

/// The name of step `step`'s checkpoint.
pub fn file_name(step: u64) -> String {
    format!("ckpt_{step:010}.szc")
}

/// The whole file's bytes.
pub fn encode(header: &Header, engine: &[u8], run: &[u8]) -> Result<Vec<u8>, String> {
    let head = serde_json::to_vec(header).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(32 + head.len() + engine.len() + run.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(head.len() as u32).to_le_bytes());
    out.extend_from_slice(&head);
    out.extend_from_slice(&(engine.len() as u64).to_le_bytes());
    out.extend_from_slice(engine);
    out.extend_from_slice(&(run.len() as u64).to_le_bytes());
    out.extend_from_slice(run);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(out)
}

/// Reads and checks a file's bytes: magic, version, lengths, checksum, header.
pub fn decode(path: &Path, bytes: &[u8]) -> Result<Checkpoint, String> {
    let name = path.display();
    if bytes.len() < 8 || bytes[..8] != MAGIC {
        return Err(format!(
            "{name}: not a surfzone checkpoint (its first bytes are not `\\x89SZC`)"
        ));
    }
    let mut at: usize = 8;
    let mut take = |n: usize, what: &str| -> Result<&[u8], String> {
        let end = at
            .checked_add(n)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| format!("{name}: cut short in its {what} (the file is {} bytes)", bytes.len()))?;
        let s = &bytes[at..end];
        at = end;
        Ok(s)
    };
    let u32_at = |s: &[u8]| u32::from_le_bytes([s[0], s[1], s[2], s[3]]);
    let u64_at = |s: &[u8]| u64::from_le_bytes([s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]]);
    let version = u32_at(take(4, "format version")?);
    if version != FORMAT_VERSION {
        return Err(format!(
            "{name}: checkpoint format version {version}; this surfzone ({}) reads version {FORMAT_VERSION}",
            env!("CARGO_PKG_VERSION")
        ));
    }
    let h = u32_at(take(4, "header length")?) as usize;
    let head = take(h, "header")?.to_vec();
    let e = u64_at(take(8, "engine state length")?) as usize;
    let engine = take(e, "engine state")?.to_vec();
    let r = u64_at(take(8, "run state length")?) as usize;
    let run = take(r, "run state")?.to_vec();
    let stored = u32_at(take(4, "checksum")?);
    if at != bytes.len() {
        return Err(format!("{name}: {} bytes after the checksum", bytes.len() - at));
    }
    let crc = crc32fast::hash(&bytes[..at - 4]);
    if crc != stored {
        return Err(format!(
            "{name}: bad checksum (stored {stored:08x}, the bytes give {crc:08x}): the file is damaged"
        ));
    }
    let header: Header = serde_json::from_slice(&head).map_err(|e| format!("{name}: its header does not read: {e}"))?;
    Ok(Checkpoint {
        path: path.to_path_buf(),
        header,
        engine,
        run,
    })
}

/// Reads and checks a checkpoint file.
pub fn read(path: &Path) -> Result<Checkpoint, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    decode(path, &bytes)
}

/// Where a test's interrupted write stops: the process aborts after writing `after_bytes` of
/// checkpoint number `nth` (counted from 1 in this process), before the file is synced and
/// renamed — as a `kill -9` in the middle of a write would leave it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AbortInWrite {
    pub nth: u64,
    pub after_bytes: usize,
}

/// Writes `bytes` as `dir/name`: temporary file, fsync, rename, fsync of the folder.
pub fn write_atomically(dir: &Path, name: &str, bytes: &[u8], abort: Option<usize>) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let path = dir.join(name);
    let tmp = dir.join(format!("{name}.tmp"));
    let io = |e: std::io::Error| format!("{}: {e}", tmp.display());
    let mut f = std::fs::File::create(&tmp).map_err(io)?;
    if let Some(n) = abort {
        f.write_all(&bytes[..n.min(bytes.len())]).map_err(io)?;
        f.flush().map_err(io)?;
        eprintln!(
            "surfzone: aborting in the middle of writing {} (--abort-in-checkpoint)",
            tmp.display()
        );
        std::process::abort();
    }
    f.write_all(bytes).map_err(io)?;
    f.sync_all().map_err(io)?;
    drop(f);
    std::fs::rename(&tmp, &path).map_err(|e| format!("{} -> {}: {e}", tmp.display(), path.display()))?;
    // The rename is durable once the folder's entry is.
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(path)
}

/// The checkpoints in `dir` (by their names, `ckpt_<step>.szc`), oldest step first.
pub fn list(dir: &Path) -> Vec<(u64, PathBuf)> {
    let mut found: Vec<(u64, PathBuf)> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let step = name.strip_prefix("ckpt_")?.strip_suffix(".szc")?.parse().ok()?;
            Some((step, e.path()))
        })
        .collect();
    found.sort();
    found
}

/// Deletes all but the newest `keep` checkpoints (and leftover `.tmp` files of earlier writes).
pub fn prune(dir: &Path, keep: usize) {
    let all = list(dir);
    let n = all.len().saturating_sub(keep);
    for (_, path) in &all[..n] {
        let _ = std::fs::remove_file(path);
    }
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        if e.file_name().to_string_lossy().ends_with(".szc.tmp") {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Which checkpoint a restart starts from: `--restart latest` or `--restart FILE`.
#[derive(Debug, Clone, PartialEq)]
pub enum RestartFrom {
    Latest,
    File(PathBuf),
}

impl std::str::FromStr for RestartFrom {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(if s == "latest" {
            RestartFrom::Latest
        } else {
            RestartFrom::File(PathBuf::from(s))
        })
    }
}

/// Finds and reads the checkpoint a restart asks for, checked against the scene (its CRC-32)
/// and the backend the run uses. `latest` is the newest in `out/checkpoints`; a damaged newest
/// one is refused (naming the one before, to pass as FILE) rather than passed over silently.
pub fn find(from: &RestartFrom, out: &Path, scene: &Path, backend: &str) -> Result<Checkpoint, String> {
    let dir = out.join(DIR);
    let ckpt = match from {
        RestartFrom::File(p) => read(p)?,
        RestartFrom::Latest => {
            let all = list(&dir);
            let Some((_, newest)) = all.last() else {
                return Err(format!(
                    "--restart latest: no checkpoint in {} (runs write them with --checkpoint-every or --checkpoint-wall)",
                    dir.display()
                ));
            };
            read(newest).map_err(|e| match all.len() {
                1 => e,
                n => format!("{e}; the one before is {}", all[n - 2].1.display()),
            })?
        }
    };
    let crc = file_crc32(scene)?;
    if ckpt.header.scene_crc32 != crc {
        return Err(format!(
            "{}: written for scene {} (CRC-32 {}), not for {} (CRC-32 {crc}): a checkpoint restarts only the scene file it was written for, unchanged (run on past TimeMax with --tmax)",
            ckpt.path.display(),
            ckpt.header.scene,
            ckpt.header.scene_crc32,
            scene.display()
        ));
    }
    if ckpt.header.backend != backend {
        return Err(format!(
            "{}: written by the {} backend; this run uses the {backend} backend (choose it with --backend {})",
            ckpt.path.display(),
            ckpt.header.backend,
            ckpt.header.backend
        ));
    }
    Ok(ckpt)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            format_version: FORMAT_VERSION,
            surfzone_version: "0".into(),
            scene: "a.xml".into(),
            scene_crc32: "01234567".into(),
            backend: "cpu".into(),
            step: 7,
            time: 0.5,
            n_particles: 3,
            written_unix_s: 0,
        }
    }

    #[test]
    fn a_file_reads_back_and_any_flipped_byte_is_refused() {
        let bytes = encode(&header(), b"engine bytes", b"run").unwrap();
        let c = decode(Path::new("x.szc"), &bytes).unwrap();
        assert_eq!(
            (c.header, c.engine.as_slice(), c.run.as_slice()),
            (header(), &b"engine bytes"[..], &b"run"[..])
        );
        for k in 0..bytes.len() {
            let mut bad = bytes.clone();
            bad[k] ^= 0x10;
            assert!(
                decode(Path::new("x.szc"), &bad).is_err(),
                "byte {k} flipped and accepted"
            );
        }
        for n in 0..bytes.len() {
            let e = decode(Path::new("x.szc"), &bytes[..n]).unwrap_err();
            assert!(e.contains("x.szc"), "{e}");
        }
    }

    #[test]
    fn another_version_is_refused_by_name() {
        let mut bytes = encode(&header(), b"", b"").unwrap();
        bytes[8] = 3;
        let e = decode(Path::new("x.szc"), &bytes).unwrap_err();
        assert!(e.contains("format version 3") && e.contains("reads version 2"), "{e}");
    }
}
