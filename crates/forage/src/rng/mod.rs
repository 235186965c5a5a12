//! The random number generator and how a run's randomness is divided into streams.
//!
//! A run owns one seed. Every random draw of the run comes from a stream derived from that
//! seed and a fixed label: the set-up stream, and per step one stream per robot for what it
//! senses and does, one per robot for where the puck it grips reappears, one per robot for its
//! policy's decision, one for the step's world event (a phase's recolouring), and one per
//! event that changes the swarm (`model::event`). A robot's draws in a step therefore do not depend on how many draws
//! other robots made, nor on the order in which threads visit robots, which is what lets a
//! step be computed in parallel and still give the same bytes as a sequential one.
//!
//! The generator is PCG-64 MCG (`rand_pcg::Pcg64Mcg`), whose output for a given state is fixed
//! by its specification on every platform. Gaussian draws are the library's own ziggurat
//! (`normal`), whose few transcendental functions are the portable ones of `crate::math`.

mod normal;
mod normal_tables;

pub use normal::standard_normal;

use rand::RngExt;

/// The generator every draw comes from.
pub type Rng = rand_pcg::Pcg64Mcg;

/// A run's seed and the streams derived from it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunSeed(pub u64);

/// Stream labels: the high bits of a stream's key say what the stream is for.
const LABEL_SETUP: u64 = 1;
const LABEL_ROBOT_STEP: u64 = 2;
const LABEL_WORLD_STEP: u64 = 3;
const LABEL_PUCK_PLACEMENT: u64 = 4;
const LABEL_RESAMPLING: u64 = 5;
const LABEL_REGENERATION: u64 = 6;
const LABEL_OBSERVATION: u64 = 7;
const LABEL_EVENTS: u64 = 8;

impl RunSeed {
    /// The seed of run `run_idx` of a job seeded with `job_seed`. Variants share run seeds, so
    /// run `r` of every variant starts from the same positions (common random numbers).
    pub fn for_run(job_seed: u64, run_idx: u64) -> RunSeed {
        RunSeed(mix(job_seed ^ mix(run_idx.wrapping_add(0x5eed))))
    }

    /// The stream for placing robots and pucks and drawing thresholds before step 0.
    pub fn setup(self) -> Rng {
        self.stream(LABEL_SETUP, 0, 0)
    }

    /// The stream robot `robot_idx` draws from during step `step`.
    pub fn robot_step(self, step: u64, robot_idx: u64) -> Rng {
        self.stream(LABEL_ROBOT_STEP, step, robot_idx)
    }

    /// The run's key to its robot-step streams, for a step that derives one stream per robot:
    /// `robot_steps().stream(step, robot_idx)` is `robot_step(step, robot_idx)`, without
    /// deriving the part that depends on the run alone once per robot.
    pub fn robot_steps(self) -> RobotSteps {
        RobotSteps { high: self.high(LABEL_ROBOT_STEP) }
    }

    /// The stream for the new place of the puck robot `robot_idx` grips in step `step`.
    pub fn regeneration(self, step: u64, robot_idx: u64) -> Rng {
        self.stream(LABEL_REGENERATION, step, robot_idx)
    }

    /// The stream robot `robot_idx`'s policy draws from when it decides in step `step`.
    pub fn observation(self, step: u64, robot_idx: u64) -> Rng {
        self.stream(LABEL_OBSERVATION, step, robot_idx)
    }

    /// The stream for world events in step `step` (the recolouring at a phase change).
    pub fn world_step(self, step: u64) -> Rng {
        self.stream(LABEL_WORLD_STEP, step, 0)
    }

    /// The stream for the `event_idx`-th event of step `step` (which robots an event takes,
    /// where robots it brings in are placed, the thresholds new ones draw), apart from every
    /// stream a run without events draws from.
    pub fn events(self, step: u64, event_idx: u64) -> Rng {
        self.stream(LABEL_EVENTS, step, event_idx)
    }

    /// The stream for moving regenerated pucks off robots' bodies at the end of step `step`
    /// (pucks as obstacles only), apart from the phase recolouring of the same step.
    pub fn puck_placement(self, step: u64) -> Rng {
        self.stream(LABEL_PUCK_PLACEMENT, step, 0)
    }

    fn stream(self, label: u64, a: u64, b: u64) -> Rng {
        keyed(self.high(label), label, a, b)
    }

