//! Whole renders: the default scene against its golden image, a scene whose average is known
//! analytically, and determinism across thread counts.

mod common;

use whitted::material::Material;
use whitted::math::{Color, Real, Vec3};
use whitted::render::{render_image, RenderSettings};
use whitted::scene::{default_scene, Object, Scene};
use whitted::shape::Sphere;

fn settings(width: u32, height: u32, samples: u32, threads: usize) -> RenderSettings {
    RenderSettings {
        width,
        height,
        n: samples,
        threads,
        ..RenderSettings::default()
    }
}

/// The golden image of the default scene: 250×250, 2×2 samples. Tolerance: PSNR ≥ 50 dB and no
/// channel off by more than 8/255, which absorbs last-bit differences between compilers and
/// CPUs while catching any visible change.
#[test]
fn default_scene_matches_its_golden_image() {
    let image = render_image(&default_scene(), settings(250, 250, 2, 0)).unwrap();
    common::check_snapshot("default_250", &image, 50.0, 8);
}

/// The golden image of the texture scene (a checker floor to the horizon, a mirror ball, a
/// planet texture) with filtered textures: 240×180, 2×2 samples, the default scene's tolerance.
/// Filtering off, the same scene must differ from it where the floor aliases.
#[test]
fn filtered_textures_match_their_golden_image() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/textures.ron");
    let scene = whitted::scene::load_file(&path).unwrap();
    let filtered = RenderSettings {
        texture_filter: whitted::texture::TextureFilter::Box,
        ..settings(240, 180, 2, 0)
    };
    let image = render_image(&scene, filtered).unwrap();
    common::check_snapshot("textures_filtered_240", &image, 50.0, 8);
    let point = render_image(&scene, settings(240, 180, 2, 0)).unwrap();
    let e = whitted::metrics::compare(&image, &point).unwrap();
    assert!(e.frac_differing > 0.05, "{e:?}");
}

/// The camera inside a sphere of pure ambient colour (0.25, 0.5, 0.75): every sample sees
/// exactly that colour, 8-bit (64, 128, 191).
fn ambient_enclosure() -> Scene {
    Scene {
        objects: vec![Object::new(
            Sphere::new(Vec3::ZERO, 100.0),
            Material {
                ambient: 1.0,
                diffuse: 0.0,
                specular: 0.0,
                ..Material::colored(Color::new(0.25, 0.5, 0.75))
            },
        )],
        ..Scene::default()
    }
}

/// Inside a sphere whose material is pure ambient, every sample sees exactly that colour: the
/// image average is known without any rendering (pbrt's CheckSceneAverage idea).
#[test]
fn enclosing_ambient_sphere_renders_its_exact_colour_everywhere() {
    let scene = ambient_enclosure();
    let image = render_image(&scene, settings(64, 48, 3, 2)).unwrap();
    let expected = [64u8, 128, 191]; // round(255 · c)
    assert!(image.pixels.chunks_exact(3).all(|p| p == expected));
}

#[test]
fn one_and_two_threads_give_identical_bytes() {
    let scene = default_scene();
    let one = render_image(&scene, settings(160, 120, 2, 1)).unwrap();
    let two = render_image(&scene, settings(160, 120, 2, 2)).unwrap();
    assert!(one == two, "thread count changed the image");
    // And a second run is the same as the first.
    assert!(two == render_image(&scene, settings(160, 120, 2, 2)).unwrap());
}

