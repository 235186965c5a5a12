//! Validation: a file's values checked against their ranges and against each other (robots that
//! fit, keys that apply to the variant's policy, shares that match the tasks, a response rule
//! whose parts fit together, unique names) and resolved, with the defaults for what the file
//! leaves out, into a [`Scenario`].

use super::defaults::{
    DEFAULT_FORGET, DEFAULT_HISTORY_LENGTH, DEFAULT_LEARN, DEFAULT_POLICY, DEFAULT_STEEPNESS, DEFAULT_STIMULUS_GAIN,
    DEFAULT_STIMULUS_MAX, MAX_ARENA_AREA_M2, MAX_HISTORY_LENGTH, MAX_PHASE_STEPS, MAX_PUCKS, MAX_ROBOTS, MAX_RUNS,
    MAX_STEEPNESS, MAX_STIMULUS_GAIN, MAX_STIMULUS_MAX, MAX_TOTAL_STEPS, PALETTE, default_energy, default_phases,
    default_robot, default_tasks, default_variants, default_world,
};
use super::file::{
    EnergyFile, PhaseFile, ResponseName, RobotFile, ScenarioFile, SharesFile, StimulusName, TaskFile, VariantFile,
    WorldFile, policies_with,
};
use super::locate::{Path, Problem, Seg, problem, with};
use super::suggest::did_you_mean;
use super::sweep::{expand, resolve_sweeps};
use crate::model::scenario::{
    Adapt, Choice, EnergyParams, IDENTITY_ORDER, MAX_TASKS, Phase, PolicySpec, Response, Rgb, RobotParams, Rule,
    Scenario, Stimulus, Task, ThresholdScheme, Variant, WorldParams,
};
use crate::world::placement;

pub(super) fn resolve(file: &ScenarioFile, origin: &str) -> Result<Scenario, Problem> {
    let name = match &file.name {
        Some(name) if name.trim().is_empty() => {
            return Err(problem(vec![Seg::Key("name")], "expected a non-empty name"));
        }
        Some(name) => name.clone(),
        None => default_name(origin),
    };
    let runs = int_in(file.runs, 20, 1, MAX_RUNS, vec![Seg::Key("runs")], "a whole number of runs")? as u64;
    let first_run = int_in(file.first_run, 0, 0, i64::MAX, vec![Seg::Key("first_run")], "a run index")?;
    if first_run.checked_add(runs as i64).is_none() {
        return Err(problem(
            vec![Seg::Key("first_run")],
            format!(
                "`first_run` + `runs` is {}, beyond the largest run index {}; expected a smaller first run",
                i128::from(first_run) + i128::from(runs),
                i64::MAX
            ),
        ));
    }
    let first_run = first_run as u64;
    let seed = int_in(file.seed, 1, 0, i64::MAX, vec![Seg::Key("seed")], "a seed")? as u64;

    let mut world = default_world();
    let mut robot = default_robot();
    let mut energy = default_energy();
    apply_world(&mut world, file.world.as_ref(), &[Seg::Key("world")])?;
    apply_robot(&mut robot, file.robot.as_ref(), &[Seg::Key("robot")])?;
    apply_energy(&mut energy, file.energy.as_ref(), &[Seg::Key("energy")])?;
    check_fit(&world, &robot, &[], file.world.as_ref(), None)?;

    let tasks = resolve_tasks(file.tasks.as_deref())?;
    let phase_files: Vec<PhaseFile> = match &file.phases {
        None if !red_green(&tasks) => {
            return Err(problem(
                vec![Seg::Key("task")],
                format!(
                    "a scenario that lists its tasks needs its own [[phase]] tables, each with `shares` for {}: \
                     the default schedule is the paper's, for red and green",
                    task_list(&tasks)
                ),
            ));
        }
        None => default_phases().iter().map(|p| PhaseFile::of(p, true)).collect(),
        Some(phases) => phases.clone(),
    };
    let phases = resolve_phases(&phase_files, &[Seg::Key("phase")], &tasks)?;
    let axes = resolve_sweeps(file.sweeps.as_ref(), &tasks)?;

    let variant_files = match &file.variants {
        None => default_variants(),
        Some(v) if v.is_empty() => return Err(problem(vec![Seg::Key("variant")], "expected at least one [[variant]]")),
        Some(v) => v.clone(),
    };
    let context = VariantContext {
        tasks: &tasks,
        world: &world,
        robot: &robot,
        energy: &energy,
        phases: &phases,
        world_file: file.world.as_ref(),
    };
    let bases: Vec<Variant> = variant_files
        .iter()
        .enumerate()
        .map(|(idx, vf)| resolve_variant(vf, idx, &context))
        .collect::<Result<_, _>>()?;
    if let Some(unused) = axes.iter().find(|a| !bases.iter().any(|b| a.applies_to(&b.policy))) {
        return Err(unused.applies_to_none());
    }
    let mut variants: Vec<Variant> = Vec::with_capacity(variant_files.len());
    for (idx, (vf, base)) in variant_files.iter().zip(bases).enumerate() {
        let expanded = expand(&axes, vf, idx, base, &phase_files, |swept| resolve_variant(swept, idx, &context))?;
        for variant in expanded {
            if variants.iter().any(|v| v.name == variant.name) {
                return Err(problem(
                    vec![Seg::Key("variant"), Seg::Index(idx), Seg::Key("name")],
                    format!("the variant name \"{}\" is used twice; names must be unique", variant.name),
                ));
            }
            variants.push(variant);
        }
    }
    Ok(Scenario {
        name,
        description: file.description.clone().unwrap_or_default(),
        runs,
        first_run,
        seed,
        tasks,
        world,
        robot,
        energy,
        phases,
        sweeps: axes.into_iter().map(|a| a.sweep).collect(),
        variants,
    })
}

