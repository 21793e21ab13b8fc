//! Scene files: every example loads and renders, the shipped default equals the built-in one,
//! and every validation rule refuses a bad file with a message that names the place.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use whitted::animation::{CameraPath, Keyframes, Orbit};
use whitted::material::Material;
use whitted::render::{render_image, RenderSettings};
use whitted::scene::{default_scene, load_file, parse, SceneError, DEFAULT_SCENE_RON};

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes")
}

fn small(samples: u32) -> RenderSettings {
    RenderSettings {
        width: 48,
        height: 48,
        n: samples,
        threads: 0,
        ..RenderSettings::default()
    }
}

const EXAMPLES: [&str; 9] = [
    "default",
    "default-orbit",
    "minimal",
    "spotlight",
    "glass",
    "julia",
    "thin",
    "many-spheres",
    "textured",
];

#[test]
fn every_example_scene_loads_and_renders_something() {
    for name in EXAMPLES {
        let path = scenes_dir().join(format!("{name}.ron"));
        let scene = load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let image = render_image(&scene, small(1)).unwrap();
        let first = &image.pixels[..3];
        let distinct = image.pixels.chunks_exact(3).filter(|p| p != &first).count();
        assert!(
            distinct > 48 * 48 / 10,
            "{name} renders a nearly uniform image"
        );
    }
}

#[test]
fn the_shipped_default_file_is_the_built_in_scene() {
    let on_disk = std::fs::read_to_string(scenes_dir().join("default.ron")).unwrap();
    assert_eq!(on_disk, DEFAULT_SCENE_RON);
    let from_file = load_file(&scenes_dir().join("default.ron")).unwrap();
    let a = render_image(&from_file, small(2)).unwrap();
    let b = render_image(&default_scene(), small(2)).unwrap();
    assert!(a == b, "the file and the built-in scene render differently");
}

#[test]
fn cli_renders_the_file_and_the_built_in_default_to_identical_bytes() {
    let dir = common::artifact_dir();
    let run = |extra: &[&str], out: &Path| {
        let o = Command::new(env!("CARGO_BIN_EXE_whitted"))
            .args(["2", "--size", "64x48", "--output", out.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(out).unwrap()
    };
    let file = scenes_dir().join("default.ron");
    let a = run(
        &["--scene", file.to_str().unwrap()],
        &dir.join("scene-file.png"),
    );
    let b = run(&[], &dir.join("scene-builtin.png"));
    assert!(a == b);
}

#[test]
fn print_default_scene_writes_the_file_that_loads_back() {
    let o = Command::new(env!("CARGO_BIN_EXE_whitted"))
        .arg("--print-default-scene")
        .output()
        .unwrap();
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text, DEFAULT_SCENE_RON);
    parse(&text, "printed").unwrap();
}

const MINIMAL: &str = include_str!("../assets/scenes/minimal.ron");

/// The minimal scene with `from` replaced by `to`, parsed as `bad.ron`; must fail.
fn refuse(from: &str, to: &str) -> String {
    assert!(MINIMAL.contains(from), "minimal.ron has no {from:?}");
    let text = MINIMAL.replacen(from, to, 1);
    match parse(&text, "bad.ron") {
        Ok(_) => panic!("accepted {from:?} -> {to:?}"),
        Err(e) => e.to_string(),
    }
}

/// A scene made of one light and one object, for the rules minimal.ron cannot show.
fn refuse_scene(body: &str) -> String {
    match parse(body, "bad.ron") {
        Ok(_) => panic!("accepted:\n{body}"),
        Err(e) => e.to_string(),
    }
}

fn assert_says(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            message.contains(part),
            "{message:?} should contain {part:?}"
        );
    }
    assert_eq!(message.lines().count(), 1, "one line: {message:?}");
}

/// Where `needle` starts in MINIMAL, as "line:column".
fn position_of(needle: &str) -> String {
    let at = MINIMAL.find(needle).unwrap();
    let before = &MINIMAL[..at];
    let line = before.matches('\n').count() + 1;
    let column = at - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    format!("{line}:{column}")
}

#[test]
fn unknown_fields_and_shape_kinds_are_refused_with_line_and_column() {
    let m = refuse("radius: 8", "radius: 8, colour: 1");
    assert_says(
        &m,
        &[
            "bad.ron:",
            "objects[0].shape.Sphere.colour",
            "Unexpected field",
            "colour",
        ],
    );
    // The parser points at the offending identifier.
    let line = position_of("radius: 8")
        .split(':')
        .next()
        .unwrap()
        .to_owned();
    assert!(m.starts_with(&format!("bad.ron:{line}:")), "{m}");

    let m = refuse("Sphere(", "Sphre(");
    assert_says(&m, &["bad.ron:", "objects[0].shape", "Sphre"]);
    let m = refuse("material: (color", "material: (colour");
    assert_says(&m, &["bad.ron:", "objects[0].material", "colour"]);
}

#[test]
fn missing_fields_and_wrong_types_are_refused() {
    let m = refuse(", radius: 8", "");
    assert_says(&m, &["bad.ron:", "objects[0].shape", "radius"]);
    let m = refuse("radius: 8", "radius: \"eight\"");
    assert_says(&m, &["bad.ron:", "objects[0].shape.Sphere.radius"]);
    let m = refuse("center: (0, 0, -60)", "center: (0, 0)");
    assert_says(&m, &["bad.ron:", "objects[0].shape.Sphere.center"]);
    let m = refuse("objects: [", "objects: 3, ignored: [");
    assert_says(&m, &["bad.ron:", "objects"]);
    let m = refuse_scene("(objects: []) trailing");
    assert_says(&m, &["bad.ron:1:"]);
}

