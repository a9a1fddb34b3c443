//! Errors of the generator: every one names the file and, where it can, the line.

use std::fmt;
use std::path::PathBuf;

/// A value together with the place in a gait file it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Located<T> {
    /// The value.
    pub value: T,
    /// File it was read from.
    pub file: PathBuf,
    /// 1-based line.
    pub line: usize,
}

/// What can go wrong while generating code for a gait.
#[derive(Debug, thiserror::Error)]
pub enum CodegenError {
    /// A file could not be read or written.
    #[error("{}: {message}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// What the OS said.
        message: String,
    },
    /// A gait file is malformed or inconsistent.
    #[error("{}{}: {message}", file.display(), LineSuffix(*line))]
    Gait {
        /// The gait file.
        file: PathBuf,
        /// 1-based line, where known.
        line: Option<usize>,
        /// What is wrong and what was expected.
        message: String,
    },
}

struct LineSuffix(Option<usize>);

impl fmt::Display for LineSuffix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(l) => write!(f, ":{l}"),
            None => Ok(()),
        }
    }
}

impl CodegenError {
    /// An error at a located item.
    pub fn at<T>(loc: &Located<T>, message: impl Into<String>) -> Self {
        CodegenError::Gait { file: loc.file.clone(), line: Some(loc.line), message: message.into() }
    }
}
