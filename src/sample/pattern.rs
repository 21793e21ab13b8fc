//! Sample patterns: where the N×N samples of a pixel lie inside it (`--pattern`).
//!
//! - [`Pattern::Grid`], the report's (3.6): the centres of the N×N subpixels, the same in every
//!   pixel. Edges at a small angle to the axes see only N levels, and periodic detail finer than
//!   a subpixel aliases.
//! - [`Pattern::Rotated`]: the N×N grid turned by atan(1/N) and wrapped into the pixel, a lattice
//!   whose N² points each have their own column and row of an N²×N² grid (N-rooks) and still lie
//!   one in each subpixel. At N = 2 it is the rotated-grid supersampling (RGSS) of graphics
//!   hardware, turned by atan(1/2); the same in every pixel, like the grid. A fixed turn of
//!   atan(1/2) for every N would not wrap: no lattice at that angle has N² points per pixel.
//! - [`Pattern::Jittered`]: stratified sampling (Cook 1986; Mitchell 1987): one uniformly random
//!   point in each subpixel, drawn afresh in every pixel, which trades the grid's aliasing for
//!   noise.
//! - [`Pattern::Sobol`]: the first N² points of the two-dimensional Sobol' sequence (Sobol' 1967),
//!   which is a (0, 2)-sequence in base 2, Owen-scrambled (Owen 1995) with the hash-based
//!   nested uniform scramble of Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4),
//!   2020, seeded per pixel (as pbrt-v4's `SobolSampler` with `RandomizeStrategy::Owen`). Where
//!   N is a power of two the N² points lie one in each subpixel, and one in each of every other
//!   split of the pixel into N² equal boxes (N²×1, N/2 × 2N, ...): stratified at once along
//!   every axis and at every scale (Kollig and Keller 2002).
//!
//! Every pattern is a pure function of the pixel, the sample index and a seed (pbrt's
//! `StartPixelSample`): there is no state to share between threads, so the image is the same
//! for any thread count, order and run. The random ones draw their numbers from an integer
//! hash of those values ([`hash`]).

use crate::math::Real;

/// How the N×N samples of a pixel are placed: the values of `--pattern`, whose `--help` shows
/// each variant's doc.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Pattern {
    /// The report's regular grid: the centre of each subpixel.
    #[default]
    Grid,
    /// The grid turned by atan(1/N) and wrapped into the pixel (RGSS at N = 2).
    Rotated,
    /// Stratified: one random point in each subpixel.
    Jittered,
    /// Owen-scrambled Sobol' points.
    Sobol,
}

impl Pattern {
    /// Every pattern, the default first.
    pub const ALL: [Pattern; 4] = [
        Pattern::Grid,
        Pattern::Rotated,
        Pattern::Jittered,
        Pattern::Sobol,
    ];

    /// The name `--pattern` takes.
    pub fn name(self) -> &'static str {
        match self {
            Pattern::Grid => "grid",
            Pattern::Rotated => "rotated",
            Pattern::Jittered => "jittered",
            Pattern::Sobol => "sobol",
        }
    }

    /// Whether, at N×N samples, each subpixel of the pixel's N×N split holds one sample: always,
    /// but for Sobol' points where N is not a power of two. (The grid, the rotated grid and
    /// jitter put sample k in subpixel (k mod N, k div N); Sobol' points come in their own
    /// order.)
    pub fn stratified(self, n: u32) -> bool {
        self != Pattern::Sobol || n.is_power_of_two()
    }

    /// Whether the places differ from pixel to pixel (drawn from a hash of the pixel and the
    /// seed); the grid and the rotated grid are the same in every pixel.
    pub fn is_random(self) -> bool {
        matches!(self, Pattern::Jittered | Pattern::Sobol)
    }
}

/// The largest [`Real`] below 1: where rounding would carry an offset onto the next pixel's
/// edge, it stops here instead.
const BELOW_ONE: Real = 1.0 - Real::EPSILON / 2.0;

/// The sample pattern of one pixel at N×N samples: [`Self::offset`] gives each sample's place.
#[derive(Clone, Copy, Debug)]
pub struct PixelPattern {
    pattern: Pattern,
    n: u32,
    /// 1/N, the grid's subpixel side.
    step: Real,
    /// The pixel's hash (random patterns only): jitter draws from it.
    key: u32,
    /// The seeds of the Sobol' scrambles of the two axes, from the key.
    scramble: [u32; 2],
}

