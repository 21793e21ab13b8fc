//! The hostile-input suite's scenes that are valid but costly: a crowd of lights, a crowd of
//! overlapping solids, and a ray tree that the weight cut-off cannot prune. Each ran for tens of
//! seconds to minutes or took gigabytes before the plan and the tracer were bounded (issue 30,
//! items 3 and 4; docs/architecture.md, "What a scene may cost"); each now runs within a limit
//! of time and address space ([`common::bounded`]) that the old costs exceed many times over.
//! The figures printed (`cargo test --test hostile_cost -- --nocapture`) are the record.

mod common;

use common::bounded::{run, Limits};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Duration;

/// A small image and one sample a pixel: the cost measured is the scene's, not the image's.
const SMALL: [&str; 5] = ["1", "--size", "8x8", "--threads", "2"];

/// The arguments that render `scene` to `out` with [`SMALL`] and write its stats to `json`.
fn small<'a>(scene: &'a Path, out: &'a Path, json: &'a Path) -> Vec<&'a str> {
    let mut args = SMALL.to_vec();
    args.extend([
        "--scene",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    args.extend(["--stats-json", json.to_str().unwrap()]);
    args
}

/// A counter of a `--stats-json` file.
fn counter(json: &Path, key: &str) -> u64 {
    let text = std::fs::read_to_string(json).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value[key]
        .as_u64()
        .unwrap_or_else(|| panic!("{key} in {text}"))
}

/// 10⁵ dim point lights over a sphere and a floor (a 7.7 MB file): 35.6 s and 4.6 GB before
/// the light buffers had a budget (every light had 6 × 32 × 32 cells), 0.8 s and 74 MB after,
/// in a release build.
#[test]
fn a_hundred_thousand_lights_cost_little_memory() {
    let dir = common::scratch("hostile-cost-lights");
    let mut lights = String::new();
    for k in 0..100_000u32 {
        let (a, b) = (k as f64 * 0.618_033_988_75, k as f64 * 0.414_213_562_37);
        let (x, y, z) = (
            100.0 * (a.fract() - 0.5),
            10.0 + 50.0 * b.fract(),
            -100.0 * (3.0 * a).fract(),
        );
        writeln!(
            lights,
            "Point(position: ({x:.3}, {y:.3}, {z:.3}), color: (1e-4, 1e-4, 1e-4)),"
        )
        .unwrap();
    }
    let scene = format!(
        "(lights: [{lights}], objects: [
            (shape: Sphere(center: (0, 0, -60), radius: 8), material: (color: (0.9, 0.3, 0.2))),
            (shape: Plane(corners: [(-40, -10, 10), (40, -10, 10), (40, -10, -80), (-40, -10, -80)]),
             material: ()),
        ])"
    );
    let path = dir.join("lights.ron");
    std::fs::write(&path, scene).unwrap();
    let (out, json) = (dir.join("x.png"), dir.join("x.json"));
    let r = run(
        "10^5 lights",
        &small(&path, &out, &json),
        None,
        Limits {
            time: Duration::from_secs(30),
            memory_mib: 1024,
        },
    );
    r.ok();
    assert!(r.peak_mib < 400.0, "{} MiB", r.peak_mib);
    // Every light was asked about at every hit.
    let asked = counter(&json, "shadow") + counter(&json, "shadow_rays_skipped");
    assert!(asked >= 64 * 100_000 / 2, "{asked} shadow rays");
}

