//! Lines on their way to the screen: pixels packed as softbuffer wants them, the frame the render
//! workers store a refinement's lines (rows, or columns with `--order columns`) in, and the image
//! the window shows, sent to the window whole or only the rows that changed.
//!
//! Workers store refinement lines into a shared frame of atomics, so they never wait for a lock
//! while the event loop copies lines to the screen; the event loop presents what is finished at
//! most every [`FRAME_INTERVAL`], and once more when the last line is in.

use crate::image::{Image, Line, Order};
use softbuffer::{Rect, SoftBufferError, Surface};
use std::num::NonZeroU32;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::Arc;
use std::time::Duration;
use winit::window::Window;

/// How often the window shows progress while rendering (about 60 frames a second).
pub const FRAME_INTERVAL: Duration = Duration::from_millis(16);

/// Shown where no line has been rendered yet: a neutral mid grey (softbuffer's 0x00RRGGBB).
const UNFINISHED: u32 = 0x0060_6060;
/// Fills the window beyond the image when it is resized larger.
const BEYOND_IMAGE: u32 = 0x0020_2020;

/// Packs an RGB pixel as softbuffer's 0x00RRGGBB.
#[inline]
pub fn pack(rgb: &[u8]) -> u32 {
    (rgb[0] as u32) << 16 | (rgb[1] as u32) << 8 | rgb[2] as u32
}

/// Unpacks 0x00RRGGBB pixels into an RGB image.
pub fn unpack(pixels: &[u32], width: u32, height: u32) -> Image {
    Image {
        width,
        height,
        pixels: pixels
            .iter()
            .flat_map(|p| [(p >> 16) as u8, (p >> 8) as u8, *p as u8])
            .collect(),
    }
}

/// One refinement's image, shared between its workers and the event loop without locks.
pub(super) struct Frame {
    width: u32,
    height: u32,
    /// The lines the workers render it in.
    order: Order,
    /// 0x00RRGGBB per pixel, rows top to bottom.
    pixels: Vec<AtomicU32>,
    /// Whether each line is stored; Release/Acquire orders its pixel stores before the flag.
    line_done: Vec<AtomicBool>,
    /// Lines stored so far.
    lines_done: AtomicU32,
}

impl Frame {
    fn new(width: u32, height: u32, order: Order) -> Self {
        let (lines, _) = order.lines((width, height));
        Self {
            width,
            height,
            order,
            pixels: (0..width as usize * height as usize)
                .map(|_| AtomicU32::new(UNFINISHED))
                .collect(),
            line_done: (0..lines).map(|_| AtomicBool::new(false)).collect(),
            lines_done: AtomicU32::new(0),
        }
    }

    /// The order its lines are rendered in.
    pub fn order(&self) -> Order {
        self.order
    }

    /// The number of lines.
    fn lines(&self) -> u32 {
        self.line_done.len() as u32
    }

    /// Stores `line` of RGB pixels; called by the render workers.
    pub fn store_line(&self, line: Line, rgb: &[u8]) {
        let len = (rgb.len() / 3) as u32;
        for (k, px) in line.indices(self.width, len).zip(rgb.chunks_exact(3)) {
            self.pixels[k].store(pack(px), Ordering::Relaxed);
        }
        self.line_done[line.index() as usize].store(true, Ordering::Release);
        self.lines_done.fetch_add(1, Ordering::Release);
    }
}

/// The refinement whose lines are being copied to the screen.
struct Stream {
    /// The task rendering it.
    id: u64,
    frame: Arc<Frame>,
    /// Lines already copied into the screen.
    copied: Vec<bool>,
    copied_count: u32,
}

/// The image as the window shows it, the refinement streaming into it, and which rows changed
/// since it was last sent to the window.
pub(super) struct Screen {
    width: u32,
    height: u32,
    /// The order refinements stream in.
    order: Order,
    /// 0x00RRGGBB, image size.
    pixels: Vec<u32>,
    /// Rows of `pixels` changed since the last present.
    dirty: Vec<bool>,
    stream: Option<Stream>,
}

impl Screen {
    /// A `width`×`height` image with nothing rendered yet, whose refinements stream in `order`.
    pub fn new(width: u32, height: u32, order: Order) -> Self {
        Self {
            width,
            height,
            order,
            pixels: vec![UNFINISHED; width as usize * height as usize],
            dirty: vec![true; height as usize],
            stream: None,
        }
    }

    /// The image's width and height.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Shows a whole frame (a finished preview) at once, ending any stream.
    pub fn show(&mut self, pixels: Vec<u32>) {
        self.pixels = pixels;
        self.dirty.fill(true);
        self.stream = None;
    }

    /// Streams the lines of refinement `id` from now on; returns the frame its workers fill.
    pub fn stream(&mut self, id: u64) -> Arc<Frame> {
        let frame = Arc::new(Frame::new(self.width, self.height, self.order));
        self.stream = Some(Stream {
            id,
            frame: frame.clone(),
            copied: vec![false; frame.lines() as usize],
            copied_count: 0,
        });
        frame
    }

