//! The parser's unit tests: defaults, round trips, sweeps and grids, and bad input located
//! (tasks and response rules: `task_tests`).

use super::*;
use crate::model::scenario::{PolicySpec, SweepValue, Variant};

fn err(text: &str) -> ScenarioError {
    parse(text, "test.toml").expect_err("this scenario should be refused")
}

#[test]
fn an_empty_file_is_fig3() {
    let s = parse("", "x.toml").unwrap();
    assert_eq!(s.name, "x");
    assert_eq!(s.runs, 20);
    assert_eq!(s.world.robots, 20);
    assert_eq!(s.world.pucks, 50);
    assert_eq!(s.phases.len(), 3);
    assert_eq!(s.total_steps(), 3000);
    let names: Vec<&str> = s.variants.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["History1", "History2", "Ratio"]);
    assert!((s.world.arena_radius_m() - 10.0134).abs() < 1e-4);
}

#[test]
fn resolved_file_round_trips() {
    let text = r#"
        name = "rt"
        runs = 3
        [world]
        robots = 30
        [[phase]]
        steps = 10
        red_fraction = 0.25
        [[variant]]
        name = "H2"
        policy = "history2"
        estimate_weights = "oldest"
        [variant.robot]
        camera_half_angle_deg = 10.0
        [[variant]]
        name = "R"
        policy = "ratio"
        ratio_switch = "always"
    "#;
    let first = parse(text, "rt.toml").unwrap();
    let written = to_toml(&first);
    let second = parse(&written, "rt.toml").unwrap();
    assert_eq!(first, second, "resolved file:\n{written}");
    assert_eq!(second.variants[0].robot.camera_half_angle_deg, 10.0);
    assert_eq!(second.variants[1].robot.camera_half_angle_deg, 30.0);
}

/// `forage show`'s text: two comment lines and a blank one over the resolved file, which still
/// parses to the same scenario.
#[test]
fn the_annotated_file_is_the_resolved_file_under_its_comment() {
    let scenario = parse("name = \"a\"\n[[phase]]\nsteps = 4\nred_fraction = 0.5\n", "a.toml").unwrap();
    let annotated = annotated_toml(&scenario);
    let head = "# forage scenario `a`, fully resolved: every key is spelled out with the value in force.\n\
                # Run it with `forage run FILE.toml`; delete a key to get its default.\n\n";
    assert_eq!(annotated.strip_prefix(head), Some(to_toml(&scenario).as_str()));
    assert_eq!(parse(&annotated, "a.toml"), Ok(scenario));
}

#[test]
fn a_sweep_crosses_every_variant_with_every_value() {
    let text = r#"
        [sweep]
        key = "history_length"
        label = "L"
        values = [5, 10]
        [[variant]]
        name = "History1"
        [[variant]]
        name = "History2"
        policy = "history2"
    "#;
    let s = parse(text, "sweep.toml").unwrap();
    let names: Vec<&str> = s.variants.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["History1 L=5", "History1 L=10", "History2 L=5", "History2 L=10"]);
    assert_eq!(s.variants[1].history_length, 10);
    assert_eq!(s.variants[3].sweep.as_ref().unwrap().base, "History2");
    assert_eq!(s.variants[3].sweep.as_ref().unwrap().value_of(0), Some(&SweepValue::Integer(10)));
    let again = parse(&to_toml(&s), "sweep.toml").unwrap();
    assert_eq!(s, again, "{}", to_toml(&s));
}

