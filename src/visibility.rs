//! What the tracer may ask of the scene's geometry: the nearest surface along a ray, and how
//! much of a light gets through to a point (report 3.3's tinted shadows).
//!
//! The recursive algorithm ([`crate::trace`]) sees only the [`Visibility`] trait, the way
//! pbrt-v4's integrators see only a `Primitive` aggregate. [`Linear`] answers by testing every
//! object in turn: it is the reference, simple enough to check by reading, that the tests hold
//! the fast answer to. [`crate::accel::Plan`] answers the same questions with light buffers,
//! screen tiles and a bounding-volume hierarchy.

use crate::light::LightSample;
use crate::math::{spawn_offset, Color, Ray, Real};
use crate::scene::{Hit, Scene};
use crate::stats::RayCounts;

/// Which objects a batch of primary rays can hit: any, or only those listed (object indices in
/// order, e.g. a screen tile's list). A list is a promise an implementation may rely on, never
/// one it must.
#[derive(Clone, Copy, Debug)]
pub enum Candidates<'a> {
    /// No promise: the rays may hit any object.
    Any,
    /// The rays can hit only these objects.
    Among(&'a [u32]),
}

/// The nearest hit of a ray that starts inside a solid ([`Visibility::nearest_hit_inside`]).
#[derive(Clone, Copy, Debug)]
pub struct InsideHit<'s> {
    /// What the ray meets first: the solid's own far side, or something inside it or cutting
    /// into it. `None` means the ray met nothing it was asked about (rounding let it slip out
    /// of the solid), and the caller traces it as an ordinary ray.
    pub hit: Option<Hit<'s>>,
    /// Whether anything but the solid itself may be met inside it. `false` is a promise that
    /// lets the tracer follow the ray from face to face without keeping track of the solid;
    /// `true` claims nothing.
    pub others_inside: bool,
}

/// A shadow ray: light `light`, seen through `sample`, from the point where `receiver` was hit,
/// along `ray`, which stops just short of the light.
#[derive(Clone, Copy, Debug)]
pub struct ShadowRay<'a> {
    /// The light's index in [`Scene::lights`].
    pub light: usize,
    /// From just off the receiver towards the light.
    pub ray: Ray,
    /// The light as the receiver's point sees it.
    pub sample: &'a LightSample,
    /// The hit the ray leaves.
    pub receiver: &'a Hit<'a>,
}

/// Ray queries over one scene. Each call counts the ray–shape tests it makes in `counts`.
pub trait Visibility: Sync {
    /// The nearest object `ray` hits.
    fn nearest_hit<'s>(
        &self,
        scene: &'s Scene,
        ray: &Ray,
        counts: &mut RayCounts,
    ) -> Option<Hit<'s>>;

    /// [`Self::nearest_hit`] of a ray that starts inside the solid object `solid` (a ray
    /// refracted into glass): the solid's own far side, or anything inside the solid or cutting
    /// into it, which is met first; where another surface lies within rounding of the solid's
    /// face, the face. The default asks [`Self::nearest_hit`] and claims nothing about what
    /// lies inside.
    fn nearest_hit_inside<'s>(
        &self,
        scene: &'s Scene,
        ray: &Ray,
        solid: usize,
        counts: &mut RayCounts,
    ) -> InsideHit<'s> {
        let hit = self
            .nearest_hit(scene, ray, counts)
            .map(|nearest| own_face_first(scene, ray, solid, nearest, counts));
        InsideHit {
            hit,
            others_inside: true,
        }
    }

    /// How much of its light gets through along `shadow`: zero when an opaque object is in the
    /// way, the product of the filters of the transmitting objects crossed (each once, however
    /// often the ray crosses it), white when nothing is.
    fn transmittance(&self, scene: &Scene, shadow: &ShadowRay<'_>, counts: &mut RayCounts)
        -> Color;

    /// [`Self::nearest_hit`] of each of `rays`, appended to `hits` in order. The default asks
    /// ray by ray; an implementation may use the `candidates` and test the whole batch against
    /// one candidate at a time.
    fn nearest_hits<'s>(
        &self,
        scene: &'s Scene,
        rays: &[Ray],
        candidates: Candidates<'_>,
        counts: &mut RayCounts,
        hits: &mut Vec<Option<Hit<'s>>>,
    ) {
        let _ = candidates;
        hits.extend(rays.iter().map(|ray| self.nearest_hit(scene, ray, counts)));
    }
}

/// `nearest`, the nearest hit of `ray` from inside the solid `solid`, unless the solid's own face
/// lies within rounding of it ([`face_wins_before`]): then that face.
fn own_face_first<'s>(
    scene: &'s Scene,
    ray: &Ray,
    solid: usize,
    nearest: Hit<'s>,
    counts: &mut RayCounts,
) -> Hit<'s> {
    if nearest.index == solid {
        return nearest;
    }
    counts.intersection_tests += 1;
    let window = face_wins_before(scene, solid, &nearest);
    match scene.objects[solid].shape.intersect(ray, 0.0..window) {
        Some(t) => scene.hit(ray, t, solid),
        None => nearest,
    }
}

/// Up to where along a ray inside the solid `solid` its own face is taken before `nearest`, a
/// hit on another surface: to the spawn offset past it. A glass block standing on the floor has
/// its bottom face in the floor's plane, and which of the two a ray inside meets first would be
/// decided by the last bit of a coordinate, differently wherever the scene is moved or turned;
/// the face is the answer that does not depend on it.
pub(crate) fn face_wins_before(scene: &Scene, solid: usize, nearest: &Hit<'_>) -> Real {
    let size = scene.objects[solid].size();
    nearest.t + spawn_offset(nearest.point, nearest.reach().max(size))
}

/// The reference: every query tests every object.
#[derive(Clone, Copy, Debug, Default)]
pub struct Linear;

impl Visibility for Linear {
    fn nearest_hit<'s>(
        &self,
        scene: &'s Scene,
        ray: &Ray,
        counts: &mut RayCounts,
    ) -> Option<Hit<'s>> {
        let mut nearest = None;
        let mut t_max = Real::INFINITY;
        for (i, object) in scene.objects.iter().enumerate() {
            counts.intersection_tests += 1;
            if let Some(t) = object.shape.intersect(ray, 0.0..t_max) {
                t_max = t;
                nearest = Some((t, i));
            }
        }
        nearest.map(|(t, i)| scene.hit(ray, t, i))
    }

    fn transmittance(
        &self,
        scene: &Scene,
        shadow: &ShadowRay<'_>,
        counts: &mut RayCounts,
    ) -> Color {
        let ray = &shadow.ray;
        let t_max = ray.short_of(shadow.sample.distance);
        let mut filter = Color::ONE;
        for object in &scene.objects {
            counts.intersection_tests += 1;
            if object.shape.occludes(ray, t_max) {
                if !object.material.transmits() {
                    return Color::ZERO;
                }
                filter *= object.material.shadow_filter();
                if filter == Color::ZERO {
                    return filter;
                }
            }
        }
        filter
    }
}
