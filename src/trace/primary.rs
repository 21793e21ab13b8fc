//! Primary rays: the first step of the report's `trace`, taken for a batch of rays from the eye
//! at once. [`Tracer::trace`] is a batch of one; the samplers ([`crate::sample`]) hand in runs of
//! neighbouring samples and get each back as a [`PrimarySample`].
//!
//! A batch finds its hits first ([`Visibility::nearest_hits`]: one candidate against all the
//! rays of a screen tile), then the surfaces of the samples on each object together
//! ([`crate::shape::Shape::surfaces`]: side by side Julia orbits), then shades each sample in
//! order, as a lone ray would be shaded: every sample is what [`Tracer::trace`] gives for its ray
//! alone.

use super::{Path, ShadowLog, Tracer, Unrecorded};
use crate::camera::Projection;
use crate::math::{Color, Differentials, Ray, Real, Vec3};
use crate::scene::Hit;
use crate::shape::{Surface, SurfaceDetail};
use crate::texture::Footprint;
use crate::visibility::{Candidates, Visibility};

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
    /// The texture cell at the hit point ([`crate::shape::Surface::cell`]: a checker square, a
    /// Julia escape count).
    pub cell: u32,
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

/// How far apart the samples of a batch lie, for filtering textures by their footprints: the
/// projection that made their rays and the spacing in pixels (1/N for N×N, a square's side in
/// adaptive sampling). A batch given none point samples its textures.
#[derive(Clone, Copy, Debug)]
pub struct Spacing<'p> {
    /// The camera's projection for the image the rays are in.
    pub projection: &'p Projection,
    /// The distance between neighbouring samples, in pixels.
    pub pixels: Real,
}

/// What a batch of primary samples must find out besides their colours, the objects and texture
/// cells they hit and their hit points, which every sample brings back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// Nothing more: samples that are only summed into pixels. Samples the f32 lanes give
    /// ([`crate::lanes`]) carry their object and point but cell 0: no such sampler reads it.
    Colour,
    /// Also what adaptive sampling judges a square by: each sample's cell radius
    /// ([`crate::shape::Hints::cell_radius`]), the lights that reach its point and what its
    /// shadow rays found.
    Edges,
}

/// One traced primary sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PrimarySample {
    /// The colour seen, not clamped.
    pub color: Color,
    /// What the ray met first (the lights that reach it only with [`Detail::Edges`]).
    pub first: FirstHit,
    /// Where it met it (NaN for a miss, so that no stale point can leak into a decision).
    pub point: Vec3,
    /// How far from the point the texture cell stays the same
    /// ([`crate::shape::Hints::cell_radius`]): infinite for a miss, NaN unless the batch was
    /// asked for [`Detail::Edges`].
    pub cell_radius: Real,
    /// What its shadow rays found (only with [`Detail::Edges`]).
    pub shadows: ShadowBits,
}

impl PrimarySample {
    /// The sample with its colour clamped to [0, 1], as it counts in a pixel: an over-bright
    /// highlight cannot bleed into its neighbours.
    #[inline]
    pub fn clamped(self) -> Self {
        Self {
            color: self.color.clamp(Color::ZERO, Color::ONE),
            ..self
        }
    }
}

/// What a primary sample knows of its shadow rays before casting them (a hint's answers) and
/// what it keeps of them for its [`PrimarySample`]. A type rather than a flag, so that samples
/// that keep nothing carry no bookkeeping per shadow ray.
trait Keep: ShadowLog {
    /// Knowing `hint`'s answers, nothing kept yet.
    fn knowing(hint: ShadowBits) -> Self;
    /// Bit i set: light i reached the point. None, for a log that keeps nothing.
    #[inline(always)]
    fn lit(&self) -> u32 {
        0
    }
    /// What the shadow rays found. Nothing, for a log that keeps nothing.
    #[inline(always)]
    fn found(&self) -> ShadowBits {
        ShadowBits::default()
    }
}

