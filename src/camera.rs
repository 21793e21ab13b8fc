//! The pinhole camera that turns image positions into primary rays.

use crate::math::{Differentials, Ray, Real, Similarity, Vec3};

/// A pinhole camera. Pixels are square: `fov_y_deg` spans the image height, and the width
/// follows from the aspect ratio. In a scene file every field is optional and defaults to the
/// course camera.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// The point the camera looks at.
    pub look_at: Vec3,
    /// Approximate up direction; must not be parallel to the view direction.
    pub up: Vec3,
    /// Full vertical field of view, in degrees.
    pub fov_y_deg: Real,
}

impl Default for Camera {
    /// The course camera: eye at the origin looking down −z, a 20×20 view plane at z = −40,
    /// which is a vertical field of view of 2·atan(10/40) ≈ 28.07°.
    fn default() -> Self {
        Self {
            eye: Vec3::ZERO,
            look_at: Vec3::new(0.0, 0.0, -40.0),
            up: Vec3::Y,
            fov_y_deg: 2.0 * (10.0 as Real / 40.0).atan().to_degrees(),
        }
    }
}

/// Smallest sine of the angle between a camera's view direction and its up vector: nearer
/// parallel, the image's right ([`Camera::axes`]) is lost in rounding.
pub const MIN_UP_SINE: Real = 1e-9;

/// A camera prepared for one image size: the per-ray work is two multiply-adds.
#[derive(Clone, Debug)]
pub struct Projection {
    eye: Vec3,
    /// Unit view direction.
    forward: Vec3,
    /// Direction to the top-left corner of the image on the view plane at unit distance.
    top_left: Vec3,
    /// View-plane step for one pixel to the right.
    step_x: Vec3,
    /// View-plane step for one pixel down.
    step_y: Vec3,
}

impl Camera {
    /// The camera's unit axes: to the right of the image, up it, and the view direction.
    pub fn axes(&self) -> [Vec3; 3] {
        let forward = (self.look_at - self.eye).normalize();
        let right = forward.cross(self.up).normalize();
        [right, right.cross(forward), forward]
    }

    /// The unit view direction, from the eye towards the look-at point; `None` if they are the
    /// same point (or not finite). The difference is scaled down before it is normalised: two
    /// points within a scene file's limits may be twice as far apart, and the square of that
    /// length would overflow.
    pub fn view(&self) -> Option<Vec3> {
        let offset = self.look_at - self.eye;
        (offset / offset.abs().max_element()).try_normalize()
    }

    /// Whether the camera makes an image: the look-at point apart from the eye, up neither
    /// zero nor within [`MIN_UP_SINE`] of parallel to the view, the field of view between 0
    /// and 180 degrees (exclusive). A scene file's camera is checked for the same at load.
    pub fn is_usable(&self) -> bool {
        let (Some(view), Some(up)) = (self.view(), self.up.try_normalize()) else {
            return false;
        };
        view.cross(up).length() >= MIN_UP_SINE && self.fov_y_deg > 0.0 && self.fov_y_deg < 180.0
    }

    /// The same camera moved by `by`: it sees the moved scene as this one sees the scene.
    pub fn transformed(&self, by: &Similarity) -> Self {
        Self {
            eye: by.point(self.eye),
            look_at: by.point(self.look_at),
            up: by.vector(self.up),
            fov_y_deg: self.fov_y_deg,
        }
    }

    /// Prepares the camera for a `width`×`height` image.
    pub fn projection(&self, width: u32, height: u32) -> Projection {
        let [right, up, forward] = self.axes();
        let half_h = (0.5 * self.fov_y_deg).to_radians().tan();
        let half_w = half_h * width as Real / height as Real;
        Projection {
            eye: self.eye,
            forward,
            top_left: forward - half_w * right + half_h * up,
            step_x: right * (2.0 * half_w / width as Real),
            step_y: -up * (2.0 * half_h / height as Real),
        }
    }
}

