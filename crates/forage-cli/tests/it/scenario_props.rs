//! A property test over random valid scenario *texts*: many keys at once (world, robot,
//! energy, phases, variants with every policy, option and rule key, sweeps). Each parses, survives the
//! round trip through `to_toml`, and every variant runs a few steps with the step invariants
//! holding: bodies inside the wall and apart, counts consistent, no NaN.

use forage::model::scenario::TaskIdx;
use forage::policy::BuiltinPolicy;
use forage::rng::RunSeed;
use forage::{Policy, Sim, config};
use proptest::prelude::*;

fn check_step<P: Policy>(sim: &Sim<'_, P>, previous: &forage::StepMeasures) {
    let body = sim.geometry();
    let positions = sim.robot_positions();
    for (i, a) in positions.iter().enumerate() {
        assert!(a.is_finite(), "robot {i} at {a:?}");
        assert!(a.length() <= body.arena_radius_m - body.robot_radius_m + 1e-9, "robot {i} outside the wall");
        for b in &positions[i + 1..] {
            assert!(a.distance_squared(*b).sqrt() >= 2.0 * body.robot_radius_m - 1e-9, "bodies overlap");
        }
    }
    let m = sim.measures();
    let red = sim.robots().filter(|r| r.task == TaskIdx::RED).count();
    assert_eq!(m.task_robots[0] as usize, red);
    assert!(m.puck_share[0].is_finite() && (0.0..=1.0).contains(&m.puck_share[0]));
    assert_eq!(m.step, previous.step + 1);
    for t in 0..2 {
        assert!(m.foraged[t] >= previous.foraged[t] && m.switches_to[t] >= previous.switches_to[t]);
    }
    let foraged: u64 = sim.tallies().iter().map(|t| t.foraged.iter().sum::<u64>()).sum();
    assert_eq!(foraged, m.foraged_total());
    for (robot_idx, robot) in sim.robots().enumerate() {
        let history = sim.history(robot_idx);
        assert!(robot.heading_rad.is_finite() && history.len() <= history.capacity());
    }
    for threshold in sim.thresholds() {
        assert!(threshold.iter().all(|t| t.is_finite()));
    }
}

/// A threshold policy's rule keys, each present or left to its default, every value one that
/// the variant's `choice` accepts (under `cumulative` only the paper's response, no adaptation
/// and the demand stimulus).
fn rule_text() -> impl Strategy<Value = String> {
    let maybe = |low: f64, high: f64| prop::option::of(low..high);
    let setting = || 0u8..3; // 0: key absent; 1: the default written out; 2: the other setting
    (
        any::<bool>(),
        prop::option::of(any::<bool>()),
        setting(),
        maybe(0.5, 10.0),
        setting(),
        maybe(0.0, 1.0),
        maybe(0.0, 1.0),
        setting(),
        maybe(0.01, 5.0),
        maybe(0.5, 10.0),
    )
        .prop_map(|(cumulative, order, response, steepness, adapt, learn, forget, stimulus, gain, max)| {
            let mut t = String::new();
            let mut key = |present: bool, line: String| {
                if present {
                    t += &line;
                    t.push('\n');
                }
            };
            if cumulative {
                key(true, "choice = \"cumulative\"".into());
                key(
                    order.is_some(),
                    format!(
                        "task_order = {}",
                        if order == Some(true) { "[\"green\", \"red\"]" } else { "[\"red\", \"green\"]" }
                    ),
                );
                key(response > 0, "response = \"deterministic\"".into());
                key(adapt > 0, "adapt = false".into());
                key(stimulus > 0, "stimulus = \"demand\"".into());
                return t;
            }
            key(order.is_some(), "choice = \"argmax\"".into());
            key(response > 0, format!("response = \"{}\"", if response == 2 { "sigmoid" } else { "deterministic" }));
            key(response == 2 && steepness.is_some(), format!("steepness = {}", steepness.unwrap_or(2.0)));
            key(adapt > 0, format!("adapt = {}", adapt == 2));
            key(adapt == 2 && learn.is_some(), format!("learn = {}", learn.unwrap_or(0.0)));
            key(adapt == 2 && forget.is_some(), format!("forget = {}", forget.unwrap_or(0.0)));
            key(stimulus > 0, format!("stimulus = \"{}\"", if stimulus == 2 { "deficit" } else { "demand" }));
            key(stimulus == 2 && gain.is_some(), format!("stimulus_gain = {}", gain.unwrap_or(1.0)));
            key(stimulus == 2 && max.is_some(), format!("stimulus_max = {}", max.unwrap_or(1.0)));
            t
        })
}