/// Every sample pattern, uniform and adaptive: the same bytes on 1 and 3 threads and in
/// either order, and the random patterns differ from the grid and between seeds.
#[test]
fn every_pattern_is_the_same_on_any_thread_count() {
    use whitted::render::{Order, Renderer};
    use whitted::sample::Pattern;
    let scene = default_scene();
    for pattern in Pattern::ALL {
        for adaptive in [None, Some(0.02)] {
            let render = |threads: usize, order: Order, seed: u32| {
                let settings = RenderSettings {
                    pattern,
                    ..settings(72, 54, 4, threads)
                };
                let mut r = Renderer::new(&scene, settings)
                    .unwrap()
                    .order(order)
                    .seed(seed);
                if let Some(t) = adaptive {
                    r = r.adaptive(t);
                }
                r.render(|_| {}).unwrap().0
            };
            let one = render(1, Order::Rows, 0);
            assert!(
                one == render(3, Order::Rows, 0),
                "{pattern:?} {adaptive:?}: thread count changed the image"
            );
            assert!(
                one == render(2, Order::Columns, 0),
                "{pattern:?} {adaptive:?}: order changed the image"
            );
            let reseeded = render(2, Order::Rows, 1);
            let random = matches!(pattern, Pattern::Jittered | Pattern::Sobol);
            assert_eq!(
                one != reseeded,
                random,
                "{pattern:?} {adaptive:?}: a new seed changes a random pattern only"
            );
        }
    }
}

#[test]
fn every_feature_leaves_its_mark_on_the_default_render() {
    // Not a golden test: checks the layout docs/scene-format.md gives, so that an edit that moves
    // something out of view fails here with a reason.
    let image = render_image(&default_scene(), settings(200, 200, 1, 0)).unwrap();
    let px = |x: u32, y: u32| {
        let i = (y * 200 + x) as usize * 3;
        [image.pixels[i], image.pixels[i + 1], image.pixels[i + 2]]
    };
    // Mirror sphere centre (−6, 2, −130) projects to about (95, 92): blue dominates.
    let [r, g, b] = px(95, 80);
    assert!(b > r && b > g, "mirror sphere is blue: {r} {g} {b}");
    // Red sphere (−17, −11, −95) → about (28, 131).
    let [r, g, b] = px(28, 131);
    assert!(r > 2 * g && r > 2 * b, "red sphere: {r} {g} {b}");
    // The vignette: against the same fog without it, the left edge of the back wall is darker
    // and the centre column is not.
    let mut plain = default_scene();
    if let Some(fog) = &mut plain.fog {
        fog.vignette = 1.0;
    }
    let plain = render_image(&plain, settings(200, 200, 1, 0)).unwrap();
    let plain_px = |x: u32, y: u32| {
        let i = (y * 200 + x) as usize * 3;
        [plain.pixels[i], plain.pixels[i + 1], plain.pixels[i + 2]]
    };
    let lum = |p: [u8; 3]| p.iter().map(|&c| c as u32).sum::<u32>();
    assert!(
        lum(px(2, 40)) + 30 < lum(plain_px(2, 40)),
        "vignette darkens the edges"
    );
    assert!(
        lum(px(100, 20)).abs_diff(lum(plain_px(100, 20))) <= 3,
        "but not the centre"
    );
}

fn adaptive_image(
    scene: &Scene,
    size: u32,
    finest: u32,
    threshold: Real,
    threads: usize,
) -> whitted::render::Image {
    whitted::render::Renderer::new(scene, settings(size, size, finest, threads))
        .unwrap()
        .adaptive(threshold)
        .render(|_| {})
        .unwrap()
        .0
}

#[test]
fn adaptive_sampling_is_deterministic_across_thread_counts() {
    let scene = default_scene();
    let one = adaptive_image(&scene, 90, 4, 0.05, 1);
    let two = adaptive_image(&scene, 90, 4, 0.05, 2);
    assert!(one == two, "thread count changed the adaptive image");
}

/// A lit white bar across a black image, 0.4 pixels high, between y = 40.55 and 40.95 of a
/// 100x100 image: it touches neither the pixel corners (y = 40, 41) nor the pixel centres
/// (y = 40.5), only the finest 4x4 lattice (y = 40.75).
fn thin_bar_scene() -> Scene {
    let text = "(
        lights: [Point(position: (0, 0, 0), color: (1, 1, 1))],
        objects: [(
            shape: Plane(corners: [(-5, 1.81, -40), (5, 1.81, -40), (5, 1.89, -40), (-5, 1.89, -40)]),
            material: (color: (1, 1, 1)),
        )],
    )";
    whitted::scene::parse(text, "thin bar").unwrap()
}

