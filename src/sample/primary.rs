//! Primary samples: rays from the eye traced in batches, each coming back as a
//! [`PrimarySample`] with what adaptive sampling compares between samples (the first hit, the
//! lights that reach it, its pattern cell and radius, its shadow answers).
//!
//! A batch finds its hits first ([`Visibility::nearest_hits`]: one candidate against all the
//! rays of a screen tile), then the surfaces of the samples on each object together
//! ([`crate::shape::Shape::surfaces`]: side by side Julia orbits), then shades each sample in
//! order through [`Tracer::shade_primary`]. Every sample is what [`Tracer::trace`] gives for its
//! ray alone.

use crate::math::{Color, Ray, Real, Vec3};
use crate::scene::{Hit, Scene};
use crate::shape::{Surface, SurfaceDetail};
use crate::stats::RayCounts;
use crate::trace::{ShadowLog, Tracer, Unrecorded};
use crate::visibility::Visibility;

/// Most primary samples traced as one batch: a whole pixel up to 8×8, or a run of neighbouring
/// pixels (16 at 2×2).
pub const PIXEL_BATCH: usize = 64;

/// What a primary ray met first: adaptive sampling compares these between samples to find edges
/// that colour alone can miss.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FirstHit {
    /// 1 + the index of the object hit, 0 for a miss.
    pub object: u32,
    /// Bit i set: light i reached the hit point (lights beyond the 32nd share bit 31).
    pub lit: u32,
    /// The pattern cell at the hit point ([`crate::shape::Shape::surface`]).
    pub pattern: u32,
}

/// What the shadow rays of a primary sample found, for lights 0 to 31 (later lights are never
/// handed on).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ShadowBits {
    /// Bit i set: light i's shadow ray met nothing on its way (its filter was exactly one).
    pub clear: u32,
    /// Bit i set: light i's shadow ray was stopped (its filter was zero).
    pub blocked: u32,
}

impl ShadowBits {
    /// Light `i`'s bit; none for lights past 31.
    #[inline]
    fn bit(i: usize) -> u32 {
        if i < 32 {
            1 << i
        } else {
            0
        }
    }

    /// The filter of light `i` if known: one if clear, zero if blocked.
    #[inline]
    pub fn known(&self, i: usize) -> Option<Color> {
        let bit = Self::bit(i);
        if self.clear & bit != 0 {
            Some(Color::ONE)
        } else if self.blocked & bit != 0 {
            Some(Color::ZERO)
        } else {
            None
        }
    }

    /// Notes light `i`'s filter, if it is one or zero.
    #[inline]
    pub fn record(&mut self, i: usize, filter: Color) {
        let bit = Self::bit(i);
        if filter == Color::ONE {
            self.clear |= bit;
        } else if filter == Color::ZERO {
            self.blocked |= bit;
        }
    }
}

/// Shadow answers known in advance for primary samples that hit one object: adaptive sampling
/// sets it inside a square whose corners lie on one flat sheet and agree about a light, with
/// no object's outline from that light between them (Haines and Greenberg's shadow cache,
/// 1986, at the scale of a square). A sample inside hits the sheet within the quad of the
/// corners' hit points, whose outline seen from the light is the convex hull of theirs, which
/// no occluder's outline crosses: its shadow ray meets what theirs met.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ShadowHint {
    /// 1 + the index of the object; samples that hit another object cast their rays.
    pub object: u32,
    /// The lights whose answer is known.
    pub bits: ShadowBits,
}

/// One traced primary sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimarySample {
    /// The colour seen, not clamped.
    pub color: Color,
    /// What the ray met first.
    pub first: FirstHit,
    /// Where it met it (NaN for a miss, so that no stale point can leak into a decision).
    pub point: Vec3,
    /// How far from the point the pattern cell stays the same
    /// ([`crate::shape::Hints::pattern_radius`]; infinite for a miss).
    pub pattern_radius: Real,
    /// What its shadow rays found.
    pub shadows: ShadowBits,
}

/// Shadow answers handed on by a square: known, not recorded.
struct Hinted(ShadowBits);

impl ShadowLog for Hinted {
    #[inline]
    fn known(&self, light: usize) -> Option<Color> {
        self.0.known(light)
    }
    #[inline]
    fn record(&mut self, _light: usize, _filter: Color) {}
}