/// The scenario-level values a variant starts from.
struct VariantContext<'a> {
    tasks: &'a [Task],
    world: &'a WorldParams,
    robot: &'a RobotParams,
    energy: &'a EnergyParams,
    phases: &'a [Phase],
    world_file: Option<&'a WorldFile>,
}

/// The `[[task]]` tables, or the paper's red and green when the file has none.
fn resolve_tasks(files: Option<&[TaskFile]>) -> Result<Vec<Task>, Problem> {
    let Some(files) = files else { return Ok(default_tasks()) };
    if files.len() < 2 {
        return Err(problem(
            vec![Seg::Key("task")],
            format!(
                "expected at least 2 [[task]] tables, found {}; a scenario without any has the tasks red and green",
                files.len()
            ),
        ));
    }
    if files.len() > MAX_TASKS {
        return Err(problem(
            vec![Seg::Key("task"), Seg::Index(MAX_TASKS)],
            format!("a scenario has at most {MAX_TASKS} tasks, and this [[task]] is number {}", MAX_TASKS + 1),
        ));
    }
    let mut tasks: Vec<Task> = Vec::with_capacity(files.len());
    for (idx, file) in files.iter().enumerate() {
        let base = vec![Seg::Key("task"), Seg::Index(idx)];
        let Some(name) = &file.name else {
            return Err(problem(base, "every [[task]] needs `name`, of letters, digits, `_` and `-`"));
        };
        // Task names become column names and labels, so they are kept to characters that need
        // no quoting anywhere.
        let plain = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if name.is_empty() || !name.chars().all(plain) {
            return Err(problem(
                with(&base, "name"),
                format!("expected a task name of ASCII letters, digits, `_` and `-`, found \"{name}\""),
            ));
        }
        if tasks.iter().any(|t| &t.name == name) {
            return Err(problem(
                with(&base, "name"),
                format!("the task name \"{name}\" is used twice; names must be unique"),
            ));
        }
        let colour = match &file.colour {
            None => PALETTE[idx],
            Some(text) => Rgb::parse(text).ok_or_else(|| {
                problem(
                    with(&base, "colour"),
                    format!("expected a colour as \"#rrggbb\" in hexadecimal (e.g. \"#0072b2\"), found \"{text}\""),
                )
            })?,
        };
        tasks.push(Task { name: name.clone(), colour });
    }
    Ok(tasks)
}

/// Whether the tasks are the paper's two by name, for which `red_fraction` says the shares.
pub(super) fn red_green(tasks: &[Task]) -> bool {
    matches!(tasks, [red, green] if red.name == "red" && green.name == "green")
}