#[test]
fn non_finite_numbers_are_refused() {
    assert_says(
        &refuse("radius: 8", "radius: inf"),
        &["bad.ron: objects[0].shape.Sphere.radius: must be a finite number"],
    );
    assert_says(
        &refuse("center: (0, 0, -60)", "center: (NaN, 0, -60)"),
        &["objects[0].shape.Sphere.center", "finite"],
    );
    assert_says(
        &refuse("color: (1, 1, 1)", "color: (1, inf, 1)"),
        &["lights[0].Point.color", "finite"],
    );
    assert_says(
        &refuse("position: (-20, 30, 10)", "position: (-20, 1e999, 10)"),
        &["lights[0].Point.position", "finite"],
    );
}

#[test]
fn sizes_must_be_positive() {
    assert_says(
        &refuse("radius: 8", "radius: -8"),
        &["objects[0].shape.Sphere.radius", "positive"],
    );
    assert_says(
        &refuse("radius: 8", "radius: 0"),
        &["objects[0].shape.Sphere.radius", "positive"],
    );
    let cone = |r: &str, h: &str| {
        refuse(
            "Sphere(center: (0, 0, -60), radius: 8)",
            &format!("Cone(base: (0, 0, -60), radius: {r}, height: {h})"),
        )
    };
    assert_says(
        &cone("4", "0"),
        &["objects[0].shape.Cone.height", "positive"],
    );
    assert_says(
        &cone("-1", "4"),
        &["objects[0].shape.Cone.radius", "positive"],
    );
    // A box under either name: `Box`, and `Cube`, which scene files used first.
    for name in ["Box", "Cube"] {
        let flat = refuse(
            "Sphere(center: (0, 0, -60), radius: 8)",
            &format!("{name}(min: (0, 0, -60), max: (1, 0, -59))"),
        );
        assert_says(&flat, &["objects[0].shape.Box.max", "greater than min"]);
    }
}

#[test]
fn zero_directions_and_bad_spot_angles_are_refused() {
    let spot = |direction: &str, angle: &str| {
        refuse(
            "Point(position: (-20, 30, 10), color: (1, 1, 1))",
            &format!("Spot(position: (0, 30, 0), direction: {direction}, cutoff_deg: {angle}, color: (1, 1, 1))"),
        )
    };
    assert_says(
        &spot("(0, 0, 0)", "20"),
        &["lights[0].Spot.direction", "zero-length"],
    );
    assert_says(
        &spot("(0, -1, 0)", "0"),
        &["lights[0].Spot.cutoff_deg", "between 0 and 90"],
    );
    assert_says(
        &spot("(0, -1, 0)", "90"),
        &["lights[0].Spot.cutoff_deg", "between 0 and 90"],
    );
    assert_says(&spot("(0, -1, 0)", "-5"), &["lights[0].Spot.cutoff_deg"]);
    // A valid spotlight passes (the test above is not refusing every spotlight).
    let ok = MINIMAL.replacen(
        "Point(position: (-20, 30, 10), color: (1, 1, 1))",
        "Spot(position: (0, 30, 0), direction: (0, -2, 0), cutoff_deg: 30, color: (1, 1, 1))",
        1,
    );
    parse(&ok, "ok.ron").unwrap();
}

#[test]
fn refractive_index_must_be_positive() {
    for index in ["0", "-1.5"] {
        let m = refuse(
            "material: (color: (0.9, 0.3, 0.2))",
            &format!(
                "material: (color: (0.9, 0.3, 0.2), refractivity: 1, refractive_index: {index})"
            ),
        );
        assert_says(&m, &["objects[0].material.refractive_index", "positive"]);
    }
}

#[test]
fn unknown_material_names_are_refused_naming_the_known_ones() {
    let m = refuse_scene(
        r#"(materials: {"red": (color: (1, 0, 0))},
            objects: [(shape: Sphere(center: (0, 0, -9), radius: 1), material: "blue")])"#,
    );
    assert_says(
        &m,
        &[
            "bad.ron: objects[0].material",
            "unknown material \"blue\"",
            "red",
        ],
    );
    let m = refuse_scene(
        r#"(materials: {"red": (color: (1, 0, 0), shininess: -2)},
            objects: [(shape: Sphere(center: (0, 0, -9), radius: 1), material: "red")])"#,
    );
    assert_says(&m, &["materials.red.shininess"]);
}

