//! Renders the report's three figures from the built-in scene into `assets/report/` (or the
//! directory given): `cargo run --release --example report-figures [-- DIR]`.
//!
//! - Figure 1, the final output: 1000×1000 at the default 2×2 supersampling.
//! - Figure 2, the tinted shadow: the opaque red sphere's ordinary shadow beside the
//!   transparent green sphere's green one. `figure2.png` is the band of Figure 1 that holds
//!   both, at the report's framing; the green tint is faint there, so `figure2-closeup.png` shows
//!   the same two spheres from a camera low over the floor, where it is plain.
//! - Figure 3, anti-aliasing: no anti-aliasing, 2×2 and 8×8, each 200×200 screen quads as the
//!   report says, side by side in one image with a white gap between.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use whitted::camera::Camera;
use whitted::image::Image;
use whitted::math::Vec3;
use whitted::render::{render_image, RenderSettings};
use whitted::scene::default_scene;

/// Figure 1's size: the report's 1000×1000 window.
const FIGURE_1: u32 = 1000;
/// The rows of Figure 1 that Figure 2 keeps: the band from above the spheres to below their
/// shadows. With the course camera (a 20×20 view plane 40 units away) a point (x, y, z) lands at
/// pixel row 500 − 2000·y/(−z): the green sphere's top at 596, the shadows' far edges near 860.
const FIGURE_2_ROWS: (u32, u32) = (580, 880);
/// Each panel of Figure 3.
const FIGURE_3_SIDE: u32 = 200;
/// The white gap between Figure 3's panels.
const GAP: u32 = 4;

fn settings(width: u32, height: u32, n: u32) -> RenderSettings {
    RenderSettings {
        width,
        height,
        n,
        ..RenderSettings::default()
    }
}

/// Rows `from..to` of `image`.
fn rows(image: &Image, (from, to): (u32, u32)) -> Image {
    let stride = image.width as usize * 3;
    Image {
        width: image.width,
        height: to - from,
        pixels: image.pixels[from as usize * stride..to as usize * stride].to_vec(),
    }
}

/// `panels` left to right, `GAP` white pixels between them; all of one height.
fn side_by_side(panels: &[Image]) -> Image {
    let height = panels[0].height;
    let width = panels.iter().map(|p| p.width).sum::<u32>() + GAP * (panels.len() as u32 - 1);
    let mut pixels = Vec::with_capacity(width as usize * height as usize * 3);
    for y in 0..height as usize {
        for (i, panel) in panels.iter().enumerate() {
            if i > 0 {
                pixels.extend(std::iter::repeat_n(255, GAP as usize * 3));
            }
            let stride = panel.width as usize * 3;
            pixels.extend_from_slice(&panel.pixels[y * stride..(y + 1) * stride]);
        }
    }
    Image {
        width,
        height,
        pixels,
    }
}

fn write(dir: &Path, name: &str, image: &Image) -> Result<()> {
    let path = dir.join(name);
    whitted::output::write_png(&path, image)
        .map_err(|e| anyhow::anyhow!(whitted::error_chain::chain(&e)))?;
    println!("{} ({}x{})", path.display(), image.width, image.height);
    Ok(())
}

fn main() -> Result<()> {
    let dir = match std::env::args_os().nth(1) {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/report"),
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let scene = default_scene();

    let figure_1 = render_image(&scene, settings(FIGURE_1, FIGURE_1, 2))?;
    write(&dir, "figure1.png", &figure_1)?;

    write(&dir, "figure2.png", &rows(&figure_1, FIGURE_2_ROWS))?;
    // Low over the floor between the red sphere (−17, −11, −95) and the green one
    // (16, −10, −105), looking down at the floor between them and their shadows.
    let mut closeup = default_scene();
    closeup.camera = Camera {
        eye: Vec3::new(0.0, 25.0, -55.0),
        look_at: Vec3::new(0.0, -15.0, -105.0),
        up: Vec3::Y,
        fov_y_deg: 28.0,
    };
    write(
        &dir,
        "figure2-closeup.png",
        &render_image(&closeup, settings(1000, 500, 4))?,
    )?;

    let panels = [1, 2, 8]
        .map(|n| render_image(&scene, settings(FIGURE_3_SIDE, FIGURE_3_SIDE, n)))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    write(&dir, "figure3.png", &side_by_side(&panels))?;
    Ok(())
}
