//! Where things go in a figure: a title strip, a grid of panels and a legend strip below them,
//! computed by pure functions so that the legend lies outside every panel by construction,
//! and the record (`Drawn`) of what a drawing put where, which the tests check the SVG against.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::style::{Dash, VariantStyle};
use super::{font, plot_error};

/// A pixel rectangle, x0 ≤ x < x1 and y0 ≤ y < y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Rect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

#[cfg(test)]
impl Rect {
    pub fn intersects(&self, other: &Rect) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }

    /// Whether (x, y) lies inside, allowing `slack` pixels for line widths.
    pub fn contains(&self, (x, y): (i32, i32), slack: i32) -> bool {
        x >= self.x0 - slack && x <= self.x1 + slack && y >= self.y0 - slack && y <= self.y1 + slack
    }
}

/// The height of the title strip's title line; each line under it, saying what lines, bands
/// and bars are, adds `SUBTITLE_LINE`.
const TITLE_LINE: i32 = 32;
const SUBTITLE_LINE: i32 = 18;
const LEGEND_ROW: i32 = 20;
const LEGEND_PAD: i32 = 8;
const SAMPLE_WIDTH: i32 = 30;
/// A generous width of one character of the legend's 12-pixel font, so that labels never
/// run into the next column.
const CHAR_WIDTH: i32 = 7;
/// Labels up to this many characters set the legend's column width.
const SHORT_LABEL: i32 = 30;

/// How a legend entry shows what it stands for.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Sample {
    /// A line of the given width and dash pattern.
    Line { width: u32, dash: Dash },
    /// A filled box, for bars and bands.
    Swatch,
}

#[derive(Clone, Debug, PartialEq)]
pub(super) struct LegendEntry {
    pub label: String,
    pub colour: RGBColor,
    pub sample: Sample,
}

impl LegendEntry {
    pub fn line(label: impl Into<String>, style: VariantStyle) -> LegendEntry {
        LegendEntry { label: label.into(), colour: style.colour, sample: Sample::Line { width: 2, dash: style.dash } }
    }

    pub fn reference(label: impl Into<String>, colour: RGBColor, width: u32, dash: Dash) -> LegendEntry {
        LegendEntry { label: label.into(), colour, sample: Sample::Line { width, dash } }
    }

    pub fn swatch(label: impl Into<String>, colour: RGBColor) -> LegendEntry {
        LegendEntry { label: label.into(), colour, sample: Sample::Swatch }
    }
}

/// A figure's layout: its size, the title strip, the panels (row by row) and the legend.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Layout {
    pub size: (u32, u32),
    pub title: Rect,
    pub panels: Vec<Rect>,
    pub legend: Option<Rect>,
    /// Each legend entry's sample rectangle; its label follows on the right.
    samples: Vec<Rect>,
}

/// Lays out `rows` × `cols` panels of `panel_height` pixels across `width`, under a title of
/// `subtitle_lines` lines besides the title, and above a legend of `entries` in as many
/// columns as fit (none when there are no entries).
pub(super) fn grid(
    width: u32,
    subtitle_lines: usize,
    (rows, cols): (usize, usize),
    panel_height: u32,
    entries: &[LegendEntry],
) -> Layout {
    let w = width as i32;
    let title = Rect { x0: 0, y0: 0, x1: w, y1: TITLE_LINE + SUBTITLE_LINE * subtitle_lines as i32 + 4 };
    let body_y1 = title.y1 + (rows as u32 * panel_height) as i32;
    let cols = cols.max(1);
    let panel_width = w / cols as i32;
    let panels = (0..rows * cols)
        .map(|i| {
            let (row, col) = ((i / cols) as i32, (i % cols) as i32);
            let y0 = title.y1 + row * panel_height as i32;
            Rect { x0: col * panel_width, y0, x1: (col + 1) * panel_width, y1: y0 + panel_height as i32 }
        })
        .collect();
    // Cells are as wide as the longest short label; a longer label spans several cells, so
    // that one long reference entry does not widen every column.
    let label_width = |e: &LegendEntry| e.label.chars().count() as i32 * CHAR_WIDTH;
    let short = entries.iter().map(label_width).filter(|&w| w <= SHORT_LABEL * CHAR_WIDTH).max();
    let longest = short.or_else(|| entries.iter().map(label_width).max()).unwrap_or(0);
    let cell_width = SAMPLE_WIDTH + 14 + longest;
    let inner = w - 2 * (LEGEND_PAD + 12);
    let cols = (inner / cell_width.max(1)).max(1);
    let spans: Vec<i32> =
        entries.iter().map(|e| ((SAMPLE_WIDTH + 14 + label_width(e)) + cell_width - 1) / cell_width).collect();
    let mut cells = Vec::with_capacity(entries.len());
    let (mut row, mut col) = (0, 0);
    for &span in &spans {
        let span = span.min(cols);
        if col + span > cols {
            (row, col) = (row + 1, 0);
        }
        cells.push((row, col));
        col += span;
    }
    let used_cols = if row == 0 { col } else { cols };
    let legend = (!entries.is_empty()).then(|| {
        let box_width = used_cols * cell_width + 2 * LEGEND_PAD;
        let x0 = ((w - box_width) / 2).max(12);
        let y0 = body_y1 + 6;
        Rect { x0, y0, x1: x0 + box_width, y1: y0 + (row + 1) * LEGEND_ROW + 2 * LEGEND_PAD }
    });
    let samples = match legend {
        Some(legend) => cells
            .iter()
            .map(|&(row, col)| {
                let x0 = legend.x0 + LEGEND_PAD + col * cell_width;
                let y0 = legend.y0 + LEGEND_PAD + row * LEGEND_ROW;
                Rect { x0, y0: y0 + 3, x1: x0 + SAMPLE_WIDTH, y1: y0 + LEGEND_ROW - 3 }
            })
            .collect(),
        None => Vec::new(),
    };
    let height = legend.map_or(body_y1, |r| r.y1) + 8;
    Layout { size: (width, height as u32), title, panels, legend, samples }
}

