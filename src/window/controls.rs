//! The window's controls: which key and button does what ([`CONTROLS`]), and how far each moves
//! the camera.

use crate::math::Real;
use std::time::{Duration, Instant};
use winit::event::{ElementState, MouseButton, MouseScrollDelta};
use winit::keyboard::{Key, KeyCode, NamedKey};

/// The window's controls: the input and what it does, printed by H ([`key_help`]) and by
/// `whitted --help`. The README's table of the window lists the same inputs in the same order
/// (`tests/cli.rs` checks it).
pub const CONTROLS: &[(&str, &str)] = &[
    ("left drag", "orbit around the point under the cursor"),
    (
        "ctrl + left drag",
        "orbit a tenth as fast, to turn about a near object",
    ),
    ("right drag, shift + left drag, middle drag", "pan"),
    (
        "wheel",
        "dolly towards / away from the point under the cursor",
    ),
    (
        "W A S D, arrow keys (hold)",
        "fly forward, left, back, right",
    ),
    ("Page Up / Page Down (hold)", "fly up / down"),
    ("R", "reset to the scene's camera"),
    (
        "Space",
        "play / stop the scene's camera path (its animation), looping",
    ),
    ("1 … 8", "set N (N×N samples per pixel) and re-render"),
    ("P", "save the image as a PNG in the working directory"),
    ("H", "print this list"),
    ("Esc, Q", "quit"),
];

/// What the window does besides following its controls, after the list.
const KEY_HELP_NOTE: &str = "\
While the camera moves (or the camera path plays), frames are 1 sample per pixel at reduced
resolution; when it stops, the image refines to full resolution and N×N samples, row by row. With --scene FILE,
saving the file (or a mesh or texture it loads) re-renders it.";

/// The window's controls as text: [`CONTROLS`] in two columns, then what the window does.
pub fn key_help() -> String {
    let width = CONTROLS
        .iter()
        .map(|(input, _)| input.chars().count())
        .max()
        .unwrap_or(0);
    let mut text = String::from("whitted controls:\n");
    for (input, does) in CONTROLS {
        let pad = width - input.chars().count();
        text += &format!("  {input}{:pad$}  {does}\n", "");
    }
    text + KEY_HELP_NOTE
}

/// How much slower a fine orbit (ctrl + left drag) turns than a plain one.
pub(super) const FINE_ORBIT: Real = 0.1;

/// Orbit per pixel dragged, in radians: a drag across a 1000-pixel window is about 290°.
pub const ORBIT_PER_PIXEL: Real = 0.005;
/// Dolly factor per wheel notch: 10% closer.
pub(super) const DOLLY_PER_NOTCH: Real = 0.9;
/// Pixels of a touchpad scroll that count as one wheel notch.
const PIXELS_PER_NOTCH: f64 = 40.0;
/// Flying speed, in distances from the scene's eye to its look-at point per second.
pub(super) const FLY_SPEED: Real = 1.0;
/// A key tap moves as far as this much holding does, so that a short press is seen to move.
pub(super) const TAP: Duration = Duration::from_millis(33);
/// Input counts as stopped after this long without camera motion, and refinement starts: a
/// drag's motion events are closer together, so a refinement is not started (and at once
/// cancelled, its first rows flashing over the preview) between two of them.
pub(super) const SETTLE: Duration = Duration::from_millis(50);
/// Longest time step of flying: after a stall, the camera does not jump.
const MAX_FLY_STEP: Duration = Duration::from_millis(100);

/// What a key press asks for, besides flying.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Command {
    Quit,
    Help,
    /// Back to the scene's camera.
    Reset,
    /// Play or stop the scene's camera path.
    Play,
    /// Save the image on screen.
    Save,
    /// Set N.
    Samples(u32),
}

impl Command {
    /// By the character the key types, so that Q, H, R and P follow the keyboard layout.
    pub(super) fn from_key(key: &Key) -> Option<Self> {
        match key {
            Key::Named(NamedKey::Escape) => Some(Command::Quit),
            Key::Named(NamedKey::Space) => Some(Command::Play),
            Key::Character(c) => match c.to_ascii_lowercase().as_str() {
                "q" => Some(Command::Quit),
                "h" => Some(Command::Help),
                "r" => Some(Command::Reset),
                "p" => Some(Command::Save),
                digit => match digit.parse::<u32>() {
                    Ok(n @ 1..=8) => Some(Command::Samples(n)),
                    _ => None,
                },
            },
            _ => None,
        }
    }
}

/// What a mouse drag does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Drag {
    Orbit,
    Pan,
}

impl Drag {
    /// The drag after `button` went to `state` during `drag`: the left button orbits (pans with
    /// shift), the right and middle buttons pan, and releasing any button ends the drag.
    pub(super) fn after_button(
        drag: Option<Drag>,
        state: ElementState,
        button: MouseButton,
        shift: bool,
    ) -> Option<Drag> {
        match (state, button) {
            (ElementState::Pressed, MouseButton::Left) if !shift => Some(Drag::Orbit),
            (ElementState::Pressed, MouseButton::Left)
            | (ElementState::Pressed, MouseButton::Right)
            | (ElementState::Pressed, MouseButton::Middle) => Some(Drag::Pan),
            (ElementState::Pressed, _) => drag,
            (ElementState::Released, _) => None,
        }
    }
}

/// A wheel or touchpad scroll in wheel notches, up (away from the user) positive.
pub(super) fn wheel_notches(delta: MouseScrollDelta) -> f64 {
    match delta {
        MouseScrollDelta::LineDelta(_, y) => y as f64,
        MouseScrollDelta::PixelDelta(p) => p.y / PIXELS_PER_NOTCH,
    }
}