/// The tasks' names as messages list them: `a`, `b`, `c`.
pub(super) fn task_list(tasks: &[Task]) -> String {
    let quoted: Vec<String> = tasks.iter().map(|t| format!("`{}`", t.name)).collect();
    quoted.join(", ")
}

fn resolve_phases(files: &[PhaseFile], prefix: &[Seg], tasks: &[Task]) -> Result<Vec<Phase>, Problem> {
    if files.is_empty() {
        return Err(problem(prefix.to_vec(), "expected at least one [[phase]]"));
    }
    let phases: Vec<Phase> =
        files.iter().enumerate().map(|(i, p)| resolve_phase(p, prefix, i, tasks)).collect::<Result<_, _>>()?;
    let total_steps: u64 = phases.iter().map(|p| p.steps).sum();
    if total_steps > MAX_TOTAL_STEPS {
        return Err(problem(
            prefix.to_vec(),
            format!("the phases add up to {total_steps} steps; at most {MAX_TOTAL_STEPS} are allowed"),
        ));
    }
    Ok(phases)
}

fn default_name(origin: &str) -> String {
    let base = origin.rsplit(['/', '\\']).next().unwrap_or(origin);
    let stem = base.strip_suffix(".toml").unwrap_or(base);
    if stem.is_empty() { "scenario".into() } else { stem.into() }
}

fn int_in(value: Option<i64>, default: i64, min: i64, max: i64, path: Path, what: &str) -> Result<i64, Problem> {
    let Some(v) = value else { return Ok(default) };
    if v < min || v > max {
        return Err(problem(path, format!("expected {what} from {min} to {max}, found {v}")));
    }
    Ok(v)
}

/// A finite float in [min, max] (`min_open` makes the lower bound exclusive).
fn float_in(
    value: Option<f64>,
    default: f64,
    min: f64,
    min_open: bool,
    max: f64,
    path: Path,
    what: &str,
) -> Result<f64, Problem> {
    let Some(v) = value else { return Ok(default) };
    let low_ok = if min_open { v > min } else { v >= min };
    if !v.is_finite() || !low_ok || v > max {
        let low = if min_open { format!("greater than {min}") } else { format!("at least {min}") };
        return Err(problem(path, format!("expected {what} {low} and at most {max}, found {}", number_text(v))));
    }
    Ok(v)
}

fn apply_world(world: &mut WorldParams, file: Option<&WorldFile>, prefix: &[Seg]) -> Result<(), Problem> {
    let Some(f) = file else { return Ok(()) };
    let p = |key| with(prefix, key);
    world.arena_area_m2 = float_in(
        f.arena_area_m2,
        world.arena_area_m2,
        0.0,
        true,
        MAX_ARENA_AREA_M2,
        p("arena_area_m2"),
        "an area in m²",
    )?;
    world.robots = int_in(f.robots, world.robots as i64, 1, MAX_ROBOTS, p("robots"), "a number of robots")? as usize;
    world.pucks = int_in(f.pucks, world.pucks as i64, 0, MAX_PUCKS, p("pucks"), "a number of pucks")? as usize;
    world.regenerate = f.regenerate.unwrap_or(world.regenerate);
    world.pucks_are_obstacles = f.pucks_are_obstacles.unwrap_or(world.pucks_are_obstacles);
    world.puck_wall_margin_m = float_in(
        f.puck_wall_margin_m,
        world.puck_wall_margin_m,
        0.0,
        false,
        1e6,
        p("puck_wall_margin_m"),
        "a margin in m",
    )?;
    world.puck_radius_m =
        float_in(f.puck_radius_m, world.puck_radius_m, 0.0, false, 10.0, p("puck_radius_m"), "a radius in m")?;
    Ok(())
}

