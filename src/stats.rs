//! Ray counters: what a render cast, kept per worker and summed at the end. They live apart
//! from the tracer and the acceleration so that both can count without seeing each other.

/// How many rays of each kind a render cast, and what the plan saved. Each worker keeps its own
/// and they are summed at the end, so counting costs no synchronisation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RayCounts {
    /// Rays from the camera.
    pub primary: u64,
    /// Rays towards lights.
    pub shadow: u64,
    /// Mirror-reflected rays.
    pub reflected: u64,
    /// Rays through transparent or refractive objects (inside and out).
    pub refracted: u64,
    /// Ray–shape tests (the bounding-box tests that avoid most of them are not counted).
    pub intersection_tests: u64,
    /// Shadow rays not cast: the light is behind the surface or outside a spotlight's cone.
    pub shadow_rays_skipped: u64,
    /// Reflected and transmitted rays not cast because their weight could no longer change
    /// the pixel.
    pub rays_cut: u64,
    /// Shadow rays of primary samples not cast because adaptive sampling knew their answer
    /// from the corners of the square the sample lies in ([`crate::trace::ShadowHint`]).
    pub shadow_rays_reused: u64,
    /// Primary samples whose ray tree reached [`crate::trace::RAY_TREE_BUDGET`] reflected and
    /// refracted rays: their remaining branches were cut.
    pub samples_over_budget: u64,
    /// Primary samples whose first bounce the f32 lanes gave ([`crate::lanes`]).
    pub lane_samples: u64,
    /// Primary samples the lanes traced and the f64 path traced again: the lanes were unsure
    /// of them, or they hit a mirror or glass, whose secondary rays the lanes do not trace.
    pub lane_samples_redone: u64,
}

impl RayCounts {
    /// All rays.
    pub fn total(&self) -> u64 {
        self.primary + self.shadow + self.reflected + self.refracted
    }
}

impl std::ops::AddAssign for RayCounts {
    fn add_assign(&mut self, o: Self) {
        self.primary += o.primary;
        self.shadow += o.shadow;
        self.reflected += o.reflected;
        self.refracted += o.refracted;
        self.intersection_tests += o.intersection_tests;
        self.shadow_rays_skipped += o.shadow_rays_skipped;
        self.rays_cut += o.rays_cut;
        self.shadow_rays_reused += o.shadow_rays_reused;
        self.samples_over_budget += o.samples_over_budget;
        self.lane_samples += o.lane_samples;
        self.lane_samples_redone += o.lane_samples_redone;
    }
}
