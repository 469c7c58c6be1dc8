//! The one error type of the offline tools, with context. Bad input maps to exit code 2,
//! everything else to 1; the message is one line, `context: ...: problem` (the CLI prints it as
//! `mtc: error: FILE: field: problem`).
//!
//! ```
//! use mtc_tools::error::{Context, Error};
//! let r: Result<u32, String> = Err("gaits[3].step_time: -1 (must be > 0)".into());
//! let e: Error = r.bad_in("trajectories/x.json").unwrap_err();
//! assert_eq!(e.to_string(), "trajectories/x.json: gaits[3].step_time: -1 (must be > 0)");
//! assert_eq!(e.exit_code(), 2);
//! assert_eq!(e.context("while importing").to_string(), "while importing: trajectories/x.json: gaits[3].step_time: -1 (must be > 0)");
//! ```
use std::fmt;

/// An error of an offline command, printed as one line.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// The input is wrong (file or field named in the message): exit code 2.
    BadInput(String),
    /// Something else failed (I/O, a child process): exit code 1.
    Failed(String),
}

impl Error {
    /// Bad input, message naming the file or field and the problem.
    pub fn bad(msg: impl Into<String>) -> Self {
        Error::BadInput(msg.into())
    }
    /// Any other failure.
    pub fn failed(msg: impl Into<String>) -> Self {
        Error::Failed(msg.into())
    }
    /// The same error with `ctx` in front of its message (`ctx: message`), kind unchanged.
    pub fn context(self, ctx: impl fmt::Display) -> Self {
        match self {
            Error::BadInput(m) => Error::BadInput(format!("{ctx}: {m}")),
            Error::Failed(m) => Error::Failed(format!("{ctx}: {m}")),
        }
    }
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::BadInput(_) => 2,
            Error::Failed(_) => 1,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::BadInput(m) | Error::Failed(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Error {}

/// Result of an offline command.
pub type Result<T> = std::result::Result<T, Error>;

/// Context on results whose error is a message (`String`, `serde_json::Error`, `io::Error`, ...)
/// or already an [`Error`]: the one way the tools turn a failure into an [`Error`] naming where.
pub trait Context<T> {
    /// Bad input in `ctx` (a file, a flag): exit 2, message `ctx: error`.
    fn bad_in(self, ctx: impl fmt::Display) -> Result<T>;
    /// A failure (I/O, a child process) in `ctx`: exit 1, message `ctx: error`.
    fn failed_in(self, ctx: impl fmt::Display) -> Result<T>;
}

impl<T, E: fmt::Display> Context<T> for std::result::Result<T, E> {
    fn bad_in(self, ctx: impl fmt::Display) -> Result<T> {
        self.map_err(|e| Error::BadInput(format!("{ctx}: {e}")))
    }
    fn failed_in(self, ctx: impl fmt::Display) -> Result<T> {
        self.map_err(|e| Error::Failed(format!("{ctx}: {e}")))
    }
}
