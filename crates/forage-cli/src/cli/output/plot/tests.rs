//! The figures of small real jobs, drawn to SVG text and read back: the legend covers no data,
//! a variant has one colour in every figure, no variant wears a task's colour (with two tasks
//! or more), every panel is lettered, and a grid's heatmaps have labelled axes, cells coloured
//! by their value and a colour scale. The layout record (`Drawn`) says where things should be;
//! the SVG says where they are.

use super::layout::{Drawn, Layout, Rect};
use super::style::{TASK_GREEN, TASK_RED, VariantStyle, assign_styles, hex};
use super::*;

/// Three policies, two phases of 30 steps, 2 runs.
const THREE_POLICIES: &str = r#"
name = "small"
description = "three policies, two phases"
runs = 2
seed = 3

[world]
arena_area_m2 = 120.0
robots = 8
pucks = 20

[[phase]]
steps = 30
red_fraction = 0.3

[[phase]]
steps = 30
red_fraction = 0.8

[[variant]]
name = "History1"
policy = "history1"
thresholds = "even"

[[variant]]
name = "History2"
policy = "history2"

[[variant]]
name = "Ratio"
policy = "ratio"
"#;

/// Three policies swept over nine red shares: 27 variants, 60 steps, 2 runs.
const SWEEP_27: &str = r#"
name = "sweep27"
description = "27 variants"
runs = 2
seed = 5

[world]
arena_area_m2 = 120.0
robots = 8
pucks = 20

[[phase]]
steps = 60
red_fraction = 0.3

[sweep]
key = "phase.red_fraction"
label = "red"
values = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]

[[variant]]
name = "History1"
policy = "history1"

[[variant]]
name = "History2"
policy = "history2"

[[variant]]
name = "Ratio"
policy = "ratio"
"#;

/// Five tasks with the default colours (the palette's blue and orange among them), a sweep
/// over L and an adaptive variant: every N-task figure, `fig-sweep` and `fig-specialisation`.
const FIVE_TASKS: &str = r#"
name = "five"
runs = 2
seed = 7

[world]
arena_area_m2 = 160.0
robots = 12
pucks = 30

[[task]]
name = "a"
[[task]]
name = "b"
[[task]]
name = "c"
[[task]]
name = "d"
[[task]]
name = "e"

[[phase]]
steps = 40
shares = [0.4, 0.25, 0.15, 0.1, 0.1]

[[phase]]
steps = 40
shares = [0.1, 0.1, 0.2, 0.2, 0.4]

[sweep]
key = "history_length"
label = "L"
values = [5, 20]

[[variant]]
name = "cumulative"
policy = "history1"
choice = "cumulative"

[[variant]]
name = "adaptive"
policy = "history1"
adapt = true

[[variant]]
name = "stochastic"
policy = "stochastic"
"#;

/// Three tasks in tasks3's colours (a blue close to the palette's), three policies.
const THREE_TASKS: &str = r##"
name = "three"
runs = 2
seed = 2

[world]
arena_area_m2 = 120.0
robots = 9
pucks = 24

[[task]]
name = "red"
colour = "#c83232"
[[task]]
name = "green"
colour = "#28963c"
[[task]]
name = "blue"
colour = "#1f6fc8"

[[phase]]
steps = 40
shares = [0.5, 0.3, 0.2]

[[phase]]
steps = 40
shares = [0.2, 0.2, 0.6]

[[variant]]
name = "argmax"
policy = "history1"

[[variant]]
name = "cumulative"
policy = "history1"
choice = "cumulative"

[[variant]]
name = "ratio"
policy = "ratio"
"##;

/// A grid of two sweeps, L × vision period; the stochastic policy has no L, so the period
/// alone sweeps it.
const GRID: &str = r#"
name = "grid"
runs = 2
seed = 4

[world]
arena_area_m2 = 120.0
robots = 8
pucks = 20

[[phase]]
steps = 40
red_fraction = 0.3

[[sweep]]
key = "history_length"
label = "L"
values = [2, 5, 10]

[[sweep]]
key = "robot.vision_period_steps"
label = "period"
values = [4, 8]

