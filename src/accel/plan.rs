//! The scene-time plan: the fast [`Visibility`], decided once per scene before the first ray, so
//! that each query takes the cheap path wherever the scene allows.
//!
//! - A light buffer per light ([`crate::accel::light_buffer`]): a shadow ray is tested only
//!   against the objects seen from the light in its direction, not farther from the light than
//!   its origin, and never against the convex surface it leaves. A light whose cells would be
//!   crowded (a crowd of thousands of objects) gets none: its shadow rays search the hierarchy.
//!   Nor do the lights past a budget of memory for all buffers together
//!   ([`LIGHT_BUFFER_BUDGET`]): a crowd of thousands of lights costs a few bytes a light.
//! - Primary rays come with the candidates of their screen tile
//!   ([`crate::accel::screen`]), built per view by the renderer.
//! - A bounding-volume hierarchy over the objects of larger scenes, for the other rays and for
//!   crowded cells: a ray is tested only against the objects whose boxes it crosses. Small
//!   scenes are searched object by object.
//! - With no transparent or refractive object, a shadow ray stops at its first hit (any-hit);
//!   otherwise it collects the tint of every transmitting object on the way (report 3.3).
//! - A ray inside a solid is tested against the solid and the objects that reach into it,
//!   usually none.

use crate::accel::grid::CandidateGrid;
use crate::accel::light_buffer::{expected_candidates, LightBuffer};
use crate::accel::screen::whole_scene;
use crate::accel::Bvh;
use crate::math::Aabb;
use crate::math::{spawn_offset, Color, Ray, Real, Vec3};
use crate::scene::{Hit, Scene};
use crate::shape::Reentry;
use crate::stats::RayCounts;
use crate::visibility::{face_wins_before, Candidates, InsideHit, ShadowRay, Visibility};
use std::sync::{Arc, OnceLock};

/// Scenes with at most this many objects are searched object by object: when a few large boxes
/// (a floor, a wall) span most rays, walking the hierarchy costs more than the few shape tests it
/// saves.
const LINEAR_SEARCH_MAX: usize = 12;

/// The most memory the light buffers of one scene take together, in bytes: lights are given
/// buffers in the scene's order until their total reaches it, and the lights after get none
/// (their shadow rays search the hierarchy or the object list, as a crowded buffer's do). A
/// buffer costs at least 6 × 1025 cell offsets, some 25 KB, and 50–90 KB over a few objects,
/// so that without a budget 10⁵ lights (a 7 MB scene file) took 4.6 GB. The example scenes'
/// buffers take at most 4.1 MiB together (many-spheres.ron's two lights over 301 objects), the
/// others' under 0.3 MiB; 64 MiB gives some 870 lights over the default scene's eight objects
/// buffers (`tests/plan.rs`), and a few over a large scene.
pub const LIGHT_BUFFER_BUDGET: usize = 64 << 20;

/// Decisions and structures for rendering one scene.
#[derive(Clone, Debug)]
pub struct Plan {
    /// `None` for small scenes, which are searched linearly.
    bvh: Option<Bvh>,
    /// Whether any object lets light through.
    any_transmissive: bool,
    /// One per light, in the scene's order; `None` for a light whose buffer's cells would be
    /// crowded ([`expected_candidates`]) or that came after the budget was spent
    /// ([`LIGHT_BUFFER_BUDGET`]): its shadow rays search the hierarchy. Boxed, so that a light
    /// without one costs a pointer.
    light_buffers: Vec<Option<Box<LightBuffer>>>,
    /// Whether every light has a buffer.
    every_light_buffered: bool,
    /// Per object, when a ray leaving it can meet it again ([`crate::shape::Hints::reentry`]),
    /// asked once per render instead of once per shadow ray.
    reentry: Vec<Reentry>,
    /// Per solid, the other objects that reach into it: all a ray inside it can meet before
    /// its far side ([`Visibility::nearest_hit_inside`]), usually none; or too many to list.
    inside: Vec<Inside>,
    /// What tells the objects that reach into a crowded solid: kept only if some solid is.
    overlaps: Option<Overlaps>,
    /// The largest coordinate of an eye the light buffers' margins allow for ([`Self::serves`]).
    eye_reach: Real,
    /// The screen tiles of images that are not outlined: one list of every object, made when
    /// first asked for and shared by every frame ([`Self::whole_scene_tiles`]).
    whole_scene: OnceLock<Arc<CandidateGrid>>,
}

