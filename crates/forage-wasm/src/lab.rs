//! The live lab's sessions: runs that a page sets up from scenario text, steps a few at a time,
//! reads as typed arrays over the module's memory (no per-robot text), and changes while they
//! run (a new demand from the next step, `forage::sim::live`).
//!
//! A session is addressed by a handle, a small positive integer (0 answers "no session": the
//! error is the last answer). After `forage_lab_view`, the robots' positions (x, y as f32),
//! headings (f32 radians), tasks and behaviours (u8), the present pucks (x, y, task as f32),
//! the counters (f64, laid out as [`Counter`] says) and the robots' statuses (u8, the codes of
//! `forage::record::status_code`: 0 active, 1 failed, 2 removed, 3 not added yet) stay at the
//! addresses the pointer exports give until the next call into the module; the page reads them
//! as views.

use std::cell::RefCell;
use std::fmt::Write as _;

use forage::model::scenario::{MAX_TASKS, Phase, PhaseRobot, Scenario};
use forage::policy::BuiltinPolicy;
use forage::record::status_code;
use forage::rng::RunSeed;
use forage::{Sim, config};

/// The counters' slots before the per-task ones.
#[repr(usize)]
pub enum Counter {
    /// Steps done.
    Step = 0,
    /// The run's length.
    TotalSteps = 1,
    /// The number of tasks.
    Tasks = 2,
    /// Robot-steps spent wandering, since step 0.
    Wandering = 3,
    /// Moves shortened or refused, since step 0.
    Blocked = 4,
    /// Policy evaluations, since step 0.
    Decisions = 5,
    /// Robot-steps moving forward, since step 0.
    Moving = 6,
    /// The observation period the next step runs with.
    VisionPeriod = 7,
    /// The turn noise the next step runs with, in degrees.
    TurnNoise = 8,
    /// The heading noise the next step runs with, in degrees.
    HeadingNoise = 9,
}

/// Where the per-task counters start; task t's `k`-th is at `PER_TASK + t·TASK_SLOTS + k`, with k
/// 0 robots on it, 1 pucks foraged, 2 switches to it, 3 its share of the pucks present, 4 the
/// demand the last step ran with (the first phase's before the first step), 5 the demand the
/// next step will run with.
pub const PER_TASK: usize = 10;
/// Counters per task.
pub const TASK_SLOTS: usize = 6;

/// One live run and the scenario it borrows.
struct Session {
    /// Dropped before the scenario and the policy it borrows (see `Drop`).
    sim: Option<Sim<'static, BuiltinPolicy>>,
    scenario: *mut Scenario,
    policy: *mut BuiltinPolicy,
    positions: Vec<f32>,
    headings: Vec<f32>,
    tasks: Vec<u8>,
    behaviours: Vec<u8>,
    pucks: Vec<f32>,
    counters: Vec<f64>,
    statuses: Vec<u8>,
}

impl Drop for Session {
    fn drop(&mut self) {
        self.sim = None;
        // SAFETY: both were leaked from boxes by `Session::new` and only the sim, dropped just
        // above, borrowed them.
        unsafe {
            drop(Box::from_raw(self.policy));
            drop(Box::from_raw(self.scenario));
        }
    }
}

impl Session {
    fn new(scenario: Scenario, variant_idx: usize, run: u64) -> Result<Session, String> {
        if variant_idx >= scenario.variants.len() {
            return Err(format!("variant {variant_idx} does not exist; the scenario has {}", scenario.variants.len()));
        }
        let scenario: &'static mut Scenario = Box::leak(Box::new(scenario));
        let scenario_ptr: *mut Scenario = scenario;
        // SAFETY: the pointer was just leaked; from here on it is only read, until `Drop`.
        let scenario: &'static Scenario = unsafe { &*scenario_ptr };
        let variant = &scenario.variants[variant_idx];
        let policy: &'static mut BuiltinPolicy = Box::leak(Box::new(BuiltinPolicy::for_variant(variant)));
        let policy_ptr: *mut BuiltinPolicy = policy;
        // SAFETY: as for the scenario.
        let policy: &'static BuiltinPolicy = unsafe { &*policy_ptr };
        let sim = Sim::new(scenario, variant, policy, RunSeed::for_run(scenario.seed, run));
        Ok(Session {
            sim: Some(sim),
            scenario: scenario_ptr,
            policy: policy_ptr,
            positions: Vec::new(),
            headings: Vec::new(),
            tasks: Vec::new(),
            behaviours: Vec::new(),
            pucks: Vec::new(),
            counters: vec![0.0; PER_TASK + MAX_TASKS * TASK_SLOTS],
            statuses: Vec::new(),
        })
    }

