//! Regions and assembly: an image rendered in tiles of every shape and put together is the
//! single render, byte for byte, for every sampler, pattern and thread count; `whitted
//! assemble` writes the very file a whole render writes, and refuses what is not one render
//! covered once, with one line and exit status 2.

mod common;

use std::path::{Path, PathBuf};
use whitted::image::{Image, SampleMap};
use whitted::region::Region;
use whitted::render::{Order, RenderSettings, Renderer};
use whitted::sample::Pattern;
use whitted::scene::{default_scene, load_file, Scene};
use whitted::texture::TextureFilter;

/// An odd size, so that no tiling divides it evenly.
const SIZE: (u32, u32) = (37, 29);

fn example(name: &str) -> Scene {
    load_file(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/scenes")
            .join(name),
    )
    .unwrap()
}

/// One way of sampling: the settings, and the adaptive threshold if any.
#[derive(Clone, Copy, Debug)]
struct Case {
    n: u32,
    pattern: Pattern,
    adaptive: Option<f64>,
    filter: TextureFilter,
    order: Order,
}

fn case(n: u32, pattern: Pattern, adaptive: Option<f64>) -> Case {
    Case {
        n,
        pattern,
        adaptive,
        filter: TextureFilter::None,
        order: Order::Rows,
    }
}

fn render(scene: &Scene, case: Case, threads: usize, region: Region) -> (Image, SampleMap) {
    let settings = RenderSettings {
        width: SIZE.0,
        height: SIZE.1,
        n: case.n,
        threads,
        pattern: case.pattern,
        texture_filter: case.filter,
        ..RenderSettings::default()
    };
    let mut renderer = Renderer::new(scene, settings)
        .unwrap()
        .order(case.order)
        .region(region)
        .unwrap();
    if let Some(threshold) = case.adaptive {
        renderer = renderer.adaptive(threshold);
    }
    let (image, map, stats) = renderer.render_with_sample_map(|_| {}).unwrap();
    assert_eq!(stats.region, region);
    assert_eq!((image.width, image.height), region.size());
    (image, map)
}

/// The tilings: three bands of rows, three of columns, a 3×3 grid of fractional crop windows,
/// and a single pixel (which does not cover the image: it is checked on its own).
fn tilings() -> Vec<(&'static str, Vec<Region>)> {
    let px = |t: &str| Region::parse_pixels(t, SIZE).unwrap();
    let grid = (0..3)
        .flat_map(|j| {
            (0..3).map(move |i| {
                let text = format!("{i}/3,{}/3,{j}/3,{}/3", i + 1, j + 1);
                Region::parse_crop(&text, SIZE).unwrap()
            })
        })
        .collect();
    vec![
        (
            "rows",
            vec![px("0,37,0,5"), px("0,37,5,6"), px("0,37,6,29")],
        ),
        (
            "columns",
            vec![px("0,1,0,29"), px("1,20,0,29"), px("20,37,0,29")],
        ),
        ("3x3 crop windows", grid),
        ("one pixel", vec![px("17,18,11,12")]),
    ]
}

/// Copies `tile`'s pixels (and samples) into `whole` where `region` says.
fn paste(whole: &mut (Image, SampleMap), tile: &(Image, SampleMap), region: Region) {
    for dy in 0..region.height() {
        for dx in 0..region.width() {
            let (x, y) = (region.x0 + dx, region.y0 + dy);
            let k = (y * SIZE.0 + x) as usize;
            let t = (dy * region.width() + dx) as usize;
            whole.0.pixels[3 * k..3 * k + 3].copy_from_slice(&tile.0.pixels[3 * t..3 * t + 3]);
            whole.1.samples[k] = tile.1.samples[t];
        }
    }
}

fn check_tilings(name: &str, scene: &Scene, case: Case) {
    for threads in [1, 2] {
        let whole = render(scene, case, threads, Region::whole(SIZE));
        for (tiling, regions) in tilings() {
            let mut stitched = (
                Image {
                    pixels: vec![0; whole.0.pixels.len()],
                    ..whole.0.clone()
                },
                SampleMap {
                    samples: vec![0; whole.1.samples.len()],
                    ..whole.1.clone()
                },
            );
            let covers =
                regions.iter().map(Region::pixels).sum::<u64>() == whole.1.samples.len() as u64;
            if !covers {
                stitched = whole.clone();
            }
            for &region in &regions {
                paste(&mut stitched, &render(scene, case, threads, region), region);
            }
            assert!(
                stitched.0 == whole.0,
                "{name} {case:?}, {threads} threads, {tiling}: the pixels differ from the single render"
            );
            assert!(
                stitched.1 == whole.1,
                "{name} {case:?}, {threads} threads, {tiling}: the samples per pixel differ"
            );
        }
    }
}

