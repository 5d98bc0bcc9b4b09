//! Reading a user's input file (a rig, a scenario, a campaign) with a
//! stated bound: only a regular file, and only up to
//! [`MAX_INPUT_FILE_BYTES`], so that `rig: /dev/zero`, a FIFO or a
//! mistyped multi-gigabyte path is refused at once, naming the limit,
//! instead of being read to the end of memory.

use std::fmt;
use std::io::Read;
use std::path::Path;

/// The largest input file read: 1 MiB. The shipped rig files are under
/// 5 kB and the scenarios under 2 kB; a YAML document of 1 MiB parses in
/// well under a second into a few MB, so the bound costs no real file and
/// caps the memory of a wrong one.
pub const MAX_INPUT_FILE_BYTES: u64 = 1 << 20;

/// Why an input file was not read (wrapped in the [`std::io::Error`] that
/// [`read_input_file`] returns, so every caller's `Read` error carries it).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum InputFileError {
    /// A folder, device, FIFO or socket.
    #[error("not a regular file ({kind}); rig, scenario and campaign files must be regular files")]
    NotRegular {
        /// What it is instead.
        kind: FileKind,
    },
    /// Larger than the limit.
    #[error("{size} bytes or more, over the limit of {limit} bytes (MAX_INPUT_FILE_BYTES) for an input file")]
    TooLarge {
        /// Its size as far as read (at least this much).
        size: u64,
        /// The limit.
        limit: u64,
    },
}

/// What a path that is not a regular file is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A folder.
    Directory,
    /// A character or block device (`/dev/zero`).
    Device,
    /// A FIFO or a socket.
    Stream,
    /// Anything else.
    Other,
}

impl fmt::Display for FileKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FileKind::Directory => "a folder",
            FileKind::Device => "a device",
            FileKind::Stream => "a FIFO or socket",
            FileKind::Other => "not a file",
        })
    }
}

#[cfg(unix)]
fn kind_of(t: std::fs::FileType) -> FileKind {
    use std::os::unix::fs::FileTypeExt;
    if t.is_dir() {
        FileKind::Directory
    } else if t.is_char_device() || t.is_block_device() {
        FileKind::Device
    } else if t.is_fifo() || t.is_socket() {
        FileKind::Stream
    } else {
        FileKind::Other
    }
}

#[cfg(not(unix))]
fn kind_of(t: std::fs::FileType) -> FileKind {
    if t.is_dir() {
        FileKind::Directory
    } else {
        FileKind::Other
    }
}

/// The text of `path` if it is a regular file (symbolic links followed)
/// of at most `limit` bytes, UTF-8. The type is checked before opening (a
/// FIFO would block the open) and the read stops at `limit + 1` bytes
/// whatever the file claims, so a file that grows meanwhile is bounded
/// too.
pub fn read_input_file_limited(path: &Path, limit: u64) -> std::io::Result<String> {
    let refuse = |e: InputFileError| std::io::Error::new(std::io::ErrorKind::InvalidInput, e);
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(refuse(InputFileError::NotRegular {
            kind: kind_of(meta.file_type()),
        }));
    }
    if meta.len() > limit {
        return Err(refuse(InputFileError::TooLarge {
            size: meta.len(),
            limit,
        }));
    }
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(limit.saturating_add(1))
        .read_to_string(&mut text)?;
    let read = text.len() as u64;
    if read > limit {
        return Err(refuse(InputFileError::TooLarge { size: read, limit }));
    }
    Ok(text)
}

/// [`read_input_file_limited`] with [`MAX_INPUT_FILE_BYTES`].
pub fn read_input_file(path: &Path) -> std::io::Result<String> {
    read_input_file_limited(path, MAX_INPUT_FILE_BYTES)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reason(e: &std::io::Error) -> InputFileError {
        e.get_ref()
            .and_then(|r| r.downcast_ref::<InputFileError>())
            .cloned()
            .unwrap_or_else(|| panic!("not an input-file refusal: {e}"))
    }

    #[test]
    fn a_regular_file_at_the_limit_is_read_and_one_byte_more_is_refused() {
        let dir = std::env::temp_dir().join(format!("input_file_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.yaml");
        std::fs::write(&path, "x".repeat(100)).unwrap();
        assert_eq!(read_input_file_limited(&path, 100).unwrap().len(), 100);
        let e = read_input_file_limited(&path, 99).unwrap_err();
        assert_eq!(
            reason(&e),
            InputFileError::TooLarge {
                size: 100,
                limit: 99
            }
        );
        assert!(e.to_string().contains("limit of 99 bytes"), "{e}");
        let e = read_input_file(&dir).unwrap_err();
        assert_eq!(
            reason(&e),
            InputFileError::NotRegular {
                kind: FileKind::Directory
            }
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_refused_before_any_read() {
        for dev in ["/dev/zero", "/dev/urandom"] {
            let e = read_input_file(Path::new(dev)).unwrap_err();
            assert_eq!(
                reason(&e),
                InputFileError::NotRegular {
                    kind: FileKind::Device
                },
                "{dev}"
            );
        }
    }
}
