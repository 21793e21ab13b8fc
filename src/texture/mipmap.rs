//! Image textures: a PNG or PNM file decoded from sRGB to linear once at load, mip-mapped
//! once at load, and looked up by texture coordinates: the nearest texel of the full-size
//! image when point sampled, trilinearly (bilinear within the two nearest levels, blended
//! between them) when filtered by a footprint.
//!
//! Mip levels halve each side (rounding down, never below 1) by box averages: each texel of
//! level k + 1 is the mean of the 2×2 texels of level k it covers. Where a side is odd, the
//! last texel along it takes the three last texels of the level below instead of two, so that
//! every texel counts in exactly one texel of the next level and the level's mean is kept
//! but for that edge's slightly heavier weight (a 1-texel side stays 1).

use super::{srgb, Uv, Wrap};
use crate::math::{Color, Real};
use std::fmt;
use std::ops::Range;
use std::path::Path;

/// The most texels a texture may have (width × height of the file): 2²⁶, an 8192 × 8192
/// image, which takes 768 MiB as linear `f32` RGB and a third more for its mip levels.
pub const MAX_TEXELS: u64 = 1 << 26;

/// The longest side a texture may have, in texels.
pub const MAX_SIDE: u32 = 65535;

/// Why an image file gave no texture. Each names the file.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    /// The file could not be read: missing, unreadable, not a regular file, or larger than
    /// the input bound ([`crate::scene::input::max_input_bytes`]).
    #[error("cannot read texture \"{file}\": {source}")]
    Read {
        /// The image file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The bytes are not an image the decoder reads (PNG, or PNM: PBM, PGM, PPM, PAM).
    #[error("texture \"{file}\" is not a PNG or PNM image the decoder reads: {message}")]
    Decode {
        /// The image file.
        file: String,
        /// What the decoder said.
        message: String,
    },
    /// The header gives a size beyond [`MAX_SIDE`] or [`MAX_TEXELS`] (refused before any
    /// pixel is decoded), or no texels at all.
    #[error(
        "texture \"{file}\" is {width} × {height} texels: a texture must have 1 to {MAX_SIDE} \
         on each side and at most {MAX_TEXELS} texels"
    )]
    Size {
        /// The image file.
        file: String,
        /// Its width, from the header.
        width: u32,
        /// Its height, from the header.
        height: u32,
    },
}

/// One mip level: linear RGB texels, row by row from the top.
#[derive(Clone, PartialEq)]
struct Level {
    width: usize,
    height: usize,
    texels: Vec<[f32; 3]>,
}

impl Level {
    #[inline]
    fn texel(&self, x: usize, y: usize) -> [f32; 3] {
        self.texels[y * self.width + x]
    }

    /// The next level: each side halved, rounding down (see the module's notes on odd sides).
    fn halved(&self) -> Self {
        let (width, height) = ((self.width / 2).max(1), (self.height / 2).max(1));
        let mut texels = Vec::with_capacity(width * height);
        for j in 0..height {
            let rows = span(j, height, self.height);
            for i in 0..width {
                let columns = span(i, width, self.width);
                let mut sum = [0.0f64; 3];
                for y in rows.clone() {
                    for x in columns.clone() {
                        let t = self.texel(x, y);
                        for c in 0..3 {
                            sum[c] += t[c] as f64;
                        }
                    }
                }
                // At most 9 f32 values: their f64 sum is exact, so a mean of equal texels is
                // that texel bit for bit (a constant texture stays constant on every level).
                let count = (rows.len() * columns.len()) as f64;
                texels.push(sum.map(|s| (s / count) as f32));
            }
        }
        Self {
            width,
            height,
            texels,
        }
    }
}

/// The texels along one side of the level below that texel `i` of `n` covers, on a side of
/// `size` texels: `2i` and `2i + 1`; the last also takes what is left over (an odd side's last
/// texel); a side of 1 covers its one texel.
fn span(i: usize, n: usize, size: usize) -> Range<usize> {
    let start = (2 * i).min(size - 1);
    let end = if i + 1 == n { size } else { 2 * i + 2 };
    start..end
}

