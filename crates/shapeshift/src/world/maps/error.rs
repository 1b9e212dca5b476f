//! Why a map could not be loaded: the file and the problem, with the line where there is one.

/// Why a map, its image, a MovingAI scenario file or a query on a map could not be used.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// A file could not be read.
    #[error("{file}: cannot read: {cause}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        cause: std::io::Error,
    },
    /// A file was read but is not valid; `line` is 1-based where the problem has one.
    #[error("{file}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        /// The file.
        file: String,
        /// The line, where the problem is on one.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
}

impl MapError {
    /// A problem with `file` as a whole.
    pub fn invalid(file: &str, message: impl Into<String>) -> MapError {
        MapError::Invalid { file: file.to_string(), line: None, message: message.into() }
    }
    /// A problem on line `line` of `file`.
    pub fn at(file: &str, line: usize, message: impl Into<String>) -> MapError {
        MapError::Invalid { file: file.to_string(), line: Some(line), message: message.into() }
    }
}

/// Reads a file of at most `limit` bytes, naming it in the error.
pub(crate) fn read_file(path: &std::path::Path, limit: u64) -> Result<Vec<u8>, MapError> {
    crate::validate::read_at_most(path, limit).map_err(|cause| MapError::Io { file: path.display().to_string(), cause })
}

/// Reads a text file of at most `limit` bytes.
pub(crate) fn read_text(path: &std::path::Path, limit: u64) -> Result<String, MapError> {
    let file = path.display().to_string();
    String::from_utf8(read_file(path, limit)?).map_err(|e| MapError::invalid(&file, format!("not UTF-8 text: {e}")))
}