/// Keeps what every light that faces the point gave: the samples adaptive sampling judges.
struct KeepAll {
    hint: ShadowBits,
    lit: u32,
    found: ShadowBits,
}

impl ShadowLog for KeepAll {
    #[inline]
    fn known(&self, light: usize) -> Option<Color> {
        self.hint.known(light)
    }
    #[inline]
    fn record(&mut self, light: usize, filter: Color) {
        self.found.record(light, filter);
        if filter != Color::ZERO {
            self.lit |= 1 << light.min(31);
        }
    }
}

impl Keep for KeepAll {
    #[inline]
    fn knowing(hint: ShadowBits) -> Self {
        Self {
            hint,
            lit: 0,
            found: ShadowBits::default(),
        }
    }
    #[inline]
    fn lit(&self) -> u32 {
        self.lit
    }
    #[inline]
    fn found(&self) -> ShadowBits {
        self.found
    }
}

/// Takes a hint's answers and keeps nothing.
struct Hinted(ShadowBits);

impl ShadowLog for Hinted {
    #[inline]
    fn known(&self, light: usize) -> Option<Color> {
        self.0.known(light)
    }
    #[inline]
    fn record(&mut self, _light: usize, _filter: Color) {}
}

impl Keep for Hinted {
    #[inline]
    fn knowing(hint: ShadowBits) -> Self {
        Self(hint)
    }
}

/// Knows nothing and keeps nothing: every shadow ray is cast.
impl Keep for Unrecorded {
    #[inline(always)]
    fn knowing(_hint: ShadowBits) -> Self {
        Unrecorded
    }
}

/// The samples of one batch between finding their hits and shading them, kept by the tracer so
/// that a batch allocates nothing.
#[derive(Default)]
pub(super) struct Scratch<'a> {
    rays: Vec<Ray>,
    /// The rays' differentials, when the batch filters its textures.
    diffs: Vec<Differentials>,
    /// The footprints of the samples that hit something (any value for a miss).
    footprints: Vec<Footprint>,
    hits: Vec<Option<Hit<'a>>>,
    surfaces: Vec<Option<Surface>>,
    radii: Vec<Real>,
    /// The samples of the batch on the object being looked up, and their points.
    members: Vec<usize>,
    points: Vec<Vec3>,
    member_footprints: Vec<Footprint>,
    found: Vec<Surface>,
    found_detail: Vec<SurfaceDetail>,
    /// For the lanes: every object's index, the rays' directions, what the lanes gave, and the
    /// samples the scalar path must trace again.
    all: Vec<u32>,
    dirs: Vec<Vec3>,
    lane_samples: Vec<crate::lanes::LaneSample>,
    redo: Vec<usize>,
}

