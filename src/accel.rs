//! Acceleration: what makes the tracer's ray queries fast without changing their answers. A
//! bounding-volume hierarchy over a scene's objects, so that a ray is tested only against the
//! objects whose boxes it crosses; and, for rays that share an origin (the eye, a light), grids
//! of candidate objects over their directions.

mod edges;
pub mod footprint;
pub mod grid;
pub mod light_buffer;
pub mod outlined;
mod plan;
pub mod screen;

pub use crate::bvh::Bvh;
pub use edges::PlanEdges;
pub use plan::{Plan, LIGHT_BUFFER_BUDGET};
