//! Reading a spec file: the one way every spec (campaign and mission) is read from disk.
//!
//! A spec is a small regular UTF-8 file. Anything else is refused before it can block or
//! exhaust memory: a FIFO (opening one waits for a writer), a directory, a device such as
//! `/dev/zero` (endless), a file over [`MAX_SPEC_BYTES`] (at most that many bytes plus one
//! are ever read), and bytes that are not UTF-8 (with the line, column and byte offset of
//! the first bad byte).

use std::fs::{File, FileType, OpenOptions};
use std::io::Read;
use std::path::Path;

use super::document::SpecError;
use super::limits::MAX_SPEC_BYTES;

/// Reads the spec file at `path` as text; see the module documentation for what is refused.
/// Errors name the path (no field); a non-UTF-8 file's error also has the line and column.
pub fn read_spec_file(path: &Path) -> Result<String, SpecError> {
    let fail = |message: String| SpecError {
        path: path.to_path_buf(),
        line: None,
        column: None,
        field: None,
        message,
    };
    let cannot = |e: std::io::Error| fail(format!("cannot read the spec file: {e}"));

    // The type first, from the path (following symlinks), so that a FIFO is never opened.
    let meta = std::fs::metadata(path).map_err(cannot)?;
    check_type(meta.file_type(), meta.len()).map_err(fail)?;

    let file = open_nonblocking(path).map_err(cannot)?;
    // Again on what was opened: the path may have been replaced in between.
    let meta = file.metadata().map_err(cannot)?;
    check_type(meta.file_type(), meta.len()).map_err(fail)?;

    let mut bytes = Vec::with_capacity(meta.len().min(MAX_SPEC_BYTES) as usize + 1);
    file.take(MAX_SPEC_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > MAX_SPEC_BYTES {
        return Err(fail(too_large(None)));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        // The valid prefix is text: place the bad byte by line and column in it.
        let before = std::str::from_utf8(&bytes[..at]).unwrap_or("");
        let (line, column) = line_column(before, before.len());
        SpecError {
            line: Some(line),
            column: Some(column),
            ..fail(format!(
                "the spec file is not UTF-8 text: byte {at} (0x{:02X}) starts an invalid \
                 sequence; a spec is a UTF-8 TOML file",
                bytes[at]
            ))
        }
    })
}

/// Reads a data file a spec names (e.g. a Horizons table) with the guards of a spec file: a
/// regular file (a FIFO is never opened, `/dev/zero` never read), at most `max_bytes`, UTF-8.
pub fn read_data_file(path: &Path, max_bytes: u64) -> Result<String, String> {
    let check = |t: FileType, len: u64| -> Result<(), String> {
        if !t.is_file() {
            return Err(format!("not a regular file ({})", describe_type(t)));
        }
        if len > max_bytes {
            return Err(format!("{len} bytes is more than the {max_bytes} allowed"));
        }
        Ok(())
    };
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    check(meta.file_type(), meta.len())?;
    let file = open_nonblocking(path).map_err(|e| e.to_string())?;
    let meta = file.metadata().map_err(|e| e.to_string())?;
    check(meta.file_type(), meta.len())?;
    let mut bytes = Vec::new();
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > max_bytes {
        return Err(format!("more than the {max_bytes} bytes allowed"));
    }
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "not UTF-8 text: byte {} starts an invalid sequence",
            e.utf8_error().valid_up_to()
        )
    })
}

fn too_large(len: Option<u64>) -> String {
    let size = len.map_or_else(|| "more than that".to_string(), |n| format!("{n} bytes"));
    format!(
        "the spec file is too large: a spec may have at most {MAX_SPEC_BYTES} bytes (1 MiB), \
         this one has {size}"
    )
}

/// Refuses what is not a regular file of at most [`MAX_SPEC_BYTES`].
fn check_type(t: FileType, len: u64) -> Result<(), String> {
    if t.is_file() {
        return if len > MAX_SPEC_BYTES {
            Err(too_large(Some(len)))
        } else {
            Ok(())
        };
    }
    Err(format!(
        "not a regular file ({}); a spec is a regular TOML file",
        describe_type(t)
    ))
}

#[cfg(unix)]
fn describe_type(t: FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a named pipe (FIFO)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}

#[cfg(not(unix))]
fn describe_type(t: FileType) -> &'static str {
    if t.is_dir() {
        "a directory"
    } else {
        "not a file"
    }
}

/// Opens for reading without blocking on a FIFO (should one be swapped in after the check).
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    options.open(path)
}

/// 1-based line and column (in characters) of byte `offset` of `text` (rounded down to a
/// character boundary): where every spec error points.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (
        before.matches('\n').count() + 1,
        before[line_start..].chars().count() + 1,
    )
}
