//! Triangle meshes: known-answer hits and normals, watertightness along shared edges and at
//! shared vertices, the closed-mesh test, the OBJ loader's errors (file and line), and the
//! example mesh scene against its golden image.

mod common;

use std::path::{Path, PathBuf};
use whitted::math::{Ray, Real, Similarity, Vec3};
use whitted::render::{render_image, RenderSettings};
use whitted::scene::{load_file, parse, parse_in, SceneError};
use whitted::shape::{Mesh, Shape};

fn knot() -> Mesh {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/torus-knot.obj");
    whitted::scene::obj::load(&path, &Similarity::IDENTITY, 1e150).expect("the asset loads")
}

/// A small deterministic generator of numbers in [0, 1).
fn random(seed: u64) -> impl FnMut() -> Real {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as Real / (1u64 << 53) as Real
    }
}

#[test]
fn a_triangle_is_hit_where_the_plane_is_and_only_inside_its_edges() {
    let tri = [
        Vec3::new(0.0, 0.0, -5.0),
        Vec3::new(4.0, 0.0, -5.0),
        Vec3::new(0.0, 4.0, -5.0),
    ];
    let mesh = Mesh::new(vec![tri], None).unwrap();
    // Straight down the z axis onto (1, 1): t = 5 from the origin plane.
    let hit = |x: Real, y: Real| {
        mesh.intersect(
            &Ray::new(Vec3::new(x, y, 0.0), -Vec3::Z),
            0.0..Real::INFINITY,
        )
    };
    assert_eq!(hit(1.0, 1.0), Some(5.0));
    assert_eq!(hit(1.9, 2.0), Some(5.0));
    assert_eq!(hit(2.1, 2.0), None, "past the hypotenuse");
    assert_eq!(hit(-0.1, 1.0), None, "past the edge on x = 0");
    // Obliquely: from (0, 0, 5) towards (1, 1, -5), 10 units of z, so t = |d| = √102.
    let d = Vec3::new(1.0, 1.0, -10.0);
    let t = mesh.intersect(
        &Ray::new(Vec3::new(0.0, 0.0, 5.0), d.normalize()),
        0.0..Real::INFINITY,
    );
    assert!((t.unwrap() - d.length()).abs() < 1e-12);
    // Behind the origin and beyond the range: none.
    assert_eq!(
        mesh.intersect(
            &Ray::new(Vec3::new(1.0, 1.0, -6.0), -Vec3::Z),
            0.0..Real::INFINITY
        ),
        None
    );
    assert_eq!(
        mesh.intersect(&Ray::new(Vec3::new(1.0, 1.0, 0.0), -Vec3::Z), 0.0..4.9),
        None
    );
    // Its normal follows the winding (counter-clockwise from +z): +z, from either side.
    let ray = Ray::new(Vec3::new(1.0, 1.0, -10.0), Vec3::Z);
    let t = mesh.intersect(&ray, 0.0..Real::INFINITY).unwrap();
    assert_eq!(mesh.normal_at(&ray, t, ray.at(t)), Vec3::Z);
    assert!(!mesh.encloses_volume(), "one triangle bounds nothing");
}

#[test]
fn vertex_normals_are_interpolated_and_kept_on_the_triangles_side() {
    let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let normals = [
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::new(-1.0, 0.0, 1.0),
        Vec3::new(0.0, 0.0, 1.0),
    ];
    let mesh = Mesh::new(vec![tri], Some(vec![normals])).unwrap();
    assert!(mesh.is_smooth());
    let at = |x: Real, y: Real| {
        let ray = Ray::new(Vec3::new(x, y, 3.0), -Vec3::Z);
        let t = mesh.intersect(&ray, 0.0..Real::INFINITY).unwrap();
        mesh.normal_at(&ray, t, ray.at(t))
    };
    // At a corner, its own normal (unit length).
    let corner = at(1e-9, 1e-9);
    assert!(
        (corner - normals[0].normalize()).length() < 1e-6,
        "{corner}"
    );
    // At the centroid, the mean of the three (each of unit length first): (0, 0, 1).
    let centre = at(1.0 / 3.0, 1.0 / 3.0);
    assert!((centre - Vec3::Z).length() < 1e-9, "{centre}");
    // Normals that turn past the surface give way to the triangle's own.
    let wild = [Vec3::new(0.0, 0.0, -1.0); 3];
    let mesh = Mesh::new(vec![tri], Some(vec![wild])).unwrap();
    let ray = Ray::new(Vec3::new(0.2, 0.2, 3.0), -Vec3::Z);
    let t = mesh.intersect(&ray, 0.0..Real::INFINITY).unwrap();
    assert_eq!(mesh.normal_at(&ray, t, ray.at(t)), Vec3::Z);
}

