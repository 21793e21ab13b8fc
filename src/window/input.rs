//! Mouse and key input: what the user does to the camera (drags, the wheel, the flying keys),
//! the cursor it happens under, and when the camera last moved. Window events become moves of
//! the [`Rig`] here; what they ask of the rest of the window comes back as a [`Response`].

use super::controls::{
    wheel_notches, Command, Drag, Flight, Fly, DOLLY_PER_NOTCH, FINE_ORBIT, FLY_SPEED,
    ORBIT_PER_PIXEL, SETTLE, TAP,
};
use super::orbit::{self, Rig};
use crate::camera::Camera;
use crate::math::{Real, Vec3};
use crate::scene::Scene;
use crate::stats::RayCounts;
use crate::visibility::{Linear, Visibility};
use std::time::{Duration, Instant};
use winit::dpi::PhysicalPosition;
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
use winit::keyboard::PhysicalKey;

/// What an input asks of the window besides the move itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Response {
    /// The camera moved: render it.
    Moved,
    /// A flying key was released or the focus lost: the camera may refine now.
    Released,
    /// A key asked for this.
    Command(Command),
}

/// The camera the user moves, and the state of the mouse and keys that move it.
pub(super) struct Input {
    rig: Rig,
    /// Where the cursor is over the window, if it is.
    cursor: Option<PhysicalPosition<f64>>,
    /// The drag under way, if a button is held.
    drag: Option<Drag>,
    /// Whether shift is held (a left drag then pans).
    shift: bool,
    /// Whether ctrl is held (an orbit then turns [`FINE_ORBIT`] as fast).
    fine: bool,
    flight: Flight,
    /// When the camera last moved.
    last_move: Option<Instant>,
}

impl Input {
    /// Nothing held, the camera at `home` (the scene's).
    pub fn new(home: Camera) -> Self {
        Self {
            rig: Rig::new(home),
            cursor: None,
            drag: None,
            shift: false,
            fine: false,
            flight: Flight::new(),
            last_move: None,
        }
    }

    /// The camera as moved so far.
    pub fn camera(&self) -> &Camera {
        self.rig.camera()
    }

    /// A new scene camera: the view goes to it (see [`Rig::rehome`]).
    pub fn rehome(&mut self, home: Camera) {
        self.rig.rehome(home);
    }

    /// The camera moved now, by input or because the scene changed under it.
    pub fn moved(&mut self) {
        self.last_move = Some(Instant::now());
    }

    /// [`Self::moved`] if `changed`; the [`Response`] to a move.
    fn moved_if(&mut self, changed: bool) -> Option<Response> {
        changed.then(|| {
            self.moved();
            Response::Moved
        })
    }

    /// Puts the camera at `camera`, a frame of the scene's camera path (see [`Rig::place`]);
    /// returns whether it changed.
    pub fn place(&mut self, camera: Camera) -> bool {
        let changed = self.rig.place(camera);
        self.moved_if(changed).is_some()
    }

    /// Back to the scene's camera (R); returns whether the camera changed.
    pub fn reset(&mut self) -> bool {
        let changed = self.rig.reset();
        self.moved_if(changed).is_some()
    }

    /// Whether the camera is still moving: a key is held, or it moved within [`SETTLE`].
    pub fn moving(&self) -> bool {
        self.flight.flying() || self.last_move.is_some_and(|t| t.elapsed() < SETTLE)
    }

    /// When the camera counts as stopped, if it is moving only because it moved recently.
    pub fn settles_at(&self) -> Option<Instant> {
        self.last_move.filter(|_| self.moving()).map(|t| t + SETTLE)
    }

    /// While flying keys are held, moves the camera for the time since the last tick; returns
    /// whether it moved, or `None` if no flying key is held.
    pub fn fly(&mut self, now: Instant) -> Option<bool> {
        let (axes, time) = self.flight.tick(now)?;
        Some(self.fly_for(axes, time).is_some())
    }

    /// Moves the camera along (forward, right, up) for `time` of flying.
    fn fly_for(
        &mut self,
        (forward, right, up): (Real, Real, Real),
        time: Duration,
    ) -> Option<Response> {
        let step = FLY_SPEED * orbit::distance(self.rig.home()) * time.as_secs_f64() as Real;
        let changed = self.rig.walk(forward * step, right * step, up * step);
        self.moved_if(changed)
    }

    /// Follows `event`, in a window showing `scene` at `size` (the image's width and height).
    pub fn window_event(
        &mut self,
        event: &WindowEvent,
        scene: &Scene,
        size: (u32, u32),
    ) -> Option<Response> {
        match event {
            WindowEvent::KeyboardInput {
                event,
                is_synthetic,
                ..
            } => self.key(event, *is_synthetic),
            WindowEvent::ModifiersChanged(modifiers) => {
                self.shift = modifiers.state().shift_key();
                self.fine = modifiers.state().control_key();
                None
            }
            WindowEvent::MouseInput { state, button, .. } => {
                self.button(*state, *button, scene, size);
                None
            }
            WindowEvent::CursorMoved { position, .. } => self.cursor_moved(*position, size.1),
            WindowEvent::CursorLeft { .. } => {
                self.cursor = None;
                None
            }
            WindowEvent::MouseWheel { delta, .. } => self.wheel(*delta, scene, size),
            WindowEvent::Focused(false) => {
                // Keys and buttons released elsewhere never report here: forget them.
                self.flight.release_all();
                self.drag = None;
                Some(Response::Released)
            }
            _ => None,
        }
    }

