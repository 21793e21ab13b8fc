//! Camera controls for the interactive window: orbit about a pivot (the point under the cursor)
//! or the look-at point, pan, dolly towards a point, walk and reset, plus the scripted orbit
//! that `--fps-test` replays.
//!
//! Everything here is a pure function of a [`Camera`], with no window types, so that the math is
//! tested without a display and the benchmark moves the camera exactly as a person would.

use crate::camera::Camera;
use crate::math::{consts, Real, Vec3};

/// Closest the view direction may come to the up vector or its opposite when orbiting, in
/// radians (1°): looking straight along `up` leaves the projection without a "right".
pub const MIN_POLAR: Real = consts::PI / 180.0;
/// Nearest the eye may dolly to the look-at point, in scene units; the orbit needs a direction.
pub const MIN_DISTANCE: Real = 1e-3;
/// Farthest the eye may dolly from the look-at point, in scene units.
pub const MAX_DISTANCE: Real = 1e6;

/// Rotates `v` about the unit `axis` by `angle` radians (Rodrigues' formula).
fn rotate(v: Vec3, axis: Vec3, angle: Real) -> Vec3 {
    let (sin, cos) = angle.sin_cos();
    v * cos + axis.cross(v) * sin + axis * axis.dot(v) * (1.0 - cos)
}

/// The camera's unit screen directions: right and up as the image shows them, and forward.
fn basis(camera: &Camera) -> Option<(Vec3, Vec3, Vec3)> {
    let forward = (camera.look_at - camera.eye).try_normalize()?;
    let right = forward.cross(camera.up).try_normalize()?;
    Some((right, right.cross(forward), forward))
}

/// `camera` orbited about its look-at point: `yaw` radians about the up vector (positive moves
/// the eye towards the camera's right, counter-clockwise about `up` seen from above), then
/// `pitch` radians towards `up` (positive raises the eye). The distance to the look-at point is kept;
/// the pitch stops [`MIN_POLAR`] short of `up` and of its opposite, where the view would be
/// undefined. A degenerate camera is returned unchanged.
pub fn orbit(camera: &Camera, yaw: Real, pitch: Real) -> Camera {
    let Some(up) = camera.up.try_normalize() else {
        return camera.clone();
    };
    let offset = rotate(camera.eye - camera.look_at, up, yaw);
    let Some(towards_up) = offset.cross(up).try_normalize() else {
        return camera.clone();
    };
    // The angle from `up`, clamped: pitch only as far as the allowed band lets it.
    let polar = (offset.normalize().dot(up)).clamp(-1.0, 1.0).acos();
    let target = (polar - pitch).clamp(MIN_POLAR, consts::PI - MIN_POLAR);
    let offset = rotate(offset, towards_up, polar - target);
    Camera {
        eye: camera.look_at + offset,
        ..camera.clone()
    }
}

/// `camera` moved sideways by `right` and `up` scene units along its screen axes: eye and
/// look-at move together, so the view direction is kept.
pub fn pan(camera: &Camera, right: Real, up: Real) -> Camera {
    let Some((r, u, _)) = basis(camera) else {
        return camera.clone();
    };
    let shift = r * right + u * up;
    Camera {
        eye: camera.eye + shift,
        look_at: camera.look_at + shift,
        ..camera.clone()
    }
}

/// `camera` with its eye moved towards (`factor` < 1) or away from (`factor` > 1) the look-at
/// point, along the view direction; the distance stays within [`MIN_DISTANCE`, `MAX_DISTANCE`].
/// A factor that is not finite and positive leaves the camera as it is.
pub fn dolly(camera: &Camera, factor: Real) -> Camera {
    let offset = camera.eye - camera.look_at;
    let distance = offset.length();
    if !(factor.is_finite() && factor > 0.0 && distance > 0.0) {
        return camera.clone();
    }
    let wanted = (distance * factor).clamp(MIN_DISTANCE, MAX_DISTANCE);
    Camera {
        eye: camera.look_at + offset * (wanted / distance),
        ..camera.clone()
    }
}