/// Texel `x` along a side of `size` texels, wrapped into it.
#[inline]
fn wrap_index(x: i64, size: usize, wrap: Wrap) -> usize {
    match wrap {
        Wrap::Repeat => x.rem_euclid(size as i64) as usize,
        Wrap::Clamp => x.clamp(0, size as i64 - 1) as usize,
    }
}

#[inline]
fn lerp(a: [Real; 3], b: [Real; 3], t: Real) -> [Real; 3] {
    // a + (b − a)·t, not (1 − t)·a + t·b: equal ends give that value exactly.
    std::array::from_fn(|c| a[c] + (b[c] - a[c]) * t)
}

/// An image texture: linear RGB, with its mip levels from the full-size image (level 0) down
/// to 1 × 1. Shared between the objects that name the same file.
#[derive(Clone, PartialEq)]
pub struct ImageTexture {
    levels: Vec<Level>,
}

impl fmt::Debug for ImageTexture {
    /// The size alone: the texels would fill the screen.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ImageTexture")
            .field("width", &self.width())
            .field("height", &self.height())
            .field("levels", &self.levels.len())
            .finish()
    }
}

impl ImageTexture {
    /// A texture of `width` × `height` linear RGB texels, row by row from the top, and its mip
    /// levels.
    ///
    /// # Panics
    /// If a side is 0 or `texels` is not `width · height` long.
    pub fn from_linear(width: usize, height: usize, texels: Vec<[f32; 3]>) -> Self {
        assert!(width > 0 && height > 0, "a texture needs texels");
        assert_eq!(
            texels.len(),
            width * height,
            "texels for {width} × {height}"
        );
        let mut levels = vec![Level {
            width,
            height,
            texels,
        }];
        while let Some(last) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
            let next = last.halved();
            levels.push(next);
        }
        Self { levels }
    }

    /// The image file at `path` (PNG or PNM), read with the scene files' bound
    /// ([`crate::scene::input`]: a regular file of at most `WHITTED_MAX_INPUT_MIB`).
    pub fn load(path: &Path) -> Result<Self, TextureError> {
        let file = path.display().to_string();
        let limit = crate::scene::input::max_input_bytes();
        let bytes =
            crate::scene::input::read_bytes(path, limit).map_err(|source| TextureError::Read {
                file: file.clone(),
                source,
            })?;
        Self::decode(&bytes, &file)
    }

    /// The image in `bytes`, its format guessed from them; `file` names it in errors. Channels
    /// are sRGB-encoded (8 or 16 bits) and decoded to linear; grey is spread to RGB and alpha
    /// is dropped (a texture is a colour, not a cut-out).
    pub fn decode(bytes: &[u8], file: &str) -> Result<Self, TextureError> {
        let decode_error = |e: image::ImageError| TextureError::Decode {
            file: file.to_owned(),
            message: e.to_string(),
        };
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| decode_error(e.into()))?;
        if reader.format().is_none() {
            return Err(TextureError::Decode {
                file: file.to_owned(),
                message: "the format is not recognised".into(),
            });
        }
        // The sides are checked below from the header; the allocation bound only has to let
        // the largest texture allowed through (16-bit RGBA: 8 bytes a texel).
        let mut limits = image::Limits::default();
        limits.max_alloc = Some(8 * MAX_TEXELS + (1 << 20));
        reader.limits(limits);
        let decoder = reader.into_decoder().map_err(decode_error)?;
        let (width, height) = image::ImageDecoder::dimensions(&decoder);
        if width == 0
            || height == 0
            || width > MAX_SIDE
            || height > MAX_SIDE
            || width as u64 * height as u64 > MAX_TEXELS
        {
            return Err(TextureError::Size {
                file: file.to_owned(),
                width,
                height,
            });
        }
        let image = image::DynamicImage::from_decoder(decoder).map_err(decode_error)?;
        let color = image.color();
        let deep = color.bits_per_pixel() / color.channel_count() as u16 > 8;
        let texels: Vec<[f32; 3]> = if deep {
            image
                .into_rgb16()
                .pixels()
                .map(|p| p.0.map(srgb::linear_from_16))
                .collect()
        } else {
            image
                .into_rgb8()
                .pixels()
                .map(|p| p.0.map(srgb::linear_from_8))
                .collect()
        };
        Ok(Self::from_linear(width as usize, height as usize, texels))
    }

    /// The full-size image's width, in texels.
    pub fn width(&self) -> usize {
        self.levels[0].width
    }

    /// The full-size image's height, in texels.
    pub fn height(&self) -> usize {
        self.levels[0].height
    }

    /// The number of mip levels, the full-size image included.
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// Mip level `k`: its width, height and texels (row by row from the top).
    ///
    /// # Panics
    /// If `k` is not below [`Self::level_count`].
    pub fn level(&self, k: usize) -> (usize, usize, &[[f32; 3]]) {
        let l = &self.levels[k];
        (l.width, l.height, &l.texels)
    }

    /// The colour at `uv`: the nearest texel of the full-size image unless `filtered`, else
    /// [`Self::filtered`].
    #[inline]
    pub fn sample(&self, uv: &Uv, filtered: bool) -> Color {
        if filtered {
            self.filtered(uv)
        } else {
            self.nearest(uv)
        }
    }

    /// The texel of the full-size image that holds (u, v): point sampling.
    pub fn nearest(&self, uv: &Uv) -> Color {
        let level = &self.levels[0];
        // floor, then the integer wraps: the same texel for u and u + 1 however far out.
        let x = (uv.u * level.width as Real).floor() as i64;
        let y = (uv.v * level.height as Real).floor() as i64;
        let t = level.texel(
            wrap_index(x, level.width, Wrap::Repeat),
            wrap_index(y, level.height, uv.v_wrap),
        );
        Color::new(t[0] as Real, t[1] as Real, t[2] as Real)
    }

    /// The colour over `uv`'s footprint: trilinear, at the mip level whose texels are as wide
    /// as the footprint's longer axis (log2 of its length in full-size texels, clamped to the
    /// levels there are; a footprint under a texel magnifies level 0 bilinearly). The axes
    /// are the footprint's whole extent: the patch `p + a·dpdx + b·dpdy`, a, b in [−½, ½],
    /// runs one `dpdx` from edge to edge.
    pub fn filtered(&self, uv: &Uv) -> Color {
        let (w, h) = (self.width() as Real, self.height() as Real);
        let x_axis = (uv.dx[0] * w).hypot(uv.dx[1] * h);
        let y_axis = (uv.dy[0] * w).hypot(uv.dy[1] * h);
        // Real::max drops a NaN: a footprint that cannot be measured (a sphere's pole) takes
        // the coarsest level, the average, rather than level 0's aliasing.
        let extent = if x_axis.is_nan() || y_axis.is_nan() {
            Real::INFINITY
        } else {
            x_axis.max(y_axis)
        };
        let top = (self.levels.len() - 1) as Real;
        let level = if extent <= 1.0 {
            0.0
        } else {
            extent.log2().min(top)
        };
        let k = level.floor();
        let fine = self.bilinear(k as usize, uv);
        let c = if level > k {
            lerp(fine, self.bilinear(k as usize + 1, uv), level - k)
        } else {
            fine
        };
        Color::new(c[0], c[1], c[2])
    }

    /// Level `k` at (u, v), interpolated between the four nearest texel centres.
    fn bilinear(&self, k: usize, uv: &Uv) -> [Real; 3] {
        let level = &self.levels[k];
        // Texel centres sit at (i + ½) / width.
        let x = uv.u * level.width as Real - 0.5;
        let y = uv.v * level.height as Real - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let xs = [x0, x0 + 1].map(|x| wrap_index(x, level.width, Wrap::Repeat));
        let ys = [y0, y0 + 1].map(|y| wrap_index(y, level.height, uv.v_wrap));
        let at = |x: usize, y: usize| level.texel(x, y).map(|c| c as Real);
        let top = lerp(at(xs[0], ys[0]), at(xs[1], ys[0]), fx);
        let bottom = lerp(at(xs[0], ys[1]), at(xs[1], ys[1]), fx);
        lerp(top, bottom, fy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A texture whose texel (x, y) holds (x, y, x + 10y) / 1000 (linear): each texel says
    /// where it is.
    fn coordinates(width: usize, height: usize) -> ImageTexture {
        let texels = (0..height)
            .flat_map(|y| (0..width).map(move |x| [x, y, x + 10 * y].map(|c| c as f32 / 1000.0)))
            .collect();
        ImageTexture::from_linear(width, height, texels)
    }

    fn texel_of(c: Color) -> (usize, usize) {
        (
            (c.x * 1000.0).round() as usize,
            (c.y * 1000.0).round() as usize,
        )
    }

    #[test]
    fn point_sampling_reads_the_texel_holding_uv_and_wraps() {
        let t = coordinates(8, 4);
        let at = |u: Real, v: Real| texel_of(t.nearest(&Uv::at(u, v)));
        assert_eq!(at(0.0, 0.0), (0, 0));
        assert_eq!(at(0.99, 0.99), (7, 3));
        assert_eq!(at(0.5, 0.5), (4, 2));
        assert_eq!(at(3.0 / 8.0 + 0.01, 1.0 / 4.0 - 0.01), (3, 0));
        // Repeat in u and v; clamp in v when asked.
        assert_eq!(at(1.0 + 1.0 / 16.0, -0.1), (0, 3));
        assert_eq!(at(-1.0 / 16.0, 2.1), (7, 0));
        let clamped = |u: Real, v: Real| texel_of(t.nearest(&Uv::at(u, v).clamped_v()));
        assert_eq!(clamped(0.1, -0.1), (0, 0));
        assert_eq!(clamped(0.1, 1.5), (0, 3));
        // Far-off and non-finite coordinates still find a texel.
        assert_eq!(at(1e12 + 0.5, 0.0).1, 0);
        let _ = t.nearest(&Uv::at(Real::NAN, Real::INFINITY));
    }

    #[test]
    fn mip_levels_are_exact_two_by_two_means_down_to_one_texel() {
        // Texels that are not all alike, so that a wrong neighbour shows.
        let (w, h) = (16, 8);
        let texels = (0..w * h)
            .map(|i| {
                let k = (i * 2654435761usize) % 1000;
                [
                    k as f32 / 1000.0,
                    (i % 7) as f32 / 7.0,
                    (i / w) as f32 / 8.0,
                ]
            })
            .collect();
        let t = ImageTexture::from_linear(w, h, texels);
        let sizes: Vec<_> = (0..t.level_count())
            .map(|k| (t.level(k).0, t.level(k).1))
            .collect();
        assert_eq!(sizes, [(16, 8), (8, 4), (4, 2), (2, 1), (1, 1)]);
        for k in 0..t.level_count() - 1 {
            let (fw, _, fine) = t.level(k);
            let (cw, ch, coarse) = t.level(k + 1);
            let cells = if ch * 2 <= t.level(k).1 { 2 } else { 1 };
            for y in 0..ch {
                for x in 0..cw {
                    for c in 0..3 {
                        let mut sum = 0.0f64;
                        for dy in 0..cells {
                            for dx in 0..2 {
                                sum += fine[(cells * y + dy) * fw + 2 * x + dx][c] as f64;
                            }
                        }
                        let mean = (sum / (2 * cells) as f64) as f32;
                        assert_eq!(coarse[y * cw + x][c], mean, "level {} ({x}, {y})", k + 1);
                    }
                }
            }
        }
    }

    #[test]
    fn odd_sides_round_down_and_the_last_texel_takes_three() {
        // 3 × 1: one texel, the mean of all three.
        let t = ImageTexture::from_linear(3, 1, vec![[0.0; 3], [0.3; 3], [0.9; 3]]);
        assert_eq!(t.level_count(), 2);
        let (w, h, texels) = t.level(1);
        assert_eq!((w, h), (1, 1));
        assert!((texels[0][0] - 0.4).abs() < 1e-7);
        // 5 × 3 → 2 × 1 → 1 × 1.
        let t = coordinates(5, 3);
        let sizes: Vec<_> = (0..t.level_count())
            .map(|k| (t.level(k).0, t.level(k).1))
            .collect();
        assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
        // Texel 1 of level 1 covers columns 2, 3, 4 of all three rows: mean x = 3.
        assert!((t.level(1).2[1][0] - 0.003).abs() < 1e-9);
    }

    #[test]
    fn a_constant_texture_filters_to_itself_at_every_footprint() {
        let value = [0.215_860_5f32, 0.7, 1.0 / 3.0];
        for (w, h) in [(1, 1), (7, 5), (64, 32), (3, 100)] {
            let t = ImageTexture::from_linear(w, h, vec![value; w * h]);
            let expected = Color::new(value[0] as Real, value[1] as Real, value[2] as Real);
            let footprints: [([Real; 2], [Real; 2]); 7] = [
                ([0.0, 0.0], [0.0, 0.0]),
                ([1e-9, 0.0], [0.0, 1e-9]),
                ([0.01, 0.0], [0.0, 0.01]),
                ([1e6, 0.0], [0.0, 1e6]),
                ([0.5, 0.001], [0.0, 0.002]), // anisotropic
                ([0.003, -0.002], [0.3, 0.7]),
                ([Real::NAN, 0.0], [Real::INFINITY, 0.0]),
            ];
            for (dx, dy) in footprints {
                for (u, v) in [(0.0, 0.0), (0.37, 0.91), (-3.2, 7.7), (0.999, 0.001)] {
                    for uv in [Uv::at(u, v), Uv::at(u, v).clamped_v()] {
                        let got = t.filtered(&uv.with_changes(dx, dy));
                        assert_eq!(got, expected, "{w}×{h} at ({u}, {v}), {dx:?} {dy:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_level_follows_the_longer_footprint_axis() {
        // Two-colour columns: black and white alternate, so level 0 is stripes and every
        // coarser level is their grey.
        let texels = (0..64 * 64)
            .map(|i| if i % 2 == 0 { [0.0; 3] } else { [1.0; 3] })
            .collect();
        let t = ImageTexture::from_linear(64, 64, texels);
        // At a texel centre, a footprint under a texel reads level 0's texel.
        let centre = Uv::at(0.5 / 64.0, 0.5 / 64.0);
        assert_eq!(
            t.filtered(&centre.with_changes([0.5 / 64.0, 0.0], [0.0, 0.0]))
                .x,
            0.0
        );
        // Two texels wide along y alone (anisotropic): level 1, all grey.
        let wide = centre.with_changes([0.0, 0.0], [0.0, 2.0 / 64.0]);
        assert!((t.filtered(&wide).x - 0.5).abs() < 1e-12);
        // √2 texels: halfway between level 0's black and level 1's grey.
        let between = centre.with_changes([2.0_f64.sqrt() as Real / 64.0, 0.0], [0.0, 0.0]);
        assert!((t.filtered(&between).x - 0.25).abs() < 1e-6);
    }

    #[test]
    fn headers_too_large_are_refused_before_decoding_and_garbage_names_the_decoder() {
        // A PPM header claiming 70000 × 2 and one claiming 40000 × 40000 (1.6e9 texels, which
        // would take 19 GB as floats): refused from the header, never allocated.
        for (w, h) in [(70000u32, 2u32), (40000, 40000)] {
            let ppm = format!("P6\n{w} {h}\n255\n").into_bytes();
            let err = ImageTexture::decode(&ppm, "huge.ppm").unwrap_err();
            assert!(
                matches!(err, TextureError::Size { width, height, .. } if width == w && height == h),
                "{err}"
            );
            assert!(err.to_string().contains("huge.ppm"), "{err}");
        }
        let err = ImageTexture::decode(b"not an image at all", "notes.png").unwrap_err();
        assert!(matches!(err, TextureError::Decode { .. }), "{err}");
        // A PNG signature followed by nonsense: the decoder's own words follow the file.
        let mut bad = b"\x89PNG\r\n\x1a\n".to_vec();
        bad.extend_from_slice(&[0, 0, 0, 13, b'I', b'H', b'D', b'R', 1, 2, 3]);
        let err = ImageTexture::decode(&bad, "cut.png").unwrap_err();
        assert!(matches!(err, TextureError::Decode { .. }), "{err}");
        assert!(
            err.to_string().starts_with("texture \"cut.png\" is not"),
            "{err}"
        );
    }

    #[test]
    fn srgb_files_decode_to_linear() {
        let ppm = [
            b"P6\n3 1\n255\n".as_slice(),
            &[0, 0, 0, 128, 128, 128, 255, 255, 255],
        ]
        .concat();
        let t = ImageTexture::decode(&ppm, "grey.ppm").unwrap();
        assert_eq!(
            t.level(0).2,
            [[0.0; 3], [srgb::linear_from_8(128); 3], [1.0; 3]]
        );
    }
}
