//! The colours and line styles of a job's figures: the tasks' colours (red and green for two
//! tasks) belong to the tasks and nothing else; each variant gets one style, assigned once per
//! job by `assign_styles` from the palette colours that do not look like any of the job's
//! tasks, and every figure of the job draws that variant with it.

use plotters::prelude::*;

use forage::Scenario;

/// The red task (red pucks, robots on red, foraged red).
pub(super) const TASK_RED: RGBColor = RGBColor(200, 50, 50);
/// The green task.
pub(super) const TASK_GREEN: RGBColor = RGBColor(40, 150, 60);
/// The demand (the red puck share) wherever it is drawn as a reference line.
pub(super) const TARGET: RGBColor = RGBColor(90, 90, 90);
/// The mean-field prediction: black, so that it stands apart from every variant and task.
pub(super) const MEAN_FIELD: RGBColor = RGBColor(0, 0, 0);

/// Okabe–Ito and Tol colours without their reds and greens, so that no variant can be read
/// as a task: blue, orange, purple, sky blue, indigo, brown.
pub(super) const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(170, 68, 153),
    RGBColor(86, 180, 233),
    RGBColor(51, 34, 136),
    RGBColor(140, 81, 10),
];

/// Colours that stand in for palette colours a job's tasks wear (a blue or an orange task
/// takes the palette's blue and sky blue, or its orange and brown, away from the variants):
/// a violet, in a hue the default task colours leave free. The yellow-greens and teals that
/// are also free read as green, and a sweep's shades of a dark grey pass through the demand's
/// grey, so past it the dash patterns take over.
const RESERVE: [RGBColor; 1] = [RGBColor(150, 90, 210)];

/// Hues closer than this, in degrees, read as the same colour; the shades of a palette colour
/// keep its hue, so they stay as far from every task.
const SAME_HUE_DEG: f64 = 30.0;

/// Two greys that differ by less than this Euclidean RGB distance read as the same.
const SAME_RGB: f64 = 64.0;

/// Below this chroma (max − min channel, of 255) a colour has no hue to speak of.
const CHROMATIC: u8 = 38;

/// The shades of a colour checked against the tasks: the lightest, the darkest and seven between.
const SHADES: usize = 9;

/// How a line is stroked: solid, or dashes of `on` pixels with `off` pixels between.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Dash {
    Solid,
    Dashed { on: u32, off: u32 },
}

/// The dash patterns that take over once the palette's colours are used up.
const DASHES: [Dash; 3] = [Dash::Solid, Dash::Dashed { on: 10, off: 5 }, Dash::Dashed { on: 3, off: 4 }];

/// A variant's look in every figure of a job.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct VariantStyle {
    pub colour: RGBColor,
    pub dash: Dash,
}

/// The variants' colours for `scenario`: the palette without the colours that look like one of
/// its tasks (or like the two-task figures' red and green, or the demand's grey and the mean
/// field's black), topped up from `RESERVE`, in order, to the palette's length. With the
/// default red and green this is the palette itself. If every colour looked like a task (six
/// or more tasks of the user's colours can cover every hue), the one with the fewest shades
/// that do, so that there is always one.
pub(super) fn variant_palette(scenario: &Scenario) -> Vec<RGBColor> {
    let mut tasks: Vec<RGBColor> =
        scenario.tasks.iter().map(|t| RGBColor(t.colour.0, t.colour.1, t.colour.2)).collect();
    tasks.extend([TASK_RED, TASK_GREEN, TARGET, MEAN_FIELD]);
    // A sweep shades its bases' colours from light to dark: every shade must stay clear.
    let clashes = |colour: RGBColor| {
        (0..SHADES).filter(|&rank| tasks.iter().any(|&task| looks_like(shade(colour, rank, SHADES), task))).count()
    };
    let mut palette: Vec<RGBColor> = PALETTE.iter().copied().filter(|&c| clashes(c) == 0).collect();
    for colour in RESERVE.iter().copied().filter(|&c| clashes(c) == 0) {
        if palette.len() < PALETTE.len() {
            palette.push(colour);
        }
    }
    if palette.is_empty() {
        // `min_by_key` keeps the first of equals, so the choice follows the palette's order.
        palette.extend(PALETTE.iter().chain(&RESERVE).copied().min_by_key(|&c| clashes(c)));
    }
    palette
}

