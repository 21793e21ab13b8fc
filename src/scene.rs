//! The scene: objects (a shape joined with a material), lights, fog, camera (and the path it
//! may follow, [`crate::animation`]) and the global settings of a render, and the hit record of
//! a ray meeting one of its objects.

mod file;
pub mod input;
pub mod obj;

pub use file::{
    files_named, load_file, parse, parse_in, SceneError, MAX_DEPTH_LIMIT, MAX_JULIA_ITERATIONS,
};

/// The default scene's file, built into the binary.
pub const DEFAULT_SCENE_RON: &str = include_str!("../assets/scenes/default.ron");

use crate::animation::CameraPath;
use crate::camera::Camera;
use crate::light::Light;
use crate::material::Material;
use crate::math::{spawn_origin, spawn_ray, Color, Ray, Real, Similarity, Vec3};
use crate::shape::{Shape, Surface};
use crate::texture::{Footprint, ImageTexture};
use std::path::PathBuf;
use std::sync::Arc;

/// Name the built-in scene goes by in messages.
pub const DEFAULT_SCENE_NAME: &str = "built-in assets/scenes/default.ron";

/// The default scene: checkered floor, Julia-set back wall, a mirror, a glass, a transparent and
/// an opaque sphere, a cone, a cube, two point lights, a spotlight and fog with the vignette.
/// It is [`DEFAULT_SCENE_RON`], the file built into the binary.
pub fn default_scene() -> Scene {
    // The text is part of the binary and a test parses it; failing here is a build defect.
    parse(DEFAULT_SCENE_RON, DEFAULT_SCENE_NAME)
        .unwrap_or_else(|e| panic!("the built-in default scene is invalid: {e}"))
}

/// A shape with its appearance.
#[derive(Debug)]
pub struct Object {
    /// The geometry.
    pub shape: Box<dyn Shape>,
    /// How it looks.
    pub material: Material,
    /// An image whose colour replaces the material's `color` point by point, through the
    /// shape's [`Shape::texture_uv`]; shared with the other objects that name its file.
    texture: Option<Arc<ImageTexture>>,
    /// The largest side of the shape's bounds, which the spawn offset of a ray leaving it
    /// follows ([`crate::math::spawn_offset`]): kept here so a hit reads it without a call.
    size: Real,
    /// Whether its colour varies over the surface (an image texture, or the shape's own:
    /// [`Shape::varies`]), so that filtering can change it: kept for the same reason.
    varies: bool,
}

impl Object {
    /// Joins `shape` and `material`.
    pub fn new(shape: impl Shape + 'static, material: Material) -> Self {
        Self::boxed(Box::new(shape), material)
    }

    /// Joins a boxed `shape` and `material`.
    pub fn boxed(shape: Box<dyn Shape>, material: Material) -> Self {
        let bounds = shape.bounds();
        Self {
            size: (bounds.max - bounds.min).max_element(),
            varies: shape.varies(),
            shape,
            material,
            texture: None,
        }
    }

    /// The same object with `texture` as its colour: the shape should have texture
    /// coordinates ([`Shape::texture_uv`]), or the material's colour stays (scene files
    /// refuse a texture on shapes without them).
    pub fn with_texture(mut self, texture: Arc<ImageTexture>) -> Self {
        self.texture = Some(texture);
        self.varies = true;
        self
    }

    /// The image texture, if the object has one.
    #[inline]
    pub fn texture(&self) -> Option<&Arc<ImageTexture>> {
        self.texture.as_ref()
    }

    /// Whether the object's colour varies over its surface: a filtered look-up can differ from
    /// the point sample only where this holds.
    #[inline]
    pub fn varies(&self) -> bool {
        self.varies
    }

    /// Whether the object's colour comes from an image texture: then its surface must be
    /// asked of [`Self::surface_at`] (which knows the ray, as a mesh's texture coordinates
    /// need), not of the shape's batch look-ups ([`Shape::surfaces`]), which see only points.
    #[inline]
    pub fn is_textured(&self) -> bool {
        self.texture.is_some()
    }

    /// The object moved by `by`: its shape moved, the same material and texture.
    pub fn transformed(&self, by: &Similarity) -> Self {
        Self {
            texture: self.texture.clone(),
            varies: self.varies,
            ..Self::boxed(self.shape.transformed(by), self.material.clone())
        }
    }