/// `camera` moved (eye and look-at together) by `forward` scene units along the view direction,
/// `right` along the screen's right and `up` along the scene's up vector: flying.
pub fn walk(camera: &Camera, forward: Real, right: Real, up: Real) -> Camera {
    let (Some((r, _, f)), Some(world_up)) = (basis(camera), camera.up.try_normalize()) else {
        return camera.clone();
    };
    let shift = f * forward + r * right + world_up * up;
    Camera {
        eye: camera.eye + shift,
        look_at: camera.look_at + shift,
        ..camera.clone()
    }
}

/// The distance from the eye to the look-at point.
pub fn distance(camera: &Camera) -> Real {
    (camera.look_at - camera.eye).length()
}

/// The size of one pixel of a `height`-pixel image, in scene units, on the plane through the
/// look-at point: dragging by one pixel pans by this much, so the point under the cursor follows
/// it.
pub fn pixel_size_at_target(camera: &Camera, height: u32) -> Real {
    2.0 * distance(camera) * (0.5 * camera.fov_y_deg).to_radians().tan() / height.max(1) as Real
}

/// `camera` orbited about the point `pivot` (a point of the scene the user grabbed): `yaw`
/// radians about the up vector through `pivot`, then `pitch` radians about the camera's right
/// axis through `pivot`, eye and view direction turned together, so that `pivot` stays where it
/// is on the screen. As in [`orbit`] (which is this with `pivot` the look-at point) positive
/// yaw moves the eye towards the camera's right and positive pitch raises it, and the view
/// direction stops [`MIN_POLAR`] short of `up` and of its opposite. A degenerate camera is
/// returned unchanged.
pub fn orbit_about(camera: &Camera, pivot: Vec3, yaw: Real, pitch: Real) -> Camera {
    let Some(up) = camera.up.try_normalize() else {
        return camera.clone();
    };
    // `back` points from the look-at point to the eye, as `orbit`'s offset does.
    let back = rotate(camera.eye - camera.look_at, up, yaw);
    let arm = rotate(camera.eye - pivot, up, yaw);
    let (Some(towards_up), Some(unit_back)) =
        (back.cross(up).try_normalize(), back.try_normalize())
    else {
        return camera.clone();
    };
    let polar = unit_back.dot(up).clamp(-1.0, 1.0).acos();
    let target = (polar - pitch).clamp(MIN_POLAR, consts::PI - MIN_POLAR);
    let (back, arm) = (
        rotate(back, towards_up, polar - target),
        rotate(arm, towards_up, polar - target),
    );
    let eye = pivot + arm;
    Camera {
        eye,
        look_at: eye - back,
        ..camera.clone()
    }
}

/// `camera` with its eye moved towards (`factor` < 1) or away from (`factor` > 1) the scene
/// point `point` (the one under the cursor), the look-at point moved alike so that the view
/// direction is kept and `point` stays where it is on the screen. The distance to `point` stays
/// within [`MIN_DISTANCE`, `MAX_DISTANCE`]; a factor that is not finite and positive, or a
/// point at the eye, leaves the camera as it is.
pub fn dolly_toward(camera: &Camera, point: Vec3, factor: Real) -> Camera {
    let offset = camera.eye - point;
    let distance = offset.length();
    if !(factor.is_finite() && factor > 0.0 && distance > 0.0 && distance.is_finite()) {
        return camera.clone();
    }
    let wanted = (distance * factor).clamp(MIN_DISTANCE, MAX_DISTANCE);
    let shift = offset * (wanted / distance) - offset;
    Camera {
        eye: camera.eye + shift,
        look_at: camera.look_at + shift,
        ..camera.clone()
    }
}