/// Whether `colour` could be read as `task`: the same hue when both have one, nearly the same
/// lightness when both are greys (whose hues mean nothing); a colour and a grey never do.
pub(super) fn looks_like(colour: RGBColor, task: RGBColor) -> bool {
    let chromatic = |RGBColor(r, g, b): RGBColor| r.max(g).max(b) - r.min(g).min(b) >= CHROMATIC;
    match (chromatic(colour), chromatic(task)) {
        (true, true) => return hue_distance(hue(colour), hue(task)) < SAME_HUE_DEG,
        (false, false) => {}
        _ => return false,
    }
    let (RGBColor(r0, g0, b0), RGBColor(r1, g1, b1)) = (colour, task);
    let d = |a: u8, b: u8| f64::from(a) - f64::from(b);
    (d(r0, r1).powi(2) + d(g0, g1).powi(2) + d(b0, b1).powi(2)).sqrt() < SAME_RGB
}

/// The angular distance between two hues, in degrees.
pub(super) fn hue_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// The style of every variant of `scenario`, by index. A variant made by a sweep takes the
/// palette colour of its base variant, shaded from light (first swept value) to dark (last),
/// so that the figures show both the policy and the order of the values; any other variant
/// takes the palette colour of its index. The palette is `variant_palette`'s: the job's own,
/// without its tasks' colours. Past its colours (six, unless tasks take some) the dash pattern
/// changes, so styles repeat only after three times as many bases or variants.
pub(super) fn assign_styles(scenario: &Scenario) -> Vec<VariantStyle> {
    let palette = variant_palette(scenario);
    // A grid's points are ranked in its order, the first sweep outermost.
    let n_values: usize = scenario.sweeps.iter().map(|s| s.values.len()).product::<usize>().max(1);
    let rank = |point: &forage::model::scenario::SweepPoint| {
        scenario.sweeps.iter().enumerate().fold(0, |rank, (sweep_idx, sweep)| {
            let value_idx = point.coords.iter().find(|c| c.sweep == sweep_idx).map_or(0, |c| c.value_idx);
            rank * sweep.values.len() + value_idx
        })
    };
    let mut bases: Vec<&str> = Vec::new();
    scenario
        .variants
        .iter()
        .enumerate()
        .map(|(idx, variant)| match &variant.sweep {
            Some(point) => {
                let base_idx = bases.iter().position(|b| *b == point.base).unwrap_or_else(|| {
                    bases.push(&point.base);
                    bases.len() - 1
                });
                let base = base_style(&palette, base_idx);
                VariantStyle { colour: shade(base.colour, rank(point), n_values), dash: base.dash }
            }
            None => base_style(&palette, idx),
        })
        .collect()
}

/// The style of the `idx`-th base variant of a sweep (or of the `idx`-th variant otherwise),
/// from a job's `palette` (never empty: `variant_palette` gives at least one colour).
pub(super) fn base_style(palette: &[RGBColor], idx: usize) -> VariantStyle {
    let n = palette.len().max(1);
    VariantStyle { colour: palette[idx % n], dash: DASHES[(idx / n) % DASHES.len()] }
}

/// `colour` shaded for the `rank`-th of `n` ordered values: half-way to white for the first,
/// the colour itself in the middle, 40 % darker for the last.
fn shade(colour: RGBColor, rank: usize, n: usize) -> RGBColor {
    if n <= 1 {
        return colour;
    }
    let t = rank as f64 / (n - 1) as f64;
    let RGBColor(r, g, b) = colour;
    let channel = |c: u8| {
        let c = f64::from(c);
        let shaded = if t < 0.5 { c + (255.0 - c) * 0.5 * (1.0 - 2.0 * t) } else { c * (1.0 - 0.4 * (2.0 * t - 1.0)) };
        shaded.round().clamp(0.0, 255.0) as u8
    };
    RGBColor(channel(r), channel(g), channel(b))
}

/// The hue of `colour` in degrees, 0..360 (0 for greys).
pub(super) fn hue(colour: RGBColor) -> f64 {
    let RGBColor(r, g, b) = colour;
    let (r, g, b) = (f64::from(r) / 255.0, f64::from(g) / 255.0, f64::from(b) / 255.0);
    let max = r.max(g).max(b);
    let delta = max - r.min(g).min(b);
    if delta == 0.0 {
        return 0.0;
    }
    let h = if max == r {
        60.0 * ((g - b) / delta).rem_euclid(6.0)
    } else if max == g {
        60.0 * ((b - r) / delta + 2.0)
    } else {
        60.0 * ((r - g) / delta + 4.0)
    };
    h.rem_euclid(360.0)
}

