//! The program's own stdout (help, `--print-config`, status lines, results)
//! written without panicking: `println!` panics when stdout is a closed pipe
//! (`| head`) or a full device (`>/dev/full`), and Rust ignores SIGPIPE.
//!
//! A closed pipe is the reader saying it has had enough: the program ends
//! quietly with [`CLOSED_EXIT_STATUS`] (what a shell reports for a program
//! that SIGPIPE ended, so `set -o pipefail` scripts still see it). Any other
//! write error is an error: a message and a non-zero status.

use std::fmt;
use std::io::{self, Write};

/// Exit status after stdout was closed by its reader: 128 + SIGPIPE.
pub const CLOSED_EXIT_STATUS: u8 = 141;

/// Why stdout could not be written.
#[derive(Debug, thiserror::Error)]
pub enum StdoutError {
    /// The reading end is closed (EPIPE).
    #[error("stdout closed by its reader (broken pipe)")]
    Closed,
    /// Anything else (ENOSPC on a full device, EIO, ...).
    #[error("cannot write to stdout: {0}")]
    Failed(#[source] io::Error),
}

impl StdoutError {
    /// The process exit status this failure ends the program with.
    pub fn exit_status(&self) -> u8 {
        match self {
            StdoutError::Closed => CLOSED_EXIT_STATUS,
            StdoutError::Failed(_) => 1,
        }
    }
}

impl From<io::Error> for StdoutError {
    fn from(e: io::Error) -> Self {
        if e.kind() == io::ErrorKind::BrokenPipe {
            StdoutError::Closed
        } else {
            StdoutError::Failed(e)
        }
    }
}

/// Write to stdout and flush (so that a full device is seen here, not at
/// exit where nobody can report it).
pub fn print(args: fmt::Arguments<'_>) -> Result<(), StdoutError> {
    let mut out = io::stdout().lock();
    out.write_fmt(args)?;
    out.flush()?;
    Ok(())
}

/// [`print!`], ending the process at once, quietly, when the reader closed
/// stdout. For programs with nothing left to flush or shut down at that
/// point (a tool printing its results); a running node stops instead.
pub fn print_or_exit(args: fmt::Arguments<'_>) -> Result<(), StdoutError> {
    match print(args) {
        Err(StdoutError::Closed) => std::process::exit(CLOSED_EXIT_STATUS.into()),
        other => other,
    }
}

/// Write a line to stderr; a stderr that cannot be written is ignored
/// (there is nowhere left to report it, and it must not end the program).
pub fn eprint_line(args: fmt::Arguments<'_>) {
    let mut err = io::stderr().lock();
    let _ = err.write_fmt(args).and_then(|()| err.write_all(b"\n"));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn broken_pipe_is_a_closed_reader_and_anything_else_a_failure() {
        let closed = StdoutError::from(io::Error::from(io::ErrorKind::BrokenPipe));
        assert!(matches!(closed, StdoutError::Closed));
        assert_eq!(closed.exit_status(), 141);
        let full = StdoutError::from(io::Error::from_raw_os_error(28)); // ENOSPC
        assert!(matches!(full, StdoutError::Failed(_)));
        assert_eq!(full.exit_status(), 1);
        assert!(
            full.to_string().starts_with("cannot write to stdout: "),
            "{full}"
        );
    }
}