/// How far `point` lies in front of `camera`'s eye, along the view direction (its depth).
pub fn depth(camera: &Camera, point: Vec3) -> Option<Real> {
    let (_, _, forward) = basis(camera)?;
    let d = (point - camera.eye).dot(forward);
    (d.is_finite() && d > 0.0).then_some(d)
}

/// The size of one pixel of a `height`-pixel image, in scene units, at `depth` in front of the
/// eye: panning by that much per pixel dragged keeps a point at that depth under the cursor.
pub fn pixel_size_at_depth(camera: &Camera, depth: Real, height: u32) -> Real {
    2.0 * depth * (0.5 * camera.fov_y_deg).to_radians().tan() / height.max(1) as Real
}

/// The camera the user moves, the scene's camera it started from, and the point it turns
/// about.
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    home: Camera,
    current: Camera,
    /// What orbiting turns about and panning keeps under the cursor: the scene point last
    /// grabbed ([`Self::grab`]), at first the scene camera's look-at point.
    pivot: Vec3,
}

impl Rig {
    /// A rig at `home`, the scene's camera.
    pub fn new(home: Camera) -> Self {
        Self {
            current: home.clone(),
            pivot: home.look_at,
            home,
        }
    }

    /// The point orbiting turns about.
    pub fn pivot(&self) -> Vec3 {
        self.pivot
    }

    /// A drag starts over `point`, the scene point under the cursor: it becomes the pivot.
    /// Over the sky (`None`) the pivot stays where it was.
    pub fn grab(&mut self, point: Option<Vec3>) {
        if let Some(point) = point.filter(|p| p.is_finite()) {
            self.pivot = point;
        }
    }

    /// The camera as moved so far.
    pub fn camera(&self) -> &Camera {
        &self.current
    }

    /// The scene's camera.
    pub fn home(&self) -> &Camera {
        &self.home
    }

    /// Replaces the current camera with `f` of it; returns whether it changed.
    fn apply(&mut self, f: impl FnOnce(&Camera) -> Camera) -> bool {
        let next = f(&self.current);
        let changed = next != self.current;
        self.current = next;
        changed
    }

    /// Orbits about the pivot (see [`orbit_about`]); returns whether the camera changed.
    pub fn orbit(&mut self, yaw: Real, pitch: Real) -> bool {
        let pivot = self.pivot;
        self.apply(|c| orbit_about(c, pivot, yaw, pitch))
    }

    /// Pans by a drag of `dx`, `dy` pixels (x right, y down) in a `height`-pixel image, so that
    /// the scene at the pivot's depth follows the cursor (at the look-at distance if the pivot
    /// is behind the eye); returns whether the camera changed.
    pub fn pan_pixels(&mut self, dx: Real, dy: Real, height: u32) -> bool {
        let scale = match depth(&self.current, self.pivot) {
            Some(d) => pixel_size_at_depth(&self.current, d, height),
            None => pixel_size_at_target(&self.current, height),
        };
        // Dragging right moves the scene right, so the camera goes left; y grows downwards.
        self.apply(|c| pan(c, -dx * scale, dy * scale))
    }

    /// Dollies towards `point` (the scene point under the cursor, see [`dolly_toward`]), or
    /// towards the look-at point over the sky (see [`dolly`]); returns whether the camera
    /// changed.
    pub fn dolly(&mut self, point: Option<Vec3>, factor: Real) -> bool {
        match point.filter(|p| p.is_finite()) {
            Some(p) => self.apply(|c| dolly_toward(c, p, factor)),
            None => self.apply(|c| dolly(c, factor)),
        }
    }

    /// Walks (see [`walk`]); returns whether the camera changed.
    pub fn walk(&mut self, forward: Real, right: Real, up: Real) -> bool {
        self.apply(|c| walk(c, forward, right, up))
    }

    /// Puts the camera at `camera` (a frame of the scene's camera path), the scene's camera
    /// and the pivot kept; returns whether it changed.
    pub fn place(&mut self, camera: Camera) -> bool {
        self.apply(move |_| camera)
    }