    /// Copies no more lines of task `id`, if its lines are streaming.
    pub fn end_stream(&mut self, id: u64) {
        if self.stream.as_ref().is_some_and(|s| s.id == id) {
            self.stream = None;
        }
    }

    /// Whether a refinement is streaming.
    pub fn is_streaming(&self) -> bool {
        self.stream.is_some()
    }

    /// Whether the streaming refinement has lines done that are not copied yet.
    pub fn lines_waiting(&self) -> bool {
        self.stream
            .as_ref()
            .is_some_and(|s| s.frame.lines_done.load(Ordering::Acquire) != s.copied_count)
    }

    /// The share of the streaming refinement's lines copied, in percent (0 without one).
    pub fn percent(&self) -> u64 {
        match &self.stream {
            Some(s) => s.copied_count as u64 * 100 / s.frame.lines().max(1) as u64,
            None => 0,
        }
    }

    /// Copies the stream's newly finished lines into the image, if `shows_lines_of` its task.
    pub fn absorb(&mut self, shows_lines_of: impl FnOnce(u64) -> bool) {
        let Some(stream) = &mut self.stream else {
            return;
        };
        if !shows_lines_of(stream.id) {
            return;
        }
        let frame = &*stream.frame;
        let (w, along) = (
            frame.width,
            frame.order.lines((frame.width, frame.height)).1,
        );
        for i in 0..frame.lines() {
            // Flag before pixels: a line that is marked done has all its pixels stored.
            if stream.copied[i as usize] || !frame.line_done[i as usize].load(Ordering::Acquire) {
                continue;
            }
            stream.copied[i as usize] = true;
            stream.copied_count += 1;
            let line = frame.order.line(i);
            match line {
                Line::Row(y) => self.dirty[y as usize] = true,
                // A column touches every row.
                Line::Column(_) => self.dirty.fill(true),
            }
            for k in line.indices(w, along) {
                self.pixels[k] = frame.pixels[k].load(Ordering::Relaxed);
            }
        }
    }

    /// The image shown, as RGB.
    pub fn image(&self) -> Image {
        unpack(&self.pixels, self.width, self.height)
    }

    /// Sends the image to a `width`×`height` window through `surface`: only the changed rows if
    /// `partial` and the surface still holds the last frame, else the whole window.
    pub fn present(
        &mut self,
        surface: &mut Surface<Rc<Window>, Rc<Window>>,
        width: NonZeroU32,
        height: NonZeroU32,
        partial: bool,
    ) -> Result<(), SoftBufferError> {
        surface.resize(width, height)?;
        let mut buffer = surface.buffer_mut()?;
        let image = (self.width, self.height);
        let (w, h) = (width.get(), height.get());
        // Age 1: the buffer still holds the last frame, so only changed rows need sending;
        // the X server then copies a few rows per frame instead of the whole image.
        if partial && buffer.age() == 1 {
            let damage = copy_dirty_rows(&self.pixels, image, &mut self.dirty, &mut buffer, w, h);
            if damage.is_empty() {
                return Ok(());
            }
            buffer.present_with_damage(&damage)
        } else {
            copy_all(&self.pixels, image, &mut buffer, w, h);
            self.dirty.fill(false);
            buffer.present()
        }
    }
}

/// Copies the display (`image` size) to a `width`×`height` window buffer, unscaled at the
/// top-left; the rest of the window is filled.
fn copy_all(display: &[u32], image: (u32, u32), buffer: &mut [u32], width: u32, height: u32) {
    let (iw, w) = (image.0 as usize, width as usize);
    let visible = iw.min(w);
    for (y, out) in buffer.chunks_exact_mut(w).enumerate().take(height as usize) {
        if y < image.1 as usize {
            out[..visible].copy_from_slice(&display[y * iw..y * iw + visible]);
            out[visible..].fill(BEYOND_IMAGE);
        } else {
            out.fill(BEYOND_IMAGE);
        }
    }
}

/// Copies only the dirty rows; returns the damaged bands and marks the rows clean.
fn copy_dirty_rows(
    display: &[u32],
    image: (u32, u32),
    dirty: &mut [bool],
    buffer: &mut [u32],
    width: u32,
    height: u32,
) -> Vec<Rect> {
    let (iw, w) = (image.0 as usize, width as usize);
    let rows = image.1.min(height) as usize;
    let visible = iw.min(w);
    let mut damage: Vec<Rect> = Vec::new();
    for y in 0..rows {
        if !std::mem::take(&mut dirty[y]) {
            continue;
        }
        buffer[y * w..y * w + visible].copy_from_slice(&display[y * iw..y * iw + visible]);
        match damage.last_mut() {
            Some(band) if band.y + band.height.get() == y as u32 => {
                band.height = band.height.saturating_add(1);
            }
            _ => damage.push(Rect {
                x: 0,
                y: y as u32,
                width: NonZeroU32::MIN.saturating_add(visible as u32 - 1),
                height: NonZeroU32::MIN,
            }),
        }
    }
    // Rows below a shrunken window are not shown; they are sent whole when it grows.
    dirty[rows..].fill(false);
    damage
}
