//! Tests of the run: invariants over many random worlds, determinism, the parallel step against
//! the sequential one, and the behaviours a scenario can pin down.

use super::*;
use crate::config;
use crate::policy::BuiltinPolicy;
use proptest::prelude::*;

/// A scenario from TOML text; tests state only what differs from the defaults.
fn scenario(text: &str) -> Scenario {
    config::parse(text, "test").unwrap_or_else(|e| panic!("{e}"))
}

/// Checks the invariants of docs/model.md §1–§6 on a run's state.
fn check_invariants<P: Policy>(sim: &Sim<'_, P>, n_pucks: usize, regenerate: bool) {
    let body = &sim.body;
    let positions = sim.robot_positions();
    let min_gap = 2.0 * body.robot_radius_m;
    for (i, a) in positions.iter().enumerate() {
        assert!(a.is_finite(), "robot {i} at {a:?}");
        assert!(a.length() <= body.centre_limit_m + 1e-9, "robot {i} outside the wall: {}", a.length());
        for (j, b) in positions.iter().enumerate().skip(i + 1) {
            let d = a.distance_squared(*b).sqrt();
            assert!(d >= min_gap - 1e-9, "robots {i} and {j} overlap at step {}: {d}", sim.step_count());
        }
    }
    for (robot_idx, robot) in sim.robots().enumerate() {
        let history = sim.history(robot_idx);
        assert!(history.len() <= history.capacity());
        assert!(robot.heading_rad.is_finite());
        // Invariant: a heading is a unit vector, kept so by every turn.
        assert!((robot.heading.length() - 1.0).abs() < 1e-12, "robot {robot_idx}'s heading {:?}", robot.heading);
    }
    let m = sim.measures();
    let red = sim.robots().filter(|r| r.task == TaskIdx::RED).count();
    let green = sim.robots().filter(|r| r.task == TaskIdx::GREEN).count();
    assert_eq!(red + green, sim.n_robots());
    assert_eq!(m.task_robots[0] as usize, red);
    if regenerate {
        assert_eq!(sim.pucks().filter(|p| p.present).count(), n_pucks, "puck count must stay constant");
    } else {
        let present = sim.pucks().filter(|p| p.present).count() as u64;
        assert_eq!(present + m.foraged_total(), n_pucks as u64);
    }
    assert!(m.puck_share[0].is_finite() && (0.0..=1.0).contains(&m.puck_share[0]));
    let tallies: u64 = sim.tallies().iter().map(|t| t.foraged.iter().sum::<u64>()).sum();
    assert_eq!(tallies, m.foraged_total());
    let switches: u64 = sim.tallies().iter().map(|t| t.switches_to.iter().sum::<u64>()).sum();
    assert_eq!(switches, m.switches());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Over random small worlds and seeds: bodies inside the wall and apart, histories no
    /// longer than L, every robot red or green, pucks conserved.
    #[test]
    fn invariants_hold_over_many_seeds(
        seed in any::<u64>(),
        robots in 1usize..60,
        area in 20.0f64..400.0,
        pucks in 0usize..120,
        regenerate in any::<bool>(),
        obstacles in any::<bool>(),
        history_length in 1usize..30,
        policy in prop::sample::select(vec!["history1", "history2", "ratio", "stochastic", "fixed"]),
        pause in 0u32..10,
        clock in prop::sample::select(vec!["moving", "steps"]),
    ) {
        // The stochastic and fixed policies keep no history: a length is refused for them.
        let history = if matches!(policy, "stochastic" | "fixed") {
            String::new()
        } else {
            format!("history_length = {history_length}\n")
        };
        let text = format!(
            "[world]\narena_area_m2 = {area}\nrobots = {robots}\npucks = {pucks}\nregenerate = {regenerate}\n\
             pucks_are_obstacles = {obstacles}\n[robot]\nswitch_pause_steps = {pause}\nvision_clock = \"{clock}\"\n\
             vision_period_steps = 3\n[[phase]]\nsteps = 60\nred_fraction = 0.3\n[[phase]]\nsteps = 60\nred_fraction = 0.9\n\
             [[variant]]\npolicy = \"{policy}\"\n{history}"
        );
        let parsed = config::parse(&text, "prop");
        // Too many robots for a small arena is refused by validation: such a case tests
        // nothing, so proptest discards it and draws another instead of counting it as passed.
        prop_assume!(parsed.is_ok(), "refused: {:?}", parsed.as_ref().err());
        let s = parsed.expect("assumed valid");
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut sim = Sim::new(&s, variant, &policy, RunSeed(seed));
        check_invariants(&sim, pucks, regenerate);
        for _ in 0..variant.total_steps() {
            sim.step();
            check_invariants(&sim, pucks, regenerate);
        }
    }
}