    /// The largest side of the shape's bounds.
    #[inline]
    pub fn size(&self) -> Real {
        self.size
    }

    /// The surface where `ray` hit the object at `t`, point `p`: at the point alone, or
    /// averaged over `footprint` when given ([`crate::texture`]). An image texture's colour
    /// is its nearest texel, or its trilinear look-up over the footprint; its cell is 0 (an
    /// image has no cells: adaptive sampling follows its colours).
    #[inline]
    pub fn surface_at(
        &self,
        ray: &Ray,
        t: Real,
        p: Vec3,
        footprint: Option<&Footprint>,
    ) -> Surface {
        if let Some(texture) = &self.texture {
            // No coordinates there (a mesh's triangle not found again): the material's colour.
            if let Some(uv) = self.shape.texture_uv(ray, t, p, footprint) {
                return Surface {
                    color: texture.sample(&uv, footprint.is_some()),
                    cell: 0,
                };
            }
            return Surface {
                color: self.material.color,
                cell: 0,
            };
        }
        match footprint {
            None => self.shape.surface(p, self.material.color),
            Some(f) => self.shape.surface_over(p, f, self.material.color),
        }
    }
}

/// Linear fog towards `color`, complete at `end` units from the eye (report section 3.8), as a
/// scene file gives it; [`FogView`] is the same fog seen from a camera.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fog {
    /// The colour everything fades to.
    pub color: Color,
    /// Distance at which the fog is opaque.
    pub end: Real,
    /// How much more the sideways distance (along the camera's right, world x for the course
    /// camera) counts than the rest: values above 1 darken the left and right edges of the
    /// view, the report's vignette. Defaults to 1 (none) in a scene file.
    #[serde(default = "no_vignette")]
    pub vignette: Real,
}

fn no_vignette() -> Real {
    1.0
}

impl Fog {
    /// The fog as `camera` sees it: its vignette follows the camera's sideways axis.
    pub fn seen_by(&self, camera: &Camera) -> FogView {
        let right = camera.axes()[0];
        FogView {
            color: self.color,
            end: self.end,
            vignette: self.vignette,
            right,
            right_is_x: right.y == 0.0 && right.z == 0.0,
            stretch: self.vignette * self.vignette - 1.0,
        }
    }

    /// The same fog for a scene moved by `by`: its end scales with the scene.
    pub fn transformed(&self, by: &Similarity) -> Self {
        Self {
            end: by.length(self.end),
            ..self.clone()
        }
    }
}

/// A [`Fog`] seen from a camera: the report weights the sideways part of each path segment, so
/// that the left and right edges of the view fade first (section 3.8). Sideways is the
/// camera's right, not a world axis: the picture must not change when the scene and camera
/// turn together, nor the vignette slide onto the depth axis when the camera orbits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FogView {
    /// The colour everything fades to.
    pub color: Color,
    /// Weighted distance at which the fog is opaque.
    pub end: Real,
    /// The weight of the sideways part ([`Fog::vignette`]).
    pub vignette: Real,
    /// The camera's unit right ([`Camera::axes`]).
    right: Vec3,
    /// Whether that is ±x, as for the course camera and any camera whose right stays
    /// horizontal along x: then the report's own formula, which weighted world x, is the same
    /// length bit for bit at a third of the work.
    right_is_x: bool,
    /// vignette² − 1.
    stretch: Real,
}

impl FogView {
    /// The length of the path segment `d` as the fog counts it: its part along the camera's
    /// right weighted by `vignette`.
    #[inline]
    pub fn weighted_length(&self, d: Vec3) -> Real {
        if self.right_is_x {
            return Vec3::new(self.vignette * d.x, d.y, d.z).length();
        }
        // |d|² with the sideways part d·r counted vignette² times instead of once.
        let sideways = d.dot(self.right);
        (d.length_squared() + self.stretch * sideways * sideways).sqrt()
    }

    /// The fog's share of the colour at the end of a path of weighted length `distance`:
    /// 0 at the eye, 1 from `end` on.
    #[inline]
    pub fn amount_at(&self, distance: Real) -> Real {
        (distance / self.end).clamp(0.0, 1.0)
    }

    /// `color` at `p` seen straight from `eye` through the fog.
    #[inline]
    pub fn apply(&self, color: Color, eye: Vec3, p: Vec3) -> Color {
        color.lerp(self.color, self.amount_at(self.weighted_length(p - eye)))
    }
}