impl Layout {
    /// The sample rectangle of legend entry `idx`, where its line or swatch is drawn.
    pub fn sample_rect(&self, idx: usize) -> Option<Rect> {
        self.samples.get(idx).copied()
    }
}

/// What a drawing put where, in pixels: the plotting rectangle of every chart in order, with
/// its panel letter, the legend's box with each entry's sample rectangle and label, the
/// centre of each variant's marker in a sweep's first panel, and in a heatmap the centre of
/// every cell (with its panel's index and its value) and every colour scale's bar.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Drawn {
    pub plotting: Vec<Rect>,
    pub letters: Vec<String>,
    pub legend: Option<Rect>,
    pub samples: Vec<(String, Rect)>,
    pub markers: Vec<(String, (i32, i32))>,
    pub cells: Vec<(usize, f64, (i32, i32))>,
    pub scales: Vec<Rect>,
}

impl Drawn {
    /// Notes a chart's plotting area and the letter its caption starts with.
    pub fn chart<DB: DrawingBackend, CT: CoordTranslate>(&mut self, area: &DrawingArea<DB, CT>, letter: String) {
        let (x, y) = area.get_pixel_range();
        self.plotting.push(Rect { x0: x.start, y0: y.start, x1: x.end, y1: y.end });
        self.letters.push(letter);
    }
}

/// The letter of the `idx`-th panel: a … z, then aa, ab, ….
pub(super) fn letter(idx: usize) -> String {
    let alphabet = |i: usize| char::from(b'a' + (i % 26) as u8);
    if idx < 26 { alphabet(idx).to_string() } else { format!("{}{}", alphabet(idx / 26 - 1), alphabet(idx)) }
}

/// The sub-area of `root` covering `rect`.
pub(super) fn area<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rect: Rect) -> DrawingArea<DB, Shift> {
    root.clone().shrink((rect.x0, rect.y0), ((rect.x1 - rect.x0) as u32, (rect.y1 - rect.y0) as u32))
}

/// Writes the figure's title and the line under it that says what is drawn.
pub(super) fn draw_title<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    title: &str,
    subtitle: &[String],
) -> anyhow::Result<()> {
    let strip = area(root, layout.title);
    strip.draw_text(title, &font(18), (14, 8)).map_err(plot_error)?;
    for (idx, line) in subtitle.iter().enumerate() {
        let y = TITLE_LINE + SUBTITLE_LINE * idx as i32;
        strip.draw_text(line, &font(13).color(&RGBColor(70, 70, 70)), (14, y)).map_err(plot_error)?;
    }
    Ok(())
}