/// Most objects listed as reaching into one solid: past it, the solid is [`Inside::Crowded`] and
/// a ray inside it searches the hierarchy instead. Listing every object that reaches into each
/// solid is quadratic in a crowd of overlapping solids: 3·10⁴ equal overlapping spheres (a
/// 1.8 MB file) took 3.65 GB and minutes. The example scenes list at most 9 (`thin.ron`), most
/// of them none; at least [`LINEAR_SEARCH_MAX`], so that a crowded solid is always in a scene
/// with a hierarchy.
const INSIDE_LIST_MAX: usize = 64;

/// Most objects tested for reaching into one solid, for the same reason: boxes that meet
/// without their balls meeting are tested too, so that [`INSIDE_LIST_MAX`] alone does not
/// bound the time. Past it the solid is crowded as well, which is always correct, only
/// slower for its rays. The example scenes test at most 11 (`thin.ron`).
const INSIDE_TESTS_MAX: usize = 4 * INSIDE_LIST_MAX;

/// What a ray inside a solid may meet besides the solid's own surface.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Inside {
    /// The other objects that reach into it ([`Overlaps::reach_into`]), in object order: usually
    /// none.
    Listed(Box<[u32]>),
    /// Too many to list ([`INSIDE_LIST_MAX`], [`INSIDE_TESTS_MAX`]): a ray inside it searches
    /// the hierarchy for them ([`Plan::nearest_inside_crowded`]).
    Crowded,
}

impl Inside {
    /// Whether some other object reaches into the solid, as far as is known: a crowded solid
    /// counts as reached into.
    #[inline]
    fn any(&self) -> bool {
        match self {
            Self::Listed(list) => !list.is_empty(),
            Self::Crowded => true,
        }
    }
}

/// The objects' bounds and balls, which tell whether one object reaches into another.
#[derive(Clone, Debug)]
struct Overlaps {
    bounds: Vec<Aabb>,
    balls: Vec<Option<(Vec3, Real)>>,
}

impl Overlaps {
    fn new(scene: &Scene) -> Self {
        Self {
            bounds: scene.objects.iter().map(|o| o.shape.bounds()).collect(),
            balls: scene.objects.iter().map(|o| o.shape.ball()).collect(),
        }
    }

    /// Whether objects `i` and `j` reach into each other, judged by their bounds and, for
    /// spheres, by the spheres themselves ([`crate::shape::Hints::ball`]).
    /// Objects that only touch count as apart (a ball or a glass block resting on the floor),
    /// also where rounding makes them overlap by a hair, as it does once the scene is moved or
    /// turned: there the surfaces meet at most in a point or along a face, where which of the
    /// two a ray inside meets first is a matter of rounding, and the solid's own face is the
    /// stable answer.
    fn reach_into(&self, i: usize, j: usize) -> bool {
        let (a, b) = (&self.bounds[i], &self.bounds[j]);
        let scale = [a.min, a.max, b.min, b.max]
            .iter()
            .fold(0.0 as Real, |m, v| m.max(v.abs().max_element()));
        // Far above the rounding of the bounds (an ulp is 1.1e-16 of the scale), far below
        // any overlap that is meant.
        let margin = 1e-9 * scale;
        let boxes = (a.min + margin).cmplt(b.max).all() && (b.min + margin).cmplt(a.max).all();
        // How far a ball's centre is from the other's box, or from the other ball's centre.
        let gap = |c: Vec3, other: &Aabb| (c.clamp(other.min, other.max) - c).length();
        boxes
            && match (self.balls[i], self.balls[j]) {
                (Some((c, r)), Some((d, s))) => (c - d).length() + margin < r + s,
                (Some((c, r)), None) => gap(c, b) + margin < r,
                (None, Some((d, s))) => gap(d, a) + margin < s,
                (None, None) => true,
            }
    }
}

