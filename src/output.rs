//! Writing results to disk: images (PNG, or binary PPM, as the file name's extension says) and
//! the stats JSON, each as the path asks ([`Target`]):
//! - a regular file, or none yet, is written atomically: a temporary file beside it, then a
//!   rename, so that a failed or interrupted run leaves no half-written file behind;
//! - a symbolic link's target is written the same way, beside the target, and the link stays;
//! - a device, FIFO or socket is written in place (a rename would replace the device node with
//!   a regular file: `--stats-json /dev/full` run as root once did).
//!
//! Temporary files are named `.whitted-PID-RANDOM.tmp`, whatever the target's name (so any name
//! the file system allows can be written), and a later write into the same directory removes
//! those of processes that are gone: a run stopped by a signal leaves none for long.
//!
//! Errors keep their cause as their source and out of their own text: printed as a chain, each
//! link appears once.

use crate::image::Image;
use crate::record::{Record, KEYWORD};
use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
use image::{ExtendedColorType, ImageEncoder};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// Why an output file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file system refused.
    #[error("cannot write '{}'", path.display())]
    Io {
        /// The file we meant to write.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The image encoder failed.
    #[error("cannot encode '{}' as {format}", path.display())]
    Encode {
        /// The file we meant to write.
        path: PathBuf,
        /// The format it was being encoded in.
        format: ImageFormat,
        /// Why.
        source: image::ImageError,
    },
}

/// The image formats written, chosen by the file name's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// `.png`: 8-bit RGB PNG.
    Png,
    /// `.ppm`: binary (P6) 8-bit portable pixmap.
    Ppm,
}

/// The extensions [`ImageFormat::for_path`] knows, for messages.
pub const IMAGE_EXTENSIONS: &str = ".png, .ppm";

impl ImageFormat {
    /// The format `path`'s extension names (in any case), if it is one that is written.
    pub fn for_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(Self::Png),
            "ppm" => Some(Self::Ppm),
            _ => None,
        }
    }
}

impl std::fmt::Display for ImageFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Png => "PNG",
            Self::Ppm => "PPM",
        })
    }
}

/// Writes `image` to `path` in `format`, 8-bit RGB, atomically.
pub fn write_image(path: &Path, image: &Image, format: ImageFormat) -> Result<(), OutputError> {
    match format {
        ImageFormat::Png => write_png_with(path, image, None),
        ImageFormat::Ppm => write_atomic(path, |w| {
            let (pixels, width, height) = (&image.pixels, image.width, image.height);
            PnmEncoder::new(w)
                .with_subtype(PnmSubtype::Pixmap(SampleEncoding::Binary))
                .write_image(pixels, width, height, ExtendedColorType::Rgb8)
                .map_err(|source| OutputError::Encode {
                    path: path.to_owned(),
                    format,
                    source,
                })
        }),
    }
}

/// Writes `image` to `path` as an 8-bit RGB PNG, atomically, with `record` (what render it
/// is, [`crate::record`]) in a text chunk, ahead of the pixels so that a reader finds it
/// without decoding them.
pub fn write_recorded_png(path: &Path, image: &Image, record: &Record) -> Result<(), OutputError> {
    write_png_with(path, image, Some(record))
}

/// Writes `image` to `path` as an 8-bit RGB PNG, atomically.
pub fn write_png(path: &Path, image: &Image) -> Result<(), OutputError> {
    write_png_with(path, image, None)
}

/// The one PNG writer. Compressed with the png crate's fast mode (fdeflate, a DEFLATE tuned
/// for PNG): about a ninth of the default mode's encoding time on a 1000×1000 render, which
/// is a quarter of a 2×2 render's wall time, for files about 30% larger.
fn write_png_with(path: &Path, image: &Image, record: Option<&Record>) -> Result<(), OutputError> {
    let encode_err = |source: png::EncodingError| OutputError::Encode {
        path: path.to_owned(),
        format: ImageFormat::Png,
        source: image::ImageError::IoError(std::io::Error::other(source)),
    };
    write_atomic(path, |w| {
        let mut encoder = png::Encoder::new(w, image.width, image.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        if let Some(record) = record {
            encoder
                .add_text_chunk(KEYWORD.to_string(), record.to_text())
                .map_err(encode_err)?;
        }
        let mut writer = encoder.write_header().map_err(encode_err)?;
        writer.write_image_data(&image.pixels).map_err(encode_err)?;
        writer.finish().map_err(encode_err)
    })
}

/// Writes `bytes` to `path`, atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomic(path, |w| {
        w.write_all(bytes).map_err(|source| OutputError::Io {
            path: path.to_owned(),
            source,
        })
    })
}

/// What a write to a path goes to, as the path names it now.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// Replace this regular file (or create it) atomically: the path itself, or a symbolic
    /// link's final target.
    Replace(PathBuf),
    /// Write into this device, FIFO or socket as it is.
    InPlace(PathBuf),
}

