//! Snapshots (P): the image on screen saved as a PNG in the working directory, named for the UTC
//! time it was taken (from a calendar of its own, so that no date library is needed), never over
//! a file already there.

use crate::error_chain::chain;
use crate::image::Image;
use crate::output;
use std::path::{Path, PathBuf};
use std::thread::JoinHandle;
use std::time::{SystemTime, UNIX_EPOCH};

/// Writes `image` as a PNG in the working directory on a thread of its own (encoding a large
/// image would stall the event loop), and says on stdout where it went, with `what` the image
/// shows. Join the handle before exiting, so that no file is left half-written.
pub fn save(image: Image, what: String) -> JoinHandle<()> {
    std::thread::spawn(move || {
        let dir = match std::env::current_dir() {
            Ok(dir) => dir,
            Err(e) => return eprintln!("whitted: cannot save: no working directory: {e}"),
        };
        let path = snapshot_path(&dir, SystemTime::now());
        match output::write_png(&path, &image) {
            Ok(()) => println!("saved {} ({what})", path.display()),
            Err(e) => eprintln!("whitted: cannot save the image: {}", chain(&e)),
        }
    })
}

/// The file name a snapshot taken at `time` gets: `whitted-YYYYMMDD-HHMMSS.png`, in UTC.
pub fn snapshot_name(time: SystemTime) -> String {
    let secs = time.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rest) = (secs / 86_400, secs % 86_400);
    let (year, month, day) = civil_from_days(days as i64);
    format!(
        "whitted-{year:04}{month:02}{day:02}-{:02}{:02}{:02}.png",
        rest / 3600,
        rest / 60 % 60,
        rest % 60
    )
}

/// A path in `dir` for a snapshot taken at `time` that no file has yet: the
/// [`snapshot_name`], with `-2`, `-3`, ... before the extension if several are taken within
/// a second.
pub fn snapshot_path(dir: &Path, time: SystemTime) -> PathBuf {
    let name = snapshot_name(time);
    let stem = name.trim_end_matches(".png");
    (1..)
        .map(|i| match i {
            1 => dir.join(&name),
            _ => dir.join(format!("{stem}-{i}.png")),
        })
        .find(|p| !p.exists())
        .unwrap_or_else(|| dir.join(name.clone()))
}

/// The proleptic Gregorian date of `days` since 1970-01-01 (Howard Hinnant's algorithm), so
/// that a timestamp needs no date library.
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn snapshot_names_are_utc_timestamps() {
        let t = UNIX_EPOCH + Duration::from_secs(1_709_210_096); // 2024-02-29 12:34:56 UTC
        assert_eq!(snapshot_name(t), "whitted-20240229-123456.png");
        assert_eq!(snapshot_name(UNIX_EPOCH), "whitted-19700101-000000.png");
        let t = UNIX_EPOCH + Duration::from_secs(951_782_400); // 2000-02-29 00:00:00
        assert_eq!(snapshot_name(t), "whitted-20000229-000000.png");
    }

    #[test]
    fn snapshot_paths_do_not_overwrite() {
        let dir = std::env::temp_dir().join(format!("whitted-snap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = UNIX_EPOCH + Duration::from_secs(1_000_000_000);
        let first = snapshot_path(&dir, t);
        assert_eq!(first, dir.join(snapshot_name(t)));
        std::fs::write(&first, b"taken").unwrap();
        let second = snapshot_path(&dir, t);
        assert_ne!(second, first);
        assert!(second.to_string_lossy().ends_with("-2.png"), "{second:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
