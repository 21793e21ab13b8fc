//! What can go wrong in the window: no display, the window system, the render.

use crate::render::RenderError;

/// Why the window could not show a render.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    /// There is no display to open a window on.
    #[error("no display: {0}; to render without a window use --output FILE.png")]
    NoDisplay(String),
    /// The windowing system failed after start-up.
    #[error("window system error: {0}")]
    System(String),
    /// The render failed.
    #[error(transparent)]
    Render(#[from] RenderError),
}