#[test]
fn sweeps_reach_robot_world_and_phase_keys() {
    let check = |key: &str, values: &str, probe: &dyn Fn(&Variant) -> f64, want: &[f64]| {
        let text = format!("[sweep]\nkey = \"{key}\"\nvalues = {values}\n[[variant]]\nname = \"H\"\n");
        let s = parse(&text, "t").unwrap_or_else(|e| panic!("{e}"));
        let got: Vec<f64> = s.variants.iter().map(probe).collect();
        assert_eq!(got, want, "{key}");
        assert_eq!(parse(&to_toml(&s), "t").unwrap(), s, "{key} round trip");
    };
    check("robot.vision_period_steps", "[2, 3]", &|v| v.robot.vision_period_steps.into(), &[2.0, 3.0]);
    check("world.pucks", "[10, 150]", &|v| v.world.pucks as f64, &[10.0, 150.0]);
    check("phase.red_fraction", "[0.1, 0.9]", &|v| v.phases[2].red_fraction(), &[0.1, 0.9]);
    check("robot.camera_half_angle_deg", "[10, 30.0]", &|v| v.robot.camera_half_angle_deg, &[10.0, 30.0]);
}

/// (scenario text, expected line, expected key, words the message must contain)
#[test]
fn bad_input_is_located() {
    let cases: &[(&str, Option<usize>, &str, &str)] = &[
        ("runs = 5\n[world]\nrobotz = 3\n", Some(3), "world.robotz", "unknown field"),
        ("[world]\nrobots = -5\n", Some(2), "world.robots", "from 1 to"),
        ("[world]\nrobots = \"many\"\n", Some(2), "world.robots", "invalid type"),
        ("[[phase]]\nsteps = 10\nred_fraction = 1.5\n", Some(3), "phase[0].red_fraction", "fraction"),
        ("[[phase]]\nsteps = 10\n", Some(1), "phase[0].red_fraction", "needs `red_fraction`"),
        ("[[variant]]\nname = \"a\"\npolicy = \"nope\"\n", Some(3), "variant[0].policy", "unknown policy `nope`"),
        ("[[variant]]\nname = \"a\"\n[[variant]]\nname = \"a\"\n", Some(4), "variant[1].name", "used twice"),
        ("[[variant]]\npolicy = \"ratio\"\nthresholds = \"even\"\n", Some(3), "variant[0].thresholds", "applies only"),
        ("[robot]\ncamera_half_angle_deg = 181.0\n", Some(2), "robot.camera_half_angle_deg", "at most 180"),
        ("[world]\narena_area_m2 = 1.0\nrobots = 100\n", Some(3), "world.robots", "do not fit"),
        (
            "[[variant]]\nname = \"big\"\n[variant.world]\nrobots = 100000\n",
            Some(4),
            "variant[0].world.robots",
            "do not fit",
        ),
        ("seed = -1\n", Some(1), "seed", "from 0"),
        ("runs = 0\n", Some(1), "runs", "from 1"),
        ("phase = []\n", Some(1), "phase", "at least one"),
        ("variant = []\n", Some(1), "variant", "at least one"),
        ("[robot]\nvision_period_steps = 0\n", Some(2), "robot.vision_period_steps", "from 1"),
        ("[[variant]]\nhistory_length = 0\n", Some(2), "variant[0].history_length", "from 1"),
        ("[robot]\nir_range_m = nan\n", Some(2), "robot.ir_range_m", "found NaN"),
        ("[robot]\ncamera_range_m = inf\n", Some(2), "robot.camera_range_m", "found inf"),
        ("runs = = 3\n", Some(1), "", "invalid"),
        ("[robot]\ndiameter_m = \"big\"\n", Some(2), "robot.diameter_m", "expected a number"),
        ("[[variant]]\npolicy = \"greedy\"\n", Some(2), "variant[0].policy", "`history1`, `history2`"),
        ("[sweep]\nkey = \"robot.nope\"\nvalues = [1]\n", Some(2), "sweep.key", "unknown field"),
        ("[sweep]\nkey = \"policy\"\nvalues = [\"ratio\"]\n", Some(2), "sweep.key", "cannot sweep"),
        ("[sweep]\nkey = \"robot.diameter_m\"\nvalues = [\"2\"]\n", Some(3), "sweep.values", "expected a number"),
        ("first_run = -1\n", Some(1), "first_run", "from 0"),
        ("[sweep]\nkey = \"history_length\"\nvalues = [5, 0]\n", Some(3), "sweep.values", "with `history_length` = 0"),
        ("[sweep]\nkey = \"history_length\"\nvalues = []\n", Some(3), "sweep.values", "at least one"),
        ("[sweep]\nkey = \"history_length\"\nvalues = [5, 5]\n", Some(3), "sweep.values", "twice"),
        ("[sweep]\nvalues = [5]\n", Some(1), "sweep", "needs `key`"),
        ("[sweep]\nkey = \"history_length\"\nvalues = [5]\nlabels = \"L\"\n", Some(4), "sweep.labels", "unknown field"),
    ];
    for &(text, line, key, words) in cases {
        let e = err(text);
        assert_eq!(e.line, line, "{text:?} → {e}");
        if !key.is_empty() {
            assert_eq!(e.key.as_deref(), Some(key), "{text:?} → {e}");
        }
        assert!(e.to_string().contains(words), "{text:?} → {e} (want {words:?})");
        assert!(e.to_string().starts_with("test.toml:"), "{e}");
    }
}

