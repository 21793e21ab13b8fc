//! The window and what it shows: the winit window and its softbuffer surface (made in `resumed`,
//! dropped in `suspended`), the [`Screen`] refinements stream into, when its waiting lines are
//! due on screen, and the title.

use super::error::WindowError;
use super::present::{Screen, FRAME_INTERVAL};
use crate::image::Order;
use std::num::NonZeroU32;
use std::rc::Rc;
use std::time::Instant;
use winit::dpi::PhysicalSize;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// The window, its surface, and the image it shows.
pub(super) struct View {
    window: Option<Rc<Window>>,
    surface: Option<softbuffer::Surface<Rc<Window>, Rc<Window>>>,
    /// The image shown, and the refinement streaming into it.
    pub screen: Screen,
    /// The pending redraw is ours: only dirty rows need sending. Any other redraw (expose,
    /// resize) sends the whole window.
    partial_redraw: bool,
    last_present: Instant,
    title: String,
}

fn system(e: impl std::fmt::Display) -> WindowError {
    WindowError::System(e.to_string())
}

impl View {
    /// No window yet; a `width`×`height` image with nothing rendered, whose refinements stream
    /// in `order`.
    pub fn new(width: u32, height: u32, order: Order) -> Self {
        Self {
            window: None,
            surface: None,
            screen: Screen::new(width, height, order),
            partial_redraw: false,
            last_present: Instant::now(),
            title: String::new(),
        }
    }

    /// Opens the window the size of the image (on the first call) and a surface for it (on
    /// every call: a resumed application has none), and asks for a first redraw.
    pub fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), WindowError> {
        let window = match &self.window {
            Some(window) => window.clone(),
            None => {
                let (width, height) = self.screen.size();
                let attributes = Window::default_attributes()
                    .with_title("whitted")
                    .with_inner_size(PhysicalSize::new(width, height));
                let window = Rc::new(event_loop.create_window(attributes).map_err(system)?);
                self.window = Some(window.clone());
                window
            }
        };
        let surface = softbuffer::Context::new(window.clone())
            .and_then(|context| softbuffer::Surface::new(&context, window.clone()))
            .map_err(system)?;
        self.surface = Some(surface);
        window.request_redraw();
        Ok(())
    }

    /// Drops the surface: a suspended application may not draw.
    pub fn suspend(&mut self) {
        self.surface = None;
    }

    /// Asks for a redraw that sends only the rows changed since the last one.
    pub fn request_redraw(&mut self) {
        if let Some(window) = &self.window {
            self.partial_redraw = true;
            window.request_redraw();
        }
    }

    /// Asks for a redraw of the whole window, as after a resize.
    pub fn request_full_redraw(&self) {
        if let Some(window) = &self.window {
            window.request_redraw();
        }
    }

    /// Sends the screen to the window; returns whether it did (there is a surface, and the
    /// window is not minimised).
    pub fn present(&mut self) -> Result<bool, WindowError> {
        let partial = std::mem::take(&mut self.partial_redraw);
        let (Some(window), Some(surface)) = (&self.window, &mut self.surface) else {
            return Ok(false);
        };
        let size = window.inner_size();
        let (Some(w), Some(h)) = (NonZeroU32::new(size.width), NonZeroU32::new(size.height)) else {
            return Ok(false); // minimised
        };
        self.screen
            .present(surface, w, h, partial)
            .map_err(system)?;
        self.last_present = Instant::now();
        Ok(true)
    }

    /// While a refinement streams, when its next lines are due on screen: at most every
    /// [`FRAME_INTERVAL`], asking for a redraw at `now` if that long has passed and lines are
    /// waiting. `None` without a stream.
    pub fn next_present(&mut self, now: Instant) -> Option<Instant> {
        if !self.screen.is_streaming() {
            return None;
        }
        let next = self.last_present + FRAME_INTERVAL;
        if now < next {
            return Some(next);
        }
        if self.screen.lines_waiting() {
            self.request_redraw();
        }
        Some(now + FRAME_INTERVAL)
    }

    /// The window's title.
    pub fn title(&self) -> &str {
        &self.title
    }

    /// Sets the window's title, if it changed.
    pub fn set_title(&mut self, title: String) {
        if title != self.title {
            if let Some(window) = &self.window {
                window.set_title(&title);
            }
            self.title = title;
        }
    }
}