[[variant]]
name = "History1"
policy = "history1"

[[variant]]
name = "Stochastic"
policy = "stochastic"
"#;

/// History1 (with the mean field) and Ratio (without) over the vision period, which the mean
/// field does not take.
const PERIOD_SWEEP: &str = r#"
name = "period"
runs = 2
seed = 6

[world]
arena_area_m2 = 120.0
robots = 8
pucks = 20

[[phase]]
steps = 40
red_fraction = 0.3

[[phase]]
steps = 40
red_fraction = 0.8

[sweep]
key = "robot.vision_period_steps"
label = "period"
values = [2, 6, 10]

[[variant]]
name = "History1"
policy = "history1"

[[variant]]
name = "Ratio"
policy = "ratio"
"#;

/// One element of an SVG file as the plotters backend writes it: one tag a line, a text's
/// content on the line after its tag.
#[derive(Debug)]
struct Element {
    tag: String,
    attrs: Vec<(String, String)>,
    text: Option<String>,
}

impl Element {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }

    fn num(&self, name: &str) -> i32 {
        self.attr(name).and_then(|v| v.parse::<f64>().ok()).map_or(0, |v| v.round() as i32)
    }

    /// The pixels a stroked line or polyline passes through, at its vertices.
    fn points(&self) -> Vec<(i32, i32)> {
        match self.tag.as_str() {
            "line" => vec![(self.num("x1"), self.num("y1")), (self.num("x2"), self.num("y2"))],
            "polyline" | "polygon" => self
                .attr("points")
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|p| p.split_once(','))
                .filter_map(|(x, y)| Some((x.parse().ok()?, y.parse().ok()?)))
                .collect(),
            _ => Vec::new(),
        }
    }

    fn is_stroke(&self) -> bool {
        matches!(self.tag.as_str(), "line" | "polyline")
    }

    /// The pixels a `rect` covers.
    fn rect(&self) -> Option<Rect> {
        (self.tag == "rect").then(|| {
            let (x, y) = (self.num("x"), self.num("y"));
            Rect { x0: x, y0: y, x1: x + self.num("width"), y1: y + self.num("height") }
        })
    }
}

/// The sum of a `#RRGGBB` colour's channels: lower is darker.
fn brightness(hex_colour: &str) -> u32 {
    let channel = |i: usize| u32::from_str_radix(&hex_colour[i..i + 2], 16).unwrap_or(0);
    channel(1) + channel(3) + channel(5)
}

fn parse_svg(svg: &str) -> Vec<Element> {
    let mut elements: Vec<Element> = Vec::new();
    let mut lines = svg.lines();
    while let Some(line) = lines.next() {
        let line = line.trim();
        let Some(rest) = line.strip_prefix('<').filter(|r| !r.starts_with('/')) else { continue };
        let tag: String = rest.chars().take_while(|c| c.is_ascii_alphabetic()).collect();
        let mut attrs = Vec::new();
        let mut body = &rest[tag.len()..];
        while let Some(eq) = body.find("=\"") {
            let name = body[..eq].trim().to_string();
            let value_start = eq + 2;
            let Some(len) = body[value_start..].find('"') else { break };
            attrs.push((name, body[value_start..value_start + len].to_string()));
            body = &body[value_start + len + 1..];
        }
        let text = (tag == "text").then(|| lines.next().unwrap_or("").trim().to_string());
        elements.push(Element { tag, attrs, text });
    }
    elements
}

