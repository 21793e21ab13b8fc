//! Writes a (2, 3) torus knot as an OBJ file on standard output: the generator of
//! `assets/meshes/torus-knot.obj`.
//!
//! `cargo run --example torus-knot -- [RINGS SIDES] > knot.obj` (default 160 × 16: 5,120
//! triangles).

#[path = "../benches/common/knot.rs"]
mod knot;

fn main() {
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (rings, sides) = match args[..] {
        [r, s] if r >= 3 && s >= 3 => (r, s),
        [] => (160, 16),
        _ => {
            eprintln!("usage: torus-knot [RINGS SIDES], each at least 3");
            std::process::exit(2);
        }
    };
    let tube = knot::torus_knot(2, 3, 0.45, rings, sides);
    print!(
        "{}",
        tube.to_obj(&format!(
            "A (2, 3) torus knot, {rings} rings of {sides}: {} triangles, with vertex normals.\nWritten by `cargo run --example torus-knot -- {rings} {sides}`.",
            tube.triangles.len()
        ))
    );
}