    fn sim(&self) -> &Sim<'static, BuiltinPolicy> {
        // Invariant: the sim is taken only by `Drop`.
        self.sim.as_ref().expect("a live session has its sim")
    }

    fn sim_mut(&mut self) -> &mut Sim<'static, BuiltinPolicy> {
        self.sim.as_mut().expect("a live session has its sim")
    }

    fn total_steps(&self) -> u64 {
        self.sim().phases().iter().map(|p| p.steps).sum()
    }

    /// Steps up to `n` times, never past the run's end; answers the steps done.
    fn step(&mut self, n: u32) -> u64 {
        let total = self.total_steps();
        let sim = self.sim_mut();
        for _ in 0..n {
            if sim.step_count() >= total {
                break;
            }
            sim.step();
        }
        sim.step_count()
    }

    /// Fills the views' buffers from the run's state.
    fn view(&mut self) {
        let sim = self.sim.as_ref().expect("a live session has its sim");
        let n_tasks = sim.n_tasks();
        self.positions.clear();
        self.headings.clear();
        self.tasks.clear();
        self.behaviours.clear();
        self.statuses.clear();
        for robot in sim.robots() {
            self.positions.extend([robot.position.x as f32, robot.position.y as f32]);
            self.headings.push(robot.heading_rad as f32);
            self.tasks.push(robot.task.0);
            self.behaviours.push(robot.behaviour as u8);
            self.statuses.push(status_code(robot.status));
        }
        self.pucks.clear();
        for puck in sim.pucks().filter(|p| p.present) {
            self.pucks.extend([puck.position.x as f32, puck.position.y as f32, f32::from(puck.colour.0)]);
        }
        let m = sim.measures();
        let step = sim.step_count();
        let phases = sim.phases();
        let (last, next) = (phase_of(phases, step.max(1)), phase_of(phases, step + 1));
        let c = &mut self.counters;
        c[Counter::Step as usize] = step as f64;
        c[Counter::TotalSteps as usize] = phases.iter().map(|p| p.steps).sum::<u64>() as f64;
        c[Counter::Tasks as usize] = n_tasks as f64;
        c[Counter::Wandering as usize] = m.wandering_steps as f64;
        c[Counter::Blocked as usize] = m.blocked as f64;
        c[Counter::Decisions as usize] = m.decisions as f64;
        c[Counter::Moving as usize] = m.moving_steps as f64;
        let base = &sim.variant().robot;
        let robot = next.map(|p| p.robot).unwrap_or_default();
        c[Counter::VisionPeriod as usize] = f64::from(robot.vision_period_steps.unwrap_or(base.vision_period_steps));
        c[Counter::TurnNoise as usize] = robot.turn_noise_sd_deg.unwrap_or(base.turn_noise_sd_deg);
        c[Counter::HeadingNoise as usize] = robot.heading_noise_sd_deg.unwrap_or(base.heading_noise_sd_deg);
        for t in 0..n_tasks {
            let at = PER_TASK + t * TASK_SLOTS;
            c[at] = f64::from(m.task_robots[t]);
            c[at + 1] = m.foraged[t] as f64;
            c[at + 2] = m.switches_to[t] as f64;
            c[at + 3] = m.puck_share[t];
            c[at + 4] = last.map_or(f64::NAN, |p| p.shares[t]);
            c[at + 5] = next.map_or(f64::NAN, |p| p.shares[t]);
        }
    }

    /// Robot `robot_idx` for the inspector, as JSON: task, status (its code), thresholds, stimuli
    /// (null unless the policy keeps them) and history (tasks, oldest first).
    fn robot_json(&self, robot_idx: usize) -> Result<String, String> {
        let sim = self.sim();
        if robot_idx >= sim.n_robots() {
            return Err(format!("robot {robot_idx} does not exist; the run has {}", sim.n_robots()));
        }
        let robot = sim.robot(robot_idx);
        let n = sim.n_tasks();
        let list = |values: &[f64]| values.iter().map(|v| json_number(*v)).collect::<Vec<_>>().join(",");
        let mut out = format!(
            "{{\"robot\":{robot_idx},\"task\":{},\"status\":{},\"thresholds\":[{}]",
            robot.task.0,
            status_code(robot.status),
            list(robot.thresholds)
        );
        match sim.stimuli(robot_idx) {
            Some(s) => write!(out, ",\"stimuli\":[{}]", list(&s[..n])),
            None => write!(out, ",\"stimuli\":null"),
        }
        .expect("writing to a String");
        let history: Vec<String> = sim.history(robot_idx).iter().map(|t| t.0.to_string()).collect();
        write!(out, ",\"history\":[{}],\"history_length\":{}}}", history.join(","), sim.variant().history_length)
            .expect("writing to a String");
        Ok(out)
    }

    /// The demand schedule in force, as the `[[phase]]` tables that write it.
    fn phases_toml(&self) -> String {
        let mut out = String::new();
        for phase in self.sim().phases() {
            let shares: Vec<String> = phase.shares.iter().map(|s| format!("{s:?}")).collect();
            write!(out, "[[phase]]\nsteps = {}\nshares = [{}]\n", phase.steps, shares.join(", "))
                .expect("writing to a String");
            let r = &phase.robot;
            if let Some(v) = r.turn_noise_sd_deg {
                writeln!(out, "turn_noise_sd_deg = {v:?}").expect("writing to a String");
            }
            if let Some(v) = r.heading_noise_sd_deg {
                writeln!(out, "heading_noise_sd_deg = {v:?}").expect("writing to a String");
            }
            if let Some(v) = r.vision_period_steps {
                writeln!(out, "vision_period_steps = {v}").expect("writing to a String");
            }
            out.push('\n');
        }
        out
    }
}