struct Job {
    scenario: Scenario,
    styles: Vec<VariantStyle>,
    figures: Vec<(&'static str, Figure)>,
}

fn job(text: &str) -> Job {
    let scenario = forage::config::parse(text, "test scenario").expect("the test scenario parses");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a one-thread pool");
    let results = forage::experiment::job::run_all(&scenario, &pool);
    let summary = forage::experiment::summary::summarise(&scenario, &results);
    register_font();
    let figures = figures(&scenario, &results, &summary);
    Job { styles: assign_styles(&scenario), scenario, figures }
}

/// Draws `figure` to SVG text; returns the text, the layout and what the drawing recorded.
fn render(figure: &Figure) -> (String, Layout, Drawn) {
    let layout = figure.layout();
    let mut svg = String::new();
    let drawn = {
        let root = SVGBackend::with_string(&mut svg, layout.size).into_drawing_area();
        root.fill(&WHITE).unwrap();
        let drawn = figure.draw(&root, &layout).unwrap();
        root.present().unwrap();
        drawn
    };
    (svg, layout, drawn)
}

fn variant_colours(job: &Job) -> Vec<String> {
    job.styles.iter().map(|s| hex(s.colour)).collect()
}

/// (1): the legend lies outside every plotting area, and every stroke in a variant's colour lies
/// either wholly inside one plotting area (data) or wholly inside the legend (its sample).
fn assert_legend_covers_no_data(name: &str, job: &Job, elements: &[Element], drawn: &Drawn) {
    let legend = drawn.legend.unwrap_or_else(|| panic!("{name} has a legend"));
    for (idx, plot) in drawn.plotting.iter().enumerate() {
        assert!(!plot.intersects(&legend), "{name}: the legend {legend:?} overlaps panel {idx} {plot:?}");
    }
    let colours = variant_colours(job);
    let mut data_strokes = 0;
    for e in elements.iter().filter(|e| e.is_stroke()) {
        if !e.attr("stroke").is_some_and(|s| colours.iter().any(|c| c == s)) {
            continue;
        }
        let points = e.points();
        let in_rect = |r: &Rect| points.iter().all(|&p| r.contains(p, 2));
        let in_plot = drawn.plotting.iter().any(in_rect);
        assert!(in_plot || in_rect(&legend), "{name}: a variant's stroke {points:?} is neither data nor legend");
        assert!(!points.iter().any(|&p| legend.contains(p, 0)) || !in_plot, "{name}: data inside the legend");
        data_strokes += usize::from(in_plot);
    }
    assert!(data_strokes > 0, "{name}: no data strokes found");
}

/// The stroke colours drawn inside `rect`.
fn strokes_in(elements: &[Element], rect: &Rect) -> Vec<String> {
    elements
        .iter()
        .filter(|e| e.is_stroke() && !e.points().is_empty() && e.points().iter().all(|&p| rect.contains(p, 1)))
        .filter_map(|e| e.attr("stroke").map(str::to_string))
        .collect()
}

/// (2): the legend sample labelled with each variant's name is stroked in its assigned colour.
fn assert_legend_colours(name: &str, job: &Job, elements: &[Element], drawn: &Drawn) {
    for (variant, style) in job.scenario.variants.iter().zip(&job.styles) {
        let (_, rect) = drawn
            .samples
            .iter()
            .find(|(label, _)| *label == variant.name)
            .unwrap_or_else(|| panic!("{name}: {} has a legend entry", variant.name));
        let strokes = strokes_in(elements, rect);
        assert!(!strokes.is_empty(), "{name}: {}'s sample is drawn", variant.name);
        assert!(strokes.iter().all(|s| *s == hex(style.colour)), "{name}: {} is {strokes:?}", variant.name);
        let labelled = elements.iter().any(|e| e.text.as_deref() == Some(variant.name.as_str()));
        assert!(labelled, "{name}: {}'s label is written", variant.name);
    }
}

/// (3): nothing in a variant figure is stroked or filled in a task's colour (red or green for
/// two tasks, every task's own for more).
fn assert_no_task_colours(name: &str, job: &Job, elements: &[Element]) {
    let tasks = task_colours(job);
    for e in elements {
        for attr in ["stroke", "fill"] {
            assert!(!e.attr(attr).is_some_and(|c| tasks.iter().any(|t| t == c)), "{name}: {e:?} wears a task colour");
        }
    }
}

/// (4): panels are lettered a, b, c, … in order, one letter each, and the captions say so.
fn assert_panels_lettered(name: &str, elements: &[Element], layout: &Layout, drawn: &Drawn, panels: usize) {
    assert!(panels <= layout.panels.len());
    assert_eq!(drawn.plotting.len(), panels, "{name}: every panel is a chart");
    let expected: Vec<String> = (0..panels).map(layout::letter).collect();
    assert_eq!(drawn.letters, expected, "{name}");
    for letter in &expected {
        let prefix = format!("({letter}) ");
        let captions = elements.iter().filter(|e| e.text.as_deref().is_some_and(|t| t.starts_with(&prefix))).count();
        assert!(captions >= 1, "{name}: no caption starts with {prefix}");
    }
}

/// The colours of the job's tasks as the figures draw them.
fn task_colours(job: &Job) -> Vec<String> {
    if job.scenario.tasks.len() == 2 {
        return vec![hex(TASK_RED), hex(TASK_GREEN)];
    }
    job.scenario.tasks.iter().map(|t| hex(RGBColor(t.colour.0, t.colour.1, t.colour.2))).collect()
}

fn check_job(job: &Job) {
    let n = job.scenario.variants.len();
    let n_tasks = job.scenario.tasks.len();
    let robot_rows = robot_rows(&job.scenario).len();
    for (name, figure) in &job.figures {
        let (svg, layout, drawn) = render(figure);
        let elements = parse_svg(&svg);
        assert!(elements.len() > 50, "{name} parses");
        let panels = match *name {
            "fig-ratio" | "fig-tasks" => n,
            "fig-robots" if n_tasks == 2 => 4 * robot_rows,
            "fig-robots" => 2 * robot_rows,
            "fig-foraging" if n_tasks > 2 => 2 * n_tasks,
            _ => layout.panels.len(),
        };
        assert_panels_lettered(name, &elements, &layout, &drawn, panels);
        if matches!(*name, "fig-robots" | "fig-tasks") {
            // Bars and the tasks' own lines are the one place the task colours belong: every
            // task is drawn in its colour.
            for colour in task_colours(job) {
                let attr = if *name == "fig-robots" { "fill" } else { "stroke" };
                assert!(elements.iter().any(|e| e.attr(attr) == Some(colour.as_str())), "{name}: no {colour}");
            }
            continue;
        }
        assert_no_task_colours(name, job, &elements);
        if *name == "fig-sweep-grid" {
            // Heatmaps have no variant lines and no legend; `check_grid` reads them.
            continue;
        }
        assert_legend_covers_no_data(name, job, &elements, &drawn);
        match *name {
            "fig-foraging" | "fig-ratio" | "fig-specialisation" => assert_legend_colours(name, job, &elements, &drawn),
            _ => {}
        }
        if *name == "fig-ratio" {
            // Each panel draws its own variant, in that variant's colour and no other's.
            let colours = variant_colours(job);
            for (idx, plot) in drawn.plotting.iter().enumerate() {
                let strokes: Vec<String> =
                    strokes_in(&elements, plot).into_iter().filter(|s| colours.contains(s)).collect();
                assert!(!strokes.is_empty(), "fig-ratio panel {idx} draws its variant");
                assert!(strokes.iter().all(|s| *s == colours[idx]), "fig-ratio panel {idx}: {strokes:?}");
            }
        }
        if *name == "fig-sweep" {
            // Every swept variant's point in the error panel is filled with its colour.
            assert_eq!(drawn.markers.len(), job.scenario.variants.iter().filter(|v| v.sweep.is_some()).count());
            for (variant_name, (x, y)) in &drawn.markers {
                let idx = job.scenario.variants.iter().position(|v| v.name == *variant_name).unwrap();
                let found = elements.iter().any(|e| {
                    e.tag == "circle" && (e.num("cx") - x).abs() <= 1 && (e.num("cy") - y).abs() <= 1 && {
                        e.attr("fill") == Some(hex(job.styles[idx].colour).as_str())
                    }
                });
                assert!(found, "fig-sweep: {variant_name}'s point at ({x}, {y}) is not in its colour");
            }
        }
    }
}

#[test]
fn three_policies_draw_clean_figures() {
    let job = job(THREE_POLICIES);
    let names: Vec<&str> = job.figures.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, ["fig-foraging", "fig-ratio", "fig-robots"]);
    check_job(&job);
}