/// One `[[variant]]` table: a policy with the options it accepts, and maybe overrides.
fn variant_text() -> impl Strategy<Value = String> {
    let policy = prop::sample::select(vec!["history1", "history2", "ratio", "stochastic", "fixed"]);
    let weights = prop::sample::select(vec!["uniform", "newest", "oldest"]);
    let options =
        (policy, weights.clone(), weights, any::<bool>(), any::<bool>(), any::<bool>(), 1usize..40, 1u32..8, 0u32..25);
    (options, rule_text()).prop_map(
        |((policy, w, ew, even, always, separate, history_length, period, robots), rule)| {
            let mut t = format!("[[variant]]\npolicy = \"{policy}\"\n");
            // The stochastic and fixed policies keep no history: the key is refused for them.
            if !matches!(policy, "stochastic" | "fixed") {
                t += &format!("history_length = {history_length}\n");
            }
            match policy {
                "history1" | "history2" => {
                    t += &format!("weights = \"{w}\"\nthresholds = \"{}\"\n", if even { "even" } else { "random" });
                    if policy == "history2" {
                        t += &format!("estimate_weights = \"{ew}\"\n");
                    }
                    t += &rule;
                }
                "ratio" => {
                    t += &format!(
                        "ratio_switch = \"{}\"\nratio_history = \"{}\"\n",
                        if always { "always" } else { "proportional" },
                        if separate { "separate" } else { "shared" }
                    );
                }
                _ => {}
            }
            if robots > 0 {
                t += &format!("[variant.world]\nrobots = {robots}\n");
            }
            t += &format!("[variant.robot]\nvision_period_steps = {period}\n");
            t
        },
    )
}

/// `text` without the lines that set a key one of `sweeps` varies (by the key's last part).
fn without_swept(text: &str, sweeps: &[(&str, &str)]) -> String {
    text.lines()
        .filter(|line| {
            let key = line.split(" = ").next().unwrap_or("");
            !sweeps.iter().any(|(swept, _)| swept.rsplit('.').next() == Some(key))
        })
        .map(|line| format!("{line}\n"))
        .collect()
}

