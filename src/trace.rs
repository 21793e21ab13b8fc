//! The recursive Whitted `trace`: Phong lighting from every light with tinted shadows,
//! reflection, transparency, Snell refraction through objects, and fog with the vignette.

use crate::math::{reflect, refract, spawn_origin, spawn_ray, Color, Ray, Real, Vec3};
use crate::plan::{Plan, Receiver};
use crate::scene::{Hit, Scene};
use std::borrow::Cow;

pub use crate::stats::RayCounts;

/// `r_dot_v` to the power `shininess`, the Phong highlight. Shininess is nearly always a whole
/// number, and then squaring (six products for 50) is several times cheaper than `powf`'s
/// logarithm and exponential; the two agree to a few ulps.
#[inline]
fn highlight(r_dot_v: Real, shininess: Real) -> Real {
    if shininess == shininess.trunc() && (0.0..=1024.0).contains(&shininess) {
        let (mut base, mut n, mut power) = (r_dot_v, shininess as u32, 1.0);
        while n > 0 {
            if n & 1 == 1 {
                power *= base;
            }
            base *= base;
            n >>= 1;
        }
        power
    } else {
        r_dot_v.powf(shininess)
    }
}

/// Most bounces a ray may make by total internal reflection inside one object before it is
/// given up as trapped (its light is then lost, never amplified).
const MAX_INTERNAL_BOUNCES: u32 = 8;

/// What the last primary ray met first: adaptive sampling compares these between samples to
/// find edges that colour alone can miss.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FirstHit {
    /// 1 + the index of the object hit, 0 for a miss.
    pub object: u32,
    /// Bit i set: light i reached the hit point (lights beyond the 32nd share bit 31).
    pub lit: u32,
    /// The pattern cell at the hit point ([`crate::shape::Shape::surface`]).
    pub pattern: u32,
}

/// What the shadow rays of the last primary sample found, for lights 0 to 31 (later lights
/// are never handed on).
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
    fn known(&self, i: usize) -> Option<Color> {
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
    fn record(&mut self, i: usize, filter: Color) {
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

/// Traces rays through one scene, counting them.
pub struct Tracer<'a> {
    scene: &'a Scene,
    plan: Cow<'a, Plan>,
    /// Rays cast so far by this tracer.
    pub counts: RayCounts,
    /// What the last primary ray met first.
    pub first_hit: FirstHit,
    /// Where the last primary ray met it (NaN after a miss, so that no stale point from an
    /// earlier sample, which would depend on the order samples ran in, can leak into a
    /// decision).
    pub first_point: Vec3,
    /// What the shadow rays of the last judged primary sample found ([`Self::primary_judged`],
    /// [`Self::primary_judged_batch`]; other samples leave it empty, so that the plain path
    /// does not pay for it).
    pub shadows: ShadowBits,
    /// Whether the samples being traced are judged ones, which record [`Self::shadows`].
    judging: bool,
    /// Shadow answers for the primary samples being traced ([`Self::set_shadow_hint`]).
    shadow_hint: Option<ShadowHint>,
    /// Reused by every batch of primary samples, so that a pixel allocates nothing.
    scratch: PixelScratch<'a>,
}

/// Most primary samples [`Tracer::primary_pixel`] traces as one batch: a whole pixel up to
/// 8×8, or a run of neighbouring pixels ([`Tracer::primary_pixels`]: 16 at 2×2).
pub const PIXEL_BATCH: usize = 64;

/// The samples of one pixel between finding their hits and shading them.
#[derive(Default)]
struct PixelScratch<'a> {
    rays: Vec<Ray>,
    hits: Vec<Option<Hit<'a>>>,
    surfaces: Vec<Option<(Color, u32)>>,
    points: Vec<Vec3>,
    members: Vec<usize>,
    found: Vec<(Color, u32)>,
    found_judged: Vec<(Color, u32, Real)>,
    radii: Vec<Real>,
    t_max: Vec<Real>,
    nearest: Vec<u32>,
}

impl<'a> Tracer<'a> {
    /// A tracer over `scene` with its own plan and zeroed counters.
    pub fn new(scene: &'a Scene) -> Self {
        Self::with_cow(scene, Cow::Owned(Plan::new(scene)))
    }