#[test]
fn adaptive_sampling_finds_a_feature_between_its_first_samples() {
    // Between the corners and the centres: only the outline test sends samples there.
    let scene = thin_bar_scene();
    let image = adaptive_image(&scene, 100, 4, 0.05, 0);
    let uniform = render_image(&scene, settings(100, 100, 4, 0)).unwrap();
    let row = |img: &whitted::render::Image, y: usize| -> Vec<u8> {
        (25..75).map(|x| img.pixels[(y * 100 + x) * 3]).collect()
    };
    // Pixels (25..75, 40) are crossed by the bar; uniform 4x4 sees half of each (rows at
    // 40.625 and 40.875), adaptive a quarter (the finest cells on both sides of y = 40.75).
    assert!(
        row(&uniform, 40).iter().all(|&v| v > 100),
        "{:?}",
        row(&uniform, 40)
    );
    assert!(
        row(&image, 40).iter().all(|&v| (40..=200).contains(&v)),
        "the bar is missing from the adaptive image: {:?}",
        row(&image, 40)
    );
    // And nothing appears where the bar is not.
    assert!(row(&image, 38)
        .iter()
        .chain(&row(&image, 42))
        .all(|&v| v == 0));
}

#[test]
fn adaptive_sampling_is_exact_on_a_flat_image_and_refines_where_needed() {
    // Flat: every sample agrees, so no pixel is refined and each is exactly the colour.
    let flat = ambient_enclosure();
    let (image, stats) = whitted::render::Renderer::new(&flat, settings(40, 40, 8, 0))
        .unwrap()
        .adaptive(0.01)
        .render(|_| {})
        .unwrap();
    assert!(image.pixels.chunks_exact(3).all(|p| p == [64, 128, 191]));
    // Corners only (41 x 41, the band rows shared); nothing refined.
    let base = 41 * 41 + 41 * 9; // 10 bands of 4 rows re-sample their bottom row
    assert!(
        stats.rays.primary <= base as u64,
        "{} primary rays",
        stats.rays.primary
    );

    // The default scene: closer to a 16x16 reference than 1 sample per pixel, for fewer
    // samples than 8x8.
    let scene = default_scene();
    let reference = render_image(&scene, settings(80, 80, 16, 0)).unwrap();
    let single = render_image(&scene, settings(80, 80, 1, 0)).unwrap();
    let (adaptive, stats) = whitted::render::Renderer::new(&scene, settings(80, 80, 8, 0))
        .unwrap()
        .adaptive(0.05)
        .render(|_| {})
        .unwrap();
    let e_single = whitted::metrics::compare(&single, &reference).unwrap();
    let e_adaptive = whitted::metrics::compare(&adaptive, &reference).unwrap();
    assert!(
        e_adaptive.rmse < 0.5 * e_single.rmse,
        "{e_adaptive:?} vs {e_single:?}"
    );
    assert!(
        stats.rays.primary < 64 * 80 * 80,
        "{} samples",
        stats.rays.primary
    );
}

/// The rays through the centres of pixel (`x`, `y`)'s `n`×`n` subpixels, in row order.
fn subpixel_rays(
    eye: &whitted::sample::Eye,
    (x, y): (u32, u32),
    n: u32,
) -> Vec<whitted::math::Ray> {
    (0..n * n)
        .map(|k| {
            let sx = x as Real + ((k % n) as Real + 0.5) / n as Real;
            let sy = y as Real + ((k / n) as Real + 0.5) / n as Real;
            eye.ray(sx, sy)
        })
        .collect()
}