#[test]
fn rays_through_a_shared_edge_or_vertex_always_hit() {
    let mut next = random(0x51ed_2701_a5a5_0001);
    // A skewed quad split along its diagonal, and a fan of eight triangles about one vertex,
    // at awkward coordinates.
    let (a, b, c, d) = (
        Vec3::new(0.1, 0.3, -7.3),
        Vec3::new(3.7, 0.2, -7.1),
        Vec3::new(3.3, 2.9, -6.7),
        Vec3::new(0.3, 3.1, -7.0),
    );
    let quad = Mesh::new(vec![[a, b, c], [a, c, d]], None).unwrap();
    let hub = Vec3::new(1.234_567_891, -0.987_654_321, -5.555_555_5);
    let ring: Vec<Vec3> = (0..8)
        .map(|k| {
            let angle = k as Real * std::f64::consts::TAU as Real / 8.0;
            hub + Vec3::new(angle.cos(), angle.sin(), 0.1 * angle.sin())
        })
        .collect();
    let fan = Mesh::new(
        (0..8).map(|k| [hub, ring[k], ring[(k + 1) % 8]]).collect(),
        None,
    )
    .unwrap();
    let mut rays = 0;
    for _ in 0..20_000 {
        let origin = Vec3::new(next() * 6.0 - 1.0, next() * 6.0 - 1.0, 2.0 + next() * 5.0);
        // A point on the shared diagonal, as rounding puts it: the ray aims exactly there.
        let on_edge = a.lerp(c, next());
        let ray = Ray::new(origin, (on_edge - origin).normalize());
        assert!(
            quad.intersect(&ray, 0.0..Real::INFINITY).is_some(),
            "slipped through the diagonal at {on_edge}"
        );
        let ray = Ray::new(origin, (hub - origin).normalize());
        assert!(
            fan.intersect(&ray, 0.0..Real::INFINITY).is_some(),
            "slipped through the hub"
        );
        rays += 2;
    }
    assert_eq!(rays, 40_000);
}

/// How many times `ray` crosses the mesh: hit after hit, each search starting just past the
/// last hit's `t`. A ray through an edge may meet both triangles there, their `t` a few ulps
/// apart (each from its own plane): hits that close count as one crossing.
fn crossings(mesh: &Mesh, ray: &Ray) -> usize {
    let (mut count, mut hits) = (0, 0);
    let mut last = Real::NEG_INFINITY;
    while let Some(t) = mesh.intersect(ray, last.max(0.0)..Real::INFINITY) {
        if t - last > 1e-9 * t {
            count += 1;
        }
        last = t;
        hits += 1;
        assert!(hits < 1000, "stuck at t = {t}");
    }
    count
}

#[test]
fn a_closed_mesh_is_crossed_an_even_number_of_times_even_through_its_edges() {
    let knot = knot();
    assert!(knot.is_closed() && knot.encloses_volume() && knot.is_smooth());
    assert_eq!(knot.len(), 5120);
    // Rays from far outside aimed exactly at corners and along edges of the triangles: a ray
    // that slipped through between two triangles would cross an odd number of times.
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/torus-knot.obj"),
    )
    .unwrap();
    let read = |prefix: &str| -> Vec<Vec3> {
        text.lines()
            .filter_map(|l| l.strip_prefix(prefix))
            .map(|l| {
                let v: Vec<Real> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
                Vec3::new(v[0], v[1], v[2])
            })
            .collect()
    };
    // The generator writes a normal per vertex, in the same order.
    let (vertices, normals) = (read("v "), read("vn "));
    assert_eq!(vertices.len(), normals.len());
    let mut next = random(0x0dd_c0de_1234_5678);
    let (mut hits, mut total) = (0, 0);
    for k in 0..4000 {
        let (i, j) = (k * 7 % vertices.len(), (k * 7 + 1) % vertices.len());
        // A vertex, or a point on the edge to the next vertex of its ring.
        let s = if k % 2 == 0 { 0.0 } else { next() };
        let target = vertices[i].lerp(vertices[j], s);
        // From outside, within 45° of the outward normal there, so that the line goes into
        // the solid at the target, not along its surface.
        let out = normals[i].lerp(normals[j], s).normalize();
        let wobble = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5);
        let from = target + (out + wobble - out * wobble.dot(out)).normalize() * 20.0;
        let ray = Ray::new(from, (target - from).normalize());
        let n = crossings(&knot, &ray);
        assert!(n.is_multiple_of(2), "ray {k} at {target} crossed {n} times");
        hits += usize::from(n > 0);
        total += 1;
    }
    assert_eq!(hits, total, "every ray aimed at the surface meets it");
    // An open mesh is not closed: the knot without its last triangle.
    let open = Mesh::new(
        vec![
            [Vec3::ZERO, Vec3::X, Vec3::Y],
            [Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        ],
        None,
    )
    .unwrap();
    assert!(!open.is_closed());
}