    /// A tracer over `scene` sharing a `plan` made for it (one per render, for all workers).
    pub fn with_plan(scene: &'a Scene, plan: &'a Plan) -> Self {
        Self::with_cow(scene, Cow::Borrowed(plan))
    }

    fn with_cow(scene: &'a Scene, plan: Cow<'a, Plan>) -> Self {
        Self {
            scene,
            plan,
            counts: RayCounts::default(),
            first_hit: FirstHit::default(),
            first_point: Vec3::NAN,
            shadows: ShadowBits::default(),
            judging: false,
            shadow_hint: None,
            scratch: PixelScratch::default(),
        }
    }

    /// Lets the primary samples traced from now on that hit `hint.object` take the shadow
    /// answers of `hint` instead of casting those rays (`None`: cast them all).
    pub fn set_shadow_hint(&mut self, hint: Option<ShadowHint>) {
        self.shadow_hint = hint;
    }

    /// The shadow answers primary samples are taking now.
    pub fn shadow_hint(&self) -> Option<ShadowHint> {
        self.shadow_hint
    }

    /// The colour seen along a primary ray from the eye, fog included.
    pub fn primary(&mut self, ray: &Ray) -> Color {
        self.start_primary();
        self.trace(ray, 0)
    }

    /// Counts a primary ray and forgets what the last one met.
    fn start_primary(&mut self) {
        self.counts.primary += 1;
        self.first_hit = FirstHit::default();
        self.first_point = Vec3::NAN;
        self.shadows = ShadowBits::default();
    }

    /// [`Self::primary`] for a ray from the eye that can only hit objects among `candidates`
    /// (in object order): the list of its screen tile ([`crate::accel::screen`]).
    pub fn primary_among(&mut self, ray: &Ray, candidates: &[u32]) -> Color {
        self.start_primary();
        let hit = self
            .plan
            .nearest_among(self.scene, ray, candidates, &mut self.counts);
        self.follow(ray, hit.as_ref(), 0, 0.0, 1.0, None)
    }

    /// [`Self::primary_among`], and also the pattern radius at the hit
    /// ([`crate::shape::Shape::pattern_radius`]; infinite for a miss), computed with the
    /// surface in one go ([`crate::shape::Shape::surface_and_radius`]): for the samples that
    /// adaptive sampling judges.
    pub fn primary_judged(&mut self, ray: &Ray, candidates: &[u32]) -> (Color, Real) {
        let mut seen = (Color::ZERO, Real::NAN);
        self.primary_judged_batch([*ray], candidates, |color, radius, _, _, _| {
            seen = (color, radius)
        });
        seen
    }

    /// Adds to `sum`, in order, the colours (each clamped to [0, 1]) seen along the primary
    /// `rays` of one pixel, which can only hit objects among `candidates`: the same as
    /// [`Self::primary_among`] for each ray in turn, but, [`PIXEL_BATCH`] rays at a time, the
    /// hits are found first, so that the surfaces of the samples on one object are computed
    /// together ([`Shape::surfaces`]: side by side Julia orbits).
    ///
    /// [`Shape::surfaces`]: crate::shape::Shape::surfaces
    pub fn primary_pixel(
        &mut self,
        rays: impl IntoIterator<Item = Ray>,
        candidates: &[u32],
        sum: &mut Color,
    ) {
        // One pixel of any number of rays.
        self.primary_pixels(rays, candidates, usize::MAX, std::slice::from_mut(sum));
    }

    /// [`Self::primary_pixel`] for several pixels of `per_pixel` rays each, one after the
    /// other in `rays`, batched together: pixel k's colours are added, in order, to `sums[k]`.
    pub fn primary_pixels(
        &mut self,
        rays: impl IntoIterator<Item = Ray>,
        candidates: &[u32],
        per_pixel: usize,
        sums: &mut [Color],
    ) {
        let mut k = 0;
        self.batches::<false>(rays, candidates, &mut |color, _, _, _, _| {
            sums[k / per_pixel] += color.clamp(Color::ZERO, Color::ONE);
            k += 1;
        });
    }

    /// [`Self::primary_judged`] for each of `rays`, batched as in [`Self::primary_pixel`]:
    /// calls `each(colour, pattern radius, first hit, first point, shadow answers)` for each
    /// ray in order.
    pub fn primary_judged_batch(
        &mut self,
        rays: impl IntoIterator<Item = Ray>,
        candidates: &[u32],
        mut each: impl FnMut(Color, Real, FirstHit, Vec3, ShadowBits),
    ) {
        self.batches::<true>(rays, candidates, &mut each);
    }

