//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong in `ffdkit-geom`. Variants name the file and, where known, the
/// offending line, byte offset or element index, so the CLI can print them as one line.
#[derive(Debug, thiserror::Error)]
pub enum GeomError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file's contents do not follow its format.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong and where (line or byte offset).
        message: String,
    },
    /// The file's extension or a feature it uses is not supported.
    #[error("{}: {message}", path.display())]
    Unsupported {
        /// The file concerned.
        path: PathBuf,
        /// What is not supported, and what is.
        message: String,
    },
    /// A coordinate is NaN or infinite.
    #[error("{what}: coordinate {index} is not finite ({value})")]
    NonFinite {
        /// Where the coordinate comes from (usually a file path).
        what: String,
        /// Index of the offending point or vertex.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A coordinate is finite but beyond ±[`MAX_COORDINATE`](crate::cloud::MAX_COORDINATE).
    #[error(
        "{what}: point {index} has a coordinate {value:e}, beyond ±{:e}; rescale or shift the data",
        crate::cloud::MAX_COORDINATE
    )]
    OutOfRange {
        /// Where the coordinate comes from (usually a file path).
        what: String,
        /// Index of the offending point or vertex.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The data holds no points (or too few for the operation).
    #[error("{what}: {message}")]
    Degenerate {
        /// Where the data comes from (usually a file path or an operation).
        what: String,
        /// What is degenerate and what is needed.
        message: String,
    },
}

impl GeomError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        GeomError::Io {
            path: path.into(),
            source,
        }
    }

    /// A format error in `path`.
    pub fn parse(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        GeomError::Parse {
            path: path.into(),
            message: message.into(),
        }
    }
}
