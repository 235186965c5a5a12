//! The colours and line styles of a job's figures: red and green belong to the two tasks and
//! nothing else; each variant gets one style, assigned once per job by `assign_styles`, and
//! every figure of the job draws that variant with it.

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

/// The style of every variant of `scenario`, by index. A variant made by a sweep takes the
/// palette colour of its base variant, shaded from light (first swept value) to dark (last),
/// so that the figures show both the policy and the order of the values; any other variant
/// takes the palette colour of its index. Past the palette's six colours the dash pattern
/// changes, so styles repeat only after eighteen bases or variants.
pub(super) fn assign_styles(scenario: &Scenario) -> Vec<VariantStyle> {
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
                let base = base_style(base_idx);
                VariantStyle { colour: shade(base.colour, rank(point), n_values), dash: base.dash }
            }
            None => base_style(idx),
        })
        .collect()
}

/// The style of the `idx`-th base variant of a sweep (or of the `idx`-th variant otherwise).
pub(super) fn base_style(idx: usize) -> VariantStyle {
    VariantStyle { colour: PALETTE[idx % PALETTE.len()], dash: DASHES[(idx / PALETTE.len()) % DASHES.len()] }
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
#[cfg(test)]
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

    /// The angular distance between two hues, in degrees.
    fn hue_distance(a: f64, b: f64) -> f64 {
        let d = (a - b).rem_euclid(360.0);
        d.min(360.0 - d)
    }

    #[test]
    fn no_palette_colour_or_shade_looks_like_a_task() {
        let (red, green) = (hue(TASK_RED), hue(TASK_GREEN));
        for colour in PALETTE {
            for rank in 0..9 {
                let c = shade(colour, rank, 9);
                assert_ne!(c, TASK_RED);
                assert_ne!(c, TASK_GREEN);
                assert!(hue_distance(hue(c), red) > 25.0, "{} is too close to red", hex(c));
                assert!(hue_distance(hue(c), green) > 25.0, "{} is too close to green", hex(c));
            }
        }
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
        let styles: Vec<VariantStyle> = (0..18).map(base_style).collect();
        for (i, a) in styles.iter().enumerate() {
            assert!(styles[i + 1..].iter().all(|b| b != a), "style {i} repeats");
        }
    }
}
