//! whitted: a Whitted-style recursive raytracer, ported from a COSC363 ray tracer written in C
//! (see the README for the report it follows).
//!
//! Modules, from the bottom up: [`math`] (vectors, rays, boxes, Snell), [`bvh`] (a hierarchy over
//! boxes: a scene's objects, a mesh's triangles), [`shape`] (geometry), [`material`] and [`light`]
//! (appearance), [`camera`] and [`animation`] (the paths it may follow), [`texture`] (point or
//! filtered lookups and their footprints), [`scene`] (the world), [`stats`] (ray counters),
//! [`visibility`] (the ray queries the tracer may ask, and the linear reference), [`trace`] (the
//! recursive algorithm: Phong, shadows, reflection, refraction, fog), [`accel`] (the fast
//! visibility: plan, light buffers, screen tiles), [`sample`] (where a pixel's samples go: uniform
//! N×N or adaptive), [`render`] (rows in parallel, of the whole image or a [`region`] of it),
//! [`image`], [`record`] (what render an image holds), [`assemble`] (tiles joined), [`output`],
//! [`progress`] and [`window`] (consumers of finished rows; the window with its camera controls,
//! previews and schedule), [`fps_test`] (the window's previews as a benchmark), [`metrics`] (image
//! error), [`error_chain`] (an error and its causes on one line), [`cli`] (the program).

// `deny`, not `forbid`: the lanes prototype (src/lanes) allows its one call into AVX2 code.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod accel;
pub mod animation;
pub mod assemble;
pub mod bvh;
pub mod camera;
pub mod cli;
pub mod edges;
pub mod error_chain;
pub use window::fps_test;
pub mod image;
#[allow(unsafe_code, missing_docs)]
pub mod lanes;
pub mod light;
pub mod material;
pub mod math;
pub mod metrics;
pub mod output;
pub mod progress;
pub mod record;
pub mod region;
pub mod render;
pub mod sample;
pub mod scene;
pub mod shape;
pub mod stats;
pub mod texture;
pub mod trace;
pub mod visibility;
pub mod window;
