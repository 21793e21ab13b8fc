//! What the window's threads tell the event loop: a render is over (from the director), or the
//! scene file was loaded again (from the watch). Apart from both senders, so that neither
//! imports the other.

use super::preview::Preview;
use crate::render::{RenderError, RenderStats};
use crate::scene::{Scene, SceneError};
use std::sync::Arc;
use std::time::Instant;

/// Messages from the director and watch threads to the event loop.
pub(super) enum Event {
    /// A preview is over (finished, failed or cancelled).
    Preview {
        job: u64,
        result: Result<Preview, RenderError>,
    },
    /// A refinement is over; its rows are all in its frame if it finished.
    Refined {
        job: u64,
        result: Result<RenderStats, RenderError>,
    },
    /// The watched scene file was saved and loaded again.
    Reloaded(Reload),
}

/// A scene file loaded again after a save.
pub(super) struct Reload {
    /// The loaded scene, or why it would not load.
    pub result: Result<Arc<Scene>, SceneError>,
    /// When the first change of this save was seen.
    pub changed: Instant,
}