fn apply_robot(robot: &mut RobotParams, file: Option<&RobotFile>, prefix: &[Seg]) -> Result<(), Problem> {
    let Some(f) = file else { return Ok(()) };
    let p = |key| with(prefix, key);
    robot.diameter_m = float_in(f.diameter_m, robot.diameter_m, 0.0, true, 100.0, p("diameter_m"), "a diameter in m")?;
    robot.speed_m_per_step = float_in(
        f.speed_m_per_step,
        robot.speed_m_per_step,
        0.0,
        true,
        100.0,
        p("speed_m_per_step"),
        "a speed in m per step",
    )?;
    robot.ir_range_m = float_in(f.ir_range_m, robot.ir_range_m, 0.0, false, 100.0, p("ir_range_m"), "a range in m")?;
    robot.ir_noise_sd_m = float_in(
        f.ir_noise_sd_m,
        robot.ir_noise_sd_m,
        0.0,
        false,
        100.0,
        p("ir_noise_sd_m"),
        "a standard deviation in m",
    )?;
    robot.grip_distance_m =
        float_in(f.grip_distance_m, robot.grip_distance_m, 0.0, true, 100.0, p("grip_distance_m"), "a distance in m")?;
    robot.camera_half_angle_deg = float_in(
        f.camera_half_angle_deg,
        robot.camera_half_angle_deg,
        0.0,
        true,
        180.0,
        p("camera_half_angle_deg"),
        "a half-angle in degrees",
    )?;
    robot.camera_range_m =
        float_in(f.camera_range_m, robot.camera_range_m, 0.0, true, 1000.0, p("camera_range_m"), "a range in m")?;
    robot.vision_period_steps = int_in(
        f.vision_period_steps,
        robot.vision_period_steps.into(),
        1,
        1_000_000,
        p("vision_period_steps"),
        "a period in steps",
    )? as u32;
    robot.vision_clock = f.vision_clock.unwrap_or(robot.vision_clock);
    robot.switch_pause_steps = int_in(
        f.switch_pause_steps,
        robot.switch_pause_steps.into(),
        0,
        1_000_000_000,
        p("switch_pause_steps"),
        "a pause in steps",
    )? as u32;
    robot.avoid_turn_deg = float_in(
        f.avoid_turn_deg,
        robot.avoid_turn_deg,
        0.0,
        false,
        360.0,
        p("avoid_turn_deg"),
        "an angle in degrees",
    )?;
    robot.turn_noise_sd_deg = float_in(
        f.turn_noise_sd_deg,
        robot.turn_noise_sd_deg,
        0.0,
        false,
        360.0,
        p("turn_noise_sd_deg"),
        "a standard deviation in degrees",
    )?;
    robot.speed_noise_sd = float_in(
        f.speed_noise_sd,
        robot.speed_noise_sd,
        0.0,
        false,
        1.0,
        p("speed_noise_sd"),
        "a relative standard deviation",
    )?;
    robot.heading_noise_sd_deg = float_in(
        f.heading_noise_sd_deg,
        robot.heading_noise_sd_deg,
        0.0,
        false,
        360.0,
        p("heading_noise_sd_deg"),
        "a standard deviation in degrees",
    )?;
    Ok(())
}

fn apply_energy(energy: &mut EnergyParams, file: Option<&EnergyFile>, prefix: &[Seg]) -> Result<(), Problem> {
    let Some(f) = file else { return Ok(()) };
    let p = |key| with(prefix, key);
    energy.move_cost = float_in(f.move_cost, energy.move_cost, 0.0, false, 1e9, p("move_cost"), "a cost")?;
    energy.grip_cost = float_in(f.grip_cost, energy.grip_cost, 0.0, false, 1e9, p("grip_cost"), "a cost")?;
    energy.switch_cost = float_in(f.switch_cost, energy.switch_cost, 0.0, false, 1e9, p("switch_cost"), "a cost")?;
    Ok(())
}

