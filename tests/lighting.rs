//! Lighting on tiny scenes with answers worked out by hand: shadows, tinted shadows, the
//! spotlight cone, and fog at its two ends.

use whitted::accel::Plan;
use whitted::camera::Camera;
use whitted::light::Light;
use whitted::material::Material;
use whitted::math::{consts, Color, Ray, Real, Vec3};
use whitted::scene::{Fog, Object, Scene};
use whitted::shape::{Plane, Sphere};
use whitted::trace::Tracer;
use whitted::visibility::Linear;

/// The colour along the primary `ray`, traced through the reference visibility; the plan must
/// give the same.
fn trace(s: &Scene, ray: &Ray) -> Color {
    let reference = Tracer::new(s, &Linear).trace(ray);
    let plan = Plan::new(s);
    assert_eq!(
        Tracer::new(s, &plan).trace(ray),
        reference,
        "plan and reference"
    );
    reference
}

/// A white matte floor at y = 0 spanning x, z ∈ [−50, 50], no specular.
fn floor() -> Object {
    Object::new(
        Plane::new(
            Vec3::new(-50.0, 0.0, 50.0),
            Vec3::new(50.0, 0.0, 50.0),
            Vec3::new(50.0, 0.0, -50.0),
            Vec3::new(-50.0, 0.0, -50.0),
        ),
        Material {
            specular: 0.0,
            ..Material::colored(Color::ONE)
        },
    )
}

/// A ray straight down onto the floor at (x, 0, z).
fn down_at(x: Real, z: Real) -> Ray {
    Ray::new(Vec3::new(x, 10.0, z), -Vec3::Y)
}

fn scene(objects: Vec<Object>, lights: Vec<Light>) -> Scene {
    Scene {
        objects,
        lights,
        ..Scene::default()
    }
}

fn assert_close(a: Color, b: Color) {
    assert!((a - b).abs().max_element() < 1e-9, "{a} != {b}");
}

#[test]
fn unshadowed_floor_gets_ambient_plus_lambert() {
    let s = scene(
        vec![floor()],
        vec![Light::point(Vec3::new(0.0, 20.0, 0.0), Color::ONE)],
    );
    let c = trace(&s, &down_at(0.0, 0.0));
    assert_close(c, Color::splat(0.2 + 1.0));
}

#[test]
fn point_fully_in_shadow_gets_ambient_only() {
    let blocker = Object::new(
        Sphere::new(Vec3::new(0.0, 5.0, 0.0), 1.0),
        Material::default(),
    );
    let s = scene(
        vec![floor(), blocker],
        vec![Light::point(Vec3::new(0.0, 20.0, 0.0), Color::ONE)],
    );
    // Seen from beside the sphere, the point under it is in its shadow.
    let ray = Ray::new(Vec3::new(0.0, 0.5, 10.0), Vec3::new(0.0, -0.5, -10.0));
    let c = trace(&s, &ray);
    assert_close(c, Color::splat(0.2));
}

#[test]
fn shadow_behind_a_transparent_green_object_is_green_tinted() {
    let green = Color::new(0.1, 0.9, 0.2);
    let glass = Object::new(
        Sphere::new(Vec3::new(0.0, 5.0, 0.0), 1.0),
        Material {
            transparency: 0.5,
            ..Material::colored(green)
        },
    );
    let s = scene(
        vec![floor(), glass],
        vec![Light::point(Vec3::new(0.0, 20.0, 0.0), Color::ONE)],
    );
    let ray = Ray::new(Vec3::new(0.0, 0.5, 10.0), Vec3::new(0.0, -0.5, -10.0));
    let hit_n_dot_l = 1.0; // the light is straight above the shaded point
    let c = trace(&s, &ray);
    assert_close(c, Color::splat(0.2) + 0.5 * green * hit_n_dot_l);
}

#[test]
fn two_lights_add_and_each_casts_its_own_shadow() {
    let blocker = Object::new(
        Sphere::new(Vec3::new(0.0, 5.0, 0.0), 1.0),
        Material::default(),
    );
    let lights = vec![
        Light::point(Vec3::new(0.0, 20.0, 0.0), Color::splat(0.5)),
        Light::point(Vec3::new(20.0, 20.0, 0.0), Color::splat(0.5)),
    ];
    let s = scene(vec![floor(), blocker], lights);
    let ray = Ray::new(Vec3::new(0.0, 0.5, 10.0), Vec3::new(0.0, -0.5, -10.0));
    let c = trace(&s, &ray);
    // The overhead light is blocked; the other arrives at 45°.
    let lambert = 0.5 * consts::FRAC_1_SQRT_2;
    assert_close(c, Color::splat(0.2 + lambert));
}

#[test]
fn spotlight_lights_inside_its_cone_and_not_outside() {
    let spot = Light::spot(Vec3::new(0.0, 10.0, 0.0), -Vec3::Y, 15.0, Color::ONE);
    let s = scene(vec![floor()], vec![spot]);
    // tan 15° · 10 ≈ 2.68 is the lit radius.
    let inside = trace(&s, &down_at(2.0, 0.0));
    let outside = trace(&s, &down_at(3.0, 0.0));
    assert!(inside.x > 0.2 + 0.9, "lit: {inside}");
    assert_close(outside, Color::splat(0.2));
}

