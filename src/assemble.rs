//! Assembly: the tiles of one render (PNGs of regions, [`crate::region`]) put together into
//! the whole image, after checking that they are of one render (their [`Record`]s agree in
//! everything but the region) and cover the image exactly once. The whole image is written as
//! a render of the whole image would write it, so the two are the same file, byte for byte.

use crate::image::Image;
use crate::output::{self, ImageFormat, OutputError};
use crate::record::{Record, RecordError, KEYWORD};
use crate::region::Region;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

/// Why tiles could not be assembled: each says which tile, and what about it, in one line.
#[derive(Debug, thiserror::Error)]
pub enum AssembleError {
    /// No tiles were given.
    #[error("no tiles to assemble")]
    NoTiles,
    /// A tile could not be opened or read.
    #[error("cannot read tile '{}'", path.display())]
    Read {
        /// The tile.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A tile is not a PNG this program can read, or is cut short.
    #[error("tile '{}' is not a whole PNG: {why}", path.display())]
    Decode {
        /// The tile.
        path: PathBuf,
        /// The decoder's words.
        why: String,
    },
    /// A PNG that no render of whitted wrote (or one written before tiles recorded their
    /// render).
    #[error("'{}' is not a whitted tile: it has no {KEYWORD} text chunk", path.display())]
    NoRecord {
        /// The file.
        path: PathBuf,
    },
    /// A tile's record cannot be read.
    #[error("tile '{}': its {KEYWORD} record is damaged", path.display())]
    BadRecord {
        /// The tile.
        path: PathBuf,
        /// What is wrong with it.
        source: RecordError,
    },
    /// A tile's pixels are not the size its record says.
    #[error(
        "tile '{}' is {}x{} pixels but records the region {region} ({}x{})",
        path.display(), size.0, size.1, region.width(), region.height()
    )]
    Size {
        /// The tile.
        path: PathBuf,
        /// Its pixel size.
        size: (u32, u32),
        /// The region its record names.
        region: Region,
    },
    /// A tile of another render: another scene, size, N or setting.
    #[error("tile '{}' is of another render than '{}': {difference}", path.display(), first.display())]
    Foreign {
        /// The tile.
        path: PathBuf,
        /// The first tile, whose render the others must be of.
        first: PathBuf,
        /// The first setting that differs, as `name this vs that`.
        difference: String,
    },
    /// One tile named twice.
    #[error("tile '{}' is given twice", path.display())]
    Twice {
        /// The tile.
        path: PathBuf,
    },
    /// Two tiles share pixels.
    #[error("tiles '{}' ({a_region}) and '{}' ({b_region}) overlap", a.display(), b.display())]
    Overlap {
        /// One tile.
        a: PathBuf,
        /// Its region.
        a_region: Region,
        /// The other.
        b: PathBuf,
        /// Its region.
        b_region: Region,
    },
    /// Pixels that no tile covers.
    #[error(
        "the tiles leave {missing} of the {width}x{height} image's pixels uncovered, \
         the first at row {row}, columns {}..{}", columns.0, columns.1
    )]
    Gap {
        /// How many pixels no tile covers.
        missing: u64,
        /// The image's width.
        width: u32,
        /// The image's height.
        height: u32,
        /// The first row with a gap.
        row: u32,
        /// The first gap's columns in it, half-open.
        columns: (u32, u32),
    },
    /// The whole image could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl AssembleError {
    /// The process exit status: 2 for tiles that cannot be assembled, 1 for a failed write.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Output(_) => 1,
            _ => 2,
        }
    }
}

/// One tile, read: its record and its pixels.
pub struct Tile {
    /// The file it was read from.
    pub path: PathBuf,
    /// The render it records.
    pub record: Record,
    /// Its pixels: the record's region.
    pub image: Image,
}

/// Reads just the record of the PNG at `path`, without decoding its pixels: `None` if it has
/// none.
pub fn read_record(path: &Path) -> Result<Option<Record>, AssembleError> {
    let reader = open(path)?;
    record_of(path, &reader)
}

/// The PNG at `path`, its header read.
fn open(path: &Path) -> Result<png::Reader<BufReader<File>>, AssembleError> {
    let file = File::open(path).map_err(|source| AssembleError::Read {
        path: path.to_owned(),
        source,
    })?;
    png::Decoder::new(BufReader::new(file))
        .read_info()
        .map_err(|e| decode_err(path, e))
}

