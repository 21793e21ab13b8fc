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
//! - where the outline of some object seen from the eye passes through it (the screen tiles
//!   keep each object's projected outline, [`crate::accel::screen`]), since a thin part of an
//!   object, or a sliver between two, need touch no corner;
//! - where, seen from a light, some object's outline passes between the corners' hit points
//!   (the light buffers keep those outlines), since a thin shadow need touch no corner either.
//!
//! Such squares are split down to the finest cells along the outline, so any part of an object
//! wider than a finest cell meets a sample: a feature is skipped only if it is thinner than the
//! finest grid, or if it lies inside one object's outline without being a silhouette, a shadow
//! or a pattern cell (detail seen in a mirror or through glass, fractal detail inside a Julia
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

use super::{
    Eye, FirstHit, Pattern, PixelPattern, Primaries, PrimarySample, ShadowBits, ShadowHint,
};
use crate::accel::Plan;
use crate::image::{to_bytes, Line, Order};
use crate::math::{Color, Ray, Real, Vec3};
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

/// One evaluated sample.
#[derive(Clone, Copy, Debug, Default)]
struct Sample {
    color: Color,
    first: FirstHit,
    /// The primary hit point (NaN for a miss).
    point: Vec3,
    /// How far from it the pattern cell stays the same ([`crate::shape::Hints::pattern_radius`]).
    radius: Real,
    /// What its shadow rays found.
    shadows: ShadowBits,
}

impl From<PrimarySample> for Sample {
    /// The sample kept of a judged primary sample ([`Primaries::judged`]), its colour clamped.
    fn from(s: PrimarySample) -> Self {
        Self {
            color: s.color.clamp(Color::ZERO, Color::ONE),
            first: s.first,
            point: s.point,
            radius: s.pattern_radius,
            shadows: s.shadows,
        }
    }
}

/// The sample at image position (`x`, `y`), taking `hint`'s shadow answers. Every sample kept
/// is a corner of a square that is judged flat or not, so it comes with its pattern radius
/// (from the same orbit as the colour, on a Julia plane); cell centres are never kept
/// ([`PixelSampler::centres`]).
fn sample(
    eye: &Eye,
    primaries: &mut Primaries<'_, Plan>,
    hint: Option<ShadowHint>,
    x: Real,
    y: Real,
) -> Sample {
    let mut seen = Sample::default();
    let candidates = eye.tiles().candidates_at(x, y);
    primaries.judged([eye.ray(x, y)], candidates, hint, |s| seen = s.into());
    seen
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

/// One adaptive render: the settings, the finest grid, and what judging a square needs besides
/// its samples.
pub(crate) struct Refinement<'a> {
    /// The settings.
    pub adaptive: Adaptive,
    /// N: the finest grid a pixel may reach is N×N cells, (N+1)² lattice samples.
    pub finest: u32,
    /// Where primary rays come from, with the screen tiles' outlines.
    pub eye: &'a Eye,
    /// The light buffers' outlines.
    pub plan: &'a Plan,
    /// Per object, whether it cannot shadow itself where the eye sees it
    /// ([`Plan::shadows_only_others`]): its own outline from a light marks no shadow edge.
    pub shadows_only_others: &'a [bool],
    /// The image size.
    pub size: (u32, u32),
    /// Where in its finest cell each cell's sample lies.
    pub pattern: Pattern,
    /// The seed of a random pattern's numbers.
    pub seed: u32,
}