#[test]
fn uniform_tiles_are_the_single_render() {
    let scene = default_scene();
    for n in 1..=4 {
        check_tilings("default", &scene, case(n, Pattern::Grid, None));
    }
    for pattern in Pattern::ALL {
        check_tilings("default", &scene, case(4, pattern, None));
    }
    let columns = Case {
        order: Order::Columns,
        ..case(2, Pattern::Jittered, None)
    };
    check_tilings("default", &scene, columns);
}

#[test]
fn adaptive_tiles_are_the_single_render() {
    let scene = default_scene();
    for n in [2, 4] {
        for pattern in Pattern::ALL {
            check_tilings("default", &scene, case(n, pattern, Some(0.02)));
        }
    }
    check_tilings(
        "glass.ron",
        &example("glass.ron"),
        case(4, Pattern::Sobol, Some(0.05)),
    );
    let columns = Case {
        order: Order::Columns,
        ..case(4, Pattern::Grid, Some(0.02))
    };
    check_tilings("default", &scene, columns);
}

#[test]
fn filtered_texture_tiles_are_the_single_render() {
    let textures = example("textures.ron");
    for adaptive in [None, Some(0.02)] {
        let filtered = Case {
            filter: TextureFilter::Box,
            ..case(2, Pattern::Grid, adaptive)
        };
        check_tilings("textures.ron", &textures, filtered);
    }
}

#[test]
fn a_region_outside_the_image_is_an_error_not_a_panic() {
    let scene = default_scene();
    let settings = RenderSettings {
        width: 10,
        height: 10,
        ..RenderSettings::default()
    };
    let outside = Region {
        x0: 5,
        x1: 11,
        y0: 0,
        y1: 10,
    };
    let err = Renderer::new(&scene, settings)
        .unwrap()
        .region(outside)
        .err()
        .unwrap();
    assert_eq!(
        err.to_string(),
        "region 5,11,0,10 of a 10x10 image",
        "the cause follows in the chain"
    );
}

// ---- the command line ----

fn run(args: &[&str]) -> std::process::Output {
    common::whitted(args)
}

fn ok(args: &[&str]) {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The one error line of a run that must fail with status 2.
fn refused(args: &[&str]) -> String {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("whitted: error"))
        .collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(!out.status.success());
    lines[0].to_string()
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Renders the 3×3 crop-window tiles of `args` into `dir`, and the whole image, and returns
/// the tiles' paths and the whole image's.
fn tiles(dir: &Path, args: &[&str]) -> (Vec<PathBuf>, PathBuf) {
    let whole = dir.join("whole.png");
    let mut all = args.to_vec();
    all.extend(["--size", "37x29", "-o", s(&whole)]);
    ok(&all);
    let mut paths = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            let path = dir.join(format!("tile-{j}-{i}.png"));
            let window = format!("{i}/3,{}/3,{j}/3,{}/3", i + 1, j + 1);
            let mut all = args.to_vec();
            all.extend(["--size", "37x29", "--crop-window", &window, "-o", s(&path)]);
            all.extend(["--threads", if (i + j) % 2 == 0 { "1" } else { "2" }]);
            ok(&all);
            paths.push(path);
        }
    }
    (paths, whole)
}

fn assemble(out: &Path, tiles: &[PathBuf]) -> Vec<String> {
    let mut args = vec!["assemble".to_string(), "-o".into(), s(out).into()];
    args.extend(tiles.iter().map(|p| s(p).to_string()));
    args
}

#[test]
fn assembled_tiles_are_the_whole_render_s_file_byte_for_byte() {
    let dir = common::scratch("regions-cli");
    for (k, args) in [
        &["3", "--adaptive", "--pattern", "sobol"][..],
        &["2", "--pattern", "jittered", "--texture-filter", "box"][..],
    ]
    .into_iter()
    .enumerate()
    {
        let dir = dir.join(k.to_string());
        std::fs::create_dir_all(&dir).unwrap();
        let (paths, whole) = tiles(&dir, args);
        let out = dir.join("assembled.png");
        let args = assemble(&out, &paths);
        ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(
            std::fs::read(&out).unwrap(),
            std::fs::read(&whole).unwrap(),
            "{args:?}"
        );
    }
}