/// Per object that encloses a volume, the other objects that reach into it
/// ([`Overlaps::reach_into`]), or [`Inside::Crowded`] past [`INSIDE_LIST_MAX`] of them (or
/// [`INSIDE_TESTS_MAX`] tests); none for a surface that encloses nothing.
///
/// `hierarchy` is over boxes that hold the objects' bounds (padded ones do): it only proposes
/// the pairs to test.
fn reaching_into(overlaps: &Overlaps, scene: &Scene, hierarchy: &Bvh) -> Vec<Inside> {
    // Each solid against the objects whose boxes meet its box, found in a hierarchy over the
    // boxes: pairs are tested where boxes meet, not all n² of them. The solids are taken in
    // the hierarchy's leaf order, so that one query walks much the same nodes as the last,
    // still in cache.
    let n = scene.objects.len();
    let mut inside = vec![Inside::Listed(Box::new([])); n];
    let mut list = Vec::new();
    for i in hierarchy.leaf_order() {
        if !scene.objects[i].shape.encloses_volume() {
            continue;
        }
        list.clear();
        let mut tests = 0;
        let complete = hierarchy.overlapping(&overlaps.bounds[i], |j| {
            if j != i {
                tests += 1;
                if overlaps.reach_into(i, j) {
                    list.push(j as u32);
                }
            }
            list.len() <= INSIDE_LIST_MAX && tests <= INSIDE_TESTS_MAX
        });
        inside[i] = if complete {
            // In object order, as the tracer's tests of them are.
            list.sort_unstable();
            Inside::Listed(list.as_slice().into())
        } else {
            Inside::Crowded
        };
    }
    inside
}

/// The surface a shadow ray leaves, and whether the ray can meet it again.
#[derive(Clone, Copy, Debug)]
struct Receiver {
    /// Index of the object.
    index: usize,
    /// Whether the shadow ray must still be tested against it (see
    /// [`crate::shape::Hints::may_reenter`]).
    test: bool,
}

impl Receiver {
    /// Whether a shadow ray leaving this receiver skips object `i` untested.
    #[inline]
    fn skips(&self, i: usize) -> bool {
        i == self.index && !self.test
    }
}

impl Plan {
    /// Plans the rendering of `scene` as its own camera sees it.
    pub fn new(scene: &Scene) -> Self {
        Self::seen_from(scene, scene.camera.eye)
    }

    /// Plans the rendering of `scene` for every camera whose eye is no farther out than `eye`
    /// in any coordinate: nothing else in the plan depends on the camera, so one plan serves
    /// every frame of a camera moving within that reach ([`Self::serves`]).
    pub fn seen_from(scene: &Scene, eye: Vec3) -> Self {
        let boxes: Vec<Aabb> = scene
            .objects
            .iter()
            .map(|o| o.shape.bounds().padded())
            .collect();
        // The farthest any shadow ray's origin is lifted off its surface: the spawn offset at the
        // scene's largest coordinate, on its largest object or at the end of its longest ray
        // (from the eye, or across the scene: within 2√3 times the larger coordinate).
        let extent = boxes.iter().fold(0.0 as Real, |m, b| {
            m.max(b.min.abs().max_element())
                .max(b.max.abs().max_element())
        });
        let size = scene.objects.iter().fold(0.0, |m, o| o.size().max(m));
        // Room for the camera to move: any eye within four times the scene's extent is served,
        // so that orbiting and flying about the scene do not re-plan it.
        let eye_reach = eye.abs().max_element().max(4.0 * extent);
        let ray_length = 2.0 * (3.0 as Real).sqrt() * extent.max(eye_reach);
        let spawn_slack = spawn_offset(Vec3::splat(extent), size.max(ray_length));
        let hierarchy = Bvh::new(&boxes);
        let overlaps = Overlaps::new(scene);
        let inside = reaching_into(&overlaps, scene, &hierarchy);
        let overlaps = inside.contains(&Inside::Crowded).then_some(overlaps);
        let bvh = (scene.objects.len() > LINEAR_SEARCH_MAX).then_some(hierarchy);
        let mut spent = 0;
        let light_buffers: Vec<Option<Box<LightBuffer>>> = scene
            .lights
            .iter()
            .map(|l| {
                if spent >= LIGHT_BUFFER_BUDGET {
                    return None;
                }
                // Where the cells would be crowded, their shadow rays would go to the
                // hierarchy anyway: the outlines (one per object, face and light) would
                // cost set-up and memory for nothing.
                let crowded = bvh.is_some()
                    && expected_candidates(l.position(), &boxes) > LINEAR_SEARCH_MAX as Real;
                (!crowded).then(|| {
                    let buffer =
                        LightBuffer::new(l.position(), &scene.objects, &boxes, spawn_slack);
                    spent += buffer.bytes();
                    Box::new(buffer)
                })
            })
            .collect();
        Self {
            reentry: scene.objects.iter().map(|o| o.shape.reentry()).collect(),
            every_light_buffered: light_buffers.iter().all(Option::is_some),
            light_buffers,
            bvh,
            any_transmissive: scene.objects.iter().any(|o| o.material.transmits()),
            inside,
            overlaps,
            eye_reach,
            whole_scene: OnceLock::new(),
        }
    }

