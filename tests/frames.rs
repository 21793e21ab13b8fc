//! Animation on the command line: `--frames A..B` writes each frame of the scene's camera
//! path to its numbered file, the same bytes as `--frame K` one by one; reruns skip finished
//! frames; a scene without a path, a range past its end and a name without a number are
//! refused before anything renders.

mod common;

use std::path::Path;

fn orbit() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes/default-orbit.ron")
        .display()
        .to_string()
}

fn run(args: &[&str]) -> std::process::Output {
    let out = common::whitted(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn a_range_of_frames_is_each_frame_rendered_alone() {
    let dir = common::scratch("frames-range");
    let scene = orbit();
    let pattern = dir.join("f-%03d.png");
    let common = ["2", "--scene", &scene, "--size", "48x36", "--adaptive"];
    let out = run(&[
        &common[..],
        &["--frames", "2..5", "-o", pattern.to_str().unwrap()],
    ]
    .concat());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("rendered 4 frames of 2..5 in"), "{stdout}");
    assert_eq!(
        common::names(&dir),
        ["f-002.png", "f-003.png", "f-004.png", "f-005.png"]
    );
    let mut frames = Vec::new();
    for k in 2..=5 {
        let one = dir.join(format!("one-{k}.png"));
        let k = k.to_string();
        run(&[&common[..], &["--frame", &k, "-o", one.to_str().unwrap()]].concat());
        let bytes = std::fs::read(&one).unwrap();
        assert_eq!(
            bytes,
            std::fs::read(dir.join(format!("f-00{k}.png"))).unwrap(),
            "frame {k}"
        );
        frames.push(bytes);
    }
    frames.dedup();
    assert_eq!(frames.len(), 4, "the camera moves from frame to frame");

    // A rerun skips what is there and renders what is missing.
    std::fs::remove_file(dir.join("f-004.png")).unwrap();
    let again = run(&[
        &common[..],
        &[
            "--frames",
            "2..5",
            "-o",
            pattern.to_str().unwrap(),
            "--skip-existing",
        ],
    ]
    .concat());
    let stdout = String::from_utf8_lossy(&again.stdout);
    assert!(
        stdout.contains("rendered 1 frame of 2..5, 3 skipped (already rendered)"),
        "{stdout}"
    );
    assert_eq!(std::fs::read(dir.join("f-004.png")).unwrap(), frames[2]);
}

#[test]
fn frame_zero_of_an_orbit_is_the_scene_s_own_camera() {
    let dir = common::scratch("frames-zero");
    let scene = orbit();
    let (still, zero) = (dir.join("still.png"), dir.join("zero.png"));
    let size = ["--scene", &scene, "--size", "40x30"];
    run(&[&size[..], &["-o", still.to_str().unwrap()]].concat());
    run(&[&size[..], &["--frame", "0", "-o", zero.to_str().unwrap()]].concat());
    // The pixels agree; the files differ only in the frame their records name.
    let (a, b) = (common::read_png(&still), common::read_png(&zero));
    assert_eq!(a, b);
}

#[test]
fn frame_flags_are_refused_before_rendering() {
    let dir = common::scratch("frames-refused");
    let scene = orbit();
    let out = dir.join("f-%d.png");
    let refused = |args: &[&str]| {
        let o = common::whitted(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        String::from_utf8_lossy(&o.stderr).trim_end().to_string()
    };
    let o = out.to_str().unwrap();
    let line = refused(&["--frames", "0..3", "-o", o]);
    assert!(line.contains("the scene has no camera path"), "{line}");
    let line = refused(&["--scene", &scene, "--frames", "100..120", "-o", o]);
    assert!(
        line.ends_with("has 120 frames, 0..119; frame 120 is past its end"),
        "{line}"
    );
    let same = dir.join("same.png");
    let line = refused(&[
        "--scene",
        &scene,
        "--frames",
        "0..1",
        "-o",
        same.to_str().unwrap(),
    ]);
    assert!(
        line.contains("would be the same file for every frame"),
        "{line}"
    );
    let line = refused(&["--scene", &scene, "--frames", "0..1"]);
    assert!(line.contains("--frames needs --output"), "{line}");
    let line = refused(&["--scene", &scene, "--frames", "1..0", "-o", o]);
    assert!(line.contains("the first frame is after the last"), "{line}");
    assert!(common::names(&dir).is_empty(), "nothing rendered");
}
