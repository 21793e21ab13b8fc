//! whitted: a Whitted-style recursive raytracer, ported from a COSC363 ray tracer written in C
//! (see the README for the report it follows).
//!
//! Modules, from the bottom up: [`math`] (vectors, rays, Snell), [`shape`] (geometry),
//! [`material`] and [`light`] (appearance), [`camera`], [`scene`] (the world and its ray
//! queries), [`trace`] (the recursive shading), [`render`] (sampling, parallel rows),
//! [`output`], [`progress`] and [`window`] (consumers of finished rows; the window with its
//! camera controls, previews and schedule), [`fps_test`] (the window's previews as a
//! benchmark), [`cli`] (the program).

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod accel;
pub mod adaptive;
pub mod camera;
pub mod cli;
pub mod fps_test;
pub mod light;
pub mod material;
pub mod math;
pub mod metrics;
pub mod output;
pub mod plan;
pub mod progress;
pub mod render;
pub mod scene;
pub mod shape;
pub mod trace;
pub mod window;