#[test]
fn a_27_variant_sweep_draws_clean_figures() {
    let job = job(SWEEP_27);
    let names: Vec<&str> = job.figures.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, ["fig-foraging", "fig-ratio", "fig-robots", "fig-sweep"]);
    assert_eq!(job.scenario.variants.len(), 27);
    check_job(&job);
}

/// The names and panel captions of `job`'s figure `name`.
fn figure<'a>(job: &'a Job, name: &str) -> &'a Figure {
    &job.figures.iter().find(|(n, _)| *n == name).unwrap_or_else(|| panic!("{name} is drawn")).1
}

#[test]
fn more_than_two_tasks_draw_foraging_and_robots_as_two_tasks_do() {
    for (text, tasks) in [(THREE_TASKS, &["red", "green", "blue"][..]), (FIVE_TASKS, &["a", "b", "c", "d", "e"])] {
        let job = job(text);
        let names: Vec<&str> = job.figures.iter().map(|(n, _)| *n).collect();
        let expected: &[&str] = if text == FIVE_TASKS {
            &["fig-tasks", "fig-foraging", "fig-robots", "fig-sweep", "fig-specialisation"]
        } else {
            &["fig-tasks", "fig-foraging", "fig-robots"]
        };
        assert_eq!(names, expected);
        check_job(&job);
        // Every task has its panel of pucks foraged and of switches to it, in that order.
        let (svg, _, _) = render(figure(&job, "fig-foraging"));
        let captions: Vec<String> = parse_svg(&svg)
            .into_iter()
            .filter_map(|e| e.text)
            .filter(|t| t.starts_with('(') && t.contains(": "))
            .collect();
        let want: Vec<String> = ["pucks foraged, cumulative", "switches to it, cumulative"]
            .iter()
            .flat_map(|what| tasks.iter().map(move |task| format!("task {task}: {what}")))
            .collect();
        assert_eq!(captions.len(), want.len(), "{captions:?}");
        for (caption, want) in captions.iter().zip(&want) {
            assert!(caption.ends_with(want.as_str()), "{caption} is not {want}");
        }
    }
}