/// A step spread over a pool gives exactly the sequential step's state, for swarms of
/// several chunks and for every policy.
#[test]
fn parallel_step_matches_sequential_step() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for policy_name in ["history1", "history2", "ratio", "stochastic"] {
        let s = crate::experiment::builtin::at_paper_density(5000, 40, policy_name, 20);
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let sequential = simulate(&s, variant, &policy, RunSeed(8));
        let parallel = run(
            &s,
            variant,
            &policy,
            RunSeed(8),
            RunOptions { parallelism: Parallelism::Pool(&pool), ..RunOptions::default() },
        );
        assert_eq!(Some(sequential), parallel, "{policy_name}");
    }
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let s = scenario("[[phase]]\nsteps = 300\nred_fraction = 0.3\n");
    for variant in &s.variants {
        let policy = BuiltinPolicy::for_variant(variant);
        let a = simulate(&s, variant, &policy, RunSeed(5));
        let b = simulate(&s, variant, &policy, RunSeed(5));
        let c = simulate(&s, variant, &policy, RunSeed(6));
        assert_eq!(a, b, "{}: the same seed must give the same run", variant.name);
        assert_ne!(a, c, "{}: another seed should give another run", variant.name);
    }
}

#[test]
fn phases_recolour_pucks_to_the_target_share() {
    let s = scenario(
        "[[phase]]\nsteps = 5\nred_fraction = 0.3\n[[phase]]\nsteps = 5\nred_fraction = 0.8\n[[phase]]\nsteps = 5\nred_fraction = 0.5\n",
    );
    let variant = &s.variants[0];
    let policy = BuiltinPolicy::for_variant(variant);
    let result = simulate(&s, variant, &policy, RunSeed(1));
    let shares: Vec<f64> = [0usize, 5, 6, 10, 11, 15].iter().map(|&i| result.steps[i].puck_share[0]).collect();
    assert_eq!(shares, [0.3, 0.3, 0.8, 0.8, 0.5, 0.5]);
}

#[test]
fn half_the_robots_start_red() {
    for robots in [1, 2, 7, 20] {
        let s = scenario(&format!("[world]\nrobots = {robots}\n"));
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let sim = Sim::new(&s, variant, &policy, RunSeed(3));
        assert_eq!(sim.measures().task_robots[0] as usize, robots / 2);
    }
}

#[test]
fn a_paused_robot_stands_still() {
    // With a long pause, every switch freezes the robot; a robot that switched at some
    // step must not move for the pause that follows.
    let s = scenario("[robot]\nswitch_pause_steps = 16\n[[phase]]\nsteps = 400\nred_fraction = 0.8\n");
    let variant = &s.variants[0];
    let policy = BuiltinPolicy::for_variant(variant);
    let mut sim = Sim::new(&s, variant, &policy, RunSeed(2));
    let mut checked = 0;
    for _ in 0..400 {
        let before: Vec<(Vec2, u32)> =
            (0..sim.n_robots()).map(|r| (sim.robot(r).position, sim.robots.pause_left[r])).collect();
        sim.step();
        for (robot_idx, (position, pause_left)) in before.into_iter().enumerate() {
            if pause_left > 0 {
                assert_eq!(sim.robot_positions()[robot_idx], position);
                assert_eq!(sim.robot(robot_idx).behaviour, crate::robot::Behaviour::Pause);
                checked += 1;
            }
        }
    }
    assert!(checked > 0, "no robot ever paused");
}

