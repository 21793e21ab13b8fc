//! The live benchmark: `cargo bench --bench live`. What the window's frames cost against what
//! their rays cost.
//!
//! 1. Set-up: planning the scene (once per scene) and preparing a frame's camera (once per
//!    frame: projection and screen tiles), in milliseconds.
//! 2. In interleaved rounds, on 2 threads, the default scene at 1000×1000: a headless 2×2
//!    render (its M rays/s is the yardstick), `--fps-test 120 --preview-scale 1` (full
//!    resolution, 1 sample per pixel) and the same at the first-preview scale. For each
//!    `--fps-test` frame, the ratio of its time to its rays ÷ the yardstick: 1.00 means a frame
//!    costs exactly its rays at the 2×2 rate. The medians over the frames of each round, then
//!    the median of the rounds, are printed.
//!
//! `WHITTED_LIVE_SIZE=500` and `WHITTED_LIVE_FRAMES=30` make a quicker run.

mod common;

use std::sync::Arc;
use std::time::Instant;
use whitted::fps_test::{fps_test, FpsReport};
use whitted::metrics::median;
use whitted::render::{Lanes, RenderSettings, Renderer, Stage};
use whitted::scene::default_scene;

const ROUNDS: usize = 3;
const THREADS: usize = 2;

fn frames() -> u32 {
    std::env::var("WHITTED_LIVE_FRAMES")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(120)
}

/// The median over a report's frames of time ÷ (rays ÷ `rate`), `rate` in rays per second.
fn ratio_to_rays(report: &FpsReport, rate: f64) -> f64 {
    let ratios: Vec<f64> = report
        .each
        .iter()
        .map(|&(ms, rays)| ms / 1000.0 / (rays as f64 / rate))
        .collect();
    median(&ratios)
}

fn main() {
    let side = common::side_from_env("WHITTED_LIVE_SIZE");
    let frames = frames();
    let scene = Arc::new(default_scene());
    let settings = RenderSettings {
        width: side,
        height: side,
        n: 2,
        threads: THREADS,
        ..RenderSettings::default()
    };

    let mut stage = Stage::new(scene.clone(), THREADS).expect("workers");
    let plans: Vec<f64> = (0..5)
        .map(|_| {
            let start = Instant::now();
            stage.set_scene(scene.clone());
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    let cameras: Vec<f64> = (0..20)
        .map(|_| {
            let start = Instant::now();
            let renderer = stage.renderer(&scene.camera, settings).expect("settings");
            let ms = start.elapsed().as_secs_f64() * 1e3;
            drop(renderer);
            ms
        })
        .collect();
    println!("== set-up, default scene, {side}x{side}");
    println!(
        "  plan (per scene): {:.2} ms; a frame's camera (per frame): {:.2} ms (medians)",
        median(&plans),
        median(&cameras)
    );

    let headless = Renderer::new(&scene, settings).expect("settings");
    let (mut rates, mut full, mut previews) = (Vec::new(), Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..ROUNDS {
        let (_, stats) = headless.render(|_| {}).expect("render");
        let rate = stats.rays.total() as f64 / stats.seconds;
        let at_full =
            fps_test(&mut stage, side, side, frames, (Some(1), Lanes::Auto)).expect("fps-test");
        let at_preview =
            fps_test(&mut stage, side, side, frames, (None, Lanes::Auto)).expect("fps-test");
        rates.push(rate);
        full.push(ratio_to_rays(&at_full, rate));
        previews.push(ratio_to_rays(&at_preview, rate));
        last = Some((at_full, at_preview));
    }
    let (at_full, at_preview) = last.expect("at least one round");
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!(
        "== frames against their rays: default scene, {side}x{side}, {THREADS} threads, {frames} frames of the scripted orbit, {ROUNDS} interleaved rounds"
    );
    println!(
        "  headless 2x2 yardstick: {:.2} M rays/s (median; rounds {})",
        median(&rates) / 1e6,
        list(&rates.iter().map(|r| r / 1e6).collect::<Vec<_>>())
    );
    for (label, report, ratios) in [
        ("full resolution (--preview-scale 1)", &at_full, &full),
        ("first-preview scale", &at_preview, &previews),
    ] {
        println!(
            "  {label}: {}x{} rays, median frame {:.1} ms, {:.1} fps, {:.0} rays/frame, {:.2} M rays/s; frame time / (rays / yardstick): {:.3} (median of rounds {})",
            report.preview.0,
            report.preview.1,
            report.median_ms,
            report.fps(),
            report.rays_per_frame(),
            report.mrays_per_second(),
            median(ratios),
            list(ratios)
        );
    }
}