#[test]
fn no_variant_uses_a_task_colour_with_three_or_more_tasks() {
    for text in [THREE_TASKS, FIVE_TASKS] {
        let job = job(text);
        let tasks: Vec<RGBColor> =
            job.scenario.tasks.iter().map(|t| RGBColor(t.colour.0, t.colour.1, t.colour.2)).collect();
        // No variant's colour, nor any shade of it, reads as a task (the sweep shades its bases).
        for (variant, style) in job.scenario.variants.iter().zip(&job.styles) {
            for &task in &tasks {
                assert!(
                    !style::looks_like(style.colour, task),
                    "{}: {} looks like {}",
                    variant.name,
                    hex(style.colour),
                    hex(task)
                );
            }
        }
        // And no figure that draws variants draws a task's colour (`check_job`'s (3)), nor
        // draws two variants alike.
        check_job(&job);
        for (idx, style) in job.styles.iter().enumerate() {
            assert!(job.styles[idx + 1..].iter().all(|other| other != style), "variant {idx}'s style repeats");
        }
    }
}

#[test]
fn figures_of_tasks_named_a_to_e_never_say_red() {
    let job = job(FIVE_TASKS);
    for (name, figure) in &job.figures {
        let (svg, _, _) = render(figure);
        for text in parse_svg(&svg).into_iter().filter_map(|e| e.text) {
            assert!(!text.split(|c: char| !c.is_alphanumeric()).any(|w| w == "red"), "{name}: {text}");
        }
    }
    // fig-specialisation's spread is named after the first task.
    let (svg, _, _) = render(figure(&job, "fig-specialisation"));
    let texts: Vec<String> = parse_svg(&svg).into_iter().filter_map(|e| e.text).collect();
    assert!(texts.iter().any(|t| t.ends_with("spread over robots of their time on task a")), "{texts:?}");
    assert!(texts.iter().any(|t| t == "sd over robots of the share on task a"), "{texts:?}");
}