#[test]
fn spotlight_shadow_is_tinted_by_transparent_objects_too() {
    let red = Color::new(1.0, 0.0, 0.0);
    let filter = Object::new(
        Sphere::new(Vec3::new(0.0, 5.0, 0.0), 1.0),
        Material {
            transparency: 1.0,
            ..Material::colored(red)
        },
    );
    let spot = Light::spot(Vec3::new(0.0, 10.0, 0.0), -Vec3::Y, 15.0, Color::ONE);
    let s = scene(vec![floor(), filter], vec![spot]);
    let ray = Ray::new(Vec3::new(0.0, 0.5, 10.0), Vec3::new(0.0, -0.5, -10.0));
    let c = trace(&s, &ray);
    assert_close(c, Color::new(1.2, 0.2, 0.2));
}

#[test]
fn fog_is_absent_at_the_eye_and_complete_from_its_end() {
    let fog = Fog {
        color: Color::new(0.1, 0.2, 0.3),
        end: 100.0,
        vignette: 2.0,
    }
    .seen_by(&Camera::default());
    let c = Color::new(0.9, 0.5, 0.1);
    let eye = Vec3::ZERO;
    assert_eq!(fog.apply(c, eye, eye), c);
    assert_eq!(fog.apply(c, eye, Vec3::new(0.0, 0.0, -100.0)), fog.color);
    assert_eq!(fog.apply(c, eye, Vec3::new(0.0, 0.0, -1e6)), fog.color);
    // Half way along the axis: half fog. Sideways distance counts twice (the vignette).
    assert_close(
        fog.apply(c, eye, Vec3::new(0.0, 0.0, -50.0)),
        c.lerp(fog.color, 0.5),
    );
    assert_close(
        fog.apply(c, eye, Vec3::new(25.0, 0.0, 0.0)),
        c.lerp(fog.color, 0.5),
    );
}

#[test]
fn the_vignette_weights_the_cameras_sideways_axis_not_world_x() {
    let fog = Fog {
        color: Color::new(0.1, 0.2, 0.3),
        end: 100.0,
        vignette: 2.0,
    };
    // A camera looking down −x: its right is −z.
    let camera = Camera {
        look_at: Vec3::new(-40.0, 0.0, 0.0),
        ..Camera::default()
    };
    let fog = fog.seen_by(&camera);
    let c = Color::new(0.9, 0.5, 0.1);
    let eye = Vec3::ZERO;
    // 25 units sideways (along z) count double; 50 along the view count once; 25 along world x,
    // now the depth axis, count once: the quarter the old world-x rule made a half.
    assert_close(
        fog.apply(c, eye, Vec3::new(0.0, 0.0, 25.0)),
        c.lerp(fog.color, 0.5),
    );
    assert_close(
        fog.apply(c, eye, Vec3::new(-50.0, 0.0, 0.0)),
        c.lerp(fog.color, 0.5),
    );
    assert_close(
        fog.apply(c, eye, Vec3::new(25.0, 0.0, 0.0)),
        c.lerp(fog.color, 0.25),
    );
}

#[test]
fn fog_applies_to_primary_rays_in_a_scene() {
    let mut s = scene(
        vec![floor()],
        vec![Light::point(Vec3::new(0.0, 20.0, 0.0), Color::ONE)],
    );
    s.fog = Some(Fog {
        color: Color::ZERO,
        end: 20.0,
        vignette: 1.0,
    });
    // Primary ray from 10 above: half way to the fog's end.
    assert_close(trace(&s, &down_at(0.0, 0.0)), Color::splat(1.2 * 0.5));
    // A miss is beyond the fog.
    assert_eq!(trace(&s, &Ray::new(Vec3::Y, Vec3::Y)), Color::ZERO);
}

#[test]
fn mirror_adds_the_reflected_colour() {
    let mirror = Object::new(
        Plane::new(
            Vec3::new(-50.0, 0.0, 50.0),
            Vec3::new(50.0, 0.0, 50.0),
            Vec3::new(50.0, 0.0, -50.0),
            Vec3::new(-50.0, 0.0, -50.0),
        ),
        Material {
            color: Color::ZERO,
            reflectivity: 0.5,
            specular: 0.0,
            ..Material::default()
        },
    );
    let mut s = scene(vec![mirror], vec![]);
    s.background = Color::new(0.0, 0.0, 1.0);
    let c = trace(&s, &down_at(0.0, 0.0));
    assert_close(c, Color::new(0.0, 0.0, 0.5));
}

#[test]
fn index_one_refractor_is_invisible_and_glass_sphere_passes_the_axis_ray_straight() {
    for index in [1.0, 1.5] {
        let lens = Object::new(
            Sphere::new(Vec3::new(0.0, 0.0, -10.0), 2.0),
            Material {
                color: Color::ONE,
                ambient: 0.0,
                diffuse: 0.0,
                specular: 0.0,
                refractivity: 1.0,
                refractive_index: index,
                ..Material::default()
            },
        );
        // Behind the lens, a red backdrop only where the axis ray lands.
        let target = Object::new(
            Sphere::new(Vec3::new(0.0, 0.0, -30.0), 0.01),
            Material {
                ambient: 1.0,
                diffuse: 0.0,
                specular: 0.0,
                ..Material::colored(Color::new(1.0, 0.0, 0.0))
            },
        );
        let s = scene(vec![lens, target], vec![]);
        let c = trace(&s, &Ray::new(Vec3::ZERO, -Vec3::Z));
        assert_close(c, Color::new(1.0, 0.0, 0.0));
    }
}
