//! Adaptive supersampling: sample where the picture changes, not everywhere.
//!
//! In the spirit of Whitted (1980) and POV-Ray's `+AM2`: every pixel first gets its four
//! corners, shared with its neighbours (one sample a pixel). Where they agree, the pixel is
//! their mean. Where they do not, the pixel is split into four squares, each judged the same
//! way by its own corners, down to the finest N×N grid; squares that agree are averaged.
//!
//! "Agree" is more than colour within the threshold. Two samples that hit different objects,
//! different cells of a pattern (checker squares, Julia escape counts), or whose hit points see
//! different lights, mark an edge even where the colours happen to match. And a square is never
//! taken as flat where a feature could hide between its corners:
//! - where the outline of some object seen from the eye may pass through it, since a thin part
//!   of an object, or a sliver between two, need touch no corner;
//! - where, seen from a light, some object's outline may pass between the corners' hit points,
//!   since a thin shadow need touch no corner either.
//!
//! Where outlines may pass is the [`EdgeOracle`]'s to say: the plan's screen tiles and light
//! buffers know ([`crate::accel::PlanEdges`]); [`crate::edges::Anywhere`] claims they may pass
//! everywhere, which refines every square the colours do not settle.
//!
//! Such squares are split down to the finest cells along the outline, so any part of an object
//! wider than a finest cell meets a sample: a feature is skipped only if it is thinner than the
//! finest grid, or if it lies inside one object's outline without being a silhouette, a shadow
//! or a texture cell (detail seen in a mirror or through glass, fractal detail inside a Julia
//! cell).
//!
//! The same outlines let a split square hand its corners' shadow answers on to the samples
//! inside it, where the corners lie on one flat sheet and agree about a light
//! ([`ShadowHint`]): those samples trace what they would anyway, minus the
//! shadow rays whose answer is known.
//!
//! The finest cells are valued by the sample the [`Pattern`] puts in each (by default its
//! centre); corners stay on the pixel lattice, which neighbours share, whatever the pattern.
//!
//! Every sample is a pure function of its position, so the image is the same for any thread
//! count; lines (rows, or columns for [`Order::Columns`]) are rendered in bands of [`BAND`] so
//! that the corner lines are shared, and handed on line by line.

use super::{for_each_tile_run, Eye, Pattern, PixelPattern};
use crate::edges::EdgeOracle;
use crate::image::{to_bytes, Line, Order};
use crate::math::{Color, Real};
use crate::texture::TextureFilter;
use crate::trace::{Detail, PrimarySample, ShadowBits, ShadowHint, Spacing, Tracer};
use crate::visibility::{Candidates, Visibility};
use std::sync::atomic::{AtomicBool, Ordering};

/// Lines rendered together, sharing their corner lines.
pub const BAND: u32 = 4;

/// Settings of the adaptive mode; the finest grid a pixel may reach is the render's N×N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// Largest channel difference (in [0, 1]) between a pixel's samples that still counts as
    /// flat.
    pub threshold: Real,
}

/// One evaluated sample, its colour clamped ([`PrimarySample::clamped`]), with its cell radius.
type Sample = PrimarySample;

/// The sample at image position (`x`, `y`), taking `hint`'s shadow answers, its textures
/// filtered over `spacing` pixels if given. Every sample kept is a corner of a square that is
/// judged flat or not, so it comes with its cell radius (from the same orbit as the colour, on
/// a Julia plane); cell centres are never kept ([`PixelSampler::centres`]).
fn sample<V: Visibility + ?Sized>(
    eye: &Eye,
    tracer: &mut Tracer<'_, V>,
    hint: Option<ShadowHint>,
    (x, y): (Real, Real),
    spacing: Option<Real>,
) -> Sample {
    let mut seen = Sample::default();
    trace_points(eye, tracer, [(x, y)], hint, (Detail::Edges, spacing), |s| {
        seen = s.clamped()
    });
    seen
}

