//! The bad-input matrix: every way of handing `forage` something wrong that we know of, run
//! through the real command with RUST_BACKTRACE=1. Each must exit with its code, say where
//! the problem is and what was expected, and never panic.

use std::path::Path;
use std::process::Command;

/// (scenario text, line, key, words the message must contain). The file is `case-N.toml`;
/// the message must start with `case-N.toml:LINE:` and name the key when there is one.
const SCENARIOS: &[(&str, usize, &str, &[&str])] = &[
    // TOML syntax.
    ("runs = = 3\n", 1, "", &["invalid TOML"]),
    ("[world\nrobots = 3\n", 1, "", &["invalid TOML"]),
    ("name = \"unterminated\n", 1, "", &["invalid TOML"]),
    ("runs = 1\nruns = 2\n", 2, "", &["invalid TOML", "duplicate key"]),
    // Unknown keys at every level.
    ("runz = 3\n", 1, "runz", &["unknown field `runz`", "expected one of", "runs"]),
    ("[world]\nrobotz = 3\n", 2, "world.robotz", &["unknown field", "robots"]),
    ("[robot]\ncamera_angle = 3\n", 2, "robot.camera_angle", &["unknown field", "camera_half_angle_deg"]),
    ("[energy]\nmove = 1\n", 2, "energy.move", &["unknown field", "move_cost"]),
    ("[[phase]]\nsteps = 10\nred = 0.5\n", 3, "phase[0].red", &["unknown field", "red_fraction"]),
    ("[[variant]]\nhistory = 5\n", 2, "variant[0].history", &["unknown field", "history_length"]),
    ("[[variant]]\n[variant.robot]\nspeed = 1\n", 3, "variant[0].robot.speed", &["unknown field", "speed_m_per_step"]),
    ("[[variant]]\n[variant.world]\nbots = 1\n", 3, "variant[0].world.bots", &["unknown field", "robots"]),
    ("[sweep]\nkey = \"history_length\"\nvalues = [5]\nlabels = \"L\"\n", 4, "sweep.labels", &["unknown field"]),
    ("[sweep]\nkey = \"robot.nope\"\nvalues = [1]\n", 2, "sweep.key", &["unknown field `nope`"]),
    // Wrong types.
    ("runs = \"five\"\n", 1, "runs", &["invalid type", "expected a whole number"]),
    ("[world]\nrobots = 2.5\n", 2, "world.robots", &["invalid type", "expected a whole number"]),
    ("[world]\nregenerate = \"yes\"\n", 2, "world.regenerate", &["invalid type", "boolean"]),
    ("world = 3\n", 1, "world", &["invalid type", "expected a table"]),
    ("[robot]\ndiameter_m = \"big\"\n", 2, "robot.diameter_m", &["invalid type"]),
    (
        "[robot]\nvision_clock = \"sometimes\"\n",
        2,
        "robot.vision_clock",
        &["unknown vision clock `sometimes`", "moving"],
    ),
    (
        "[[variant]]\nthresholds = 3\n",
        2,
        "variant[0].thresholds",
        &["invalid type", "the name of a threshold scheme in quotes", "`even`, `random`, `equal`"],
    ),
    // Counts: negative, zero, too large, overflowing.
    ("[world]\nrobots = -5\n", 2, "world.robots", &["expected a number of robots from 1 to", "found -5"]),
    ("[world]\nrobots = 0\n", 2, "world.robots", &["from 1 to"]),
    ("[world]\nrobots = 99999999999999999999\n", 2, "world.robots", &["too large", "whole number"]),
    ("[world]\npucks = -1\n", 2, "world.pucks", &["from 0 to"]),
    ("runs = 0\n", 1, "runs", &["from 1 to"]),
    ("runs = 2000000\n", 1, "runs", &["from 1 to 1000000"]),
    ("seed = -1\n", 1, "seed", &["from 0 to 9223372036854775807"]),
    ("seed = 99999999999999999999\n", 1, "seed", &["too large"]),
    ("[[phase]]\nsteps = 0\nred_fraction = 0.5\n", 2, "phase[0].steps", &["from 1 to"]),
    ("[[phase]]\nsteps = -10\nred_fraction = 0.5\n", 2, "phase[0].steps", &["from 1 to"]),
    ("[[phase]]\nsteps = 1000000001\nred_fraction = 0.5\n", 2, "phase[0].steps", &["from 1 to 1000000000"]),
    ("[[phase]]\nsteps = 10\n", 1, "phase[0].red_fraction", &["needs `red_fraction`"]),
    // The robot keys a phase may set.
    (
        "[[phase]]\nsteps = 10\nred_fraction = 0.5\nvision_period_steps = 0\n",
        4,
        "phase[0].vision_period_steps",
        &["a period in steps from 1 to"],
    ),
    (
        "[[phase]]\nsteps = 10\nred_fraction = 0.5\nturn_noise_sd_deg = -1\n",
        4,
        "phase[0].turn_noise_sd_deg",
        &["a standard deviation in degrees"],
    ),
    (
        "[[phase]]\nsteps = 10\nred_fraction = 0.5\nheading_noise_sd_deg = \"x\"\n",
        4,
        "phase[0].heading_noise_sd_deg",
        &["invalid type"],
    ),
    (
        "[[phase]]\nsteps = 10\nred_fraction = 0.5\nspeed_noise_sd = 0.1\n",
        4,
        "phase[0].speed_noise_sd",
        &["unknown field", "turn_noise_sd_deg"],
    ),
    ("[[variant]]\nhistory_length = 0\n", 2, "variant[0].history_length", &["from 1 to"]),
    ("[[variant]]\nhistory_length = 1000000\n", 2, "variant[0].history_length", &["from 1 to 100000"]),
    ("[robot]\nvision_period_steps = 0\n", 2, "robot.vision_period_steps", &["from 1 to"]),
    ("[robot]\nswitch_pause_steps = -1\n", 2, "robot.switch_pause_steps", &["from 0 to"]),
    // Angles, ranges, fractions: out of range, NaN, infinite, absurd.
    ("[robot]\ncamera_half_angle_deg = 181.0\n", 2, "robot.camera_half_angle_deg", &["at most 180", "found 181"]),
    ("[robot]\ncamera_half_angle_deg = 0.0\n", 2, "robot.camera_half_angle_deg", &["greater than 0"]),
    ("[robot]\ncamera_half_angle_deg = -30.0\n", 2, "robot.camera_half_angle_deg", &["greater than 0"]),
    ("[robot]\ncamera_range_m = inf\n", 2, "robot.camera_range_m", &["found inf"]),
    ("[robot]\nir_range_m = nan\n", 2, "robot.ir_range_m", &["found NaN"]),
    ("[robot]\nspeed_m_per_step = -inf\n", 2, "robot.speed_m_per_step", &["found -inf"]),
    ("[robot]\nspeed_noise_sd = 2.0\n", 2, "robot.speed_noise_sd", &["at most 1"]),
    ("[robot]\ndiameter_m = 0.0\n", 2, "robot.diameter_m", &["greater than 0"]),
    ("[[phase]]\nsteps = 10\nred_fraction = 1.5\n", 3, "phase[0].red_fraction", &["a fraction", "at most 1"]),
    ("[[phase]]\nsteps = 10\nred_fraction = -0.1\n", 3, "phase[0].red_fraction", &["at least 0"]),
    ("[[phase]]\nsteps = 10\nred_fraction = nan\n", 3, "phase[0].red_fraction", &["found NaN"]),
    ("[world]\narena_area_m2 = 0.0\n", 2, "world.arena_area_m2", &["greater than 0"]),
    ("[world]\narena_area_m2 = 1e300\n", 2, "world.arena_area_m2", &["at most 1000000000000", "found 1e300"]),
    ("[energy]\nmove_cost = -1.0\n", 2, "energy.move_cost", &["at least 0"]),
    // Worlds that cannot exist.
    ("[world]\narena_area_m2 = 20.0\nrobots = 400\n", 3, "world.robots", &["do not fit", "at most"]),
    ("[world]\narena_area_m2 = 0.01\n", 2, "world.arena_area_m2", &["cannot hold a robot"]),
    ("[world]\npuck_wall_margin_m = 50.0\n", 2, "world.puck_wall_margin_m", &["below the arena radius"]),
    ("[[variant]]\nname = \"big\"\n[variant.world]\nrobots = 100000\n", 4, "variant[0].world.robots", &["do not fit"]),
    // Lists and names.
    ("variant = []\n", 1, "variant", &["at least one [[variant]]"]),
    ("phase = []\n", 1, "phase", &["at least one [[phase]]"]),
    ("[[variant]]\nname = \"a\"\n[[variant]]\nname = \"a\"\n", 4, "variant[1].name", &["used twice"]),
    ("name = \"\"\n", 1, "name", &["non-empty name"]),
    ("[[variant]]\npolicy = \"greedy\"\n", 2, "variant[0].policy", &["unknown policy `greedy`", "history1"]),
    ("[[variant]]\nweights = \"heavy\"\n", 2, "variant[0].weights", &["unknown weighting `heavy`", "uniform"]),
    (
        "[[variant]]\npolicy = \"history2\"\nestimate_weights = \"heavy\"\n",
        3,
        "variant[0].estimate_weights",
        &["unknown weighting `heavy`", "`uniform`, `newest`, `oldest`"],
    ),
    ("[[variant]]\nthresholds = \"evn\"\n", 2, "variant[0].thresholds", &["unknown threshold scheme `evn`", "`even`?"]),
    ("[[variant]]\nchoice = \"argmin\"\n", 2, "variant[0].choice", &["unknown choice `argmin`", "`argmax`?"]),
    ("[[variant]]\nresponse = \"sigmoidal\"\n", 2, "variant[0].response", &["unknown response `sigmoidal`"]),
    ("[[variant]]\nstimulus = \"deficiency\"\n", 2, "variant[0].stimulus", &["unknown stimulus `deficiency`"]),
    (
        "[[variant]]\npolicy = \"ratio\"\nratio_switch = \"sometimes\"\n",
        3,
        "variant[0].ratio_switch",
        &["unknown ratio switch `sometimes`", "`proportional` or `always`"],
    ),
    (
        "[[variant]]\npolicy = \"ratio\"\nratio_history = \"joint\"\n",
        3,
        "variant[0].ratio_history",
        &["unknown ratio history `joint`", "`shared` or `separate`"],
    ),
    (
        "[[variant]]\n[variant.robot]\nvision_clock = \"ticks\"\n",
        3,
        "variant[0].robot.vision_clock",
        &["unknown vision clock `ticks`"],
    ),
    (
        "[sweep]\nkey = \"thresholds\"\nvalues = [\"even\", \"evn\"]\n",
        3,
        "sweep.values",
        &["cannot sweep `thresholds` over \"evn\" (value 1): unknown threshold scheme `evn`", "`even`?"],
    ),
    // History lengths for the policies that keep no history.
    (
        "[[variant]]\npolicy = \"stochastic\"\nhistory_length = 10\n",
        3,
        "variant[0].history_length",
        &["`history_length` applies only to policies history1, history2 and ratio", "policy is \"stochastic\""],
    ),
    (
        "[[variant]]\nname = \"H\"\n[[variant]]\nname = \"F\"\npolicy = \"fixed\"\nhistory_length = 20\n",
        6,
        "variant[1].history_length",
        &["`history_length` applies only to", "policy is \"fixed\""],
    ),
    ("[[variant]]\npolicy = \"ratio\"\nthresholds = \"even\"\n", 3, "variant[0].thresholds", &["applies only"]),
    ("[[variant]]\n[[variant.phase]]\nsteps = 0\nred_fraction = 0.5\n", 3, "variant[0].phase[0].steps", &["from 1 to"]),
    ("[sweep]\nkey = \"history_length\"\nvalues = []\n", 3, "sweep.values", &["at least one value"]),
    ("[sweep]\nkey = \"history_length\"\nvalues = [5, 5]\n", 3, "sweep.values", &["twice"]),
    ("[sweep]\nkey = \"history_length\"\nvalues = [5, 0]\n", 3, "sweep.values", &["with `history_length` = 0"]),
    // Sweeps and grids.
    (
        "[robot]\nvision_period_steps = 4\n[sweep]\nkey = \"robot.vision_period_steps\"\nvalues = [2, 3]\n",
        2,
        "robot.vision_period_steps",
        &["[robot] sets `vision_period_steps`", "the [sweep] sweeps `robot.vision_period_steps`", "never run"],
    ),
    (
        "[world]\nrobots = 10\npucks = 30\n[[sweep]]\nkey = \"history_length\"\nvalues = [5]\n[[sweep]]\nkey = \"world.pucks\"\nvalues = [10, 20]\n",
        3,
        "world.pucks",
        &["[world] sets `pucks`", "[[sweep]] `sweep[1]` sweeps `world.pucks`"],
    ),
    (
        "[energy]\nswitch_cost = 2.0\n[sweep]\nkey = \"energy.switch_cost\"\nvalues = [0.0, 1.0]\n",
        2,
        "energy.switch_cost",
        &["[energy] sets `switch_cost`", "remove it here or from the sweep"],
    ),
    (
        "[sweep]\nkey = \"robot.camera_range_m\"\nvalues = [2.0, 4.0]\n[[variant]]\nname = \"H\"\n[variant.robot]\ncamera_range_m = 3.0\n",
        7,
        "variant[0].robot.camera_range_m",
        &["variant \"H\" sets `robot.camera_range_m` itself", "the [sweep] sweeps `robot.camera_range_m`"],
    ),
    (
        "[sweep]\nkey = \"robot.camera_range_m\"\nvalues = [\"2\"]\n",
        3,
        "sweep.values",
        &["over \"2\" (value 0)", "expected a number, found a string"],
    ),
    (
        "[[sweep]]\nkey = \"history_length\"\nvalues = [1]\n[[sweep]]\nkey = \"history_length\"\nvalues = [2]\n",
        5,
        "sweep[1].key",
        &["`history_length` is swept twice", "`sweep[0]`"],
    ),
    (
        "[[sweep]]\nkey = \"estimate_weights\"\nvalues = [\"newest\"]\n[[variant]]\npolicy = \"ratio\"\n",
        2,
        "sweep[0].key",
        &["no variant has `estimate_weights`", "policy history2"],
    ),
    (
        "[sweep]\nkey = \"world.pukcs\"\nvalues = [1]\n",
        2,
        "sweep.key",
        &["unknown field `pukcs`", "did you mean `pucks`?"],
    ),
    // Misspelt keys and names, with the nearest valid one.
    ("[world]\npukcs = 3\n", 2, "world.pukcs", &["unknown field `pukcs`", "did you mean `pucks`?"]),
    ("[[variant]]\npolicy = \"histroy1\"\n", 2, "variant[0].policy", &["did you mean `history1`?"]),
    // The first run.
    ("first_run = -1\n", 1, "first_run", &["expected a run index from 0 to 9223372036854775807", "found -1"]),
    ("first_run = 9223372036854775807\nruns = 2\n", 1, "first_run", &["beyond the largest run index"]), // Tasks and their shares (three tasks `a`, `b`, `c` where listed).
    (
        "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n[[phase]]\nsteps = 5\nshares = [0.5, 0.3, 0.3]\n",
        9,
        "phase[0].shares",
        &["the shares sum to 1.1", "expected them to sum to 1"],
    ),
    (
        "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n[[phase]]\nsteps = 5\nshares = [0.7, 0.2, 0.2]\n",
        9,
        "phase[0].shares",
        &["the shares sum to 1.1;"],
    ),
    ("[[phase]]\nsteps = 5\nshares = [1.0]\n", 3, "phase[0].shares", &["1 share is too few for the 2 tasks"]),
    ("[world]\narena_area_m2 = 0.25\nrobots = 2\n", 3, "world.robots", &["2 robots", "do not fit", "at most 1 fits"]),
    (
        "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n[[phase]]\nsteps = 5\nshares = { a = 0.5, d = 0.5 }\n",
        9,
        "phase[0].shares.d",
        &["a share for an unknown task `d`", "`a`, `b`, `c`"],
    ),
    (
        "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n[[phase]]\nsteps = 5\nshares = [0.4, 0.3, 0.2, 0.1]\n",
        9,
        "phase[0].shares",
        &["4 shares are too many for the 3 tasks"],
    ),
    (
        "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n[[phase]]\nsteps = 5\nred_fraction = 0.5\n",
        9,
        "phase[0].red_fraction",
        &["`red_fraction` is for the two default tasks", "give `shares`"],
    ),
    ("[[task]]\nname = \"a\"\n[[task]]\nname = \"a\"\n", 4, "task[1].name", &["the task name \"a\" is used twice"]),
    (
        "[[task]]\nname = \"a b\"\n[[task]]\nname = \"c\"\n",
        2,
        "task[0].name",
        &["expected a task name", "found \"a b\""],
    ),
    (
        "[[task]]\nname = \"t1\"\n[[task]]\nname = \"t2\"\n[[task]]\nname = \"t3\"\n[[task]]\nname = \"t4\"\n\
         [[task]]\nname = \"t5\"\n[[task]]\nname = \"t6\"\n[[task]]\nname = \"t7\"\n[[task]]\nname = \"t8\"\n\
         [[task]]\nname = \"t9\"\n",
        17,
        "task[8]",
        &["at most 8 tasks"],
    ),
    (
        "[[task]]\nname = \"a\"\ncolour = \"red\"\n[[task]]\nname = \"b\"\n",
        3,
        "task[0].colour",
        &["\"#rrggbb\"", "found \"red\""],
    ),
    // Response rules.
    (
        "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n[[phase]]\nsteps = 5\nshares = [0.5, 0.3, 0.2]\n[[variant]]\nthresholds = \"even\"\n",
        11,
        "variant[0].thresholds",
        &["defined for two tasks", "`random` or `equal`", "`choice = \"cumulative\"`"],
    ),
    (
        "[[variant]]\nchoice = \"cumulative\"\nresponse = \"sigmoid\"\n",
        3,
        "variant[0].response",
        &["`response = \"sigmoid\"` needs `choice = \"argmax\"`"],
    ),
    ("[[variant]]\nadapt = true\nlearn = -0.1\n", 3, "variant[0].learn", &["at least 0", "found -0.1"]),
    (
        "[[variant]]\npolicy = \"ratio\"\nstimulus = \"deficit\"\n",
        3,
        "variant[0].stimulus",
        &["`stimulus` applies only to policies history1 and history2", "\"ratio\""],
    ),
    (
        "[[variant]]\nstimulus = \"deficit\"\nstimulus_max = 0\n",
        3,
        "variant[0].stimulus_max",
        &["greater than 0", "found 0"],
    ),
    (
        "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n[[phase]]\nsteps = 5\nshares = [0.5, 0.3, 0.2]\n[[variant]]\nchoice = \"cumulative\"\ntask_order = [\"a\", \"b\", \"b\"]\n",
        12,
        "variant[0].task_order",
        &["`b` is listed twice", "each of the scenario's tasks (`a`, `b`, `c`) once"],
    ),
    (
        "[[variant]]\ntask_order = [\"green\", \"red\"]\n",
        2,
        "variant[0].task_order",
        &["`task_order` applies only with `choice = \"cumulative\"`"],
    ),
    ("[[variant]]\nsteepnes = 3\n", 2, "variant[0].steepnes", &["unknown field", "did you mean `steepness`?"]),
    // Events: beyond the schedule, more robots than are active or fit, unknown tasks, nothing to
    // restore, two of a kind at one step, tables that say too little or too much.
    (
        "[[event]]\nstep = 10000\nremove = 1\n",
        2,
        "event[0].step",
        &["expected a step inside the run's schedule from 1 to 2999", "found 10000"],
    ),
    (
        "[[phase]]\nsteps = 50\nred_fraction = 0.3\n[[variant]]\n[[variant.event]]\nstep = 50\nadd = 1\n",
        6,
        "variant[0].event[0].step",
        &["from 1 to 49", "found 50"],
    ),
    (
        "[[event]]\nstep = 10\nremove = 50\n",
        3,
        "event[0].remove",
        &["remove 50 robots at step 10", "only 20 are active", "at most 20"],
    ),
    (
        "[[event]]\nstep = 10\nremove = 15\n[[event]]\nstep = 20\nfail = 6\n",
        6,
        "event[1].fail",
        &["fail 6 robots at step 20", "only 5 are active"],
    ),
    (
        "[[event]]\nstep = 10\nfail = 1\nselect = \"task:blue\"\n",
        4,
        "event[0].select",
        &["unknown task `blue`", "`red`, `green`"],
    ),
    (
        "[[event]]\nstep = 10\nremove = 1\nselect = \"best\"\n",
        4,
        "event[0].select",
        &["unknown selection `best`", "\"random\", \"task:NAME\" or \"specialists:NAME\""],
    ),
    ("[[event]]\nstep = 10\nrestore = true\n", 3, "event[0].restore", &["no robot removed before it"]),
    ("[[event]]\nstep = 10\nrestore = false\n", 3, "event[0].restore", &["expected `restore = true`"]),
    (
        "[[event]]\nstep = 10\nadd = 100000\n",
        3,
        "event[0].add",
        &["100020 robots would be in the arena", "fit at random free places"],
    ),
    ("[[event]]\nstep = 10\nadd = 0\n", 3, "event[0].add", &["a number of robots from 1 to"]),
    (
        "[[event]]\nstep = 10\nadd = 1\n[[event]]\nstep = 10\nadd = 2\n",
        6,
        "event[1].add",
        &["two `add` events at step 10", "event[0]"],
    ),
    ("[[event]]\nstep = 10\n", 2, "event[0].step", &["gives one of `remove`, `fail`, `add`"]),
    ("[[event]]\nstep = 10\nremove = 1\nfail = 1\n", 4, "event[0].fail", &["gives both `remove` and `fail`"]),
    ("[[event]]\nremove = 1\n", 1, "event[0].step", &["every [[event]] needs `step`"]),
    (
        "[[event]]\nstep = 10\nadd = 1\nselect = \"random\"\n",
        4,
        "event[0].select",
        &["`select` is for `remove` and `fail`"],
    ),
    ("[[event]]\nstep = 10\nkill = 1\n", 3, "event[0].kill", &["unknown field `kill`"]),
    ("[[event]]\nstep = 2.5\nadd = 1\n", 2, "event[0].step", &["invalid type", "whole number"]),
];

