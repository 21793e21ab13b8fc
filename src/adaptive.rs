//! Adaptive supersampling: sample where the picture changes, not everywhere.
//!
//! In the spirit of Whitted (1980) and POV-Ray's `+AM2`: every pixel first gets its four
//! corners, shared with its neighbours, and its centre. Where those five samples agree, the
//! pixel is their average (1 + 1 new samples per pixel: the corner lattice costs one sample a
//! pixel). Where they disagree, the pixel is split into four squares, each judged the same way
//! by its own corners and centre, down to the finest N×N grid; squares that agree are averaged.
//!
//! "Disagree" is not only colour: two samples that hit different objects, or whose hit points
//! see different lights, mark an edge or a shadow boundary even where the colours happen to
//! match. A feature wider than half a pixel always touches a corner or the centre, so it is
//! never skipped; a thinner one can fall between them (the same limit as POV-Ray's +AM2).
//!
//! Every sample is a pure function of its position, so the image is the same for any thread
//! count; rows are rendered in bands of [`BAND`] so that the corner rows are shared, and handed
//! on row by row, top to bottom.

use crate::accel::screen::ScreenTiles;
use crate::math::{Color, Real};
use crate::trace::{FirstHit, Tracer};
use std::sync::atomic::{AtomicBool, Ordering};

/// Rows rendered together, sharing their corner rows.
pub const BAND: u32 = 4;

/// Settings of the adaptive mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// Largest channel difference (in [0, 1]) between a pixel's samples that still counts as
    /// flat.
    pub threshold: Real,
    /// The finest grid a pixel may reach: N×N cells, (N+1)² lattice samples.
    pub finest: u32,
}

/// One evaluated sample.
#[derive(Clone, Copy, Debug, Default)]
struct Sample {
    color: Color,
    first: FirstHit,
}

fn sample(tiles: &ScreenTiles, tracer: &mut Tracer<'_>, x: Real, y: Real) -> Sample {
    let (ray, candidates) = tiles.sample(x, y);
    let color = tracer
        .primary_among(&ray, candidates)
        .clamp(Color::ZERO, Color::ONE);
    Sample {
        color,
        first: tracer.first_hit,
    }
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
    row: Vec<u8>,
}

impl Buffers {
    pub(crate) fn new(width: u32, finest: u32) -> Self {
        let side = finest as usize + 1;
        Self {
            corners: vec![Sample::default(); (BAND as usize + 1) * (width as usize + 1)],
            lattice: vec![None; side * side],
            row: vec![0; width as usize * 3],
        }
    }
}

/// Renders the band of rows from `y0` (at most [`BAND`], fewer at the bottom), calling
/// `on_row(y, bytes)` for each in order. Returns `false` if `cancel` was raised.
#[allow(clippy::too_many_arguments)]
pub(crate) fn render_band(
    adaptive: &Adaptive,
    tiles: &ScreenTiles,
    tracer: &mut Tracer<'_>,
    (width, height): (u32, u32),
    y0: u32,
    buffers: &mut Buffers,
    cancel: &AtomicBool,
    on_row: &(impl Fn(u32, &[u8]) + Sync),
) -> bool {
    let rows = BAND.min(height - y0);
    let stride = width as usize + 1;
    // The corner lattice of the band: rows y0..=y0+rows, columns 0..=width.
    for r in 0..=rows {
        if cancel.load(Ordering::Relaxed) {
            return false;
        }
        for x in 0..=width {
            buffers.corners[r as usize * stride + x as usize] =
                sample(tiles, tracer, x as Real, (y0 + r) as Real);
        }
    }
    let n = adaptive.finest.max(1);
    let side = n as usize + 1;
    for r in 0..rows {
        let y = y0 + r;
        for x in 0..width {
            if cancel.load(Ordering::Relaxed) {
                return false;
            }
            let at =
                |dr: u32, dx: u32| buffers.corners[(r + dr) as usize * stride + (x + dx) as usize];
            let corners = [at(0, 0), at(0, 1), at(1, 0), at(1, 1)];
            let centre = sample(tiles, tracer, x as Real + 0.5, y as Real + 0.5);
            let five = [corners[0], corners[1], corners[2], corners[3], centre];
            let flat = |c: &[Sample; 4], m: Sample| {
                let mean_corners = (c[0].color + c[1].color + c[2].color + c[3].color) / 4.0;
                0.5 * (mean_corners + m.color)
            };
            let value = if n == 1 || !adaptive.differ(&five) {
                flat(&corners, centre)
            } else {
                // Refine on the pixel's lattice, reusing its corners and (for even N) its centre.
                let lattice = &mut buffers.lattice;
                lattice.fill(None);
                lattice[0] = Some(corners[0]);
                lattice[n as usize] = Some(corners[1]);
                lattice[n as usize * side] = Some(corners[2]);
                lattice[n as usize * side + n as usize] = Some(corners[3]);
                if n.is_multiple_of(2) {
                    lattice[(n / 2) as usize * side + (n / 2) as usize] = Some(centre);
                }
                let mut get = |i: u32, j: u32| {
                    *lattice[j as usize * side + i as usize].get_or_insert_with(|| {
                        let (fx, fy) = (i as Real / n as Real, j as Real / n as Real);
                        sample(tiles, tracer, x as Real + fx, y as Real + fy)
                    })
                };
                if n.is_power_of_two() {
                    subdivide(adaptive, &mut get, 0, 0, n, &flat)
                } else {
                    // Grids that do not halve evenly are sampled whole, trapezoidal rule.
                    let weight = |k: u32| if k == 0 || k == n { 0.5 } else { 1.0 };
                    let mut sum = Color::ZERO;
                    for j in 0..=n {
                        for i in 0..=n {
                            sum += weight(i) * weight(j) * get(i, j).color;
                        }
                    }
                    sum / (n * n) as Real
                }
            };
            let px = &mut buffers.row[x as usize * 3..x as usize * 3 + 3];
            px.copy_from_slice(&(value * 255.0).round().to_array().map(|c| c as u8));
        }
        on_row(y, &buffers.row);
    }
    true
}

/// The mean colour of the lattice square with corner (`i`, `j`) and side `size` (a power of
/// two), splitting it in four while its corners and centre disagree (Whitted 1980): an edge
/// costs samples along its length, not over the whole pixel.
fn subdivide(
    adaptive: &Adaptive,
    get: &mut impl FnMut(u32, u32) -> Sample,
    i: u32,
    j: u32,
    size: u32,
    flat: &impl Fn(&[Sample; 4], Sample) -> Color,
) -> Color {
    let corners = [
        get(i, j),
        get(i + size, j),
        get(i, j + size),
        get(i + size, j + size),
    ];
    if size == 1 {
        return (corners[0].color + corners[1].color + corners[2].color + corners[3].color) / 4.0;
    }
    let half = size / 2;
    let centre = get(i + half, j + half);
    let five = [corners[0], corners[1], corners[2], corners[3], centre];
    if !adaptive.differ(&five) {
        return flat(&corners, centre);
    }
    (subdivide(adaptive, get, i, j, half, flat)
        + subdivide(adaptive, get, i + half, j, half, flat)
        + subdivide(adaptive, get, i, j + half, half, flat)
        + subdivide(adaptive, get, i + half, j + half, half, flat))
        / 4.0
}
