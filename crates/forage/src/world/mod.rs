//! The arena and what is in it: plane geometry, the spatial grid, random placement, and the
//! robots' sensors (IR rays and the camera) as pure functions of a read-only view.

pub mod geometry;
pub mod grid;
pub mod placement;
pub mod pucks;
pub mod sensor;