/// Issue 30: a material defined twice is refused (a map would keep the last silently), and a
/// huge name from the file is quoted shortened, with its length, so the message stays a line.
#[test]
fn duplicate_material_names_are_refused_and_long_names_are_quoted_short() {
    let m = refuse_scene(
        r#"(materials: {"glass": (color: (1, 0, 0)), "glass": (color: (0, 1, 0))},
            objects: [(shape: Sphere(center: (0, 0, -9), radius: 1), material: "glass")])"#,
    );
    assert_says(
        &m,
        &[
            "bad.ron:",
            "materials",
            "materials: material \"glass\" is defined twice: at 1:14 and 1:43",
        ],
    );
    let m = refuse_scene(
        "(materials: {\n  \"a\": (),\n  \"glass\": (),\n  \"glass\" :\n (color: (0, 1, 0)),\n},\n\
         objects: [(shape: Sphere(center: (0, 0, -9), radius: 1), material: \"a\")])",
    );
    assert_says(&m, &["is defined twice: at 3:3 and 4:3"]);
    let long = "n".repeat(1_000_000);
    let m = refuse_scene(&format!(
        r#"(materials: {{"{long}": ()}},
            objects: [(shape: Sphere(center: (0, 0, -9), radius: 1), material: "{long}x")])"#
    ));
    assert_says(
        &m,
        &["unknown material", "… (1000001 bytes)", "… (1000000 bytes)"],
    );
    assert!(m.len() < 400, "{} bytes", m.len());
    let many: Vec<String> = (0..100).map(|i| format!(r#""m{i}": ()"#)).collect();
    let m = refuse_scene(&format!(
        r#"(materials: {{{}}},
            objects: [(shape: Sphere(center: (0, 0, -9), radius: 1), material: "other")])"#,
        many.join(", ")
    ));
    assert_says(&m, &["m0", "(100 in all)"]);
}

#[test]
fn degenerate_quads_are_refused() {
    let quad = |corners: &str| {
        refuse_scene(&format!(
            "(objects: [(shape: Plane(corners: [{corners}]), material: (color: (1, 1, 1)))])"
        ))
    };
    let m = quad("(0, 0, -9), (1, 0, -9), (1, 1, -9), (0, 1, -8)");
    assert_says(&m, &["objects[0].shape.Plane.corners[", "not coplanar"]);
    let m = quad("(0, 0, -9), (1, 0, -9), (2, 0, -9), (3, 0, -9)");
    assert_says(&m, &["objects[0].shape.Plane.corners", "no area"]);
    let m = quad("(0, 0, -9), (1, 1, -9), (1, 0, -9), (0, 1, -9)");
    assert_says(&m, &["objects[0].shape.Plane.corners", "self-crossing"]);
    let m = quad("(0, 0, -9), (2, 0, -9), (0.5, 0.5, -9), (0, 2, -9)");
    assert_says(&m, &["objects[0].shape.Plane.corners", "convex"]);
    let m = quad("(0, 0, -9), (1, 0, -9), (1, 1, -9)");
    assert_says(&m, &["bad.ron:1:", "objects[0].shape.Plane.corners", "3"]);
    // The Julia plane shares the checks.
    let m = refuse_scene(
        "(objects: [(shape: Julia(corners: [(0, 0, -9), (1, 0, -9), (1, 1, -9), (0, 1, -8)]), material: (color: (1, 1, 1)))])",
    );
    assert_says(&m, &["objects[0].shape.Julia.corners[", "not coplanar"]);
}

#[test]
fn camera_up_parallel_to_the_view_is_refused() {
    let m = refuse_scene("(camera: (look_at: (0, 10, 0), up: (0, 1, 0)), objects: [])");
    assert_says(&m, &["bad.ron: camera.up", "parallel"]);
    let m = refuse_scene("(camera: (eye: (1, 2, 3), look_at: (1, 2, 3)), objects: [])");
    assert_says(&m, &["camera.look_at", "differ"]);
    let m = refuse_scene("(camera: (fov_y_deg: 180), objects: [])");
    assert_says(&m, &["camera.fov_y_deg"]);
}

/// A scene with no objects, the course camera and `animation`.
fn animated(animation: &str) -> String {
    format!("(animation: {animation}, objects: [])")
}

/// Two keys at times 0 and 2, eye moving along x, for `Keys(...)` to be edited.
const TWO_KEYS: &str = "Keys(keys: [
    (time: 0, eye: (0, 0, 0), look_at: (0, 0, -40)),
    (time: 2, eye: (10, 0, 0), look_at: (0, 0, -40), fov_y_deg: 40),
])";

#[test]
fn scenes_without_an_animation_have_none_and_paths_load_with_their_defaults() {
    assert!(default_scene().animation.is_none());
    assert!(parse(MINIMAL, "minimal.ron").unwrap().animation.is_none());
    let orbit = parse(&animated("Orbit(frames: 12)"), "orbit.ron").unwrap();
    assert_eq!(
        orbit.animation,
        Some(CameraPath::Orbit(Orbit {
            frames: 12,
            center: None,
            axis: None,
            turns: 1.0,
        }))
    );
    let keys = parse(&animated(TWO_KEYS), "keys.ron").unwrap();
    let Some(CameraPath::Keys(Keyframes { fps, keys: k })) = &keys.animation else {
        panic!("{:?}", keys.animation);
    };
    assert_eq!(
        (*fps, k.len(), k[0].fov_y_deg, k[1].fov_y_deg),
        (24.0, 2, None, Some(40.0))
    );
    let path = keys.animation.as_ref().unwrap();
    assert_eq!(path.frames(), 49);
    assert_eq!(path.camera(&keys.camera, 48).fov_y_deg, 40.0);
    assert_eq!(
        path.camera(&keys.camera, 0).fov_y_deg,
        keys.camera.fov_y_deg
    );
}

