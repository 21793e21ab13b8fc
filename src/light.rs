//! Light sources: point lights and spotlights (report sections 3.4 and 3.5).

use crate::math::{Color, Real, Similarity, Vec3};

/// A light in the scene. A closed set, so an enum rather than a trait object.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// Shines equally in every direction from `position`.
    Point {
        /// Where the light is.
        position: Vec3,
        /// Its colour and intensity.
        color: Color,
    },
    /// Shines from `position` into a cone around `direction`.
    Spot {
        /// Where the light is.
        position: Vec3,
        /// Unit axis of the cone.
        direction: Vec3,
        /// Cosine of the cone's half-angle: points whose direction from the light makes a larger
        /// angle with the axis are not lit.
        cos_cutoff: Real,
        /// Its colour and intensity.
        color: Color,
    },
}

/// What a light contributes at a point, before shadowing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// The light's colour arriving at the point.
    pub color: Color,
    /// Unit direction from the point to the light.
    pub to_light: Vec3,
    /// Distance from the point to the light.
    pub distance: Real,
    /// The point minus the light's position, unnormalised: the direction the light sees the
    /// point in, known before the square root that `to_light` waits for.
    pub from_light: Vec3,
}

impl Light {
    /// A point light.
    pub fn point(position: Vec3, color: Color) -> Self {
        Self::Point { position, color }
    }

    /// A spotlight at `position` aimed along `direction` (normalised here), lighting the cone of
    /// half-angle `cutoff_deg` degrees around it.
    pub fn spot(position: Vec3, direction: Vec3, cutoff_deg: Real, color: Color) -> Self {
        Self::Spot {
            position,
            direction: direction.normalize(),
            cos_cutoff: cutoff_deg.to_radians().cos(),
            color,
        }
    }

    /// The same light moved by `by` (it has no fall-off, so its intensity stays).
    pub fn transformed(&self, by: &Similarity) -> Self {
        match *self {
            Self::Point { position, color } => Self::Point {
                position: by.point(position),
                color,
            },
            Self::Spot {
                position,
                direction,
                cos_cutoff,
                color,
            } => Self::Spot {
                position: by.point(position),
                direction: by.vector(direction),
                cos_cutoff,
                color,
            },
        }
    }

    /// The light's colour and intensity.
    pub fn color(&self) -> Color {
        match self {
            Self::Point { color, .. } | Self::Spot { color, .. } => *color,
        }
    }

    /// Where the light is.
    pub fn position(&self) -> Vec3 {
        match self {
            Self::Point { position, .. } | Self::Spot { position, .. } => *position,
        }
    }

    /// The light's contribution at `p`, or `None` where it does not shine (outside a spotlight's
    /// cone, or at the light itself).
    #[inline]
    pub fn sample(&self, p: Vec3) -> Option<LightSample> {
        self.sample_facing(p, None)
    }

    /// [`Self::sample`] for a surface with unit normal `n` at `p`: also `None` when the light is
    /// behind the surface (n · (light − p) ≤ 0), decided before the square root and the
    /// division that a light sample costs.
    #[inline]
    pub fn sample_facing(&self, p: Vec3, n: Option<Vec3>) -> Option<LightSample> {
        let (position, color) = match self {
            Self::Point { position, color }
            | Self::Spot {
                position, color, ..
            } => (*position, *color),
        };
        let offset = position - p;
        if n.is_some_and(|n| n.dot(offset) <= 0.0) {
            return None;
        }
        let distance = offset.length();
        if distance == 0.0 {
            return None;
        }
        if let Self::Spot {
            direction,
            cos_cutoff,
            ..
        } = self
        {
            // The report's test θ = arccos(d_hl · −d_l) < cutoff, compared as cosines with
            // the length multiplied out, so that the points outside the cone (most, for a
            // narrow spot) cost no division.
            if (-offset).dot(*direction) < *cos_cutoff * distance {
                return None;
            }
        }
        // One division and three products instead of three divisions, which are several times
        // slower on the shading path; the direction differs in the last bit at most.
        let to_light = offset * (1.0 / distance);
        Some(LightSample {
            color,
            to_light,
            distance,
            from_light: -offset,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_light_sample_points_at_the_light() {
        let l = Light::point(Vec3::new(0.0, 10.0, 0.0), Color::ONE);
        let s = l.sample(Vec3::ZERO).unwrap();
        assert_eq!(s.to_light, Vec3::Y);
        assert_eq!(s.distance, 10.0);
    }

    #[test]
    fn spotlight_lights_inside_its_cone_only() {
        let l = Light::spot(Vec3::new(0.0, 10.0, 0.0), -Vec3::Y, 15.0, Color::ONE);
        // tan 15° ≈ 0.268: at distance 10 below, the lit disc has radius ≈ 2.68.
        assert!(l.sample(Vec3::new(2.5, 0.0, 0.0)).is_some());
        assert!(l.sample(Vec3::new(0.0, 0.0, -2.6)).is_some());
        assert!(l.sample(Vec3::new(2.8, 0.0, 0.0)).is_none());
        assert!(l.sample(Vec3::new(0.0, 20.0, 0.0)).is_none()); // behind the light
    }
}
