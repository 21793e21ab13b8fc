//! Ray differentials against finite differences, through the tracer itself: a probe shape
//! records every surface lookup the tracer makes on it (the point, and the footprint when
//! textures are filtered). For each pixel whose ray reaches the probe, the footprint the
//! tracer handed over is compared with where the rays ±δ over in x and in y, traced as
//! rays of their own, meet the probe. Probes are planes, spheres, cones, boxes and smooth
//! meshes; they are seen directly, in a curved and a flat mirror, through a glass sphere
//! (two refractions) and through a transparent sheet.

use std::sync::{Arc, Mutex};
use whitted::camera::Camera;
use whitted::material::Material;
use whitted::math::{Aabb, Color, Ray, Real, Similarity, Vec3};
use whitted::scene::{Object, Scene};
use whitted::shape::{
    Cone, Cuboid, Flat, Hints, Mesh, Plane, Reentry, Shape, Sphere, Surface, SurfaceDetail,
};
use whitted::stats::RayCounts;
use whitted::texture::Footprint;
use whitted::trace::{Detail, Spacing, Tracer};
use whitted::visibility::{Candidates, Linear, Visibility};

/// What the tracer asked of a probe: the point and, if filtered, the footprint.
type Seen = Arc<Mutex<Vec<(Vec3, Option<Footprint>)>>>;

/// A shape that answers as `inner` does and records its surface lookups.
#[derive(Debug)]
struct Probe {
    inner: Box<dyn Shape>,
    seen: Seen,
}

impl Shape for Probe {
    fn intersect(&self, ray: &Ray, t_range: std::ops::Range<Real>) -> Option<Real> {
        self.inner.intersect(ray, t_range)
    }
    fn normal(&self, p: Vec3) -> Vec3 {
        self.inner.normal(p)
    }
    fn normal_at(&self, ray: &Ray, t: Real, p: Vec3) -> Vec3 {
        self.inner.normal_at(ray, t, p)
    }
    fn geometric_normal(&self, ray: &Ray, t: Real, p: Vec3, shading: Vec3) -> Vec3 {
        self.inner.geometric_normal(ray, t, p, shading)
    }
    fn normal_change(&self, ray: &Ray, t: Real, p: Vec3, dp: Vec3) -> Vec3 {
        self.inner.normal_change(ray, t, p, dp)
    }
    fn bounds(&self) -> Aabb {
        self.inner.bounds()
    }
    fn surface(&self, p: Vec3, base: Color) -> Surface {
        self.seen.lock().unwrap().push((p, None));
        self.inner.surface(p, base)
    }
    fn surface_over(&self, p: Vec3, footprint: &Footprint, base: Color) -> Surface {
        self.seen.lock().unwrap().push((p, Some(*footprint)));
        self.inner.surface_over(p, footprint, base)
    }
    fn encloses_volume(&self) -> bool {
        self.inner.encloses_volume()
    }
    /// As a texture would: so that the tracer hands it footprints.
    fn varies(&self) -> bool {
        true
    }
    fn transformed(&self, by: &Similarity) -> Box<dyn Shape> {
        Box::new(Probe {
            inner: self.inner.transformed(by),
            seen: self.seen.clone(),
        })
    }
}

impl Hints for Probe {
    fn hull(&self, viewpoint: Vec3) -> Option<Vec<Vec3>> {
        self.inner.hull(viewpoint)
    }
    fn hull_is_silhouette(&self) -> bool {
        self.inner.hull_is_silhouette()
    }
    fn ball(&self) -> Option<(Vec3, Real)> {
        self.inner.ball()
    }
    fn flat(&self) -> Option<Flat> {
        self.inner.flat()
    }
    fn reentry(&self) -> Reentry {
        self.inner.reentry()
    }
    fn cell_radius(&self, p: Vec3) -> Real {
        self.inner.cell_radius(p)
    }
    fn surface_details(&self, _points: &[Vec3], _out: &mut [SurfaceDetail]) -> bool {
        false
    }
}

/// A sphere of `radius` at `center` as a smooth mesh: `rings` bands of latitude, twice as many
/// of longitude, with the sphere's normals at the corners.
fn mesh_sphere(center: Vec3, radius: Real, rings: u32) -> Mesh {
    let point = |i: u32, j: u32| {
        let theta = std::f64::consts::PI * i as Real / rings as Real;
        let phi = std::f64::consts::PI * j as Real / rings as Real;
        Vec3::new(
            theta.sin() * phi.cos(),
            theta.cos(),
            -theta.sin() * phi.sin(),
        )
    };
    let (mut triangles, mut normals) = (Vec::new(), Vec::new());
    for i in 0..rings {
        for j in 0..2 * rings {
            let [a, b, c, d] = [
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            ];
            for t in [[a, b, c], [a, c, d]] {
                triangles.push(t.map(|n| center + radius * n));
                normals.push(t);
            }
        }
    }
    Mesh::new(triangles, Some(normals)).expect("a sphere has area")
}

