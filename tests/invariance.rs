//! Invariance: every example scene, moved, scaled or turned as a whole (camera, lights and fog
//! with it, through `Scene::transformed`), renders the picture it renders at home. These are
//! the bounds docs/accuracy.md quotes; `cargo test --test invariance -- --nocapture` prints
//! the figures.

use std::path::Path;
use whitted::math::{Real, Similarity, Vec3};
use whitted::metrics::compare;
use whitted::render::{render_image, RenderSettings};
use whitted::scene::{load_file, Scene};

const SCENES: [&str; 7] = [
    "default",
    "glass",
    "spotlight",
    "thin",
    "julia",
    "minimal",
    "textured",
];

fn scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenes/{name}.ron"));
    let mut scene = load_file(&path).unwrap_or_else(|e| panic!("{e}"));
    // The camera nudged by an irrational fraction of a unit, as the stress suite does, so that
    // no sample ray runs exactly along a checker line in either image (there the last bit of a
    // coordinate picks the square); the moved scenes move the nudged camera.
    let nudge = Vec3::new(2.0 as Real, 3.0, 5.0).map(Real::sqrt) * 1e-3;
    scene.camera.eye += nudge;
    scene.camera.look_at += nudge;
    scene
}

fn settings() -> RenderSettings {
    RenderSettings {
        width: 160,
        height: 160,
        n: 2,
        threads: 0,
        ..RenderSettings::default()
    }
}

/// [`settings`] with textures filtered: footprints scale, move and turn with the scene.
fn filtered() -> RenderSettings {
    RenderSettings {
        texture_filter: whitted::texture::TextureFilter::Box,
        ..settings()
    }
}

/// A direction along no axis and in no coordinate plane.
fn slant() -> Vec3 {
    Vec3::new(0.62, -0.37, 0.69).normalize()
}

/// The moves of the suite, each with the PSNR it must keep.
fn moves() -> Vec<(String, Similarity, f64)> {
    let mut moves = Vec::new();
    for (distance, bound) in [(1e3, 50.0), (1e5, 50.0), (1e6, 40.0)] {
        moves.push((
            format!("translated {distance:e}"),
            Similarity::translation(distance * slant()),
            bound,
        ));
    }
    for factor in [1e-8, 1e-6, 1e-3, 1e3, 1e6] {
        moves.push((
            format!("scaled {factor:e}"),
            Similarity::scaling(factor),
            50.0,
        ));
    }
    moves.push((
        "rotated 37° about a tilted axis".to_owned(),
        Similarity::rotation(Vec3::new(0.3, 1.0, -0.2), (37.0 as Real).to_radians()),
        45.0,
    ));
    // Small and far from the origin: coordinates 10⁸ times the scene's lengths, where the spawn
    // offset, relative to the coordinates, is largest against the scene (docs/accuracy.md).
    // The bound of the farthest translation.
    moves.push((
        "scaled 1e-3, translated 1e5".to_owned(),
        Similarity::translation(1e5 * slant()).after(&Similarity::scaling(1e-3)),
        40.0,
    ));
    moves
}

/// A scale alone is a change of units: beyond the PSNR bound, at most this share of pixels may
/// differ at all (an absolute floor on the spawn offset made 0.21% of the default scene's
/// pixels differ at 1e-6, and 0.29% of glass.ron's).
const SCALED_PIXELS_DIFFERING: f64 = 5e-4;

#[test]
fn every_example_scene_renders_the_same_moved_scaled_and_turned() {
    let mut failures = Vec::new();
    let cases = SCENES
        .iter()
        .map(|&name| (name, settings(), ""))
        .chain(["default", "textured"].map(|name| (name, filtered(), " filtered")));
    for (name, settings, how) in cases {
        let home = scene(name);
        let reference = render_image(&home, settings).unwrap();
        for (label, by, bound) in moves() {
            let label = format!("{label}{how}");
            let image = render_image(&home.transformed(&by), settings).unwrap();
            let e = compare(&image, &reference).unwrap();
            println!(
                "{name:>9}, {label:<32} PSNR {:>6.1} dB, max channel difference {:>3.0}/255, {:.2}% of pixels differ (bound {bound} dB)",
                e.psnr_db,
                e.max_err * 255.0,
                100.0 * e.frac_differing
            );
            if e.psnr_db < bound {
                failures.push(format!("{name} {label}: {:.1} dB < {bound} dB", e.psnr_db));
            }
            if label.starts_with("scaled")
                && !label.contains("translated")
                && e.frac_differing > SCALED_PIXELS_DIFFERING
            {
                failures.push(format!(
                    "{name} {label}: {:.3}% of pixels differ",
                    100.0 * e.frac_differing
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Glass that hides nothing: an index-1 solid that neither reflects nor absorbs must leave the
/// picture as it is, wherever it is put: sunk into the floor, around an opaque ball, cutting
/// into the glass sphere, around the transparent sphere. What is inside it is seen and lit, and
/// casts its shadow through it.
#[test]
fn an_index_1_solid_is_invisible_wherever_it_is_placed() {
    use whitted::material::Material;
    use whitted::math::Color;
    use whitted::scene::Object;
    use whitted::shape::{Cuboid, Shape, Sphere};
    let clear = |refractivity: Real, transparency: Real| Material {
        color: Color::ONE,
        ambient: 0.0,
        diffuse: 0.0,
        specular: 0.0,
        refractivity,
        transparency,
        refractive_index: 1.0,
        ..Material::default()
    };
    let placements: [(&str, Box<dyn Shape>, Material); 5] = [
        (
            "a sphere sunk halfway into the floor",
            Box::new(Sphere::new(Vec3::new(-13.0, -15.0, -70.0), 3.0)),
            clear(1.0, 0.0),
        ),
        (
            "a sphere around the opaque ball, cutting into the floor",
            Box::new(Sphere::new(Vec3::new(-17.0, -11.0, -95.0), 6.0)),
            clear(1.0, 0.0),
        ),
        (
            "a sphere cutting into the glass sphere",
            Box::new(Sphere::new(Vec3::new(10.5, -8.0, -84.0), 2.5)),
            clear(1.0, 0.0),
        ),
        (
            "a box around the transparent sphere (transparency, not refraction)",
            Box::new(Cuboid::from_corners(
                Vec3::new(10.0, -16.0, -111.0),
                Vec3::new(22.0, -4.0, -99.0),
            )),
            clear(0.0, 1.0),
        ),
        (
            "a box around the cube and the ball, in front of the glass",
            Box::new(Cuboid::new(
                Vec3::new(-10.0, -11.0, -91.0),
                Vec3::new(9.0, 5.0, 6.0),
                0.4,
            )),
            clear(1.0, 0.0),
        ),
    ];
    let without = scene("default");
    let reference = render_image(&without, settings()).unwrap();
    let mut failures = Vec::new();
    for (label, shape, material) in placements {
        let mut with = scene("default");
        with.objects.push(Object::boxed(shape, material));
        let image = render_image(&with, settings()).unwrap();
        let e = compare(&image, &reference).unwrap();
        println!(
            "clear solid, {label:<66} PSNR {:>6.1} dB, max channel difference {:>3.0}/255, {:.2}% of pixels differ",
            e.psnr_db,
            e.max_err * 255.0,
            100.0 * e.frac_differing
        );
        if e.psnr_db < 50.0 || e.frac_over_4 > 1e-3 {
            failures.push(format!(
                "{label}: {:.1} dB, {:.2}% of pixels off by more than 4/255",
                e.psnr_db,
                100.0 * e.frac_over_4
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