#[test]
fn bad_animations_are_refused_naming_the_field() {
    let cases: [(String, &[&str]); 13] = [
        (
            animated("Orbit(frames: 0)"),
            &["bad.ron: animation.Orbit.frames: must be at least 1, got 0"],
        ),
        (
            animated("Orbit(frames: 10, axis: (0, 0, 0))"),
            &["bad.ron: animation.Orbit.axis: must not be a zero-length direction"],
        ),
        (
            animated("Orbit(frames: 10, turns: 1e999)"),
            &["animation.Orbit.turns", "finite"],
        ),
        (
            animated("Orbit(frames: 10, center: (1e150, 0, 0))"),
            &["animation.Orbit: the orbit carries camera.eye", "beyond the limit"],
        ),
        (
            animated("Keys(keys: [(time: 0, eye: (0, 0, 0), look_at: (0, 0, -1))])"),
            &["bad.ron: animation.Keys.keys: needs at least 2 keys, got 1"],
        ),
        (
            animated(
                "Keys(keys: [
                    (time: 0, eye: (0, 0, 0), look_at: (0, 0, -1)),
                    (time: 1.5, eye: (1, 0, 0), look_at: (0, 0, -1)),
                    (time: 1.5, eye: (2, 0, 0), look_at: (0, 0, -1)),
                ])",
            ),
            &["bad.ron: animation.Keys.keys[2].time: must be later than keys[1].time (1.5), got 1.5"],
        ),
        (
            animated(&TWO_KEYS.replace("time: 2", "time: -2")),
            &["animation.Keys.keys[1].time: must be later than keys[0].time (0), got -2"],
        ),
        (
            animated(&TWO_KEYS.replace("keys: [", "fps: 0, keys: [")),
            &["animation.Keys.fps: must be positive, got 0"],
        ),
        (
            animated(&TWO_KEYS.replace("fov_y_deg: 40", "fov_y_deg: 180")),
            &["animation.Keys.keys[1].fov_y_deg: must be between 0 and 180 degrees"],
        ),
        (
            animated(&TWO_KEYS.replace("eye: (10, 0, 0)", "eye: (0, 0, -40)")),
            &["animation.Keys.keys[1].look_at: must differ from eye"],
        ),
        (
            animated(&TWO_KEYS.replace("eye: (10, 0, 0)", "eye: (0, 50, -40)")),
            &["animation.Keys.keys[1].look_at", "parallel to camera.up"],
        ),
        (
            animated(&TWO_KEYS.replace("time: 2", "time: 1e10")),
            &["animation.Keys: ", "more than 4294967295 frames"],
        ),
        (
            animated(&TWO_KEYS.replace("time: 2,", "time: 2, eye_at: 1,")),
            &["bad.ron:3:", "animation.Keys.keys[1].eye_at", "Unexpected field"],
        ),
    ];
    for (text, parts) in cases {
        assert_says(&refuse_scene(&text), parts);
    }
    let m = refuse_scene(&animated("Orbit(turns: 2)"));
    assert_says(
        &m,
        &["bad.ron:1:", "animation.Orbit", "missing field", "frames"],
    );
    let m = refuse_scene(&animated("Spin(frames: 2)"));
    assert_says(&m, &["bad.ron:1:", "animation", "Spin"]);
}

/// The examples of the format document's Animation section load.
#[test]
fn the_format_documents_animations_load() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md"))
            .unwrap();
    let section = doc.split("### Animation").nth(1).unwrap();
    let section = section.split("\n## ").next().unwrap();
    let examples: Vec<&str> = section
        .split("```ron\n")
        .skip(1)
        .filter_map(|block| block.split("```").next())
        .collect();
    assert_eq!(examples.len(), 2, "{section}");
    for example in examples {
        let value = example.trim().trim_start_matches("animation:");
        let scene =
            parse(&animated(value), "docs/scene-format.md").unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.animation.is_some());
    }
}

/// `default-orbit.ron` is the built-in scene with an orbit whose frames keep the scene in view.
#[test]
fn the_default_orbit_is_the_default_scene_turning_about_its_middle() {
    let scene = load_file(&scenes_dir().join("default-orbit.ron")).unwrap();
    let path = scene.animation.as_ref().expect("an animation");
    assert_eq!(path.frames(), 120);
    assert_eq!(path.camera(&scene.camera, 0), scene.camera);
    let a = render_image(&scene, small(1)).unwrap();
    assert!(a == render_image(&default_scene(), small(1)).unwrap());
    for frame in [30, 60, 90] {
        let camera = path.camera(&scene.camera, frame);
        let image = whitted::render::Renderer::with_camera(&scene, &camera, small(1))
            .unwrap()
            .render(|_| {})
            .unwrap()
            .0;
        let first = &image.pixels[..3];
        let distinct = image.pixels.chunks_exact(3).filter(|p| p != &first).count();
        assert!(distinct > 48 * 48 / 4, "frame {frame} is nearly uniform");
    }
}

#[test]
fn other_limits_are_enforced() {
    assert_says(
        &refuse_scene("(max_depth: 1000, objects: [])"),
        &["max_depth", "at most"],
    );
    assert_says(
        &refuse_scene("(fog: (color: (0, 0, 0), end: 0), objects: [])"),
        &["fog.end", "positive"],
    );
    assert_says(
        &refuse_scene("(background: (-1, 0, 0), objects: [])"),
        &["background", "negative"],
    );
}

#[test]
fn a_missing_file_is_a_read_error_naming_it() {
    let err = load_file(Path::new("/nonexistent/scene.ron")).unwrap_err();
    assert!(matches!(err, SceneError::Read { .. }));
    assert!(err.to_string().contains("/nonexistent/scene.ron"));
}

