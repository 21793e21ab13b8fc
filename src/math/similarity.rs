//! Similarity transforms (rotation, uniform scale, translation): what moves a whole scene
//! without changing its picture, so the tests can check that the renderer's numbers do not
//! depend on where the scene sits, how large it is, or which way it faces; and what places a
//! mesh's file in the world ([`crate::shape::Mesh`]), whose rays are taken back into the file's
//! coordinates by the inverse maps.

use super::{Real, Vec3};

/// The map x ↦ scale · R x + translation, R a rotation given by its orthonormal columns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Similarity {
    /// The images of x, y and z under R (unit, orthogonal, right-handed).
    columns: [Vec3; 3],
    scale: Real,
    translation: Vec3,
}

impl Similarity {
    /// The identity.
    pub const IDENTITY: Self = Self {
        columns: [Vec3::X, Vec3::Y, Vec3::Z],
        scale: 1.0,
        translation: Vec3::ZERO,
    };

    /// A uniform scale about the origin; `factor` must be positive.
    pub fn scaling(factor: Real) -> Self {
        Self {
            scale: factor,
            ..Self::IDENTITY
        }
    }

    /// A translation by `offset`.
    pub fn translation(offset: Vec3) -> Self {
        Self {
            translation: offset,
            ..Self::IDENTITY
        }
    }

    /// A rotation by `angle` radians about `axis` (normalised here) through the origin,
    /// counter-clockwise looking down the axis (Rodrigues' formula).
    pub fn rotation(axis: Vec3, angle: Real) -> Self {
        let k = axis.normalize();
        let (sin, cos) = angle.sin_cos();
        let rotate = |v: Vec3| v * cos + k.cross(v) * sin + k * (k.dot(v) * (1.0 - cos));
        Self {
            columns: [rotate(Vec3::X), rotate(Vec3::Y), rotate(Vec3::Z)],
            ..Self::IDENTITY
        }
    }

    /// `self` applied after `first`.
    pub fn after(&self, first: &Self) -> Self {
        Self {
            columns: first.columns.map(|c| self.vector(c)),
            scale: self.scale * first.scale,
            translation: self.point(first.translation),
        }
    }

    /// The factor every length is multiplied by.
    pub fn scale(&self) -> Real {
        self.scale
    }

    /// The image of the point `p`.
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.scale * self.vector(p) + self.translation
    }

    /// The image of the direction `v` under the rotation alone: unit stays unit.
    pub fn vector(&self, v: Vec3) -> Vec3 {
        let [x, y, z] = self.columns;
        x * v.x + y * v.y + z * v.z
    }

    /// The image of the length `l`.
    pub fn length(&self, l: Real) -> Real {
        self.scale * l
    }

    /// Whether this is the identity: every map above then returns its argument.
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// The point whose image is `y`: x = Rᵀ (y − translation) / scale. The translation is taken
    /// off first, so that a point near it loses no digits to the translation's size.
    pub fn inverse_point(&self, y: Vec3) -> Vec3 {
        self.inverse_vector(y - self.translation) / self.scale
    }

    /// The direction whose image under [`Self::vector`] is `v`: Rᵀ v (R is orthonormal, so its
    /// inverse is its transpose).
    pub fn inverse_vector(&self, v: Vec3) -> Vec3 {
        let [x, y, z] = self.columns;
        Vec3::new(x.dot(v), y.dot(v), z.dot(v))
    }

    /// The difference of two points whose images differ by `d`: Rᵀ d / scale.
    pub fn inverse_displacement(&self, d: Vec3) -> Vec3 {
        self.inverse_vector(d) / self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::consts::FRAC_PI_2;

    #[test]
    fn rotation_turns_x_to_y_about_z() {
        let r = Similarity::rotation(Vec3::Z, FRAC_PI_2);
        assert!((r.vector(Vec3::X) - Vec3::Y).length() < 1e-15);
        assert!((r.vector(Vec3::Y) + Vec3::X).length() < 1e-15);
        assert_eq!(r.vector(Vec3::Z), Vec3::Z);
    }

    #[test]
    fn a_similarity_keeps_ratios_of_distances_and_angles() {
        let s = Similarity::translation(Vec3::new(3.0, -2.0, 7.0))
            .after(&Similarity::rotation(Vec3::new(1.0, 2.0, 3.0), 0.7))
            .after(&Similarity::scaling(2.5));
        let (a, b, c) = (
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 4.0, -1.0),
            Vec3::new(-2.0, 1.0, 5.0),
        );
        let (sa, sb, sc) = (s.point(a), s.point(b), s.point(c));
        assert!(((sa - sb).length() - 2.5 * (a - b).length()).abs() < 1e-12);
        let cos = |u: Vec3, v: Vec3| u.normalize().dot(v.normalize());
        assert!((cos(sb - sa, sc - sa) - cos(b - a, c - a)).abs() < 1e-14);
        // Right-handed: the cross product of the images is the image of the cross product.
        let (x, y) = (s.vector(Vec3::X), s.vector(Vec3::Y));
        assert!((x.cross(y) - s.vector(Vec3::Z)).length() < 1e-15);
        assert_eq!(s.length(2.0), 5.0);
    }

    #[test]
    fn the_inverse_maps_undo_the_maps() {
        let s = Similarity::translation(Vec3::new(3e5, -2.0, 7.0))
            .after(&Similarity::rotation(Vec3::new(1.0, 2.0, 3.0), 0.7))
            .after(&Similarity::scaling(2.5));
        assert!(!s.is_identity() && Similarity::IDENTITY.is_identity());
        let p = Vec3::new(1.5, -4.0, 0.25);
        assert!((s.inverse_point(s.point(p)) - p).length() < 1e-10);
        assert!((s.inverse_vector(s.vector(p)) - p).length() < 1e-15);
        let q = Vec3::new(-2.0, 0.5, 3.0);
        let d = s.point(q) - s.point(p);
        assert!((s.inverse_displacement(d) - (q - p)).length() < 1e-10);
    }

    #[test]
    fn the_identity_changes_nothing_bit_for_bit() {
        let p = Vec3::new(0.1, -3.7e5, 1e-300);
        assert_eq!(Similarity::IDENTITY.point(p), p);
        assert_eq!(Similarity::IDENTITY.vector(p), p);
    }
}
