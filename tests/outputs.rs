//! Outputs that respect what their path names: a symbolic link's target is written and the link
//! stays, a FIFO or a device is written in place (not replaced by a regular file), a name as long
//! as the file system allows works, and temporary files of a run that was killed are removed by
//! the next.

mod common;

use common::{names, whitted_40x30};

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("outputs-{name}"))
}

fn render_to(out: &Path, json: &Path) -> Output {
    whitted_40x30(&["1"], out, json)
}

#[test]
fn a_symlinks_target_is_written_and_the_link_stays() {
    let dir = scratch("symlink");
    let (target, link) = (dir.join("real.png"), dir.join("link.png"));
    std::fs::write(&target, b"old").unwrap();
    std::os::unix::fs::symlink("real.png", &link).unwrap();
    // A dangling link too: the file it names is created.
    let json_link = dir.join("stats-link.json");
    std::os::unix::fs::symlink("made.json", &json_link).unwrap();
    let o = render_to(&link, &json_link);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::symlink_metadata(&json_link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(image::open(&target).is_ok(), "the target holds the image");
    assert!(std::fs::read(dir.join("made.json"))
        .unwrap()
        .starts_with(b"{"));
    assert_eq!(
        names(&dir),
        ["link.png", "made.json", "real.png", "stats-link.json"]
    );
}

/// A device node for `/dev/<name>` (`null` or `full`) to write to, called `file` in `dir` when
/// mknod is allowed (as root: a binary that replaced what the path names would, as root, replace
/// the real device), else the real one, which a user cannot replace.
fn device(dir: &Path, name: &str, file: &str) -> PathBuf {
    let copy = dir.join(file);
    let minor = if name == "null" { "3" } else { "7" };
    let made = Command::new("mknod")
        .arg(&copy)
        .args(["c", "1", minor])
        .output()
        .expect("mknod runs");
    if made.status.success() {
        std::fs::set_permissions(&copy, std::os::unix::fs::PermissionsExt::from_mode(0o666))
            .unwrap();
        copy
    } else {
        Path::new("/dev").join(name)
    }
}

fn is_device(p: &Path) -> bool {
    std::fs::symlink_metadata(p)
        .unwrap()
        .file_type()
        .is_char_device()
}

/// Issue 30, item 1: `--stats-json /dev/full` as root turned the device into a regular file.
#[test]
fn a_device_is_written_in_place() {
    let dir = scratch("device");
    // The null device takes the statistics, and stays a device.
    let null = device(&dir, "null", "null.json");
    let o = render_to(&dir.join("x.png"), &null);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(is_device(&null), "{} is still a device", null.display());
    // The image too, where a device node can be given an image's name.
    let image = device(&dir, "null", "null.png");
    if image.starts_with(&dir) {
        let o = render_to(&image, &dir.join("stats.json"));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(is_device(&image));
    }
    // The full device refuses the write: one line, exit 1, and it too stays a device.
    let full = device(&dir, "full", "full.json");
    let o = render_to(&dir.join("y.png"), &full);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| !l.starts_with("rendering"))
        .collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].contains("No space left on device"), "{err}");
    assert!(is_device(&full), "{} is still a device", full.display());
}

#[test]
fn a_fifo_is_written_in_place() {
    let dir = scratch("fifo");
    let fifo = dir.join("stats.fifo");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    // The reader must open the FIFO for the writer's open to return.
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let o = render_to(&dir.join("x.png"), &fifo);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Before joining the reader, which a FIFO replaced by a file would leave waiting.
    let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(kind.is_fifo(), "still a FIFO");
    let read = reader.join().unwrap();
    assert!(read.starts_with(b"{") && read.ends_with(b"}\n"), "{read:?}");
    assert_eq!(names(&dir), ["stats.fifo", "x.png"]);
}

#[test]
fn a_name_as_long_as_the_file_system_allows_is_written() {
    let dir = scratch("long");
    // 255 bytes, the usual limit of one name.
    let name = format!("{}.png", "n".repeat(251));
    let o = render_to(&dir.join(&name), &dir.join("s.json"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(names(&dir), [name, "s.json".to_string()]);
}

#[test]
fn temporaries_of_a_process_that_is_gone_are_removed_by_the_next_write() {
    let dir = scratch("stale");
    // A process that has exited: its id names no running process (barring reuse in the instant).
    let gone = Command::new("true").spawn().unwrap();
    let pid = gone.id();
    let mut gone = gone;
    gone.wait().unwrap();
    let stale = dir.join(format!(".whitted-{pid}-abc123.tmp"));
    let foreign = dir.join(".other-1-abc.tmp");
    std::fs::write(&stale, b"half").unwrap();
    std::fs::write(&foreign, b"not ours").unwrap();
    let o = render_to(&dir.join("x.png"), &dir.join("s.json"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(names(&dir), [".other-1-abc.tmp", "s.json", "x.png"]);
}

#[test]
fn a_directory_is_refused_before_the_render() {
    let dir = scratch("dir");
    let o = render_to(&dir.join("x.png"), &dir);
    assert!(!o.status.success(), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("is a directory"), "{err}");
    assert!(!err.contains("rendered"), "refused before rendering: {err}");
}
