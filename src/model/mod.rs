//! The model's data: the validated scenario (world, robots, phases of demand, variants, sweeps)
//! and what a run measures. Plain types with no behaviour beyond derived quantities.

pub mod measure;
pub mod scenario;
