//! Camera paths: how a scene's camera moves over the frames of an animation, as a scene file's
//! `animation` gives it (docs/scene-format.md, Animation): an [`Orbit`] about an axis, or a
//! spline through [`Keyframes`]. A path is a pure function from a frame number and the scene's
//! own camera to a camera, so that any frame renders on its own, alike on every run, whether the
//! window plays the path or the command line renders one frame of it.

use crate::camera::Camera;
use crate::math::{consts, Real, Similarity, Vec3};
use std::ops::{Add, Mul, Sub};

/// The rate an orbit plays at, in frames per second; keyframes give their own.
pub const ORBIT_FPS: Real = 24.0;

/// A scene's camera path.
#[derive(Clone, Debug, PartialEq)]
pub enum CameraPath {
    /// Turns about an axis.
    Orbit(Orbit),
    /// Through keyframes.
    Keys(Keyframes),
}

impl CameraPath {
    /// Frames in the path (≥ 1).
    pub fn frames(&self) -> u32 {
        match self {
            Self::Orbit(orbit) => orbit.frames(),
            Self::Keys(keys) => keys.frames(),
        }
    }

    /// The camera of frame `frame` (0-based; frames past the end are clamped to the last,
    /// or for an orbit wrap around), given the scene's own camera `base`.
    pub fn camera(&self, base: &Camera, frame: u32) -> Camera {
        match self {
            Self::Orbit(orbit) => orbit.camera(base, frame),
            Self::Keys(keys) => keys.camera(base, frame),
        }
    }

    /// The rate the path plays at, in frames per second: the keyframes' `fps`, or
    /// [`ORBIT_FPS`] for an orbit.
    pub fn fps(&self) -> Real {
        match self {
            Self::Orbit(_) => ORBIT_FPS,
            Self::Keys(keys) => keys.fps,
        }
    }

    /// The same path for a scene moved by `by` ([`crate::scene::Scene::transformed`]): given
    /// the moved scene's camera, every frame is the moved camera of the same frame.
    pub fn transformed(&self, by: &Similarity) -> Self {
        match self {
            Self::Orbit(orbit) => Self::Orbit(Orbit {
                center: orbit.center.map(|c| by.point(c)),
                axis: orbit.axis.map(|a| by.vector(a)),
                ..orbit.clone()
            }),
            Self::Keys(keys) => Self::Keys(Keyframes {
                fps: keys.fps,
                keys: keys
                    .keys
                    .iter()
                    .map(|k| Keyframe {
                        eye: by.point(k.eye),
                        look_at: by.point(k.look_at),
                        ..k.clone()
                    })
                    .collect(),
            }),
        }
    }
}

/// The camera turned about an axis: frame k turns eye, look-at point and up by
/// 2π·`turns`·k/`frames` about the axis through `center`, right-handed about `axis`. With a
/// whole number of turns, frame `frames` would be frame 0 again, so frames 0 to `frames` − 1
/// loop seamlessly.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    /// Frames in the path; 0 counts as 1.
    pub frames: u32,
    /// A point on the axis; `None`: the camera's look-at point.
    pub center: Option<Vec3>,
    /// The axis's direction, of any length but zero; `None`: the camera's up.
    pub axis: Option<Vec3>,
    /// Full turns over the frames; negative turns go the other way.
    pub turns: Real,
}

impl Orbit {
    /// Frames in the path (≥ 1).
    pub fn frames(&self) -> u32 {
        self.frames.max(1)
    }

    /// The angle frame `frame` is turned by, in radians; frames past the end wrap around.
    pub fn angle(&self, frame: u32) -> Real {
        let frames = self.frames();
        consts::TAU * self.turns * ((frame % frames) as Real / frames as Real)
    }

