//! The model's data: the validated scenario (tasks, world, robots, phases of demand, variants,
//! sweeps), the demand's target counts, and what a run measures. Plain types with no behaviour beyond derived quantities.

pub mod demand;
pub mod event;
pub mod measure;
pub mod scenario;