/// The probes, each centred near `at` and about `size` across, facing +z where it matters.
fn probes(at: Vec3, size: Real) -> Vec<(&'static str, Box<dyn Shape>)> {
    let h = 0.5 * size;
    vec![
        (
            "plane",
            Box::new(Plane::new(
                at + Vec3::new(-h, -h, -0.3 * h),
                at + Vec3::new(h, -h, 0.3 * h),
                at + Vec3::new(h, h, 0.3 * h),
                at + Vec3::new(-h, h, -0.3 * h),
            )),
        ),
        ("sphere", Box::new(Sphere::new(at, h))),
        (
            "cone",
            Box::new(Cone::new(at - Vec3::new(0.0, h, 0.0), h, 2.0 * h)),
        ),
        ("box", Box::new(Cuboid::new(at, Vec3::splat(0.6 * h), 0.5))),
        ("mesh", Box::new(mesh_sphere(at, h, 24))),
    ]
}

/// A way of seeing the probe: the objects in front of it and where the probe goes.
struct Setup {
    name: &'static str,
    /// The objects the camera sees first (none: the probe directly).
    lenses: Vec<Object>,
    /// The probe's centre and size.
    probe: (Vec3, Real),
}

fn setups() -> Vec<Setup> {
    let mirror = Material {
        reflectivity: 1.0,
        ..Material::default()
    };
    let glass = Material {
        refractivity: 1.0,
        refractive_index: 1.5,
        ..Material::default()
    };
    let sheet = Material {
        transparency: 1.0,
        ..Material::default()
    };
    vec![
        Setup {
            name: "directly",
            lenses: vec![],
            probe: (Vec3::new(0.0, 0.0, -30.0), 12.0),
        },
        Setup {
            // Rays bounce back off the front of a mirror ball to a probe behind the eye.
            name: "in a curved mirror",
            lenses: vec![Object::new(
                Sphere::new(Vec3::new(0.0, 0.0, -30.0), 8.0),
                mirror.clone(),
            )],
            probe: (Vec3::new(0.0, 0.0, 40.0), 40.0),
        },
        Setup {
            name: "in a mirror cone",
            lenses: vec![Object::new(
                Cone::new(Vec3::new(0.0, -8.0, -30.0), 8.0, 16.0),
                mirror.clone(),
            )],
            probe: (Vec3::new(0.0, 50.0, 10.0), 50.0),
        },
        Setup {
            name: "in a smooth mirror mesh",
            lenses: vec![Object::new(
                mesh_sphere(Vec3::new(0.0, 0.0, -30.0), 8.0, 24),
                mirror.clone(),
            )],
            probe: (Vec3::new(0.0, 0.0, 40.0), 40.0),
        },
        Setup {
            // A mirror turned 45° about y sends the view off along +x.
            name: "in a flat mirror",
            lenses: vec![Object::new(
                Plane::new(
                    Vec3::new(-10.0, -10.0, -20.0),
                    Vec3::new(10.0, -10.0, -40.0),
                    Vec3::new(10.0, 10.0, -40.0),
                    Vec3::new(-10.0, 10.0, -20.0),
                ),
                mirror,
            )],
            probe: (Vec3::new(30.0, 0.0, -30.0), 14.0),
        },
        Setup {
            name: "through a glass sphere",
            lenses: vec![Object::new(
                Sphere::new(Vec3::new(0.0, 0.0, -30.0), 6.0),
                glass,
            )],
            probe: (Vec3::new(0.0, 0.0, -60.0), 24.0),
        },
        Setup {
            name: "through a transparent sheet",
            lenses: vec![Object::new(
                Plane::new(
                    Vec3::new(-9.0, -9.0, -20.0),
                    Vec3::new(9.0, -9.0, -20.0),
                    Vec3::new(9.0, 9.0, -20.0),
                    Vec3::new(-9.0, 9.0, -20.0),
                ),
                sheet,
            )],
            probe: (Vec3::new(0.0, 0.0, -35.0), 12.0),
        },
    ]
}