fn decode_err(path: &Path, e: png::DecodingError) -> AssembleError {
    match e {
        // A file that ends early: what a job killed while writing would leave, were outputs
        // not written atomically.
        png::DecodingError::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            AssembleError::Decode {
                path: path.to_owned(),
                why: "it ends early".to_string(),
            }
        }
        png::DecodingError::IoError(source) => AssembleError::Read {
            path: path.to_owned(),
            source,
        },
        other => AssembleError::Decode {
            path: path.to_owned(),
            why: other.to_string(),
        },
    }
}

fn record_of<R: std::io::BufRead + std::io::Seek>(
    path: &Path,
    reader: &png::Reader<R>,
) -> Result<Option<Record>, AssembleError> {
    let Some(chunk) = reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .find(|chunk| chunk.keyword == KEYWORD)
    else {
        return Ok(None);
    };
    Record::parse(&chunk.text)
        .map(Some)
        .map_err(|source| AssembleError::BadRecord {
            path: path.to_owned(),
            source,
        })
}

/// Reads the tile at `path`: its record, then (if its size is the record's region's, so that
/// no damaged header makes it allocate more) its pixels, 8-bit RGB.
pub fn read_tile(path: &Path) -> Result<Tile, AssembleError> {
    let mut reader = open(path)?;
    let record = record_of(path, &reader)?.ok_or_else(|| AssembleError::NoRecord {
        path: path.to_owned(),
    })?;
    let info = reader.info();
    let size = (info.width, info.height);
    if size != record.region.size() {
        return Err(AssembleError::Size {
            path: path.to_owned(),
            size,
            region: record.region,
        });
    }
    if (info.color_type, info.bit_depth) != (png::ColorType::Rgb, png::BitDepth::Eight) {
        return Err(AssembleError::Decode {
            path: path.to_owned(),
            why: format!(
                "{:?} {:?} pixels, not 8-bit RGB",
                info.color_type, info.bit_depth
            ),
        });
    }
    let mut pixels = vec![0u8; record.region.pixels() as usize * 3];
    reader
        .next_frame(&mut pixels)
        .map_err(|e| decode_err(path, e))?;
    Ok(Tile {
        path: path.to_owned(),
        image: Image {
            width: size.0,
            height: size.1,
            pixels,
        },
        record,
    })
}

/// Checks that `tiles` are of one render and cover its image exactly once, and puts them
/// together: the whole image and the record a render of the whole would carry.
pub fn assemble(tiles: &[Tile]) -> Result<(Image, Record), AssembleError> {
    let first = tiles.first().ok_or(AssembleError::NoTiles)?;
    for tile in &tiles[1..] {
        if let Some(difference) = first.record.difference(&tile.record) {
            return Err(AssembleError::Foreign {
                path: tile.path.clone(),
                first: first.path.clone(),
                difference,
            });
        }
    }
    for (i, a) in tiles.iter().enumerate() {
        for b in &tiles[i + 1..] {
            if a.path == b.path {
                return Err(AssembleError::Twice {
                    path: a.path.clone(),
                });
            }
            if a.record.region.overlaps(&b.record.region) {
                return Err(AssembleError::Overlap {
                    a: a.path.clone(),
                    a_region: a.record.region,
                    b: b.path.clone(),
                    b_region: b.record.region,
                });
            }
        }
    }
    let (width, height) = first.record.size;
    let whole = width as u64 * height as u64;
    let covered: u64 = tiles.iter().map(|t| t.record.region.pixels()).sum();
    // Without overlaps, the tiles cover the image once exactly when their areas add up to it.
    if covered < whole {
        let regions: Vec<Region> = tiles.iter().map(|t| t.record.region).collect();
        let (row, columns) = first_gap(&regions, (width, height));
        return Err(AssembleError::Gap {
            missing: whole - covered,
            width,
            height,
            row,
            columns,
        });
    }
    let mut image = Image {
        width,
        height,
        pixels: vec![0; whole as usize * 3],
    };
    let stride = width as usize * 3;
    for tile in tiles {
        let r = tile.record.region;
        let row_bytes = r.width() as usize * 3;
        for (dy, src) in tile.image.pixels.chunks_exact(row_bytes).enumerate() {
            let at = (r.y0 as usize + dy) * stride + r.x0 as usize * 3;
            image.pixels[at..at + row_bytes].copy_from_slice(src);
        }
    }
    Ok((
        image,
        first.record.with_region(Region::whole((width, height))),
    ))
}