impl PixelPattern {
    /// Pixel (`x`, `y`)'s `pattern` of `n`×`n` samples (`n` ≥ 1), its randomness drawn from
    /// `seed`: another seed gives an independent pattern.
    #[inline]
    pub fn new(pattern: Pattern, n: u32, seed: u32, (x, y): (u32, u32)) -> Self {
        let key = if pattern.is_random() {
            hash(&[seed, x, y])
        } else {
            0
        };
        let scramble = match pattern {
            Pattern::Sobol => [hash(&[key, 0]), hash(&[key, 1])],
            _ => [0; 2],
        };
        Self {
            pattern,
            n,
            step: 1.0 / n as Real,
            key,
            scramble,
        }
    }

    /// Sample `k`'s place in the pixel (0 ≤ k < N²), in pixels from its top-left corner, each
    /// coordinate in [0, 1). Only the set of all N² places is meant to be even, not a run of them
    /// ([`Pattern::stratified`] says how).
    #[inline]
    pub fn offset(&self, k: u32) -> (Real, Real) {
        let n = self.n;
        let (i, j) = (k % n, k / n);
        match self.pattern {
            Pattern::Grid => {
                // The report's arithmetic exactly, so that the images stay bit for bit.
                let step = self.step;
                ((i as Real + 0.5) * step, (j as Real + 0.5) * step)
            }
            Pattern::Rotated => {
                // Lattice basis (1/N, -1/N²) and (1/N², 1/N): subpixel (i, j), shifted within
                // it by its row (x) and by its column counted from the right (y).
                let (n, i, j) = (n as Real, i as Real, j as Real);
                ((i + (j + 0.5) / n) / n, (j + (n - 1.0 - i + 0.5) / n) / n)
            }
            Pattern::Jittered => {
                let u = unit(hash(&[self.key, k, 0]));
                let v = unit(hash(&[self.key, k, 1]));
                let n = n as Real;
                (
                    ((i as Real + u) / n).min(BELOW_ONE),
                    ((j as Real + v) / n).min(BELOW_ONE),
                )
            }
            Pattern::Sobol => {
                let (sx, sy) = self.sobol(k);
                (unit(sx), unit(sy))
            }
        }
    }

    /// Sobol' point `k`, scrambled, as 32-bit fixed-point fractions.
    #[inline]
    fn sobol(&self, k: u32) -> (u32, u32) {
        (
            owen_scramble(sobol_0(k), self.scramble[0]),
            owen_scramble(sobol_1(k), self.scramble[1]),
        )
    }

    /// For adaptive refinement: `out[j·N + i]` (`out` holds N² places) becomes the place of a
    /// sample of subpixel (i, j), in pixels from the pixel's top-left corner, so that a square
    /// of subpixels can be valued by its own samples. Where the pattern is not
    /// [`Pattern::stratified`], the N² samples in index order instead: then only the mean of
    /// all of them stands for anything, which is how adaptive sampling uses grids that do not
    /// halve (it takes every subpixel at once).
    pub fn subpixels(&self, out: &mut [(Real, Real)]) {
        let n = self.n;
        match self.pattern {
            Pattern::Grid => {
                // Adaptive sampling's own arithmetic (centre / N, not centre × 1/N), so that its
                // images stay bit for bit too.
                for (k, place) in out.iter_mut().enumerate() {
                    let (i, j) = (k as u32 % n, k as u32 / n);
                    *place = ((i as Real + 0.5) / n as Real, (j as Real + 0.5) / n as Real);
                }
            }
            Pattern::Sobol if n.is_power_of_two() && n > 1 => {
                // The top log2 N bits of each coordinate name the subpixel; each gets one point
                // (the (0, 2m, 2)-net property, which Owen scrambling keeps).
                let shift = 32 - n.trailing_zeros();
                for k in 0..n * n {
                    let (sx, sy) = self.sobol(k);
                    let cell = (sy >> shift) * n + (sx >> shift);
                    out[cell as usize] = (unit(sx), unit(sy));
                }
            }
            _ => {
                for (k, place) in out.iter_mut().enumerate() {
                    *place = self.offset(k as u32);
                }
            }
        }
    }
}

/// A 32-bit fixed-point fraction as a [`Real`] in [0, 1): its top 24 bits, which every [`Real`]
/// holds exactly, so that none rounds up to 1.
#[inline]
fn unit(bits: u32) -> Real {
    (bits >> 8) as Real * (1.0 / (1u32 << 24) as Real)
}

/// The PCG hash: one step of the PCG family's linear congruential generator followed by its
/// RXS-M-XS output permutation (O'Neill, "PCG: A Family of Simple Fast Space-Efficient
/// Statistically Good Algorithms for Random Number Generation", 2014), the hash Jarzynski and
/// Olano recommend for rendering ("Hash Functions for GPU Rendering", JCGT 9(3), 2020). A
/// bijection on u32.
#[inline]
pub fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// A hash of several words, nested as Jarzynski and Olano build multi-dimensional hashes from
/// a one-dimensional one: pcg(pcg(pcg(a) + b) + c).
#[inline]
pub fn hash(words: &[u32]) -> u32 {
    words.iter().fold(0, |h, &w| pcg(h.wrapping_add(w)))
}