    /// The high half of every key of the streams labelled `label`.
    fn high(self, label: u64) -> u64 {
        mix(self.0 ^ mix(label))
    }
}

/// A run's robot-step streams, their run-wide part derived once (`RunSeed::robot_steps`).
#[derive(Clone, Copy, Debug)]
pub struct RobotSteps {
    high: u64,
}

impl RobotSteps {
    /// The stream robot `robot_idx` draws from during step `step`.
    pub fn stream(self, step: u64, robot_idx: u64) -> Rng {
        keyed(self.high, LABEL_ROBOT_STEP, step, robot_idx)
    }
}

/// The stream of key (`high`, `label`, `a`, `b`).
fn keyed(high: u64, label: u64, a: u64, b: u64) -> Rng {
    let low = mix(high ^ mix(a ^ mix(b.wrapping_add(label))));
    // Invariant: an MCG state must be odd; `Pcg64Mcg::new` sets the low bit itself.
    Rng::new(((high as u128) << 64) | low as u128)
}

/// SplitMix64's finaliser: a bijective mix of 64 bits, so distinct inputs give distinct keys.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The stream an analysis of a finished job draws its bootstrap resamples of variant
/// `variant_idx`'s runs from, for a job seeded with `job_seed`. It is apart from every run's
/// streams, so a report's standard errors are as reproducible as its means.
pub fn resampling(job_seed: u64, variant_idx: u64) -> Rng {
    keyed(mix(job_seed ^ mix(LABEL_RESAMPLING)), LABEL_RESAMPLING, variant_idx, 0)
}

/// A normal draw with mean 0 and standard deviation `sd`. A zero `sd` draws nothing, so a
/// noise source that is switched off costs nothing.
pub fn gaussian(rng: &mut Rng, sd: f64) -> f64 {
    if sd == 0.0 {
        return 0.0;
    }
    standard_normal(rng) * sd
}

/// A uniform draw in [0, 1).
pub fn uniform(rng: &mut Rng) -> f64 {
    rng.random::<f64>()
}

/// A uniform index in 0..n. Invariant: n > 0.
pub fn index(rng: &mut Rng, n: usize) -> usize {
    assert!(n > 0, "index() needs a non-empty range");
    rng.random_range(0..n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    /// Pins the generator and the stream derivation: if either changes, every published
    /// number changes, so this must fail loudly.
    #[test]
    fn first_values_are_pinned() {
        let seed = RunSeed::for_run(1, 0);
        let mut setup = seed.setup();
        let firsts: Vec<u64> = (0..3).map(|_| setup.next_u64()).collect();
        let mut robot = seed.robot_step(7, 3);
        let robot_first = robot.next_u64();
        let mut raw = Rng::new(42);
        let raw_first = raw.next_u64();
        assert_eq!(
            (seed.0, firsts, robot_first, raw_first),
            (PINNED_SEED, PINNED_SETUP.to_vec(), PINNED_ROBOT, PINNED_RAW),
        );
    }

    proptest::proptest! {
        /// A step's robot streams derived through `robot_steps` are the streams `robot_step`
        /// gives.
        #[test]
        fn robot_steps_give_the_robot_step_streams(job_seed: u64, run_idx in 0u64..1000, step: u64, robot_idx: u64) {
            let seed = RunSeed::for_run(job_seed, run_idx);
            let (mut a, mut b) = (seed.robot_steps().stream(step, robot_idx), seed.robot_step(step, robot_idx));
            proptest::prop_assert_eq!((a.next_u64(), a.next_u64()), (b.next_u64(), b.next_u64()));
        }
    }

    const PINNED_SEED: u64 = 8038239006130193684;
    const PINNED_SETUP: [u64; 3] = [6425136642488286632, 11306165382757953131, 15140397750945483677];
    const PINNED_ROBOT: u64 = 13407083923904692523;
    const PINNED_RAW: u64 = 7184547247844913162;

    #[test]
    fn streams_differ() {
        let seed = RunSeed(9);
        let a = seed.robot_step(0, 0).next_u64();
        let b = seed.robot_step(0, 1).next_u64();
        let c = seed.robot_step(1, 0).next_u64();
        let d = seed.world_step(0).next_u64();
        let e = seed.setup().next_u64();
        let all = [a, b, c, d, e];
        for i in 0..all.len() {
            for j in i + 1..all.len() {
                assert_ne!(all[i], all[j]);
            }
        }
    }
}