pub(super) fn names(s: &Scenario) -> Vec<&str> {
    s.variants.iter().map(|v| v.name.as_str()).collect()
}

pub(super) fn round_trips(s: &Scenario) {
    let written = to_toml(s);
    let again = parse(&written, &s.name).unwrap_or_else(|e| panic!("{e}\n{written}"));
    assert_eq!(&again, s, "resolved file:\n{written}");
}

#[test]
fn sweeps_make_a_grid_with_the_first_sweep_outermost() {
    let text = r#"
        [[sweep]]
        key = "history_length"
        label = "L"
        values = [10, 20]
        [[sweep]]
        key = "robot.vision_period_steps"
        label = "period"
        values = [3, 4, 5]
        [[variant]]
        name = "History1"
    "#;
    let s = parse(text, "grid.toml").unwrap();
    assert_eq!(
        names(&s),
        [
            "History1 L=10 period=3",
            "History1 L=10 period=4",
            "History1 L=10 period=5",
            "History1 L=20 period=3",
            "History1 L=20 period=4",
            "History1 L=20 period=5",
        ]
    );
    let v = &s.variants[4];
    assert_eq!((v.history_length, v.robot.vision_period_steps), (20, 4));
    let point = v.sweep.as_ref().unwrap();
    assert_eq!(point.base, "History1");
    assert_eq!(point.value_of(0), Some(&SweepValue::Integer(20)));
    assert_eq!(point.value_of(1), Some(&SweepValue::Integer(4)));
    assert_eq!(s.sweeps.len(), 2);
    round_trips(&s);
    let written = to_toml(&s);
    assert_eq!(written.matches("[[sweep]]").count(), 2, "{written}");
}

#[test]
fn a_single_sweep_table_in_brackets_twice_is_the_same_sweep() {
    let one = parse("[sweep]\nkey = \"world.pucks\"\nvalues = [10, 20]\n", "s").unwrap();
    let many = parse("[[sweep]]\nkey = \"world.pucks\"\nvalues = [10, 20]\n", "s").unwrap();
    assert_eq!(one, many);
    assert!(to_toml(&many).contains("\n[sweep]\n"), "{}", to_toml(&many));
}

#[test]
fn a_sweep_leaves_alone_the_variants_that_lack_its_key() {
    let text = r#"
        [[sweep]]
        key = "weights"
        values = ["uniform", "newest"]
        [[sweep]]
        key = "history_length"
        label = "L"
        values = [5, 10]
        [[variant]]
        name = "H1"
        [[variant]]
        name = "R"
        policy = "ratio"
        [[variant]]
        name = "S"
        policy = "stochastic"
    "#;
    let s = parse(text, "partial.toml").unwrap();
    assert_eq!(
        names(&s),
        [
            "H1 weights=uniform L=5",
            "H1 weights=uniform L=10",
            "H1 weights=newest L=5",
            "H1 weights=newest L=10",
            "R L=5",
            "R L=10",
            "S"
        ]
    );
    assert_eq!(s.variants[2].policy, PolicySpec::History1 { weights: crate::model::scenario::Weights::Newest });
    let ratio = s.variants[5].sweep.as_ref().unwrap();
    assert_eq!((ratio.value_of(0), ratio.value_of(1)), (None, Some(&SweepValue::Integer(10))));
    assert!(s.variants[6].sweep.is_none());
    round_trips(&s);
}

