//! The figures of small real jobs, drawn to SVG text and read back: the legend covers no data,
//! a variant has one colour in every figure, no variant wears a task's colour, and every panel
//! is lettered. The layout record (`Drawn`) says where things should be; the SVG says where
//! they are.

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

/// (3): nothing in a variant figure is stroked or filled red or green, the tasks' colours.
fn assert_no_task_colours(name: &str, elements: &[Element]) {
    let tasks = [hex(TASK_RED), hex(TASK_GREEN)];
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

fn check_job(job: &Job) {
    let n = job.scenario.variants.len();
    for (name, figure) in &job.figures {
        let (svg, layout, drawn) = render(figure);
        let elements = parse_svg(&svg);
        assert!(elements.len() > 50, "{name} parses");
        let panels = match *name {
            "fig-ratio" => n,
            "fig-robots" => 4 * n,
            _ => layout.panels.len(),
        };
        assert_panels_lettered(name, &elements, &layout, &drawn, panels);
        if *name == "fig-robots" {
            // Bars are the one place the task colours belong.
            assert!(elements.iter().any(|e| e.attr("fill") == Some(hex(TASK_RED).as_str())));
            continue;
        }
        assert_legend_covers_no_data(name, job, &elements, &drawn);
        assert_no_task_colours(name, &elements);
        match *name {
            "fig-foraging" | "fig-ratio" => assert_legend_colours(name, job, &elements, &drawn),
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
            assert_eq!(drawn.markers.len(), n);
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