impl Refinement<'_> {
    /// Renders the band of lines (rows or columns, as `order` says) from `line0` (at most
    /// [`BAND`], fewer at the bottom or right edge), calling `on_line(line, bytes, samples)` for
    /// each in order, where `samples[i]` counts the primary samples pixel i of the line took:
    /// one for its share of the corners that neighbours share, plus every sample its refinement
    /// traced. Returns `false` if `cancel` was raised. A pixel's value depends on its own
    /// corners and refinement only, so it is the same in either order.
    pub(crate) fn render_band(
        &self,
        primaries: &mut Primaries<'_, Plan>,
        (order, line0): (Order, u32),
        buffers: &mut Buffers,
        cancel: &AtomicBool,
        on_line: &(impl Fn(Line, &[u8], &[u32]) + Sync),
    ) -> bool {
        let (count, along) = order.lines(self.size);
        let lines = BAND.min(count - line0);
        let stride = along as usize + 1;
        // Lattice point p of lattice line l: (x, y) = (p, l) for rows, (l, p) for columns.
        let point = |l: u32, p: u32| match order {
            Order::Rows => (p as Real, l as Real),
            Order::Columns => (l as Real, p as Real),
        };
        // The corner lattice of the band: lines line0..=line0+lines, points 0..=along.
        for r in 0..=lines {
            if cancel.load(Ordering::Relaxed) {
                return false;
            }
            let lattice_line = &mut buffers.corners[r as usize * stride..(r as usize + 1) * stride];
            let mut out = lattice_line.iter_mut();
            let corners = (0..=along).map(|p| point(line0 + r, p));
            for_each_tile_run(self.eye, corners, |rays, candidates| {
                primaries.judged(rays, candidates, None, |sample| {
                    if let Some(s) = out.next() {
                        *s = sample.into();
                    }
                });
            });
        }
        let n = self.finest.max(1);
        let side = n as usize + 1;
        // A pattern that is the same in every pixel is placed once; a random one per pixel.
        let random = self.pattern.is_random();
        if !random {
            PixelPattern::new(self.pattern, n, self.seed, (0, 0)).subpixels(&mut buffers.subpixels);
        }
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
                let (x, y) = line.pixel(p);
                let pixel = Square {
                    x: x as Real,
                    y: y as Real,
                    side: 1.0,
                };
                let before = primaries.counts().primary;
                let value = if n == 1 || self.flat(&corners, pixel) {
                    mean(&corners)
                } else {
                    // Refine on the pixel's lattice, reusing its corners.
                    if random {
                        PixelPattern::new(self.pattern, n, self.seed, (x, y))
                            .subpixels(&mut buffers.subpixels);
                    }
                    let lattice = &mut buffers.lattice;
                    lattice.fill(None);
                    lattice[0] = Some(corners[0]);
                    lattice[n as usize] = Some(corners[1]);
                    lattice[n as usize * side] = Some(corners[2]);
                    lattice[n as usize * side + n as usize] = Some(corners[3]);
                    let mut sampler = PixelSampler {
                        eye: self.eye,
                        primaries: &mut *primaries,
                        lattice,
                        side,
                        grid: PixelGrid {
                            x: pixel.x,
                            y: pixel.y,
                            n,
                        },
                        subpixels: &buffers.subpixels,
                        hint: None,
                    };
                    with_shadow_hint(&corners, self, &mut sampler, |sampler| {
                        if n.is_power_of_two() {
                            split(self, sampler, &corners, (0, 0), n)
                        } else {
                            // Grids that do not halve evenly are sampled whole, as uniform N×N
                            // does.
                            sampler.centres(0, 0, n)
                        }
                    })
                };
                buffers.spent[p as usize] = 1 + (primaries.counts().primary - before) as u32;
                let px = &mut buffers.row[p as usize * 3..p as usize * 3 + 3];
                px.copy_from_slice(&to_bytes(value));
            }
            on_line(line, &buffers.row, &buffers.spent);
        }
        true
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

impl Refinement<'_> {
    /// Whether a square whose corners are `corners` can be taken as their mean: they agree,
    /// and no object's outline passes through it (where a thin part of an object, or a sliver
    /// between two, could hide between the corners).
    fn flat(&self, corners: &[Sample; 4], square: Square) -> bool {
        // The square's size on the surface: its longer diagonal between hit points.
        let spread = || {
            (corners[0].point - corners[3].point)
                .length()
                .max((corners[1].point - corners[2].point).length())
        };
        // Past `differ`, the corners met one object, or all missed: then there is no pattern
        // (and no hit points to measure a spread between: theirs are NaN).
        !self.adaptive.differ(corners)
            && (corners[0].first.object == 0 || corners.iter().all(|c| c.radius >= spread()))
            && !self.eye.tiles().outline_crosses(
                (square.x, square.x + square.side),
                (square.y, square.y + square.side),
            )
            && (corners[0].first.object == 0 || {
                let index = corners[0].first.object - 1;
                let own = self.shadows_only_others[index as usize].then_some(index);
                !self
                    .plan
                    .shadow_edge_between(&corners.map(|c: Sample| c.point), own)
            })
    }
}

/// The samples of one pixel being refined, on its (N+1)² lattice.
struct PixelSampler<'s, 't, 'a> {
    eye: &'s Eye,
    primaries: &'t mut Primaries<'a, Plan>,
    /// `None` where not sampled yet; lattice points are kept for the squares that share them.
    lattice: &'s mut [Option<Sample>],
    side: usize,
    grid: PixelGrid,
    /// The place in the pixel of each finest cell's sample, row by row.
    subpixels: &'s [(Real, Real)],
    /// The shadow answers the square being refined hands on to its samples
    /// ([`with_shadow_hint`]).
    hint: Option<ShadowHint>,
}

