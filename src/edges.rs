//! Where the picture may change between samples without the samples showing it: the questions
//! adaptive sampling ([`crate::sample::adaptive`]) asks of the geometry besides the samples
//! themselves, as the [`EdgeOracle`] trait.
//!
//! An oracle may only ever claim less than the truth about what is flat: a "no edge here" must
//! hold, a "there may be one" costs samples and never a wrong pixel. [`Anywhere`] claims
//! nothing, so adaptive sampling over it refines every square its colours do not settle, and
//! goes with [`crate::visibility::Linear`] as the reference; the plan's grids answer for real
//! ([`crate::accel::PlanEdges`]).

use crate::math::{Real, Vec3};

/// What adaptive sampling may ask before taking a square of the image as flat, or before
/// handing a square's shadow answers on to the samples inside it.
pub trait EdgeOracle: Sync {
    /// Whether the outline of some object, seen from the eye, may cross the image rectangle
    /// `x.0..x.1` × `y.0..y.1` (a pixel or part of one): a silhouette may run there however
    /// thin the part of the object on one side of it.
    fn outline_may_cross(&self, x: (Real, Real), y: (Real, Real)) -> bool;

    /// Whether, seen from some light, the outline of an object may pass between the points
    /// `at` of object `object` (hit points of a square's corners): a shadow edge may then run
    /// between them, however thin the shadow.
    fn shadow_edge_may_pass(&self, object: usize, at: &[Vec3; 4]) -> bool;

    /// Of the lights in `lights` (bit i: light i), those whose shadow answers at the points
    /// `at` of object `object` hold for every point of the object between them
    /// ([`crate::trace::ShadowHint`]).
    fn answers_carry_over(&self, object: usize, at: &[Vec3; 4], lights: u32) -> u32;
}

/// The oracle that claims nothing: an outline or a shadow edge may be anywhere, and no shadow
/// answer carries over.
#[derive(Clone, Copy, Debug, Default)]
pub struct Anywhere;

impl EdgeOracle for Anywhere {
    fn outline_may_cross(&self, _x: (Real, Real), _y: (Real, Real)) -> bool {
        true
    }

    fn shadow_edge_may_pass(&self, _object: usize, _at: &[Vec3; 4]) -> bool {
        true
    }

    fn answers_carry_over(&self, _object: usize, _at: &[Vec3; 4], _lights: u32) -> u32 {
        0
    }
}
