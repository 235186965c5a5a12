//! forage: a simulator of division of labour in robot swarms, after Lee & Kim, "History-Based
//! Response Threshold Model for Division of Labor in Multi-Agent Systems" (Sensors 2017).
//!
//! Robots in a circular arena forage red and green pucks. Each keeps a short history of the
//! puck colours it saw, estimates the demand for each task from it and picks its task by a
//! response threshold ([`policy::History1`], [`policy::History2`]); the ratio model of Jones &
//! Matarić and a stochastic optimum are there to compare with. docs/model.md describes the
//! model rule by rule; up to [`model::scenario::MAX_TASKS`] tasks and the classic
//! response-threshold rules extend it.
//!
//! The library is the functional core: it reads no file, starts no thread (a parallel step
//! runs on a rayon pool the caller passes in, [`Parallelism`]) and cannot fail once
//! a [`Scenario`] has been validated. A run is a pure function of (scenario, variant, policy,
//! seed): see [`simulate`]. The `forage` command line and the Python package are shells over it.
//!
//! # A first run
//!
//! A scenario is the TOML of a scenario file (every key optional, each default the paper's:
//! `forage show fig3` prints them all); [`config::parse`] validates it into a [`Scenario`],
//! whose [`Variant`]s are the arms an experiment compares, each with its full parameters. One
//! run of a variant is [`simulate`] with the variant's built-in policy and the run's seed; its
//! [`RunResult`] holds the swarm's [`StepMeasures`] after set-up and after every step, and each
//! robot's [`RobotTally`] at the end.
//!
//! ```
//! use forage::{config, policy::BuiltinPolicy, rng::RunSeed, simulate};
//!
//! let scenario = config::parse(
//!     r#"
//!     [[phase]]
//!     steps = 300
//!     red_fraction = 0.3
//!     [[variant]]
//!     name = "H1"
//!     policy = "history1"
//!     "#,
//!     "first.toml",
//! )?;
//! let variant = &scenario.variants[0];
//! let policy = BuiltinPolicy::for_variant(variant);
//! // Run 0 of the job: run r of every variant has the same seed, so variants start alike.
//! let result = simulate(&scenario, variant, &policy, RunSeed::for_run(scenario.seed, 0));
//! assert_eq!(result.steps.len(), 301);
//!
//! // The measures are cumulative counts and the state after the step.
//! let last = result.last();
//! let red_share = f64::from(last.task_robots[0]) / variant.world.robots as f64;
//! println!(
//!     "after {} steps: {:.0} % of the robots on red, {} pucks foraged, {} switches",
//!     last.step,
//!     100.0 * red_share,
//!     last.foraged_total(),
//!     last.switches()
//! );
//! // Each robot's tally adds up to the swarm's count.
//! let by_robot: u64 = result.robots.iter().map(|r| r.foraged.iter().sum::<u64>()).sum();
//! assert_eq!(by_robot, last.foraged_total());
//!
//! // A file with a mistake is refused with its place and what was expected.
//! let error = config::parse("[world]\nrobots = -3\n", "bad.toml").unwrap_err();
//! assert_eq!((error.line, error.key.as_deref()), (Some(2), Some("world.robots")));
//! # Ok::<(), forage::ScenarioError>(())
//! ```
//!
//! A whole job, every variant's every run, is [`experiment::job::run_all`] on a rayon pool, and
//! [`experiment::summary::summarise`] turns it into the figures of `summary.json` (means over
//! runs with their spread, per phase and in total); [`experiment::claims::assess`] checks the
//! paper's claims on it. [`config::source`] finds a scenario by a built-in's name
//! ([`experiment::builtin`]) or a path.
//!
//! # A policy of your own
//!
//! The simulator is generic over [`Policy`]: a robot's task after each observation is the
//! policy's decision, from what the robot knows ([`Observation`]), a memory of its own per
//! robot, and the robot's random stream. Any variant supplies the world, the robots and the
//! history length the policy runs with.
//!
//! ```
//! use forage::model::scenario::{TaskIdx, Weights};
//! use forage::policy::history::history_estimate;
//! use forage::rng::{Rng, RunSeed};
//! use forage::{Observation, Policy, config, simulate};
//!
//! /// History1 with a dead band: a robot leaves its task only when the other task's demand
//! /// beats its threshold by more than `margin`.
//! struct Hysteresis {
//!     margin: f64,
//! }
//!
//! impl Policy for Hysteresis {
//!     // Nothing to keep beyond the puck history the simulator keeps for every robot.
//!     type Memory = ();
//!
//!     fn memory(&self, _history_length: usize) {}
//!
//!     fn decide(&self, _memory: &mut (), seen: &Observation<'_>, _rng: &mut Rng) -> TaskIdx {
//!         let Some(estimate) = history_estimate(seen.history, Weights::Uniform) else {
//!             return seen.task; // nothing seen yet
//!         };
//!         let red = estimate[0] - seen.thresholds[0];
//!         match seen.task {
//!             TaskIdx::GREEN if red > self.margin => TaskIdx::RED,
//!             TaskIdx::RED if red < -self.margin => TaskIdx::GREEN,
//!             task => task,
//!         }
//!     }
//! }
//!
//! let scenario = config::parse("[[phase]]\nsteps = 300\nred_fraction = 0.3\n", "hysteresis")?;
//! let variant = &scenario.variants[0];
//! let seed = RunSeed::for_run(scenario.seed, 0);
//! let result = simulate(&scenario, variant, &Hysteresis { margin: 0.1 }, seed);
//! // The same seed gives the same run: a run is a pure function of its inputs.
//! assert_eq!(result, simulate(&scenario, variant, &Hysteresis { margin: 0.1 }, seed));
//! assert!(result.last().decisions > 0);
//! # Ok::<(), forage::ScenarioError>(())
//! ```
//!
//! # Where things are
//!
//! - [`model`]: the validated scenario and what a run measures.
//! - [`config`]: the scenario file, its errors, and the resolved file written back.
//! - [`sim`]: one run ([`simulate`], [`sim::run`] with an observer or a stop), and [`Sim`], its
//!   state as observers read it.
//! - [`policy`]: the [`Policy`] trait and the built-in policies, histories and response rules.
//! - [`experiment`]: jobs, the built-in scenarios, statistics over runs, the paper's claims and
//!   the references without an arena (the mean field, the non-spatial run, the N-task
//!   allocation).
//! - [`record`]: a run's trajectory for the replay viewer.
//! - [`rng`]: the generator and the per-run streams; [`world`]: plane geometry and the pucks as
//!   observers see them; [`math`]: the portable transcendental functions.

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

/// The guide's page on writing a policy (docs/guide/src/policy.md), whose Rust blocks
/// `cargo test` compiles and runs as doctests, so that the page cannot drift from the library.
/// Only doctests see it: the file lies outside the published crate.
#[cfg(doctest)]
#[doc = include_str!("../../../docs/guide/src/policy.md")]
pub struct GuidePolicyPage;

/// The crate's README (the registry's page), whose Rust block runs as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct CrateReadme;