    /// The camera of frame `frame` ([`Self::angle`]), `base` turned. Frame 0 is `base` itself,
    /// bit for bit. An axis of zero length or an angle that is not finite (neither loads from
    /// a scene file) leave `base` as it is.
    pub fn camera(&self, base: &Camera, frame: u32) -> Camera {
        let angle = self.angle(frame);
        let axis = self.axis.unwrap_or(base.up).try_normalize();
        let (Some(axis), true) = (axis, angle != 0.0 && angle.is_finite()) else {
            return base.clone();
        };
        let center = self.center.unwrap_or(base.look_at);
        let turn = Similarity::rotation(axis, angle);
        // Turned as offsets from the centre, not through a composed translation: a point near
        // the axis keeps its precision however far the axis is from the origin.
        let about = |p: Vec3| center + turn.vector(p - center);
        Camera {
            eye: about(base.eye),
            look_at: about(base.look_at),
            up: turn.vector(base.up),
            fov_y_deg: base.fov_y_deg,
        }
    }
}

/// A camera that passes through keyframes: eye, look-at point and field of view follow a
/// cubic Hermite spline of time through the keys, with Catmull–Rom tangents; up is the
/// scene camera's. Frame k is at time `keys[0].time + k / fps`.
///
/// A scene file's keyframes are checked at load: at least two, times strictly increasing,
/// every key a usable camera ([`Camera::is_usable`]). Between keys the spline can still make
/// a camera that is not (the eye passing through the look-at point, the view swinging
/// parallel to up): that frame is the nearer key's camera instead, and the field of view never
/// leaves the range the keys span. Keyframes built in code are taken as they are; no input
/// makes [`Self::camera`] panic (no keys: the scene's camera).
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframes {
    /// Frames per second.
    pub fps: Real,
    /// The keys, in strictly increasing time.
    pub keys: Vec<Keyframe>,
}

/// One key of [`Keyframes`].
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframe {
    /// When the camera is here, in seconds.
    pub time: Real,
    /// Eye position.
    pub eye: Vec3,
    /// The point looked at.
    pub look_at: Vec3,
    /// Full vertical field of view, in degrees; `None`: the scene camera's.
    pub fov_y_deg: Option<Real>,
}

impl Keyframe {
    /// The key as a camera, with `base`'s up and, unless the key has its own, field of view.
    fn camera(&self, base: &Camera) -> Camera {
        Camera {
            eye: self.eye,
            look_at: self.look_at,
            up: base.up,
            fov_y_deg: self.fov_y_deg.unwrap_or(base.fov_y_deg),
        }
    }
}

/// Slack in counting frames: a span that is a whole number of frames but computes a hair short
/// of it ((0.3 − 0.1)·10 = 1.9999999999999998) still ends on a frame at the last key.
const FRAME_SLACK: Real = 1e-9;

impl Keyframes {
    /// Frames in the path, floor((last time − first time)·fps + 10⁻⁹) + 1: from the first key
    /// to the last (1 for fewer than two keys; at most `u32::MAX`).
    pub fn frames(&self) -> u32 {
        let (Some(first), Some(last)) = (self.keys.first(), self.keys.last()) else {
            return 1;
        };
        let span = (last.time - first.time) * self.fps + FRAME_SLACK;
        // `as` saturates, and takes NaN to 0.
        let whole = if span > 0.0 { span.floor() as u32 } else { 0 };
        whole.saturating_add(1)
    }

    /// The time of frame `frame`, in seconds: `keys[0].time + frame / fps`, frames past the
    /// end clamped to the last, and never past the last key.
    pub fn time(&self, frame: u32) -> Real {
        let (Some(first), Some(last)) = (self.keys.first(), self.keys.last()) else {
            return 0.0;
        };
        let frame = frame.min(self.frames() - 1);
        let t = first.time + frame as Real / self.fps;
        // Written so that NaN (a zero fps) lands on the first key.
        if t >= last.time {
            last.time
        } else if t > first.time {
            t
        } else {
            first.time
        }
    }

    /// The camera of frame `frame` ([`Self::time`]), given the scene's camera `base`.
    pub fn camera(&self, base: &Camera, frame: u32) -> Camera {
        self.camera_at(base, self.time(frame))
    }