/// `#RRGGBB`, as the SVG backend writes colours.
#[cfg(test)]
pub(super) fn hex(colour: RGBColor) -> String {
    let RGBColor(r, g, b) = colour;
    format!("#{r:02X}{g:02X}{b:02X}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_palette_colour_or_shade_looks_like_a_task() {
        let (red, green) = (hue(TASK_RED), hue(TASK_GREEN));
        for colour in PALETTE.into_iter().chain(RESERVE) {
            for rank in 0..9 {
                let c = shade(colour, rank, 9);
                assert!(!looks_like(c, TASK_RED) && !looks_like(c, TASK_GREEN), "{} looks like a task", hex(c));
                assert!(hue_distance(hue(c), red) > 25.0, "{} is too close to red", hex(c));
                assert!(hue_distance(hue(c), green) > 25.0, "{} is too close to green", hex(c));
            }
        }
    }

    /// A scenario with `n` tasks of the default names and colours, or of `colours`.
    fn tasks_scenario(n: usize, colours: &[&str]) -> Scenario {
        let mut text = String::new();
        for idx in 0..n {
            text.push_str(&format!("[[task]]\nname = \"t{idx}\"\n"));
            if let Some(colour) = colours.get(idx) {
                text.push_str(&format!("colour = \"{colour}\"\n"));
            }
        }
        text.push_str(&format!(
            "[[phase]]\nsteps = 10\nshares = [{}]\n",
            vec![format!("{}", 1.0 / n as f64); n].join(", ")
        ));
        forage::config::parse(&text, "test scenario").expect("the test scenario parses")
    }

    #[test]
    fn the_two_default_tasks_leave_the_palette_whole() {
        // Two-task figures keep every colour they had.
        let fig3 = forage::experiment::builtin::load("fig3").unwrap().unwrap();
        assert_eq!(variant_palette(&fig3), PALETTE);
        assert_eq!(assign_styles(&fig3), (0..3).map(|idx| base_style(&PALETTE, idx)).collect::<Vec<_>>());
    }

    /// Every colour a variant can take, shades included, stands apart from every task of its
    /// job, for 3 to 8 tasks of the default colours and for tasks3's colours.
    #[test]
    fn no_variant_colour_or_shade_looks_like_a_task_of_its_job() {
        let mut cases: Vec<Scenario> = (3..=8).map(|n| tasks_scenario(n, &[])).collect();
        cases.push(tasks_scenario(3, &["#c83232", "#28963c", "#1f6fc8"]));
        for scenario in &cases {
            let palette = variant_palette(scenario);
            assert!(!palette.is_empty());
            for colour in &palette {
                for task in &scenario.tasks {
                    let task = RGBColor(task.colour.0, task.colour.1, task.colour.2);
                    for rank in 0..9 {
                        let c = shade(*colour, rank, 9);
                        assert!(
                            !looks_like(c, task),
                            "{} tasks: {} looks like {}",
                            scenario.tasks.len(),
                            hex(c),
                            hex(task)
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn tasks_in_palette_colours_take_those_colours_from_the_variants() {
        // Five default tasks wear red, green, the palette's blue, its orange and a pink: by hue
        // (within 30°) blue and sky blue go with the blue task, orange and brown with the
        // orange one, purple with the pink; indigo stays, and the reserve's violet tops it up.
        assert_eq!(variant_palette(&tasks_scenario(5, &[])), [PALETTE[4], RESERVE[0]]);
        // tasks3's blue (#1f6fc8) takes blue and sky blue only.
        let tasks3 = tasks_scenario(3, &["#c83232", "#28963c", "#1f6fc8"]);
        assert_eq!(variant_palette(&tasks3), [PALETTE[1], PALETTE[2], PALETTE[4], PALETTE[5], RESERVE[0]]);
    }

    #[test]
    fn a_job_whose_tasks_cover_every_hue_still_has_a_variant_colour() {
        let every_hue = ["#ff0000", "#ffaa00", "#aaff00", "#00ff55", "#00ffff", "#0055ff", "#aa00ff", "#ff00aa"];
        let scenario = tasks_scenario(8, &every_hue);
        assert_eq!(variant_palette(&scenario).len(), 1);
        assert_eq!(assign_styles(&scenario).len(), scenario.variants.len());
    }

    #[test]
    fn shades_run_from_light_to_dark_through_the_colour() {
        let blue = PALETTE[0];
        assert_eq!(shade(blue, 4, 9), blue);
        let brightness = |RGBColor(r, g, b): RGBColor| u32::from(r) + u32::from(g) + u32::from(b);
        let shades: Vec<u32> = (0..9).map(|k| brightness(shade(blue, k, 9))).collect();
        assert!(shades.windows(2).all(|w| w[0] > w[1]), "{shades:?}");
    }

    #[test]
    fn styles_repeat_only_after_eighteen() {
        let styles: Vec<VariantStyle> = (0..18).map(|idx| base_style(&PALETTE, idx)).collect();
        for (i, a) in styles.iter().enumerate() {
            assert!(styles[i + 1..].iter().all(|b| b != a), "style {i} repeats");
        }
    }
}