#[test]
fn phase_sweeps_cross_each_other() {
    let text = "[[phase]]\nsteps = 10\nred_fraction = 0.5\n[[phase]]\nsteps = 20\nred_fraction = 0.5\n\
                [[sweep]]\nkey = \"phase.red_fraction\"\nlabel = \"red\"\nvalues = [0.1, 0.9]\n\
                [[sweep]]\nkey = \"phase.steps\"\nvalues = [5, 7]\n[[variant]]\nname = \"H\"\n";
    let s = parse(text, "phases.toml").unwrap();
    assert_eq!(names(&s), ["H red=0.1 steps=5", "H red=0.1 steps=7", "H red=0.9 steps=5", "H red=0.9 steps=7"]);
    let v = &s.variants[1];
    assert_eq!(v.phases.iter().map(|p| (p.steps, p.red_fraction())).collect::<Vec<_>>(), [(7, 0.1), (7, 0.1)]);
    round_trips(&s);
}

#[test]
fn the_resolved_file_leaves_swept_keys_to_the_sweep() {
    let fig8 = crate::experiment::builtin::load("fig8").unwrap().unwrap();
    let written = to_toml(&fig8);
    let variants = &written[written.find("[[variant]]").unwrap()..];
    assert!(!variants.contains("history_length"), "fig8's variants must not hold L:\n{written}");
    // A user who copies the file and deletes the sweep gets the default L, not the first value.
    let unswept =
        written.split("[sweep]").next().unwrap().to_string() + &written[written.find("[[variant]]").unwrap()..];
    let s = parse(&unswept, "copy.toml").unwrap();
    assert!(s.variants.iter().all(|v| v.history_length == 20), "{unswept}");
    for name in ["fig7", "fig11", "switch-cost"] {
        let s = crate::experiment::builtin::load(name).unwrap().unwrap();
        let written = to_toml(&s);
        let variants = &written[written.find("[[variant]]").unwrap()..];
        assert!(!variants.contains("[variant.") && !variants.contains("[[variant.phase]]"), "{name}:\n{written}");
        round_trips(&s);
    }
}

#[test]
fn first_run_defaults_to_0_and_is_written_out() {
    let s = parse("", "x").unwrap();
    assert_eq!(s.first_run, 0);
    assert!(to_toml(&s).contains("\nfirst_run = 0\n"), "{}", to_toml(&s));
    let s = parse("first_run = 7\nruns = 1\n", "x").unwrap();
    assert_eq!((s.first_run, s.runs), (7, 1));
    assert!(to_toml(&s).contains("first_run = 7\n"), "{}", to_toml(&s));
    round_trips(&s);
    let largest = format!("first_run = {}\nruns = 1\n", i64::MAX - 1);
    assert_eq!(parse(&largest, "x").unwrap().first_run, (i64::MAX - 1) as u64);
    let e = err(&format!("first_run = {}\nruns = 2\n", i64::MAX - 1));
    assert_eq!(e.key.as_deref(), Some("first_run"), "{e}");
    assert!(e.message.contains("beyond the largest run index"), "{e}");
}

