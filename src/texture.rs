//! How a surface's texture is looked up: at the hit point alone (the report's point sampling)
//! or averaged over the hit's [`Footprint`], the patch of surface one sample stands for, which
//! ray differentials give ([`crate::math::differential`]; Igehy, "Tracing Ray Differentials",
//! SIGGRAPH 1999). Point sampling aliases wherever a texture's detail is finer than the
//! samples; a filtered lookup turns that detail into its average, which is what many samples
//! would converge to.

use crate::math::{Real, Vec3};

/// Whether textures are point sampled or filtered by the footprint of each sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum TextureFilter {
    /// The colour at the hit point alone: the report's textures, bit for bit.
    #[default]
    None,
    /// The colour averaged over the sample's footprint (a box filter in the surface's own
    /// coordinates).
    Box,
}

impl TextureFilter {
    /// Whether textures are filtered by their footprints.
    #[inline]
    pub fn filters(self) -> bool {
        self == Self::Box
    }

    /// The name `--texture-filter` and `--stats-json` give it.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Box => "box",
        }
    }
}

/// The patch of surface one sample stands for: the hit point's offsets, in world units on the
/// tangent plane there, to where the rays one sample spacing over in image x and in image y
/// meet that plane. The patch is the parallelogram `p + a·dpdx + b·dpdy` for `a, b` in
/// [−½, ½]: neighbouring samples' patches tile the surface, as their cells tile the image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Footprint {
    /// The offset for one sample spacing along image x.
    pub dpdx: Vec3,
    /// The offset for one sample spacing along image y.
    pub dpdy: Vec3,
}

impl Footprint {
    /// A footprint that covers nothing: a filtered lookup over it is the point sample.
    pub const POINT: Self = Self {
        dpdx: Vec3::ZERO,
        dpdy: Vec3::ZERO,
    };

    /// The footprint scaled by `k` (both offsets).
    #[inline]
    pub fn scaled(self, k: Real) -> Self {
        Self {
            dpdx: self.dpdx * k,
            dpdy: self.dpdy * k,
        }
    }

    /// The radius of a disc about the point that holds the whole patch: half the longer of its
    /// diagonals.
    #[inline]
    pub fn radius(&self) -> Real {
        0.5 * (self.dpdx + self.dpdy)
            .length()
            .max((self.dpdx - self.dpdy).length())
    }
}