#[test]
fn cli_refuses_a_bad_scene_with_one_line_exit_2_and_no_output() {
    let dir = common::artifact_dir().join("bad-scene");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("bad.ron");
    std::fs::write(&scene, MINIMAL.replacen("radius: 8", "radius: -8", 1)).unwrap();
    let out = dir.join("out.png");
    for extra in [vec!["--output", out.to_str().unwrap()], vec![]] {
        let o = Command::new(env!("CARGO_BIN_EXE_whitted"))
            .args(["1", "--scene", scene.to_str().unwrap()])
            .args(&extra)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        let lines: Vec<_> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{stderr}");
        assert!(
            lines[0].contains("bad.ron: objects[0].shape.Sphere.radius: must be positive"),
            "{stderr}"
        );
        assert!(!out.exists());
    }
}

#[test]
fn the_complete_example_in_the_format_document_loads() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md"))
            .unwrap();
    let example = doc
        .split("## A complete example")
        .nth(1)
        .and_then(|rest| rest.split("```ron\n").nth(1))
        .and_then(|block| block.split("```").next())
        .expect("docs/scene-format.md has a complete example");
    let scene = parse(example, "docs/scene-format.md example").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.objects.len(), 5);
    assert_eq!(scene.lights.len(), 2);
}

#[test]
fn a_missing_material_is_named_in_the_files_words() {
    let m = refuse(",\n            material: (color: (0.9, 0.3, 0.2)),", "");
    // At the object's closing parenthesis, line 11 once the material's line is gone.
    assert_eq!(
        m,
        "bad.ron:11:9: objects[0]: Unexpected missing field named `material`"
    );
    // Nor does any other message name a type of the loader.
    let m = refuse("radius: 8", "radius: 8, colour: 1");
    assert!(!m.contains("ShapeDef") && !m.contains(" in `"), "{m}");
    let m = refuse("Sphere(", "Sphre(");
    assert!(!m.contains("ShapeDef"), "{m}");
}

