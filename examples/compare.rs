//! Compares two PNG images with the metrics of `whitted::metrics`:
//! `cargo run --release --example compare -- IMAGE.png REFERENCE.png`.

use anyhow::{bail, Context, Result};
use std::io::Write;
use whitted::render::Image;

fn read(path: &str) -> Result<Image> {
    let img = image::open(path)
        .with_context(|| format!("cannot read '{path}'"))?
        .to_rgb8();
    Ok(Image {
        width: img.width(),
        height: img.height(),
        pixels: img.into_raw(),
    })
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [image, reference] = args.as_slice() else {
        bail!("usage: compare IMAGE.png REFERENCE.png");
    };
    let (image, reference) = (read(image)?, read(reference)?);
    let e = whitted::metrics::compare(&image, &reference)?;
    // writeln! on a locked stdout, not println!: a reader that stops early (`| head -1`) is
    // not an error worth a panic.
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "rmse {:.6}  psnr {:.2} dB  max {:.4}  p99.9 {:.4}  over 4/255 {:.5}",
        e.rmse, e.psnr_db, e.max_err, e.p999_err, e.frac_over_4
    );
    // Where the worst pixels are: the first thing to look at when an error is too large.
    let mut worst: Vec<(u8, usize)> = image
        .pixels
        .chunks_exact(3)
        .zip(reference.pixels.chunks_exact(3))
        .map(|(a, b)| (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0))
        .enumerate()
        .map(|(i, d)| (d, i))
        .collect();
    worst.sort_unstable_by(|a, b| b.cmp(a));
    for (d, i) in worst.iter().take(8) {
        let (x, y) = (i % image.width as usize, i / image.width as usize);
        if writeln!(out, "  ({x}, {y}) off by {d}/255").is_err() {
            break;
        }
    }
    Ok(())
}