impl PixelSampler<'_, '_, '_> {
    /// The lattice point at the top-left corner of cell (`i`, `j`), sampled once.
    fn corner(&mut self, i: u32, j: u32) -> Sample {
        let k = j as usize * self.side + i as usize;
        if let Some(s) = self.lattice[k] {
            return s;
        }
        let (sx, sy) = self.grid.at(i as Real, j as Real);
        let s = sample(self.eye, self.primaries, self.hint, sx, sy);
        self.lattice[k] = Some(s);
        s
    }

    /// Samples those of the lattice points `points` that are not sampled yet, in batches of
    /// those that lie in one screen tile ([`for_each_tile_run`]), for [`Self::corner`] to find.
    /// Every sample is what it would be alone, so the image does not change.
    fn corners_ahead(&mut self, points: [(u32, u32); 5]) {
        let (eye, grid, side, hint) = (self.eye, self.grid, self.side, self.hint);
        let mut todo = [(0, 0); 5];
        let mut count = 0;
        for p in points {
            if self.lattice[p.1 as usize * side + p.0 as usize].is_none() {
                todo[count] = p;
                count += 1;
            }
        }
        let todo = &todo[..count];
        let positions = todo.iter().map(|&(i, j)| grid.at(i as Real, j as Real));
        let (lattice, primaries, mut out) = (&mut *self.lattice, &mut *self.primaries, todo.iter());
        for_each_tile_run(eye, positions, |rays, candidates| {
            primaries.judged(rays, candidates, hint, |sample| {
                if let Some(&(i, j)) = out.next() {
                    lattice[j as usize * side + i as usize] = Some(sample.into());
                }
            });
        });
    }

    /// The mean of the samples of the `size`×`size` cells from cell (`i`, `j`) (their centres
    /// for [`Pattern::Grid`]), in row order, in batches of those that lie in one screen tile
    /// ([`Primaries::pixels`]). These samples are never judged, so they need no pattern
    /// radius, and each is sampled once.
    fn centres(&mut self, i: u32, j: u32, size: u32) -> Color {
        let (eye, grid, hint, subpixels) = (self.eye, self.grid, self.hint, self.subpixels);
        let primaries = &mut *self.primaries;
        let positions = (0..size * size).map(|k| {
            let (ci, cj) = (i + k % size, j + k / size);
            let (ox, oy) = subpixels[(cj * grid.n + ci) as usize];
            (grid.x + ox, grid.y + oy)
        });
        let mut sum = Color::ZERO;
        for_each_tile_run(eye, positions, |rays, candidates| {
            primaries.pixels(
                rays,
                candidates,
                usize::MAX,
                std::slice::from_mut(&mut sum),
                hint,
            )
        });
        sum / (size * size) as Real
    }
}

/// Calls `each(rays, candidates)` for each run of consecutive image positions among `points`
/// that lie in one screen tile, in order, with the primary rays through them and the tile's
/// candidates: the batches [`Tracer::primary_pixel`] and [`Tracer::primary_judged_batch`]
/// trace side by side. `each` must use up its rays.
fn for_each_tile_run<P: Iterator<Item = (Real, Real)>>(
    eye: &Eye,
    points: P,
    mut each: impl FnMut(TileRun<'_, '_, P>, &[u32]),
) {
    let mut points = points.peekable();
    while let Some(&(x, y)) = points.peek() {
        let candidates = eye.tiles().candidates_at(x, y);
        let run = TileRun {
            eye,
            candidates,
            points: &mut points,
        };
        each(run, candidates);
    }
}

/// The primary rays of one run of [`for_each_tile_run`].
struct TileRun<'t, 'p, P: Iterator<Item = (Real, Real)>> {
    eye: &'t Eye,
    candidates: &'t [u32],
    points: &'p mut std::iter::Peekable<P>,
}

impl<P: Iterator<Item = (Real, Real)>> Iterator for TileRun<'_, '_, P> {
    type Item = Ray;