/// 3·10⁴ spheres of one radius around nearly one centre, every one reaching into every other
/// (a 2.4 MB file), a few of them glass so that rays run inside them: 118 s and 3.66 GB before
/// a solid's list of what reaches into it was bounded, 0.3 s and 22 MB after, in a release build.
#[test]
fn thirty_thousand_overlapping_spheres_are_planned_in_bounded_memory() {
    let dir = common::scratch("hostile-cost-overlap");
    let mut objects = String::new();
    for k in 0..30_000u32 {
        let (a, b, c) = (
            k as f64 * 0.618_033_988_75,
            k as f64 * 0.414_213_562_37,
            k as f64 * 0.302_775_637_73,
        );
        let material = if k % 1000 == 7 {
            "(transparency: 0.5, refractivity: 0.4, refractive_index: 1.3)"
        } else {
            "()"
        };
        writeln!(
            objects,
            "(shape: Sphere(center: ({:.4}, {:.4}, {:.4}), radius: 8), material: {material}),",
            2.0 * a.fract() - 1.0,
            2.0 * b.fract() - 1.0,
            -60.0 + 2.0 * c.fract() - 1.0,
        )
        .unwrap();
    }
    let scene = format!(
        "(lights: [Point(position: (-20, 30, 10), color: (1, 1, 1))], objects: [{objects}])"
    );
    let path = dir.join("overlap.ron");
    std::fs::write(&path, scene).unwrap();
    let (out, json) = (dir.join("x.png"), dir.join("x.json"));
    let r = run(
        "3*10^4 overlapping spheres",
        &small(&path, &out, &json),
        None,
        Limits {
            time: Duration::from_secs(60),
            memory_mib: 1024,
        },
    );
    r.ok();
    assert!(r.peak_mib < 300.0, "{} MiB", r.peak_mib);
    assert_eq!(counter(&json, "primary"), 64);
}

/// 20 glass spheres one inside another, whose shares add to 1.45, in a mirror box around the
/// eye at `max_depth` 64: the weight cut-off prunes nothing and the tree grows as 3^depth. 45 s
/// and 1.4·10⁸ rays for these 64 samples before the ray tree had a budget; a fraction of a
/// second after, with one warning line.
#[test]
fn a_ray_tree_that_nothing_prunes_stops_at_its_budget_and_says_so() {
    let dir = common::scratch("hostile-cost-tree");
    let mut objects = String::new();
    for k in 0..20 {
        let radius = 10.0 - 9.0 * k as f64 / 20.0;
        writeln!(
            objects,
            "(shape: Sphere(center: (0, 0, -60), radius: {radius}), material: \"glass\"),"
        )
        .unwrap();
    }
    let scene = format!(
        "(max_depth: 64, lights: [Point(position: (-20, 20, -20), color: (1, 1, 1))],
          materials: {{
            \"glass\": (color: (1, 1, 1), reflectivity: 0.5, refractivity: 0.45,
                        transparency: 0.5, refractive_index: 1.5),
            \"mirror\": (color: (1, 1, 1), reflectivity: 0.95),
          }},
          objects: [{objects}
            (shape: Box(min: (-30, -30, -100), max: (30, 30, 10)), material: \"mirror\"),
          ])"
    );
    let path = dir.join("tree.ron");
    std::fs::write(&path, scene).unwrap();
    let (out, json) = (dir.join("x.png"), dir.join("x.json"));
    let r = run(
        "nested glass at depth 64",
        &small(&path, &out, &json),
        None,
        Limits {
            time: Duration::from_secs(20),
            memory_mib: 1024,
        },
    );
    r.ok();
    let budget = whitted::trace::RAY_TREE_BUDGET;
    let cut = counter(&json, "samples_over_budget");
    assert!(cut > 0 && cut <= 64, "{cut} samples cut");
    let warnings: Vec<&str> = r
        .stderr
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect();
    assert_eq!(warnings.len(), 1, "one warning: {}", r.stderr);
    let want = format!("warning: {cut} samples reached the budget of {budget} ");
    assert!(warnings[0].starts_with(&want), "{}", warnings[0]);
    assert!(warnings[0].contains("max_depth 64"), "{}", warnings[0]);
    // No sample spawned more than the budget.
    let spawned = counter(&json, "reflected") + counter(&json, "refracted");
    assert!(spawned <= 64 * budget as u64, "{spawned} rays");
}
