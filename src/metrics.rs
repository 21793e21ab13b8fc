//! Measurements: how far one 8-bit image is from another, as the quality benchmark and the
//! accuracy measurements report it (errors in units of full scale, 1.0 = 255 steps); the median
//! and percentiles of a series of timings; and the digest that tells frames apart.

use crate::image::Image;

/// How an image differs from a reference of the same size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageError {
    /// Root-mean-square error over all channels of all pixels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio, 20·log10(1 / rmse), in dB; infinite for identical images.
    pub psnr_db: f64,
    /// Largest error of any channel of any pixel.
    pub max_err: f64,
    /// 99.9th percentile of the per-pixel error (a pixel's error is its largest channel error).
    pub p999_err: f64,
    /// Share of pixels whose error exceeds 4/255.
    pub frac_over_4: f64,
    /// Share of pixels with any error at all.
    pub frac_differing: f64,
}

/// Why two images cannot be compared.
#[derive(Debug, thiserror::Error)]
#[error("images differ in size: {0}x{1} against {2}x{3}")]
pub struct SizeMismatch(pub u32, pub u32, pub u32, pub u32);

fn same_size(image: &Image, reference: &Image) -> Result<(), SizeMismatch> {
    if (image.width, image.height) != (reference.width, reference.height) {
        return Err(SizeMismatch(
            image.width,
            image.height,
            reference.width,
            reference.height,
        ));
    }
    Ok(())
}

/// Compares `image` with `reference`.
pub fn compare(image: &Image, reference: &Image) -> Result<ImageError, SizeMismatch> {
    same_size(image, reference)?;
    let mut squared = 0u64;
    // Histogram of per-pixel errors in 8-bit steps: percentiles without sorting.
    let mut histogram = [0u64; 256];
    for (a, b) in image
        .pixels
        .chunks_exact(3)
        .zip(reference.pixels.chunks_exact(3))
    {
        let mut worst = 0u8;
        for (x, y) in a.iter().zip(b) {
            let d = x.abs_diff(*y);
            squared += u64::from(d) * u64::from(d);
            worst = worst.max(d);
        }
        histogram[worst as usize] += 1;
    }
    let pixels = (image.pixels.len() / 3).max(1) as u64;
    let rmse = (squared as f64 / (3 * pixels) as f64).sqrt() / 255.0;
    let max_step = histogram.iter().rposition(|&n| n > 0).unwrap_or(0);
    // The smallest error e such that at least 99.9% of pixels have error ≤ e.
    let needed = (pixels as f64 * 0.999).ceil() as u64;
    let mut seen = 0;
    let p999_step = histogram
        .iter()
        .position(|&n| {
            seen += n;
            seen >= needed
        })
        .unwrap_or(max_step);
    let over_4: u64 = histogram[5..].iter().sum();
    let differing: u64 = histogram[1..].iter().sum();
    Ok(ImageError {
        rmse,
        psnr_db: if rmse == 0.0 {
            f64::INFINITY
        } else {
            -20.0 * rmse.log10()
        },
        max_err: max_step as f64 / 255.0,
        p999_err: p999_step as f64 / 255.0,
        frac_over_4: over_4 as f64 / pixels as f64,
        frac_differing: differing as f64 / pixels as f64,
    })
}

/// An image's squared error against a reference, split between the pixels a mask selects and
/// the rest: sums over channels of (difference / 255)².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorSplit {
    /// The squared error of the selected pixels.
    pub inside: f64,
    /// The squared error of the others.
    pub outside: f64,
}

impl ErrorSplit {
    /// The selected pixels' share of the whole squared error (0 for identical images).
    pub fn share_inside(&self) -> f64 {
        let total = self.inside + self.outside;
        if total == 0.0 {
            0.0
        } else {
            self.inside / total
        }
    }
}

/// Splits `image`'s squared error against `reference` by `selected`, one flag per pixel in
/// row order. A mask of the wrong length is reported as a mismatch of a `len`×1 image.
pub fn split_error(
    image: &Image,
    reference: &Image,
    selected: &[bool],
) -> Result<ErrorSplit, SizeMismatch> {
    let pixels = (image.width as usize) * (image.height as usize);
    same_size(image, reference)?;
    if selected.len() != pixels {
        return Err(SizeMismatch(
            selected.len() as u32,
            1,
            image.width,
            image.height,
        ));
    }
    let (mut inside, mut outside) = (0u64, 0u64);
    for ((a, b), &sel) in image
        .pixels
        .chunks_exact(3)
        .zip(reference.pixels.chunks_exact(3))
        .zip(selected)
    {
        let se: u64 = a
            .iter()
            .zip(b)
            .map(|(x, y)| u64::from(x.abs_diff(*y)).pow(2))
            .sum();
        if sel {
            inside += se;
        } else {
            outside += se;
        }
    }
    let scale = 255.0 * 255.0;
    Ok(ErrorSplit {
        inside: inside as f64 / scale,
        outside: outside as f64 / scale,
    })
}

/// The values sorted, NaN last.
fn sorted(values: &[f64]) -> Vec<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted
}