#[test]
fn fixed_policy_never_switches_and_stochastic_switches_often() {
    let s = scenario(
        "[[phase]]\nsteps = 500\nred_fraction = 0.3\n[[variant]]\nname = \"F\"\npolicy = \"fixed\"\n[[variant]]\nname = \"S\"\npolicy = \"stochastic\"\n",
    );
    let fixed = simulate(&s, &s.variants[0], &BuiltinPolicy::for_variant(&s.variants[0]), RunSeed(1));
    let stochastic = simulate(&s, &s.variants[1], &BuiltinPolicy::for_variant(&s.variants[1]), RunSeed(1));
    assert_eq!(fixed.last().switches(), 0);
    assert!(fixed.last().decisions > 0);
    let rate = stochastic.last().switches() as f64 / stochastic.last().decisions as f64;
    assert!((rate - 0.42).abs() < 0.05, "stochastic switches per decision {rate}, want ≈ 2·0.3·0.7");
}

/// `scenario` with `n_tasks` tasks: every phase of every variant gets the shares `shares(phase
/// index)`, and each variant the rule `rule` and thresholds `thresholds`.
fn with_tasks(
    mut s: Scenario,
    n_tasks: usize,
    shares: impl Fn(usize) -> Vec<f64>,
    rule: Rule,
    thresholds: ThresholdScheme,
) -> Scenario {
    let names = ["red", "green", "blue", "amber", "violet", "teal", "grey", "pink"];
    s.tasks = names[..n_tasks]
        .iter()
        .map(|name| crate::model::scenario::Task {
            name: name.to_string(),
            colour: crate::model::scenario::Rgb(0, 0, 0),
        })
        .collect();
    for phases in std::iter::once(&mut s.phases).chain(s.variants.iter_mut().map(|v| &mut v.phases)) {
        for (idx, phase) in phases.iter_mut().enumerate() {
            phase.shares = shares(idx);
        }
    }
    for v in &mut s.variants {
        v.rule = rule;
        v.thresholds = thresholds;
    }
    s
}

use crate::model::scenario::{Adapt, Choice, Response, Rule, Stimulus, ThresholdScheme};

