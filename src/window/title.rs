//! The window's title: the scene file, N, what is rendering and how far, and how long the last
//! frame took, e.g. "whitted: glass.ron | N=4 | refining 4x4 37%, last frame 120 ms" ("whitted:
//! N=4 | ..." for the built-in scene). The window tests follow the window by it.

use super::schedule::{Quality, Schedule, TaskKind};

/// The title for `schedule` as it stands, with `percent` of the streaming refinement's rows on
/// screen, `adaptive` whether N×N frames sample adaptively, and the seconds the last finished
/// frame took; `scene` names the scene file, if the scene came from one.
pub(super) fn title(
    schedule: &Schedule,
    percent: u64,
    adaptive: bool,
    last_frame: Option<f64>,
    scene: Option<&str>,
) -> String {
    let mode = match schedule.running().map(|t| t.kind) {
        Some(TaskKind::Preview { scale }) => format!("moving, preview 1/{scale}"),
        Some(TaskKind::Refine { samples, first }) => format!(
            "{} {samples}x{samples}{} {percent}%",
            if first { "rendering" } else { "refining" },
            if samples > 1 && adaptive {
                " adaptive"
            } else {
                ""
            },
        ),
        None if schedule.done() => "done".into(),
        None if schedule.behind() => "moving".into(),
        None => match schedule.achieved() {
            Quality::Preview(scale) => format!("preview 1/{scale}"),
            _ => "waiting".into(),
        },
    };
    let last = match last_frame {
        Some(s) if s < 1.0 => format!(", last frame {:.0} ms", s * 1000.0),
        Some(s) => format!(", last frame {s:.2} s"),
        None => String::new(),
    };
    let scene = scene.map(|s| format!("{s} | ")).unwrap_or_default();
    format!("whitted: {scene}N={} | {mode}{last}", schedule.settings().n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::RenderSettings;

    #[test]
    fn the_title_says_n_the_mode_and_the_last_frame() {
        let mut s = Schedule::new(RenderSettings {
            width: 1000,
            height: 1000,
            n: 4,
            threads: 1,
            ..RenderSettings::default()
        });
        assert_eq!(title(&s, 0, false, None, None), "whitted: N=4 | waiting");
        let first = s.next(false).unwrap();
        assert_eq!(
            title(&s, 37, true, None, None),
            "whitted: N=4 | rendering 4x4 adaptive 37%"
        );
        s.refine_done(first.id, true);
        assert_eq!(
            title(&s, 0, false, Some(0.12), None),
            "whitted: N=4 | done, last frame 120 ms"
        );
        s.camera_changed();
        assert_eq!(
            title(&s, 0, false, Some(2.5), None),
            "whitted: N=4 | moving, last frame 2.50 s"
        );
        let preview = s.next(false).unwrap();
        assert_eq!(
            title(&s, 0, false, None, None),
            "whitted: N=4 | moving, preview 1/4"
        );
        s.preview_done(preview.id, Some((4, 0.005)));
        s.next(false);
        // The 1×1 step is never adaptive.
        assert_eq!(
            title(&s, 5, true, None, None),
            "whitted: N=4 | refining 1x1 5%"
        );
        s.set_n(2);
        assert!(title(&s, 5, true, None, None).starts_with("whitted: N=2 | "));
        assert_eq!(
            title(&s, 5, true, None, Some("glass.ron")),
            "whitted: glass.ron | N=2 | refining 1x1 5%"
        );
    }
}