/// The held-key flying directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Fly {
    Forward,
    Back,
    Left,
    Right,
    Up,
    Down,
}

impl Fly {
    pub(super) const ALL: [Fly; 6] = [
        Fly::Forward,
        Fly::Back,
        Fly::Left,
        Fly::Right,
        Fly::Up,
        Fly::Down,
    ];

    /// By physical key: W A S D keep their places on any keyboard layout.
    pub(super) fn from_key(code: KeyCode) -> Option<Self> {
        Some(match code {
            KeyCode::KeyW | KeyCode::ArrowUp => Fly::Forward,
            KeyCode::KeyS | KeyCode::ArrowDown => Fly::Back,
            KeyCode::KeyA | KeyCode::ArrowLeft => Fly::Left,
            KeyCode::KeyD | KeyCode::ArrowRight => Fly::Right,
            KeyCode::PageUp => Fly::Up,
            KeyCode::PageDown => Fly::Down,
            _ => return None,
        })
    }

    /// (forward, right, up) of a unit move.
    pub(super) fn axes(self) -> (Real, Real, Real) {
        match self {
            Fly::Forward => (1.0, 0.0, 0.0),
            Fly::Back => (-1.0, 0.0, 0.0),
            Fly::Left => (0.0, -1.0, 0.0),
            Fly::Right => (0.0, 1.0, 0.0),
            Fly::Up => (0.0, 0.0, 1.0),
            Fly::Down => (0.0, 0.0, -1.0),
        }
    }
}

/// The flying keys held, and when flying last moved the camera.
#[derive(Clone, Debug)]
pub(super) struct Flight {
    held: [bool; Fly::ALL.len()],
    last_tick: Instant,
}

impl Flight {
    /// No key held.
    pub(super) fn new() -> Self {
        Self {
            held: [false; Fly::ALL.len()],
            last_tick: Instant::now(),
        }
    }

    /// Whether any flying key is held.
    pub(super) fn flying(&self) -> bool {
        self.held.iter().any(|&h| h)
    }

    /// `fly` went down; returns whether it was not held already. The first key held starts
    /// the clock of [`Self::tick`].
    pub(super) fn press(&mut self, fly: Fly) -> bool {
        if self.held[fly as usize] {
            return false;
        }
        if !self.flying() {
            self.last_tick = Instant::now();
        }
        self.held[fly as usize] = true;
        true
    }

    /// `fly` went up; returns whether it was held.
    pub(super) fn release(&mut self, fly: Fly) -> bool {
        std::mem::take(&mut self.held[fly as usize])
    }

    /// Forgets every key, as when the window loses the focus and releases go elsewhere.
    pub(super) fn release_all(&mut self) {
        self.held = [false; Fly::ALL.len()];
    }

    /// While flying, the move due at `now`: (forward, right, up) of the keys held together, and
    /// the time since the last tick, at most [`MAX_FLY_STEP`].
    pub(super) fn tick(&mut self, now: Instant) -> Option<((Real, Real, Real), Duration)> {
        if !self.flying() {
            return None;
        }
        let time = now
            .saturating_duration_since(self.last_tick)
            .min(MAX_FLY_STEP);
        self.last_tick = now;
        let (mut f, mut r, mut u) = (0.0, 0.0, 0.0);
        for fly in Fly::ALL.into_iter().filter(|&d| self.held[d as usize]) {
            let (df, dr, du) = fly.axes();
            (f, r, u) = (f + df, r + dr, u + du);
        }
        Some(((f, r, u), time))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_map_to_what_key_help_says() {
        let key = |c: &str| Command::from_key(&Key::Character(c.into()));
        assert_eq!(
            Command::from_key(&Key::Named(NamedKey::Escape)),
            Some(Command::Quit)
        );
        assert_eq!(key("Q"), Some(Command::Quit));
        assert_eq!(key("h"), Some(Command::Help));
        assert_eq!(key("r"), Some(Command::Reset));
        assert_eq!(key("P"), Some(Command::Save));
        assert_eq!(
            Command::from_key(&Key::Named(NamedKey::Space)),
            Some(Command::Play)
        );
        assert_eq!(key("1"), Some(Command::Samples(1)));
        assert_eq!(key("8"), Some(Command::Samples(8)));
        for other in ["0", "9", "x", "-1"] {
            assert_eq!(key(other), None, "{other}");
        }
        assert_eq!(Fly::from_key(KeyCode::KeyW), Some(Fly::Forward));
        assert_eq!(Fly::from_key(KeyCode::PageDown), Some(Fly::Down));
    }

    #[test]
    fn a_flight_moves_along_the_keys_held_together() {
        let mut flight = Flight::new();
        let start = Instant::now();
        assert_eq!(flight.tick(start), None, "no key, no move");
        for fly in [Fly::Forward, Fly::Right, Fly::Up, Fly::Down] {
            assert!(flight.press(fly));
        }
        assert!(!flight.press(Fly::Up), "a key repeat is no new press");
        let (axes, _) = flight.tick(start).unwrap();
        assert_eq!(axes, (1.0, 1.0, 0.0), "up and down cancel");
        let later = start + Duration::from_secs(5);
        assert_eq!(
            flight.tick(later).unwrap().1,
            MAX_FLY_STEP,
            "no jump after a stall"
        );
        assert!(flight.release(Fly::Right) && !flight.release(Fly::Right));
        assert_eq!(
            flight.tick(later).unwrap(),
            ((1.0, 0.0, 0.0), Duration::ZERO)
        );
        flight.release_all();
        assert!(!flight.flying());
        assert_eq!(flight.tick(later), None);
    }
}