/// The phase that covers step `step` (the steps after its start up to its end), if any.
fn phase_of(phases: &[Phase], step: u64) -> Option<&Phase> {
    let mut end = 0;
    phases.iter().find(|p| {
        end += p.steps;
        step <= end
    })
}

/// A number as JSON writes it (`null` for what JSON has no number for).
fn json_number(v: f64) -> String {
    if v.is_finite() { format!("{v:?}") } else { "null".to_owned() }
}

thread_local! {
    /// The sessions by handle − 1; a freed one leaves `None`.
    static SESSIONS: RefCell<Vec<Option<Session>>> = const { RefCell::new(Vec::new()) };
}

fn with_session<T>(handle: u32, f: impl FnOnce(&mut Session) -> T) -> Option<T> {
    SESSIONS.with_borrow_mut(|sessions| {
        let idx = (handle as usize).checked_sub(1)?;
        sessions.get_mut(idx)?.as_mut().map(f)
    })
}

/// Sets up run `run` of variant `variant_idx` of the scenario whose TOML text is `text` (its
/// seed and every other key as the file says) and answers its handle, or an error message.
pub fn new_session(text: &str, origin: &str, variant_idx: usize, run: u64) -> Result<u32, String> {
    let scenario = config::parse(text, origin).map_err(|e| e.to_string())?;
    let session = Session::new(scenario, variant_idx, run)?;
    SESSIONS.with_borrow_mut(|sessions| {
        sessions.push(Some(session));
        Ok(sessions.len() as u32)
    })
}

/// Frees session `handle` (nothing when there is none).
pub fn free_session(handle: u32) {
    let taken = SESSIONS.with_borrow_mut(|sessions| {
        (handle as usize).checked_sub(1).and_then(|idx| sessions.get_mut(idx)).and_then(Option::take)
    });
    drop(taken);
}

/// Steps session `handle` up to `n` times (never past its end); the steps done, or `None`.
pub fn step(handle: u32, n: u32) -> Option<u64> {
    with_session(handle, |s| s.step(n))
}

/// Refreshes session `handle`'s views and answers its number of robots and of present pucks.
pub fn view(handle: u32) -> Option<(usize, usize)> {
    with_session(handle, |s| {
        s.view();
        (s.tasks.len(), s.pucks.len() / 3)
    })
}

/// The addresses of session `handle`'s views: positions, headings, tasks, behaviours, pucks,
/// counters, statuses (null pointers when there is no session).
pub fn views(handle: u32) -> [usize; 7] {
    with_session(handle, |s| {
        [
            s.positions.as_ptr() as usize,
            s.headings.as_ptr() as usize,
            s.tasks.as_ptr() as usize,
            s.behaviours.as_ptr() as usize,
            s.pucks.as_ptr() as usize,
            s.counters.as_ptr() as usize,
            s.statuses.as_ptr() as usize,
        ]
    })
    .unwrap_or([0; 7])
}

/// Sets session `handle`'s demand from the next step (`forage::Sim::set_demand`).
pub fn set_demand(handle: u32, shares: &[f64]) -> Result<(), String> {
    with_session(handle, |s| s.sim_mut().set_demand(shares).map_err(|e| e.to_string()))
        .unwrap_or_else(|| Err(format!("no lab session {handle}")))
}

/// Sets session `handle`'s robot keys from the next step (`forage::Sim::set_robot`): the noises
/// in degrees and the observation period, each left as it is when not finite (negative for the
/// period).
pub fn set_robot(
    handle: u32,
    turn_noise_sd_deg: f64,
    heading_noise_sd_deg: f64,
    vision_period_steps: f64,
) -> Result<(), String> {
    let given = |v: f64| v.is_finite().then_some(v);
    let robot = PhaseRobot {
        turn_noise_sd_deg: given(turn_noise_sd_deg),
        heading_noise_sd_deg: given(heading_noise_sd_deg),
        vision_period_steps: (vision_period_steps >= 0.0).then_some(vision_period_steps as u32),
    };
    with_session(handle, |s| s.sim_mut().set_robot(robot).map_err(|e| e.to_string()))
        .unwrap_or_else(|| Err(format!("no lab session {handle}")))
}

