//! The scene-time plan answers exactly as the reference visibility (`Linear`, object by object)
//! does: same nearest hit, same shadow filter, with and without the bounding-volume hierarchy,
//! and with the candidates of the screen tiles and the light buffers.

mod common;

use std::path::Path;
use whitted::accel::screen::ScreenTiles;
use whitted::accel::Plan;
use whitted::light::{Light, LightSample};
use whitted::math::{Ray, Real, Vec3};
use whitted::scene::{default_scene, load_file, Hit, Scene};
use whitted::stats::RayCounts;
use whitted::visibility::{Candidates, Linear, ShadowRay, Visibility};

/// The shadow ray from `hit` towards light `l` of `scene`, and the light's sample there.
fn shadow_query(scene: &Scene, hit: &Hit<'_>, l: usize) -> (Ray, LightSample) {
    let light = &scene.lights[l];
    let offset = light.position() - hit.point;
    let (distance, dir) = (offset.length(), offset.normalize());
    let sample = LightSample {
        color: light.color(),
        to_light: dir,
        distance,
        from_light: -offset,
    };
    (hit.spawn_ray(dir), sample)
}

fn shadow_ray<'a>(
    light: usize,
    receiver: &'a Hit<'a>,
    ray: Ray,
    sample: &'a LightSample,
) -> ShadowRay<'a> {
    ShadowRay {
        light,
        ray,
        sample,
        receiver,
    }
}

fn rays(scene: &Scene, count: usize) -> Vec<Ray> {
    // A fixed spread of directions from the eye and from points in the scene.
    let eye = scene.camera.eye;
    (0..count)
        .map(|i| {
            let a = i as Real * 0.618_033_988_75;
            let b = i as Real * 0.414_213_562_37;
            let dir = Vec3::new(
                (a * 7.0).sin(),
                (b * 5.0).cos() - 0.3,
                -1.0 - (a * 3.0).cos().abs(),
            );
            let origin = if i % 3 == 0 {
                eye + Vec3::new(
                    (b * 11.0).sin() * 20.0,
                    (a * 13.0).cos() * 10.0,
                    -60.0 * (b * 2.0).sin().abs(),
                )
            } else {
                eye
            };
            Ray::new(origin, dir)
        })
        .collect()
}

fn check(scene: &Scene, expect_bvh_gain: bool) {
    let plan = Plan::new(scene);
    let mut counts = RayCounts::default();
    let n = 20_000;
    for ray in rays(scene, n) {
        let reference = Linear.nearest_hit(scene, &ray, &mut RayCounts::default());
        let planned = plan.nearest_hit(scene, &ray, &mut counts);
        match (reference, planned) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                assert!(
                    (a.t - b.t).abs() <= 1e-12 * a.t.max(1.0),
                    "t {} vs {}",
                    a.t,
                    b.t
                );
                assert!(std::ptr::eq(a.object, b.object), "different objects hit");
                // And the shadow queries towards the lights agree too.
                for l in 0..scene.lights.len() {
                    let (shadow, sample) = shadow_query(scene, &a, l);
                    let mut ignored = RayCounts::default();
                    let f_ref = Linear.transmittance(
                        scene,
                        &shadow_ray(l, &a, shadow, &sample),
                        &mut ignored,
                    );
                    let f_plan =
                        plan.transmittance(scene, &shadow_ray(l, &b, shadow, &sample), &mut counts);
                    assert_eq!(f_ref, f_plan);
                }
            }
            (a, b) => panic!(
                "reference {:?} vs planned {:?}",
                a.map(|h| h.t),
                b.map(|h| h.t)
            ),
        }
    }
    let queries = n * (1 + scene.lights.len());
    let per_ray = counts.intersection_tests as f64 / queries as f64;
    println!(
        "{} objects: {per_ray:.2} intersection tests per query",
        scene.objects.len()
    );
    if expect_bvh_gain {
        assert!(
            per_ray < scene.objects.len() as f64 / 10.0,
            "the hierarchy culls little"
        );
    }
}

#[test]
fn linear_plan_matches_the_reference_on_the_default_scene() {
    check(&default_scene(), false);
}

#[test]
fn hierarchy_matches_the_reference_on_many_spheres() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/many-spheres.ron");
    check(&load_file(&path).unwrap(), true);
}

