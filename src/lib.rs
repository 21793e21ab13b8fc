//! whitted: a Whitted-style recursive raytracer, ported from a COSC363 ray tracer written in C
//! (see the README for the report it follows).
//!
//! Modules, from the bottom up: [`math`] (vectors, rays, Snell), [`shape`] (geometry),
//! [`material`] and [`light`] (appearance), [`camera`], [`scene`] (the world and its ray
//! queries), [`trace`] (the recursive shading), [`render`] (sampling, parallel rows),
//! [`output`], [`progress`] and [`window`] (consumers of finished rows), [`orbit`] and
//! [`interactive`] (camera controls, previews and the `--fps-test` benchmark behind the
//! window), [`cli`] (the program).

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod accel;
pub mod camera;
pub mod cli;
pub mod image;
pub mod interactive;
pub mod light;
pub mod material;
pub mod math;
pub mod metrics;
pub mod orbit;
pub mod output;
pub mod progress;
pub mod render;
pub mod sample;
pub mod scene;
pub mod shape;
pub mod stats;
pub mod trace;
pub mod visibility;
pub mod window;