#[test]
fn a_swept_job_draws_each_base_at_its_first_and_last_value_in_fig_robots() {
    // 27 variants of three bases: 108 panels before, 24 now.
    let job = job(SWEEP_27);
    let rows = robot_rows(&job.scenario);
    assert_eq!(rows, [0, 8, 9, 17, 18, 26]);
    let (svg, layout, drawn) = render(figure(&job, "fig-robots"));
    assert_eq!(drawn.plotting.len(), 24);
    let captions: Vec<String> = parse_svg(&svg).into_iter().filter_map(|e| e.text).collect();
    for name in ["History1 red=0.1", "History1 red=0.9", "History2 red=0.1", "Ratio red=0.9"] {
        assert!(captions.iter().any(|t| t.contains(&format!("{name}: foraged red"))), "{name} has its row");
    }
    assert!(!captions.iter().any(|t| t.contains("red=0.5:")), "a middle value has no row");
    assert!(layout.size.1 < 2000, "{:?}", layout.size);
    // A job without a sweep draws every variant.
    let unswept = forage::config::parse(THREE_POLICIES, "test scenario").unwrap();
    assert_eq!(robot_rows(&unswept), [0, 1, 2]);
}

#[test]
fn the_mean_field_is_drawn_only_where_it_depends_on_the_swept_value() {
    let expected = |scenario: &Scenario| {
        let v = &scenario.variants[0];
        v.phases
            .iter()
            .map(|p| {
                (meanfield::history1_red_share(p.red_fraction(), v.world.robots, v.history_length) - p.red_fraction())
                    .abs()
            })
            .sum::<f64>()
            / v.phases.len() as f64
    };
    for (text, drawn_line) in [(SWEEP_27, true), (PERIOD_SWEEP, false)] {
        let job = job(text);
        let Figure::Sweep(data) = figure(&job, "fig-sweep") else { panic!("fig-sweep is a sweep") };
        assert_eq!(data.has_prediction(), drawn_line, "{}", job.scenario.name);
        let (svg, _, drawn) = render(figure(&job, "fig-sweep"));
        let legend = drawn.samples.iter().any(|(label, _)| label.starts_with("mean-field prediction"));
        assert_eq!(legend, drawn_line);
        let texts: Vec<String> = parse_svg(&svg).into_iter().filter_map(|e| e.text).collect();
        let note = texts.iter().find(|t| t.starts_with("no mean-field line"));
        if drawn_line {
            assert!(note.is_none());
            continue;
        }
        // The vision period is not an input of the mean field: one value at every period, stated.
        let note = note.expect("the left-out prediction is named");
        assert!(note.contains(&format!("{:.4} for History1", expected(&job.scenario))), "{note}");
        assert!(!note.contains("Ratio"), "the ratio model has no mean field: {note}");
    }
}

