//! forage: a simulator of division of labour in robot swarms, after Lee & Kim, "History-Based
//! Response Threshold Model for Division of Labor in Multi-Agent Systems" (Sensors 2017).
//!
//! Robots in a circular arena forage red and green pucks. Each keeps a short history of the
//! puck colours it saw, estimates the demand for each task from it and picks its task by a
//! response threshold ([`policy::History1`], [`policy::History2`]); the ratio model of Jones &
//! Matarić and a stochastic optimum are there to compare with.
//!
//! The library is the functional core: it reads no file, starts no thread (a parallel step
//! runs on a rayon pool the caller passes in, [`Parallelism`]) and cannot fail once
//! a [`Scenario`] has been validated. A run is a pure function of (scenario, variant, policy,
//! seed): see [`simulate`].
//!
//! ```
//! use forage::{config, policy::BuiltinPolicy, rng::RunSeed, simulate};
//!
//! let scenario = config::parse("[[phase]]\nsteps = 50\nred_fraction = 0.3\n", "example").unwrap();
//! let variant = &scenario.variants[0];
//! let policy = BuiltinPolicy::for_variant(variant);
//! let result = simulate(&scenario, variant, &policy, RunSeed::for_run(scenario.seed, 0));
//! assert_eq!(result.steps.len(), 51);
//! ```

#![warn(missing_docs)]

pub mod config;
pub mod experiment;
pub mod math;
pub mod model;
pub mod policy;
pub mod record;
pub mod rng;
pub(crate) mod robot;
pub mod sim;
pub mod world;

pub use config::ScenarioError;
pub use model::measure::{RobotTally, RunResult, StepMeasures};
pub use model::scenario::{Scenario, TaskIdx, Variant};
pub use policy::{Observation, Policy};
pub use sim::Behaviour;
pub use sim::{Parallelism, RobotView, RunOptions, Sim, simulate};