/// Everything a render needs to know about the world.
#[derive(Debug)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Colour of rays that hit nothing (the fog colour replaces it when there is fog).
    pub background: Color,
    /// Ambient light colour; each material scales it by its `ambient` coefficient.
    pub ambient: Color,
    /// Deepest recursion of `trace` (reflection and refraction); the course default is 5.
    pub max_depth: u32,
    /// Optional fog.
    pub fog: Option<Fog>,
    /// The lights.
    pub lights: Vec<Light>,
    /// The objects.
    pub objects: Vec<Object>,
    /// The files the scene was read from, each once: the scene file ([`load_file`]), then the
    /// meshes and textures it names, as they were opened (relative to the scene file's
    /// directory). Live reload watches them. Empty for a scene built in code.
    pub sources: Vec<PathBuf>,
    /// The path the camera follows over the frames of an animation, if the scene has one;
    /// frame 0 of an orbit is [`Self::camera`] itself.
    pub animation: Option<CameraPath>,
}

impl Default for Scene {
    /// An empty scene with the course camera, black background, white ambient, depth 5, no
    /// animation.
    fn default() -> Self {
        Self {
            camera: Camera::default(),
            background: Color::ZERO,
            ambient: Color::ONE,
            max_depth: 5,
            fog: None,
            lights: Vec::new(),
            objects: Vec::new(),
            sources: Vec::new(),
            animation: None,
        }
    }
}

/// A ray's nearest intersection with the scene.
#[derive(Clone, Copy, Debug)]
pub struct Hit<'a> {
    /// Ray parameter of the hit.
    pub t: Real,
    /// The hit point.
    pub point: Vec3,
    /// The outward unit normal of the surface there.
    pub normal: Vec3,
    /// The object hit.
    pub object: &'a Object,
    /// Its index in [`Scene::objects`].
    pub index: usize,
}

impl Hit<'_> {
    /// The size of the numbers the hit point was computed from beyond its own coordinates:
    /// its object's size and the length of the ray that found it, which its rounding error
    /// grows with ([`crate::math::spawn_offset`]).
    #[inline]
    pub fn reach(&self) -> Real {
        if self.t > self.object.size {
            self.t
        } else {
            self.object.size
        }
    }

    /// A ray leaving the hit point along unit `dir`, lifted off the surface to the side it goes.
    #[inline]
    pub fn spawn_ray(&self, dir: Vec3) -> Ray {
        spawn_ray(self.point, self.reach(), self.normal, dir)
    }

    /// The hit point lifted off the surface to the side the unit normal `n` faces.
    #[inline]
    pub fn spawn_origin(&self, n: Vec3) -> Vec3 {
        spawn_origin(self.point, self.reach(), n)
    }

    /// The unit normal on the side a ray along `dir` sees: the side that is lit (the inside of
    /// an open cone, the back of a quad).
    #[inline]
    pub fn normal_facing(&self, dir: Vec3) -> Vec3 {
        if dir.dot(self.normal) > 0.0 {
            -self.normal
        } else {
            self.normal
        }
    }
}

impl Scene {
    /// The whole scene moved by `by`, camera, its path, lights and fog included: it renders the same
    /// picture (the invariance tests hold the renderer to that, docs/accuracy.md).
    pub fn transformed(&self, by: &Similarity) -> Self {
        Self {
            camera: self.camera.transformed(by),
            background: self.background,
            ambient: self.ambient,
            max_depth: self.max_depth,
            fog: self.fog.as_ref().map(|fog| fog.transformed(by)),
            lights: self.lights.iter().map(|l| l.transformed(by)).collect(),
            objects: self.objects.iter().map(|o| o.transformed(by)).collect(),
            sources: self.sources.clone(),
            animation: self.animation.as_ref().map(|a| a.transformed(by)),
        }
    }

