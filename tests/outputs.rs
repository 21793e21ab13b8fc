//! Outputs that respect what their path names: a symbolic link's target is written and the link
//! stays, a FIFO is written in place (not replaced by a regular file), a name as long as the file
//! system allows works, and temporary files of a run that was killed are removed by the next.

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
