//! The report's supersampling (3.6): each pixel the mean of N×N samples, by default at the
//! centres of its N×N subpixels (the [`Pattern`] places them), each sample clamped to [0, 1]
//! first so that an over-bright highlight cannot bleed into its neighbours.

use super::{for_each_tile_run, Eye, Pattern, PixelPattern};
use crate::image::{to_bytes, Line};
use crate::math::{Color, Real};
use crate::texture::TextureFilter;
use crate::trace::{Detail, Spacing, Tracer, PIXEL_BATCH};
use crate::visibility::{Candidates, Visibility};
use std::sync::atomic::{AtomicBool, Ordering};

/// N×N samples in every pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Uniform {
    /// N: samples per pixel side, 1 or more.
    pub n: u32,
    /// Where in the pixel the samples lie.
    pub pattern: Pattern,
    /// The seed of a random pattern's numbers.
    pub seed: u32,
    /// Whether textures are filtered by each sample's footprint, 1/N of a pixel a side.
    pub filter: TextureFilter,
    /// The image position of pixel 0 of line 0: lines are numbered within the region being
    /// rendered ([`crate::region::Region`]), and each sample lies where it lies in the image.
    pub origin: (u32, u32),
}

impl Uniform {
    /// The image position of a pixel the lines number `(x, y)`.
    #[inline]
    fn at(&self, (x, y): (u32, u32)) -> (u32, u32) {
        (self.origin.0 + x, self.origin.1 + y)
    }

    /// Renders `line` of the image `eye` sees into `out` (3 bytes a pixel: the width for a row,
    /// the height for a column). Returns `false`, leaving the line partly written, if `cancel`
    /// was raised: it is checked per run of pixels batched together (at most [`PIXEL_BATCH`]
    /// samples), so that even a 16×16 line of a large image stops within a few milliseconds.
    /// Each pixel is the same whichever line it is rendered in.
    pub fn render_line<V: Visibility + ?Sized>(
        &self,
        eye: &Eye,
        line: Line,
        out: &mut [u8],
        tracer: &mut Tracer<'_, V>,
        cancel: &AtomicBool,
    ) -> bool {
        let n = self.n as usize;
        let per_batch = (PIXEL_BATCH / (n * n)).max(1);
        let len = (out.len() / 3) as u32;
        let tiles = eye.tiles();
        let tile_of = |&i: &u32| {
            let (x, y) = self.at(line.pixel(i));
            tiles.pixel_candidates(x, y)
        };
        let mut done = true;
        for_each_tile_run(0..len, tile_of, per_batch, |mut run, candidates| {
            if cancel.load(Ordering::Relaxed) {
                done = false;
                return false;
            }
            let Some(first) = run.next() else {
                return true;
            };
            let end = run.last().unwrap_or(first) + 1;
            let pixels = &mut out[3 * first as usize..3 * end as usize];
            self.pixels(eye, line, first, candidates, tracer, pixels);
            true
        });
        done
    }

    /// The pixels of `line` from its pixel `first` on that `out` (3 bytes a pixel) has room
    /// for, all of which lie in tiles with the same `candidates`. Their samples go to the tracer
    /// as one batch, so that the hit search and the Julia orbits of several pixels run side by
    /// side; each pixel's samples are still summed in row order, the order of the sum.
    fn pixels<V: Visibility + ?Sized>(
        &self,
        eye: &Eye,
        line: Line,
        first: u32,
        candidates: &[u32],
        tracer: &mut Tracer<'_, V>,
        out: &mut [u8],
    ) {
        let (n, pattern, seed) = (self.n, self.pattern, self.seed);
        let per_pixel = (n * n) as usize;
        let count = out.len() / 3;
        // One flat range rather than nested iterators, which do not inline as well. The
        // pattern is a pure function of pixel and sample index, its hashes taken once a pixel;
        // nothing is allocated.
        let mut place = PixelPattern::new(pattern, n, seed, self.at(line.pixel(first)));
        let rays = (0..count as u32 * n * n).map(|k| {
            let (dp, k) = (k / (n * n), k % (n * n));
            let (x, y) = self.at(line.pixel(first + dp));
            if k == 0 {
                place = PixelPattern::new(pattern, n, seed, (x, y));
            }
            let (ox, oy) = place.offset(k);
            eye.ray(x as Real + ox, y as Real + oy)
        });
        let mut sums = [Color::ZERO; PIXEL_BATCH];
        let mut k = 0;
        let candidates = Candidates::Among(candidates);
        let spacing = self.filter.filters().then(|| Spacing {
            projection: eye.projection(),
            pixels: 1.0 / n as Real,
        });
        tracer.trace_primaries(
            rays,
            candidates,
            None,
            (Detail::Colour, spacing),
            |sample| {
                sums[k / per_pixel] += sample.clamped().color;
                k += 1;
            },
        );
        for (px, sum) in out.chunks_exact_mut(3).zip(&sums) {
            px.copy_from_slice(&to_bytes(*sum / per_pixel as Real));
        }
    }
}