/// A judged sample: takes the answers it is handed and keeps what every facing light gave.
#[derive(Default)]
struct Judged {
    hint: ShadowBits,
    lit: u32,
    shadows: ShadowBits,
}

impl ShadowLog for Judged {
    #[inline]
    fn known(&self, light: usize) -> Option<Color> {
        self.hint.known(light)
    }
    #[inline]
    fn record(&mut self, light: usize, filter: Color) {
        self.shadows.record(light, filter);
        if filter != Color::ZERO {
            self.lit |= 1 << light.min(31);
        }
    }
}

/// Traces primary samples in batches. Holds the tracer and the scratch space of a batch, so
/// that a pixel allocates nothing.
pub struct Primaries<'a, V: ?Sized> {
    tracer: Tracer<'a, V>,
    scratch: Scratch<'a>,
}

/// The samples of one batch between finding their hits and shading them.
#[derive(Default)]
struct Scratch<'a> {
    rays: Vec<Ray>,
    hits: Vec<Option<Hit<'a>>>,
    surfaces: Vec<Option<Surface>>,
    points: Vec<Vec3>,
    members: Vec<usize>,
    found: Vec<Surface>,
    found_judged: Vec<SurfaceDetail>,
    radii: Vec<Real>,
}

impl<'a, V: Visibility + ?Sized> Primaries<'a, V> {
    /// Primary samples of `scene`, whose rays `visibility` answers.
    pub fn new(scene: &'a Scene, visibility: &'a V) -> Self {
        Self {
            tracer: Tracer::new(scene, visibility),
            scratch: Scratch::default(),
        }
    }

    /// The rays cast so far.
    pub fn counts(&self) -> &RayCounts {
        &self.tracer.counts
    }

    /// Adds to `sums[k]`, in order, the colours (each clamped to [0, 1]) of the primary `rays`
    /// of pixel k, `per_pixel` rays a pixel one after the other; the rays can only hit objects
    /// among `candidates`. Samples that hit `hint`'s object take its shadow answers.
    pub fn pixels(
        &mut self,
        rays: impl IntoIterator<Item = Ray>,
        candidates: &[u32],
        per_pixel: usize,
        sums: &mut [Color],
        hint: Option<ShadowHint>,
    ) {
        let mut k = 0;
        self.batches::<false>(rays, candidates, hint, &mut |sample| {
            sums[k / per_pixel] += sample.color.clamp(Color::ZERO, Color::ONE);
            k += 1;
        });
    }

    /// Calls `each` with the [`PrimarySample`] of each of `rays` in order, pattern radius and
    /// shadow answers included: the samples adaptive sampling judges. The rays can only hit
    /// objects among `candidates`; samples that hit `hint`'s object take its shadow answers.
    pub fn judged(
        &mut self,
        rays: impl IntoIterator<Item = Ray>,
        candidates: &[u32],
        hint: Option<ShadowHint>,
        mut each: impl FnMut(PrimarySample),
    ) {
        self.batches::<true>(rays, candidates, hint, &mut each);
    }

    /// Traces `rays` [`PIXEL_BATCH`] at a time, judged (pattern radii, shadow answers kept) if
    /// `JUDGED`: a constant, so that the plain path carries none of the judged one.
    fn batches<const JUDGED: bool>(
        &mut self,
        rays: impl IntoIterator<Item = Ray>,
        candidates: &[u32],
        hint: Option<ShadowHint>,
        each: &mut impl FnMut(PrimarySample),
    ) {
        let mut scratch = std::mem::take(&mut self.scratch);
        let mut rays = rays.into_iter().peekable();
        while rays.peek().is_some() {
            scratch.rays.clear();
            scratch.rays.extend(rays.by_ref().take(PIXEL_BATCH));
            self.batch::<JUDGED>(&mut scratch, candidates, hint, each);
        }
        self.scratch = scratch;
    }