/// Traces the primary samples at the image positions `points` in order, in runs that lie in
/// tiles with the same candidates, and calls `each` with each one. With a spacing (in pixels),
/// their textures are filtered over footprints of that size.
fn trace_points<V: Visibility + ?Sized>(
    eye: &Eye,
    tracer: &mut Tracer<'_, V>,
    points: impl IntoIterator<Item = (Real, Real)>,
    hint: Option<ShadowHint>,
    (detail, spacing): (Detail, Option<Real>),
    mut each: impl FnMut(PrimarySample),
) {
    let spacing = spacing.map(|pixels| Spacing {
        projection: eye.projection(),
        pixels,
    });
    let tiles = eye.tiles();
    let tile_of = |&(x, y): &(Real, Real)| tiles.candidates_at(x, y);
    for_each_tile_run(
        points.into_iter(),
        tile_of,
        usize::MAX,
        |run, candidates| {
            let rays = run.map(|(x, y)| eye.ray(x, y));
            let how = (detail, spacing);
            tracer.trace_primaries(rays, Candidates::Among(candidates), hint, how, &mut each);
            true
        },
    );
}

impl Adaptive {
    fn differ(&self, samples: &[Sample]) -> bool {
        let first = samples[0];
        let (mut lo, mut hi) = (first.color, first.color);
        for s in &samples[1..] {
            if s.first != first.first {
                return true;
            }
            lo = lo.min(s.color);
            hi = hi.max(s.color);
        }
        (hi - lo).max_element() > self.threshold
    }
}

/// Per-worker buffers, allocated once per render.
pub(crate) struct Buffers {
    corners: Vec<Sample>,
    /// The (N+1)² lattice of the pixel being refined; `None` where not sampled yet.
    lattice: Vec<Option<Sample>>,
    /// The line being rendered, RGB.
    row: Vec<u8>,
    /// Primary samples per pixel of the line (see [`Refinement::render_band`]).
    spent: Vec<u32>,
    /// The place of each finest cell's sample in the pixel being refined
    /// ([`PixelPattern::subpixels`]).
    subpixels: Vec<(Real, Real)>,
}

impl Buffers {
    /// Buffers for lines of `along` pixels refined down to `finest`.
    pub(crate) fn new(along: u32, finest: u32) -> Self {
        let side = finest as usize + 1;
        Self {
            corners: vec![Sample::default(); (BAND as usize + 1) * (along as usize + 1)],
            lattice: vec![None; side * side],
            row: vec![0; along as usize * 3],
            spent: vec![0; along as usize],
            subpixels: vec![(0.5, 0.5); finest as usize * finest as usize],
        }
    }
}

/// One adaptive render: the settings, N, and what judging a square needs besides its samples.
pub(crate) struct Refinement<'a, O: ?Sized> {
    /// The settings.
    pub adaptive: Adaptive,
    /// N: the finest grid a pixel may reach is N×N cells, (N+1)² lattice samples.
    pub n: u32,
    /// Where primary rays come from.
    pub eye: &'a Eye,
    /// Where outlines and shadow edges may pass.
    pub edges: &'a O,
    /// The size of the region rendered (the image, unless a region was asked for).
    pub size: (u32, u32),
    /// The image position of the region's top-left pixel: lines are numbered within the
    /// region, and each sample lies where it lies in the image.
    pub origin: (u32, u32),
    /// Where in its finest cell each cell's sample lies.
    pub pattern: Pattern,
    /// The seed of a random pattern's numbers.
    pub seed: u32,
    /// Whether textures are filtered, each sample over the squares it is a corner of (or its
    /// finest cell, for a cell's sample).
    pub filter: TextureFilter,
}

