//! Inputs with a bound: a device, a FIFO or a directory named as a scene or a mesh is refused in
//! one line without being read, and standard input is read only up to the bound
//! (`WHITTED_MAX_INPUT_MIB`), so that no input can fill memory or hold the program.

mod common;

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::time::Instant;

/// Runs whitted on `args` with `stdin` fed to it, the input bound at `mib` MiB if given.
fn whitted(args: &[&str], stdin: Option<&[u8]>, mib: Option<&str>) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_whitted"));
    command
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    match mib {
        Some(mib) => command.env("WHITTED_MAX_INPUT_MIB", mib),
        None => command.env_remove("WHITTED_MAX_INPUT_MIB"),
    };
    let mut child = command.spawn().expect("run whitted");
    let mut pipe = child.stdin.take().expect("stdin");
    let bytes = stdin.unwrap_or_default().to_vec();
    // Fed from a thread: whitted may stop reading, and then the write fails, which is fine.
    let feeder = std::thread::spawn(move || {
        let _ = pipe.write_all(&bytes);
    });
    let out = child.wait_with_output().expect("whitted exits");
    feeder.join().unwrap();
    out
}

fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("inputs-{name}"))
}

/// Asserts that `out` failed with one line on stderr containing `want`, and returns it.
fn refused(out: &Output, want: &str) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains(want), "{err}");
    err
}

#[test]
fn devices_fifos_and_directories_are_refused_unread() {
    let dir = scratch("special");
    let fifo = dir.join("scene.fifo");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let png = dir.join("x.png");
    let png = png.to_str().unwrap();
    let started = Instant::now();
    for scene in ["/dev/zero", "/dev/urandom", fifo.to_str().unwrap()] {
        let out = whitted(&["--scene", scene, "-o", png], None, None);
        refused(&out, "not a regular file");
    }
    let out = whitted(&["--scene", dir.to_str().unwrap(), "-o", png], None, None);
    refused(&out, "Is a directory");
    // A mesh too, named with the scene's field.
    let scene = dir.join("mesh.ron");
    std::fs::write(
        &scene,
        "(objects: [(shape: Mesh(path: \"/dev/zero\"), material: ())])",
    )
    .unwrap();
    let out = whitted(&["--scene", scene.to_str().unwrap(), "-o", png], None, None);
    let err = refused(&out, "not a regular file");
    assert!(err.contains("objects[0].shape.Mesh.path"), "{err}");
    println!("six refusals in {:.2?}", started.elapsed());
}

/// Some editors begin a UTF-8 file with a byte order mark: a scene and an OBJ file that do still
/// load, and an error in them names the line it is on.
#[test]
fn a_byte_order_mark_is_no_part_of_the_text() {
    let dir = scratch("bom");
    std::fs::write(
        dir.join("tri.obj"),
        "\u{feff}v 0 0 -5\nv 1 0 -5\nv 0 1 -5\nf 1 2 3\n",
    )
    .unwrap();
    let scene = dir.join("s.ron");
    std::fs::write(
        &scene,
        "\u{feff}(objects: [(shape: Mesh(path: \"tri.obj\"), material: ())])",
    )
    .unwrap();
    let png = dir.join("x.png");
    let args = [
        "--scene",
        scene.to_str().unwrap(),
        "--size",
        "8x6",
        "-o",
        png.to_str().unwrap(),
    ];
    let out = whitted(&args, None, None);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::write(&scene, "\u{feff}(\n  objectz: [],\n)").unwrap();
    let out = whitted(&args, None, None);
    refused(&out, "s.ron:2:");
}

#[test]
fn standard_input_is_read_only_up_to_the_bound() {
    let dir = scratch("stdin");
    let png = dir.join("x.png");
    let png = png.to_str().unwrap();
    // 3 MiB of spaces against a bound of 1 MiB: refused, naming the bound and how to raise it.
    let big = vec![b' '; 3 << 20];
    let out = whitted(&["--scene", "-", "-o", png], Some(&big), Some("1"));
    refused(&out, "larger than 1 MiB (set WHITTED_MAX_INPUT_MIB");
    // Under the bound the same scene renders.
    let mut scene = b"(objects: [])".to_vec();
    scene.extend(std::iter::repeat_n(b' ', 1000));
    let args = ["--scene", "-", "--size", "8x6", "-o", png];
    let out = whitted(&args, Some(&scene), Some("1"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = whitted(&args, Some(&scene), None);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
