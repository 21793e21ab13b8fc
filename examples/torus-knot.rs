//! Writes a (2, 3) torus knot as an OBJ file on standard output: the generator of
//! `assets/meshes/torus-knot.obj`.
//!
//! `cargo run --example torus-knot -- [RINGS SIDES] > knot.obj` (default 160 × 16: 5,120
//! triangles). It says on stderr what it writes, and refuses to write to a terminal: run
//! without a redirect, it would fill the screen with OBJ text.

use std::io::{IsTerminal, Write};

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
    if std::io::stdout().is_terminal() {
        eprintln!(
            "torus-knot: writes an OBJ file on standard output, which is a terminal here: \
             redirect it, `cargo run --example torus-knot -- {rings} {sides} > knot.obj`"
        );
        std::process::exit(2);
    }
    let tube = knot::torus_knot(2, 3, 0.45, rings, sides);
    let triangles = tube.triangles.len();
    eprintln!(
        "torus-knot: writing a (2, 3) torus knot, {rings} rings of {sides} sides ({triangles} \
         triangles), as OBJ on standard output"
    );
    let obj = tube.to_obj(&format!(
        "A (2, 3) torus knot, {rings} rings of {sides}: {triangles} triangles, with vertex normals.\nWritten by `cargo run --example torus-knot -- {rings} {sides}`.",
    ));
    // A closed pipe (`| head`) is not worth a panic.
    let _ = std::io::stdout().lock().write_all(obj.as_bytes());
}