impl<O: EdgeOracle + ?Sized> Refinement<'_, O> {
    /// The spacing, in pixels, to filter a sample's textures over if they are filtered, where
    /// the sample is one of squares `cells` finest cells a side.
    fn spacing(&self, cells: u32) -> Option<Real> {
        self.filter
            .filters()
            .then(|| cells as Real / self.n.max(1) as Real)
    }

    /// Renders the band of lines (rows or columns, as `order` says) from `line0` (at most
    /// [`BAND`], fewer at the bottom or right edge), calling `on_line(line, bytes, samples)` for
    /// each in order, where `samples[i]` counts the primary samples pixel i of the line took:
    /// one for its share of the corners that neighbours share, plus every sample its refinement
    /// traced. Returns `false` if `cancel` was raised. A pixel's value depends on its own
    /// corners and refinement only, so it is the same in either order.
    pub(crate) fn render_band<V: Visibility + ?Sized>(
        &self,
        tracer: &mut Tracer<'_, V>,
        (order, line0): (Order, u32),
        buffers: &mut Buffers,
        cancel: &AtomicBool,
        on_line: &(impl Fn(Line, &[u8], &[u32]) + Sync),
    ) -> bool {
        let (count, along) = order.lines(self.size);
        let lines = BAND.min(count - line0);
        if !self.corner_lines(tracer, (order, line0), lines, buffers, cancel) {
            return false;
        }
        let n = self.n.max(1);
        // A pattern that is the same in every pixel is placed once; a random one per pixel.
        if !self.pattern.is_random() {
            PixelPattern::new(self.pattern, n, self.seed, (0, 0)).subpixels(&mut buffers.subpixels);
        }
        let stride = along as usize + 1;
        for r in 0..lines {
            let line = order.line(line0 + r);
            for p in 0..along {
                if cancel.load(Ordering::Relaxed) {
                    return false;
                }
                let at = |dr: u32, dp: u32| {
                    buffers.corners[(r + dr) as usize * stride + (p + dp) as usize]
                };
                // Top-left, top-right, bottom-left, bottom-right, in either order.
                let corners = match order {
                    Order::Rows => [at(0, 0), at(0, 1), at(1, 0), at(1, 1)],
                    Order::Columns => [at(0, 0), at(1, 0), at(0, 1), at(1, 1)],
                };
                let before = tracer.counts.primary;
                let (x, y) = line.pixel(p);
                let at = (self.origin.0 + x, self.origin.1 + y);
                let value = self.pixel(tracer, at, &corners, buffers);
                buffers.spent[p as usize] = 1 + (tracer.counts.primary - before) as u32;
                let px = &mut buffers.row[p as usize * 3..p as usize * 3 + 3];
                px.copy_from_slice(&to_bytes(value));
            }
            on_line(line, &buffers.row, &buffers.spent);
        }
        true
    }

    /// Samples the corner lattice of the band of `lines` lines from `line0`: lattice lines
    /// `line0..=line0 + lines`, points `0..=along`, into `buffers.corners`. Returns `false` if
    /// `cancel` was raised.
    fn corner_lines<V: Visibility + ?Sized>(
        &self,
        tracer: &mut Tracer<'_, V>,
        (order, line0): (Order, u32),
        lines: u32,
        buffers: &mut Buffers,
        cancel: &AtomicBool,
    ) -> bool {
        let along = order.lines(self.size).1;
        let stride = along as usize + 1;
        // Lattice point p of lattice line l: (x, y) = (p, l) for rows, (l, p) for columns.
        let (ox, oy) = self.origin;
        let point = |l: u32, p: u32| match order {
            Order::Rows => ((ox + p) as Real, (oy + l) as Real),
            Order::Columns => ((ox + l) as Real, (oy + p) as Real),
        };
        for r in 0..=lines {
            if cancel.load(Ordering::Relaxed) {
                return false;
            }
            let lattice_line = &mut buffers.corners[r as usize * stride..(r as usize + 1) * stride];
            let mut out = lattice_line.iter_mut();
            let corners = (0..=along).map(|p| point(line0 + r, p));
            let how = (Detail::Edges, self.spacing(self.n.max(1)));
            trace_points(self.eye, tracer, corners, None, how, |sample| {
                if let Some(s) = out.next() {
                    *s = sample.clamped();
                }
            });
        }
        true
    }

    /// The value of pixel (`x`, `y`), whose lattice corners are `corners`: their mean where the
    /// pixel is flat, else its refinement on the pixel's lattice.
    fn pixel<V: Visibility + ?Sized>(
        &self,
        tracer: &mut Tracer<'_, V>,
        (x, y): (u32, u32),
        corners: &[Sample; 4],
        buffers: &mut Buffers,
    ) -> Color {
        let n = self.n.max(1);
        let pixel = Square {
            x: x as Real,
            y: y as Real,
            side: 1.0,
        };
        if n == 1 || self.flat(corners, pixel) {
            return mean(corners);
        }
        // Refine on the pixel's lattice, reusing its corners.
        if self.pattern.is_random() {
            PixelPattern::new(self.pattern, n, self.seed, (x, y)).subpixels(&mut buffers.subpixels);
        }
        let side = n as usize + 1;
        let lattice = &mut buffers.lattice;
        lattice.fill(None);
        lattice[0] = Some(corners[0]);
        lattice[n as usize] = Some(corners[1]);
        lattice[n as usize * side] = Some(corners[2]);
        lattice[n as usize * side + n as usize] = Some(corners[3]);
        let mut sampler = PixelSampler {
            eye: self.eye,
            tracer,
            lattice,
            side,
            grid: PixelGrid {
                x: pixel.x,
                y: pixel.y,
                n,
            },
            subpixels: &buffers.subpixels,
            hint: None,
            filter: self.filter,
        };
        with_shadow_hint(corners, self, &mut sampler, |sampler| {
            if n.is_power_of_two() {
                split(self, sampler, corners, (0, 0), n)
            } else {
                // Grids that do not halve evenly are sampled whole, as uniform N×N does.
                sampler.centres(0, 0, n)
            }
        })
    }
}