/// The median of `values`: the middle one, or the mean of the two middle ones for an even
/// count; NaN when there are none.
pub fn median(values: &[f64]) -> f64 {
    let sorted = sorted(values);
    let n = sorted.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => sorted[n / 2],
        _ => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// The nearest-rank `percent`th percentile of `values` (`percent` from 1 to 100): the smallest
/// value that at least `percent`% of them do not exceed; NaN when there are none.
pub fn percentile(values: &[f64], percent: u32) -> f64 {
    let sorted = sorted(values);
    let rank = (sorted.len() * percent.min(100) as usize)
        .div_ceil(100)
        .max(1);
    sorted.get(rank - 1).copied().unwrap_or(f64::NAN)
}

/// A 64-bit FNV-1a digest: cheap, and enough to tell frames (or cache keys) apart; not a
/// defence against anyone making collisions on purpose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Digest(u64);

impl Digest {
    const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// The digest of nothing.
    pub fn new() -> Self {
        Self(Self::OFFSET_BASIS)
    }

    fn step(self, unit: u64) -> Self {
        Self((self.0 ^ unit).wrapping_mul(Self::PRIME))
    }

    /// Continues with `bytes`, one step per byte.
    pub fn bytes(self, bytes: &[u8]) -> Self {
        bytes.iter().fold(self, |d, &b| d.step(b.into()))
    }

    /// Continues with `words`, one step per 32-bit word: a quarter of the steps for pixels
    /// packed as 0x00RRGGBB.
    pub fn words(self, words: &[u32]) -> Self {
        words.iter().fold(self, |d, &w| d.step(w.into()))
    }

    /// The digest so far.
    pub fn value(self) -> u64 {
        self.0
    }
}

impl Default for Digest {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(pixels: Vec<u8>) -> Image {
        Image {
            width: (pixels.len() / 3) as u32,
            height: 1,
            pixels,
        }
    }

    #[test]
    fn identical_images_have_no_error() {
        let a = image(vec![10, 20, 30, 40, 50, 60]);
        let e = compare(&a, &a).unwrap();
        assert_eq!(e.rmse, 0.0);
        assert_eq!(e.psnr_db, f64::INFINITY);
        assert_eq!(
            (e.max_err, e.p999_err, e.frac_over_4, e.frac_differing),
            (0.0, 0.0, 0.0, 0.0)
        );
    }

    #[test]
    fn known_differences_give_known_figures() {
        // One channel of one pixel of two is off by 51 (0.2 of full scale).
        let a = image(vec![0, 0, 0, 0, 0, 0]);
        let b = image(vec![51, 0, 0, 0, 0, 0]);
        let e = compare(&b, &a).unwrap();
        assert!((e.rmse - (0.04f64 / 6.0).sqrt()).abs() < 1e-12);
        assert!((e.max_err - 0.2).abs() < 1e-12);
        assert!(
            (e.p999_err - 0.2).abs() < 1e-12,
            "the worst pixel is above the 99.9th percentile of 2"
        );
        assert_eq!(e.frac_over_4, 0.5);
        // Off by 3 (under 4/255) still differs.
        let c = image(vec![3, 0, 0, 0, 0, 0]);
        let e3 = compare(&c, &a).unwrap();
        assert_eq!((e3.frac_over_4, e3.frac_differing), (0.0, 0.5));
        assert!((e.psnr_db - 20.0 * (1.0 / e.rmse).log10()).abs() < 1e-12);
    }

    #[test]
    fn split_error_puts_each_pixels_error_on_its_side() {
        let a = image(vec![0; 9]);
        // Pixel 0 off by 51 in one channel (0.04), pixel 2 by 102 in two (2 × 0.16).
        let b = image(vec![51, 0, 0, 0, 0, 0, 102, 0, 102]);
        let split = split_error(&b, &a, &[true, false, false]).unwrap();
        assert!((split.inside - 0.04).abs() < 1e-12);
        assert!((split.outside - 0.32).abs() < 1e-12);
        assert!((split.share_inside() - 0.04 / 0.36).abs() < 1e-12);
        let total = split.inside + split.outside;
        let rmse = compare(&b, &a).unwrap().rmse;
        assert!(
            (total / 9.0 - rmse * rmse).abs() < 1e-12,
            "the split sums to the MSE"
        );
        assert_eq!(split_error(&a, &a, &[true; 3]).unwrap().share_inside(), 0.0);
        assert!(
            split_error(&a, &a, &[true; 2]).is_err(),
            "one flag per pixel"
        );
    }

    #[test]
    fn sizes_must_match() {
        assert!(compare(&image(vec![0; 3]), &image(vec![0; 6])).is_err());
    }

    #[test]
    fn median_and_percentiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!((median(&v), percentile(&v, 95)), (50.5, 95.0));
        let v = [3.0, 1.0, 2.0];
        assert_eq!((median(&v), percentile(&v, 95)), (2.0, 3.0));
        assert_eq!((percentile(&v, 1), percentile(&v, 100)), (1.0, 3.0));
        assert_eq!((median(&[7.0]), percentile(&[7.0], 95)), (7.0, 7.0));
        assert!(median(&[]).is_nan() && percentile(&[], 50).is_nan());
    }

    #[test]
    fn the_digest_is_fnv_1a() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(Digest::new().value(), 0xcbf2_9ce4_8422_2325);
        assert_eq!(Digest::new().bytes(b"a").value(), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(
            Digest::new().bytes(b"foobar").value(),
            0x8594_4171_f739_67e8
        );
        // A word is one step: the same as a byte of the same value.
        assert_eq!(Digest::new().words(&[0x61]), Digest::new().bytes(b"a"));
        assert_ne!(Digest::new().words(&[1, 2]), Digest::new().words(&[2, 1]));
    }
}
