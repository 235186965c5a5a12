//! The integration tests: one binary that runs the real `forage` command in temporary folders
//! and checks the paper's claims on reduced runs through the library.

mod claims;
mod cli;
mod fidelity;
