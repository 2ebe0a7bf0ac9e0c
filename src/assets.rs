//! Loading RON asset files (pitches, robot profiles, parameters) with clear errors.
//!
//! Syntax errors name `file:line:column`; values that parse but cannot be
//! used name the field.

use thiserror::Error;

/// What is wrong with an asset file.
#[derive(Debug, Error)]
pub enum AssetError {
    /// The file could not be read; the operating system's reason is the
    /// source.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Not valid RON for the asset.
    #[error("{path}:{line}:{column}: {reason}")]
    Parse {
        /// The file.
        path: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// What is wrong.
        reason: String,
    },
    /// Longer than a file of its kind may be (read no further).
    #[error("{}: longer than the {limit} bytes allowed; is it the right file?", path.display())]
    TooBig {
        /// The file.
        path: std::path::PathBuf,
        /// The limit, bytes.
        limit: u64,
    },
    /// A value that cannot be used.
    #[error("{path}: {field}: {reason}")]
    Invalid {
        /// The file.
        path: String,
        /// The field, dotted.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
}

/// Parse RON text; `origin` names it in errors.
pub fn parse_ron<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
) -> Result<T, AssetError> {
    ron::from_str(text).map_err(|e| {
        let hint = match &e.code {
            ron::Error::NoSuchEnumVariant {
                expected, found, ..
            }
            | ron::Error::NoSuchStructField {
                expected, found, ..
            } => crate::suggest::nearest(found, expected)
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default(),
            _ => String::new(),
        };
        AssetError::Parse {
            path: origin.to_string(),
            line: e.span.start.line,
            column: e.span.start.col,
            reason: format!("{}{hint}", e.code),
        }
    })
}

/// Read a file's text for parsing.
pub fn read(path: &std::path::Path) -> Result<String, AssetError> {
    std::fs::read_to_string(path).map_err(|source| AssetError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Read a file's text, refusing one longer than `limit` bytes without
/// reading past the limit (so `/dev/zero` cannot exhaust memory).
pub fn read_limited(path: &std::path::Path, limit: u64) -> Result<String, AssetError> {
    use std::io::Read as _;
    let io = |source| AssetError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(AssetError::TooBig {
            path: path.to_path_buf(),
            limit,
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        ))
    })
}
