//! The parser's unit tests of tasks and response rules: three- and five-task scenarios with
//! every key, their defaults, two-task files written as before, sweeps over the new keys, and
//! their bad input located.

use super::tests::{names, round_trips};
use super::*;
use crate::model::scenario::{
    Adapt, Choice, IDENTITY_ORDER, Phase, Response, Rgb, Rule, Stimulus, ThresholdScheme, Variant,
};

fn err(text: &str) -> ScenarioError {
    parse(text, "test.toml").expect_err("this scenario should be refused")
}

/// Three tasks, both forms of `shares`, and each rule key on a variant of its own.
const THREE_TASKS: &str = r##"
    name = "three"
    [[task]]
    name = "amber"
    colour = "#E69F00"
    [[task]]
    name = "teal"
    [[task]]
    name = "violet"
    [[phase]]
    steps = 10
    shares = [0.5, 0.3, 0.2]
    [[phase]]
    steps = 20
    shares = { violet = 0.4, amber = 0.6 }
    [[variant]]
    name = "argmax"
    [[variant]]
    name = "cumulative"
    policy = "history2"
    choice = "cumulative"
    task_order = ["teal", "amber", "violet"]
    [[variant]]
    name = "sigmoid"
    thresholds = "equal"
    response = "sigmoid"
    steepness = 8
    [[variant]]
    name = "adaptive"
    adapt = true
    learn = 0.02
    [[variant]]
    name = "deficit"
    policy = "history2"
    stimulus = "deficit"
    stimulus_max = 3
    [[variant.phase]]
    steps = 5
    shares = { teal = 1 }
    [[variant]]
    name = "ratio"
    policy = "ratio"
"##;

fn variant<'a>(s: &'a Scenario, name: &str) -> &'a Variant {
    s.variants.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variant {name}"))
}

