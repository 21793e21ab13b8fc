//! Regions: the rectangle of an image one render covers, so that an image can be split over
//! processes or machines and put together again ([`crate::assemble`]).
//!
//! A region is given in pixels (`--region X0,X1,Y0,Y1`, half-open, as POV-Ray's `+SC/+EC`
//! and pbrt-v4's `--pixelbounds`), or as fractions of the image (`--crop-window`), which are
//! mapped to pixels with a ceiling as pbrt-v4 maps its crop window: `x0 = ⌈W·f0⌉`,
//! `x1 = ⌈W·f1⌉`. A window's right edge and its neighbour's left edge are one fraction, so
//! they map to one pixel column and adjacent windows tile the image exactly, with no gap and
//! no overlap. Fractions are read exactly (a decimal `0.25` is 25/100, `1/3` is 1/3), so the
//! ceiling is taken in integers and no rounding of a float can move an edge.

use std::fmt;

/// A rectangle of pixels of a `width`×`height` image: columns `x0..x1`, rows `y0..y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// One past the last column.
    pub x1: u32,
    /// First row.
    pub y0: u32,
    /// One past the last row.
    pub y1: u32,
}

/// Why a region does not fit its image.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RegionError {
    /// Text that is not four numbers.
    #[error("'{text}' is not X0,X1,Y0,Y1: {why}")]
    Syntax {
        /// What was given.
        text: String,
        /// What is wrong with it.
        why: String,
    },
    /// An empty or inverted range, or one past the image's edge.
    #[error("{axis} range {start}..{end} must be non-empty and within 0..{side}")]
    Outside {
        /// `x` or `y`.
        axis: char,
        /// The range's start, in pixels.
        start: u64,
        /// One past its end, in pixels.
        end: u64,
        /// The image's width or height.
        side: u32,
    },
}

impl Region {
    /// The whole of a `width`×`height` image.
    pub fn whole((width, height): (u32, u32)) -> Self {
        Self {
            x0: 0,
            x1: width,
            y0: 0,
            y1: height,
        }
    }

    /// Its width in pixels.
    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    /// Its height in pixels.
    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    /// Its size, width by height.
    pub fn size(&self) -> (u32, u32) {
        (self.width(), self.height())
    }

    /// Its pixel count.
    pub fn pixels(&self) -> u64 {
        self.width() as u64 * self.height() as u64
    }

    /// Its top-left pixel.
    pub fn origin(&self) -> (u32, u32) {
        (self.x0, self.y0)
    }

    /// Whether it is the whole of a `size` image.
    pub fn is_whole(&self, size: (u32, u32)) -> bool {
        *self == Self::whole(size)
    }

    /// The region, if it is non-empty and lies within a `size` image.
    pub fn within(self, (width, height): (u32, u32)) -> Result<Self, RegionError> {
        let check = |axis, start: u32, end: u32, side: u32| {
            if start < end && end <= side {
                Ok(())
            } else {
                Err(RegionError::Outside {
                    axis,
                    start: start as u64,
                    end: end as u64,
                    side,
                })
            }
        };
        check('x', self.x0, self.x1, width)?;
        check('y', self.y0, self.y1, height)?;
        Ok(self)
    }

    /// Whether it and `other` share a pixel.
    pub fn overlaps(&self, other: &Self) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }

    /// Pixel bounds `X0,X1,Y0,Y1` (half-open), as `--region` takes them, checked against a
    /// `size` image.
    pub fn parse_pixels(text: &str, size: (u32, u32)) -> Result<Self, RegionError> {
        let [x0, x1, y0, y1] = four(text, |s| s.parse::<u32>().ok(), "a whole number")?;
        Self { x0, x1, y0, y1 }.within(size)
    }

    /// A crop window `X0,X1,Y0,Y1` of fractions of the image (each a decimal or `a/b`, from 0
    /// to 1), as `--crop-window` takes it, mapped to the pixels of a `size` image with a
    /// ceiling (see the module doc).
    pub fn parse_crop(text: &str, (width, height): (u32, u32)) -> Result<Self, RegionError> {
        let [x0, x1, y0, y1] = four(text, Fraction::parse, "a fraction from 0 to 1")?;
        let outside = |axis, start: u64, end: u64, side| RegionError::Outside {
            axis,
            start,
            end,
            side,
        };
        let map = |axis, a: Fraction, b: Fraction, side: u32| {
            let (start, end) = (a.ceil_of(side), b.ceil_of(side));
            if start < end {
                Ok((start as u32, end as u32))
            } else {
                Err(outside(axis, start, end, side))
            }
        };
        let (x0, x1) = map('x', x0, x1, width)?;
        let (y0, y1) = map('y', y0, y1, height)?;
        Ok(Self { x0, x1, y0, y1 })
    }
}

impl fmt::Display for Region {
    /// As `--region` takes it: `X0,X1,Y0,Y1`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.x1, self.y0, self.y1)
    }
}

/// Splits `text` at commas into four values read by `parse`, or says which is not `what`.
fn four<T: Copy>(
    text: &str,
    parse: impl Fn(&str) -> Option<T>,
    what: &str,
) -> Result<[T; 4], RegionError> {
    let syntax = |why: String| RegionError::Syntax {
        text: text.to_string(),
        why,
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 4 {
        return Err(syntax(format!(
            "four comma-separated values, got {}",
            parts.len()
        )));
    }
    let mut out = Vec::with_capacity(4);
    for part in parts {
        out.push(parse(part).ok_or_else(|| syntax(format!("'{part}' is not {what}")))?);
    }
    Ok([out[0], out[1], out[2], out[3]])
}

/// An exact fraction from 0 to 1, `num / den`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Fraction {
    num: u64,
    den: u64,
}

