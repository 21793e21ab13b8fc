//! Writes the example textures under `assets/textures/`, made procedurally (nothing is
//! downloaded): `planet.png`, a 512 × 256 equirectangular world of noise continents, ice caps
//! and a 30° graticule, and `grid.png`, a 256 × 256 labelled grid. Each carries a red "F" near
//! its top left or on its prime meridian, a letter that reads wrongly when mirrored or turned,
//! to check how a renderer puts the image on a surface.
//!
//! `cargo run --example make-textures` (the files are committed; run it only to change them).

use std::f64::consts::PI;
use std::path::Path;

/// The letter F, 5 × 7, top row first.
const F: [&str; 7] = [
    "#####", "#....", "#....", "####.", "#....", "#....", "#....",
];

/// Whether (x, y), in glyph cells from the glyph's top-left, is inked.
fn f_glyph(x: f64, y: f64) -> bool {
    if !(0.0..5.0).contains(&x) || !(0.0..7.0).contains(&y) {
        return false;
    }
    F[y as usize].as_bytes()[x as usize] == b'#'
}

/// A hash of a lattice point to [0, 1).
fn hash(x: i64, y: i64, z: i64) -> f64 {
    let mut h = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (z as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
    h ^= h >> 33;
    h = h.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
    h ^= h >> 33;
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// Value noise in 3D, smoothly interpolated: taken on the unit sphere, it has no seam at the
/// image's left and right edges and no pinch at the poles.
fn noise(p: [f64; 3]) -> f64 {
    let cell = p.map(|c| c.floor());
    let f = [0, 1, 2].map(|k| {
        let t = p[k] - cell[k];
        t * t * (3.0 - 2.0 * t)
    });
    let (x, y, z) = (cell[0] as i64, cell[1] as i64, cell[2] as i64);
    let mut sum = 0.0;
    for corner in 0..8 {
        let (dx, dy, dz) = (corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
        let weight = [dx, dy, dz]
            .iter()
            .zip(f)
            .map(|(&d, t)| if d == 1 { t } else { 1.0 - t })
            .product::<f64>();
        sum += weight * hash(x + dx, y + dy, z + dz);
    }
    sum
}

fn fbm(p: [f64; 3]) -> f64 {
    (0..5)
        .map(|octave| {
            let k = (1 << octave) as f64;
            noise(p.map(|c| c * k * 2.0 + 17.0)) / k
        })
        .sum::<f64>()
        / 1.9375
}

fn planet() -> image::RgbImage {
    let (w, h) = (512u32, 256u32);
    image::RgbImage::from_fn(w, h, |x, y| {
        // Texel centres: u = (x + ½)/w, v = (y + ½)/h; longitude 0 at u = ½.
        let (u, v) = ((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
        let (lon, polar) = ((u - 0.5) * 2.0 * PI, v * PI);
        let lat_deg = 90.0 - polar.to_degrees();
        let lon_deg = lon.to_degrees();
        // The direction the renderer's sphere gives this (u, v): x = sin θ sin φ, z = sin θ cos φ.
        let d = [
            polar.sin() * lon.sin(),
            polar.cos(),
            polar.sin() * lon.cos(),
        ];
        // An upright F on the prime meridian, 10°–45° N, 25° wide.
        if f_glyph((lon_deg + 12.5) / 5.0, (45.0 - lat_deg) / 5.0) {
            return image::Rgb([220, 30, 30]);
        }
        let on_line = |deg: f64, step: f64, width: f64| {
            let r = deg.rem_euclid(step);
            r < width || r > step - width
        };
        if on_line(lat_deg, 30.0, 0.35) || on_line(lon_deg, 30.0, 0.35 / polar.sin().max(0.6)) {
            return image::Rgb([250, 230, 120]);
        }
        let height = fbm(d);
        let ice = lat_deg.abs() > 72.0 - 6.0 * noise(d.map(|c| c * 9.0));
        let rgb = if ice {
            [235, 240, 245]
        } else if height < 0.50 {
            [20, 50, 120]
        } else if height < 0.53 {
            [40, 90, 160]
        } else if height < 0.6 {
            [60, 130, 50]
        } else if height < 0.68 {
            [120, 120, 60]
        } else {
            [150, 110, 80]
        };
        image::Rgb(rgb)
    })
}

fn grid() -> image::RgbImage {
    let size = 256u32;
    let cells = 8.0;
    image::RgbImage::from_fn(size, size, |x, y| {
        let (u, v) = (
            (x as f64 + 0.5) / size as f64,
            (y as f64 + 0.5) / size as f64,
        );
        // An F over the top-left 2 × 2 cells (64 × 64 texels), 8 texels a glyph cell.
        if f_glyph((x as f64 - 10.0) / 8.0, (y as f64 - 4.0) / 8.0) {
            return image::Rgb([220, 30, 30]);
        }
        let (cu, cv) = (u * cells, v * cells);
        let line = |c: f64| {
            let r = c.fract();
            !(0.04..=0.96).contains(&r)
        };
        if line(cu) || line(cv) {
            return image::Rgb([30, 30, 30]);
        }
        // Red grows to the right, green downwards, blue on alternate cells: where a cell sits
        // is told by its colour.
        let (i, j) = (cu.floor(), cv.floor());
        let blue = if (i + j) as i64 % 2 == 0 { 200 } else { 90 };
        image::Rgb([
            (40.0 + 200.0 * i / 7.0) as u8,
            (40.0 + 200.0 * j / 7.0) as u8,
            blue,
        ])
    })
}

fn main() -> Result<(), image::ImageError> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/textures");
    std::fs::create_dir_all(&dir)?;
    for (name, image) in [("planet.png", planet()), ("grid.png", grid())] {
        let path = dir.join(name);
        image.save(&path)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
