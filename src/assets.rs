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
    /// Not a regular file (a directory, FIFO, device or socket): never
    /// read, so a FIFO cannot hang a run nor a device fill memory.
    #[error("{}: {what}; give a regular file", path.display())]
    NotAFile {
        /// The path.
        path: std::path::PathBuf,
        /// What it is instead ("is a directory", "is not a regular file (a FIFO)").
        what: &'static str,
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

/// The most an asset file (pitch, world, sim, robot profile, scene) may
/// hold, bytes: the largest shipped is under 10 KB.
pub const MAX_ASSET_BYTES: u64 = 1 << 20;

/// Read an asset file's text for parsing, refusing one over
/// [`MAX_ASSET_BYTES`] or one that is not a regular file.
pub fn read(path: &std::path::Path) -> Result<String, AssetError> {
    read_limited(path, MAX_ASSET_BYTES)
}

/// Whether `path` names a regular file (after symlinks); the error says
/// what it is instead, or why it cannot be looked at.
pub fn regular_file(path: &std::path::Path) -> Result<(), AssetError> {
    use std::os::unix::fs::FileTypeExt as _;
    let meta = std::fs::metadata(path).map_err(|source| AssetError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let t = meta.file_type();
    let what = if t.is_file() {
        return Ok(());
    } else if t.is_dir() {
        "is a directory"
    } else if t.is_fifo() {
        "is not a regular file (a FIFO)"
    } else if t.is_char_device() || t.is_block_device() {
        "is not a regular file (a device)"
    } else if t.is_socket() {
        "is not a regular file (a socket)"
    } else {
        "is not a regular file"
    };
    Err(AssetError::NotAFile {
        path: path.to_path_buf(),
        what,
    })
}

/// Read a file's text, refusing one longer than `limit` bytes without
/// reading past the limit (so `/dev/zero` cannot exhaust memory), and
/// anything but a regular file (so a FIFO cannot hang the read). A UTF-8
/// byte-order mark is dropped and lone CR line ends read as LF, so an
/// editor's choice of either does not change what the file means.
pub fn read_limited(path: &std::path::Path, limit: u64) -> Result<String, AssetError> {
    use std::io::Read as _;
    let io = |source| AssetError::Io {
        path: path.to_path_buf(),
        source,
    };
    regular_file(path)?;
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(AssetError::TooBig {
            path: path.to_path_buf(),
            limit,
        });
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        ))
    })?;
    Ok(normalise(text))
}

/// `text` without a leading byte-order mark, lone CRs read as line ends.
pub fn normalise(text: String) -> String {
    let text = match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    };
    if !text.contains('\r') {
        return text;
    }
    text.replace("\r\n", "\n").replace('\r', "\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bom_and_lone_crs_do_not_change_the_text() {
        assert_eq!(normalise("\u{feff}(a: 1)".into()), "(a: 1)");
        assert_eq!(normalise("(\ra: 1,\r\nb: 2)\r".into()), "(\na: 1,\nb: 2)\n");
    }

    #[test]
    fn only_regular_files_are_read_and_each_other_kind_is_named() {
        let dir = std::env::temp_dir();
        let err = read(&dir).unwrap_err().to_string();
        assert!(
            err.ends_with("is a directory; give a regular file"),
            "{err}"
        );
        let err = read(std::path::Path::new("/dev/zero"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("is not a regular file (a device)"), "{err}");
        let fifo = dir.join(format!("crab-fifo-{}", std::process::id()));
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .expect("mkfifo");
        assert!(made.success());
        let err = read(&fifo).unwrap_err().to_string();
        std::fs::remove_file(&fifo).expect("remove the fifo");
        assert!(err.contains("is not a regular file (a FIFO)"), "{err}");
    }

    #[test]
    fn a_file_over_the_limit_is_refused_unread() {
        let path = std::env::temp_dir().join(format!("crab-big-{}", std::process::id()));
        std::fs::write(&path, "x".repeat(101)).expect("write");
        let err = read_limited(&path, 100).unwrap_err();
        std::fs::remove_file(&path).expect("remove");
        assert!(
            matches!(err, AssetError::TooBig { limit: 100, .. }),
            "{err}"
        );
    }
}
