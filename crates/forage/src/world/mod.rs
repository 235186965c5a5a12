//! The arena and what is in it: plane geometry, the pucks, the spatial grid, random placement,
//! and the robots' sensors (the neighbour gather, the IR rays and the camera) as pure functions
//! of a read-only view. Only the geometry and a puck as observers see it are public: the grid,
//! the sensors and the pucks' store are the step's layout, private to the library.

pub mod geometry;
pub(crate) mod grid;
pub(crate) mod placement;
pub mod pucks;
pub(crate) mod sensor;