/// Every policy and rule runs for 2 to 8 tasks; robots are counted once per task, each phase
/// starts with its target counts of pucks, thresholds stay in [0, 1] and the tallies end with
/// the thresholds the robots hold.
#[test]
fn every_policy_and_rule_runs_for_two_to_eight_tasks() {
    let argmax = Rule::default();
    let rules = [
        (argmax, ThresholdScheme::Random),
        (argmax, ThresholdScheme::Equal),
        (Rule { choice: Choice::Cumulative, task_order: [7, 6, 5, 4, 3, 2, 1, 0], ..argmax }, ThresholdScheme::Even),
        (Rule { response: Response::Sigmoid { steepness: 2.0 }, ..argmax }, ThresholdScheme::Random),
        (Rule { adapt: Some(Adapt { learn: 0.05, forget: 0.01 }), ..argmax }, ThresholdScheme::Equal),
        (
            Rule {
                adapt: Some(Adapt { learn: 0.05, forget: 0.01 }),
                stimulus: Stimulus::Deficit { gain: 0.1, max: 2.0 },
                ..argmax
            },
            ThresholdScheme::Random,
        ),
    ];
    for n_tasks in 2..=8usize {
        // Phase k puts half the demand on task k mod N and spreads the rest evenly.
        let shares = |phase: usize| -> Vec<f64> {
            (0..n_tasks).map(|t| if t == phase % n_tasks { 0.5 } else { 0.5 / (n_tasks - 1) as f64 }).collect()
        };
        for policy in ["history1", "history2", "ratio", "stochastic", "fixed"] {
            for &(rule, thresholds) in &rules {
                let uses_rule = matches!(policy, "history1" | "history2");
                if !uses_rule && rule != argmax {
                    continue;
                }
                // The cumulative rule needs its order to be a permutation of the tasks.
                let mut rule = rule;
                if rule.choice == Choice::Cumulative {
                    let mut order = [0u8; MAX_TASKS];
                    for (slot, o) in order.iter_mut().enumerate().take(n_tasks) {
                        *o = (n_tasks - 1 - slot) as u8;
                    }
                    rule.task_order = order;
                }
                let history = if matches!(policy, "stochastic" | "fixed") { "" } else { "history_length = 5\n" };
                let base = scenario(&format!(
                    "[world]\nrobots = 30\npucks = 61\n[[phase]]\nsteps = 40\nred_fraction = 0.5\n[[phase]]\nsteps = 40\n\
                     red_fraction = 0.5\n[[variant]]\npolicy = \"{policy}\"\n{history}[variant.robot]\n\
                     vision_period_steps = 2\n"
                ));
                let s = with_tasks(base, n_tasks, shares, rule, thresholds);
                let variant = &s.variants[0];
                let p = BuiltinPolicy::for_variant(variant);
                let mut sim = Sim::new(&s, variant, &p, RunSeed(n_tasks as u64));
                let context = format!("{policy} {rule:?} {thresholds:?}, {n_tasks} tasks");
                for step in 0..80u64 {
                    if step == 0 || step == 40 {
                        let phase = &variant.phases[(step / 40) as usize];
                        let want = crate::model::demand::target_counts(&phase.shares, 61);
                        if step == 40 {
                            sim.step(); // the recolouring happens at the phase's first step
                        }
                        let mut counts = [0usize; MAX_TASKS];
                        for puck in sim.pucks().filter(|p| p.present) {
                            counts[puck.colour.index()] += 1;
                        }
                        // Regenerated pucks keep their colour, so the step's grips leave the counts.
                        assert_eq!(counts, want, "{context}: the phase starting at step {step}");
                        if step == 40 {
                            continue;
                        }
                    }
                    sim.step();
                    let m = sim.measures();
                    let mut on_task = [0u32; MAX_TASKS];
                    for robot in sim.robots() {
                        assert!(robot.task.index() < n_tasks, "{context}: task {:?}", robot.task);
                        on_task[robot.task.index()] += 1;
                    }
                    assert_eq!(m.task_robots, on_task, "{context}");
                    let share_sum: f64 = m.puck_share.iter().sum();
                    assert!((share_sum - 1.0).abs() < 1e-12, "{context}: puck shares sum to {share_sum}");
                    for theta in sim.thresholds() {
                        assert!(theta[..n_tasks].iter().all(|t| (0.0..=1.0).contains(t)), "{context}: {theta:?}");
                        assert!(theta[n_tasks..].iter().all(|&t| t == 0.0));
                    }
                }
                for (tally, theta) in sim.tallies().iter().zip(sim.thresholds()) {
                    assert_eq!(tally.theta_end, theta, "{context}");
                }
            }
        }
    }
}

/// Robots start in N equal blocks: ⌊k·M/N⌋ robots on the first k tasks.
#[test]
fn initial_tasks_are_dealt_in_equal_blocks() {
    for (robots, n_tasks) in [(20usize, 2usize), (20, 3), (7, 5), (60, 8)] {
        let base = scenario(&format!("[world]\nrobots = {robots}\n[[variant]]\npolicy = \"fixed\"\n"));
        let s =
            with_tasks(base, n_tasks, |_| vec![1.0 / n_tasks as f64; n_tasks], Rule::default(), ThresholdScheme::Even);
        let p = BuiltinPolicy::for_variant(&s.variants[0]);
        let sim = Sim::new(&s, &s.variants[0], &p, RunSeed(4));
        for task in 0..n_tasks {
            let want = (task + 1) * robots / n_tasks - task * robots / n_tasks;
            assert_eq!(
                sim.measures().task_robots[task] as usize,
                want,
                "{robots} robots, {n_tasks} tasks, task {task}"
            );
        }
    }
}

/// For two tasks `cumulative` with `even` is `argmax` with `even`, row for row (docs/model.md §4).
#[test]
fn cumulative_is_argmax_for_two_tasks() {
    let s = crate::experiment::builtin::load("fig3").unwrap().unwrap();
    for variant in s.variants.iter().filter(|v| v.policy.uses_thresholds()) {
        let cumulative = Variant { rule: Rule { choice: Choice::Cumulative, ..variant.rule }, ..variant.clone() };
        for seed in 0..2u64 {
            let a = simulate(&s, variant, &BuiltinPolicy::for_variant(variant), RunSeed(seed));
            let b = simulate(&s, &cumulative, &BuiltinPolicy::for_variant(&cumulative), RunSeed(seed));
            assert!(a == b, "{} seed {seed}: cumulative differs from argmax", variant.name);
        }
    }
}