/// Small spheres on a lattice in a box in front of the camera, each jittered, with two lights
/// far off: a crowd in which every light-buffer cell would list many spheres.
fn sphere_crowd(count: usize) -> Scene {
    use whitted::material::Material;
    use whitted::scene::Object;
    use whitted::shape::Sphere;
    let mut scene = default_scene();
    scene.objects.clear();
    scene.fog = None;
    scene.lights = vec![
        Light::point(Vec3::new(-30.0, 40.0, -20.0), Vec3::splat(0.7)),
        Light::point(Vec3::new(40.0, 30.0, -60.0), Vec3::splat(0.5)),
    ];
    scene.camera.eye = Vec3::ZERO;
    scene.camera.look_at = Vec3::new(0.0, 0.0, -40.0);
    let side = (count as Real).cbrt().ceil() as usize;
    for k in 0..count {
        let (i, j, l) = (k % side, (k / side) % side, k / (side * side));
        let wobble = (k as Real * 0.618_033_988_75).fract() - 0.5;
        let cell = 60.0 / side as Real;
        let centre = Vec3::new(
            -30.0 + (i as Real + 0.5) * cell,
            -30.0 + (j as Real + 0.5 + 0.3 * wobble) * cell,
            -100.0 - (l as Real + 0.5) * cell,
        );
        scene.objects.push(Object::new(
            Sphere::new(centre, cell * (0.2 + 0.1 * wobble)),
            Material::default(),
        ));
    }
    scene
}

#[test]
fn crowded_light_buffers_are_left_out_and_their_shadows_still_match() {
    let crowd = sphere_crowd(8_000);
    let plan = Plan::new(&crowd);
    for l in 0..crowd.lights.len() {
        assert!(plan.light_buffer(l).is_none(), "light {l} got a buffer");
    }
    check(&crowd, true);
    // Scenes of a few objects, and the shipped examples, keep theirs.
    for (name, scene) in common::example_scenes() {
        let plan = Plan::new(&scene);
        for l in 0..scene.lights.len() {
            assert!(
                plan.light_buffer(l).is_some(),
                "{name}: light {l} lost its buffer"
            );
        }
    }
}

#[test]
fn lights_past_the_buffer_budget_get_none_and_their_shadows_still_match() {
    use whitted::accel::LIGHT_BUFFER_BUDGET;
    let mut scene = default_scene();
    let first_extra = scene.lights.len();
    // A crowd of dim lights over the scene, enough to spend the budget several times over.
    for k in 0..4_000 {
        let (a, b) = (k as Real * 0.618_033_988_75, k as Real * 0.414_213_562_37);
        let at = Vec3::new(
            60.0 * (a.fract() - 0.5),
            20.0 + 30.0 * b.fract(),
            -90.0 * (a * 3.0).fract(),
        );
        scene
            .lights
            .push(Light::point(at, whitted::math::Color::splat(1e-3)));
    }
    let plan = Plan::new(&scene);
    // A prefix of the lights has buffers, within the budget and one buffer over it at most.
    let buffered = (0..scene.lights.len())
        .take_while(|&l| plan.light_buffer(l).is_some())
        .count();
    assert!(
        buffered > first_extra && buffered < scene.lights.len(),
        "{buffered}"
    );
    assert!((buffered..scene.lights.len()).all(|l| plan.light_buffer(l).is_none()));
    assert!(!plan.every_light_buffered());
    let last = plan.light_buffer(buffered - 1).unwrap().bytes();
    let spent = plan.light_buffer_bytes();
    assert!(spent < LIGHT_BUFFER_BUDGET + last, "{spent} bytes");
    assert!(spent >= LIGHT_BUFFER_BUDGET, "stopped early: {spent} bytes");
    println!(
        "{buffered} of {} lights buffered in {:.1} MiB",
        scene.lights.len(),
        spent as f64 / (1 << 20) as f64
    );
    // The lights on either side of the cut, and the last, give the reference's shadows.
    let lights = [buffered - 1, buffered, buffered + 1, scene.lights.len() - 1];
    let mut checked = 0;
    for ray in rays(&scene, 400) {
        let Some(hit) = Linear.nearest_hit(&scene, &ray, &mut RayCounts::default()) else {
            continue;
        };
        for l in lights {
            let (shadow, sample) = shadow_query(&scene, &hit, l);
            let query = shadow_ray(l, &hit, shadow, &sample);
            let mut ignored = RayCounts::default();
            assert_eq!(
                Linear.transmittance(&scene, &query, &mut ignored),
                plan.transmittance(&scene, &query, &mut ignored),
                "light {l}"
            );
            checked += 1;
        }
    }
    assert!(checked > 400, "{checked} shadow queries");
    // The examples' buffers take a small part of the budget.
    for (name, scene) in common::example_scenes() {
        let bytes = Plan::new(&scene).light_buffer_bytes();
        println!(
            "{name}: light buffers {:.2} MiB",
            bytes as f64 / (1 << 20) as f64
        );
        assert!(bytes < LIGHT_BUFFER_BUDGET / 8, "{name}: {bytes} bytes");
    }
}

