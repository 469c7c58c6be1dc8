//! Errors of the offline tools. Bad input maps to exit code 2, everything else to 1.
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