    fn next(&mut self) -> Option<Self::Item> {
        // Tile lists are shared slices: the same address is the same tile.
        let (eye, candidates) = (self.eye, self.candidates);
        let (x, y) = self
            .points
            .next_if(|&(x, y)| std::ptr::eq(eye.tiles().candidates_at(x, y), candidates))?;
        Some(eye.ray(x, y))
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
fn subdivide(
    refinement: &Refinement<'_>,
    sampler: &mut PixelSampler<'_, '_, '_>,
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
fn with_shadow_hint<R>(
    corners: &[Sample; 4],
    refinement: &Refinement<'_>,
    sampler: &mut PixelSampler<'_, '_, '_>,
    f: impl FnOnce(&mut PixelSampler<'_, '_, '_>) -> R,
) -> R {
    if sampler.hint.is_some() {
        return f(sampler);
    }
    sampler.hint = shadow_hint(corners, refinement.plan);
    let value = f(sampler);
    sampler.hint = None;
    value
}

/// The shadow answers a square's corners give every sample inside it that hits their object:
/// the lights for which all four agree (the way clear, or stopped) and no object's outline,
/// seen from the light, passes between their hit points. Only for a flat sheet, where the
/// samples inside hit the quad of the corners' hit points and so lie between them seen from
/// the light too (a curved surface can bulge beyond them), and which cannot shadow itself.
fn shadow_hint(corners: &[Sample; 4], plan: &Plan) -> Option<ShadowHint> {
    let object = corners[0].first.object;
    if object == 0
        || corners.iter().any(|c| c.first.object != object)
        || !plan.is_sheet(object as usize - 1)
    {
        return None;
    }
    let (mut clear, mut blocked) = (u32::MAX, u32::MAX);
    for c in corners {
        clear &= c.shadows.clear;
        blocked &= c.shadows.blocked;
    }
    let points = corners.map(|c| c.point);
    let own = Some(object - 1);
    // The lights all four corners agree about (only bits of the scene's lights are ever set).
    let mut agreed = clear | blocked;
    while agreed != 0 {
        let i = agreed.trailing_zeros();
        agreed &= agreed - 1;
        // Without a light buffer, an outline may pass anywhere.
        if plan
            .light_buffer(i as usize)
            .is_none_or(|b| b.outline_between(&points, own))
        {
            clear &= !(1 << i);
            blocked &= !(1 << i);
        }
    }
    (clear | blocked != 0).then_some(ShadowHint {
        object,
        bits: ShadowBits { clear, blocked },
    })
}

/// [`subdivide`] for a square already judged not flat: a refined pixel, or a square inside one.
fn split(
    refinement: &Refinement<'_>,
    sampler: &mut PixelSampler<'_, '_, '_>,
    corners: &[Sample; 4],
    (i, j): (u32, u32),
    size: u32,
) -> Color {
    // Pattern detail finer than a finest cell at some corner (deep in a fractal): splitting
    // step by step would only add corners, so take every cell centre at once. A square of
    // 2×2 cells is valued by its four centres either way, in the order four quarters would
    // take them.
    if size == 2 || finer_pattern(corners, size as Real) {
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

/// Whether, at some corner of a square whose first corner hit an object, the pattern cell
/// ends within 1/`cells` of the square's diagonal: detail finer than `cells` cells a side,
/// which corners alone cannot resolve.
fn finer_pattern(corners: &[Sample; 4], cells: Real) -> bool {
    let spread = (corners[0].point - corners[3].point).length();
    corners[0].first.object != 0 && corners.iter().any(|c| c.radius * cells < spread)
}

/// For each pixel of a `width`×`height` image in row order, whether its four corners lie on
/// one object whose pattern has detail finer than the pixel ([`finer_pattern`]): pixels whose
/// value no mean of corners can give, where any sampler must spend samples inside. The quality
/// benchmark measures how much of the error lies there.
pub(crate) fn pattern_limited(
    eye: &Eye,
    primaries: &mut Primaries<'_, Plan>,
    (width, height): (u32, u32),
) -> Vec<bool> {
    let mut corner_row = |y: u32| -> Vec<Sample> {
        (0..=width)
            .map(|x| sample(eye, primaries, None, x as Real, y as Real))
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
            mask.push(one_object && finer_pattern(&corners, 1.0));
        }
        top = bottom;
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;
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
        let mut judge = Primaries::new(&scene, &plan);
        let mut plain = Primaries::new(&scene, &plan);
        let mut hinted = Primaries::new(&scene, &plan);
        let mut squares = 0;
        for y in (0..size).step_by(side as usize) {
            for x in (0..size).step_by(side as usize) {
                let (x0, y0, s) = (x as Real, y as Real, side as Real);
                let corners = [(0.0, 0.0), (s, 0.0), (0.0, s), (s, s)]
                    .map(|(dx, dy)| sample(&eye, &mut judge, None, x0 + dx, y0 + dy));
                let Some(hint) = shadow_hint(&corners, &plan) else {
                    continue;
                };
                squares += 1;
                for k in 0..16 {
                    let (sx, sy) = (
                        x0 + (k % 4) as Real * s / 3.0,
                        y0 + (k / 4) as Real * s / 3.0,
                    );
                    let trace = |primaries: &mut Primaries<'_, Plan>, hint| {
                        let mut seen = None;
                        let candidates = eye.tiles().candidates_at(sx, sy);
                        primaries.judged([eye.ray(sx, sy)], candidates, hint, |s| seen = Some(s));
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
        let saved = hinted.counts().shadow_rays_reused;
        assert_eq!(plain.counts().shadow, hinted.counts().shadow + saved);
        (squares, saved)
    }

    #[test]
    fn samples_inside_a_hinted_square_see_what_their_own_shadow_rays_would() {
        // Squares of 3 and 7 pixels at 120x120 span shadow edges, thin shadows and the
        // spotlight's cone; samples on their borders (k % 4 == 0 or 3) lie between corners too.
        for scene in ["default.ron", "thin.ron", "spotlight.ron", "julia.ron"] {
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