    /// Traces `rays` [`PIXEL_BATCH`] at a time, with pattern radii if `JUDGED` (a constant, so
    /// that the plain path carries none of the judged one).
    fn batches<const JUDGED: bool>(
        &mut self,
        rays: impl IntoIterator<Item = Ray>,
        candidates: &[u32],
        each: &mut impl FnMut(Color, Real, FirstHit, Vec3, ShadowBits),
    ) {
        let mut scratch = std::mem::take(&mut self.scratch);
        let mut rays = rays.into_iter().peekable();
        self.judging = JUDGED;
        while rays.peek().is_some() {
            scratch.rays.clear();
            scratch.rays.extend(rays.by_ref().take(PIXEL_BATCH));
            self.batch::<JUDGED>(&mut scratch, candidates, each);
        }
        self.judging = false;
        self.scratch = scratch;
    }

    /// One batch: the hits of the rays in `scratch`, then the surfaces (and pattern radii if
    /// `JUDGED`) of the samples on each object together, then each sample's shading in order.
    fn batch<const JUDGED: bool>(
        &mut self,
        scratch: &mut PixelScratch<'a>,
        candidates: &[u32],
        each: &mut impl FnMut(Color, Real, FirstHit, Vec3, ShadowBits),
    ) {
        scratch.hits.clear();
        self.plan.nearest_among_each(
            self.scene,
            &scratch.rays,
            candidates,
            &mut self.counts,
            &mut scratch.t_max,
            &mut scratch.nearest,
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
                scratch.found_judged.clear();
                scratch
                    .found_judged
                    .resize(scratch.points.len(), (Color::ZERO, 0, 0.0));
                shape.surfaces_and_radii(&scratch.points, base, &mut scratch.found_judged);
                for (&k, &(color, cell, radius)) in
                    scratch.members.iter().zip(&scratch.found_judged)
                {
                    scratch.surfaces[k] = Some((color, cell));
                    scratch.radii[k] = radius;
                }
            } else {
                scratch.found.clear();
                scratch.found.resize(scratch.points.len(), (Color::ZERO, 0));
                shape.surfaces(&scratch.points, base, &mut scratch.found);
                for (&k, &surface) in scratch.members.iter().zip(&scratch.found) {
                    scratch.surfaces[k] = Some(surface);
                }
            }
        }
        for k in 0..count {
            self.start_primary();
            // Read in place: copies of the ray and hit to the stack were read back across the
            // seams of the 16-byte stores that made them, which store forwarding cannot serve
            // (an eighth of the render's time stalled there).
            let (ray, hit) = (&scratch.rays[k], scratch.hits[k].as_ref());
            let color = self.follow(ray, hit, 0, 0.0, 1.0, scratch.surfaces[k].as_ref());
            let radius = if JUDGED { scratch.radii[k] } else { Real::NAN };
            each(
                color,
                radius,
                self.first_hit,
                self.first_point,
                self.shadows,
            );
        }
    }

    /// The colour seen along `ray` at recursion `depth` (0 for primary rays), as if it started
    /// at the eye.
    pub fn trace(&mut self, ray: &Ray, depth: u32) -> Color {
        self.trace_path(ray, depth, 0.0, 1.0)
    }

    /// `trace` for a ray whose path from the eye so far has fog-weighted length `travelled` and
    /// whose colour will count with `weight` in the pixel.
    ///
    /// Fog belongs to the path, not to the first hit (report 3.8 measures from the eye; we
    /// measure along the whole path): each surface's own shading is fogged by the length of the
    /// path that reaches it, so an object seen through clear glass or in a mirror is fogged by
    /// how far the light really travelled, and an index-1 sphere is invisible.
    fn trace_path(&mut self, ray: &Ray, depth: u32, travelled: Real, weight: Real) -> Color {
        let hit = self.plan.nearest_hit(self.scene, ray, &mut self.counts);
        self.follow(ray, hit.as_ref(), depth, travelled, weight, None)
    }

    /// The colour along `ray`, which meets `hit` first, whose [`Shape::surface`] is `surface`
    /// if already known.
    ///
    /// [`Shape::surface`]: crate::shape::Shape::surface
    fn follow(
        &mut self,
        ray: &Ray,
        hit: Option<&Hit<'a>>,
        depth: u32,
        travelled: Real,
        weight: Real,
        surface: Option<&(Color, u32)>,
    ) -> Color {
        let scene = self.scene;
        let Some(hit) = hit else {
            // A miss is infinitely far: behind the fog, if there is one.
            return scene.fog.as_ref().map_or(scene.background, |fog| fog.color);
        };
        let travelled = match &scene.fog {
            Some(fog) => travelled + fog.weighted_length(hit.point - ray.origin),
            None => travelled,
        };
        if depth == 0 {
            self.first_hit.object = hit.index as u32 + 1;
            self.first_point = hit.point;
        }
        self.shade(ray, hit, depth, travelled, weight, surface)
    }

    fn shade(
        &mut self,
        ray: &Ray,
        hit: &Hit<'_>,
        depth: u32,
        travelled: Real,
        weight: Real,
        surface: Option<&(Color, u32)>,
    ) -> Color {
        let m = &hit.object.material;
        let (base, pattern) = surface
            .copied()
            .unwrap_or_else(|| hit.object.shape.surface(hit.point, m.color));
        if depth == 0 {
            self.first_hit.pattern = pattern;
        }
        // Light the side the ray sees: the inside of an open cone, the back of a quad.
        let n = hit.normal_facing(ray.dir);

        let mut color = self.direct_light(ray, hit, n, base, depth == 0);
        if let Some(fog) = &self.scene.fog {
            color = color.lerp(fog.color, fog.amount_at(travelled));
        }

        if depth >= self.scene.max_depth {
            return color;
        }
        // Whether a secondary ray of this share of the colour can still change the pixel.
        let levels = self.scene.max_depth - depth - 1;
        let cutoff = self.plan.cutoff();
        let worth =
            |share: Real, tint: Real| share > 0.0 && cutoff.matters(weight * share * tint, levels);
        if m.transmits() {
            let tint = base.max_element();
            let mut through = Color::ZERO;
            for (share, ior) in [(m.transparency, 1.0), (m.refractivity, m.refractive_index)] {
                if worth(share, tint) {
                    let w = weight * share * tint;
                    through += share * self.transmit(ray, hit, ior, depth, travelled, w);
                } else if share > 0.0 {
                    self.counts.rays_cut += 1;
                }
            }
            color = m.local_weight() * color + base * through;
        }
        if worth(m.reflectivity, 1.0) {
            self.counts.reflected += 1;
            let reflected = hit.spawn_ray(reflect(ray.dir, n));
            let w = weight * m.reflectivity;
            color += m.reflectivity * self.trace_path(&reflected, depth + 1, travelled, w);
        } else if m.reflectivity > 0.0 {
            self.counts.rays_cut += 1;
        }
        color
    }

    /// Ambient plus, for each light that reaches the point, Phong diffuse and specular scaled by
    /// the filter of whatever transparent objects the shadow ray crossed. For primary samples
    /// of adaptive sampling, shadow answers are taken from the hint where it has them and, for
    /// judged samples, recorded in [`Self::shadows`].
    fn direct_light(
        &mut self,
        ray: &Ray,
        hit: &Hit<'_>,
        n: Vec3,
        base: Color,
        primary: bool,
    ) -> Color {
        let m = &hit.object.material;
        let mut color = m.ambient * self.scene.ambient * base;
        // Decided once here, so that the plain path costs a predictable branch a light.
        let track = primary && (self.judging || self.shadow_hint.is_some());
        let hint = match self.shadow_hint {
            Some(h) if track && h.object == hit.index as u32 + 1 => h.bits,
            _ => ShadowBits::default(),
        };
        // Every shadow ray leaves on the lit side, the side `n` faces: one origin for all.
        let shadow_origin = spawn_origin(hit.point, n);
        for (i, light) in self.scene.lights.iter().enumerate() {
            // None also when the light is behind the surface: then there is nothing to shadow.
            let Some(sample) = light.sample_facing(hit.point, Some(n)) else {
                self.counts.shadow_rays_skipped += 1;
                continue;
            };
            let n_dot_l = n.dot(sample.to_light);
            if n_dot_l <= 0.0 {
                self.counts.shadow_rays_skipped += 1;
                continue; // the same test after rounding, for the last ulp
            }
            let known = if track { hint.known(i) } else { None };
            let filter = if let Some(filter) = known {
                self.counts.shadow_rays_reused += 1;
                filter
            } else {
                self.counts.shadow += 1;
                let shadow_ray = Ray {
                    origin: shadow_origin,
                    dir: sample.to_light,
                };
                let receiver = Receiver {
                    index: hit.index,
                    test: self
                        .plan
                        .may_reenter(hit.index, hit.normal.dot(sample.to_light)),
                };
                self.plan.light_transmittance(
                    self.scene,
                    i,
                    &shadow_ray,
                    &sample,
                    receiver,
                    &mut self.counts,
                )
            };
            if track && self.judging {
                self.shadows.record(i, filter);
            }
            if filter == Color::ZERO {
                continue;
            }
            if primary {
                self.first_hit.lit |= 1 << i.min(31);
            }
            let mut phong = m.diffuse * n_dot_l * base;
            if m.specular > 0.0 {
                let r_dot_v = reflect(-sample.to_light, n).dot(-ray.dir);
                if r_dot_v > 0.0 {
                    phong += Color::splat(m.specular * highlight(r_dot_v, m.shininess));
                }
            }
            color += sample.color * filter * phong;
        }
        color
    }

    /// The colour seen through the object hit, passing in with relative index `ior` (1 for plain
    /// transparency) and out again (report 3.2). Inside a solid, the ray is followed to where it
    /// leaves the same object, reflecting internally while Snell's law allows no exit. A surface
    /// that encloses no volume (a quad, the open cone) is a thin sheet: light passes it unbent.
    fn transmit(
        &mut self,
        ray: &Ray,
        hit: &Hit<'_>,
        ior: Real,
        depth: u32,
        travelled: Real,
        weight: Real,
    ) -> Color {
        let shape = &hit.object.shape;
        self.counts.refracted += 1;
        if !shape.encloses_volume() {
            return self.trace_path(&hit.spawn_ray(ray.dir), depth + 1, travelled, weight);
        }
        // The fog counts the path inside the object too.
        let mut travelled = travelled;
        // Where the ray is inside now, and the exit it is known to reach (if it was already
        // inside, as from a camera placed in the glass, this hit is that exit).
        let (mut inside, mut exit) = if ray.dir.dot(hit.normal) < 0.0 {
            match refract(ray.dir, hit.normal, 1.0 / ior) {
                Some(dir) => (hit.spawn_ray(dir.normalize()), None),
                None => return Color::ZERO, // ior < 1 beyond the critical angle
            }
        } else {
            (*ray, Some(hit.point))
        };
        for _ in 0..MAX_INTERNAL_BOUNCES {
            let p = match exit.take() {
                Some(p) => p,
                None => match shape.intersect(&inside, 0.0..Real::INFINITY) {
                    Some(t) => {
                        if let Some(fog) = &self.scene.fog {
                            travelled += fog.weighted_length(t * inside.dir);
                        }
                        inside.at(t)
                    }
                    // Rounding let the ray slip out through the entry point: it carries on.
                    None => return self.trace_path(&inside, depth + 1, travelled, weight),
                },
            };
            let n = shape.normal(p);
            // The outward normal faces away from the inner ray; Snell wants the facing one.
            match refract(inside.dir, -n, ior) {
                Some(dir) => {
                    let out = spawn_ray(p, n, dir.normalize());
                    return self.trace_path(&out, depth + 1, travelled, weight);
                }
                None => {
                    self.counts.refracted += 1;
                    inside = spawn_ray(p, n, reflect(inside.dir, n));
                }
            }
        }
        Color::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::highlight;

    #[test]
    fn highlight_is_the_power_for_whole_and_fractional_exponents() {
        for &x in &[0.0, 1e-3, 0.37, 0.9, 0.999_999, 1.0] {
            for &n in &[0.0, 1.0, 2.0, 7.0, 50.0, 100.0, 1000.0, 2.5, 1e4] {
                let (got, want) = (highlight(x, n), x.powf(n));
                assert!(
                    (got - want).abs() <= 1e-13 * want.abs() + 1e-300,
                    "{x}^{n}: {got} against {want}"
                );
            }
        }
        assert_eq!(highlight(0.5, 3.0), 0.125);
    }
}