    /// Follows a key event; `synthetic` if winit made it up for a key already down when the
    /// window gained the focus.
    fn key(&mut self, event: &KeyEvent, synthetic: bool) -> Option<Response> {
        let pressed = event.state == ElementState::Pressed;
        if let PhysicalKey::Code(code) = event.physical_key {
            if let Some(fly) = Fly::from_key(code) {
                if pressed && self.flight.press(fly) {
                    // A tap moves too, however short; holding continues in `fly`.
                    return self.fly_for(fly.axes(), TAP);
                }
                // Released: the camera may now refine.
                return (!pressed && self.flight.release(fly)).then_some(Response::Released);
            }
        }
        // A synthetic press stands for a key already down as the focus came in, not a new
        // press: a key that gives the window the focus (xdotool's windowfocus, then key) can
        // arrive both ways, and Space would start and stop at once.
        if !pressed || event.repeat || synthetic {
            return None;
        }
        Command::from_key(&event.logical_key).map(Response::Command)
    }

    fn button(
        &mut self,
        state: ElementState,
        button: MouseButton,
        scene: &Scene,
        size: (u32, u32),
    ) {
        let drag = Drag::after_button(self.drag, state, button, self.shift);
        if drag.is_some() && self.drag.is_none() {
            // A drag starts: it turns about (or pans with) what is under the cursor.
            let point = self.point_under_cursor(scene, size);
            self.rig.grab(point);
        }
        self.drag = drag;
    }

    fn cursor_moved(&mut self, position: PhysicalPosition<f64>, height: u32) -> Option<Response> {
        let last = self.cursor.replace(position)?;
        let (dx, dy) = ((position.x - last.x) as Real, (position.y - last.y) as Real);
        self.dragged(dx, dy, height)
    }

    /// Follows the drag under way, if any, by `dx`, `dy` pixels in a `height`-pixel image.
    fn dragged(&mut self, dx: Real, dy: Real, height: u32) -> Option<Response> {
        let changed = match self.drag? {
            // Turntable: the scene turns with the cursor, so the eye goes the other way;
            // dragging down shows the scene from higher up.
            Drag::Orbit => {
                let per_pixel = ORBIT_PER_PIXEL * if self.fine { FINE_ORBIT } else { 1.0 };
                self.rig.orbit(-dx * per_pixel, dy * per_pixel)
            }
            Drag::Pan => self.rig.pan_pixels(dx, dy, height),
        };
        self.moved_if(changed)
    }

    fn wheel(
        &mut self,
        delta: MouseScrollDelta,
        scene: &Scene,
        size: (u32, u32),
    ) -> Option<Response> {
        let notches = wheel_notches(delta);
        // Up (away from the user) brings the eye closer.
        let point = self.point_under_cursor(scene, size);
        let changed =
            notches.is_finite() && self.rig.dolly(point, DOLLY_PER_NOTCH.powf(notches as Real));
        self.moved_if(changed)
    }

    /// The scene point under the cursor: the nearest hit of the ray through the centre of the
    /// image pixel there, seen by the current camera. `None` over the sky, outside the image,
    /// or without a cursor.
    fn point_under_cursor(&self, scene: &Scene, (width, height): (u32, u32)) -> Option<Vec3> {
        let cursor = self.cursor?;
        let (x, y) = (cursor.x.floor(), cursor.y.floor());
        if !(0.0..width as f64).contains(&x) || !(0.0..height as f64).contains(&y) {
            return None;
        }
        let projection = self.rig.camera().projection(width, height);
        let ray = projection.ray(x as Real + 0.5, y as Real + 0.5);
        let mut counts = RayCounts::default();
        Linear
            .nearest_hit(scene, &ray, &mut counts)
            .map(|hit| hit.point)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An orbit drag from the default scene's camera, `fine` or not, by `dx`, `dy` pixels.
    fn orbited(fine: bool, dx: Real, dy: Real) -> Camera {
        let mut input = Input::new(crate::scene::default_scene().camera);
        input.drag = Some(Drag::Orbit);
        input.fine = fine;
        assert_eq!(input.dragged(dx, dy, 100), Some(Response::Moved));
        input.camera().clone()
    }

    #[test]
    fn a_fine_orbit_turns_a_tenth_as_far() {
        let (fine, plain) = (orbited(true, 50.0, -20.0), orbited(false, 5.0, -2.0));
        assert!((fine.eye - plain.eye).length() < 1e-9, "{fine:?} {plain:?}");
        assert!((fine.look_at - plain.look_at).length() < 1e-9);
        let far = orbited(false, 50.0, -20.0);
        assert!(
            (far.eye - plain.eye).length() > 1.0,
            "a plain drag turns farther"
        );
    }
}