impl Projection {
    /// Where every ray of the projection starts.
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The primary ray through image position (`x`, `y`), in pixels from the top-left corner
    /// (x to the right, y down); pixel centres are at half-integers.
    #[inline]
    pub fn ray(&self, x: Real, y: Real) -> Ray {
        Ray::new(self.eye, self.top_left + x * self.step_x + y * self.step_y)
    }

    /// The differentials of the primary ray along unit `dir` for samples `spacing` pixels apart:
    /// the change of its direction when its image position moves by `spacing` in x or in y.
    /// The ray is v/|v| with v = top_left + x·step_x + y·step_y, so ∂d/∂x = (step_x −
    /// d (d·step_x)) / |v|; v's component along `forward` is 1, so 1/|v| = d·forward. A
    /// pinhole's rays all leave the eye: the origin does not change.
    #[inline]
    pub fn differentials(&self, dir: Vec3, spacing: Real) -> Differentials {
        let scale = spacing * dir.dot(self.forward);
        let turn = |step: Vec3| (step - dir * dir.dot(step)) * scale;
        Differentials {
            origin: [Vec3::ZERO; 2],
            dir: [turn(self.step_x), turn(self.step_y)],
        }
    }

    /// Unit view direction.
    pub fn forward(&self) -> Vec3 {
        self.forward
    }

    /// The view-plane steps, at unit distance along [`Self::forward`], of one pixel to the right
    /// and one pixel down.
    pub fn pixel_steps(&self) -> (Vec3, Vec3) {
        (self.step_x, self.step_y)
    }
}

/// A camera that is not axis-aligned, so that no test of camera motion passes by symmetry alone.
#[cfg(test)]
pub(crate) fn oblique() -> Camera {
    Camera {
        eye: Vec3::new(3.0, 7.0, 20.0),
        look_at: Vec3::new(-2.0, 1.0, -35.0),
        up: Vec3::new(0.1, 1.0, 0.05),
        fov_y_deg: 40.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn course_camera_spans_the_20_unit_view_plane_at_z_minus_40() {
        let p = Camera::default().projection(1000, 1000);
        let corner = p.ray(0.0, 0.0).dir;
        let at_plane = corner * (-40.0 / corner.z);
        assert!((at_plane - Vec3::new(-10.0, 10.0, -40.0)).length() < 1e-9);
        let centre = p.ray(500.0, 500.0).dir;
        assert!((centre - -Vec3::Z).length() < 1e-12);
        let bottom_right = p.ray(1000.0, 1000.0).dir;
        let at_plane = bottom_right * (-40.0 / bottom_right.z);
        assert!((at_plane - Vec3::new(10.0, -10.0, -40.0)).length() < 1e-9);
    }

    #[test]
    fn differentials_are_the_change_of_direction_to_the_next_sample() {
        let camera = Camera {
            eye: Vec3::new(1.0, 2.0, 3.0),
            look_at: Vec3::new(-4.0, 0.5, -20.0),
            up: Vec3::new(0.1, 1.0, 0.0),
            fov_y_deg: 50.0,
        };
        let p = camera.projection(640, 480);
        for (x, y) in [(0.0, 0.0), (320.0, 240.0), (17.25, 401.5), (640.0, 480.0)] {
            for spacing in [1.0, 0.25] {
                let d = p.differentials(p.ray(x, y).dir, spacing);
                let h = 1e-4;
                let dx = (p.ray(x + h, y).dir - p.ray(x - h, y).dir) * (spacing / (2.0 * h));
                let dy = (p.ray(x, y + h).dir - p.ray(x, y - h).dir) * (spacing / (2.0 * h));
                assert!((d.dir[0] - dx).length() < 1e-9 * dx.length(), "{x},{y}");
                assert!((d.dir[1] - dy).length() < 1e-9 * dy.length(), "{x},{y}");
                assert_eq!(d.origin, [Vec3::ZERO; 2]);
            }
        }
    }

    #[test]
    fn wide_images_keep_square_pixels() {
        let p = Camera::default().projection(200, 100);
        let right = p.ray(200.0, 50.0).dir;
        assert!((right.x / -right.z - 0.5).abs() < 1e-12);
    }
}