/// Batched primary samples ([`Tracer::trace_primaries`]: hits first, then the surfaces of the
/// samples on one object together, the Julia orbits side by side) through the plan give exactly
/// the colours of tracing each sample alone through the reference visibility (`Linear`), for
/// pixels of 1×1 to 9×9 samples (more than one batch), on every example scene; samples also
/// bring the reference's first hit, hit point and texture cell, and its cell radius if asked.
#[test]
fn batched_primary_samples_equal_the_reference_one_by_one() {
    use whitted::accel::Plan;
    use whitted::sample::Eye;
    use whitted::stats::RayCounts;
    use whitted::trace::{Detail, Tracer};
    use whitted::visibility::{Candidates, Linear, Visibility};
    let (width, height) = (64, 48);
    for (name, scene) in common::example_scenes() {
        let eye = Eye::new(&scene, &scene.camera, (width, height));
        let plan = Plan::new(&scene);
        let mut batched = Tracer::new(&scene, &plan);
        let mut alone = Tracer::new(&scene, &Linear);
        for y in 0..height {
            for x in 0..width {
                let candidates = Candidates::Among(eye.tiles().pixel_candidates(x, y));
                // n×n samples, 1 to 81: one batch, or more than one for n = 9.
                let n = 1 + (x + 3 * y) % 9;
                let rays = subpixel_rays(&eye, (x, y), n);
                let mut sum = Color::ZERO;
                let mut plain = Vec::new();
                batched.trace_primaries(
                    rays.iter().copied(),
                    candidates,
                    None,
                    (Detail::Colour, None),
                    |s| {
                        sum += s.clamped().color;
                        plain.push(s);
                    },
                );
                let mut expected = Color::ZERO;
                for ray in &rays {
                    expected += alone.trace(ray).clamp(Color::ZERO, Color::ONE);
                }
                assert_eq!(sum, expected, "{name}: pixel ({x}, {y}), {n}x{n} samples");
                let mut judged = Vec::new();
                let detail = (Detail::Edges, None);
                batched.trace_primaries(rays.iter().copied(), candidates, None, detail, |s| {
                    judged.push(s)
                });
                for ((ray, got), colour_only) in rays.iter().zip(&judged).zip(&plain) {
                    let at = format!("{name}: pixel ({x}, {y})");
                    assert_eq!(got.color, alone.trace(ray), "{at}");
                    // Asking for what edges are judged by changes nothing else.
                    assert_eq!(got.color, colour_only.color, "{at}");
                    assert_eq!(got.first.object, colour_only.first.object, "{at}");
                    assert_eq!(got.first.cell, colour_only.first.cell, "{at}");
                    assert!(colour_only.cell_radius.is_nan(), "{at}");
                    let hit = Linear.nearest_hit(&scene, ray, &mut RayCounts::default());
                    assert_eq!(
                        got.first.object,
                        hit.map_or(0, |h| h.index as u32 + 1),
                        "{at}"
                    );
                    match hit {
                        Some(h) => {
                            let shape = &h.object.shape;
                            let cell = shape.surface(h.point, h.object.material.color).cell;
                            let radius = shape.cell_radius(h.point);
                            assert_eq!(got.point, h.point, "{at}");
                            assert_eq!(got.first.cell, cell, "{at}");
                            // The Julia plane's radius comes from the orbit of a batch of four
                            // or one: the same bits either way.
                            assert_eq!(got.cell_radius.to_bits(), radius.to_bits(), "{at}");
                        }
                        None => assert!(got.point.is_nan() && got.cell_radius.is_infinite()),
                    }
                }
            }
        }
        // Both traced every sample twice (plain and judged), casting the same rays.
        let (b, a) = (batched.counts, alone.counts);
        assert_eq!(b.primary, a.primary, "{name}: primaries");
        assert_eq!(b.shadow, a.shadow, "{name}: shadow rays");
    }
}

