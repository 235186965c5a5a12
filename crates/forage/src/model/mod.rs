//! The model's data: the validated scenario (tasks, world, robots, phases of demand, variants,
//! sweeps), the demand's target counts, what a run measures, and the division-of-labour indices of a stretch of a run. Plain types with no behaviour beyond derived quantities.

pub mod demand;
pub mod dol;
pub mod event;
pub mod measure;
pub mod scenario;
pub mod task;