    /// The camera at `time` seconds (clamped to the keys' times), given the scene's camera
    /// `base`: at a key's time exactly that key.
    pub fn camera_at(&self, base: &Camera, time: Real) -> Camera {
        let keys = &self.keys;
        let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
            return base.clone();
        };
        let t = if time >= last.time {
            last.time
        } else if time > first.time {
            time
        } else {
            first.time
        };
        // The key at or before t, and the segment from it (the last segment at the last key).
        let at_or_before = keys.partition_point(|k| k.time <= t).max(1) - 1;
        if keys[at_or_before].time == t || keys.len() == 1 {
            return keys[at_or_before].camera(base);
        }
        let k = at_or_before.min(keys.len() - 2);
        let (a, b) = (&keys[k], &keys[k + 1]);
        let h = b.time - a.time;
        if h.is_nan() || h <= 0.0 {
            // Times out of order (keyframes built in code): no segment to interpolate.
            return a.camera(base);
        }
        let s = ((t - a.time) / h).clamp(0.0, 1.0);
        let fov = |key: &Keyframe| key.fov_y_deg.unwrap_or(base.fov_y_deg);
        let (low, high) = keys
            .iter()
            .map(fov)
            .fold((Real::MAX, Real::MIN), |(l, h), f| (l.min(f), h.max(f)));
        let camera = Camera {
            eye: self.spline(k, s, |key| key.eye),
            look_at: self.spline(k, s, |key| key.look_at),
            up: base.up,
            fov_y_deg: self.spline(k, s, fov).clamp(low, high),
        };
        if camera.is_usable() {
            camera
        } else if s < 0.5 {
            a.camera(base)
        } else {
            b.camera(base)
        }
    }

    /// The value `of` each key, interpolated at fraction `s` of the segment from key `k` to
    /// key k + 1: the cubic Hermite spline
    ///
    /// p(s) = (2s³ − 3s² + 1) p_k + (s³ − 2s² + s) h m_k + (−2s³ + 3s²) p_{k+1} + (s³ − s²) h m_{k+1},
    ///
    /// h = t_{k+1} − t_k, with the Catmull–Rom tangents of non-uniform times
    /// m_i = (p_{i+1} − p_{i−1}) / (t_{i+1} − t_{i−1}), one-sided at the ends
    /// (m_0 = (p_1 − p_0) / (t_1 − t_0), and alike at the last key): Wikipedia, "Cubic Hermite
    /// spline", sections "Interpolation on an arbitrary interval" and "Catmull–Rom spline".
    /// The path passes through every key at its time, and its derivative is continuous, as
    /// both segments meeting at a key use the same tangent there.
    fn spline<T>(&self, k: usize, s: Real, of: impl Fn(&Keyframe) -> T) -> T
    where
        T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Real, Output = T>,
    {
        let keys = &self.keys;
        let h = keys[k + 1].time - keys[k].time;
        // h·m_i, as the difference times h over the neighbours' time span (at most 1), so that
        // keys very close in time cannot overflow a tangent.
        let scaled_tangent = |i: usize| {
            let (before, after) = (i.saturating_sub(1), (i + 1).min(keys.len() - 1));
            let span = keys[after].time - keys[before].time;
            (of(&keys[after]) - of(&keys[before])) * (h / span)
        };
        let (s2, s3) = (s * s, s * s * s);
        of(&keys[k]) * (2.0 * s3 - 3.0 * s2 + 1.0)
            + scaled_tangent(k) * (s3 - 2.0 * s2 + s)
            + of(&keys[k + 1]) * (-2.0 * s3 + 3.0 * s2)
            + scaled_tangent(k + 1) * (s3 - s2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::camera::oblique;

    fn orbit(frames: u32, turns: Real) -> Orbit {
        Orbit {
            frames,
            center: Some(Vec3::new(1.0, 2.0, -30.0)),
            axis: Some(Vec3::new(0.0, 2.5, 0.0)),
            turns,
        }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-12 * (1.0 + b.length())
    }

    /// Whether `c` is `base` with every point p moved to centre + `turn`(p − centre) and up
    /// turned alike.
    fn turned(c: &Camera, base: &Camera, centre: Vec3, turn: impl Fn(Vec3) -> Vec3) -> bool {
        close(c.eye, centre + turn(base.eye - centre))
            && close(c.look_at, centre + turn(base.look_at - centre))
            && close(c.up, turn(base.up))
            && c.fov_y_deg == base.fov_y_deg
    }

    #[test]
    fn frame_0_of_an_orbit_is_the_base_camera_bit_for_bit_and_the_last_loops_to_it() {
        let base = oblique();
        for turns in [1.0, -0.5, 3.7, 0.0] {
            let o = orbit(120, turns);
            assert_eq!(o.camera(&base, 0), base, "{turns}");
            assert_eq!(o.camera(&base, 120), base, "frame 120 wraps to 0");
            assert_eq!(o.camera(&base, 121), o.camera(&base, 1), "and on");
        }
        // One turn: the frame after the last is frame 0, so the last is one step short of it.
        let o = orbit(120, 1.0);
        let last = o.camera(&base, 119);
        let step = Similarity::rotation(Vec3::Y, consts::TAU / 120.0);
        let centre = o.center.unwrap();
        assert!(turned(&base, &last, centre, |v| step.vector(v)));
    }

    #[test]
    fn a_quarter_turn_about_y_is_a_right_handed_90_degree_turn() {
        let base = oblique();
        let o = orbit(120, 1.0);
        let centre = o.center.unwrap();
        // Right-handed about +y: x goes to −z, z to x.
        let quarter = |v: Vec3| Vec3::new(v.z, v.y, -v.x);
        assert!(turned(&o.camera(&base, 30), &base, centre, quarter));
        assert!((o.angle(30) - consts::FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn half_a_turn_mirrors_through_the_axis() {
        let base = oblique();
        let o = orbit(120, 1.0);
        let half = |v: Vec3| Vec3::new(-v.x, v.y, -v.z);
        assert!(turned(&o.camera(&base, 60), &base, o.center.unwrap(), half));
    }

    #[test]
    fn negative_turns_go_the_other_way() {
        let base = oblique();
        let back = orbit(120, -1.0);
        let other_way = |v: Vec3| Vec3::new(-v.z, v.y, v.x);
        let centre = back.center.unwrap();
        assert!(turned(&back.camera(&base, 30), &base, centre, other_way));
        // Three quarters forwards is one quarter back.
        let ahead = orbit(120, 1.0).camera(&base, 90);
        assert!(turned(&ahead, &base, centre, other_way));
    }

    #[test]
    fn an_orbit_turns_about_the_look_at_point_and_up_unless_told_otherwise() {
        let base = oblique();
        let default = Orbit {
            frames: 7,
            center: None,
            axis: None,
            turns: 1.0,
        };
        let explicit = Orbit {
            center: Some(base.look_at),
            axis: Some(base.up),
            ..default.clone()
        };
        for frame in 0..7 {
            let c = default.camera(&base, frame);
            assert_eq!(c, explicit.camera(&base, frame));
            assert_eq!(c.look_at, base.look_at, "the centre stays put");
            let d = (base.eye - base.look_at).length();
            assert!(((c.eye - c.look_at).length() - d).abs() < 1e-12 * d);
            assert!(c.is_usable());
        }
    }

    #[test]
    fn degenerate_orbits_built_in_code_leave_the_camera_as_it_is() {
        let base = oblique();
        let zero_axis = Orbit {
            axis: Some(Vec3::ZERO),
            ..orbit(10, 1.0)
        };
        assert_eq!(zero_axis.camera(&base, 3), base);
        let no_frames = orbit(0, 1.0);
        assert_eq!(no_frames.frames(), 1);
        assert_eq!(no_frames.camera(&base, 5), base);
        let nan = orbit(10, Real::NAN);
        assert_eq!(nan.camera(&base, 3), base);
    }

    fn key(time: Real, eye: (Real, Real, Real), look_at: (Real, Real, Real)) -> Keyframe {
        Keyframe {
            time,
            eye: Vec3::from(eye),
            look_at: Vec3::from(look_at),
            fov_y_deg: None,
        }
    }

    /// Four keys at uneven times, the eye on a curve, the second key with its own field of view.
    fn path() -> Keyframes {
        let mut keys = vec![
            key(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, -40.0)),
            key(0.5, (10.0, 2.0, -5.0), (1.0, 0.0, -40.0)),
            key(1.25, (15.0, 4.0, -30.0), (0.0, -3.0, -50.0)),
            key(2.0, (0.0, 6.0, -60.0), (2.0, 0.0, -45.0)),
        ];
        keys[1].fov_y_deg = Some(50.0);
        Keyframes { fps: 4.0, keys }
    }

    #[test]
    fn keyframes_count_their_frames_from_the_first_key_to_the_last() {
        assert_eq!(path().frames(), 9);
        let timed = |times: &[Real], fps: Real| Keyframes {
            fps,
            keys: times
                .iter()
                .enumerate()
                .map(|(i, &t)| key(t, (i as Real, 0.0, 0.0), (0.0, 0.0, -40.0)))
                .collect(),
        };
        assert_eq!(timed(&[0.0, 2.0], 24.0).frames(), 49);
        assert_eq!(timed(&[0.0, 1.99], 24.0).frames(), 48);
        // (0.3 − 0.1)·10 is 1.9999999999999998: the slack still ends on the last key.
        let short = timed(&[0.1, 0.3], 10.0);
        assert_eq!(short.frames(), 3);
        assert_eq!(short.time(2), 0.3);
        assert_eq!(short.camera(&oblique(), 2).eye, Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(timed(&[5.0], 24.0).frames(), 1);
        assert_eq!(timed(&[], 24.0).frames(), 1);
        assert_eq!(timed(&[0.0, 1e300], 1e300).frames(), u32::MAX);
        assert_eq!(timed(&[0.0, 1.0], Real::NAN).frames(), 1);
    }

    #[test]
    fn keyframes_pass_through_every_key_exactly_at_its_time() {
        let (base, p) = (oblique(), path());
        for k in &p.keys {
            let c = p.camera_at(&base, k.time);
            assert_eq!((c.eye, c.look_at, c.up), (k.eye, k.look_at, base.up));
            assert_eq!(c.fov_y_deg, k.fov_y_deg.unwrap_or(base.fov_y_deg));
        }
        // At 4 fps the keys are frames 0, 2, 5 and 8; past the end is the last key.
        for (frame, k) in [0, 2, 5, 8].into_iter().zip(&p.keys) {
            assert_eq!(p.camera(&base, frame), p.camera_at(&base, k.time));
        }
        assert_eq!(p.camera(&base, 9), p.camera(&base, 8));
        assert_eq!(p.camera(&base, u32::MAX), p.camera(&base, 8));
        assert_eq!(p.camera_at(&base, -3.0), p.camera(&base, 0));
        // Between keys it is a curve, not the straight line between them.
        let between = p.camera_at(&base, 0.25);
        let straight = 0.5 * (p.keys[0].eye + p.keys[1].eye);
        assert!((between.eye - straight).length() > 0.1, "{:?}", between.eye);
    }

    #[test]
    fn the_spline_has_the_catmull_rom_tangent_on_both_sides_of_each_key() {
        let (base, p) = (oblique(), path());
        let eye = |t: Real| p.camera_at(&base, t).eye;
        let h = 1e-6;
        for i in 0..p.keys.len() {
            let (before, after) = (i.saturating_sub(1), (i + 1).min(p.keys.len() - 1));
            let (a, b) = (&p.keys[before], &p.keys[after]);
            let tangent = (b.eye - a.eye) / (b.time - a.time);
            let t = p.keys[i].time;
            let sides = [
                (i > 0).then(|| (eye(t) - eye(t - h)) / h),
                (i + 1 < p.keys.len()).then(|| (eye(t + h) - eye(t)) / h),
            ];
            for slope in sides.into_iter().flatten() {
                assert!(
                    (slope - tangent).length() < 1e-4 * tangent.length(),
                    "key {i}: slope {slope} against the tangent {tangent}"
                );
            }
        }
    }

    #[test]
    fn the_field_of_view_is_the_scenes_where_a_key_has_none_and_stays_in_the_keys_range() {
        let base = oblique();
        let p = path();
        // Key 1 has 50°, the others the base's 40°: between them, within [40, 50].
        for frame in 0..p.frames() {
            let fov = p.camera(&base, frame).fov_y_deg;
            assert!((40.0..=50.0).contains(&fov), "frame {frame}: {fov}");
        }
        // Uneven times make the Hermite overshoot a key's value; it is clamped to the range.
        let mut steep = path();
        steep.keys[1].time = 0.05;
        steep.keys[1].fov_y_deg = Some(179.0);
        steep.keys[2].fov_y_deg = Some(1.0);
        let unclamped = |k: usize, s: Real| steep.spline(k, s, |key| key.fov_y_deg.unwrap_or(40.0));
        let fractions = || (0..=1000).map(|i| i as Real / 1000.0);
        assert!(fractions().any(|s| unclamped(0, s) > 179.0), "not vacuous");
        assert!(fractions().any(|s| unclamped(2, s) < 1.0), "not vacuous");
        for k in 0..=2000 {
            let fov = steep.camera_at(&base, k as Real * 0.001).fov_y_deg;
            assert!((1.0..=179.0).contains(&fov), "{fov}");
        }
    }

    #[test]
    fn a_frame_whose_spline_camera_is_unusable_is_the_nearer_keys() {
        let base = oblique();
        // Two keys: the spline is the straight line, and halfway the eye is at the look-at
        // point.
        let through = Keyframes {
            fps: 10.0,
            keys: vec![
                key(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, -10.0)),
                key(1.0, (0.0, 0.0, -20.0), (0.0, 0.0, -10.0)),
            ],
        };
        let (a, b) = (through.keys[0].camera(&base), through.keys[1].camera(&base));
        assert_eq!(through.camera_at(&base, 0.5), b);
        assert_ne!(
            through.camera_at(&base, 0.4),
            a,
            "only where the spline fails"
        );
        for frame in 0..through.frames() {
            assert!(through.camera(&base, frame).is_usable(), "frame {frame}");
        }
        // The view swinging along up (a key looking straight down is refused at load, but the
        // path can pass it).
        let over = Keyframes {
            fps: 10.0,
            keys: vec![
                key(0.0, (-5.0, 10.0, 0.0), (5.0, 0.0, 0.0)),
                key(1.0, (5.0, 10.0, 0.0), (-5.0, 0.0, 0.0)),
            ],
        };
        let flat_up = Camera {
            up: Vec3::Y,
            ..base.clone()
        };
        assert_eq!(over.camera_at(&flat_up, 0.5), over.keys[1].camera(&flat_up));
    }

    #[test]
    fn keyframes_built_in_code_never_panic() {
        let base = oblique();
        let empty = Keyframes {
            fps: 24.0,
            keys: vec![],
        };
        assert_eq!(empty.camera(&base, 3), base);
        let one = Keyframes {
            fps: 24.0,
            keys: vec![key(2.0, (1.0, 2.0, 3.0), (0.0, 0.0, -5.0))],
        };
        assert_eq!(one.camera(&base, 7), one.keys[0].camera(&base));
        let mut backwards = path();
        backwards.keys.reverse();
        let mut same_time = path();
        same_time.keys[2].time = same_time.keys[1].time;
        for p in [backwards, same_time] {
            for frame in [0, 1, 5, 100] {
                p.camera(&base, frame);
            }
        }
        let zero_fps = Keyframes { fps: 0.0, ..path() };
        assert_eq!(zero_fps.camera(&base, 3), zero_fps.camera(&base, 0));
    }

    #[test]
    fn a_moved_scene_moves_every_frame_alike() {
        let by = Similarity::translation(Vec3::new(3.0, -7.0, 11.0))
            .after(&Similarity::rotation(Vec3::new(0.3, 1.0, -0.2), 0.9))
            .after(&Similarity::scaling(2.5));
        let base = oblique();
        let moved_base = base.transformed(&by);
        let paths = [
            CameraPath::Orbit(orbit(12, 1.0)),
            CameraPath::Orbit(Orbit {
                center: None,
                axis: None,
                ..orbit(12, -2.0)
            }),
            CameraPath::Keys(path()),
        ];
        for p in paths {
            let moved = p.transformed(&by);
            assert_eq!(moved.frames(), p.frames());
            for frame in 0..p.frames() {
                let (a, b) = (
                    moved.camera(&moved_base, frame),
                    p.camera(&base, frame).transformed(&by),
                );
                assert!(
                    close(a.eye, b.eye) && close(a.look_at, b.look_at),
                    "{frame}"
                );
                assert!(close(a.up, b.up) && a.fov_y_deg == b.fov_y_deg, "{frame}");
            }
        }
    }
}