/// With textures filtered, batches through the plan give exactly the colours of each sample
/// traced alone (a batch of one) through the reference visibility: the footprints, and the
/// filtered lookups of several samples on one object at once, are those of one sample alone.
#[test]
fn filtered_batches_equal_the_reference_one_by_one() {
    use whitted::accel::Plan;
    use whitted::sample::Eye;
    use whitted::trace::{Detail, Spacing, Tracer};
    use whitted::visibility::{Candidates, Linear};
    let (width, height) = (48, 36);
    for (name, scene) in common::example_scenes() {
        let eye = Eye::new(&scene, &scene.camera, (width, height));
        let plan = Plan::new(&scene);
        let mut batched = Tracer::new(&scene, &plan);
        let mut alone = Tracer::new(&scene, &Linear);
        for y in 0..height {
            for x in 0..width {
                let candidates = Candidates::Among(eye.tiles().pixel_candidates(x, y));
                let n = 1 + (x + 2 * y) % 4;
                let spacing = Some(Spacing {
                    projection: eye.projection(),
                    pixels: 1.0 / n as Real,
                });
                let rays = subpixel_rays(&eye, (x, y), n);
                for detail in [Detail::Colour, Detail::Edges] {
                    let mut got = Vec::new();
                    let how = (detail, spacing);
                    batched.trace_primaries(rays.iter().copied(), candidates, None, how, |s| {
                        got.push(s)
                    });
                    for (ray, got) in rays.iter().zip(&got) {
                        let mut want = None;
                        alone.trace_primaries([*ray], Candidates::Any, None, how, |s| {
                            want = Some(s)
                        });
                        let want = want.expect("one sample");
                        let at = format!("{name}: pixel ({x}, {y}), {n}x{n}, {detail:?}");
                        assert_eq!(got.color, want.color, "{at}");
                        assert_eq!(got.first, want.first, "{at}");
                        // Filtered samples have no texture cells to refine along.
                        assert_eq!(got.first.cell, 0, "{at}");
                        if detail == Detail::Edges {
                            assert!(got.cell_radius.is_infinite(), "{at}");
                        }
                    }
                }
            }
        }
    }
}

/// Two checkered walls side by side across the view at z = −100, meeting at x = 0 (image
/// column 20 of 40): the left one's squares are far larger than a pixel there, the right one's
/// far smaller.
fn coarse_and_fine_checkers() -> Scene {
    use whitted::shape::{Checker, Plane};
    let wall = |x0: Real, x1: Real, size: Real| {
        let z = -100.0;
        let plane = Plane::new(
            Vec3::new(x0, -100.0, z),
            Vec3::new(x1, -100.0, z),
            Vec3::new(x1, 100.0, z),
            Vec3::new(x0, 100.0, z),
        )
        .with_checker(Checker {
            size,
            colors: [Color::ONE, Color::ZERO],
        });
        Object::new(plane, Material::default())
    };
    Scene {
        objects: vec![wall(-100.0, 0.0, 1e6), wall(0.0, 100.0, 1e-6)],
        ..Scene::default()
    }
}

#[test]
fn pattern_limited_pixels_are_those_with_detail_finer_than_the_pixel() {
    let scene = coarse_and_fine_checkers();
    let mask = whitted::render::Renderer::new(&scene, settings(40, 30, 4, 1))
        .unwrap()
        .pattern_limited_pixels();
    assert_eq!(mask.len(), 40 * 30);
    for y in 0..30 {
        for x in 0..40 {
            let flagged = mask[y * 40 + x];
            // Column 20's left corners lie on the seam, on either wall.
            match x {
                0..=19 => assert!(!flagged, "coarse squares flagged at ({x}, {y})"),
                21.. => assert!(flagged, "fine squares not flagged at ({x}, {y})"),
                _ => {}
            }
        }
    }
    let plain = whitted::render::Renderer::new(&ambient_enclosure(), settings(40, 30, 4, 1))
        .unwrap()
        .pattern_limited_pixels();
    assert!(plain.iter().all(|&m| !m), "a plain sphere has no pattern");
}

