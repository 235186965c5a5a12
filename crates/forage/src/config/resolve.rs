//! Validation: a file's values checked against their ranges and against each other (robots that
//! fit, keys that apply to the variant's policy, unique names) and resolved, with the defaults
//! for what the file leaves out, into a [`Scenario`]. The tasks and phases (`tasks`) and a
//! threshold policy's response rule (`rule`) are resolved in their own modules.

use super::defaults::{
    DEFAULT_HISTORY_LENGTH, DEFAULT_POLICY, MAX_ARENA_AREA_M2, MAX_HISTORY_LENGTH, MAX_PUCKS, MAX_ROBOTS, MAX_RUNS,
    default_energy, default_phases, default_robot, default_variants, default_world,
};
use super::events::{EventContext, resolve_events};
use super::file::{EnergyFile, EventFile, PhaseFile, RobotFile, ScenarioFile, VariantFile, WorldFile, policies_with};
use super::locate::{Path, Problem, Seg, problem, with};
use super::range::{float_in, int_in};
use super::rule::resolve_rule;
use super::sweep::{expand, refuse_replaced_top_level, resolve_sweeps};
use super::tasks::{red_green, resolve_phases, resolve_tasks, task_list};
use crate::model::scenario::{
    EnergyParams, Phase, PolicySpec, RobotParams, Rule, Scenario, Task, ThresholdScheme, Variant, WorldParams,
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

    refuse_replaced_top_level(file)?;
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
    let event_files = file.events.clone().unwrap_or_default();
    let events = resolve_events(&event_files, &[Seg::Key("event")], &event_context(&tasks, &phases, &world, &robot))?;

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
        event_files: &event_files,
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
        events,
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
    /// The scenario's `[[event]]`s, which a variant without its own is checked against.
    event_files: &'a [EventFile],
}

/// What events are checked against in a world with these tasks, phases, and robots.
fn event_context<'a>(
    tasks: &'a [Task],
    phases: &[Phase],
    world: &WorldParams,
    robot: &RobotParams,
) -> EventContext<'a> {
    // A robot an event brings in is placed at a random free place, which a crowd as dense
    // as the packing lattice may not leave: events keep the bodies present to the density
    // below which `check_fit` calls a crowd loose (bodies covering an eighth of the arena).
    let centre_limit = world.arena_radius_m() - robot.radius_m();
    let diameter = 2.0 * robot.radius_m();
    let loose = (0.5 * centre_limit * centre_limit / (diameter * diameter)).floor() as usize;
    EventContext {
        tasks,
        total_steps: phases.iter().map(|p| p.steps).sum(),
        robots: world.robots,
        capacity: loose.max(world.robots),
    }
}

fn default_name(origin: &str) -> String {
    let base = origin.rsplit(['/', '\\']).next().unwrap_or(origin);
    let stem = base.strip_suffix(".toml").unwrap_or(base);
    if stem.is_empty() { "scenario".into() } else { stem.into() }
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
                    "{} robots of diameter {} m do not fit in an arena of {} m²; at most {capacity} {}",
                    world.robots,
                    robot.diameter_m,
                    world.arena_area_m2,
                    if capacity == 1 { "fits" } else { "fit" }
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
    reject_unless(file.history_length.is_some(), "history_length")?;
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
    let events_context = event_context(context.tasks, &phases, &v_world, &v_robot);
    let events = match &file.events {
        None => resolve_events(context.event_files, &[Seg::Key("event")], &events_context)?,
        Some(files) => resolve_events(files, &with(&base, "event"), &events_context)?,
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
        events,
        overridden: overridden_keys(file),
        sweep: None,
    })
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