/// Draws the legend box of `entries` where `layout` put it, and notes it in `drawn`.
pub(super) fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    entries: &[LegendEntry],
    drawn: &mut Drawn,
) -> anyhow::Result<()> {
    let Some(legend) = layout.legend else { return Ok(()) };
    root.draw(&Rectangle::new([(legend.x0, legend.y0), (legend.x1, legend.y1)], RGBColor(150, 150, 150)))
        .map_err(plot_error)?;
    drawn.legend = Some(legend);
    for (idx, entry) in entries.iter().enumerate() {
        let Some(sample) = layout.sample_rect(idx) else { continue };
        let mid = (sample.y0 + sample.y1) / 2;
        match entry.sample {
            Sample::Line { width, dash: Dash::Solid } => root
                .draw(&PathElement::new(vec![(sample.x0, mid), (sample.x1, mid)], entry.colour.stroke_width(width)))
                .map_err(plot_error)?,
            Sample::Line { width, dash: Dash::Dashed { on, off } } => root
                .draw(&DashedPathElement::new(
                    vec![(sample.x0, mid), (sample.x1, mid)],
                    on,
                    off,
                    entry.colour.stroke_width(width),
                ))
                .map_err(plot_error)?,
            Sample::Swatch => root
                .draw(&Rectangle::new(
                    [(sample.x0 + 4, sample.y0), (sample.x1 - 4, sample.y1)],
                    entry.colour.mix(0.8).filled(),
                ))
                .map_err(plot_error)?,
        }
        root.draw_text(&entry.label, &font(12), (sample.x1 + 8, mid - 7)).map_err(plot_error)?;
        drawn.samples.push((entry.label.clone(), sample));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::output::plot::style::{PALETTE, base_style};

    fn entries(n: usize) -> Vec<LegendEntry> {
        (0..n).map(|i| LegendEntry::line(format!("History{i} red=0.{i}"), base_style(&PALETTE, i))).collect()
    }

    #[test]
    fn the_legend_lies_below_every_panel_and_inside_the_figure() {
        for n in [1, 3, 9, 27, 60] {
            for (rows, cols) in [(2, 3), (1, 1), (9, 3), (2, 2)] {
                let layout = grid(1500, 1, (rows, cols), 300, &entries(n));
                let legend = layout.legend.expect("entries make a legend");
                assert!(layout.panels.iter().all(|p| !p.intersects(&legend)), "{n} entries, {rows}x{cols}");
                assert!(!layout.title.intersects(&legend));
                assert!(legend.x0 >= 0 && legend.x1 <= 1500 && legend.y1 <= layout.size.1 as i32);
                for idx in 0..n {
                    let sample = layout.sample_rect(idx).unwrap();
                    assert!(legend.contains((sample.x0, sample.y0), 0) && legend.contains((sample.x1, sample.y1), 0));
                }
            }
        }
    }

    #[test]
    fn legend_cells_do_not_overlap() {
        let layout = grid(1500, 2, (2, 3), 300, &entries(27));
        let cells: Vec<Rect> = (0..27).map(|i| layout.sample_rect(i).unwrap()).collect();
        for (i, a) in cells.iter().enumerate() {
            // A cell's label, of the longest label's length, ends before the next cell's sample.
            let label_end = a.x1 + 8 + "History26 red=0.26".len() as i32 * CHAR_WIDTH;
            for b in &cells[i + 1..] {
                assert!(!a.intersects(b));
                assert!(!(b.y0 == a.y0 && b.x0 > a.x0 && b.x0 < label_end));
            }
        }
    }

    #[test]
    fn a_long_label_spans_cells_and_reaches_no_further_sample() {
        let mut list = entries(7);
        list.insert(
            3,
            LegendEntry::line("a reference entry whose label is much longer than the others", base_style(&PALETTE, 0)),
        );
        let layout = grid(1500, 1, (2, 3), 300, &list);
        let long = layout.sample_rect(3).unwrap();
        let label_end = long.x1 + 8 + list[3].label.len() as i32 * CHAR_WIDTH;
        for idx in (0..list.len()).filter(|&i| i != 3) {
            let other = layout.sample_rect(idx).unwrap();
            assert!(!(other.y0 == long.y0 && other.x0 > long.x0 && other.x0 < label_end), "entry {idx}");
        }
        assert!(layout.legend.unwrap().x1 >= label_end.min(1500 - 12));
    }

    #[test]
    fn panels_tile_the_body_without_overlap() {
        let layout = grid(1200, 0, (3, 4), 250, &[]);
        assert_eq!(layout.panels.len(), 12);
        assert!(layout.legend.is_none());
        for (i, a) in layout.panels.iter().enumerate() {
            assert!(!a.intersects(&layout.title));
            assert!(layout.panels[i + 1..].iter().all(|b| !a.intersects(b)));
        }
    }

    #[test]
    fn letters_run_on_past_z() {
        assert_eq!([letter(0), letter(25), letter(26), letter(27)], ["a", "z", "aa", "ab"]);
    }
}