#[test]
fn sample_map_counts_every_primary_sample_where_it_was_spent() {
    let scene = thin_bar_scene();
    let renderer = whitted::render::Renderer::new(&scene, settings(100, 100, 4, 2))
        .unwrap()
        .adaptive(0.05);
    let (image, map, stats) = renderer.render_with_sample_map(|_| {}).unwrap();
    assert_eq!(
        image,
        renderer.render(|_| {}).unwrap().0,
        "the map changes nothing"
    );
    assert_eq!(
        (map.width, map.height, map.samples.len()),
        (100, 100, 10_000)
    );
    // Each pixel shows one for its corner share plus what its refinement traced; the corners
    // themselves are 101 a row, 5 rows a band of 4 (the band's last row is the next one's first).
    let corners = 101 * 5 * (100 / whitted::sample::adaptive::BAND as u64);
    let refined: u64 = map.samples.iter().map(|&n| u64::from(n) - 1).sum();
    assert_eq!(stats.rays.primary, corners + refined);
    let at = |x: usize, y: usize| map.samples[y * 100 + x];
    // The bar's row is refined down to the finest cells; far from it pixels are flat.
    assert!(
        (25..75).all(|x| at(x, 40) > 1),
        "{:?}",
        &map.samples[4000..4100]
    );
    assert!((25..75).all(|x| at(x, 20) == 1 && at(x, 60) == 1));
    // The grey picture ranks the pixels: white where the most samples went, and a pixel with
    // more samples is never darker than one with fewer.
    let grey = map.to_image();
    let mut by_samples: Vec<(u32, u8)> = (0..10_000)
        .map(|i| (map.samples[i], grey.pixels[i * 3]))
        .collect();
    by_samples.sort_unstable();
    assert!(by_samples.windows(2).all(|w| w[0].1 <= w[1].1));
    assert_eq!(by_samples.last().unwrap().1, 255);
    assert!(grey.pixels[(40 * 100 + 50) * 3] > grey.pixels[(20 * 100 + 50) * 3]);

    // Uniform N×N: N² everywhere.
    let uniform = whitted::render::Renderer::new(&scene, settings(30, 20, 3, 1)).unwrap();
    let (_, map, _) = uniform.render_with_sample_map(|_| {}).unwrap();
    assert!(map.samples.iter().all(|&n| n == 9));
}

/// `--order columns`: the same pixels as rows, uniform and adaptive, on a non-square image (so a
/// transposition would show), and the lines come as columns, each once.
#[test]
fn columns_give_the_same_pixels_as_rows() {
    use std::sync::atomic::AtomicBool;
    use std::sync::Mutex;
    use whitted::render::{Line, Order, Renderer};
    let scenes = [("default", default_scene()), ("thin bar", thin_bar_scene())];
    for (name, scene) in &scenes {
        for (samples, adaptive) in [
            (1, None),
            (2, None),
            (3, None),
            (4, Some(0.02)),
            (3, Some(0.05)),
        ] {
            let render = |order: Order| {
                let mut r = Renderer::new(scene, settings(61, 43, samples, 2))
                    .unwrap()
                    .order(order);
                if let Some(t) = adaptive {
                    r = r.adaptive(t);
                }
                let (image, map, _) = r.render_with_sample_map(|_| {}).unwrap();
                (image, map)
            };
            let rows = render(Order::Rows);
            let columns = render(Order::Columns);
            assert!(
                rows.0 == columns.0,
                "{name}, {samples}x{samples} {adaptive:?}: pixels differ"
            );
            assert_eq!(
                rows.1, columns.1,
                "{name}, {samples}x{samples} {adaptive:?}: sample maps differ"
            );
        }
    }
    let scene = default_scene();
    let renderer = Renderer::new(&scene, settings(30, 20, 2, 2))
        .unwrap()
        .order(Order::Columns);
    assert_eq!(renderer.lines(), 30);
    let lines = Mutex::new(Vec::new());
    renderer
        .render_streaming(&AtomicBool::new(false), |line, bytes| {
            assert_eq!(bytes.len(), 20 * 3, "a column is the image's height");
            lines.lock().unwrap().push(line);
        })
        .unwrap();
    let mut lines = lines.into_inner().unwrap();
    lines.sort_by_key(|l| l.index());
    assert_eq!(lines, (0..30).map(Line::Column).collect::<Vec<_>>());
}