impl Fraction {
    /// The largest denominator read: a decimal of up to 18 digits after the point, or `a/b`
    /// with `b` up to 10¹⁸, so that `num · side` (side < 2³²) cannot overflow a u128.
    const MAX_DEN: u64 = 1_000_000_000_000_000_000;

    /// `a/b` or a decimal (`0`, `1`, `0.25`, `.5`), from 0 to 1.
    fn parse(s: &str) -> Option<Self> {
        let fraction = match s.split_once('/') {
            Some((a, b)) => Self {
                num: a.trim().parse().ok()?,
                den: b.trim().parse().ok()?,
            },
            None => {
                let (whole, decimals) = s.split_once('.').unwrap_or((s, ""));
                let digits = |t: &str| t.bytes().all(|b| b.is_ascii_digit());
                if (whole.is_empty() && decimals.is_empty())
                    || !digits(whole)
                    || !digits(decimals)
                    || decimals.len() > 18
                {
                    return None;
                }
                let den = 10u64.pow(decimals.len() as u32);
                let whole: u64 = if whole.is_empty() {
                    0
                } else {
                    whole.parse().ok()?
                };
                let part: u64 = if decimals.is_empty() {
                    0
                } else {
                    decimals.parse().ok()?
                };
                Self {
                    num: whole.checked_mul(den)?.checked_add(part)?,
                    den,
                }
            }
        };
        (fraction.den > 0 && fraction.den <= Self::MAX_DEN && fraction.num <= fraction.den)
            .then_some(fraction)
    }

    /// ⌈side · num / den⌉, in integers.
    fn ceil_of(self, side: u32) -> u64 {
        (side as u128 * self.num as u128).div_ceil(self.den as u128) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_bounds_are_half_open_and_checked() {
        let r = Region::parse_pixels("0, 10,5,6", (20, 10)).unwrap();
        assert_eq!((r.x0, r.x1, r.y0, r.y1), (0, 10, 5, 6));
        assert_eq!(r.size(), (10, 1));
        assert_eq!(r.to_string(), "0,10,5,6");
        for bad in [
            "0,21,0,1", "3,3,0,1", "4,3,0,1", "0,1,0,11", "0,1,0", "a,1,0,1", "-1,1,0,1",
        ] {
            assert!(Region::parse_pixels(bad, (20, 10)).is_err(), "{bad}");
        }
        let err = Region::parse_pixels("0,21,0,1", (20, 10)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "x range 0..21 must be non-empty and within 0..20"
        );
    }

    #[test]
    fn fractions_are_read_exactly() {
        let f = |s| Fraction::parse(s);
        assert_eq!(f("0.25"), Some(Fraction { num: 25, den: 100 }));
        assert_eq!(f("1/3"), Some(Fraction { num: 1, den: 3 }));
        assert_eq!(f(".5"), Some(Fraction { num: 5, den: 10 }));
        assert_eq!(f("1"), Some(Fraction { num: 1, den: 1 }));
        assert_eq!(f("1.0"), Some(Fraction { num: 10, den: 10 }));
        for bad in [
            "",
            ".",
            "1.5",
            "4/3",
            "1/0",
            "-0.5",
            "0.5e1",
            "nan",
            "0.1234567890123456789",
        ] {
            assert_eq!(f(bad), None, "{bad}");
        }
    }

    #[test]
    fn a_crop_window_maps_with_a_ceiling() {
        // pbrt-v4's mapping: 0.25 of 10 is 2.5, so the window starts at column 3.
        let r = Region::parse_crop("0.25,1,0,0.5", (10, 7)).unwrap();
        assert_eq!(
            r,
            Region {
                x0: 3,
                x1: 10,
                y0: 0,
                y1: 4
            }
        );
        assert!(
            Region::parse_crop("0.5,0.5,0,1", (10, 10)).is_err(),
            "empty"
        );
        assert!(
            Region::parse_crop("0.01,0.02,0,1", (10, 10)).is_err(),
            "no whole pixel"
        );
    }

    #[test]
    fn adjacent_crop_windows_tile_the_image_once() {
        for (width, height) in [(1, 1), (7, 5), (640, 480), (1000, 999), (16384, 3)] {
            for k in 1..=7u32 {
                let mut count = vec![0u8; width as usize * height as usize];
                for i in 0..k {
                    for j in 0..k {
                        let text = format!("{i}/{k},{}/{k},{j}/{k},{}/{k}", i + 1, j + 1);
                        // A window narrower than a pixel is empty and refused: skip it.
                        let Ok(r) = Region::parse_crop(&text, (width, height)) else {
                            assert!(width < k || height < k, "{text} of {width}x{height}");
                            continue;
                        };
                        for y in r.y0..r.y1 {
                            for x in r.x0..r.x1 {
                                count[(y * width + x) as usize] += 1;
                            }
                        }
                    }
                }
                if width >= k && height >= k {
                    assert!(count.iter().all(|&c| c == 1), "{k}x{k} of {width}x{height}");
                }
            }
        }
    }

    #[test]
    fn overlap_is_sharing_a_pixel() {
        let a = Region {
            x0: 0,
            x1: 5,
            y0: 0,
            y1: 5,
        };
        assert!(a.overlaps(&Region {
            x0: 4,
            x1: 6,
            y0: 4,
            y1: 6
        }));
        assert!(!a.overlaps(&Region {
            x0: 5,
            x1: 6,
            y0: 0,
            y1: 5
        }));
        assert!(!a.overlaps(&Region {
            x0: 0,
            x1: 5,
            y0: 5,
            y1: 6
        }));
    }
}
