//! The hostile-input suite's mesh case: one large OBJ file named by many objects. Each object
//! once read and built the file again: this case, fifty references to a 10⁵-triangle file,
//! peaked at 1131 MiB and took 21.6 s (the binary before the change, 2 cores). Now the file is
//! read once and every object places the same triangles and hierarchy: 58 MiB and 0.6 s, well
//! within bounds the old behaviour exceeded many times over. Run `cargo test --test hostile_mesh -- --nocapture` for the
//! figures.

mod common;

use common::bounded::{run, Limits};
use std::fmt::Write;
use std::time::Duration;

/// Rings and sides of the generated torus: 2 · 250 · 200 = 10⁵ triangles.
const RINGS: usize = 250;
const SIDES: usize = 200;

/// How many objects name the file.
const REFERENCES: usize = 50;

/// A closed torus (radii 1 and 0.35 about the y axis) of [`RINGS`] · [`SIDES`] quads, each two
/// triangles, with a normal at every vertex, as OBJ text.
fn torus_obj() -> String {
    let tau = std::f64::consts::TAU;
    let mut text = String::with_capacity(8 << 20);
    for i in 0..RINGS {
        for j in 0..SIDES {
            let (u, v) = (i as f64 / RINGS as f64 * tau, j as f64 / SIDES as f64 * tau);
            let n = [u.cos() * v.cos(), v.sin(), u.sin() * v.cos()];
            let p = [u.cos() + 0.35 * n[0], 0.35 * n[1], u.sin() + 0.35 * n[2]];
            writeln!(text, "v {:.6} {:.6} {:.6}", p[0], p[1], p[2]).unwrap();
            writeln!(text, "vn {:.6} {:.6} {:.6}", n[0], n[1], n[2]).unwrap();
        }
    }
    // 1-based, the vertex of ring i, side j; both wrap around.
    let at = |i: usize, j: usize| (i % RINGS) * SIDES + (j % SIDES) + 1;
    for i in 0..RINGS {
        for j in 0..SIDES {
            let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            writeln!(text, "f {a}//{a} {b}//{b} {c}//{c}").unwrap();
            writeln!(text, "f {a}//{a} {c}//{c} {d}//{d}").unwrap();
        }
    }
    text
}

/// A scene naming `torus.obj` [`REFERENCES`] times, each copy scaled, turned about its own
/// axis and moved to its place in a 10 × 5 grid before the camera.
fn scene() -> String {
    let mut objects = String::new();
    for k in 0..REFERENCES {
        let (x, y) = ((k % 10) as f64 * 2.4 - 10.8, (k / 10) as f64 * 2.4 - 4.8);
        let axis = [1.0, (k % 3) as f64, (k % 5) as f64 - 2.0];
        writeln!(
            objects,
            "(shape: Mesh(path: \"torus.obj\", transform: (scale: {}, rotate: (({}, {}, {}), {}), translate: ({x}, {y}, -30))), material: \"m{}\"),",
            0.8 + 0.01 * k as f64,
            axis[0],
            axis[1],
            axis[2],
            7 * k + 20,
            k % 2,
        )
        .unwrap();
    }
    format!(
        "(camera: (eye: (0, 0, 0), look_at: (0, 0, -30), fov_y_deg: 40),
          lights: [Point(position: (-10, 20, 10), color: (1, 1, 1))],
          materials: {{\"m0\": (color: (0.8, 0.4, 0.2), reflectivity: 0.3), \"m1\": (color: (0.3, 0.5, 0.9))}},
          objects: [{objects}])"
    )
}

/// Resident memory the run may peak at, MiB: four times the 58 MiB of one load of the file (its
/// text, tobj's arrays, the triangles, normals and hierarchy) and the renderer. Each further
/// load, as every reference once made, added some 22 MiB: the old behaviour peaked at 1131 MiB.
const PEAK_MIB: f64 = 250.0;

#[test]
fn fifty_objects_naming_one_large_obj_file_load_it_once() {
    let dir = common::scratch("hostile-mesh-instances");
    std::fs::write(dir.join("torus.obj"), torus_obj()).unwrap();
    std::fs::write(dir.join("scene.ron"), scene()).unwrap();
    let out = dir.join("x.png");
    let r = run(
        "50 objects naming one 10^5-triangle OBJ file",
        &[
            "--scene",
            dir.join("scene.ron").to_str().unwrap(),
            "--size",
            "64x48",
            "1",
            "-o",
            out.to_str().unwrap(),
        ],
        None,
        Limits {
            time: Duration::from_secs(20),
            memory_mib: 1536,
        },
    );
    r.ok();
    assert!(r.peak_mib < PEAK_MIB, "{:.0} MiB", r.peak_mib);
    // A few seconds, with room for a loaded machine; the old behaviour took 21.6 s.
    assert!(r.wall < Duration::from_secs(8), "{:?}", r.wall);
}