#[test]
fn a_moved_mesh_is_hit_where_the_moved_ray_hits_it() {
    let knot = knot();
    let by = Similarity::translation(Vec3::new(3.0, -2.0, 7.0)).after(
        &Similarity::rotation(Vec3::new(1.0, 2.0, 0.5), 0.7).after(&Similarity::scaling(2.5)),
    );
    let moved = knot.transformed(&by);
    let mut next = random(42);
    let mut checked = 0;
    for _ in 0..500 {
        let from = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize() * 10.0;
        let to = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 2.0;
        let ray = Ray::new(from, (to - from).normalize());
        let image = Ray::new(by.point(ray.origin), by.vector(ray.dir));
        let (a, b) = (
            knot.intersect(&ray, 0.0..Real::INFINITY),
            moved.intersect(&image, 0.0..Real::INFINITY),
        );
        match (a, b) {
            (Some(a), Some(b)) => {
                assert!((b - 2.5 * a).abs() < 1e-9 * b, "t {a} -> {b}");
                let (na, nb) = (
                    knot.normal_at(&ray, a, ray.at(a)),
                    moved.normal_at(&image, b, image.at(b)),
                );
                assert!((by.vector(na) - nb).length() < 1e-9);
                checked += 1;
            }
            (None, None) => {}
            (a, b) => panic!("{a:?} vs {b:?}"),
        }
    }
    assert!(checked > 100, "{checked}");
}

