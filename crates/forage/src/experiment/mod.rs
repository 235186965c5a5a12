//! Jobs and what is made of them: the units of a job and their runner, the built-in
//! scenarios, the statistics over runs, the paper's claims with their verdict rule, and the
//! references a spatial run is compared with (the mean field and the non-spatial model), and
//! the per-robot specialisation over time that the beyond-the-paper experiments report; and the
//! layout of the result tables.

pub mod allocation;
pub mod builtin;
pub mod claims;
/// The division-of-labour indices, which the run computes per phase (`model::dol`).
pub use crate::model::dol;
pub mod job;
pub mod meanfield;
pub mod nonspatial;
pub mod recovery;
pub mod specialisation;
pub mod summary;
pub mod table;
