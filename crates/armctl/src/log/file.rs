//! A file that is written only on flush: everything written to it waits in memory and a flush
//! hands it to the operating system in one `write_all`, so the file only ever grows by what
//! the writer meant to be a whole (rows, an MCAP chunk). A single write of a large whole (the
//! MCAP writer hands over a finished chunk in one) goes straight through, after what waits.

use super::LogError;
use std::fs::File;
use std::io::{self, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

pub(crate) struct PendingFile {
    file: Option<File>,
    path: PathBuf,
    pending: Vec<u8>,
    /// Bytes handed to the file so far.
    written: u64,
}

impl PendingFile {
    /// Create (truncate) the file at `path`, with room for `capacity` bytes between flushes.
    pub fn create(path: &Path, capacity: usize) -> Result<Self, LogError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|source| LogError::Io {
                path: dir.to_path_buf(),
                source,
            })?;
        }
        let file = File::create(path).map_err(|source| LogError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Self {
            file: Some(file),
            path: path.to_path_buf(),
            pending: Vec::with_capacity(capacity),
            written: 0,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The bytes that wait for the next flush, to append to.
    #[inline]
    pub fn buffer(&mut self) -> &mut Vec<u8> {
        &mut self.pending
    }

    pub fn io_error(&self, source: io::Error) -> LogError {
        LogError::Io {
            path: self.path.clone(),
            source,
        }
    }

    /// Hand the waiting bytes to the file.
    pub fn write_out(&mut self) -> io::Result<()> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let file = self
            .file
            .as_mut()
            .ok_or_else(|| io::Error::other("the log file is closed"))?;
        file.write_all(&self.pending)?;
        self.written += self.pending.len() as u64;
        self.pending.clear();
        Ok(())
    }

    /// Write out and close the file.
    pub fn close(&mut self) -> io::Result<()> {
        self.write_out()?;
        if let Some(f) = self.file.take() {
            drop(f);
        }
        Ok(())
    }
}

impl std::fmt::Debug for PendingFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PendingFile")
            .field("path", &self.path())
            .finish_non_exhaustive()
    }
}

/// Writes of at least this many bytes go to the file at once (after what waits), in one
/// call: they are whole records already (an MCAP chunk, written whole at a flush), and
/// copying them into the waiting bytes first would only cost a copy.
const WRITE_THROUGH: usize = 1 << 15;

impl Write for PendingFile {
    #[inline]
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.write_all(buf)?;
        Ok(buf.len())
    }
    #[inline]
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        if buf.len() >= WRITE_THROUGH {
            self.write_out()?;
            let file = self
                .file
                .as_mut()
                .ok_or_else(|| io::Error::other("the log file is closed"))?;
            file.write_all(buf)?;
            self.written += buf.len() as u64;
        } else {
            self.pending.extend_from_slice(buf);
        }
        Ok(())
    }
    fn flush(&mut self) -> io::Result<()> {
        self.write_out()
    }
}

/// Only the position can be asked (what the MCAP writer does when it does not seek).
impl Seek for PendingFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        match pos {
            SeekFrom::Current(0) => Ok(self.written + self.pending.len() as u64),
            _ => Err(io::Error::new(
                io::ErrorKind::Unsupported,
                "a run log is written front to back",
            )),
        }
    }
}

impl Drop for PendingFile {
    /// What was written is not lost when the writer is dropped on an error path.
    fn drop(&mut self) {
        let _ = self.write_out();
    }
}
