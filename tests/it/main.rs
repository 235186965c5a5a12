//! The integration tests: one binary that runs the real `forage` command in temporary folders
//! and checks the paper's claims on reduced runs through the library, and the replay viewer's files.

mod claims;
mod cli;
mod fidelity;
mod parallel;
mod replay;
