//! Reading the files a scene is made of (the scene file, standard input, OBJ meshes, image
//! textures) with a bound: a regular file or standard input, no larger than [`max_input_bytes`]. A device, a
//! FIFO or a socket named as a scene or mesh is refused without being opened, so that
//! `/dev/zero` cannot fill memory and a FIFO cannot hold a reload for ever.

use std::io::Read;
use std::path::Path;

/// The largest input read when `WHITTED_MAX_INPUT_MIB` does not say: 256 MiB, far above a
/// scene of 10⁵ objects (a few MiB) or an OBJ file of 10⁶ triangles (tens of MiB).
pub const DEFAULT_MAX_INPUT_MIB: u64 = 256;

/// The environment variable that sets the bound, in MiB.
pub const MAX_INPUT_VAR: &str = "WHITTED_MAX_INPUT_MIB";

/// The largest input read, in bytes: `WHITTED_MAX_INPUT_MIB` MiB if it is set to a whole number,
/// else [`DEFAULT_MAX_INPUT_MIB`].
pub fn max_input_bytes() -> u64 {
    std::env::var(MAX_INPUT_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<u64>().ok())
        .unwrap_or(DEFAULT_MAX_INPUT_MIB)
        .saturating_mul(1 << 20)
}

/// The text of the regular file at `path` (links followed), if it is no larger than `limit`.
pub fn read_file(path: &Path, limit: u64) -> std::io::Result<String> {
    read_bounded(open_regular(path, limit)?, limit)
}

/// The bytes of the regular file at `path` (links followed), if it is no larger than `limit`:
/// [`read_file`] for binary files (image textures).
pub fn read_bytes(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    // The length was checked, but the file may grow between the check and the read.
    open_regular(path, limit)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(limit));
    }
    Ok(bytes)
}

/// The file at `path` opened for reading, if it is a regular file (or a directory, whose read
/// then fails) no larger than `limit`; a device, FIFO or socket is refused unopened.
fn open_regular(path: &Path, limit: u64) -> std::io::Result<std::fs::File> {
    let meta = std::fs::metadata(path)?;
    // A directory opens, and then its read fails with the system's own words.
    if !meta.is_file() && !meta.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file (a device, FIFO or socket)",
        ));
    }
    if meta.len() > limit {
        return Err(too_large(limit));
    }
    std::fs::File::open(path)
}

/// All of `reader` as text, if it is no longer than `limit` bytes: the rest is never read. A
/// UTF-8 byte order mark, which some editors write first, is dropped: it is no part of the text,
/// and a parser would stop at it on line 1.
pub fn read_bounded(reader: impl Read, limit: u64) -> std::io::Result<String> {
    let mut text = String::new();
    reader
        .take(limit.saturating_add(1))
        .read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        return Err(too_large(limit));
    }
    match text.strip_prefix('\u{feff}') {
        Some(rest) => Ok(rest.to_owned()),
        None => Ok(text),
    }
}

fn too_large(limit: u64) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::FileTooLarge,
        format!(
            "larger than {} MiB (set {MAX_INPUT_VAR} to read more)",
            limit.div_ceil(1 << 20)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_and_directories_are_refused_unread_and_large_inputs_stop_at_the_bound() {
        let err = read_file(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(err.to_string().contains("not a regular file"), "{err}");
        let err = read_file(Path::new("/"), 1 << 20).unwrap_err();
        assert_eq!(err.kind(), std::io::ErrorKind::IsADirectory, "{err}");
        // An endless stream is read only to the bound.
        let err = read_bounded(std::io::repeat(b'a'), 1 << 20).unwrap_err();
        assert!(err.to_string().contains("larger than 1 MiB"), "{err}");
        assert_eq!(
            read_bounded(&b"(objects: [])"[..], 13).unwrap(),
            "(objects: [])"
        );
        assert!(read_bounded(&b"(objects: [])"[..], 12).is_err());
        let bom = "\u{feff}(objects: [])";
        assert_eq!(read_bounded(bom.as_bytes(), 100).unwrap(), "(objects: [])");
        // Binary files are refused the same way.
        let err = read_bytes(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(err.to_string().contains("not a regular file"), "{err}");
    }
}
