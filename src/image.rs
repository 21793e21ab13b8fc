//! Finished pixels: the 8-bit image a render hands back, the map of where its samples went,
//! and the one place a pixel's mean colour becomes bytes.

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
