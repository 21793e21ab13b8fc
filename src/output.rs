//! Writing results to disk: images (PNG, or binary PPM, as the file name's extension says) and
//! the stats JSON, always atomically (a temporary file beside the target, then a rename), so that
//! a failed or interrupted run leaves no half-written file behind.
//!
//! Errors keep their cause as their source and out of their own text: printed as a chain, each
//! link appears once.

use crate::image::Image;
use image::codecs::png::PngEncoder;
use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
use image::{ExtendedColorType, ImageEncoder};
use std::ffi::OsString;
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
    write_atomic(path, |w| {
        let (pixels, width, height) = (&image.pixels, image.width, image.height);
        let rgb = ExtendedColorType::Rgb8;
        match format {
            ImageFormat::Png => PngEncoder::new(w).write_image(pixels, width, height, rgb),
            ImageFormat::Ppm => PnmEncoder::new(w)
                .with_subtype(PnmSubtype::Pixmap(SampleEncoding::Binary))
                .write_image(pixels, width, height, rgb),
        }
        .map_err(|source| OutputError::Encode {
            path: path.to_owned(),
            format,
            source,
        })
    })
}

/// Writes `image` to `path` as an 8-bit RGB PNG, atomically.
pub fn write_png(path: &Path, image: &Image) -> Result<(), OutputError> {
    write_image(path, image, ImageFormat::Png)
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

/// Checks, before a long render, that `path` can be written: creates and removes a temporary
/// file where the final write will make its own. The target itself is not touched.
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    drop(temporary_file(path)?);
    if path.is_dir() {
        return Err(OutputError::Io {
            path: path.to_owned(),
            source: std::io::Error::new(std::io::ErrorKind::IsADirectory, "is a directory"),
        });
    }
    Ok(())
}

/// A new hidden temporary file in `path`'s directory (the rename that replaces `path` with it
/// stays on one file system), removed when dropped unless persisted.
fn temporary_file(path: &Path) -> Result<NamedTempFile, OutputError> {
    let io_err = |source| OutputError::Io {
        path: path.to_owned(),
        source,
    };
    let name = path.file_name().ok_or_else(|| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let mut prefix = OsString::from(".");
    prefix.push(name);
    prefix.push(".tmp-");
    // Opened here rather than by `tempfile`: the file gets `File::create`'s permissions (the
    // umask's, not tempfile's owner-only 0600), as the output file it becomes should, and an
    // error is the system's own, without tempfile's added path.
    tempfile::Builder::new()
        .prefix(&prefix)
        .make_in(dir, |tmp| {
            File::options().write(true).create_new(true).open(tmp)
        })
        .map_err(io_err)
}

/// Runs `fill` on a temporary file next to `path` and renames it over `path` only if every
/// step succeeded; otherwise the temporary file is removed.
fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<&File>) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let io_err = |source| OutputError::Io {
        path: path.to_owned(),
        source,
    };
    let tmp = temporary_file(path)?;
    let mut w = BufWriter::new(tmp.as_file());
    fill(&mut w)?;
    let file = w.into_inner().map_err(|e| io_err(e.into_error()))?;
    file.sync_all().map_err(io_err)?;
    tmp.persist(path).map_err(|e| io_err(e.error))?;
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