/// The robots must fit in the arena and the puck zone must exist. The problem is placed at the
/// key the file wrote that most likely caused it.
fn check_fit(
    world: &WorldParams,
    robot: &RobotParams,
    prefix: &[Seg],
    world_file: Option<&WorldFile>,
    scenario_world_file: Option<&WorldFile>,
) -> Result<(), Problem> {
    let wrote = |f: Option<&WorldFile>, get: fn(&WorldFile) -> bool| f.is_some_and(get);
    let place = |key: &'static str, get: fn(&WorldFile) -> bool| -> Path {
        if wrote(world_file, get) {
            with(&[prefix, &[Seg::Key("world")]].concat(), key)
        } else if wrote(scenario_world_file, get) {
            vec![Seg::Key("world"), Seg::Key(key)]
        } else {
            with(&[prefix, &[Seg::Key("world")]].concat(), key)
        }
    };
    let radius = world.arena_radius_m();
    let r = robot.radius_m();
    let centre_limit = radius - r;
    if centre_limit <= 0.0 {
        return Err(problem(
            place("arena_area_m2", |f| f.arena_area_m2.is_some()),
            format!(
                "an arena of {} m² (radius {radius:.3} m) cannot hold a robot of diameter {} m",
                world.arena_area_m2, robot.diameter_m
            ),
        ));
    }
    // A crowd covering well under the lattice's density always fits; only count near the limit.
    let loose = (world.robots as f64) * (2.0 * r) * (2.0 * r) <= 0.5 * centre_limit * centre_limit;
    if !loose {
        let capacity = placement::robot_capacity(centre_limit, r);
        if world.robots > capacity {
            return Err(problem(
                place("robots", |f| f.robots.is_some()),
                format!(
                    "{} robots of diameter {} m do not fit in an arena of {} m²; at most {capacity} fit",
                    world.robots, robot.diameter_m, world.arena_area_m2
                ),
            ));
        }
    }
    if world.puck_wall_margin_m >= radius {
        return Err(problem(
            place("puck_wall_margin_m", |f| f.puck_wall_margin_m.is_some()),
            format!("expected a margin below the arena radius ({radius:.3} m), found {}", world.puck_wall_margin_m),
        ));
    }
    Ok(())
}

fn resolve_phase(file: &PhaseFile, prefix: &[Seg], idx: usize, tasks: &[Task]) -> Result<Phase, Problem> {
    let mut base = prefix.to_vec();
    base.push(Seg::Index(idx));
    let Some(steps) = file.steps else {
        return Err(problem(with(&base, "steps"), "every [[phase]] needs `steps`, a whole number of steps"));
    };
    let steps = int_in(Some(steps), 0, 1, MAX_PHASE_STEPS, with(&base, "steps"), "a number of steps")? as u64;
    let shares = match (file.red_fraction, &file.shares) {
        (Some(_), Some(_)) => {
            return Err(problem(
                with(&base, "shares"),
                "this [[phase]] gives both `red_fraction` and `shares`; give one of them",
            ));
        }
        (Some(_), None) if !red_green(tasks) => {
            return Err(problem(
                with(&base, "red_fraction"),
                format!(
                    "`red_fraction` is for the two default tasks, red and green, and this scenario's tasks are {}; \
                     give `shares`, one per task",
                    task_list(tasks)
                ),
            ));
        }
        (Some(red), None) => {
            let red = float_in(Some(red), 0.0, 0.0, false, 1.0, with(&base, "red_fraction"), "a fraction")?;
            vec![red, 1.0 - red]
        }
        // The two-task message is the one files written before tasks could be listed knew.
        (None, None) if red_green(tasks) => {
            return Err(problem(
                with(&base, "red_fraction"),
                "every [[phase]] needs `red_fraction`, a number from 0 to 1 (or `shares`, one per task)",
            ));
        }
        (None, None) => {
            return Err(problem(
                with(&base, "shares"),
                format!("every [[phase]] needs `shares`, one per task ({}), summing to 1", task_list(tasks)),
            ));
        }
        (None, Some(shares)) => resolve_shares(shares, &with(&base, "shares"), tasks)?,
    };
    Ok(Phase { steps, shares })
}

