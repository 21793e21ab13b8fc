//! The plan's answers to adaptive sampling's questions ([`EdgeOracle`]) for one view: the
//! screen tiles' outlines say where a silhouette may cross, the light buffers' outlines where a
//! shadow edge may pass.

use super::screen::ScreenTiles;
use super::Plan;
use crate::edges::EdgeOracle;
use crate::math::{Real, Vec3};
use crate::scene::Scene;

/// The edges of one view of a planned scene.
#[derive(Debug)]
pub struct PlanEdges<'a> {
    plan: &'a Plan,
    tiles: &'a ScreenTiles,
    /// Per object, whether it cannot shadow itself where the eye sees it
    /// ([`Plan::shadows_only_others`]): its own outline from a light marks no shadow edge.
    shadows_only_others: Vec<bool>,
}

impl<'a> PlanEdges<'a> {
    /// The edges of `scene` seen from `eye` through the screen `tiles`, as `plan` knows them.
    pub fn new(plan: &'a Plan, scene: &Scene, eye: Vec3, tiles: &'a ScreenTiles) -> Self {
        Self {
            plan,
            tiles,
            shadows_only_others: plan.shadows_only_others(scene, eye),
        }
    }
}

impl EdgeOracle for PlanEdges<'_> {
    #[inline]
    fn outline_may_cross(&self, x: (Real, Real), y: (Real, Real)) -> bool {
        self.tiles.outline_crosses(x, y)
    }

    #[inline]
    fn shadow_edge_may_pass(&self, object: usize, at: &[Vec3; 4]) -> bool {
        // Without a light's outlines an edge may be anywhere: asked first, so that a crowd of
        // lights past the budget is not asked one by one.
        if !self.plan.every_light_buffered() {
            return true;
        }
        let own = self.shadows_only_others[object].then_some(object as u32);
        self.plan
            .light_buffers()
            .iter()
            .flatten()
            .any(|b| b.outline_between(at, own))
    }

    /// Only on a flat sheet, where the samples inside hit the quad of the corners' hit points
    /// and so lie between them seen from the light too (a curved surface can bulge beyond
    /// them), and which cannot shadow itself; and only for a light with a buffer whose
    /// outlines pass nowhere between the points.
    fn answers_carry_over(&self, object: usize, at: &[Vec3; 4], lights: u32) -> u32 {
        if !self.plan.is_sheet(object) {
            return 0;
        }
        let own = Some(object as u32);
        let (mut carried, mut left) = (lights, lights);
        while left != 0 {
            let i = left.trailing_zeros();
            left &= left - 1;
            // Without a light buffer, an outline may pass anywhere.
            if self
                .plan
                .light_buffer(i as usize)
                .is_none_or(|b| b.outline_between(at, own))
            {
                carried &= !(1 << i);
            }
        }
        carried
    }
}