#[test]
fn sweep_problems_name_the_sweep_and_the_variant() {
    let text = "[sweep]\nkey = \"robot.camera_range_m\"\nvalues = [2.0, 4.0]\n\
                [[variant]]\nname = \"H\"\n[variant.robot]\ncamera_range_m = 3.0\n";
    let e = err(text);
    assert_eq!((e.line, e.key.as_deref()), (Some(7), Some("variant[0].robot.camera_range_m")), "{e}");
    assert!(e.message.contains("variant \"H\"") && e.message.contains("the [sweep]"), "{e}");
    let e = err("[[sweep]]\nkey = \"history_length\"\nvalues = [2]\n[[variant]]\nname = \"H\"\nhistory_length = 4\n");
    assert_eq!((e.line, e.key.as_deref()), (Some(6), Some("variant[0].history_length")), "{e}");
    assert!(e.message.contains("`sweep[0]`"), "{e}");
    let e = err(
        "[sweep]\nkey = \"phase.red_fraction\"\nvalues = [0.2]\n[[variant]]\n[[variant.phase]]\nsteps = 5\nred_fraction = 0.5\n",
    );
    assert_eq!((e.line, e.key.as_deref()), (Some(5), Some("variant[0].phase")), "{e}");
    // A value that fails only with another sweep's value is blamed on the later sweep, naming both.
    let crowd = "[world]\narena_area_m2 = 20.0\n[[sweep]]\nkey = \"world.robots\"\nvalues = [10, 400]\n\
                 [[sweep]]\nkey = \"robot.diameter_m\"\nvalues = [0.3, 0.5]\n[[variant]]\nname = \"H\"\n";
    let e = err(crowd);
    assert_eq!(e.key.as_deref(), Some("sweep[0].values"), "{e}");
    let crowd = crowd.replace("[10, 400]", "[10, 80]");
    let e = err(&crowd);
    assert_eq!(e.key.as_deref(), Some("sweep[1].values"), "{e}");
    assert!(e.message.contains("`world.robots` = 80, `robot.diameter_m` = 0.5"), "{e}");
}

#[test]
fn suggestions_for_misspelt_keys_and_names() {
    for (text, want) in [
        ("[world]\npukcs = 3\n", "did you mean `pucks`?"),
        ("runz = 3\n", "did you mean `runs`?"),
        ("first_rn = 3\n", "did you mean `first_run`?"),
        ("[[variant]]\npolicy = \"histroy1\"\n", "did you mean `history1`?"),
        ("[[variant]]\nthresholds = \"evn\"\n", "did you mean `even`?"),
        ("[[variant]]\nweights = \"newst\"\n", "did you mean `newest`?"),
        ("[sweep]\nkey = \"histroy_length\"\nvalues = [1]\n", "did you mean `history_length`?"),
        ("[sweep]\nkey = \"world.pukcs\"\nvalues = [1]\n", "did you mean `pucks`?"),
        ("[sweep]\nkey = \"weights\"\nvalues = [\"newst\"]\n", "did you mean `newest`?"),
    ] {
        let e = err(text);
        assert!(e.message.contains(want), "{text:?} → {e}");
    }
}

#[test]
fn a_phase_sets_its_robot_keys_and_the_resolved_file_keeps_them() {
    let text = "[[phase]]\nsteps = 10\nred_fraction = 0.5\n[[phase]]\nsteps = 20\nred_fraction = 0.2\n\
                turn_noise_sd_deg = 30\nheading_noise_sd_deg = 4.5\nvision_period_steps = 3\n";
    let s = parse(text, "t").unwrap();
    use crate::model::scenario::PhaseRobot;
    assert_eq!(s.phases[0].robot, PhaseRobot::default());
    let set =
        PhaseRobot { turn_noise_sd_deg: Some(30.0), heading_noise_sd_deg: Some(4.5), vision_period_steps: Some(3) };
    assert_eq!(s.phases[1].robot, set);
    assert_eq!(s.variants[0].phases[1].robot, set, "every variant runs the scenario's phases");
    let written = to_toml(&s);
    assert!(
        written.contains(
            "red_fraction = 0.2\nturn_noise_sd_deg = 30.0\nheading_noise_sd_deg = 4.5\nvision_period_steps = 3\n"
        ),
        "{written}"
    );
    assert_eq!(parse(&written, "t").unwrap(), s);
    // Without the keys, the file and the scenario are what they were.
    assert!(defaults().phases.iter().all(|p| p.robot.is_empty()));
}