    /// A plan for a camera at `eye` that the current plan does not serve ([`Self::serves`]),
    /// with room for it to move on: twice as far out, so that a camera pulling back re-plans
    /// once per doubling of its distance, not once per frame. The one policy for re-planning.
    pub fn reaching(scene: &Scene, eye: Vec3) -> Self {
        Self::seen_from(scene, 2.0 * eye)
    }

    /// The screen tiles of an image that does not outline the objects
    /// ([`crate::accel::screen::whole_scene`]), the same for every frame of the scene.
    pub fn whole_scene_tiles(&self) -> Arc<CandidateGrid> {
        self.whole_scene
            .get_or_init(|| Arc::new(whole_scene(self.reentry.len())))
            .clone()
    }

    /// Whether this plan may render views from `eye`: a farther eye casts longer primary rays,
    /// whose hit points are lifted farther than the light buffers' margins allow.
    pub fn serves(&self, eye: Vec3) -> bool {
        eye.abs().max_element() <= self.eye_reach
    }

    /// Calls `visit(object, t_max)` for the objects `ray` may hit within `t_max`, as
    /// [`Bvh::traverse`] does: every object for a small scene, those whose boxes the ray crosses
    /// otherwise.
    #[inline]
    fn candidates(
        &self,
        scene: &Scene,
        ray: &Ray,
        t_max: Real,
        mut visit: impl FnMut(usize, Real) -> Option<Real>,
    ) {
        match &self.bvh {
            Some(bvh) => bvh.traverse(ray, t_max, visit),
            None => {
                let mut t_max = t_max;
                for i in 0..scene.objects.len() {
                    match visit(i, t_max) {
                        Some(t) => t_max = t,
                        None => return,
                    }
                }
            }
        }
    }

    /// The light buffers, one per light in the scene's order; `None` for a light without one.
    pub fn light_buffers(&self) -> &[Option<Box<LightBuffer>>] {
        &self.light_buffers
    }

    /// Whether every light has a buffer (see [`Self::light_buffer`]).
    pub fn every_light_buffered(&self) -> bool {
        self.every_light_buffered
    }

    /// The bytes the light buffers take together ([`LIGHT_BUFFER_BUDGET`]).
    pub fn light_buffer_bytes(&self) -> usize {
        self.light_buffers.iter().flatten().map(|b| b.bytes()).sum()
    }

    /// Per object, whether it cannot shadow any point of itself that is seen from `eye`: a flat
    /// sheet never can; a closed convex solid can only shadow points that face away from the
    /// light, which are unlit anyway, as long as the eye is outside it (its bounds), so that
    /// every point seen is on its outside. (An open cone, seen through its base, can.)
    pub fn shadows_only_others(&self, scene: &Scene, eye: Vec3) -> Vec<bool> {
        scene
            .objects
            .iter()
            .zip(&self.reentry)
            .map(|(o, reentry)| match reentry {
                Reentry::Never => true,
                Reentry::Inwards => {
                    let b = o.shape.bounds();
                    o.shape.encloses_volume() && (eye.cmplt(b.min).any() || eye.cmpgt(b.max).any())
                }
                Reentry::Always => false,
            })
            .collect()
    }

