//! Camera controls for the interactive window: orbit about the look-at point, pan, dolly, walk
//! and reset, plus the scripted orbit that `--fps-test` replays.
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

/// The camera the user moves, and the scene's camera it started from.
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    home: Camera,
    current: Camera,
}

impl Rig {
    /// A rig at `home`, the scene's camera.
    pub fn new(home: Camera) -> Self {
        Self {
            current: home.clone(),
            home,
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

    /// Orbits (see [`orbit`]); returns whether the camera changed.
    pub fn orbit(&mut self, yaw: Real, pitch: Real) -> bool {
        self.apply(|c| orbit(c, yaw, pitch))
    }

    /// Pans by a drag of `dx`, `dy` pixels (x right, y down) in a `height`-pixel image, so that
    /// the scene at the look-at distance follows the cursor; returns whether the camera changed.
    pub fn pan_pixels(&mut self, dx: Real, dy: Real, height: u32) -> bool {
        let scale = pixel_size_at_target(&self.current, height);
        // Dragging right moves the scene right, so the camera goes left; y grows downwards.
        self.apply(|c| pan(c, -dx * scale, dy * scale))
    }

    /// Dollies (see [`dolly`]); returns whether the camera changed.
    pub fn dolly(&mut self, factor: Real) -> bool {
        self.apply(|c| dolly(c, factor))
    }

    /// Walks (see [`walk`]); returns whether the camera changed.
    pub fn walk(&mut self, forward: Real, right: Real, up: Real) -> bool {
        self.apply(|c| walk(c, forward, right, up))
    }

    /// Back to the scene's camera, exactly; returns whether the camera changed.
    pub fn reset(&mut self) -> bool {
        let changed = self.current != self.home;
        self.current = self.home.clone();
        changed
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

    /// A camera that is not axis-aligned, so that no test passes by symmetry alone.
    fn oblique() -> Camera {
        Camera {
            eye: Vec3::new(3.0, 7.0, 20.0),
            look_at: Vec3::new(-2.0, 1.0, -35.0),
            up: Vec3::new(0.1, 1.0, 0.05),
            fov_y_deg: 40.0,
        }
    }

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
        assert!(rig.dolly(0.37));
        assert!(rig.walk(1.5, -2.0, 0.25));
        assert_ne!(rig.camera(), &home);
        assert!(rig.reset());
        assert_eq!(rig.camera(), &home);
        assert_eq!(rig.home(), &home);
        assert!(!rig.reset(), "a second reset changes nothing");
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