/// A square of the image: top-left corner and side, in pixels.
#[derive(Clone, Copy, Debug)]
struct Square {
    x: Real,
    y: Real,
    side: Real,
}

/// The finest lattice of one pixel: `n` cells a side, from the pixel's top-left corner.
#[derive(Clone, Copy, Debug)]
struct PixelGrid {
    x: Real,
    y: Real,
    n: u32,
}

impl PixelGrid {
    /// The image position of lattice position (`i`, `j`), in finest cells.
    fn at(&self, i: Real, j: Real) -> (Real, Real) {
        (self.x + i / self.n as Real, self.y + j / self.n as Real)
    }

    /// The square of lattice cells from corner (`i`, `j`) with `size` cells a side.
    fn square(&self, i: u32, j: u32, size: u32) -> Square {
        let cell = 1.0 / self.n as Real;
        Square {
            x: self.x + i as Real * cell,
            y: self.y + j as Real * cell,
            side: size as Real * cell,
        }
    }
}

fn mean(corners: &[Sample; 4]) -> Color {
    (corners[0].color + corners[1].color + corners[2].color + corners[3].color) / 4.0
}

impl<O: EdgeOracle + ?Sized> Refinement<'_, O> {
    /// Whether a square whose corners are `corners` can be taken as their mean: they agree,
    /// and no object's outline may pass through it (where a thin part of an object, or a
    /// sliver between two, could hide between the corners), nor a shadow edge between their
    /// hit points.
    fn flat(&self, corners: &[Sample; 4], square: Square) -> bool {
        // The square's size on the surface: its longer diagonal between hit points.
        let spread = || {
            (corners[0].point - corners[3].point)
                .length()
                .max((corners[1].point - corners[2].point).length())
        };
        // Past `differ`, the corners met one object, or all missed: then there is no texture
        // (and no hit points to measure a spread between: theirs are NaN).
        let object = corners[0].first.object;
        !self.adaptive.differ(corners)
            && (object == 0 || corners.iter().all(|c| c.cell_radius >= spread()))
            && !self.edges.outline_may_cross(
                (square.x, square.x + square.side),
                (square.y, square.y + square.side),
            )
            && (object == 0
                || !self
                    .edges
                    .shadow_edge_may_pass(object as usize - 1, &corners.map(|c| c.point)))
    }
}

/// The samples of one pixel being refined, on its (N+1)² lattice.
struct PixelSampler<'s, 't, 'a, V: ?Sized> {
    eye: &'s Eye,
    tracer: &'t mut Tracer<'a, V>,
    /// `None` where not sampled yet; lattice points are kept for the squares that share them.
    lattice: &'s mut [Option<Sample>],
    side: usize,
    grid: PixelGrid,
    /// The place in the pixel of each finest cell's sample, row by row.
    subpixels: &'s [(Real, Real)],
    /// The shadow answers the square being refined hands on to its samples
    /// ([`with_shadow_hint`]).
    hint: Option<ShadowHint>,
    /// Whether textures are filtered.
    filter: TextureFilter,
}