    /// Whether a ray leaving object `index` with cosine `outward_dot_dir` to its outward normal
    /// can meet it again ([`crate::shape::Hints::may_reenter`]).
    #[inline]
    pub fn may_reenter(&self, index: usize, outward_dot_dir: Real) -> bool {
        self.reentry[index].allows(outward_dot_dir)
    }

    /// Whether object `index` is a flat sheet ([`Reentry::Never`]): a plane, a quad.
    #[inline]
    pub fn is_sheet(&self, index: usize) -> bool {
        self.reentry[index] == Reentry::Never
    }

    /// The light buffer of light `index`, if it has one (see [`expected_candidates`] and
    /// [`LIGHT_BUFFER_BUDGET`]).
    pub fn light_buffer(&self, index: usize) -> Option<&LightBuffer> {
        self.light_buffers[index].as_deref()
    }

    /// How much light gets through from the light at `distance` along `ray`, testing every
    /// object whose box the ray crosses: for shadow rays whose light-buffer cell is crowded.
    #[inline]
    fn transmittance_along(
        &self,
        scene: &Scene,
        ray: &Ray,
        distance: Real,
        counts: &mut RayCounts,
    ) -> Color {
        let t_max = ray.short_of(distance);
        let mut filter = Color::ONE;
        self.candidates(scene, ray, t_max, |i, t| {
            self.pass(scene, i, ray, t_max, &mut filter, counts)
                .then_some(t)
        });
        filter
    }

    /// What the list of a crowded solid's objects would give a ray inside it
    /// ([`Visibility::nearest_hit_inside`]): the nearest of the solid's `exit` and the hits of
    /// the objects that reach into it, found among the objects whose boxes the ray crosses. The
    /// list is tested in object order and a later object must be strictly nearer, so that of
    /// equal hits the solid's exit wins, then the lowest index; here the candidates come in
    /// the hierarchy's order, and that rule is applied to each, with the range widened by an
    /// ulp to see the equal ones. A shape's `intersect` gives the smallest parameter in its
    /// range, so each hit is the one the list would find.
    fn nearest_inside_crowded(
        &self,
        scene: &Scene,
        ray: &Ray,
        solid: usize,
        exit: Real,
        counts: &mut RayCounts,
    ) -> (Real, usize) {
        let overlaps = self.overlaps.as_ref().expect("kept for crowded solids");
        let mut nearest = (exit, solid);
        self.candidates(scene, ray, exit.next_up(), |j, t_max| {
            if j == solid || !overlaps.reach_into(solid, j) {
                return Some(t_max);
            }
            counts.intersection_tests += 1;
            if let Some(t) = scene.objects[j].shape.intersect(ray, 0.0..t_max) {
                let (best, k) = nearest;
                if t < best || (t == best && k != solid && j < k) {
                    nearest = (t, j);
                    return Some(t.next_up());
                }
            }
            Some(t_max)
        });
        nearest
    }

    /// Tests object `i` against the shadow ray and folds its tint into `filter`; `false` once
    /// nothing can get through any more.
    #[inline]
    fn pass(
        &self,
        scene: &Scene,
        i: usize,
        ray: &Ray,
        t_max: Real,
        filter: &mut Color,
        counts: &mut RayCounts,
    ) -> bool {
        counts.intersection_tests += 1;
        let object = &scene.objects[i];
        if !object.shape.occludes(ray, t_max) {
            return true;
        }
        if !self.any_transmissive || !object.material.transmits() {
            *filter = Color::ZERO;
            return false; // any-hit: one opaque blocker settles it
        }
        *filter *= object.material.shadow_filter();
        *filter != Color::ZERO
    }
}

/// Most rays of one batch whose hits are searched side by side ([`Plan::nearest_hits`]); larger
/// batches are searched in runs of this many.
const HIT_BATCH: usize = 64;

