//! The hostile-input suite: scenes and inputs a careless or hostile user might give, each run
//! within bounds (time and address space, [`common::bounded`]) and its time and peak memory
//! printed (`cargo test --test hostile -- --nocapture`). Each case either renders or is refused
//! in one clear line; none may take the machine down with it.
//!
//! The cases of inputs and outputs that name special files are in `tests/inputs.rs` and
//! `tests/outputs.rs`.

mod common;

use common::bounded::{run, Limits};

/// The smallest scene: a camera and a sphere.
#[test]
fn a_minimal_scene_runs_well_within_the_bounds() {
    let dir = common::scratch("hostile-minimal");
    let out = dir.join("x.png");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/minimal.ron");
    let r = run(
        "minimal scene",
        &[
            "--scene",
            scene,
            "--size",
            "40x30",
            "-o",
            out.to_str().unwrap(),
        ],
        None,
        Limits::default(),
    );
    r.ok();
    assert!(r.peak_mib > 0.0 && r.peak_mib < 200.0, "{} MiB", r.peak_mib);
}