    /// One batch: the hits of the rays in `scratch`, then the surfaces (and pattern radii if
    /// `JUDGED`) of the samples on each object together, then each sample's shading in order.
    fn batch<const JUDGED: bool>(
        &mut self,
        scratch: &mut Scratch<'a>,
        candidates: &[u32],
        hint: Option<ShadowHint>,
        each: &mut impl FnMut(PrimarySample),
    ) {
        let (scene, visibility) = (self.tracer.scene(), self.tracer.visibility());
        scratch.hits.clear();
        visibility.nearest_hits(
            scene,
            &scratch.rays,
            candidates,
            &mut self.tracer.counts,
            &mut scratch.hits,
        );
        let count = scratch.rays.len();
        scratch.surfaces.clear();
        scratch.surfaces.resize(count, None);
        // Misses have no pattern: nothing can hide between them.
        scratch.radii.clear();
        if JUDGED {
            scratch.radii.resize(count, Real::INFINITY);
        }
        for first in 0..count {
            let Some(hit) = &scratch.hits[first] else {
                continue;
            };
            if scratch.surfaces[first].is_some() {
                continue;
            }
            // Every sample from here on that hit the same object.
            scratch.members.clear();
            scratch.points.clear();
            for (k, other) in scratch.hits.iter().enumerate().skip(first) {
                if let Some(o) = other.as_ref().filter(|o| o.index == hit.index) {
                    scratch.members.push(k);
                    scratch.points.push(o.point);
                }
            }
            let (shape, base) = (&hit.object.shape, hit.object.material.color);
            if JUDGED {
                let details = &mut scratch.found_judged;
                details.clear();
                details.resize(scratch.points.len(), SurfaceDetail::default());
                if !shape.surface_details(&scratch.points, details) {
                    scratch.found.clear();
                    scratch
                        .found
                        .resize(scratch.points.len(), Surface::default());
                    shape.surfaces(&scratch.points, base, &mut scratch.found);
                    for ((detail, &surface), &p) in
                        details.iter_mut().zip(&scratch.found).zip(&scratch.points)
                    {
                        *detail = SurfaceDetail {
                            surface,
                            pattern_radius: shape.pattern_radius(p),
                        };
                    }
                }
                for (&k, detail) in scratch.members.iter().zip(details.iter()) {
                    scratch.surfaces[k] = Some(detail.surface);
                    scratch.radii[k] = detail.pattern_radius;
                }
            } else {
                scratch.found.clear();
                scratch
                    .found
                    .resize(scratch.points.len(), Surface::default());
                shape.surfaces(&scratch.points, base, &mut scratch.found);
                for (&k, &surface) in scratch.members.iter().zip(&scratch.found) {
                    scratch.surfaces[k] = Some(surface);
                }
            }
        }
        for k in 0..count {
            // Read in place: copies of the ray and hit to the stack would be read back across
            // the seams of the 16-byte stores that made them, which store forwarding cannot
            // serve.
            let (ray, hit) = (&scratch.rays[k], scratch.hits[k].as_ref());
            let surface = scratch.surfaces[k].as_ref();
            // The hint's answers hold only for samples on its object.
            let hinted = hint
                .filter(|h| hit.is_some_and(|hit| h.object == hit.index as u32 + 1))
                .map(|h| h.bits);
            let sample = if JUDGED {
                let mut log = Judged {
                    hint: hinted.unwrap_or_default(),
                    ..Judged::default()
                };
                let color = self.tracer.shade_primary(ray, hit, surface, &mut log);
                PrimarySample {
                    color,
                    first: FirstHit {
                        object: hit.map_or(0, |h| h.index as u32 + 1),
                        lit: log.lit,
                        pattern: surface.map_or(0, |s| s.cell),
                    },
                    point: hit.map_or(Vec3::NAN, |h| h.point),
                    pattern_radius: scratch.radii[k],
                    shadows: log.shadows,
                }
            } else {
                let color = match hinted {
                    Some(bits) => self
                        .tracer
                        .shade_primary(ray, hit, surface, &mut Hinted(bits)),
                    None => self
                        .tracer
                        .shade_primary(ray, hit, surface, &mut Unrecorded),
                };
                PrimarySample {
                    color,
                    first: FirstHit::default(),
                    point: Vec3::NAN,
                    pattern_radius: Real::NAN,
                    shadows: ShadowBits::default(),
                }
            };
            each(sample);
        }
    }
}