/// The points at which the tracer looked the probe up for the primary ray at image position
/// (`x`, `y`), and the footprints, when filtered over `spacing` pixels.
fn looked_up(
    tracer: &mut Tracer<'_, Linear>,
    seen: &Seen,
    projection: &whitted::camera::Projection,
    (x, y): (Real, Real),
    spacing: Option<Real>,
) -> Vec<(Vec3, Option<Footprint>)> {
    seen.lock().unwrap().clear();
    let spacing = spacing.map(|pixels| Spacing { projection, pixels });
    let ray = projection.ray(x, y);
    tracer.trace_primaries(
        [ray],
        Candidates::Any,
        None,
        (Detail::Colour, spacing),
        |_| {},
    );
    std::mem::take(&mut *seen.lock().unwrap())
}

#[test]
fn footprints_are_where_the_neighbouring_rays_meet_the_surface() {
    let (width, height) = (48, 36);
    let mut summary = Vec::new();
    for setup in setups() {
        for (probe_name, shape) in probes(setup.probe.0, setup.probe.1) {
            let seen = Seen::default();
            let mut objects: Vec<Object> = setup
                .lenses
                .iter()
                .map(|o| {
                    Object::boxed(
                        o.shape.transformed(&Similarity::IDENTITY),
                        o.material.clone(),
                    )
                })
                .collect();
            let lens_count = objects.len();
            objects.push(Object::new(
                Probe {
                    inner: shape,
                    seen: seen.clone(),
                },
                Material::default(),
            ));
            let scene = Scene {
                camera: Camera::default(),
                max_depth: 4,
                objects,
                ..Scene::default()
            };
            let projection = scene.camera.projection(width, height);
            let mut tracer = Tracer::new(&scene, &Linear);
            let (mut checked, mut through_lens) = (0, 0);
            for j in 0..height {
                for i in 0..width {
                    let at = (i as Real + 0.5, j as Real + 0.5);
                    let first = Linear
                        .nearest_hit(
                            &scene,
                            &projection.ray(at.0, at.1),
                            &mut RayCounts::default(),
                        )
                        .map(|h| h.index);
                    let filtered = looked_up(&mut tracer, &seen, &projection, at, Some(1.0));
                    let [(p, Some(footprint))] = filtered[..] else {
                        continue; // the probe not reached, or reached twice
                    };
                    // Where the rays δ over meet the probe, and 2δ over (to skip edges,
                    // where the neighbouring rays take another path).
                    let mut meet = |dx: Real, dy: Real| {
                        let found = looked_up(
                            &mut tracer,
                            &seen,
                            &projection,
                            (at.0 + dx, at.1 + dy),
                            None,
                        );
                        match found[..] {
                            [(q, None)] => Some(q),
                            _ => None,
                        }
                    };
                    let mut central = |d: Real, along_x: bool| {
                        let (ox, oy) = if along_x { (d, 0.0) } else { (0.0, d) };
                        Some((meet(ox, oy)? - meet(-ox, -oy)?) / (2.0 * d))
                    };
                    let (delta, mut smooth, mut pairs) = (1e-3, true, Vec::new());
                    for (along_x, analytic) in [(true, footprint.dpdx), (false, footprint.dpdy)] {
                        let (Some(near), Some(far)) =
                            (central(delta, along_x), central(2.0 * delta, along_x))
                        else {
                            smooth = false;
                            break;
                        };
                        smooth &= (near - far).length() <= 1e-4 * near.length();
                        pairs.push((analytic, near));
                    }
                    if !smooth {
                        continue;
                    }
                    for (analytic, numeric) in pairs {
                        assert!(
                            (analytic - numeric).length() <= 1e-4 * numeric.length(),
                            "{probe_name} {}: pixel {at:?}: footprint {analytic} but the \
                             neighbouring rays meet it {numeric} apart",
                            setup.name
                        );
                    }
                    // The footprint lies on the surface's tangent plane.
                    let n = scene.objects[lens_count].shape.normal(p);
                    let scale = footprint.dpdx.length().max(footprint.dpdy.length());
                    if probe_name != "mesh" && probe_name != "box" {
                        assert!(footprint.dpdx.dot(n).abs() <= 1e-6 * scale, "{probe_name}");
                    }
                    checked += 1;
                    through_lens += usize::from(first.is_some_and(|k| k < lens_count));
                }
            }
            summary.push(format!(
                "{probe_name} {}: {checked} ({through_lens} through the lens)",
                setup.name
            ));
            assert!(
                checked >= 20,
                "{probe_name} {}: only {checked} pixels checked",
                setup.name
            );
            if lens_count > 0 {
                assert!(
                    through_lens >= 20,
                    "{probe_name} {}: only {through_lens} pixels seen through the lens",
                    setup.name
                );
            }
        }
    }
    println!("{}", summary.join("\n"));
}