/// A phase's `shares` (at `path`), one per task in task order: each in [0, 1], summing to 1.
fn resolve_shares(file: &SharesFile, path: &[Seg], tasks: &[Task]) -> Result<Vec<f64>, Problem> {
    let at = |seg: Seg| [path, &[seg]].concat();
    let share = |value: f64, place: Path| float_in(Some(value), 0.0, 0.0, false, 1.0, place, "a share");
    let shares = match file {
        SharesFile::List(list) => {
            if list.len() != tasks.len() {
                let (how, order) = if list.len() > tasks.len() { ("too many", "") } else { ("too few", " in order") };
                return Err(problem(
                    path.to_vec(),
                    format!(
                        "{} shares are {how} for the {} tasks ({}); expected one share per task{order}, \
                         or a table of shares by task name",
                        list.len(),
                        tasks.len(),
                        task_list(tasks)
                    ),
                ));
            }
            list.iter().enumerate().map(|(i, &v)| share(v, at(Seg::Index(i)))).collect::<Result<Vec<_>, _>>()?
        }
        SharesFile::Named(named) => {
            let mut shares = vec![0.0; tasks.len()];
            for (name, value) in named {
                let place = at(Seg::Named(name.clone()));
                let Some(task) = tasks.iter().position(|t| &t.name == name) else {
                    let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
                    return Err(problem(
                        place,
                        format!(
                            "a share for an unknown task `{name}`; this scenario's tasks are {}{}",
                            task_list(tasks),
                            did_you_mean(name, &names)
                        ),
                    ));
                };
                shares[task] = share(*value, place)?;
            }
            shares
        }
    };
    let sum: f64 = shares.iter().sum();
    if (sum - 1.0).abs() > SHARE_SUM_TOLERANCE {
        return Err(problem(
            path.to_vec(),
            format!("the shares sum to {}; expected them to sum to 1 (within 1e-9)", number_text(sum)),
        ));
    }
    Ok(shares)
}

/// How far from 1 a phase's shares may sum: a file's decimals (0.1, 0.2, 0.7) rarely add up
/// to exactly 1 in floating point.
const SHARE_SUM_TOLERANCE: f64 = 1e-9;

fn resolve_variant(file: &VariantFile, idx: usize, context: &VariantContext<'_>) -> Result<Variant, Problem> {
    let base = vec![Seg::Key("variant"), Seg::Index(idx)];
    // The named policy carries its default parameters; the variant's keys replace them.
    let named = file.policy.unwrap_or(DEFAULT_POLICY);
    let key = |k| with(&base, k);
    let reject_unless = |present: bool, name: &'static str| match policies_with(name) {
        Some(policies) if present && !(policies.has)(&named) => Err(problem(
            key(name),
            format!("`{name}` applies only to {}; this variant's policy is \"{}\"", policies.names, named.key()),
        )),
        _ => Ok(()),
    };
    reject_unless(file.thresholds.is_some(), "thresholds")?;
    reject_unless(file.weights.is_some(), "weights")?;
    reject_unless(file.estimate_weights.is_some(), "estimate_weights")?;
    reject_unless(file.ratio_switch.is_some(), "ratio_switch")?;
    reject_unless(file.ratio_history.is_some(), "ratio_history")?;
    reject_unless(file.choice.is_some(), "choice")?;
    reject_unless(file.task_order.is_some(), "task_order")?;
    reject_unless(file.response.is_some(), "response")?;
    reject_unless(file.steepness.is_some(), "steepness")?;
    reject_unless(file.adapt.is_some(), "adapt")?;
    reject_unless(file.learn.is_some(), "learn")?;
    reject_unless(file.forget.is_some(), "forget")?;
    reject_unless(file.stimulus.is_some(), "stimulus")?;
    reject_unless(file.stimulus_gain.is_some(), "stimulus_gain")?;
    reject_unless(file.stimulus_max.is_some(), "stimulus_max")?;

    let policy = match named {
        PolicySpec::History1 { weights } => PolicySpec::History1 { weights: file.weights.unwrap_or(weights) },
        PolicySpec::History2 { weights, estimate_weights } => PolicySpec::History2 {
            weights: file.weights.unwrap_or(weights),
            estimate_weights: file.estimate_weights.unwrap_or(estimate_weights),
        },
        PolicySpec::Ratio { switch, history } => PolicySpec::Ratio {
            switch: file.ratio_switch.unwrap_or(switch),
            history: file.ratio_history.unwrap_or(history),
        },
        PolicySpec::Stochastic | PolicySpec::Fixed => named,
    };
    let name = match &file.name {
        Some(n) if n.trim().is_empty() => return Err(problem(key("name"), "expected a non-empty variant name")),
        Some(n) => n.clone(),
        None => named.key().to_string(),
    };
    let history_length = int_in(
        file.history_length,
        DEFAULT_HISTORY_LENGTH as i64,
        1,
        MAX_HISTORY_LENGTH,
        key("history_length"),
        "a history length",
    )? as usize;
    // The other policies have no thresholds; `even` is what they always held, and draws nothing.
    let (rule, thresholds) = if named.uses_thresholds() {
        resolve_rule(file, &base, context.tasks)?
    } else {
        (Rule::default(), ThresholdScheme::Even)
    };

    let mut v_world = context.world.clone();
    let mut v_robot = context.robot.clone();
    let mut v_energy = context.energy.clone();
    apply_world(&mut v_world, file.world.as_ref(), &with(&base, "world"))?;
    apply_robot(&mut v_robot, file.robot.as_ref(), &with(&base, "robot"))?;
    apply_energy(&mut v_energy, file.energy.as_ref(), &with(&base, "energy"))?;
    check_fit(&v_world, &v_robot, &base, file.world.as_ref(), context.world_file)?;
    let phases = match &file.phases {
        None => context.phases.to_vec(),
        Some(files) => resolve_phases(files, &with(&base, "phase"), context.tasks)?,
    };
    Ok(Variant {
        name,
        policy,
        history_length,
        thresholds,
        rule,
        world: v_world,
        robot: v_robot,
        energy: v_energy,
        phases,
        overridden: overridden_keys(file),
        sweep: None,
    })
}