#[test]
fn three_tasks_with_every_key() {
    let s = parse(THREE_TASKS, "three.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.task_names(), ["amber", "teal", "violet"]);
    // An absent colour is the palette's by index.
    let colours: Vec<String> = s.tasks.iter().map(|t| t.colour.to_string()).collect();
    assert_eq!(colours, ["#e69f00", "#28963c", "#0072b2"]);
    assert_eq!(s.phases[0].shares, [0.5, 0.3, 0.2]);
    assert_eq!(s.phases[1].shares, [0.6, 0.0, 0.4], "a table's absent task has share 0");
    assert!(s.variants.iter().all(|v| v.n_tasks() == 3));

    let argmax = variant(&s, "argmax");
    assert_eq!((argmax.rule, argmax.thresholds), (Rule::default(), ThresholdScheme::Random));
    let cumulative = variant(&s, "cumulative");
    assert_eq!(cumulative.rule.choice, Choice::Cumulative);
    assert_eq!(cumulative.rule.task_order, [1, 0, 2, 3, 4, 5, 6, 7]);
    assert_eq!(cumulative.thresholds, ThresholdScheme::Even, "`even` is defined under `cumulative`");
    let sigmoid = variant(&s, "sigmoid");
    assert_eq!(sigmoid.rule.response, Response::Sigmoid { steepness: 8.0 });
    assert_eq!(sigmoid.thresholds, ThresholdScheme::Equal);
    assert_eq!(variant(&s, "adaptive").rule.adapt, Some(Adapt { learn: 0.02, forget: 0.001 }));
    let deficit = variant(&s, "deficit");
    assert_eq!(deficit.rule.stimulus, Stimulus::Deficit { gain: 0.1, max: 3.0 });
    assert_eq!(deficit.phases, [Phase { steps: 5, shares: vec![0.0, 1.0, 0.0], ..Phase::default() }]);
    let ratio = variant(&s, "ratio");
    assert_eq!((ratio.rule, ratio.thresholds), (Rule::default(), ThresholdScheme::Even));
    round_trips(&s);
}

#[test]
fn five_tasks_with_every_key_in_one_variant() {
    let text = r##"
        [[task]]
        name = "a"
        [[task]]
        name = "b-2"
        colour = "#000000"
        [[task]]
        name = "c_3"
        [[task]]
        name = "D"
        [[task]]
        name = "e"
        [[phase]]
        steps = 100
        shares = { e = 0.1, D = 0.2, c_3 = 0.3, "b-2" = 0.15, a = 0.25 }
        [[variant]]
        name = "everything"
        policy = "history1"
        thresholds = "random"
        choice = "argmax"
        response = "sigmoid"
        steepness = 3.5
        adapt = true
        learn = 0.05
        forget = 0.005
        stimulus = "deficit"
        stimulus_gain = 0.2
        stimulus_max = 1.5
        [[variant]]
        name = "ordered"
        policy = "history2"
        thresholds = "random"
        choice = "cumulative"
        task_order = ["e", "D", "c_3", "b-2", "a"]
        response = "deterministic"
        adapt = false
        stimulus = "demand"
    "##;
    let s = parse(text, "five.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.task_names(), ["a", "b-2", "c_3", "D", "e"]);
    assert_eq!(s.tasks[1].colour, Rgb(0, 0, 0));
    assert_eq!(s.tasks[4].colour.to_string(), "#cc79a7");
    assert_eq!(s.phases[0].shares, [0.25, 0.15, 0.3, 0.2, 0.1]);
    let everything = variant(&s, "everything");
    assert_eq!(
        everything.rule,
        Rule {
            choice: Choice::Argmax,
            task_order: IDENTITY_ORDER,
            response: Response::Sigmoid { steepness: 3.5 },
            adapt: Some(Adapt { learn: 0.05, forget: 0.005 }),
            stimulus: Stimulus::Deficit { gain: 0.2, max: 1.5 },
        }
    );
    let ordered = variant(&s, "ordered");
    assert_eq!(ordered.rule.task_order, [4, 3, 2, 1, 0, 5, 6, 7]);
    assert_eq!((ordered.rule.response, ordered.rule.adapt), (Response::Deterministic, None));
    assert_eq!(ordered.thresholds, ThresholdScheme::Random);
    round_trips(&s);
    // The resolved file spells out every key of each rule, and the parameters of a setting only
    // with that setting: the deterministic `ordered` has no `steepness`, which would be refused.
    let written = to_toml(&s);
    let (everything, ordered) = written.split_once("name = \"ordered\"").unwrap();
    for line in [
        "choice = \"argmax\"",
        "response = \"sigmoid\"",
        "steepness = 3.5",
        "adapt = true",
        "learn = 0.05",
        "forget = 0.005",
        "stimulus = \"deficit\"",
        "stimulus_gain = 0.2",
        "stimulus_max = 1.5",
    ] {
        assert!(everything.contains(&format!("{line}\n")), "{line}:\n{written}");
    }
    for line in [
        "choice = \"cumulative\"",
        "task_order = [\"e\", \"D\", \"c_3\", \"b-2\", \"a\"]",
        "response = \"deterministic\"",
        "adapt = false",
        "stimulus = \"demand\"",
    ] {
        assert!(ordered.contains(&format!("{line}\n")), "{line}:\n{written}");
    }
    for key in ["steepness", "learn", "forget", "stimulus_gain", "stimulus_max"] {
        assert!(!ordered.contains(key), "{key}:\n{written}");
    }
    assert!(!everything.contains("task_order"), "{written}");
    assert_eq!(written.matches("[[task]]").count(), 5, "{written}");
}

#[test]
fn the_new_keys_default_to_the_papers_two_tasks_and_rule() {
    let s = parse("", "x").unwrap();
    assert_eq!(s.task_names(), ["red", "green"]);
    assert_eq!((s.tasks[0].colour, s.tasks[1].colour), (Rgb(200, 50, 50), Rgb(40, 150, 60)));
    assert_eq!(s.phases[1].shares, [0.8, 1.0 - 0.8]);
    for v in &s.variants {
        assert_eq!((v.rule, v.thresholds), (Rule::default(), ThresholdScheme::Even), "{}", v.name);
    }
    // Defaults that take effect once their key's setting is given.
    let s = parse("[[variant]]\nresponse = \"sigmoid\"\nadapt = true\nstimulus = \"deficit\"\n", "x").unwrap();
    let rule = s.variants[0].rule;
    assert_eq!(rule.response, Response::Sigmoid { steepness: 2.0 });
    assert_eq!(rule.adapt, Some(Adapt { learn: 0.01, forget: 0.001 }));
    assert_eq!(rule.stimulus, Stimulus::Deficit { gain: 0.1, max: 2.0 });
    let s = parse("[[variant]]\nchoice = \"cumulative\"\n", "x").unwrap();
    assert_eq!((s.variants[0].rule.task_order, s.variants[0].thresholds), (IDENTITY_ORDER, ThresholdScheme::Even));
    // `even` stays the default with two tasks under `argmax`, whatever the tasks are called.
    let s =
        parse("[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[phase]]\nsteps = 1\nshares = [1, 0]\n", "x").unwrap();
    assert!(s.variants.iter().all(|v| v.thresholds == ThresholdScheme::Even));
}

#[test]
fn two_task_scenarios_are_written_as_before() {
    // Shares for red and green are written back as the red fraction they are.
    let s = parse("[[phase]]\nsteps = 5\nshares = { green = 0.75, red = 0.25 }\n", "x").unwrap();
    assert_eq!(s.phases[0].shares, [0.25, 0.75]);
    let written = to_toml(&s);
    assert!(written.contains("red_fraction = 0.25\n") && !written.contains("shares"), "{written}");
    // The tasks are spelled out too, in the paper's colours.
    assert_eq!(written.matches("[[task]]").count(), 2, "{written}");
    assert!(written.contains("name = \"red\"\ncolour = \"#c83232\"\n"), "{written}");
    round_trips(&s);
    // Listing the default tasks is the same as not listing them.
    let listed = parse("[[task]]\nname = \"red\"\n[[task]]\nname = \"green\"\ncolour = \"#28963C\"\n", "x").unwrap();
    assert_eq!(listed, parse("", "x").unwrap());
    // Red and green in colours of their own keep `red_fraction`.
    let s = parse("[[task]]\nname = \"red\"\ncolour = \"#ff0000\"\n[[task]]\nname = \"green\"\n", "x").unwrap();
    let written = to_toml(&s);
    assert!(written.contains("colour = \"#ff0000\"") && written.contains("red_fraction = 0.3\n"), "{written}");
    round_trips(&s);
    // Shares that are not exactly a fraction and its complement are written as they are.
    let s = parse("[[phase]]\nsteps = 5\nshares = [0.3, 0.7000000001]\n", "x").unwrap();
    assert!(to_toml(&s).contains("shares = [0.3, 0.7000000001]"), "{}", to_toml(&s));
    round_trips(&s);
}

#[test]
fn sweeps_over_the_new_keys() {
    let text = "[sweep]\nkey = \"steepness\"\nlabel = \"n\"\nvalues = [2, 8]\n\
                [[variant]]\nname = \"H\"\nresponse = \"sigmoid\"\n[[variant]]\nname = \"R\"\npolicy = \"ratio\"\n";
    let s = parse(text, "x").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(names(&s), ["H n=2", "H n=8", "R"]);
    assert_eq!(s.variants[1].rule.response, Response::Sigmoid { steepness: 8.0 });
    round_trips(&s);
    let s = parse("[sweep]\nkey = \"choice\"\nvalues = [\"argmax\", \"cumulative\"]\n", "x").unwrap();
    assert_eq!(s.variants[1].rule.choice, Choice::Cumulative);
    round_trips(&s);
    // A red fraction swept over phases that give shares replaces them.
    let s = parse(
        "[[phase]]\nsteps = 5\nshares = [0.5, 0.5]\n[sweep]\nkey = \"phase.red_fraction\"\nvalues = [0.1]\n",
        "x",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.variants[0].phases[0].shares, [0.1, 0.9]);
    round_trips(&s);
    // A phase sweep copies an N-task schedule, table form and all.
    let text = "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n\
                [[phase]]\nsteps = 5\nshares = { c = 1 }\n[sweep]\nkey = \"phase.steps\"\nvalues = [3, 4]\n";
    let s = parse(text, "x").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.variants[1].phases, [Phase { steps: 4, shares: vec![0.0, 0.0, 1.0], ..Phase::default() }]);
    round_trips(&s);
}

/// Tasks, shares and rules: (scenario text, expected line, expected key, words the message
/// must contain). The integration matrix (`tests/it/bad_input.rs`) runs the commonest of
/// these through the command; these are the rest.
#[test]
fn n_task_bad_input_is_located() {
    const TASKS: &str = "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n";
    let three = |rest: &str| format!("{TASKS}[[phase]]\nsteps = 5\nshares = [0.5, 0.3, 0.2]\n{rest}");
    let cases: Vec<(String, Option<usize>, &str, &str)> = vec![
        (TASKS.to_string(), Some(1), "task", "needs its own [[phase]]"),
        ("[[task]]\nname = \"a\"\n".into(), Some(1), "task", "at least 2"),
        ("task = []\n".into(), Some(1), "task", "at least 2"),
        ("[[task]]\ncolour = \"#000000\"\n[[task]]\nname = \"b\"\n".into(), Some(1), "task[0]", "needs `name`"),
        ("[[task]]\nname = \"\"\n[[task]]\nname = \"b\"\n".into(), Some(2), "task[0].name", "ASCII letters"),
        ("[[task]]\nname = \"a\"\nshade = 1\n".into(), Some(3), "task[0].shade", "unknown field"),
        (format!("{TASKS}[[phase]]\nsteps = 5\n"), Some(7), "phase[0].shares", "needs `shares`"),
        (format!("{TASKS}[[phase]]\nsteps = 5\nshares = [0.5, 0.5]\n"), Some(9), "phase[0].shares", "too few"),
        (format!("{TASKS}[[phase]]\nsteps = 5\nshares = {{ a = 1.5 }}\n"), Some(9), "phase[0].shares.a", "at most 1"),
        ("[[phase]]\nsteps = 5\nshares = [1.5, -0.5]\n".into(), Some(3), "phase[0].shares[0]", "at most 1"),
        ("[[phase]]\nsteps = 5\nshares = [nan, 0.5]\n".into(), Some(3), "phase[0].shares[0]", "found NaN"),
        (
            "[[phase]]\nsteps = 5\nshares = { red = \"x\" }\n".into(),
            Some(3),
            "phase[0].shares.red",
            "expected a number",
        ),
        ("[[phase]]\nsteps = 5\nshares = 0.5\n".into(), Some(3), "phase[0].shares", "a list of shares"),
        ("[[phase]]\nsteps = 5\nred_fraction = 0.5\nshares = [0.5, 0.5]\n".into(), Some(4), "phase[0].shares", "both"),
        (
            three("[[variant]]\n[[variant.phase]]\nsteps = 5\nshares = [1, 1, 0]\n"),
            Some(13),
            "variant[0].phase[0].shares",
            "sum to 2",
        ),
        (
            three("[[variant]]\nthresholds = \"even\"\nchoice = \"argmax\"\n"),
            Some(11),
            "variant[0].thresholds",
            "`random` or `equal`",
        ),
        (
            three("[[variant]]\nchoice = \"cumulative\"\ntask_order = [\"a\", \"b\"]\n"),
            Some(12),
            "variant[0].task_order",
            "`c` is missing",
        ),
        (
            three("[[variant]]\nchoice = \"cumulative\"\ntask_order = [\"a\", \"b\", \"x\"]\n"),
            Some(12),
            "variant[0].task_order",
            "no task is named `x`",
        ),
        (three("[sweep]\nkey = \"phase.red_fraction\"\nvalues = [0.1]\n"), Some(11), "sweep.key", "two default tasks"),
        (
            "[[variant]]\nchoice = \"cumulative\"\nthresholds = \"equal\"\n".into(),
            Some(3),
            "variant[0].thresholds",
            "`even` or `random`",
        ),
        (
            "[[variant]]\nchoice = \"cumulative\"\nadapt = true\n".into(),
            Some(3),
            "variant[0].adapt",
            "needs `choice = \"argmax\"`",
        ),
        (
            "[[variant]]\nchoice = \"cumulative\"\nstimulus = \"deficit\"\n".into(),
            Some(3),
            "variant[0].stimulus",
            "needs `choice",
        ),
        ("[[variant]]\nsteepness = 3\n".into(), Some(2), "variant[0].steepness", "only with `response = \"sigmoid\"`"),
        (
            "[[variant]]\nresponse = \"sigmoid\"\nsteepness = 0\n".into(),
            Some(3),
            "variant[0].steepness",
            "greater than 0",
        ),
        ("[[variant]]\nlearn = 0.1\n".into(), Some(2), "variant[0].learn", "only with `adapt = true`"),
        ("[[variant]]\nadapt = true\nforget = inf\n".into(), Some(3), "variant[0].forget", "found inf"),
        ("[[variant]]\nstimulus_gain = 0.1\n".into(), Some(2), "variant[0].stimulus_gain", "only with `stimulus"),
        (
            "[[variant]]\nstimulus = \"deficit\"\nstimulus_gain = -1\n".into(),
            Some(3),
            "variant[0].stimulus_gain",
            "greater than 0",
        ),
        (
            "[[variant]]\npolicy = \"fixed\"\nchoice = \"argmax\"\n".into(),
            Some(3),
            "variant[0].choice",
            "history1 and history2",
        ),
        ("[[variant]]\npolicy = \"stochastic\"\nadapt = false\n".into(), Some(3), "variant[0].adapt", "applies only"),
        ("[[variant]]\nadapt = \"yes\"\n".into(), Some(2), "variant[0].adapt", "invalid type"),
        ("[[variant]]\ntask_order = \"a\"\n".into(), Some(2), "variant[0].task_order", "invalid type"),
        ("[[variant]]\nresponse = \"linear\"\n".into(), Some(2), "variant[0].response", "`deterministic` or `sigmoid`"),
        ("[sweep]\nkey = \"task_order\"\nvalues = [\"a\"]\n".into(), Some(2), "sweep.key", "takes a list"),
        ("[sweep]\nkey = \"phase.shares\"\nvalues = [1]\n".into(), Some(2), "sweep.key", "takes a list"),
        (
            "[sweep]\nkey = \"response\"\nvalues = [\"sigmoidal\"]\n".into(),
            Some(3),
            "sweep.values",
            "did you mean `sigmoid`?",
        ),
    ];
    for (text, line, key, words) in &cases {
        let e = err(text);
        assert_eq!(e.line, *line, "{text:?} → {e}");
        assert_eq!(e.key.as_deref(), Some(*key), "{text:?} → {e}");
        assert!(e.to_string().contains(words), "{text:?} → {e} (want {words:?})");
    }
}

#[test]
fn suggestions_for_the_new_keys_and_task_names() {
    const TASKS: &str = "[[task]]\nname = \"amber\"\n[[task]]\nname = \"teal\"\n";
    for (text, want) in [
        ("[[variant]]\nsteepnes = 3\n".to_string(), "did you mean `steepness`?"),
        ("[[variant]]\nstimulus_gian = 3\n".to_string(), "did you mean `stimulus_gain`?"),
        ("[[variant]]\nchoice = \"cumulativ\"\n".to_string(), "did you mean `cumulative`?"),
        ("[[variant]]\nstimulus = \"deficet\"\n".to_string(), "did you mean `deficit`?"),
        ("[[variant]]\nthresholds = \"eqaul\"\n".to_string(), "did you mean `equal`?"),
        ("[[tsak]]\nname = \"a\"\n".to_string(), "did you mean `task`?"),
        ("[[task]]\nnmae = \"a\"\n".to_string(), "did you mean `name`?"),
        ("[[phase]]\nsteps = 1\nshare = [1, 0]\n".to_string(), "did you mean `shares`?"),
        (format!("{TASKS}[[phase]]\nsteps = 1\nshares = {{ ambre = 1 }}\n"), "did you mean `amber`?"),
        (
            format!(
                "{TASKS}[[phase]]\nsteps = 1\nshares = [1, 0]\n[[variant]]\nchoice = \"cumulative\"\ntask_order = [\"tael\", \"amber\"]\n"
            ),
            "did you mean `teal`?",
        ),
    ] {
        let e = err(&text);
        assert!(e.message.contains(want), "{text:?} → {e}");
    }
}