/// Robot `robot_idx` of session `handle` for the inspector, as JSON.
pub fn robot(handle: u32, robot_idx: usize) -> Result<String, String> {
    with_session(handle, |s| s.robot_json(robot_idx)).unwrap_or_else(|| Err(format!("no lab session {handle}")))
}

/// Session `handle`'s demand schedule as `[[phase]]` tables.
pub fn phases(handle: u32) -> Result<String, String> {
    with_session(handle, |s| s.phases_toml()).ok_or_else(|| format!("no lab session {handle}"))
}

/// The scenario file `text` checked as the command line checks it, `origin` naming it in the
/// message: its fully resolved TOML (what `forage show` writes), or the message.
pub fn check(bytes: &[u8], origin: &str) -> Result<String, String> {
    config::parse_bytes(bytes, origin).map(|s| config::annotated_toml(&s)).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "[[phase]]\nsteps = 100\nred_fraction = 0.3\n[[variant]]\nname = \"a\"\npolicy = \"history1\"\n";

    #[test]
    fn a_session_steps_and_takes_a_demand() {
        let h = new_session(TEXT, "t.toml", 0, 0).unwrap();
        assert_eq!(view(h), Some((20, 50)));
        assert_eq!(step(h, 10), Some(10));
        set_demand(h, &[0.6, 0.4]).unwrap();
        assert_eq!(step(h, 1000), Some(100), "a session stops at the run's end");
        assert_eq!(
            phases(h).unwrap(),
            "[[phase]]\nsteps = 10\nshares = [0.3, 0.7]\n\n[[phase]]\nsteps = 90\nshares = [0.6, 0.4]\n\n"
        );
        set_robot(h, 40.0, f64::NAN, 2.0).unwrap_err();
        free_session(h);
        let h = new_session(TEXT, "t.toml", 0, 0).unwrap();
        step(h, 5);
        set_robot(h, 40.0, f64::NAN, 2.0).unwrap();
        view(h);
        let counters = views(h)[5] as *const f64;
        // SAFETY: the counters' buffer, just filled by `view`, outlives this read.
        let (period, turn) =
            unsafe { (*counters.add(Counter::VisionPeriod as usize), *counters.add(Counter::TurnNoise as usize)) };
        assert_eq!((period, turn), (2.0, 40.0));
        assert_eq!(
            phases(h).unwrap(),
            "[[phase]]\nsteps = 5\nshares = [0.3, 0.7]\n\n[[phase]]\nsteps = 95\nshares = [0.3, 0.7]\nturn_noise_sd_deg = 40.0\nvision_period_steps = 2\n\n"
        );
        assert!(robot(h, 3).unwrap().starts_with("{\"robot\":3,"));
        assert!(robot(h, 20).is_err());
        free_session(h);
        assert_eq!(step(h, 1), None);
    }

    /// The status view follows the run's events: 12 robots and 2 slots for the robots added,
    /// the removed robot's status 2 after the removal, the added ones 3 until they come in.
    #[test]
    fn the_status_view_follows_the_events() {
        let text = "[world]\nrobots = 12\npucks = 30\narena_area_m2 = 189\n[[phase]]\nsteps = 40\nred_fraction = 0.3\n\
                    [[event]]\nstep = 10\nremove = 1\n[[event]]\nstep = 20\nadd = 2\n";
        let h = new_session(text, "t.toml", 0, 0).unwrap();
        let statuses = |h: u32| {
            let (n, _) = view(h).unwrap();
            // SAFETY: the statuses' buffer, just filled by `view`, holds `n` bytes until the next call.
            unsafe { std::slice::from_raw_parts(views(h)[6] as *const u8, n).to_vec() }
        };
        assert_eq!(statuses(h), [[0; 12].as_slice(), &[3, 3]].concat());
        step(h, 11);
        let after = statuses(h);
        assert_eq!((after.iter().filter(|&&s| s == 2).count(), &after[12..]), (1, [3, 3].as_slice()));
        step(h, 10);
        assert_eq!(statuses(h).iter().filter(|&&s| s == 0).count(), 13);
        free_session(h);
    }

    #[test]
    fn a_bad_file_answers_the_command_lines_message() {
        let e = check(b"[world]\nrobots = \"x\"\n", "bad.toml").unwrap_err();
        assert_eq!(e, "bad.toml:2:10: `world.robots`: invalid type: string \"x\", expected a whole number");
        assert!(new_session(TEXT, "t.toml", 1, 0).is_err());
    }
}