/// The first dimension of the Sobol' sequence: the van der Corput radical inverse in base 2,
/// as a 32-bit fraction.
#[inline]
fn sobol_0(k: u32) -> u32 {
    k.reverse_bits()
}

/// The second dimension of the Sobol' sequence, as a 32-bit fraction: its direction numbers
/// come from the primitive polynomial x + 1, v₁ = 1/2 and vᵢ = vᵢ₋₁ ⊕ (vᵢ₋₁ / 2) (the Pascal
/// matrix mod 2; Joe and Kuo's table starts with it). With [`sobol_0`] it makes a
/// (0, 2)-sequence: every run of 2^m points from a multiple of 2^m is a (0, m, 2)-net.
#[inline]
fn sobol_1(k: u32) -> u32 {
    let (mut k, mut v, mut x) = (k, 1u32 << 31, 0u32);
    while k != 0 {
        if k & 1 != 0 {
            x ^= v;
        }
        k >>= 1;
        v ^= v >> 1;
    }
    x
}

/// Owen's nested uniform scramble of a 32-bit fraction, in the hash-based form of Burley 2020
/// (the Laine–Karras permutation on the reversed bits, with Burley's constants): each bit is
/// flipped or not by a hash of the bits above it and the seed, so that points in one
/// elementary box stay together in one box, and nets stay nets.
#[inline]
fn owen_scramble(x: u32, seed: u32) -> u32 {
    let mut x = x.reverse_bits();
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x.reverse_bits()
}

#[cfg(test)]
mod tests {
    use super::*;

    const PIXELS: [(u32, u32); 5] = [(0, 0), (1, 0), (0, 1), (517, 33), (16383, 16383)];

    fn places(pattern: Pattern, n: u32, seed: u32, pixel: (u32, u32)) -> Vec<(Real, Real)> {
        let p = PixelPattern::new(pattern, n, seed, pixel);
        (0..n * n).map(|k| p.offset(k)).collect()
    }

    #[test]
    fn every_sample_lies_inside_its_pixel() {
        for pattern in Pattern::ALL {
            for n in 1..=16 {
                for seed in [0, 1, 0xdead_beef] {
                    for pixel in PIXELS {
                        for (x, y) in places(pattern, n, seed, pixel) {
                            assert!(
                                (0.0..1.0).contains(&x) && (0.0..1.0).contains(&y),
                                "{pattern:?} {n}x{n} at {pixel:?}: ({x}, {y})"
                            );
                        }
                    }
                }
            }
        }
    }

    /// The subpixel (column, row) of an N×N split a place lies in.
    fn subpixel((x, y): (Real, Real), n: u32) -> (u32, u32) {
        ((x * n as Real) as u32, (y * n as Real) as u32)
    }

    #[test]
    fn stratified_patterns_put_one_sample_in_each_subpixel() {
        for pattern in Pattern::ALL {
            for n in 1..=16 {
                if !pattern.stratified(n) {
                    continue;
                }
                for pixel in PIXELS {
                    let p = PixelPattern::new(pattern, n, 7, pixel);
                    let mut seen = vec![false; (n * n) as usize];
                    for k in 0..n * n {
                        let (i, j) = subpixel(p.offset(k), n);
                        if pattern != Pattern::Sobol {
                            assert_eq!((i, j), (k % n, k / n), "{pattern:?} {n}x{n}, sample {k}");
                        }
                        let cell = &mut seen[(j * n + i) as usize];
                        assert!(
                            !*cell,
                            "{pattern:?} {n}x{n} at {pixel:?}: two in ({i}, {j})"
                        );
                        *cell = true;
                    }
                }
            }
        }
    }

