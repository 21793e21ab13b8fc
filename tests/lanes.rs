//! The first bounce in f32 lanes ([`whitted::lanes`], `--lanes`) against the f64 path: every
//! example scene whose objects all have a lane form renders within the golden tolerance of
//! its f64 image (PSNR ≥ 50 dB, no channel off by more than 8/255), the lanes really trace
//! it, and the image is the same on 1 and 2 threads, on the AVX2 and the portable build, and
//! whether the samples come uniformly or adaptively. Scenes with a shape the lanes lack render
//! exactly as with the lanes off.

use std::path::Path;
use whitted::metrics::compare;
use whitted::render::{Image, Lanes, RenderSettings, RenderStats, Renderer};
use whitted::scene::{load_file, Scene};

const SIZE: (u32, u32) = (200, 150);

fn scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes")
        .join(name);
    load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn render(scene: &Scene, lanes: Lanes, threads: usize, adaptive: bool) -> (Image, RenderStats) {
    let settings = RenderSettings {
        width: SIZE.0,
        height: SIZE.1,
        n: 2,
        threads,
        lanes,
        ..RenderSettings::default()
    };
    let mut renderer = Renderer::new(scene, settings).unwrap();
    if adaptive {
        renderer = renderer.adaptive(0.02);
    }
    renderer.render(|_| {}).unwrap()
}

/// The lanes' image of `name` against the f64 one: (PSNR, worst channel in 8-bit steps, the
/// share of samples the lanes gave).
fn against_f64(name: &str) -> (f64, u32, f64) {
    let scene = scene(name);
    let (lanes, stats) = render(&scene, Lanes::Auto, 2, false);
    let (f64_image, off) = render(&scene, Lanes::Off, 2, false);
    assert_eq!(
        off.rays.lane_samples, 0,
        "{name}: --lanes off used the lanes"
    );
    let e = compare(&lanes, &f64_image).unwrap();
    let worst = (e.max_err * 255.0).round() as u32;
    let share = stats.rays.lane_samples as f64 / stats.rays.primary as f64;
    eprintln!(
        "{name}: {:.1} dB, worst {worst}/255, {:.1}% of samples from the lanes",
        e.psnr_db,
        100.0 * share
    );
    (e.psnr_db, worst, share)
}

#[test]
fn scenes_the_lanes_trace_stay_within_the_golden_tolerance_of_f64() {
    for name in [
        "default.ron",
        "glass.ron",
        "spotlight.ron",
        "thin.ron",
        "minimal.ron",
    ] {
        let (psnr, worst, share) = against_f64(name);
        assert!(psnr >= 50.0, "{name}: PSNR {psnr:.1} dB");
        assert!(worst <= 8, "{name}: a channel off by {worst}/255");
        // Nearly every sample: what the lanes leave to f64 is near outlines and edges.
        assert!(
            share > 0.9,
            "{name}: only {:.1}% from the lanes",
            100.0 * share
        );
    }
}

#[test]
fn scenes_with_shapes_the_lanes_lack_render_as_with_the_lanes_off() {
    // A mesh; image textures; the Julia set with the report's parameters changed.
    for name in ["mesh.ron", "textured.ron", "julia.ron"] {
        let scene = scene(name);
        let (auto, stats) = render(&scene, Lanes::Auto, 2, false);
        let (off, _) = render(&scene, Lanes::Off, 2, false);
        assert_eq!(stats.rays.lane_samples, 0, "{name}");
        assert!(
            auto.pixels == off.pixels,
            "{name}: differs from --lanes off"
        );
    }
}

#[test]
fn the_lanes_give_one_image_on_any_thread_count_cpu_path_and_sampler() {
    let scene = scene("default.ron");
    if !whitted::lanes::has_avx2() {
        eprintln!("SKIPPED in part: this CPU has no AVX2, so both builds are the portable one");
    }
    for adaptive in [false, true] {
        let (two, stats) = render(&scene, Lanes::Auto, 2, adaptive);
        assert!(stats.rays.lane_samples > 0, "adaptive {adaptive}");
        let (one, _) = render(&scene, Lanes::Auto, 1, adaptive);
        let (portable, _) = render(&scene, Lanes::Portable, 2, adaptive);
        assert!(
            one.pixels == two.pixels,
            "adaptive {adaptive}: 1 and 2 threads differ"
        );
        assert!(
            portable.pixels == two.pixels,
            "adaptive {adaptive}: the portable build differs from the AVX2 one"
        );
    }
}
