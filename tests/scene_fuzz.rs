//! The scene loader never panics: 10,000 seeded mutations of the example files (truncations,
//! byte flips, swapped tokens, extreme numbers, stray brackets) must each give a scene or a typed
//! error, and every scene that loads must shade a pixel, and compute its camera path's frames,
//! without panicking.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::sync::atomic::{AtomicUsize, Ordering};
use whitted::accel::Plan;
use whitted::render::{RenderSettings, Renderer};
use whitted::scene::parse;
use whitted::trace::Tracer;
use whitted::visibility::Linear;

const FILES: [&str; 8] = [
    include_str!("../assets/scenes/default.ron"),
    include_str!("../assets/scenes/minimal.ron"),
    include_str!("../assets/scenes/spotlight.ron"),
    include_str!("../assets/scenes/glass.ron"),
    include_str!("../assets/scenes/julia.ron"),
    include_str!("../assets/scenes/many-spheres.ron"),
    ORBIT,
    KEYS,
];

/// Small scenes whose camera paths the mutations can reach (in the default scene's file the
/// orbit is one line of many).
const ORBIT: &str = "(
    camera: (eye: (0, 5, 10), look_at: (0, 0, -40), up: (0, 1, 0), fov_y_deg: 40),
    animation: Orbit(frames: 120, center: (0, 0, -60), axis: (0, 1, 0.1), turns: -1.5),
    lights: [Point(position: (-20, 30, 10), color: (1, 1, 1))],
    objects: [(shape: Sphere(center: (0, 0, -60), radius: 8), material: ())],
)";
const KEYS: &str = "(
    camera: (eye: (0, 5, 10), look_at: (0, 0, -40), up: (0, 1, 0), fov_y_deg: 40),
    animation: Keys(fps: 12, keys: [
        (time: 0, eye: (0, 0, 0), look_at: (0, 0, -40)),
        (time: 0.5, eye: (20, 5, -20), look_at: (0, 0, -60), fov_y_deg: 30),
        (time: 2.25, eye: (0, 10, -100), look_at: (0, 0, -60)),
    ]),
    lights: [Point(position: (-20, 30, 10), color: (1, 1, 1))],
    objects: [(shape: Sphere(center: (0, 0, -60), radius: 8), material: ())],
)";

const EXTREMES: [&str; 14] = [
    "1e308",
    "-1e308",
    "1e999",
    "-1e999",
    "NaN",
    "inf",
    "-inf",
    "-0",
    "0",
    "-1",
    "18446744073709551616",
    "4294967295",
    "1e-320",
    "0.0000000000000000001",
];

#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    FlipByte(usize, u8),
    SwapTokens(usize, usize),
    ExtremeNumber(usize, usize),
    Insert(usize, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = any::<usize>();
    prop_oneof![
        at.prop_map(Mutation::Truncate),
        (at, any::<u8>()).prop_map(|(i, b)| Mutation::FlipByte(i, b)),
        (at, at).prop_map(|(i, j)| Mutation::SwapTokens(i, j)),
        (at, 0..EXTREMES.len()).prop_map(|(i, k)| Mutation::ExtremeNumber(i, k)),
        (
            at,
            prop::sample::select(vec![
                "(",
                ")",
                "[",
                "]",
                "{",
                "}",
                ",",
                ":",
                "\"",
                "//",
                "/*",
                "Some(",
                "(((((((((("
            ])
        )
            .prop_map(|(i, s)| Mutation::Insert(i, s)),
    ]
}

/// Tokens: runs of identifier/number characters, or single other characters.
fn tokens(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices() {
        let word = c.is_alphanumeric() || matches!(c, '.' | '-' | '_');
        match (word, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(&text[s..i]);
                start = None;
            }
            _ => {}
        }
        if !word && !c.is_whitespace() {
            out.push(&text[i..i + c.len_utf8()]);
        }
        if !word && c.is_whitespace() {
            out.push(&text[i..i + c.len_utf8()]);
        }
    }
    if let Some(s) = start {
        out.push(&text[s..]);
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    if text.is_empty() {
        return String::new();
    }
    match *m {
        Mutation::Truncate(i) => {
            let mut cut = i % (text.len() + 1);
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_owned()
        }
        Mutation::FlipByte(i, b) => {
            let mut bytes = text.as_bytes().to_vec();
            let i = i % bytes.len();
            bytes[i] = b;
            String::from_utf8_lossy(&bytes).into_owned()
        }
        Mutation::SwapTokens(i, j) => {
            let mut t = tokens(text);
            let (i, j) = (i % t.len(), j % t.len());
            t.swap(i, j);
            t.concat()
        }
        Mutation::ExtremeNumber(i, k) => {
            let mut t = tokens(text);
            let numbers: Vec<usize> = (0..t.len())
                .filter(|&n| t[n].parse::<f64>().is_ok())
                .collect();
            if !numbers.is_empty() {
                t[numbers[i % numbers.len()]] = EXTREMES[k];
            }
            t.concat()
        }
        Mutation::Insert(i, s) => {
            let mut at = i % (text.len() + 1);
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            format!("{}{s}{}", &text[..at], &text[at..])
        }
    }
}

#[test]
fn loader_never_panics_on_10000_mutated_scene_files() {
    let config = Config {
        cases: 10_000,
        failure_persistence: None,
        ..Config::default()
    };
    // Seeded: the same 10,000 cases every run.
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let (loaded, refused) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let strategy = (0..FILES.len(), prop::collection::vec(mutation(), 1..4));
    let result = runner.run(&strategy, |(file, mutations)| {
        let text = mutations
            .iter()
            .fold(FILES[file].to_owned(), |t, m| apply(&t, m));
        match parse(&text, "fuzz.ron") {
            Ok(scene) => {
                loaded.fetch_add(1, Ordering::Relaxed);
                // A scene that loads must also shade without panicking, whatever its numbers.
                let settings = RenderSettings {
                    width: 3,
                    height: 3,
                    n: 1,
                    threads: 1,
                    ..RenderSettings::default()
                };
                // The renderer's set-up (screen tiles) and both ray queries, on the centre ray.
                Renderer::new(&scene, settings).expect("valid settings");
                let ray = scene.camera.projection(3, 3).ray(1.5, 1.5);
                let plan = Plan::new(&scene);
                Tracer::new(&scene, &plan).trace(&ray);
                Tracer::new(&scene, &Linear).trace(&ray);
                // And so must every frame of its camera path be computed, first, last and past.
                if let Some(path) = &scene.animation {
                    let last = path.frames() - 1;
                    for frame in [0, 1, last / 2, last, last.saturating_add(1), u32::MAX] {
                        let camera = path.camera(&scene.camera, frame);
                        camera.projection(3, 3).ray(1.5, 1.5);
                    }
                }
            }
            Err(e) => {
                refused.fetch_add(1, Ordering::Relaxed);
                let message = e.to_string();
                prop_assert!(message.starts_with("fuzz.ron"), "unplaced error: {message}");
                prop_assert_eq!(message.lines().count(), 1, "multi-line error: {}", message);
            }
        }
        Ok(())
    });
    let (loaded, refused) = (loaded.into_inner(), refused.into_inner());
    println!(
        "scene fuzz: {} cases, {loaded} loaded, {refused} refused",
        loaded + refused
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        loaded > 100 && refused > 1000,
        "the mutations should exercise both outcomes"
    );
}