/// (arguments, exit code, words stderr must contain). Run in a folder holding `ok.toml` (a
/// valid scenario), `afile` (a regular file), `adir.toml/` (a folder), `blocked/units` (a
/// file where the unit store goes), `latin1.toml` (not UTF-8), `huge-output.toml` and `huge-memory.toml`.
const ARGS: &[(&[&str], i32, &[&str])] = &[
    (&["run", "missing.toml"], 2, &["cannot read scenario file missing.toml", "No such file"]),
    (&["run", "adir.toml"], 2, &["adir.toml is a directory", "expected a scenario .toml file"]),
    (&["run", "latin1.toml"], 2, &["latin1.toml:1:12:", "not UTF-8", "byte 0xe9 at offset 11"]),
    (&["run", "no-such-builtin"], 2, &["no built-in scenario is named `no-such-builtin`", "fig3"]),
    (&["run", "ok"], 2, &["no built-in scenario is named `ok`", "did you mean the file `ok.toml`?"]),
    (&["run", "fig33"], 2, &["no built-in scenario is named `fig33`", "did you mean `fig3` or `fig13`?"]),
    (&["run", "ok.toml", "--out", "afile/sub"], 2, &["cannot create output folder afile/sub"]),
    (&["run", "ok.toml", "--out", "afile"], 2, &["cannot create output folder afile"]),
    (&["run", "ok.toml", "--out", "blocked"], 2, &["cannot create the unit store blocked/units"]),
    (&["run", "ok.toml", "--threads", "0"], 2, &["--threads", "whole number from 1 to 1024, found `0`"]),
    (&["run", "ok.toml", "--threads", "100000"], 2, &["whole number from 1 to 1024, found `100000`"]),
    (&["run", "ok.toml", "--threads", "99999999999999999999999"], 2, &["--threads", "whole number from 1 to 1024"]),
    (&["run", "ok.toml", "--threads", "two"], 2, &["invalid value 'two'"]),
    (&["run", "ok.toml", "--format", "xml"], 2, &["unknown format `xml`", "expected csv, parquet or csv,parquet"]),
    (&["run", "ok.toml", "--runs", "0"], 2, &["--runs", "whole number from 1 to 1000000, found `0`"]),
    (
        &["run", "ok.toml", "--seed", "9223372036854775808"],
        2,
        &["--seed", "whole number from 0 to 9223372036854775807, found `9223372036854775808`"],
    ),
    (
        &["run", "ok.toml", "--seed", "99999999999999999999"],
        2,
        &["--seed", "whole number from 0 to 9223372036854775807"],
    ),
    (&["run", "ok.toml", "--seed=-1"], 2, &["--seed", "invalid value '-1'"]),
    (&["run", "ok.toml", "--record", "Nope:3"], 2, &["no variant is named `Nope`"]),
    (&["run", "ok.toml", "--record", "History1:99"], 2, &["run 99 is out of range"]),
    (
        &["run", "ok.toml", "--record", "--record-every", "0"],
        2,
        &["--record-every", "whole number from 1 up, found `0`"],
    ),
    (&["run", "ok.toml", "--max-output-gb", "0"], 2, &["--max-output-gb", "above 0"]),
    (&["run", "ok.toml", "--max-memory-gb", "nan"], 2, &["--max-memory-gb", "above 0"]),
    (&["run", "ok.toml", "--bogus"], 2, &["unexpected argument '--bogus'"]),
    (&["run", "huge-output.toml"], 2, &["refusing to start", "timeseries.csv", "--max-output-gb", "--force"]),
    (
        &["run", "huge-memory.toml", "--max-output-gb", "1000"],
        2,
        &["refusing to start", "of memory", "--max-memory-gb", "--force"],
    ),
    (&["show", "missing.toml"], 2, &["cannot read scenario file missing.toml"]),
    (&["plot", "nowhere"], 2, &["no finished job"]),
    (&["view", "nowhere"], 2, &["no recording.json"]),
    (&["view", "nowhere", "--gif", "x.gif", "--size", "10x10"], 2, &["--size", "from 400x240 to 4096x4096", "`10x10`"]),
    (&["view", "nowhere", "--gif", "x.gif", "--size", "800by480"], 2, &["--size", "WIDTHxHEIGHT", "`800by480`"]),
    (&["reproduce", "fig99"], 2, &["no experiment is named `fig99`"]),
    (&["completions", "tcsh"], 2, &["invalid value 'tcsh'", "bash, zsh, fish"]),
    (&["completions"], 2, &["<SHELL>"]),
    (&["man", "extra"], 2, &["unexpected argument 'extra'"]),
];

