//! The MCAP file of a bag as it is written: strictly appended (the MCAP
//! writer runs with seeking disabled, so each chunk is assembled in memory
//! and written once, header included), counted on the way, and synced in
//! the background as it grows. Its CRC-32 comes from the MCAP writer
//! (third_party/mcap, `Writer::file_crc`), which hashes every byte anyway.

use std::fs::File;
use std::io::{self, Seek, SeekFrom, Write};
use std::path::Path;
use std::sync::mpsc::{self, SyncSender};
use std::thread::JoinHandle;

/// Bytes after which what was written since is synced in the background
/// (about four chunks): the final sync then waits for the tail only.
const BACKGROUND_SYNC_BYTES: u64 = 4 << 20;

/// A thread that syncs a file's data when asked, on a descriptor of its
/// own: a write-back error it meets is still reported to the writer's
/// own final sync (Linux reports such an error once per open file, and
/// this is another one). Only a head start: durability comes from that
/// final sync.
pub(crate) struct BackgroundSync {
    ask: SyncSender<()>,
    thread: JoinHandle<()>,
}

impl BackgroundSync {
    /// `None` when the file cannot be opened again or no thread starts
    /// (then only the final sync writes it back).
    fn start(path: &Path) -> Option<Self> {
        let file = File::open(path).ok()?;
        // One request waiting at most: asks while a sync runs coalesce.
        let (ask, asked) = mpsc::sync_channel::<()>(1);
        let thread = std::thread::Builder::new()
            .name("bag-sync".into())
            .spawn(move || {
                for () in asked {
                    let _ = file.sync_data();
                }
            })
            .ok()?;
        Some(Self { ask, thread })
    }

    fn ask(&self) {
        let _ = self.ask.try_send(());
    }

    /// Stop, after the sync under way if any (call it once the writer's
    /// final sync is done: that one has then left it nothing to wait for).
    pub(crate) fn stop(self) {
        drop(self.ask);
        let _ = self.thread.join();
    }
}

/// An append-only file that knows its length without asking the file system.
pub(crate) struct AppendedFile {
    file: File,
    len: u64,
    /// Bytes written when the last background sync was asked for.
    asked_at: u64,
    background: Option<BackgroundSync>,
}

impl AppendedFile {
    /// `file`, just created empty at `path`, for writing.
    pub(crate) fn new(file: File, path: &Path) -> Self {
        Self {
            file,
            len: 0,
            asked_at: 0,
            background: BackgroundSync::start(path),
        }
    }

    /// Bytes written.
    pub(crate) fn len(&self) -> u64 {
        self.len
    }

    /// The file, to sync it, and its background syncs, to stop after
    /// that ([`BackgroundSync::stop`]).
    pub(crate) fn into_file(self) -> (File, Option<BackgroundSync>) {
        (self.file, self.background)
    }
}

impl Write for AppendedFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.file.write(buf)?;
        self.len += n as u64;
        if self.len - self.asked_at >= BACKGROUND_SYNC_BYTES {
            self.asked_at = self.len;
            if let Some(b) = &self.background {
                b.ask();
            }
        }
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

/// Only the present position: the file is never rewritten in place.
impl Seek for AppendedFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        match pos {
            SeekFrom::Current(0) => Ok(self.len),
            SeekFrom::Start(p) if p == self.len => Ok(self.len),
            _ => Err(io::Error::new(
                io::ErrorKind::Unsupported,
                "the bag's MCAP file is written in one pass, without seeking",
            )),
        }
    }

    fn stream_position(&mut self) -> io::Result<u64> {
        Ok(self.len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_is_that_of_the_bytes_on_disk() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        let mut f = AppendedFile::new(File::create(&path).unwrap(), &path);
        let bytes: Vec<u8> = (0..(9_u32 << 20)).map(|i| (i * 7 + i / 3) as u8).collect();
        for piece in bytes.chunks(1 << 19) {
            f.write_all(piece).unwrap();
        }
        f.flush().unwrap();
        assert_eq!(f.stream_position().unwrap(), bytes.len() as u64);
        assert!(f.seek(SeekFrom::Start(0)).is_err());
        let len = f.len();
        let (file, background) = f.into_file();
        file.sync_all().unwrap();
        background.into_iter().for_each(BackgroundSync::stop);
        let on_disk = std::fs::read(&path).unwrap();
        assert_eq!(on_disk, bytes);
        assert_eq!(len, on_disk.len() as u64);
    }
}