/// A threshold policy's response rule and thresholds from the variant's keys (at `base`).
///
/// The thresholds default to `even` (Eq. 5–6), except under `argmax` with other than two
/// tasks, where `even` is undefined: there they default to `random`, uniform on the simplex.
/// A key that only means something with another key's setting (`steepness` without the
/// sigmoid, `task_order` without `cumulative`, …) is refused rather than ignored, at the key.
fn resolve_rule(file: &VariantFile, base: &[Seg], tasks: &[Task]) -> Result<(Rule, ThresholdScheme), Problem> {
    let key = |k| with(base, k);
    let choice = file.choice.unwrap_or(Choice::Argmax);
    let cumulative = choice == Choice::Cumulative;
    // `cumulative` gives a robot one number, not a threshold per task, so the parts of the rule
    // that act on per-task thresholds have nothing to act on.
    let argmax_only = |name: &'static str, setting: &str| {
        Err(problem(
            key(name),
            format!(
                "`{setting}` needs `choice = \"argmax\"`: under `cumulative` a robot holds one number, not a \
                 threshold per task"
            ),
        ))
    };
    let only_with = |present: bool, name: &'static str, setting: &str| {
        if present { Err(problem(key(name), format!("`{name}` applies only with `{setting}`"))) } else { Ok(()) }
    };

    let mut task_order = IDENTITY_ORDER;
    if let Some(order) = &file.task_order {
        only_with(!cumulative, "task_order", "choice = \"cumulative\"")?;
        task_order = resolve_task_order(order, &key("task_order"), tasks)?;
    }

    let response = match file.response.unwrap_or(ResponseName::Deterministic) {
        ResponseName::Sigmoid if cumulative => return argmax_only("response", "response = \"sigmoid\""),
        ResponseName::Sigmoid => Response::Sigmoid {
            steepness: float_in(
                file.steepness,
                DEFAULT_STEEPNESS,
                0.0,
                true,
                MAX_STEEPNESS,
                key("steepness"),
                "a steepness",
            )?,
        },
        ResponseName::Deterministic => {
            only_with(file.steepness.is_some(), "steepness", "response = \"sigmoid\"")?;
            Response::Deterministic
        }
    };

    let adapt = if file.adapt == Some(true) {
        if cumulative {
            return argmax_only("adapt", "adapt = true");
        }
        let rate = |value, default, name| float_in(value, default, 0.0, false, 1.0, key(name), "a threshold step");
        Some(Adapt {
            learn: rate(file.learn, DEFAULT_LEARN, "learn")?,
            forget: rate(file.forget, DEFAULT_FORGET, "forget")?,
        })
    } else {
        only_with(file.learn.is_some(), "learn", "adapt = true")?;
        only_with(file.forget.is_some(), "forget", "adapt = true")?;
        None
    };

    let stimulus = match file.stimulus.unwrap_or(StimulusName::Demand) {
        StimulusName::Deficit if cumulative => return argmax_only("stimulus", "stimulus = \"deficit\""),
        StimulusName::Deficit => Stimulus::Deficit {
            gain: float_in(
                file.stimulus_gain,
                DEFAULT_STIMULUS_GAIN,
                0.0,
                true,
                MAX_STIMULUS_GAIN,
                key("stimulus_gain"),
                "a stimulus gain",
            )?,
            max: float_in(
                file.stimulus_max,
                DEFAULT_STIMULUS_MAX,
                0.0,
                true,
                MAX_STIMULUS_MAX,
                key("stimulus_max"),
                "a stimulus ceiling",
            )?,
        },
        StimulusName::Demand => {
            only_with(file.stimulus_gain.is_some(), "stimulus_gain", "stimulus = \"deficit\"")?;
            only_with(file.stimulus_max.is_some(), "stimulus_max", "stimulus = \"deficit\"")?;
            Stimulus::Demand
        }
    };

    let n = tasks.len();
    let thresholds = match (file.thresholds, choice) {
        (None, Choice::Argmax) if n != 2 => ThresholdScheme::Random,
        (None, _) => ThresholdScheme::Even,
        (Some(ThresholdScheme::Even), Choice::Argmax) if n != 2 => {
            return Err(problem(
                key("thresholds"),
                format!(
                    "`thresholds = \"even\"` (Eq. 5–6) is defined for two tasks, and this scenario has {n}; under \
                     `choice = \"argmax\"` use `random` or `equal`, or set `choice = \"cumulative\"` to keep `even`"
                ),
            ));
        }
        (Some(ThresholdScheme::Equal), Choice::Cumulative) => {
            return Err(problem(
                key("thresholds"),
                "`thresholds = \"equal\"` has no meaning under `choice = \"cumulative\"`, where a robot holds one \
                 number; use `even` or `random`",
            ));
        }
        (Some(scheme), _) => scheme,
    };
    Ok((Rule { choice, task_order, response, adapt, stimulus }, thresholds))
}