#[test]
fn assembly_refuses_what_is_not_one_render_covered_once() {
    let dir = common::scratch("regions-refusals");
    let (paths, whole) = tiles(&dir, &["2"]);
    let out = dir.join("out.png");
    let try_assemble = |tiles: &[PathBuf]| {
        let args = assemble(&out, tiles);
        refused(&args.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let gap = try_assemble(&paths[1..]);
    assert!(
        gap.contains("leave 130 of the 37x29 image's pixels uncovered"),
        "{gap}"
    );
    assert!(gap.contains("row 0, columns 0..13"), "{gap}");
    let mut twice = paths.clone();
    twice.push(paths[4].clone());
    assert!(try_assemble(&twice).contains("is given twice"));
    let mut overlapping = paths.clone();
    overlapping.push(whole.clone());
    let overlap = try_assemble(&overlapping);
    assert!(overlap.contains("overlap"), "{overlap}");

    // A tile of N = 3 among tiles of N = 2.
    let foreign = dir.join("foreign.png");
    ok(&[
        "3",
        "--size",
        "37x29",
        "--crop-window",
        "0,1/3,0,1/3",
        "-o",
        s(&foreign),
    ]);
    let mut mixed = paths.clone();
    mixed[0] = foreign.clone();
    let line = try_assemble(&mixed);
    assert!(
        line.contains("of another render") && line.contains("n 3 vs 2"),
        "{line}"
    );
    // Another image size, another scene.
    let other_scene = dir.join("other.png");
    let glass = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/glass.ron");
    ok(&[
        "2",
        "--size",
        "37x29",
        "--crop-window",
        "0,1/3,0,1/3",
        "--scene",
        s(&glass),
        "-o",
        s(&other_scene),
    ]);
    mixed[0] = other_scene;
    assert!(try_assemble(&mixed).contains("scene "));

    // What a job killed while writing would leave, had the write not been atomic: half a PNG.
    let bytes = std::fs::read(&paths[0]).unwrap();
    let half = dir.join("half.png");
    std::fs::write(&half, &bytes[..bytes.len() / 2]).unwrap();
    mixed[0] = half;
    let line = try_assemble(&mixed);
    assert!(
        line.contains("half.png") && line.contains("not a whole PNG"),
        "{line}"
    );
    // A PNG that is no tile, and no file at all.
    let plain = dir.join("plain.png");
    whitted::output::write_png(
        &plain,
        &Image {
            width: 1,
            height: 1,
            pixels: vec![0; 3],
        },
    )
    .unwrap();
    mixed[0] = plain;
    assert!(try_assemble(&mixed).contains("is not a whitted tile"));
    mixed[0] = dir.join("missing.png");
    assert!(try_assemble(&mixed).contains("cannot read tile"));
    assert!(
        !out.exists(),
        "nothing is written unless every check passes"
    );
}

#[test]
fn a_killed_render_leaves_no_output_file() {
    let dir = common::scratch("regions-killed");
    let out = dir.join("tile.png");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_whitted"))
        .args([
            "8",
            "--size",
            "2000x2000",
            "--region",
            "0,2000,0,1000",
            "-o",
            s(&out),
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!out.exists(), "a killed render left {}", out.display());
}

#[test]
fn skip_existing_leaves_a_finished_render_and_redoes_the_rest() {
    let dir = common::scratch("regions-skip");
    let out = dir.join("tile.png");
    let args = [
        "2",
        "--size",
        "37x29",
        "--region",
        "0,20,0,29",
        "-o",
        s(&out),
        "--skip-existing",
    ];
    ok(&args);
    let first = std::fs::metadata(&out).unwrap().modified().unwrap();
    let again = run(&args);
    assert!(again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("it exists and records this render"));
    assert_eq!(
        std::fs::metadata(&out).unwrap().modified().unwrap(),
        first,
        "not rewritten"
    );
    // Another N is another render: rendered over it.
    let mut other = args;
    other[0] = "3";
    let out3 = run(&other);
    assert!(!String::from_utf8_lossy(&out3.stderr).contains("skipped"));
    // A damaged file is rendered again, whole.
    let bytes = std::fs::read(&out).unwrap();
    std::fs::write(&out, &bytes[..bytes.len() - 20]).unwrap();
    let redone = run(&other);
    assert!(!String::from_utf8_lossy(&redone.stderr).contains("skipped"));
    assert_eq!(std::fs::read(&out).unwrap(), bytes);
}

#[test]
fn region_flags_are_checked_before_rendering() {
    let dir = common::scratch("regions-flags");
    let out = dir.join("x.png");
    let line = refused(&["--size", "64x48", "--region", "0,65,0,1", "-o", s(&out)]);
    assert!(
        line.ends_with(
            "--region for a 64x48 image: x range 0..65 must be non-empty and within 0..64"
        ),
        "{line}"
    );
    let line = refused(&[
        "--size",
        "64x48",
        "--crop-window",
        "0,1,0,1.5",
        "-o",
        s(&out),
    ]);
    assert!(
        line.contains("'1.5' is not a fraction from 0 to 1"),
        "{line}"
    );
    let line = refused(&[
        "--region",
        "0,1,0,1",
        "--crop-window",
        "0,1,0,1",
        "-o",
        s(&out),
    ]);
    assert!(
        line.contains("--region cannot be used with --crop-window"),
        "{line}"
    );
    let line = refused(&["--region", "0,1,0,1"]);
    assert!(line.contains("--region needs --output"), "{line}");
    let ppm = dir.join("x.ppm");
    let line = refused(&["--region", "0,1,0,1", "-o", s(&ppm)]);
    assert!(line.contains("needs a .png output"), "{line}");
    assert!(!out.exists() && !ppm.exists());
}