/// Scenes for the candidate grids: every example file, and the default scene seen from inside
/// the glass, from among the objects (some behind the eye), and lit from inside a sphere and
/// from right beside the floor.
fn grid_scenes() -> Vec<(String, Scene)> {
    let mut scenes = common::example_scenes();
    let mut inside = default_scene();
    inside.camera.eye = Vec3::new(8.0, -9.0, -85.0);
    inside.camera.look_at = Vec3::new(0.0, -5.0, -200.0);
    scenes.push(("eye inside the glass".into(), inside));
    let mut among = default_scene();
    among.camera.eye = Vec3::new(2.0, -4.0, -110.0);
    among.camera.look_at = Vec3::new(-30.0, -10.0, -60.0);
    among.camera.fov_y_deg = 120.0;
    scenes.push(("eye among the objects".into(), among));
    let mut lit = default_scene();
    lit.lights
        .push(Light::point(Vec3::new(16.0, -10.0, -105.0), Vec3::ONE));
    lit.lights
        .push(Light::point(Vec3::new(0.0, -15.0 + 1e-7, -60.0), Vec3::ONE));
    lit.lights.push(Light::spot(
        Vec3::new(-6.0, 2.0, -117.5),
        Vec3::Z,
        60.0,
        Vec3::ONE,
    ));
    scenes.push(("lights inside and beside objects".into(), lit));
    scenes
}

#[test]
fn screen_tiles_hold_every_object_a_primary_ray_hits() {
    // Two sizes: at 160×120 the far edge of glass.ron's floor lies on the view's centre row to
    // within rounding, where its outline was once cut at a depth of 10⁻¹⁵ and lost.
    let sized = [(97, 61), (160, 120)]
        .into_iter()
        .flat_map(|size| grid_scenes().into_iter().map(move |s| (s, size)));
    for ((name, scene), (width, height)) in sized {
        let plan = Plan::new(&scene);
        let mut counts = RayCounts::default();
        let projection = scene.camera.projection(width, height);
        let tiles = ScreenTiles::new(&scene.objects, &projection, (width, height));
        let mut hits = Vec::new();
        // A fine grid of sample positions, tile borders and the image's far edges included.
        let steps = 4;
        for j in 0..=height * steps {
            for i in 0..=width * steps {
                let (x, y) = (i as Real / steps as Real, j as Real / steps as Real);
                let (ray, candidates) = (projection.ray(x, y), tiles.candidates_at(x, y));
                let reference = Linear
                    .nearest_hit(&scene, &ray, &mut counts)
                    .map(|h| (h.t, h.index));
                hits.clear();
                let candidates = Candidates::Among(candidates);
                plan.nearest_hits(&scene, &[ray], candidates, &mut counts, &mut hits);
                let planned = hits[0].map(|h| (h.t, h.index));
                assert_eq!(reference, planned, "{name}: sample ({x}, {y})");
            }
        }
        println!(
            "{name} at {width}x{height}: {:.2} candidates per tile, {} objects",
            tiles.mean_candidates(),
            scene.objects.len()
        );
    }
}

#[test]
fn light_buffers_hold_every_occluder() {
    let mut shadowed = 0;
    for (name, scene) in grid_scenes() {
        let plan = Plan::new(&scene);
        let mut counts = RayCounts::default();
        let mut tested = 0;
        for ray in rays(&scene, 6_000) {
            let Some(hit) = Linear.nearest_hit(&scene, &ray, &mut counts) else {
                continue;
            };
            for l in 0..scene.lights.len() {
                let (shadow, sample) = shadow_query(&scene, &hit, l);
                let query = shadow_ray(l, &hit, shadow, &sample);
                let reference = Linear.transmittance(&scene, &query, &mut counts);
                let planned = plan.transmittance(&scene, &query, &mut counts);
                assert_eq!(
                    reference, planned,
                    "{name}: light {l}, hit at {}",
                    hit.point
                );
                tested += 1;
                shadowed += usize::from(reference != Vec3::ONE);
            }
        }
        assert!(tested > 200, "{name}: only {tested} shadow rays");
        let mean: Real = (0..scene.lights.len())
            .map(|l| {
                plan.light_buffer(l)
                    .map_or(Real::NAN, |b| b.mean_candidates())
            })
            .sum::<Real>()
            / scene.lights.len().max(1) as Real;
        println!(
            "{name}: {tested} shadow rays, {:.2} candidates per light-buffer cell",
            mean
        );
    }
    // The comparison means something only if many of the rays are blocked or tinted.
    assert!(shadowed > 5_000, "only {shadowed} shadow rays were blocked");
    println!("{shadowed} shadow rays blocked or tinted");
}

