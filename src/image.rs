//! Finished pixels: the 8-bit image a render hands back, the lines (rows or columns) it is
//! handed on in, the map of where its samples went, and the one place a pixel's mean colour
//! becomes bytes.

use crate::math::Color;

/// An 8-bit RGB image, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 3` bytes, R, G, B per pixel.
    pub pixels: Vec<u8>,
}

/// The order a render finishes an image in, a line at a time: the values of `--order`, whose
/// `--help` shows the first paragraph of each variant's doc.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Order {
    /// Row by row, top to bottom.
    #[default]
    Rows,
    /// Column by column, left to right.
    ///
    /// The report's program (section 4) drew in this order, flushing the screen for each
    /// vertical line.
    Columns,
}

impl Order {
    /// The number of lines of a `width`×`height` image, and the pixels in each.
    pub fn lines(self, (width, height): (u32, u32)) -> (u32, u32) {
        match self {
            Self::Rows => (height, width),
            Self::Columns => (width, height),
        }
    }

    /// Line `index` in this order.
    pub fn line(self, index: u32) -> Line {
        match self {
            Self::Rows => Line::Row(index),
            Self::Columns => Line::Column(index),
        }
    }

    /// What a line is called, plural, for progress messages.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Rows => "rows",
            Self::Columns => "columns",
        }
    }
}

/// One finished line of an image: its pixels come left to right for a row, top to bottom for a
/// column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Line {
    /// Row y.
    Row(u32),
    /// Column x.
    Column(u32),
}

impl Line {
    /// The row's y or the column's x.
    #[inline]
    pub fn index(self) -> u32 {
        match self {
            Self::Row(i) | Self::Column(i) => i,
        }
    }

    /// The image position of pixel `i` of the line.
    #[inline]
    pub fn pixel(self, i: u32) -> (u32, u32) {
        match self {
            Self::Row(y) => (i, y),
            Self::Column(x) => (x, i),
        }
    }

    /// The index in a `width`-wide image, rows top to bottom, of each of the line's `len`
    /// pixels in order.
    pub fn indices(self, width: u32, len: u32) -> impl Iterator<Item = usize> {
        (0..len).map(move |i| {
            let (x, y) = self.pixel(i);
            y as usize * width as usize + x as usize
        })
    }
}

impl Image {
    /// Stores `line`'s RGB bytes in the image.
    pub fn store_line(&mut self, line: Line, rgb: &[u8]) {
        let len = (rgb.len() / 3) as u32;
        for (k, px) in line.indices(self.width, len).zip(rgb.chunks_exact(3)) {
            self.pixels[3 * k..3 * k + 3].copy_from_slice(px);
        }
    }
}

/// How many primary samples each pixel of a render took, rows top to bottom: N² everywhere for
/// uniform N×N; for adaptive sampling, one for the pixel's share of the corners it shares with
/// its neighbours plus whatever its refinement traced, so that flat pixels show 1 and edges,
/// shadows and fine patterns show where the samples went.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SampleMap {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` counts.
    pub samples: Vec<u32>,
}

impl SampleMap {
    /// The most samples any pixel took (0 for an empty map).
    pub fn max(&self) -> u32 {
        self.samples.iter().copied().max().unwrap_or(0)
    }

    /// The map as a grey image: black for no samples, white for [`Self::max`], linear between.
    pub fn to_image(&self) -> Image {
        let max = self.max().max(1) as f64;
        Image {
            width: self.width,
            height: self.height,
            pixels: self
                .samples
                .iter()
                .flat_map(|&n| [(n as f64 / max * 255.0).round() as u8; 3])
                .collect(),
        }
    }
}

/// A pixel's mean colour (each sample already clamped to [0, 1]) as 8-bit RGB, rounded, with
/// no gamma: colours are shown as the report's program showed them.
pub fn to_bytes(mean: Color) -> [u8; 3] {
    (mean * 255.0).round().to_array().map(|c| c as u8)
}