impl<V: Visibility + ?Sized> PixelSampler<'_, '_, '_, V> {
    /// The spacing to filter the textures of lattice point (`i`, `j`) over, if they are
    /// filtered: the side of the largest squares it is a corner of, which its coordinates say
    /// (the largest power of two dividing both, up to the pixel), so that a point's sample is
    /// the same whichever square asks first. Grids that do not halve evenly have only the
    /// pixel's corners.
    fn spacing(&self, i: u32, j: u32) -> Option<Real> {
        let n = self.grid.n;
        self.filter.filters().then(|| {
            if !n.is_power_of_two() {
                return 1.0;
            }
            let level = |k: u32| if k == 0 { n } else { 1 << k.trailing_zeros() };
            level(i).min(level(j)).min(n) as Real / n as Real
        })
    }

    /// The lattice point at the top-left corner of cell (`i`, `j`), sampled once.
    fn corner(&mut self, i: u32, j: u32) -> Sample {
        let k = j as usize * self.side + i as usize;
        if let Some(s) = self.lattice[k] {
            return s;
        }
        let at = self.grid.at(i as Real, j as Real);
        let s = sample(self.eye, self.tracer, self.hint, at, self.spacing(i, j));
        self.lattice[k] = Some(s);
        s
    }

    /// Samples those of the lattice points `points` that are not sampled yet, in runs that lie
    /// in one screen tile, for [`Self::corner`] to find. Every sample is what it would be
    /// alone, so the image does not change.
    fn corners_ahead(&mut self, points: [(u32, u32); 5]) {
        let (grid, side) = (self.grid, self.side);
        let mut todo = [(0, 0); 5];
        let mut count = 0;
        for p in points {
            if self.lattice[p.1 as usize * side + p.0 as usize].is_none() {
                todo[count] = p;
                count += 1;
            }
        }
        let todo = &todo[..count];
        let Some(&(i0, j0)) = todo.first() else {
            return;
        };
        // The points a square's quarters add all lie on one level.
        let spacing = self.spacing(i0, j0);
        debug_assert!(todo.iter().all(|&(i, j)| self.spacing(i, j) == spacing));
        let positions = todo.iter().map(|&(i, j)| grid.at(i as Real, j as Real));
        let (lattice, mut out) = (&mut *self.lattice, todo.iter());
        trace_points(
            self.eye,
            self.tracer,
            positions,
            self.hint,
            (Detail::Edges, spacing),
            |sample| {
                if let Some(&(i, j)) = out.next() {
                    lattice[j as usize * side + i as usize] = Some(sample.clamped());
                }
            },
        );
    }

    /// The mean of the samples of the `size`×`size` cells from cell (`i`, `j`) (their centres
    /// for [`Pattern::Grid`]), in row order, in runs that lie in one screen tile. These
    /// samples are never judged, so they need no cell radius, and each is sampled once.
    fn centres(&mut self, i: u32, j: u32, size: u32) -> Color {
        let (grid, subpixels) = (self.grid, self.subpixels);
        let positions = (0..size * size).map(|k| {
            let (ci, cj) = (i + k % size, j + k / size);
            let (ox, oy) = subpixels[(cj * grid.n + ci) as usize];
            (grid.x + ox, grid.y + oy)
        });
        let mut sum = Color::ZERO;
        let spacing = self.filter.filters().then(|| 1.0 / grid.n as Real);
        trace_points(
            self.eye,
            self.tracer,
            positions,
            self.hint,
            (Detail::Colour, spacing),
            |s| sum += s.clamped().color,
        );
        sum / (size * size) as Real
    }
}

/// The mean colour of the lattice square with corner (`i`, `j`) and side `size` (a power of
/// two), splitting it in four while it is not flat (Whitted 1980): an edge costs samples along
/// its length, not over the whole pixel, and a square an outline crosses is split down to the
/// finest cells, so that any part of an object wider than a finest cell meets a sample.
///
/// The finest cells are valued by their centres, not by the mean of their corners: the corner
/// mean of a fully split pixel is the trapezoidal rule, which weighs the pixel's border half and
/// so filters each edge a quarter cell wider than a pixel is; centres give exactly uniform N×N's
/// box filter where a pixel is split all the way (docs/adaptive-sampling.md).
fn subdivide<O: EdgeOracle + ?Sized, V: Visibility + ?Sized>(
    refinement: &Refinement<'_, O>,
    sampler: &mut PixelSampler<'_, '_, '_, V>,
    i: u32,
    j: u32,
    size: u32,
) -> Color {
    // A square of 2×2 cells is valued by its four centres ([`split`]): no square is smaller.
    debug_assert!(size >= 2);
    let corners = [
        sampler.corner(i, j),
        sampler.corner(i + size, j),
        sampler.corner(i, j + size),
        sampler.corner(i + size, j + size),
    ];
    if refinement.flat(&corners, sampler.grid.square(i, j, size)) {
        return mean(&corners);
    }
    with_shadow_hint(&corners, refinement, sampler, |sampler| {
        split(refinement, sampler, &corners, (i, j), size)
    })
}