impl<'a, V: Visibility + ?Sized> Tracer<'a, V> {
    /// Traces the primary `rays` in order, [`PIXEL_BATCH`] at a time, and calls `each` with
    /// each one's [`PrimarySample`]. The rays can hit only the `candidates`; samples that hit
    /// `hint`'s object take its shadow answers; `detail` says what else they find out. With a
    /// `spacing`, textures are filtered by each sample's footprint, and a texture's cells no
    /// longer limit how far a sample's colour holds (its cell radius is infinite).
    pub fn trace_primaries(
        &mut self,
        rays: impl IntoIterator<Item = Ray>,
        candidates: Candidates<'_>,
        hint: Option<ShadowHint>,
        (detail, spacing): (Detail, Option<Spacing<'_>>),
        each: impl FnMut(PrimarySample),
    ) {
        let rays = rays.into_iter();
        let how = (detail, spacing);
        match (detail, hint) {
            (Detail::Edges, _) => self.batches::<KeepAll>(rays, candidates, hint, how, each),
            (Detail::Colour, Some(_)) => self.batches::<Hinted>(rays, candidates, hint, how, each),
            (Detail::Colour, None) => match (self.lanes, spacing) {
                (Some(lanes), None) => self.lane_batches(lanes, rays, candidates, each),
                _ => self.batches::<Unrecorded>(rays, candidates, hint, how, each),
            },
        }
    }

    /// [`Self::trace_primaries`] with the first bounce in f32 lanes ([`crate::lanes`]): each
    /// batch's samples that the lanes are sure of and that send no secondary rays are theirs;
    /// the rest (in doubt, on a mirror or glass, or from another eye) are traced again by
    /// the scalar path, so that every sample is still the scalar path's but for f32's
    /// rounding of its shading.
    fn lane_batches(
        &mut self,
        lanes: &'a crate::lanes::LaneScene,
        rays: impl Iterator<Item = Ray>,
        candidates: Candidates<'_>,
        mut each: impl FnMut(PrimarySample),
    ) {
        let mut scratch = std::mem::take(&mut self.scratch);
        if scratch.all.len() != self.scene.objects.len() {
            scratch.all = (0..self.scene.objects.len() as u32).collect();
        }
        let eye = lanes.eye();
        let mut rays = rays.peekable();
        let mut samples = [PrimarySample::default(); PIXEL_BATCH];
        while rays.peek().is_some() {
            scratch.rays.clear();
            scratch.rays.extend(rays.by_ref().take(PIXEL_BATCH));
            let count = scratch.rays.len();
            scratch.dirs.clear();
            scratch.dirs.extend(scratch.rays.iter().map(|r| r.dir));
            scratch.lane_samples.clear();
            scratch
                .lane_samples
                .resize(count, crate::lanes::LaneSample::default());
            let among = match candidates {
                Candidates::Any => &scratch.all[..],
                Candidates::Among(list) => list,
            };
            crate::lanes::first_bounce_among(
                lanes,
                among,
                &scratch.dirs,
                &mut scratch.lane_samples,
            );
            // The samples the scalar path must trace, moved to the front of the batch.
            scratch.redo.clear();
            let lanes_gave = scratch.rays.iter().zip(&scratch.lane_samples);
            for (k, ((ray, lane), sample)) in lanes_gave.zip(samples.iter_mut()).enumerate() {
                let object = usize::try_from(lane.object).ok();
                if !lane.sure || ray.origin != eye {
                    scratch.redo.push(k);
                    continue;
                }
                let [r, g, b] = lane.color;
                let mut color = Color::new(r as Real, g as Real, b as Real);
                if let Some(i) = object.filter(|&i| lanes.sends_secondary(i)) {
                    // A mirror or glass: its secondary rays from its hit found again in f64
                    // near the lanes' distance (f32's relative error is far below 1e-4; the
                    // lanes are sure of the object, so this is the f64 path's own hit).
                    let t32 = lane.t as Real;
                    let window = (t32 * (1.0 - 1e-4))..(t32 * (1.0 + 1e-4) + 1e-4);
                    let Some(t) = self.scene.objects[i].shape.intersect(ray, window) else {
                        scratch.redo.push(k);
                        continue;
                    };
                    let hit = self.scene.hit(ray, t, i);
                    self.spawned = 0;
                    color = self.beyond_first_bounce(ray, &hit, color);
                }
                self.counts.primary += 1;
                self.counts.lane_samples += 1;
                self.counts.shadow += lane.shadow_rays as u64;
                *sample = PrimarySample {
                    color,
                    first: FirstHit {
                        object: object.map_or(0, |i| i as u32 + 1),
                        ..FirstHit::default()
                    },
                    point: object.map_or(Vec3::NAN, |_| ray.at(lane.t as Real)),
                    cell_radius: Real::NAN,
                    shadows: ShadowBits::default(),
                };
            }
            self.counts.lane_samples_redone += scratch.redo.len() as u64;
            if !scratch.redo.is_empty() {
                for (to, &from) in scratch.redo.iter().enumerate() {
                    scratch.rays[to] = scratch.rays[from];
                }
                scratch.rays.truncate(scratch.redo.len());
                self.find_hits(&mut scratch, candidates);
                scratch.diffs.clear();
                look_up_surfaces(&mut scratch, Detail::Colour);
                for to in 0..scratch.redo.len() {
                    samples[scratch.redo[to]] = self.shade_sample::<Unrecorded>(&scratch, to, None);
                }
            }
            for sample in &samples[..count] {
                each(*sample);
            }
        }
        self.scratch = scratch;
    }

    /// [`Self::trace_primaries`] with the shadow rays' bookkeeping `K`.
    #[inline]
    fn batches<K: Keep>(
        &mut self,
        rays: impl Iterator<Item = Ray>,
        candidates: Candidates<'_>,
        hint: Option<ShadowHint>,
        (detail, spacing): (Detail, Option<Spacing<'_>>),
        mut each: impl FnMut(PrimarySample),
    ) {
        let mut scratch = std::mem::take(&mut self.scratch);
        let mut rays = rays.peekable();
        while rays.peek().is_some() {
            scratch.rays.clear();
            scratch.rays.extend(rays.by_ref().take(PIXEL_BATCH));
            self.find_hits(&mut scratch, candidates);
            scratch.diffs.clear();
            if let Some(spacing) = spacing {
                scratch.find_footprints(spacing);
            }
            look_up_surfaces(&mut scratch, detail);
            for k in 0..scratch.rays.len() {
                each(self.shade_sample::<K>(&scratch, k, hint));
            }
        }
        self.scratch = scratch;
    }

    /// The nearest hits of the rays in `scratch`.
    #[inline]
    fn find_hits(&mut self, scratch: &mut Scratch<'a>, candidates: Candidates<'_>) {
        scratch.hits.clear();
        self.visibility.nearest_hits(
            self.scene,
            &scratch.rays,
            candidates,
            &mut self.counts,
            &mut scratch.hits,
        );
    }

    /// Sample `k` of the batch, its hit and surface known: the report's `trace` from the hit on.
    /// Inlined into the loop over the batch, so that the fields a sampler never reads are
    /// never filled.
    #[inline(always)]
    fn shade_sample<K: Keep>(
        &mut self,
        scratch: &Scratch<'a>,
        k: usize,
        hint: Option<ShadowHint>,
    ) -> PrimarySample {
        // Read in place: copies of the ray and hit to the stack would be read back across the
        // seams of the 16-byte stores that made them, which store forwarding cannot serve.
        let (ray, hit) = (&scratch.rays[k], scratch.hits[k].as_ref());
        let surface = scratch.surfaces[k].as_ref();
        // The hint's answers hold only for samples on its object.
        let hint = hint
            .filter(|h| hit.is_some_and(|hit| h.object == hit.index as u32 + 1))
            .map_or(ShadowBits::default(), |h| h.bits);
        let mut shadows = K::knowing(hint);
        self.counts.primary += 1;
        self.spawned = 0;
        let diff = scratch.diffs.get(k);
        // Found for the surfaces that vary only (`Scratch::find_footprints`): no need to find
        // it again.
        let footprint = hit
            .filter(|h| h.object.varies())
            .and(scratch.footprints.get(k));
        let known = (surface, footprint);
        let color = self.follow(ray, hit, Path::EYE, known, diff, &mut shadows);
        PrimarySample {
            color,
            first: FirstHit {
                object: hit.map_or(0, |h| h.index as u32 + 1),
                lit: shadows.lit(),
                cell: surface.map_or(0, |s| s.cell),
            },
            point: hit.map_or(Vec3::NAN, |h| h.point),
            cell_radius: scratch.radii.get(k).copied().unwrap_or(Real::NAN),
            shadows: shadows.found(),
        }
    }
}

impl Scratch<'_> {
    /// The differentials of the batch's rays for samples `spacing` apart, and the footprints
    /// of those that hit something.
    fn find_footprints(&mut self, spacing: Spacing<'_>) {
        let (projection, pixels) = (spacing.projection, spacing.pixels);
        self.diffs.clear();
        self.diffs.extend(
            self.rays
                .iter()
                .map(|r| projection.differentials(r.dir, pixels)),
        );
        self.footprints.clear();
        let rays = self.rays.iter().zip(&self.diffs).zip(&self.hits);
        self.footprints
            .extend(rays.map(|((ray, diff), hit)| match hit {
                // Plain surfaces look the same over any footprint: none is needed.
                Some(hit) if hit.object.varies() => {
                    let shape = &hit.object.shape;
                    let plane = shape.geometric_normal(ray, hit.t, hit.point, hit.normal);
                    let [dpdx, dpdy] = diff.at_hit(ray.dir, hit.t, plane);
                    Footprint { dpdx, dpdy }
                }
                _ => Footprint::POINT,
            }));
    }
}

/// The surfaces (and cell radii if `detail` asks) of the samples in `scratch` that hit
/// something, those on one object looked up together: point sampled, or filtered by the
/// footprints if the batch found them ([`Scratch::find_footprints`]).
#[inline]
fn look_up_surfaces(scratch: &mut Scratch<'_>, detail: Detail) {
    let count = scratch.rays.len();
    let filtered = !scratch.diffs.is_empty();
    scratch.surfaces.clear();
    scratch.surfaces.resize(count, None);
    scratch.radii.clear();
    if detail == Detail::Edges {
        // Misses have no texture: nothing can hide between them. Nor can anything where
        // textures are filtered: a sample's colour is its footprint's average already.
        scratch.radii.resize(count, Real::INFINITY);
    }
    for first in 0..count {
        let Some(hit) = &scratch.hits[first] else {
            continue;
        };
        if scratch.surfaces[first].is_some() {
            continue;
        }
        let object = hit.object;
        // A plain surface filtered is its point sample.
        let filtered = filtered && object.varies();
        if object.is_textured() {
            // Image textures are looked up sample by sample, from each one's ray.
            for k in first..count {
                let Some(o) = scratch.hits[k].as_ref().filter(|o| o.index == hit.index) else {
                    continue;
                };
                let footprint = filtered.then(|| &scratch.footprints[k]);
                let ray = &scratch.rays[k];
                let surface = object.surface_at(ray, o.t, o.point, footprint);
                let cell = if filtered { 0 } else { surface.cell };
                scratch.surfaces[k] = Some(Surface { cell, ..surface });
            }
            continue;
        }
        // Every sample from here on that hit the same object.
        scratch.members.clear();
        scratch.points.clear();
        scratch.member_footprints.clear();
        for (k, other) in scratch.hits.iter().enumerate().skip(first) {
            if let Some(o) = other.as_ref().filter(|o| o.index == hit.index) {
                scratch.members.push(k);
                scratch.points.push(o.point);
                if filtered {
                    scratch.member_footprints.push(scratch.footprints[k]);
                }
            }
        }
        let (shape, base) = (&object.shape, object.material.color);
        let points = &scratch.points;
        if filtered {
            let found = &mut scratch.found;
            found.clear();
            found.resize(points.len(), Surface::default());
            shape.surfaces_over(points, &scratch.member_footprints, base, found);
            for (&k, &surface) in scratch.members.iter().zip(found.iter()) {
                // No texture cells: a filtered sample's colour is its footprint's average,
                // so adaptive sampling has no cell boundary to refine along.
                scratch.surfaces[k] = Some(Surface { cell: 0, ..surface });
            }
            continue;
        }
        match detail {
            Detail::Colour => {
                let found = &mut scratch.found;
                found.clear();
                found.resize(points.len(), Surface::default());
                shape.surfaces(points, base, found);
                for (&k, &surface) in scratch.members.iter().zip(found.iter()) {
                    scratch.surfaces[k] = Some(surface);
                }
            }
            Detail::Edges => {
                let details = &mut scratch.found_detail;
                details.clear();
                details.resize(points.len(), SurfaceDetail::default());
                shape.surfaces_and_radii(points, base, details);
                for (&k, d) in scratch.members.iter().zip(details.iter()) {
                    scratch.surfaces[k] = Some(d.surface);
                    scratch.radii[k] = d.cell_radius;
                }
            }
        }
    }
}