    /// Back to the scene's camera, exactly, and the pivot to its look-at point; returns
    /// whether the camera changed.
    pub fn reset(&mut self) -> bool {
        let changed = self.current != self.home;
        self.current = self.home.clone();
        self.pivot = self.home.look_at;
        changed
    }

    /// A new scene camera (the scene file was saved with another camera): the view goes to it,
    /// as after [`Self::reset`].
    pub fn rehome(&mut self, home: Camera) {
        *self = Self::new(home);
    }
}

/// Frame `frame` of the `frames`-frame orbit that `--fps-test` replays: a swing about the
/// look-at point of ±30° in yaw, with the eye bobbing ±10° up and down twice per swing. Each
/// frame is computed from `home` directly (not from the previous frame), so the sequence is the
/// same on every run and for every thread count.
pub fn scripted_orbit(home: &Camera, frame: u32, frames: u32) -> Camera {
    let t = frame as Real / frames.max(1) as Real;
    let yaw = (30.0 as Real).to_radians() * (consts::TAU * t).sin();
    let pitch = (10.0 as Real).to_radians() * (2.0 * consts::TAU * t).sin();
    orbit(home, yaw, pitch)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::camera::oblique;

    fn view(c: &Camera) -> Vec3 {
        (c.look_at - c.eye).normalize()
    }

    #[test]
    fn orbit_keeps_the_distance_and_the_target_and_moves_the_eye() {
        let c = oblique();
        let d = distance(&c);
        for (yaw, pitch) in [
            (0.3, 0.0),
            (0.0, 0.2),
            (-2.0, -0.4),
            (4.0, 1.0),
            (0.01, -3.0),
        ] {
            let o = orbit(&c, yaw, pitch);
            assert_eq!(o.look_at, c.look_at);
            assert!(
                (distance(&o) - d).abs() < 1e-12 * d,
                "{yaw}, {pitch}: distance {} != {d}",
                distance(&o)
            );
            assert!(
                (o.eye - c.eye).length() > 1e-3,
                "{yaw}, {pitch}: eye did not move"
            );
        }
    }

    #[test]
    fn orbit_yaw_turns_about_up_and_pitch_raises_the_eye() {
        let c = Camera::default();
        // Eye at the origin, target 40 ahead: a quarter turn puts the eye on the target's side.
        let o = orbit(&c, consts::FRAC_PI_2, 0.0);
        assert!(
            (o.eye - Vec3::new(40.0, 0.0, -40.0)).length() < 1e-9,
            "{:?}",
            o.eye
        );
        let raised = orbit(&c, 0.0, 0.1);
        assert!(raised.eye.y > 0.0);
        let height = 40.0 * (0.1 as Real).sin();
        assert!((raised.eye.y - height).abs() < 1e-9, "{:?}", raised.eye);
    }

    #[test]
    fn orbit_never_looks_along_up() {
        let c = oblique();
        let up = c.up.normalize();
        for pitch in [10.0, -10.0, consts::PI, -consts::PI] {
            let o = orbit(&c, 0.0, pitch);
            let angle = view(&o).dot(up).clamp(-1.0, 1.0).acos();
            assert!(
                (MIN_POLAR * 0.999..=consts::PI - MIN_POLAR * 0.999).contains(&angle),
                "pitch {pitch}: view at {angle} rad from up"
            );
            assert!((distance(&o) - distance(&c)).abs() < 1e-9);
            // The projection still works: no NaN in a ray.
            let ray = o.projection(10, 10).ray(5.0, 5.0);
            assert!(ray.dir.is_finite(), "pitch {pitch}: {ray:?}");
        }
    }

    #[test]
    fn pan_keeps_the_view_direction_and_moves_sideways() {
        let c = oblique();
        for (r, u) in [(1.0, 0.0), (0.0, -3.0), (12.5, 7.25)] {
            let p = pan(&c, r, u);
            assert!((view(&p) - view(&c)).length() < 1e-12, "{r}, {u}");
            let shift = p.eye - c.eye;
            assert!((shift.length() - (r * r + u * u).sqrt()).abs() < 1e-9);
            assert!(
                shift.dot(view(&c)).abs() < 1e-9,
                "pan must not move along the view"
            );
            assert!((p.look_at - c.look_at - shift).length() < 1e-9);
        }
    }

    #[test]
    fn pan_pixels_follows_the_cursor_at_the_target() {
        // Default camera, 1000 px high: the 20-unit view plane at the 40-unit target.
        let mut rig = Rig::new(Camera::default());
        rig.pan_pixels(100.0, 0.0, 1000);
        // A 100 px drag to the right is 2 units; the camera moves left so the scene moves right.
        assert!((rig.camera().eye - Vec3::new(-2.0, 0.0, 0.0)).length() < 1e-9);
        assert!((view(rig.camera()) - -Vec3::Z).length() < 1e-12);
    }

    #[test]
    fn dolly_moves_along_the_view_and_stays_in_range() {
        let c = oblique();
        let d = distance(&c);
        let near = dolly(&c, 0.5);
        assert!((distance(&near) - d * 0.5).abs() < 1e-9);
        assert!((view(&near) - view(&c)).length() < 1e-12);
        assert_eq!(near.look_at, c.look_at);
        assert!((distance(&dolly(&c, 1e-30)) - MIN_DISTANCE).abs() < 1e-12);
        assert!((distance(&dolly(&c, 1e30)) - MAX_DISTANCE).abs() < 1e-3);
        for bad in [0.0, -1.0, Real::NAN, Real::INFINITY] {
            assert_eq!(dolly(&c, bad), c, "factor {bad}");
        }
    }

    #[test]
    fn walk_moves_eye_and_target_together() {
        let c = Camera::default();
        let w = walk(&c, 5.0, 2.0, 1.0);
        assert!(
            (w.eye - Vec3::new(2.0, 1.0, -5.0)).length() < 1e-12,
            "{:?}",
            w.eye
        );
        assert!((w.look_at - Vec3::new(2.0, 1.0, -45.0)).length() < 1e-12);
    }

    #[test]
    fn reset_restores_the_scene_camera_exactly() {
        let home = oblique();
        let mut rig = Rig::new(home.clone());
        assert!(rig.orbit(0.7, 0.3));
        assert!(rig.pan_pixels(13.0, -40.0, 480));
        assert!(rig.dolly(None, 0.37));
        rig.grab(Some(Vec3::new(1.0, 2.0, -30.0)));
        assert!(rig.orbit(-0.2, 0.1));
        assert!(rig.dolly(Some(Vec3::new(0.0, 0.0, -20.0)), 0.8));
        assert!(rig.walk(1.5, -2.0, 0.25));
        assert_ne!(rig.camera(), &home);
        assert!(rig.reset());
        assert_eq!(rig.camera(), &home);
        assert_eq!(rig.home(), &home);
        assert!(!rig.reset(), "a second reset changes nothing");
        assert_eq!(
            rig.pivot(),
            home.look_at,
            "the pivot is home's look-at point again"
        );
    }

    /// Where `p` appears on `c`'s screen: its coordinates along the camera's right and up,
    /// divided by its depth.
    fn on_screen(c: &Camera, p: Vec3) -> (Real, Real) {
        let (r, u, f) = basis(c).unwrap();
        let d = p - c.eye;
        (d.dot(r) / d.dot(f), d.dot(u) / d.dot(f))
    }

    #[test]
    fn orbit_about_a_pivot_keeps_it_in_place_on_the_screen() {
        let c = oblique();
        let pivot = Vec3::new(4.0, -1.0, -25.0);
        for (yaw, pitch) in [(0.3, 0.0), (0.0, 0.2), (-1.0, -0.4), (2.5, 0.7)] {
            let o = orbit_about(&c, pivot, yaw, pitch);
            assert!(
                ((o.eye - pivot).length() - (c.eye - pivot).length()).abs() < 1e-9,
                "{yaw}, {pitch}: the distance to the pivot is kept"
            );
            let (before, after) = (on_screen(&c, pivot), on_screen(&o, pivot));
            assert!(
                (before.0 - after.0).abs() < 1e-9 && (before.1 - after.1).abs() < 1e-9,
                "{yaw}, {pitch}: the pivot moved on screen from {before:?} to {after:?}"
            );
            assert!((o.eye - c.eye).length() > 1e-3, "{yaw}, {pitch}: eye moved");
            assert_eq!(o.up, c.up);
        }
        // About the look-at point it is the plain orbit.
        let (a, b) = (orbit_about(&c, c.look_at, 0.4, 0.2), orbit(&c, 0.4, 0.2));
        assert!((a.eye - b.eye).length() < 1e-9 && (a.look_at - b.look_at).length() < 1e-9);
        // The pitch stops short of looking straight down.
        let down = orbit_about(&Camera::default(), Vec3::new(0.0, 0.0, -10.0), 0.0, 10.0);
        let polar = view(&down).dot(Vec3::Y).acos();
        assert!((polar - (consts::PI - MIN_POLAR)).abs() < 1e-9, "{polar}");
    }

    #[test]
    fn dolly_toward_a_point_keeps_it_in_place_and_the_view_direction() {
        let c = oblique();
        let point = Vec3::new(6.0, 3.0, -15.0);
        let near = dolly_toward(&c, point, 0.5);
        assert!(((near.eye - point).length() - 0.5 * (c.eye - point).length()).abs() < 1e-9);
        assert!((view(&near) - view(&c)).length() < 1e-12);
        let (before, after) = (on_screen(&c, point), on_screen(&near, point));
        assert!((before.0 - after.0).abs() < 1e-9 && (before.1 - after.1).abs() < 1e-9);
        assert!(
            ((dolly_toward(&c, point, 1e-30).eye - point).length() - MIN_DISTANCE).abs() < 1e-9
        );
        for bad in [0.0, -1.0, Real::NAN, Real::INFINITY] {
            assert_eq!(dolly_toward(&c, point, bad), c, "factor {bad}");
        }
        assert_eq!(dolly_toward(&c, c.eye, 0.5), c, "a point at the eye");
    }

    #[test]
    fn grabbing_the_sky_keeps_the_last_pivot_and_panning_follows_the_pivot() {
        let mut rig = Rig::new(Camera::default());
        assert_eq!(rig.pivot(), Camera::default().look_at);
        rig.grab(None);
        assert_eq!(rig.pivot(), Camera::default().look_at);
        let grabbed = Vec3::new(1.0, -2.0, -20.0);
        rig.grab(Some(grabbed));
        rig.grab(None);
        rig.grab(Some(Vec3::NAN));
        assert_eq!(rig.pivot(), grabbed);
        // At depth 20 a 1000-pixel image spans 10 units: a 100-pixel drag pans by 1.
        rig.pan_pixels(100.0, 0.0, 1000);
        assert!((rig.camera().eye - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-9);
    }

    #[test]
    fn scripted_orbit_is_deterministic_and_moves() {
        let home = Camera::default();
        let a: Vec<_> = (0..50).map(|i| scripted_orbit(&home, i, 50)).collect();
        let b: Vec<_> = (0..50).map(|i| scripted_orbit(&home, i, 50)).collect();
        assert_eq!(a, b);
        assert_eq!(a[0], orbit(&home, 0.0, 0.0));
        let distinct = a.windows(2).filter(|w| w[0] != w[1]).count();
        assert_eq!(distinct, 49, "every frame is a new camera");
        for c in &a {
            assert!((distance(c) - 40.0).abs() < 1e-9);
        }
    }
}