impl Visibility for Plan {
    #[inline]
    fn nearest_hit<'s>(
        &self,
        scene: &'s Scene,
        ray: &Ray,
        counts: &mut RayCounts,
    ) -> Option<Hit<'s>> {
        let mut nearest = None;
        self.candidates(scene, ray, Real::INFINITY, |i, t_max| {
            counts.intersection_tests += 1;
            match scene.objects[i].shape.intersect(ray, 0.0..t_max) {
                Some(t) => {
                    nearest = Some((t, i));
                    Some(t)
                }
                None => Some(t_max),
            }
        });
        nearest.map(|(t, i)| scene.hit(ray, t, i))
    }

    fn nearest_hit_inside<'s>(
        &self,
        scene: &'s Scene,
        ray: &Ray,
        solid: usize,
        counts: &mut RayCounts,
    ) -> InsideHit<'s> {
        // Before the ray leaves the solid it is inside the solid's volume, where only the objects
        // that reach into it can be: the solid and those are all it needs to be tested against.
        // No exit means the ray slipped out through rounding, and the caller traces it on.
        let object = &scene.objects[solid];
        let inside = &self.inside[solid];
        counts.intersection_tests += 1;
        let Some(exit) = object.shape.intersect(ray, 0.0..Real::INFINITY) else {
            return InsideHit {
                hit: None,
                others_inside: inside.any(),
            };
        };
        let nearest = match inside {
            Inside::Listed(others) => {
                let mut nearest = (exit, solid);
                for &j in others.iter() {
                    let j = j as usize;
                    counts.intersection_tests += 1;
                    if let Some(t) = scene.objects[j].shape.intersect(ray, 0.0..nearest.0) {
                        nearest = (t, j);
                    }
                }
                nearest
            }
            Inside::Crowded => self.nearest_inside_crowded(scene, ray, solid, exit, counts),
        };
        let mut hit = scene.hit(ray, nearest.0, nearest.1);
        if hit.index != solid && exit < face_wins_before(scene, solid, &hit) {
            hit = scene.hit(ray, exit, solid);
        }
        InsideHit {
            hit: Some(hit),
            others_inside: inside.any(),
        }
    }

    /// Where the candidates are few enough to search linearly, the batch is tested candidate
    /// by candidate ([`Shape::intersect_each`]): the rays' tests of one shape are independent,
    /// so they overlap in the pipeline, where one ray's tests of shape after shape each wait
    /// for the last hit.
    ///
    /// [`Shape::intersect_each`]: crate::shape::Shape::intersect_each
    fn nearest_hits<'s>(
        &self,
        scene: &'s Scene,
        rays: &[Ray],
        candidates: Candidates<'_>,
        counts: &mut RayCounts,
        hits: &mut Vec<Option<Hit<'s>>>,
    ) {
        let candidates = match candidates {
            Candidates::Among(list) if list.len() <= LINEAR_SEARCH_MAX || self.bvh.is_none() => {
                list
            }
            _ => {
                hits.extend(rays.iter().map(|ray| self.nearest_hit(scene, ray, counts)));
                return;
            }
        };
        for rays in rays.chunks(HIT_BATCH) {
            let mut t_max = [Real::INFINITY; HIT_BATCH];
            let mut nearest = [u32::MAX; HIT_BATCH];
            let (t_max, nearest) = (&mut t_max[..rays.len()], &mut nearest[..rays.len()]);
            for &i in candidates {
                counts.intersection_tests += rays.len() as u64;
                scene.objects[i as usize]
                    .shape
                    .intersect_each(rays, i, t_max, nearest);
            }
            // In place ([`Scene::hit_into`]), not built on the stack and copied.
            let first = hits.len();
            hits.resize(first + rays.len(), None);
            for (k, slot) in hits[first..].iter_mut().enumerate() {
                if nearest[k] != u32::MAX {
                    scene.hit_into(slot, &rays[k], t_max[k], nearest[k] as usize);
                }
            }
        }
    }

    /// Only the light buffer's candidates in the ray's direction are tested, and the receiver
    /// only where the ray can meet it again. The cell is found from `sample.from_light`,
    /// unnormalised: it depends only on the ratios of its components, so the lookup need not
    /// wait for the square root and the division that normalise the ray, and the cells'
    /// margins absorb the last-bit difference from `-ray.dir`.
    #[inline]
    fn transmittance(
        &self,
        scene: &Scene,
        shadow: &ShadowRay<'_>,
        counts: &mut RayCounts,
    ) -> Color {
        let ShadowRay {
            light,
            ref ray,
            sample,
            receiver,
        } = *shadow;
        let distance = sample.distance;
        let Some(buffer) = &self.light_buffers[light] else {
            return self.transmittance_along(scene, ray, distance, counts);
        };
        let candidates = buffer.candidates(sample.from_light);
        if candidates.len() > LINEAR_SEARCH_MAX && self.bvh.is_some() {
            return self.transmittance_along(scene, ray, distance, counts);
        }
        let size = receiver.reach();
        let receiver = Receiver {
            index: receiver.index,
            test: self.may_reenter(receiver.index, receiver.normal.dot(sample.to_light)),
        };
        // Most shadow rays see nothing from the light but their receiver (whose list then
        // holds only it), so the bounds below wait for the first candidate to be tested.
        let mut candidates = candidates.iter().map(|&i| i as usize);
        let Some(first) = candidates.find(|&i| !receiver.skips(i)) else {
            return Color::ONE;
        };
        let t_max = ray.short_of(distance);
        let lift = spawn_offset(ray.origin, size);
        // An object wholly farther from the light than the ray's origin cannot be in the way.
        let reach = distance + 2.0 * lift;
        let mut filter = Color::ONE;
        for i in std::iter::once(first).chain(candidates) {
            if receiver.skips(i)
                || buffer.min_distance(i) > reach
                || buffer.sheet_beside(i, ray.origin, lift)
            {
                continue;
            }
            if !self.pass(scene, i, ray, t_max, &mut filter, counts) {
                break;
            }
        }
        filter
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;
    use crate::scene::Object;
    use crate::shape::{Cuboid, Sphere};

    #[test]
    fn the_hierarchy_finds_what_testing_every_pair_finds() {
        let mut next = crate::math::test_numbers(0x2545_f491_4f6c_dd1d);
        let mut scene = Scene::default();
        for k in 0..300 {
            let c = Vec3::new(next() * 40.0, next() * 10.0, next() * 10.0);
            let size = 0.2 + next() * 2.0;
            scene.objects.push(if k % 3 == 0 {
                Object::new(
                    Cuboid::new(c, Vec3::splat(size), next()),
                    Material::default(),
                )
            } else {
                Object::new(Sphere::new(c, size), Material::default())
            });
        }
        // A plane (a sheet, no volume) crossing everything, and a touching pair.
        scene.objects.push(Object::new(
            crate::shape::Plane::new(
                Vec3::new(-100.0, 5.0, -100.0),
                Vec3::new(100.0, 5.0, -100.0),
                Vec3::new(100.0, 5.0, 100.0),
                Vec3::new(-100.0, 5.0, 100.0),
            ),
            Material::default(),
        ));
        let boxes: Vec<Aabb> = scene.objects.iter().map(|o| o.shape.bounds()).collect();
        let found = reaching_into(&Overlaps::new(&scene), &scene, &Bvh::new(&boxes));
        // Every pair on its own, as the reference.
        let everything = |i: usize| -> Vec<u32> {
            (0..scene.objects.len())
                .filter(|&j| j != i && scene.objects[i].shape.encloses_volume())
                .filter(|&j| found_pair(&scene, i, j))
                .map(|j| j as u32)
                .collect()
        };
        let mut pairs = 0;
        for (i, inside) in found.iter().enumerate() {
            let Inside::Listed(list) = inside else {
                panic!("object {i} is crowded");
            };
            assert_eq!(**list, everything(i), "object {i}");
            pairs += list.len();
        }
        assert!(pairs > 50, "the test scene has overlaps to find: {pairs}");
    }

    /// Spheres of equal radius around nearly one centre, every one reaching into every other,
    /// a few of them boxes, and glass that lets rays in.
    fn overlapping_crowd(count: usize) -> Scene {
        let mut next = crate::math::test_numbers(0x9e37_79b9_7f4a_7c15);
        let mut scene = Scene::default();
        let glass = Material {
            transparency: 0.5,
            refractivity: 0.4,
            refractive_index: 1.3,
            ..Material::default()
        };
        for k in 0..count {
            let c = Vec3::new(next(), next(), -60.0 + next());
            let shape: Box<dyn crate::shape::Shape> = if k % 7 == 3 {
                Box::new(Cuboid::new(c, Vec3::splat(6.0 + next()), next()))
            } else if k % 11 == 5 {
                // Exactly equal spheres, a little smaller: often the nearest, and their hits tie, so that
                // the list's order must decide.
                Box::new(Sphere::new(Vec3::new(0.5, 0.5, -59.5), 6.5))
            } else {
                Box::new(Sphere::new(c, 7.0))
            };
            scene.objects.push(Object::boxed(shape, glass.clone()));
        }
        scene
    }

    #[test]
    fn a_crowd_of_overlapping_solids_is_crowded_and_its_rays_find_what_the_lists_find() {
        let scene = overlapping_crowd(INSIDE_LIST_MAX + 40);
        let plan = Plan::new(&scene);
        assert!(plan.inside.iter().all(|i| *i == Inside::Crowded));
        assert!(plan.overlaps.is_some());
        // The same scene with the full lists, as the reference.
        let overlaps = Overlaps::new(&scene);
        let listed = Plan {
            inside: (0..scene.objects.len())
                .map(|i| {
                    let all = (0..scene.objects.len()).filter(|&j| j != i);
                    let list: Vec<u32> = all
                        .filter(|&j| overlaps.reach_into(i, j))
                        .map(|j| j as u32)
                        .collect();
                    Inside::Listed(list.into())
                })
                .collect(),
            overlaps: None,
            ..plan.clone()
        };
        let mut next = crate::math::test_numbers(0x2545_f491_4f6c_dd1d);
        let (mut others, mut exits, mut ties) = (0, 0, 0);
        for k in 0..4_000 {
            let solid = k % scene.objects.len();
            // From a point near the crowd's centre, inside every solid, in any direction.
            let origin = Vec3::new(0.5, 0.5, -59.5) + 0.3 * Vec3::new(next(), next(), next());
            let dir = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
            let ray = Ray { origin, dir };
            let mut counts = RayCounts::default();
            let want = listed.nearest_hit_inside(&scene, &ray, solid, &mut counts);
            let got = plan.nearest_hit_inside(&scene, &ray, solid, &mut counts);
            assert!(want.others_inside && got.others_inside);
            let (want, got) = (want.hit.unwrap(), got.hit.unwrap());
            assert_eq!(
                (want.index, want.t),
                (got.index, got.t),
                "ray {k} in {solid}"
            );
            if want.index == solid {
                exits += 1;
            } else {
                others += 1;
            }
            ties +=
                usize::from(scene.objects[want.index].shape.ball().is_some_and(|b| {
                    b == (Vec3::new(0.5, 0.5, -59.5), 6.5) && want.index != solid
                }));
        }
        assert!(
            others > 1_000 && exits > 10 && ties > 50,
            "{others} {exits} {ties}"
        );
    }

    #[test]
    fn a_few_overlapping_solids_keep_their_lists() {
        let scene = overlapping_crowd(INSIDE_LIST_MAX);
        let plan = Plan::new(&scene);
        for (i, inside) in plan.inside.iter().enumerate() {
            assert!(
                matches!(inside, Inside::Listed(l) if l.len() == INSIDE_LIST_MAX - 1),
                "{i}"
            );
        }
        assert!(plan.overlaps.is_none());
    }

    /// Whether object `j` reaches into solid `i`, from a scene of just the two (where the
    /// hierarchy skips the pair only if their boxes are apart).
    fn found_pair(scene: &Scene, i: usize, j: usize) -> bool {
        let two = Scene {
            objects: vec![
                clone_object(&scene.objects[i]),
                clone_object(&scene.objects[j]),
            ],
            ..Scene::default()
        };
        let boxes: Vec<Aabb> = two.objects.iter().map(|o| o.shape.bounds()).collect();
        reaching_into(&Overlaps::new(&two), &two, &Bvh::new(&boxes))[0]
            == Inside::Listed(Box::new([1]))
    }

    fn clone_object(o: &Object) -> Object {
        Object::boxed(
            o.shape.transformed(&crate::math::Similarity::IDENTITY),
            o.material.clone(),
        )
    }
}