/// Runs `f` with the shadow answers that the square with `corners` hands on to the samples
/// inside it ([`ShadowHint`]) set in the sampler, unless a larger square's are set already.
fn with_shadow_hint<O: EdgeOracle + ?Sized, V: Visibility + ?Sized, R>(
    corners: &[Sample; 4],
    refinement: &Refinement<'_, O>,
    sampler: &mut PixelSampler<'_, '_, '_, V>,
    f: impl FnOnce(&mut PixelSampler<'_, '_, '_, V>) -> R,
) -> R {
    if sampler.hint.is_some() {
        return f(sampler);
    }
    sampler.hint = shadow_hint(corners, refinement.edges);
    let value = f(sampler);
    sampler.hint = None;
    value
}

/// The shadow answers a square's corners give every sample inside it that hits their object:
/// those of the lights for which all four agree (the way clear, or stopped) and whose answers
/// carry over between their hit points ([`EdgeOracle::answers_carry_over`]).
fn shadow_hint<O: EdgeOracle + ?Sized>(corners: &[Sample; 4], edges: &O) -> Option<ShadowHint> {
    let object = corners[0].first.object;
    if object == 0 || corners.iter().any(|c| c.first.object != object) {
        return None;
    }
    let (mut clear, mut blocked) = (u32::MAX, u32::MAX);
    for c in corners {
        clear &= c.shadows.clear;
        blocked &= c.shadows.blocked;
    }
    // The lights all four corners agree about (only bits of the scene's lights are ever set).
    let agreed = clear | blocked;
    if agreed == 0 {
        return None;
    }
    let carried = edges.answers_carry_over(object as usize - 1, &corners.map(|c| c.point), agreed);
    let (clear, blocked) = (clear & carried, blocked & carried);
    (clear | blocked != 0).then_some(ShadowHint {
        object,
        bits: ShadowBits { clear, blocked },
    })
}

/// [`subdivide`] for a square already judged not flat: a refined pixel, or a square inside one.
fn split<O: EdgeOracle + ?Sized, V: Visibility + ?Sized>(
    refinement: &Refinement<'_, O>,
    sampler: &mut PixelSampler<'_, '_, '_, V>,
    corners: &[Sample; 4],
    (i, j): (u32, u32),
    size: u32,
) -> Color {
    // Texture detail finer than a finest cell at some corner (deep in a fractal): splitting
    // step by step would only add corners, so take every cell centre at once. A square of
    // 2×2 cells is valued by its four centres either way, in the order four quarters would
    // take them.
    if size == 2 || finer_texture(corners, size as Real) {
        return sampler.centres(i, j, size);
    }
    let half = size / 2;
    // The corners the four quarters add, as one batch where they can be.
    sampler.corners_ahead([
        (i + half, j),
        (i, j + half),
        (i + half, j + half),
        (i + size, j + half),
        (i + half, j + size),
    ]);
    (subdivide(refinement, sampler, i, j, half)
        + subdivide(refinement, sampler, i + half, j, half)
        + subdivide(refinement, sampler, i, j + half, half)
        + subdivide(refinement, sampler, i + half, j + half, half))
        / 4.0
}

/// Whether, at some corner of a square whose first corner hit an object, the texture cell
/// ends within 1/`cells` of the square's diagonal: detail finer than `cells` cells a side,
/// which corners alone cannot resolve.
fn finer_texture(corners: &[Sample; 4], cells: Real) -> bool {
    let spread = (corners[0].point - corners[3].point).length();
    corners[0].first.object != 0 && corners.iter().any(|c| c.cell_radius * cells < spread)
}

/// For each pixel of a `width`×`height` image in row order, whether its four corners lie on
/// one object whose texture has detail finer than the pixel ([`finer_texture`]): pixels whose
/// value no mean of corners can give, where any sampler must spend samples inside. The quality
/// benchmark measures how much of the error lies there.
pub(crate) fn texture_limited<V: Visibility + ?Sized>(
    eye: &Eye,
    tracer: &mut Tracer<'_, V>,
    (width, height): (u32, u32),
) -> Vec<bool> {
    let mut corner_row = |y: u32| -> Vec<Sample> {
        (0..=width)
            .map(|x| sample(eye, tracer, None, (x as Real, y as Real), None))
            .collect()
    };
    let mut mask = Vec::with_capacity(width as usize * height as usize);
    let mut top = corner_row(0);
    for y in 0..height {
        let bottom = corner_row(y + 1);
        for x in 0..width as usize {
            let corners = [top[x], top[x + 1], bottom[x], bottom[x + 1]];
            let one_object = corners
                .iter()
                .all(|c| c.first.object == corners[0].first.object);
            mask.push(one_object && finer_texture(&corners, 1.0));
        }
        top = bottom;
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::{Plan, PlanEdges};
    use crate::scene::load_file;
    use std::path::Path;

    /// Over squares of `side` pixels tiling a `size`² image of `scene`, takes each square's
    /// shadow hint from its corners and traces 4×4 samples inside it with and without the
    /// hint. Returns (squares with a hint, shadow rays the hint saved).
    fn sweep(scene: &str, size: u32, side: u32) -> (u32, u64) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/scenes")
            .join(scene);
        let scene = load_file(&path).expect("example scene loads");
        let plan = Plan::new(&scene);
        let eye = Eye::new(&scene, &scene.camera, (size, size));
        let edges = PlanEdges::new(&plan, &scene, scene.camera.eye, eye.tiles());
        let mut judge = Tracer::new(&scene, &plan);
        let mut plain = Tracer::new(&scene, &plan);
        let mut hinted = Tracer::new(&scene, &plan);
        let mut squares = 0;
        for y in (0..size).step_by(side as usize) {
            for x in (0..size).step_by(side as usize) {
                let (x0, y0, s) = (x as Real, y as Real, side as Real);
                let corners = [(0.0, 0.0), (s, 0.0), (0.0, s), (s, s)]
                    .map(|(dx, dy)| sample(&eye, &mut judge, None, (x0 + dx, y0 + dy), None));
                let Some(hint) = shadow_hint(&corners, &edges) else {
                    continue;
                };
                squares += 1;
                for k in 0..16 {
                    let (sx, sy) = (
                        x0 + (k % 4) as Real * s / 3.0,
                        y0 + (k / 4) as Real * s / 3.0,
                    );
                    let trace = |tracer: &mut Tracer<'_, Plan>, hint| {
                        let mut seen = None;
                        let points = [(sx, sy)];
                        trace_points(&eye, tracer, points, hint, (Detail::Edges, None), |s| {
                            seen = Some(s)
                        });
                        seen.expect("one sample")
                    };
                    let want = trace(&mut plain, None);
                    let got = trace(&mut hinted, Some(hint));
                    assert_eq!(
                        got.color, want.color,
                        "colour at ({sx}, {sy}) with {hint:?}"
                    );
                    assert_eq!(got.shadows, want.shadows, "at ({sx}, {sy})");
                }
            }
        }
        let saved = hinted.counts.shadow_rays_reused;
        assert_eq!(plain.counts.shadow, hinted.counts.shadow + saved);
        (squares, saved)
    }

    #[test]
    fn samples_inside_a_hinted_square_see_what_their_own_shadow_rays_would() {
        // Squares of 3 and 7 pixels at 120x120 span shadow edges, thin shadows and the
        // spotlight's cone; samples on their borders (k % 4 == 0 or 3) lie between corners too.
        for scene in [
            "mesh.ron",
            "default.ron",
            "thin.ron",
            "spotlight.ron",
            "julia.ron",
        ] {
            for side in [3, 7] {
                let (squares, saved) = sweep(scene, 120, side);
                assert!(
                    squares > 20,
                    "{scene}, side {side}: only {squares} hinted squares"
                );
                assert!(saved > 0, "{scene}, side {side}: no shadow ray saved");
            }
        }
    }
}
