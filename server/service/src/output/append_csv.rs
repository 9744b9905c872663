//! A CSV a run appends to as it goes: rows are buffered, then appended at each flush (the
//! header written the first time), so the file on disk always ends at a whole row. A restart
//! cuts it back to the length a checkpoint recorded and appends from there.

use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug)]
pub struct AppendCsv {
    path: PathBuf,
    header: String,
    rows: Vec<String>,
    created: bool,
}

impl AppendCsv {
    /// A CSV at `path` with `header` (one line, no newline), created at the first flush.
    pub fn new(path: PathBuf, header: &str) -> AppendCsv {
        AppendCsv {
            path,
            header: header.trim_end_matches('\n').to_string(),
            rows: Vec::new(),
            created: false,
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds a row (no newline).
    pub fn push(&mut self, row: String) {
        self.rows.push(row);
    }

    /// Rows buffered and not yet flushed.
    pub fn buffered(&self) -> usize {
        self.rows.len()
    }

    /// Drops the buffered rows past the first `n` (a re-run's rollback).
    pub fn truncate(&mut self, n: usize) {
        self.rows.truncate(n);
    }

    /// Appends buffered rows (creating the file with its header the first time).
    pub fn flush(&mut self) -> std::io::Result<()> {
        if self.rows.is_empty() && self.created {
            return Ok(());
        }
        let mut f = if self.created {
            std::fs::OpenOptions::new().append(true).open(&self.path)?
        } else {
            let mut f = std::fs::File::create(&self.path)?;
            writeln!(f, "{}", self.header)?;
            self.created = true;
            f
        };
        let mut text = String::new();
        for r in self.rows.drain(..) {
            text.push_str(&r);
            text.push('\n');
        }
        f.write_all(text.as_bytes())
    }

    /// The file's length now (None: not created yet), for a checkpoint; rows still buffered
    /// are an error (flush first).
    pub fn len_on_disk(&self) -> std::io::Result<Option<u64>> {
        if !self.rows.is_empty() {
            return Err(std::io::Error::other(format!(
                "{}: {} rows not yet written",
                self.path.display(),
                self.rows.len()
            )));
        }
        if !self.created {
            return Ok(None);
        }
        Ok(Some(std::fs::metadata(&self.path)?.len()))
    }

    /// Continues the file as a checkpoint found it: cut back to `len` bytes (what was appended
    /// after the checkpoint is appended again), or, with None, made afresh at the next flush.
    pub fn resume(&mut self, len: Option<u64>) -> std::io::Result<()> {
        self.rows.clear();
        let Some(len) = len else {
            self.created = false;
            return Ok(());
        };
        let f = std::fs::OpenOptions::new().write(true).open(&self.path)?;
        let now = f.metadata()?.len();
        if now < len {
            return Err(std::io::Error::other(format!(
                "{} is {now} bytes, shorter than the {len} the checkpoint recorded: the output folder was changed",
                self.path.display()
            )));
        }
        f.set_len(len)?;
        self.created = true;
        Ok(())
    }
}