/// The report's figures in `assets/report/` (`cargo run --release --example report-figures`)
/// are what the built-in scene renders now, within the golden image's tolerance: Figure 1 at
/// 1000×1000, 2×2; Figure 2 its band of rows; Figure 3 the 200×200 panels at 1×1, 2×2, 8×8.
#[test]
fn the_report_figures_are_the_built_in_scene_as_rendered_now() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/report");
    let close = |name: &str, actual: &whitted::image::Image, expected: &whitted::image::Image| {
        let e =
            whitted::metrics::compare(actual, expected).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            e.psnr_db >= 50.0 && (e.max_err * 255.0).round() <= 8.0,
            "{name} differs from a fresh render: {e:?}; rerun the report-figures example"
        );
    };
    let scene = default_scene();
    let figure_1 = common::read_png(&dir.join("figure1.png"));
    close(
        "figure1.png",
        &render_image(&scene, settings(1000, 1000, 2, 0)).unwrap(),
        &figure_1,
    );
    let figure_2 = common::read_png(&dir.join("figure2.png"));
    assert_eq!((figure_2.width, figure_2.height), (1000, 300));
    let stride = 1000 * 3;
    assert!(
        figure_2.pixels == figure_1.pixels[580 * stride..880 * stride],
        "figure2.png is rows 580 to 880 of figure1.png"
    );
    let closeup = common::read_png(&dir.join("figure2-closeup.png"));
    assert_eq!((closeup.width, closeup.height), (1000, 500));

    let figure_3 = common::read_png(&dir.join("figure3.png"));
    assert_eq!((figure_3.width, figure_3.height), (3 * 200 + 2 * 4, 200));
    for (i, n) in [1, 2, 8].into_iter().enumerate() {
        let x0 = i * (200 + 4);
        let panel = whitted::image::Image {
            width: 200,
            height: 200,
            pixels: (0..200)
                .flat_map(|y| {
                    let start = (y * figure_3.width as usize + x0) * 3;
                    figure_3.pixels[start..start + 600].to_vec()
                })
                .collect(),
        };
        close(
            &format!("figure3.png panel {n}x{n}"),
            &render_image(&scene, settings(200, 200, n, 0)).unwrap(),
            &panel,
        );
    }
}

/// Adaptive sampling over the reference (`Linear`, and the oracle that lets outlines and
/// shadow edges pass anywhere) refines at least where the plan's oracle lets it: no pixel takes
/// fewer samples, and a pixel that takes as many was refined the same way through samples the
/// plan's hints are held to, so it has the very same bytes. On every example scene, with the
/// grid and a random pattern.
#[test]
fn adaptive_over_the_reference_refines_at_least_where_the_plan_does() {
    use whitted::render::Renderer;
    use whitted::sample::Pattern;
    for (name, scene) in common::example_scenes() {
        for (n, pattern) in [
            (4, Pattern::Grid),
            (2, Pattern::Sobol),
            (8, Pattern::Jittered),
        ] {
            let settings = RenderSettings {
                pattern,
                ..settings(48, 36, n, 2)
            };
            let renderer = Renderer::new(&scene, settings).unwrap().adaptive(0.05);
            let (planned, planned_map, planned_stats) =
                renderer.render_with_sample_map(|_| {}).unwrap();
            let (reference, reference_map, reference_stats) = renderer.render_reference().unwrap();
            let (mut same, mut more) = (0, 0);
            for (k, (&p, &r)) in planned_map
                .samples
                .iter()
                .zip(&reference_map.samples)
                .enumerate()
            {
                let at = format!("{name}, {n}x{n} {pattern:?}: pixel {k}");
                assert!(r >= p, "{at}: reference {r} samples, plan {p}");
                if r == p {
                    same += 1;
                    assert_eq!(
                        planned.pixels[3 * k..3 * k + 3],
                        reference.pixels[3 * k..3 * k + 3],
                        "{at}"
                    );
                } else {
                    more += 1;
                }
            }
            assert!(same > 0, "{name}: every pixel refined further");
            // The reference claims no shadow answer carries over.
            assert_eq!(reference_stats.rays.shadow_rays_reused, 0, "{name}");
            assert!(
                reference_stats.rays.primary >= planned_stats.rays.primary,
                "{name}"
            );
            println!(
                "{name}, {n}x{n} {pattern:?}: {same} pixels as the plan's, {more} refined further"
            );
        }
    }
}