#[test]
fn an_empty_material_is_the_default_one_in_place_as_by_name() {
    let in_place = parse(
        &MINIMAL.replacen("material: (color: (0.9, 0.3, 0.2))", "material: ()", 1),
        "unit.ron",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let named = parse(
        &MINIMAL
            .replacen(
                "material: (color: (0.9, 0.3, 0.2))",
                "material: \"plain\"",
                1,
            )
            .replacen("objects:", "materials: {\"plain\": ()},\n    objects:", 1),
        "named.ron",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(in_place.objects[0].material, Material::default());
    assert_eq!(named.objects[0].material, Material::default());
}

#[test]
fn parse_errors_never_show_an_unknown_field_path() {
    assert_eq!(refuse_scene("(("), "bad.ron:1:2: Expected identifier");
    assert_eq!(
        refuse_scene("(objects: [(shape: Sphere("),
        "bad.ron:1:26: objects[0].shape.Sphere: Unexpected end of RON"
    );
}

#[test]
fn colour_spelt_the_british_way_gets_a_hint() {
    let m = refuse("material: (color", "material: (colour");
    assert!(m.ends_with("instead (the field is spelled `color`)"), "{m}");
    assert!(
        m.contains(
            "objects[0].material.colour: Unexpected field named `colour`, expected one of `color`"
        ),
        "{m}"
    );
}

#[test]
#[cfg(not(feature = "f32"))]
fn sizes_whose_squares_overflow_are_refused() {
    assert_eq!(
        refuse("radius: 8", "radius: 1e160"),
        "bad.ron: objects[0].shape.Sphere.radius: must be at most 1e150 in size (its square must not overflow), got 1e160"
    );
    assert_eq!(
        refuse("center: (0, 0, -60)", "center: (0, -2e150, -60)"),
        "bad.ron: objects[0].shape.Sphere.center: must be at most 1e150 in size (its square must not overflow), got -2e150"
    );
    // The limit itself is fine.
    let scene = parse(
        &MINIMAL.replacen("radius: 8", "radius: 1e150", 1),
        "big.ron",
    );
    assert!(scene.is_ok(), "{:?}", scene.err());
}

/// A scene in `dir` with `objects`, loaded (its files relative to `dir`).
fn load_in(dir: &Path, objects: &str) -> Result<whitted::scene::Scene, SceneError> {
    let scene = dir.join("scene.ron");
    std::fs::write(&scene, format!("(objects: [{objects}])")).unwrap();
    load_file(&scene)
}

/// A 2 × 1 PPM: black, white.
const TINY_PPM: &[u8] = b"P6\n2 1\n255\n\x00\x00\x00\xff\xff\xff";

#[test]
fn textures_load_relative_to_the_scene_once_per_file_and_go_only_on_spheres_planes_and_meshes() {
    let dir = common::scratch("scene-textures");
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    std::fs::write(dir.join("maps/tiny.ppm"), TINY_PPM).unwrap();
    let sphere = |file: &str| {
        format!(
            "(shape: Sphere(center: (0, 0, -60), radius: 8), material: (), texture: \"{file}\")"
        )
    };
    let plane = "Plane(corners: [(-1, -1, -5), (1, -1, -5), (1, 1, -5), (-1, 1, -5)])";
    let scene = load_in(
        &dir,
        &format!(
            "{}, {}, (shape: {plane}, material: (), texture: \"maps/tiny.ppm\"), (shape: {plane}, material: ())",
            sphere("maps/tiny.ppm"),
            sphere("./maps/../maps/tiny.ppm")
        ),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let textures: Vec<_> = scene.objects.iter().map(|o| o.texture()).collect();
    assert!(textures[..3].iter().all(|t| t.is_some()) && textures[3].is_none());
    let first = textures[0].unwrap();
    assert_eq!((first.width(), first.height()), (2, 1));
    // One file, however it is spelled: one texture in memory.
    assert!(std::sync::Arc::ptr_eq(first, textures[1].unwrap()));
    assert!(std::sync::Arc::ptr_eq(first, textures[2].unwrap()));

    // Shapes without texture coordinates, and a checkered plane, are refused by name.
    let refused = [
        ("Cone(base: (0, -5, -60), radius: 3, height: 6)", "a Cone has no texture coordinates"),
        ("Box(min: (0, 0, -61), max: (1, 1, -60))", "a Box has no texture coordinates"),
        (
            "Julia(corners: [(-1, -1, -5), (1, -1, -5), (1, 1, -5), (-1, 1, -5)])",
            "a Julia plane",
        ),
        (
            "Plane(corners: [(-1, -1, -5), (1, -1, -5), (1, 1, -5), (-1, 1, -5)], checker: (size: 1, colors: [(0, 0, 0), (1, 1, 1)]))",
            "a Plane with a checker cannot also have a texture",
        ),
    ];
    for (shape, words) in refused {
        let objects = format!("(shape: Sphere(center: (0, 0, -60), radius: 1), material: ()), (shape: {shape}, material: (), texture: \"maps/tiny.ppm\")");
        let err = load_in(&dir, &objects).unwrap_err().to_string();
        assert!(
            err.contains("objects[1].texture: ") && err.contains(words),
            "{err}"
        );
    }
}

#[test]
fn texture_files_that_are_missing_not_images_or_too_large_are_refused_with_their_paths() {
    let dir = common::scratch("scene-texture-errors");
    std::fs::write(dir.join("notes.png"), "these are notes, not pixels").unwrap();
    // A PPM header for 65536 × 65536 texels (16 GiB as floats): refused from the header, the
    // pixels never read nor allocated.
    std::fs::write(dir.join("huge.ppm"), b"P6\n65536 65536\n255\n\x00\x00\x00").unwrap();
    // A PNG header (IHDR, CRC right) for 9000 × 9000 = 8.1e7 texels: over the 2^26 bound.
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend_from_slice(&9000u32.to_be_bytes());
    ihdr.extend_from_slice(&9000u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    png.extend_from_slice(&13u32.to_be_bytes());
    png.extend_from_slice(&ihdr);
    png.extend_from_slice(&crc32(&ihdr).to_be_bytes());
    // The decoder reads the header up to the first image data chunk: an empty one.
    png.extend_from_slice(&0u32.to_be_bytes());
    png.extend_from_slice(b"IDAT");
    png.extend_from_slice(&crc32(b"IDAT").to_be_bytes());
    std::fs::write(dir.join("wide.png"), png).unwrap();
    let cases = [
        (
            "wood.png",
            vec![
                "objects[0].texture: cannot read texture \"",
                "wood.png\"",
                "No such file",
            ],
        ),
        (
            "notes.png",
            vec![
                "objects[0].texture: texture \"",
                "notes.png\" is not a PNG or PNM image",
            ],
        ),
        (
            "huge.ppm",
            vec![
                "huge.ppm\" is 65536 × 65536 texels",
                "1 to 65535 on each side",
            ],
        ),
        (
            "wide.png",
            vec![
                "wide.png\" is 9000 × 9000 texels",
                "at most 67108864 texels",
            ],
        ),
    ];
    for (file, words) in cases {
        let objects = format!(
            "(shape: Sphere(center: (0, 0, -60), radius: 8), material: (), texture: \"{file}\")"
        );
        let err = load_in(&dir, &objects).unwrap_err();
        assert!(matches!(err, SceneError::Invalid { .. }), "{err}");
        let err = err.to_string();
        for w in words {
            assert!(err.contains(w), "{err} lacks {w:?}");
        }
    }
    // A device is refused unread, as scene files are.
    let err = load_in(
        &dir,
        "(shape: Sphere(center: (0, 0, -60), radius: 8), material: (), texture: \"/dev/zero\")",
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("not a regular file"), "{err}");
}

/// The CRC-32 of PNG chunks (ISO 3309), bit by bit: a test needs one header.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// The share of `image`'s pixels that are not black.
fn lit(image: &whitted::render::Image) -> f64 {
    let pixels = image.pixels.chunks_exact(3);
    let count = pixels.len() as f64;
    pixels.filter(|p| p.iter().any(|&c| c > 0)).count() as f64 / count
}

/// Issue 30, items 6 and 11: an eye and a look-at point each within the 1e150 limit differ by up to
/// twice it; that is a camera, not "must differ" (the difference was checked against the
/// limit, and the failure said the wrong thing).
#[test]
#[cfg(not(feature = "f32"))]
fn a_camera_at_the_magnitude_limit_renders() {
    let scene = parse(
        "(camera: (eye: (1e150, 0, 0), look_at: (-1e150, 0, 0)),
          lights: [Point(position: (1e150, 1e150, 0), color: (1, 1, 1))],
          objects: [(shape: Sphere(center: (0, 0, 0), radius: 1e149), material: ())])",
        "far.ron",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // The sphere fills the middle of the view: a lit disc on black.
    let share = lit(&render_image(&scene, small(1)).unwrap());
    assert!((0.05..0.5).contains(&share), "{share}");
    // Equal points still differ from nothing.
    let m = refuse_scene("(camera: (eye: (1e150, 0, 0), look_at: (1e150, 0, 0)), objects: [])");
    assert_eq!(m, "bad.ron: camera.look_at: must differ from camera.eye");
}

/// Issue 30, items 6 and 11: the quad checks are scale-invariant up to the documented 1e150 (at 1e77
/// the cross products of the corners overflowed, and a floor was "not a convex quad").
#[test]
#[cfg(not(feature = "f32"))]
fn quads_are_checked_alike_at_any_scale_up_to_the_limit() {
    let floor = |half: &str| {
        format!(
            "(lights: [Point(position: (0, 30, -40), color: (1, 1, 1))],
              objects: [(shape: Plane(corners: [(-{half}, -10, {half}), ({half}, -10, {half}),
                  ({half}, -10, -{half}), (-{half}, -10, -{half})]), material: ())])"
        )
    };
    for half in ["1e6", "1e77", "1e150"] {
        let scene = parse(&floor(half), "floor.ron").unwrap_or_else(|e| panic!("{half}: {e}"));
        // Its normal is found at every scale (the edges' cross product overflowed too).
        let up = whitted::math::Vec3::Y;
        let ray = whitted::math::Ray::new(whitted::math::Vec3::ZERO, -up);
        let t = scene.objects[0].shape.intersect(&ray, 0.0..f64::INFINITY);
        assert_eq!(t, Some(10.0), "{half}");
        assert_eq!(scene.objects[0].shape.normal(-10.0 * up), up, "{half}");
    }
    // A floor of moderate size fills the lower half of the view, to the horizon; one of 1e77 or
    // 1e150 looks the same (its screen outline, rounded to noise near the eye, once lost it
    // there: the lower rows were black from 1e20 up).
    let image = |half: &str| render_image(&parse(&floor(half), "floor.ron").unwrap(), small(1));
    let moderate = image("1e6").unwrap();
    let share = lit(&moderate);
    assert!((0.4..0.6).contains(&share), "{share}");
    for half in ["1e20", "1e77", "1e150"] {
        assert_eq!(lit(&image(half).unwrap()), share, "{half}");
    }
    // The refusals are the same at every scale, and name the same corner.
    let quad = |corners: [(f64, f64, f64); 4], scale: f64| {
        let corners: Vec<String> = corners
            .iter()
            .map(|(x, y, z)| format!("({:e}, {:e}, {:e})", x * scale, y * scale, z * scale))
            .collect();
        refuse_scene(&format!(
            "(objects: [(shape: Plane(corners: [{}]), material: ())])",
            corners.join(", ")
        ))
    };
    let concave = [(0., 0., -9.), (2., 0., -9.), (0.5, 0.5, -9.), (0., 2., -9.)];
    let bent = [(0., 0., -9.), (1., 0., -9.), (1., 1., -9.), (0., 1., -8.)];
    for scale in [1.0, 1e-100, 1e76, 1e149] {
        assert_says(
            &quad(concave, scale),
            &["corners", "must outline a convex quad"],
        );
        assert_says(&quad(bent, scale), &["corners[3]", "not coplanar"]);
    }
}

/// Issue 30, items 6 and 11: a vector written as a list says how a vector is written, in the file's
/// words, not the loader's type (`DVec3`).
#[test]
fn a_vector_in_brackets_is_told_how_vectors_are_written() {
    let m = refuse("center: (0, 0, -60)", "center: [0, 0, -60]");
    let at = position_of("center: (0, 0, -60)");
    let column: usize = at.split(':').nth(1).unwrap().parse().unwrap();
    let line = at.split(':').next().unwrap();
    // The parser points after `center:`.
    assert_eq!(
        m,
        format!(
            "bad.ron:{line}:{}: objects[0].shape.Sphere.center: Expected a vector `(x, y, z)`: three numbers in parentheses",
            column + "center:".len()
        )
    );
    let m = refuse("color: (1, 1, 1)", "color: [1, 1, 1]");
    assert_says(
        &m,
        &["lights[0].Point.color: Expected a colour `(r, g, b)`: three numbers in parentheses"],
    );
    let m = refuse("center: (0, 0, -60)", "center: (0, 0)");
    assert_says(
        &m,
        &["Expected a vector `(x, y, z)`: three numbers in parentheses, not 2"],
    );
    assert!(!m.contains("f64"), "{m}");
}

/// Issue 30, items 6 and 11: a name left unquoted is told that names are quoted strings.
#[test]
fn an_unquoted_name_is_told_to_quote_it() {
    let m = refuse_scene(
        "(materials: {glass: ()},
          objects: [(shape: Sphere(center: (0, 0, -9), radius: 1), material: \"glass\")])",
    );
    assert_eq!(
        m,
        "bad.ron:1:14: materials: Expected a material name in double quotes, as in `\"glass\": (...)`"
    );
    let m = refuse_scene("(objects: [(shape: Mesh(path: knot.obj), material: ())])");
    assert_says(
        &m,
        &["objects[0].shape.Mesh.path: Expected a string in double quotes"],
    );
}

/// Issue 30, items 6 and 11: a quad off its plane names the corner that is off (the one farthest
/// from the plane of the other three) and by how much, not always the first.
#[test]
fn a_corner_off_the_plane_is_named_with_its_distance() {
    let m = refuse_scene(
        "(objects: [(shape: Plane(corners: [(0, 0, -9), (1, 0, -9), (1, 1, -9), (0, 1, -8)]), material: ())])",
    );
    assert_eq!(
        m,
        "bad.ron: objects[0].shape.Plane.corners[3]: the corners are not coplanar: this one is 1 off the plane of the other three (at most 1.414e-6, 1e-6 of the quad's size, is allowed)"
    );
    let m = refuse_scene(
        "(objects: [(shape: Plane(corners: [(0, 0, -9), (4, 0, -9), (4, 4, -8.5), (0, 4, -9)]), material: ())])",
    );
    assert_says(&m, &["corners[2]", "0.5 off the plane"]);
}

/// Issue 30, items 6 and 11: a mesh or texture that is not there is named with where it was looked
/// for, in full: its path is relative to the scene file's directory, not the working one.
#[test]
fn a_missing_mesh_or_texture_says_where_it_was_looked_for() {
    let dir = common::scratch("scene-missing-files");
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    let scene = dir.join("scenes/scene.ron");
    let full = dir.canonicalize().unwrap();
    std::fs::write(
        &scene,
        "(objects: [(shape: Mesh(path: \"../meshes/knot.obj\"), material: ())])",
    )
    .unwrap();
    let m = load_file(&scene).unwrap_err().to_string();
    assert_says(
        &m,
        &[
            "scene.ron: objects[0].shape.Mesh.path: cannot read mesh \"../meshes/knot.obj\": looked for ",
            &format!("{} (", full.join("meshes/knot.obj").display()),
            "(paths are relative to the scene file's directory)",
            "No such file",
        ],
    );
    // A directory that is not there either: the path is still shown in full.
    std::fs::write(
        &scene,
        "(objects: [(shape: Sphere(center: (0, 0, -9), radius: 1), material: (), texture: \"../maps/wood.png\")])",
    )
    .unwrap();
    let m = load_file(&scene).unwrap_err().to_string();
    assert_says(
        &m,
        &[
            "objects[0].texture: cannot read texture \"../maps/wood.png\": looked for ",
            &format!("{} (", full.join("maps/wood.png").display()),
        ],
    );
}

/// Issue 30, items 6 and 11: the format document's glass is clear glass, as the example scene's is
/// (ambient and diffuse 0), and the document says why.
#[test]
fn the_format_documents_glass_is_the_example_scenes() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md"))
            .unwrap();
    let example = doc
        .split("## A complete example")
        .nth(1)
        .and_then(|rest| rest.split("```ron\n").nth(1))
        .and_then(|block| block.split("```").next())
        .unwrap();
    let documented = parse(example, "docs/scene-format.md example").unwrap();
    let shipped = load_file(&scenes_dir().join("glass.ron")).unwrap();
    // The glass sphere of each.
    let glass = &shipped.objects[2].material;
    assert_eq!(
        (glass.ambient, glass.diffuse, glass.refractivity),
        (0.0, 0.0, 0.92)
    );
    assert_eq!(&documented.objects[2].material, glass);
    let section = doc.split("#### Glass").nth(1).unwrap();
    assert!(
        section.contains("`ambient: 0` and `diffuse: 0`"),
        "{section}"
    );
}

/// Live reload watches what a scene was read from: the scene file, then each mesh and
/// texture once, as they were opened; [`whitted::scene::files_named`] lists them from a file
/// that does not load too (a mesh not saved yet).
#[test]
fn a_scene_lists_the_files_it_was_read_from() {
    let dir = common::scratch("scene-sources");
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    std::fs::write(dir.join("maps/tiny.ppm"), TINY_PPM).unwrap();
    std::fs::write(
        dir.join("quad.obj"),
        "v 0 0 -5\nv 1 0 -5\nv 1 1 -5\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    let objects = "(shape: Mesh(path: \"quad.obj\"), material: (), texture: \"maps/tiny.ppm\"),
        (shape: Sphere(center: (0, 0, -60), radius: 8), material: (), texture: \"maps/tiny.ppm\"),
        (shape: Mesh(path: \"quad.obj\"), material: ())";
    let scene = load_in(&dir, objects).unwrap_or_else(|e| panic!("{e}"));
    let expected = ["scene.ron", "quad.obj", "maps/tiny.ppm"].map(|f| dir.join(f));
    assert_eq!(scene.sources, expected);
    assert_eq!(
        whitted::scene::files_named(&dir.join("scene.ron")),
        expected
    );
    // Built in code or from text: no file.
    assert!(parse(MINIMAL, "minimal.ron").unwrap().sources.is_empty());
    // A scene that does not load still names its files.
    let err = load_in(&dir, "(shape: Mesh(path: \"later.obj\"), material: ())").unwrap_err();
    assert!(err.to_string().contains("later.obj"), "{err}");
    assert_eq!(
        whitted::scene::files_named(&dir.join("scene.ron")),
        ["scene.ron", "later.obj"].map(|f| dir.join(f))
    );
}