#[test]
fn a_grid_of_sweeps_draws_heatmaps_with_labelled_axes_and_a_colour_scale() {
    let job = job(GRID);
    let names: Vec<&str> = job.figures.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, ["fig-foraging", "fig-ratio", "fig-robots", "fig-sweep-grid"]);
    check_job(&job);
    let (svg, _, drawn) = render(figure(&job, "fig-sweep-grid"));
    let elements = parse_svg(&svg);
    let texts: Vec<&str> = elements.iter().filter_map(|e| e.text.as_deref()).collect();
    // Two rows (History1, Stochastic) of two panels; each axis names its sweep on every panel.
    assert_eq!(drawn.plotting.len(), 4);
    for axis in ["L (history_length)", "period (robot.vision_period_steps)"] {
        assert_eq!(texts.iter().filter(|t| **t == axis).count(), 4, "{axis}");
    }
    for tick in ["2", "5", "10", "4", "8", "(not swept)"] {
        assert!(texts.contains(&tick), "no tick {tick}");
    }
    // History1 has 3 × 2 cells per panel, Stochastic (no L) 1 × 2.
    let per_panel: Vec<usize> = (0..4).map(|p| drawn.cells.iter().filter(|c| c.0 == p).count()).collect();
    assert_eq!(per_panel, [6, 6, 2, 2]);
    // Each cell is a rectangle inside its panel, filled on the scale: a larger value of the same
    // measure (panels 0 and 2, then 1 and 3) is never lighter.
    let fill_at = |(x, y): (i32, i32)| -> String {
        // The last rectangle drawn there that is not the figure's white background.
        let covering =
            elements.iter().filter(|e| e.rect().is_some_and(|r| r.contains((x, y), 0) && (r.x0, r.y0) != (0, 0)));
        covering
            .filter_map(|e| e.attr("fill"))
            .next_back()
            .unwrap_or_else(|| panic!("no cell at ({x}, {y})"))
            .to_string()
    };
    for measure in 0..2 {
        let mut cells: Vec<(f64, u32)> = drawn
            .cells
            .iter()
            .filter(|c| c.0 % 2 == measure)
            .map(|&(panel, value, centre)| {
                assert!(drawn.plotting[panel].contains(centre, 0));
                (value, brightness(&fill_at(centre)))
            })
            .collect();
        cells.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert!(cells.windows(2).all(|w| w[0].0 == w[1].0 || w[0].1 >= w[1].1), "measure {measure}: {cells:?}");
        assert!(cells.first().unwrap().1 > cells.last().unwrap().1, "measure {measure} spans the scale: {cells:?}");
    }
    // A colour scale beside every panel: a bar of many shades, light at the bottom, dark at the top.
    assert_eq!(drawn.scales.len(), 4);
    for bar in &drawn.scales {
        let mut shades: Vec<(i32, u32)> = elements
            .iter()
            .filter_map(|e| Some((e.rect()?, e.attr("fill")?)))
            .filter(|(r, _)| bar.contains((r.x0, r.y0), 1) && bar.contains((r.x1, r.y1), 1) && r.y1 - r.y0 < 20)
            .map(|(r, fill)| (r.y0, brightness(fill)))
            .collect();
        assert!(shades.len() >= 32, "{bar:?}: {} shades", shades.len());
        shades.sort();
        assert!(shades.windows(2).all(|w| w[0].1 <= w[1].1), "the bar darkens upwards: {shades:?}");
    }
}

#[test]
fn styles_are_distinct_and_never_task_colours() {
    for text in [THREE_POLICIES, SWEEP_27] {
        let scenario = forage::config::parse(text, "test scenario").unwrap();
        let styles = assign_styles(&scenario);
        assert_eq!(styles.len(), scenario.variants.len());
        for (idx, style) in styles.iter().enumerate() {
            assert!(style.colour != TASK_RED && style.colour != TASK_GREEN);
            assert!(styles[idx + 1..].iter().all(|other| other != style), "variant {idx}'s style repeats");
        }
    }
}

#[test]
fn the_cumulative_share_starts_where_it_is_defined() {
    let scenario = forage::config::parse(THREE_POLICIES, "test scenario").unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let results = forage::experiment::job::run_all(&scenario, &pool);
    let data = FigureData::new(&scenario, &results, &assign_styles(&scenario));
    for (v, runs) in data.variants.iter().zip(&results) {
        let first = v.foraged_red_share.steps.first().copied().expect("some pucks are foraged") as usize;
        assert!(first > 0, "no puck is foraged at step 0");
        assert!(runs.iter().all(|r| r.steps[first].foraged_total() > 0));
        assert!(runs.iter().any(|r| r.steps[first - 1].foraged_total() == 0));
    }
}

#[test]
fn draw_all_writes_every_figure_as_svg_and_png() {
    let scenario = forage::config::parse(SWEEP_27, "test scenario").unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let results = forage::experiment::job::run_all(&scenario, &pool);
    let summary = forage::experiment::summary::summarise(&scenario, &results);
    let dir = tempfile::tempdir().unwrap();
    let mut staged = Staged::new(dir.path());
    draw_all(&mut staged, &scenario, &results, &summary).unwrap();
    let written = staged.commit().unwrap();
    for name in ["fig-foraging", "fig-ratio", "fig-robots", "fig-sweep"] {
        for ext in ["svg", "png"] {
            let path = dir.path().join(format!("{name}.{ext}"));
            assert!(written.contains(&path) && path.metadata().unwrap().len() > 1000, "{}", path.display());
        }
    }
}