impl Target {
    /// What writing to `path` means: see the module docs. A directory is refused, and so is an
    /// existing file that cannot be opened for writing.
    pub fn of(path: &Path) -> Result<Self, OutputError> {
        let io_err = |source| OutputError::Io {
            path: path.to_owned(),
            source,
        };
        let resolved = resolve_links(path).map_err(io_err)?;
        let meta = match std::fs::metadata(&resolved) {
            Ok(meta) => meta,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Ok(Self::Replace(resolved))
            }
            Err(e) => return Err(io_err(e)),
        };
        if meta.is_dir() {
            return Err(io_err(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "is a directory",
            )));
        }
        if !meta.is_file() {
            // Not opened to check: opening a FIFO for writing waits for its reader.
            return Ok(Self::InPlace(resolved));
        }
        // Opened without truncating: nothing is changed yet, but a file the user may not write
        // is refused before the render rather than after it.
        File::options()
            .write(true)
            .open(&resolved)
            .map_err(io_err)?;
        Ok(Self::Replace(resolved))
    }
}

/// `path` with every symbolic link along its final component followed, a relative link's
/// target taken from the link's own directory; a dangling link gives the path it points to. At
/// most 40 links, as Linux allows.
fn resolve_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut path = path.to_owned();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&path) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let target = std::fs::read_link(&path)?;
                path = match path.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            _ => return Ok(path),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// Checks, before a long render, that `path` can be written: for a file to be replaced, creates
/// and removes a temporary file where the final write will make its own (a device or FIFO is
/// only opened when written). The target itself is not touched.
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    if let Target::Replace(file) = Target::of(path)? {
        drop(temporary_file(path, &file)?);
    }
    Ok(())
}

/// A new hidden temporary file in the directory of `file`, the file to be replaced (the rename
/// that replaces it stays on one file system), removed when dropped unless persisted. Errors
/// name `path`, the path the user gave.
fn temporary_file(path: &Path, file: &Path) -> Result<NamedTempFile, OutputError> {
    let io_err = |source| OutputError::Io {
        path: path.to_owned(),
        source,
    };
    if file.file_name().is_none() {
        return Err(io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        )));
    }
    let dir = match file.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    remove_stale_temporaries(dir);
    // Opened here rather than by `tempfile`: the file gets `File::create`'s permissions (the
    // umask's, not tempfile's owner-only 0600), as the output file it becomes should, and an
    // error is the system's own, without tempfile's added path.
    tempfile::Builder::new()
        .prefix(&format!("{TEMP_PREFIX}{}-", std::process::id()))
        .suffix(TEMP_SUFFIX)
        .make_in(dir, |tmp| {
            File::options().write(true).create_new(true).open(tmp)
        })
        .map_err(io_err)
}

/// The start and end of every temporary file's name; the process's id and a random part lie
/// between.
const TEMP_PREFIX: &str = ".whitted-";
const TEMP_SUFFIX: &str = ".tmp";

/// Removes the temporary files in `dir` left by processes that no longer run (stopped by a
/// signal between creating and renaming one). Only where `/proc` tells which processes run;
/// a file that cannot be removed is left.
fn remove_stale_temporaries(dir: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix(TEMP_PREFIX))
            .filter(|n| n.ends_with(TEMP_SUFFIX))
            .and_then(|n| n.split_once('-'))
            .and_then(|(pid, _)| pid.parse::<u32>().ok())
        else {
            continue;
        };
        if !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Writes what `fill` writes to `path`, as [`Target::of`] says: atomically for a file to be
/// replaced (renamed over it only if every step succeeded; otherwise the temporary file is
/// removed), in place for a device or FIFO.
fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<&File>) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let io_err = |source| OutputError::Io {
        path: path.to_owned(),
        source,
    };
    match Target::of(path)? {
        Target::Replace(file) => {
            let tmp = temporary_file(path, &file)?;
            let mut w = BufWriter::new(tmp.as_file());
            fill(&mut w)?;
            let written = w.into_inner().map_err(|e| io_err(e.into_error()))?;
            written.sync_all().map_err(io_err)?;
            tmp.persist(&file).map_err(|e| io_err(e.error))?;
        }
        Target::InPlace(special) => {
            let out = File::options().write(true).open(special).map_err(io_err)?;
            let mut w = BufWriter::new(&out);
            fill(&mut w)?;
            w.flush().map_err(io_err)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trips_and_leaves_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("whitted-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("tiny.png");
        let image = Image {
            width: 2,
            height: 1,
            pixels: vec![255, 0, 0, 0, 128, 255],
        };
        write_png(&path, &image).unwrap();
        let back = image::open(&path).unwrap().to_rgb8();
        assert_eq!(back.as_raw(), &image.pixels);
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("tiny.png")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_write_leaves_neither_the_target_nor_a_temporary_file() {
        let dir = std::env::temp_dir().join(format!("whitted-output-fail-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("half.png");
        let err = write_atomic(&path, |w| {
            w.write_all(b"half an image").unwrap();
            Err(OutputError::Io {
                path: path.clone(),
                source: std::io::Error::other("stopped half-way"),
            })
        })
        .unwrap_err();
        assert_eq!(
            crate::error_chain::chain(&err),
            format!("cannot write '{}': stopped half-way", path.display())
        );
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn missing_directory_is_an_error_not_a_panic() {
        let err = write_bytes(Path::new("/nonexistent-dir/x.json"), b"{}").unwrap_err();
        assert!(err.to_string().contains("/nonexistent-dir/x.json"), "{err}");
    }
}