const OK: &str = "runs = 1\n[[phase]]\nsteps = 5\nred_fraction = 0.5\n";

fn forage(dir: &Path, args: &[&str]) -> (i32, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("forage runs");
    let code = output.status.code().expect("forage was not killed by a signal");
    (code, String::from_utf8_lossy(&output.stderr).into_owned())
}

fn assert_clean_failure(what: &str, code: i32, want_code: i32, stderr: &str, words: &[&str]) {
    assert_eq!(code, want_code, "{what}: exit code; stderr: {stderr}");
    for word in words {
        assert!(stderr.contains(word), "{what}: stderr lacks {word:?}: {stderr}");
    }
    for bad in ["panicked", "stack backtrace", "RUST_BACKTRACE"] {
        assert!(!stderr.contains(bad), "{what}: stderr holds {bad:?}: {stderr}");
    }
}

#[test]
fn every_bad_scenario_is_refused_with_its_place() {
    let tmp = tempfile::tempdir().unwrap();
    for (n, &(text, line, key, words)) in SCENARIOS.iter().enumerate() {
        let file = format!("case-{n}.toml");
        std::fs::write(tmp.path().join(&file), text).unwrap();
        let (code, stderr) = forage(tmp.path(), &["run", &file, "--quiet", "--out", "out"]);
        let what = format!("{file} {text:?}");
        assert_clean_failure(&what, code, 2, &stderr, words);
        // A variant is an arm of the experiment: a name from a fixed list is called by its key.
        assert!(!stderr.contains("unknown variant"), "{what}: serde's word: {stderr}");
        assert!(stderr.starts_with(&format!("error: {file}:{line}:")), "{what}: wrong place: {stderr}");
        if !key.is_empty() {
            assert!(stderr.contains(&format!("`{key}`: ")), "{what}: key `{key}` not named: {stderr}");
        }
        assert!(!tmp.path().join("out").join("summary.json").exists(), "{what}: nothing may be written");
    }
}

