//! A (p, q) torus knot as a closed tube of triangles with a normal at every vertex: the mesh
//! of `assets/meshes/torus-knot.obj` (`cargo run --example torus-knot`) and of the scale
//! benchmark's mesh scenes. Plain `f64`, so that it needs nothing of the library.

// Each includer uses part of it.
#![allow(dead_code)]

/// Vertex positions, their unit normals, and triangles (corner indices, counter-clockwise seen
/// from outside).
pub struct Tube {
    pub positions: Vec<[f64; 3]>,
    pub normals: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

/// The knot winding `p` times around the torus's axis and `q` times through its hole, with
/// a tube of radius `tube` (the torus's radii are 2 and 1), `rings` rings of `sides` vertices:
/// 2 · rings · sides triangles.
pub fn torus_knot(p: u32, q: u32, tube: f64, rings: u32, sides: u32) -> Tube {
    let curve = |t: f64| {
        let r = 2.0 + (q as f64 * t).cos();
        [
            r * (p as f64 * t).cos(),
            (q as f64 * t).sin(),
            r * (p as f64 * t).sin(),
        ]
    };
    let tau = std::f64::consts::TAU;
    let (mut positions, mut normals) = (Vec::new(), Vec::new());
    for i in 0..rings {
        let t = tau * i as f64 / rings as f64;
        let h = 1e-4;
        let (before, at, after) = (curve(t - h), curve(t), curve(t + h));
        let tangent = unit(sub(after, before));
        // The curve bends towards its curvature vector, never zero on a torus knot.
        let bend = sub(sub(after, at), sub(at, before));
        let n = unit(cross(cross(tangent, bend), tangent));
        let b = cross(tangent, n);
        for j in 0..sides {
            let phi = tau * j as f64 / sides as f64;
            let (s, c) = phi.sin_cos();
            let normal = [
                c * n[0] + s * b[0],
                c * n[1] + s * b[1],
                c * n[2] + s * b[2],
            ];
            positions.push([
                at[0] + tube * normal[0],
                at[1] + tube * normal[1],
                at[2] + tube * normal[2],
            ]);
            normals.push(normal);
        }
    }
    let index = |i: u32, j: u32| (i % rings) * sides + (j % sides);
    let mut triangles = Vec::new();
    for i in 0..rings {
        for j in 0..sides {
            let (a, b, c, d) = (
                index(i, j),
                index(i + 1, j),
                index(i + 1, j + 1),
                index(i, j + 1),
            );
            // Around the tube then along it: counter-clockwise seen from outside.
            triangles.push([a, d, c]);
            triangles.push([a, c, b]);
        }
    }
    Tube {
        positions,
        normals,
        triangles,
    }
}

impl Tube {
    /// The tube as a Wavefront OBJ file, `header` as its first comment lines.
    pub fn to_obj(&self, header: &str) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        for line in header.lines() {
            let _ = writeln!(s, "# {line}");
        }
        for p in &self.positions {
            let _ = writeln!(s, "v {:.6} {:.6} {:.6}", p[0], p[1], p[2]);
        }
        for n in &self.normals {
            let _ = writeln!(s, "vn {:.6} {:.6} {:.6}", n[0], n[1], n[2]);
        }
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| i + 1);
            let _ = writeln!(s, "f {a}//{a} {b}//{b} {c}//{c}");
        }
        s
    }
}