/// `Plan::shadows_only_others` claims that a flagged object never shadows a point of itself
/// that the eye sees. Check the claim where it is used: for every example scene, from the eye,
/// the shadow ray of each lit visible point of a flagged object never meets that object.
#[test]
fn objects_that_shadow_only_others_never_shadow_what_the_eye_sees_of_them() {
    let mut flagged = 0;
    let mut checked = 0;
    for (name, scene) in common::example_scenes() {
        let plan = Plan::new(&scene);
        let only_others = plan.shadows_only_others(&scene, scene.camera.eye);
        flagged += only_others.iter().filter(|&&f| f).count();
        for ray in rays(&scene, 4000)
            .iter()
            .filter(|r| r.origin == scene.camera.eye)
        {
            let Some(hit) = Linear.nearest_hit(&scene, ray, &mut RayCounts::default()) else {
                continue;
            };
            if !only_others[hit.index] {
                continue;
            }
            // The side the eye sees is the side that is lit.
            let n = hit.normal_facing(ray.dir);
            for light in &scene.lights {
                let Some(sample) = light.sample_facing(hit.point, Some(n)) else {
                    continue;
                };
                if n.dot(sample.to_light) <= 0.0 {
                    continue;
                }
                let shadow = Ray::new(hit.spawn_origin(n), sample.to_light);
                checked += 1;
                assert!(
                    hit.object
                        .shape
                        .intersect(&shadow, 0.0..sample.distance)
                        .is_none(),
                    "{name}: object {} shadows itself at {:?}",
                    hit.index,
                    hit.point
                );
            }
        }
    }
    assert!(
        flagged > 0 && checked > 1000,
        "{flagged} flagged, {checked} checked"
    );
}

#[test]
fn an_eye_inside_a_solid_or_an_open_cone_keeps_their_own_outlines() {
    use whitted::material::Material;
    use whitted::scene::Object;
    use whitted::shape::{Cone, Plane, Sphere};
    let scene = Scene {
        objects: vec![
            Object::new(
                Sphere::new(Vec3::new(0.0, 0.0, -20.0), 5.0),
                Material::default(),
            ),
            Object::new(Sphere::new(Vec3::ZERO, 50.0), Material::default()),
            Object::new(
                Cone::new(Vec3::new(5.0, -5.0, -30.0), 2.0, 4.0),
                Material::default(),
            ),
            Object::new(
                Plane::new(
                    Vec3::new(-1.0, -9.0, -1.0),
                    Vec3::new(1.0, -9.0, -1.0),
                    Vec3::new(1.0, -9.0, -3.0),
                    Vec3::new(-1.0, -9.0, -3.0),
                ),
                Material::default(),
            ),
        ],
        ..Scene::default()
    };
    let plan = Plan::new(&scene);
    // Outside the small sphere, inside the big one; the cone is open; a sheet never shadows
    // itself.
    assert_eq!(
        plan.shadows_only_others(&scene, Vec3::ZERO),
        vec![true, false, false, true]
    );
}

/// Rays through solids with things inside them, cutting into them or touching them: the plan,
/// which tests a solid alone where nothing reaches into it, traces the same colours as the
/// reference, which always searches every object.
#[test]
fn rays_inside_solids_see_what_the_reference_sees() {
    use whitted::material::Material;
    use whitted::math::Color;
    use whitted::scene::Object;
    use whitted::shape::Sphere;
    use whitted::trace::Tracer;
    let glass = Material {
        color: Color::ONE,
        ambient: 0.0,
        diffuse: 0.0,
        specular: 0.5,
        reflectivity: 0.1,
        refractivity: 0.9,
        refractive_index: 1.5,
        ..Material::default()
    };
    let mut around_the_ball = default_scene();
    around_the_ball.objects.push(Object::new(
        Sphere::new(Vec3::new(-17.0, -11.0, -95.0), 6.0),
        glass.clone(),
    ));
    let mut into_the_glass = default_scene();
    into_the_glass.objects.push(Object::new(
        Sphere::new(Vec3::new(10.5, -8.0, -84.0), 2.5),
        Material {
            refractive_index: 1.0,
            ..glass
        },
    ));
    let glass_ron =
        load_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/glass.ron")).unwrap();
    for (name, scene) in [
        ("default", default_scene()),
        ("glass around the ball", around_the_ball),
        ("index 1 into the glass", into_the_glass),
        ("glass.ron", glass_ron),
    ] {
        let plan = Plan::new(&scene);
        let mut fast = Tracer::new(&scene, &plan);
        let mut reference = Tracer::new(&scene, &Linear);
        for ray in rays(&scene, 5_000) {
            let (a, b) = (reference.trace(&ray), fast.trace(&ray));
            assert!(
                (a - b).abs().max_element() <= 1e-9,
                "{name}: {ray:?} gives {b} against the reference's {a}"
            );
        }
        assert!(
            fast.counts.refracted > 0,
            "{name}: no ray went through a solid"
        );
    }
}