fn scenario_text() -> impl Strategy<Value = String> {
    let world = (5.0f64..300.0, 1usize..30, 0usize..60, any::<bool>(), any::<bool>(), 0.0f64..1.0, 0.01f64..0.2);
    let robot = (
        0.1f64..0.6,
        0.05f64..0.5,
        0.0f64..1.0,
        0.0f64..0.1,
        1.0f64..180.0,
        0.5f64..8.0,
        any::<bool>(),
        0u32..5,
        (0.0f64..90.0, 0.0f64..30.0, 0.0f64..0.5, 0.0f64..5.0),
    );
    let energy = (0.0f64..3.0, 0.0f64..3.0, 0.0f64..3.0);
    let phases = prop::collection::vec((1u64..6, 0.0f64..=1.0), 1..4);
    // No sweep, one, or a grid of two (`[[sweep]]`), over keys every variant has or only some do.
    let sweeps = prop::sample::subsequence(
        vec![
            ("history_length", "[3, 7]"),
            ("robot.vision_period_steps", "[1, 4]"),
            ("world.pucks", "[0, 9]"),
            ("phase.red_fraction", "[0.0, 1.0]"),
            ("robot.camera_half_angle_deg", "[45.0, 180.0]"),
            ("weights", "[\"uniform\", \"oldest\"]"),
        ],
        0..=2,
    );
    (world, robot, energy, phases, prop::collection::vec(variant_text(), 1..4), sweeps, any::<i64>()).prop_map(
        |(w, r, e, phases, variants, sweeps, seed)| {
            let mut t = format!("name = \"prop\"\nruns = 2\nseed = {}\n", seed.unsigned_abs() >> 1);
            // The top-level [world], [robot] and [energy] leave a swept key to the sweep too.
            let top = |text: String| {
                let swept: Vec<_> = sweeps.iter().copied().filter(|(key, _)| !key.starts_with("phase.")).collect();
                without_swept(&text, &swept)
            };
            t += &top(format!(
                "[world]\narena_area_m2 = {}\nrobots = {}\npucks = {}\nregenerate = {}\npucks_are_obstacles = {}\n\
                 puck_wall_margin_m = {}\npuck_radius_m = {}\n",
                w.0, w.1, w.2, w.3, w.4, w.5, w.6
            ));
            let (diameter, speed, ir, ir_sd, half_angle, camera, steps_clock, pause, (turn, turn_sd, speed_sd, head_sd)) = r;
            t += &top(format!(
                "[robot]\ndiameter_m = {diameter}\nspeed_m_per_step = {speed}\nir_range_m = {ir}\nir_noise_sd_m = {ir_sd}\n\
                 grip_distance_m = {diameter}\ncamera_half_angle_deg = {half_angle}\ncamera_range_m = {camera}\n\
                 vision_clock = \"{}\"\nswitch_pause_steps = {pause}\navoid_turn_deg = {turn}\nturn_noise_sd_deg = {turn_sd}\n\
                 speed_noise_sd = {speed_sd}\nheading_noise_sd_deg = {head_sd}\n",
                if steps_clock { "steps" } else { "moving" }
            ));
            t += &format!("[energy]\nmove_cost = {}\ngrip_cost = {}\nswitch_cost = {}\n", e.0, e.1, e.2);
            for (steps, red) in phases {
                t += &format!("[[phase]]\nsteps = {steps}\nred_fraction = {red}\n");
            }
            let header = if sweeps.len() > 1 { "[[sweep]]" } else { "[sweep]" };
            for (key, values) in &sweeps {
                t += &format!("{header}\nkey = \"{key}\"\nvalues = {values}\n");
            }
            let any_threshold_variant = variants.iter().any(|v| v.contains("weights = "));
            for (i, v) in variants.iter().enumerate() {
                // A variant leaves a swept key to the sweep: setting it too is an error.
                let own = without_swept(v, &sweeps);
                t += &own.replacen("[[variant]]\n", &format!("[[variant]]\nname = \"v{i}\"\n"), 1);
            }
            // A sweep over `weights` or `history_length` needs a variant that has the key.
            if !any_threshold_variant && sweeps.iter().any(|(key, _)| matches!(*key, "weights" | "history_length")) {
                t += "[[variant]]\nname = \"h\"\npolicy = \"history1\"\n";
            }
            t
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_valid_scenario_texts_parse_round_trip_and_run(text in scenario_text()) {
        let scenario = match config::parse(&text, "prop.toml") {
            Ok(s) => s,
            // Only a crowd that does not fit may be refused: every other value is in range.
            Err(e) => {
                prop_assert!(e.message.contains("do not fit") || e.message.contains("cannot hold"), "{e}\n{text}");
                return Ok(());
            }
        };
        let again = config::parse(&config::to_toml(&scenario), "prop.toml").unwrap();
        prop_assert_eq!(&again, &scenario);
        for variant in &scenario.variants {
            let policy = BuiltinPolicy::for_variant(variant);
            let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(scenario.seed, 1));
            for _ in 0..variant.total_steps().min(12) {
                let previous = *sim.measures();
                sim.step();
                check_step(&sim, &previous);
            }
        }
    }
}