#[test]
fn every_bad_command_line_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("ok.toml"), OK).unwrap();
    std::fs::write(dir.join("afile"), "a regular file").unwrap();
    std::fs::create_dir(dir.join("adir.toml")).unwrap();
    std::fs::create_dir(dir.join("blocked")).unwrap();
    std::fs::write(dir.join("blocked/units"), "a file where the unit store would go").unwrap();
    std::fs::write(dir.join("latin1.toml"), b"name = \"caf\xe9\"\n").unwrap();
    std::fs::write(dir.join("huge-output.toml"), "runs = 1000\n[[phase]]\nsteps = 1000000\nred_fraction = 0.5\n")
        .unwrap();
    std::fs::write(
        dir.join("huge-memory.toml"),
        "runs = 1\n[world]\narena_area_m2 = 1e12\nrobots = 100000000\n[[phase]]\nsteps = 1\nred_fraction = 0.5\n",
    )
    .unwrap();
    for &(args, want_code, words) in ARGS {
        let (code, stderr) = forage(dir, args);
        assert_clean_failure(&format!("{args:?}"), code, want_code, &stderr, words);
    }
    assert!(!dir.join("forage-out").exists(), "a refused job writes nothing");
}

#[test]
fn the_matrix_has_at_least_forty_distinct_inputs() {
    let mut texts: Vec<&str> = SCENARIOS.iter().map(|c| c.0).collect();
    texts.sort();
    texts.dedup();
    let mut args: Vec<&[&str]> = ARGS.iter().map(|c| c.0).collect();
    args.sort();
    args.dedup();
    assert_eq!(texts.len(), SCENARIOS.len(), "a scenario case is listed twice");
    assert_eq!(args.len(), ARGS.len(), "an argument case is listed twice");
    assert!(texts.len() + args.len() >= 40);
}

#[test]
fn forage_lab_refuses_every_bad_scenario_with_the_message_of_forage_run() {
    let tmp = tempfile::tempdir().unwrap();
    for (n, &(text, _, _, words)) in SCENARIOS.iter().enumerate() {
        let file = format!("case-{n}.toml");
        std::fs::write(tmp.path().join(&file), text).unwrap();
        let (_, run_stderr) = forage(tmp.path(), &["run", &file, "--quiet", "--out", "out"]);
        let (code, stderr) = forage(tmp.path(), &["lab", &file, "--out", "lab.html"]);
        let what = format!("forage lab {file} {text:?}");
        assert_clean_failure(&what, code, 2, &stderr, words);
        assert_eq!(stderr, run_stderr, "{what}");
        assert!(!tmp.path().join("lab.html").exists(), "{what}: nothing may be written");
    }
}