/// `task_order` (at `path`): every task's name once, as indices in the first N slots; the
/// slots past the tasks keep the identity's, so that the tasks' own order is `IDENTITY_ORDER`.
fn resolve_task_order(order: &[String], path: &[Seg], tasks: &[Task]) -> Result<[u8; MAX_TASKS], Problem> {
    let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
    let expected = format!("expected each of the scenario's tasks ({}) once", task_list(tasks));
    let mut indices = IDENTITY_ORDER;
    for (slot, name) in order.iter().enumerate() {
        let Some(task) = names.iter().position(|n| n == name) else {
            return Err(problem(
                path.to_vec(),
                format!("no task is named `{name}`; {expected}{}", did_you_mean(name, &names)),
            ));
        };
        if order[..slot].contains(name) {
            return Err(problem(path.to_vec(), format!("`{name}` is listed twice; {expected}")));
        }
        // A known name not yet listed: at most MAX_TASKS of them, so the slot exists; the check
        // keeps that a fact of this function rather than of its callers.
        if slot < MAX_TASKS {
            indices[slot] = task as u8;
        }
    }
    if let Some(missing) = names.iter().find(|n| !order.iter().any(|o| o == *n)) {
        return Err(problem(path.to_vec(), format!("`{missing}` is missing; {expected}")));
    }
    Ok(indices)
}

/// The `table.key` names a variant file sets under `[variant.world]`, `[variant.robot]` and
/// `[variant.energy]`.
fn overridden_keys(file: &VariantFile) -> Vec<String> {
    let mut keys = Vec::new();
    let mut add = |table: &str, value: Option<toml::Table>| {
        for key in value.into_iter().flat_map(|t| t.into_iter().map(|(k, _)| k)) {
            keys.push(format!("{table}.{key}"));
        }
    };
    add("world", file.world.as_ref().and_then(|w| toml::Table::try_from(w).ok()));
    add("robot", file.robot.as_ref().and_then(|r| toml::Table::try_from(r).ok()));
    add("energy", file.energy.as_ref().and_then(|e| toml::Table::try_from(e).ok()));
    keys
}

/// A number as an error message shows it: exponent notation when very large or small.
fn number_text(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-6..1e9).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}