/// A scratch directory for scene and OBJ files.
fn scratch(name: &str) -> PathBuf {
    let dir = common::artifact_dir().join(format!("mesh-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scene_with_mesh(obj: &str) -> String {
    format!(
        "(lights: [Point(position: (0, 10, 0), color: (1, 1, 1))], objects: [(shape: Mesh(path: \"{obj}\"), material: ())])"
    )
}

fn load_error(dir: &Path, obj_text: &str) -> String {
    std::fs::write(dir.join("m.obj"), obj_text).unwrap();
    std::fs::write(dir.join("s.ron"), scene_with_mesh("m.obj")).unwrap();
    match load_file(&dir.join("s.ron")) {
        Ok(_) => panic!("loaded:\n{obj_text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn obj_errors_name_the_scene_field_the_obj_file_and_its_line() {
    let dir = scratch("errors");
    let obj = dir.join("m.obj").display().to_string();
    let e = load_error(&dir, "v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2 3\n");
    assert!(
        e.contains("objects[0].shape.Mesh.path")
            && e.contains(&format!("{obj}:3: cannot read a vertex position")),
        "{e}"
    );
    let e = load_error(
        &dir,
        "# a comment\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n",
    );
    assert!(
        e.contains(&format!("{obj}:6: a face names a vertex")),
        "{e}"
    );
    let e = load_error(&dir, "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    assert!(e.contains("has no triangles"), "{e}");
    let e = load_error(&dir, "v 0 0 0\nv 1 0 0\nv 0 1e200 0\nf 1 2 3\n");
    assert!(e.contains("at most"), "{e}");
    // A file that is not there: its path, as the scene names it from the scene's directory.
    std::fs::write(dir.join("s.ron"), scene_with_mesh("missing.obj")).unwrap();
    let e = load_file(&dir.join("s.ron")).unwrap_err().to_string();
    assert!(
        e.contains(&dir.join("missing.obj").display().to_string()),
        "{e}"
    );
    // A transform that is not a similarity of positive scale.
    let bad = "(objects: [(shape: Mesh(path: \"m.obj\", transform: (scale: 0)), material: ())])";
    let e = parse_in(bad, "s.ron", &dir).unwrap_err().to_string();
    assert!(
        e.contains("objects[0].shape.Mesh.transform.scale") && e.contains("positive"),
        "the field, not the mesh file, is named: {e}"
    );
    let e = parse(
        "(objects: [(shape: Mesh(path: \"m.obj\", transform: (turn: 3)), material: ())])",
        "s.ron",
    )
    .unwrap_err();
    assert!(matches!(e, SceneError::Parse { line: 1, .. }), "{e}");
}

#[test]
fn a_mesh_path_is_found_from_the_scene_files_directory() {
    let dir = scratch("relative");
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(
        dir.join("models/t.obj"),
        "v 0 0 -5\nv 1 0 -5\nv 0 1 -5\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(dir.join("s.ron"), scene_with_mesh("models/t.obj")).unwrap();
    let scene = load_file(&dir.join("s.ron")).expect("found beside the scene");
    assert_eq!(scene.objects.len(), 1);
    // The same text parsed from elsewhere does not find it.
    assert!(parse(&scene_with_mesh("models/t.obj"), "-").is_err());
}

/// The example mesh scene (two torus knots, copper and glass): 200×200, 2×2 samples. Tolerance
/// PSNR ≥ 50 dB and no channel off by more than 8 steps, as the default scene's golden.
#[test]
fn the_mesh_scene_matches_its_golden_image() {
    let scene =
        load_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/mesh.ron")).unwrap();
    let settings = RenderSettings {
        width: 200,
        height: 200,
        n: 2,
        ..RenderSettings::default()
    };
    let image = render_image(&scene, settings).unwrap();
    common::check_snapshot("mesh_200", &image, 50.0, 8);
}

/// A unit square at z = −5 from two triangles, its `vt` the corners' (x, y) (OBJ's v runs up).
const SQUARE_WITH_VT: &str = "v 0 0 -5\nv 1 0 -5\nv 1 1 -5\nv 0 1 -5\n\
    vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";

#[test]
fn a_mesh_interpolates_its_vt_and_keeps_them_when_moved() {
    let dir = scratch("uv");
    std::fs::write(dir.join("square.obj"), SQUARE_WITH_VT).unwrap();
    let mesh =
        whitted::scene::obj::load(&dir.join("square.obj"), &Similarity::IDENTITY, 1e150).unwrap();
    assert!(mesh.has_uvs());
    let by = Similarity::translation(Vec3::new(3.0, -7.0, 11.0))
        .after(&Similarity::rotation(Vec3::new(0.3, 1.0, -0.2), 0.9))
        .after(&Similarity::scaling(2.5));
    let moved = mesh.transformed(&by);
    for (x, y) in [(0.25, 0.5), (0.7, 0.1), (0.1, 0.9), (0.5, 0.5)] {
        let ray = Ray::new(Vec3::new(x, y, 0.0), -Vec3::Z);
        let t = mesh.intersect(&ray, 0.0..Real::INFINITY).unwrap();
        let footprint = whitted::texture::Footprint {
            dpdx: Vec3::new(0.01, 0.0, 0.0),
            dpdy: Vec3::new(0.0, 0.02, 0.0),
        };
        let uv = mesh
            .texture_uv(&ray, t, ray.at(t), Some(&footprint))
            .unwrap();
        // u is x; v, an image's, runs down: 1 − y.
        assert!(
            (uv.u - x).abs() < 1e-12 && (uv.v - (1.0 - y)).abs() < 1e-12,
            "{uv:?}"
        );
        // The uv gradient: x moves u, y moves v the other way.
        let close = |a: [Real; 2], b: [Real; 2]| (a[0] - b[0]).abs() + (a[1] - b[1]).abs() < 1e-12;
        assert!(
            close(uv.dx, [0.01, 0.0]) && close(uv.dy, [0.0, -0.02]),
            "{uv:?}"
        );
        let there = Ray::new(by.point(ray.origin), by.vector(ray.dir));
        let t = moved.intersect(&there, 0.0..Real::INFINITY).unwrap();
        let uv_moved = moved.texture_uv(&there, t, there.at(t), None).unwrap();
        assert!((uv_moved.u - uv.u).abs() < 1e-9 && (uv_moved.v - uv.v).abs() < 1e-9);
    }
    // A mesh without vt has no coordinates; a texture on it is refused, naming the file.
    assert!(knot()
        .texture_uv(&Ray::new(Vec3::ZERO, -Vec3::Z), 1.0, Vec3::ZERO, None)
        .is_none());
    std::fs::write(dir.join("tiny.ppm"), b"P6\n1 1\n255\n\x80\x80\x80").unwrap();
    let knot_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/torus-knot.obj");
    for (obj, ok) in [(dir.join("square.obj"), true), (knot_path, false)] {
        let text = format!(
            "(objects: [(shape: Mesh(path: \"{}\"), material: (), texture: \"tiny.ppm\")])",
            obj.display()
        );
        std::fs::write(dir.join("s.ron"), text).unwrap();
        match load_file(&dir.join("s.ron")) {
            Ok(scene) => assert!(ok && scene.objects[0].is_textured()),
            Err(e) => {
                let e = e.to_string();
                assert!(!ok, "{e}");
                assert!(
                    e.contains("objects[0].texture: the mesh ")
                        && e.contains("torus-knot.obj has no texture coordinates"),
                    "{e}"
                );
            }
        }
    }
}
