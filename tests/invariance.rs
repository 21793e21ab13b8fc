//! Invariance: every example scene, moved, scaled or turned as a whole (camera, lights and fog
//! with it, through `Scene::transformed`), renders the picture it renders at home. These are
//! the bounds docs/accuracy.md quotes; `cargo test --test invariance -- --nocapture` prints
//! the figures.

use std::path::Path;
use whitted::math::{Real, Similarity, Vec3};
use whitted::metrics::compare;
use whitted::render::{render_image, RenderSettings};
use whitted::scene::{load_file, Scene};

const SCENES: [&str; 6] = ["default", "glass", "spotlight", "thin", "julia", "minimal"];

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
        samples: 2,
        threads: 0,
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
    // Small and far from the origin: coordinates 10⁸ times the scene's lengths. The spawn
    // offset, 10⁻⁹ of the coordinates, is then 10⁻¹ of a unit of the original scene; this bound
    // is what that costs today (docs/accuracy.md), not a target.
    moves.push((
        "scaled 1e-3, translated 1e5".to_owned(),
        Similarity::translation(1e5 * slant()).after(&Similarity::scaling(1e-3)),
        30.0,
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
    for name in SCENES {
        let home = scene(name);
        let reference = render_image(&home, settings()).unwrap();
        for (label, by, bound) in moves() {
            let image = render_image(&home.transformed(&by), settings()).unwrap();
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