    /// The hit of `ray` at `t` on object `index`, by value, for a caller that uses it at once
    /// ([`Self::hit_into`] fills a slot that is read later; writing this one through a slot
    /// and copying it out would stall on the store forwarding that function avoids).
    #[inline]
    pub fn hit(&self, ray: &Ray, t: Real, index: usize) -> Hit<'_> {
        let object = &self.objects[index];
        let point = ray.at(t);
        Hit {
            t,
            point,
            normal: object.shape.normal_at(ray, t, point),
            object,
            index,
        }
    }

    /// [`Self::hit`], written into `slot` field by field. A batch of hits is filled this way:
    /// a hit built on the stack and copied into its slot at once is read back in 16-byte
    /// pieces across the seams of the smaller stores that built it, which store forwarding
    /// cannot serve.
    #[inline]
    pub fn hit_into<'s, 'h>(
        &'s self,
        slot: &'h mut Option<Hit<'s>>,
        ray: &Ray,
        t: Real,
        index: usize,
    ) -> &'h mut Hit<'s> {
        let object = &self.objects[index];
        let point = ray.at(t);
        let hit = slot.insert(Hit {
            t,
            point,
            normal: Vec3::ZERO,
            object,
            index,
        });
        hit.normal = object.shape.normal_at(ray, t, point);
        hit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::consts::{PI, TAU};
    use crate::shape::{Plane, Sphere};

    /// An 8 × 4 texture whose texel (x, y) holds (x, y, 0) / 1000: each says where it is.
    fn coordinates() -> Arc<ImageTexture> {
        let texels = (0..4)
            .flat_map(|y| (0..8).map(move |x| [x as f32 / 1000.0, y as f32 / 1000.0, 0.0]))
            .collect();
        Arc::new(ImageTexture::from_linear(8, 4, texels))
    }

    fn texel_of(c: Color) -> (usize, usize) {
        (
            (c.x * 1000.0).round() as usize,
            (c.y * 1000.0).round() as usize,
        )
    }

    /// The texel `object` shows where `ray` meets it.
    fn seen(object: &Object, ray: &Ray) -> (usize, usize) {
        let t = object
            .shape
            .intersect(ray, 0.0..Real::INFINITY)
            .expect("a hit");
        texel_of(object.surface_at(ray, t, ray.at(t), None).color)
    }

    fn floor() -> Object {
        let corners = [(-10.0, 0.0), (10.0, 0.0), (10.0, -20.0), (-10.0, -20.0)]
            .map(|(x, z)| Vec3::new(x, -1.0, z));
        let [a, b, c, d] = corners;
        Object::new(Plane::new(a, b, c, d), Material::default()).with_texture(coordinates())
    }

    /// The ray straight down onto the floor's point at image coordinates (u, v): u runs along
    /// a→b (x), v from d back to a (the image's top at the far edge).
    fn onto_floor(u: Real, v: Real) -> Ray {
        let p = Vec3::new(-10.0 + 20.0 * u, -1.0, -20.0 + 20.0 * v);
        Ray::new(p + 5.0 * Vec3::Y, -Vec3::Y)
    }

    #[test]
    fn a_textured_plane_shows_the_texel_at_each_known_uv() {
        let floor = floor();
        assert!(floor.is_textured());
        for y in 0..4 {
            for x in 0..8 {
                let ray = onto_floor((x as Real + 0.5) / 8.0, (y as Real + 0.5) / 4.0);
                assert_eq!(seen(&floor, &ray), (x, y));
            }
        }
        // Seen from above with the far edge up, the image's left is at −x, its top far away:
        // not mirrored.
        assert_eq!(seen(&floor, &onto_floor(0.01, 0.01)), (0, 0));
        assert_eq!(seen(&floor, &onto_floor(0.99, 0.99)), (7, 3));
    }

    /// The ray from outside onto the sphere's point at longitude/latitude coordinates (u, v).
    fn onto_sphere(sphere: &Sphere, u: Real, v: Real) -> Ray {
        let (phi, theta) = ((u - 0.5) * TAU, v * PI);
        let d = Vec3::new(
            theta.sin() * phi.sin(),
            theta.cos(),
            theta.sin() * phi.cos(),
        );
        Ray::new(sphere.center + 3.0 * sphere.radius * d, -d)
    }

    #[test]
    fn a_textured_sphere_shows_the_texel_at_each_known_longitude_and_latitude() {
        let sphere = Sphere::new(Vec3::new(1.0, 2.0, -30.0), 5.0);
        let object = Object::new(sphere.clone(), Material::default()).with_texture(coordinates());
        for y in 0..4 {
            for x in 0..8 {
                let ray = onto_sphere(&sphere, (x as Real + 0.5) / 8.0, (y as Real + 0.5) / 4.0);
                assert_eq!(seen(&object, &ray), (x, y), "texel ({x}, {y})");
            }
        }
        // The image's middle faces +z; seen from +z, its right half is to the right (+x) and
        // its top is up: not mirrored.
        let front = |x: Real, y: Real| {
            let origin = sphere.center + Vec3::new(x, y, 20.0);
            seen(&object, &Ray::new(origin, -Vec3::Z))
        };
        assert_eq!(front(0.5, 0.5), (4, 1));
        assert_eq!(front(-0.5, 0.5), (3, 1));
        assert_eq!(front(0.5, -0.5), (4, 2));
        // The poles clamp: the top row at the top, the bottom row at the bottom.
        let down = Ray::new(sphere.center + 20.0 * Vec3::Y, -Vec3::Y);
        assert_eq!(seen(&object, &down).1, 0);
        let up = Ray::new(sphere.center - 20.0 * Vec3::Y, Vec3::Y);
        assert_eq!(seen(&object, &up).1, 3);
    }

    #[test]
    fn moved_objects_keep_their_texture_coordinates() {
        let by = Similarity::translation(Vec3::new(3.0, -7.0, 11.0))
            .after(&Similarity::rotation(Vec3::new(0.3, 1.0, -0.2), 0.9))
            .after(&Similarity::scaling(2.5));
        let sphere = Sphere::new(Vec3::new(1.0, 2.0, -30.0), 5.0);
        let objects = [
            (
                Object::new(sphere.clone(), Material::default()).with_texture(coordinates()),
                (0..32)
                    .map(|k| {
                        onto_sphere(
                            &sphere,
                            (k % 8) as Real / 8.0 + 0.06,
                            0.1 + (k / 8) as Real / 4.5,
                        )
                    })
                    .collect::<Vec<_>>(),
            ),
            (
                floor(),
                (0..32)
                    .map(|k| onto_floor((k % 8) as Real / 8.0 + 0.06, 0.1 + (k / 8) as Real / 4.5))
                    .collect(),
            ),
        ];
        for (object, rays) in objects {
            let moved = object.transformed(&by);
            assert!(moved.is_textured());
            for ray in rays {
                let there = Ray::new(by.point(ray.origin), by.vector(ray.dir));
                assert_eq!(seen(&moved, &there), seen(&object, &ray), "{ray:?}");
            }
        }
    }

    /// uv at `p` and at `p + h·dp`, against the changes `texture_uv` gives over `dp`.
    fn changes_match_differences(
        shape: &dyn Shape,
        ray: &Ray,
        dp: Vec3,
        project: impl Fn(Vec3) -> Vec3,
    ) {
        let t = shape.intersect(ray, 0.0..Real::INFINITY).unwrap();
        let p = ray.at(t);
        let footprint = Footprint {
            dpdx: dp,
            dpdy: 0.5 * dp.cross(shape.normal(p)),
        };
        let uv = shape.texture_uv(ray, t, p, Some(&footprint)).unwrap();
        for (offset, change) in [(footprint.dpdx, uv.dx), (footprint.dpdy, uv.dy)] {
            let h = 1e-5;
            let q = project(p + h * offset);
            let ray_q = Ray::new(q + shape.normal(q), -shape.normal(q));
            let near = shape.texture_uv(&ray_q, 1.0, q, None).unwrap();
            for k in 0..2 {
                let difference = ([near.u, near.v][k] - [uv.u, uv.v][k]) / h;
                assert!(
                    (difference - change[k]).abs() < 1e-4 * (1.0 + change[k].abs()),
                    "{k}: {difference} vs {change:?}"
                );
            }
        }
    }

    #[test]
    fn footprint_changes_are_the_derivatives_of_the_coordinates() {
        let sphere = Sphere::new(Vec3::new(1.0, 2.0, -30.0), 5.0);
        let centre = sphere.center;
        for (u, v) in [(0.3, 0.4), (0.01, 0.7), (0.99, 0.2), (0.5, 0.5)] {
            let ray = onto_sphere(&sphere, u, v);
            let on_sphere = |q: Vec3| centre + 5.0 * (q - centre).normalize();
            let n = -ray.dir;
            let tangent = n.cross(Vec3::new(0.3, 0.8, 0.1)).normalize() * 0.2;
            changes_match_differences(&sphere, &ray, tangent, on_sphere);
        }
        let floor = floor();
        let ray = onto_floor(0.3, 0.6);
        changes_match_differences(floor.shape.as_ref(), &ray, Vec3::new(0.4, 0.0, -0.1), |q| q);
    }
}
