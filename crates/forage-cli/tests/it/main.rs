//! The integration tests: one binary that runs the real `forage` command in temporary folders
//! and checks the paper's claims on reduced runs through the library, and the replay viewer's files.

mod bad_input;
mod claims;
mod cli;
mod conventions;
mod docs;
mod events;
mod extreme;
mod fidelity;
mod fuzz_check;
mod lab;
mod messages;
mod outputs;
mod parallel;
mod reliability;
mod replay;
mod runs;
mod scenario_props;
mod shards;
#[cfg(feature = "arrow")]
mod tables;
mod tasks;
mod two_tasks;