/// The first row with pixels that none of `regions` (which do not overlap) covers, and the
/// first such run of columns in it.
fn first_gap(regions: &[Region], (width, height): (u32, u32)) -> (u32, (u32, u32)) {
    for y in 0..height {
        let mut spans: Vec<(u32, u32)> = regions
            .iter()
            .filter(|r| r.y0 <= y && y < r.y1)
            .map(|r| (r.x0, r.x1))
            .collect();
        spans.sort_unstable();
        let mut x = 0;
        for (x0, x1) in spans.into_iter().chain([(width, width)]) {
            if x0 > x {
                return (y, (x, x0));
            }
            x = x.max(x1);
        }
    }
    (height, (0, 0))
}

/// Reads the tiles at `paths`, assembles them, and writes the whole image to `output` (a PNG,
/// with the whole render's record, or a PPM, as its extension says) atomically: nothing is
/// written unless every check passed.
pub fn assemble_files(paths: &[PathBuf], output: &Path) -> Result<Record, AssembleError> {
    let tiles = paths
        .iter()
        .map(|p| read_tile(p))
        .collect::<Result<Vec<_>, _>>()?;
    let (image, record) = assemble(&tiles)?;
    match ImageFormat::for_path(output) {
        Some(ImageFormat::Ppm) => output::write_image(output, &image, ImageFormat::Ppm)?,
        _ => output::write_recorded_png(output, &image, &record)?,
    }
    Ok(record)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::RenderSettings;

    fn tile(name: &str, region: Region, settings: &RenderSettings) -> Tile {
        let record = Record::new(settings, region, None, None, 42);
        let (w, h) = region.size();
        // Each pixel holds its image position, so a misplaced tile shows.
        let pixels = (0..h)
            .flat_map(|y| {
                (0..w).flat_map(move |x| [(region.x0 + x) as u8, (region.y0 + y) as u8, 7])
            })
            .collect();
        Tile {
            path: PathBuf::from(name),
            record,
            image: Image {
                width: w,
                height: h,
                pixels,
            },
        }
    }

    fn settings() -> RenderSettings {
        RenderSettings {
            width: 10,
            height: 6,
            ..RenderSettings::default()
        }
    }

    fn r(text: &str) -> Region {
        Region::parse_pixels(text, (10, 6)).unwrap()
    }

    #[test]
    fn tiles_go_where_their_records_say() {
        let s = settings();
        let tiles = [
            tile("b", r("4,10,0,6"), &s),
            tile("a", r("0,4,0,3"), &s),
            tile("c", r("0,4,3,6"), &s),
        ];
        let (image, record) = assemble(&tiles).unwrap();
        assert_eq!(record.region, Region::whole((10, 6)));
        for y in 0..6 {
            for x in 0..10 {
                let k = (y * 10 + x) * 3;
                assert_eq!(&image.pixels[k..k + 3], &[x as u8, y as u8, 7]);
            }
        }
    }

    #[test]
    fn gaps_overlaps_and_foreign_tiles_are_refused_with_their_names() {
        let s = settings();
        let gap = assemble(&[tile("a", r("0,4,0,6"), &s), tile("b", r("5,10,0,6"), &s)]);
        assert_eq!(
            gap.unwrap_err().to_string(),
            "the tiles leave 6 of the 10x6 image's pixels uncovered, the first at row 0, \
             columns 4..5"
        );
        let overlap = assemble(&[tile("a", r("0,5,0,6"), &s), tile("b", r("4,10,0,6"), &s)]);
        assert_eq!(
            overlap.unwrap_err().to_string(),
            "tiles 'a' (0,5,0,6) and 'b' (4,10,0,6) overlap"
        );
        let other = RenderSettings { n: 3, ..s };
        let foreign = assemble(&[
            tile("a", r("0,5,0,6"), &s),
            tile("b", r("5,10,0,6"), &other),
        ]);
        assert_eq!(
            foreign.unwrap_err().to_string(),
            "tile 'b' is of another render than 'a': n 2 vs 3"
        );
        assert!(matches!(assemble(&[]), Err(AssembleError::NoTiles)));
    }
}