    #[test]
    fn sobol_points_are_a_net_at_every_power_of_two() {
        // N² = 2^m points: one in each box of every split into 2^a × 2^(m-a) boxes.
        for n in [2u32, 4, 8, 16] {
            let m = 2 * n.trailing_zeros();
            for pixel in PIXELS {
                for seed in [0, 3] {
                    let points = places(Pattern::Sobol, n, seed, pixel);
                    for a in 0..=m {
                        let (cols, rows) = (1u32 << a, 1u32 << (m - a));
                        let mut seen = vec![false; (cols * rows) as usize];
                        for &(x, y) in &points {
                            let (c, r) = ((x * cols as Real) as u32, (y * rows as Real) as u32);
                            let box_ = &mut seen[(r * cols + c) as usize];
                            assert!(!*box_, "{n}x{n} at {pixel:?}: two in {cols}x{rows} box");
                            *box_ = true;
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn subpixels_gives_each_subpixel_its_own_sample() {
        for pattern in Pattern::ALL {
            for n in [1, 2, 3, 4, 5, 8, 16] {
                let mut out = vec![(Real::NAN, Real::NAN); (n * n) as usize];
                let p = PixelPattern::new(pattern, n, 11, (40, 9));
                p.subpixels(&mut out);
                let mut all: Vec<_> = out.clone();
                let mut samples = places(pattern, n, 11, (40, 9));
                if pattern != Pattern::Grid {
                    // The same points as the uniform sampler's, in another order.
                    let key = |p: &(Real, Real)| (p.0.to_bits(), p.1.to_bits());
                    all.sort_by_key(key);
                    samples.sort_by_key(key);
                    assert_eq!(all, samples, "{pattern:?} {n}x{n}");
                }
                if pattern.stratified(n) {
                    for (k, &place) in out.iter().enumerate() {
                        let k = k as u32;
                        assert_eq!(subpixel(place, n), (k % n, k / n), "{pattern:?} {n}x{n}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_grid_is_the_reports() {
        let p = PixelPattern::new(Pattern::Grid, 4, 99, (3, 5));
        assert_eq!(p.offset(0), (0.125, 0.125));
        assert_eq!(p.offset(6), (0.625, 0.375));
        // RGSS: one of its two mirror images.
        let r = places(Pattern::Rotated, 2, 0, (3, 5));
        assert_eq!(
            r,
            [
                (0.125, 0.375),
                (0.625, 0.125),
                (0.375, 0.875),
                (0.875, 0.625)
            ]
        );
    }

    #[test]
    fn the_rotated_grid_gives_every_sample_its_own_column_and_row() {
        for n in 1..=16u32 {
            let points = places(Pattern::Rotated, n, 0, (0, 0));
            let nn = n * n;
            for axis in 0..2 {
                let mut seen = vec![false; nn as usize];
                for p in &points {
                    let v = if axis == 0 { p.0 } else { p.1 };
                    let slot = &mut seen[(v * nn as Real) as usize];
                    assert!(!*slot, "{n}x{n}: two samples share a line on axis {axis}");
                    *slot = true;
                }
            }
        }
    }

    #[test]
    fn patterns_are_deterministic_and_differ_between_pixels_and_seeds() {
        for pattern in [Pattern::Jittered, Pattern::Sobol] {
            let a = places(pattern, 4, 5, (10, 20));
            assert_eq!(a, places(pattern, 4, 5, (10, 20)), "{pattern:?}");
            assert_ne!(a, places(pattern, 4, 5, (11, 20)), "{pattern:?}");
            assert_ne!(a, places(pattern, 4, 5, (10, 21)), "{pattern:?}");
            assert_ne!(a, places(pattern, 4, 6, (10, 20)), "{pattern:?}");
        }
        for pattern in [Pattern::Grid, Pattern::Rotated] {
            let a = places(pattern, 3, 0, (0, 0));
            assert_eq!(a, places(pattern, 3, 8, (700, 2)), "{pattern:?}");
        }
    }

    #[test]
    fn jitter_is_uniform_within_a_subpixel() {
        // 1×1 jitter over 64×64 pixels: the mean offset near 1/2, each quarter of the pixel
        // near a quarter of the points.
        let mut sum = (0.0, 0.0);
        let mut quarters = [0u32; 4];
        let count = 64 * 64;
        for y in 0..64 {
            for x in 0..64 {
                let (u, v) = PixelPattern::new(Pattern::Jittered, 1, 0, (x, y)).offset(0);
                sum = (sum.0 + u, sum.1 + v);
                quarters[(u >= 0.5) as usize + 2 * (v >= 0.5) as usize] += 1;
            }
        }
        let mean = (sum.0 / count as Real, sum.1 / count as Real);
        assert!(
            (mean.0 - 0.5).abs() < 0.02 && (mean.1 - 0.5).abs() < 0.02,
            "{mean:?}"
        );
        for q in quarters {
            assert!((q as i64 - count as i64 / 4).abs() < 120, "{quarters:?}");
        }
    }

    #[test]
    fn the_hash_is_pcg() {
        // Jarzynski and Olano's pcg: pcg(0) from their reference code.
        assert_eq!(pcg(0), 129_708_002);
        assert_ne!(hash(&[1, 2]), hash(&[2, 1]));
    }
}
