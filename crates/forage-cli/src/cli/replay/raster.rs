//! A small indexed-colour rasteriser for the GIF and PNG export of a replay: discs, rings,
//! lines, rectangles and a 3×5 font of digits, letters (lower case drawn as capitals) and a
//! few signs, so that no font or system library is needed. The palette holds a robot colour
//! and a lighter puck colour for each task (up to 8).

use forage::model::scenario::Rgb;

/// The fixed part of the palette, by index; the `C_*` constants name its entries. Entries 3 to
/// 6 are the first two tasks' robot and puck colours (here the paper's red and green, which
/// `palette_rgb` replaces with the tasks' own); the third task's and later follow the fixed
/// entries, see [`robot_colour`] and [`puck_colour`].
pub const PALETTE: [[u8; 3]; 12] = [
    [250, 250, 250], // background
    [252, 252, 247], // arena floor
    [68, 68, 68],    // wall, text
    [214, 39, 40],   // red robot (task 0)
    [44, 160, 44],   // green robot (task 1)
    [240, 128, 128], // red puck (task 0)
    [127, 208, 127], // green puck (task 1)
    [255, 255, 255], // heading mark, chart floor
    [224, 160, 0],   // avoiding
    [136, 136, 136], // pausing, the two-task chart's puck line
    [31, 119, 180],  // approaching
    [225, 225, 225], // grid lines
];
pub const C_BACKGROUND: u8 = 0;
pub const C_FLOOR: u8 = 1;
pub const C_INK: u8 = 2;
pub const C_WHITE: u8 = 7;
pub const C_AVOID: u8 = 8;
pub const C_GREY: u8 = 9;
pub const C_APPROACH: u8 = 10;
pub const C_GRID: u8 = 11;

/// The palette index of task `task`'s robots.
pub fn robot_colour(task: usize) -> u8 {
    if task < 2 { 3 + task as u8 } else { PALETTE.len() as u8 + 2 * (task as u8 - 2) }
}

/// The palette index of task `task`'s pucks.
pub fn puck_colour(task: usize) -> u8 {
    if task < 2 { 5 + task as u8 } else { PALETTE.len() as u8 + 2 * (task as u8 - 2) + 1 }
}

/// The colours a task of colour `colour` is drawn in: its robots' and its pucks'. The two
/// colours of two-task scenarios (`#c83232`, `#28963c`) keep the replay's own red and green
/// (and their puck shades, as the browser viewer draws them); any other colour is used as it
/// is, its pucks half-way to white.
pub fn task_rgb(colour: Rgb) -> ([u8; 3], [u8; 3]) {
    match colour {
        Rgb(200, 50, 50) => (PALETTE[3], PALETTE[5]),
        Rgb(40, 150, 60) => (PALETTE[4], PALETTE[6]),
        Rgb(r, g, b) => ([r, g, b], [r, g, b].map(|c| (u16::from(c) + 255).div_ceil(2) as u8)),
    }
}

/// The palette for tasks of colours `tasks` (at most 8), as flat RGB bytes as the GIF and
/// PNG encoders take it: the fixed entries, then two for each task past the second.
pub fn palette_rgb(tasks: &[Rgb]) -> Vec<u8> {
    let mut palette = PALETTE.to_vec();
    for (task, &colour) in tasks.iter().enumerate() {
        let (robot, puck) = task_rgb(colour);
        if task < 2 {
            palette[robot_colour(task) as usize] = robot;
            palette[puck_colour(task) as usize] = puck;
        } else {
            palette.extend([robot, puck]);
        }
    }
    palette.into_iter().flatten().collect()
}

/// An image of palette indices, row-major.
pub struct Canvas {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<u8>,
}

impl Canvas {
    pub fn new(width: usize, height: usize, colour: u8) -> Canvas {
        Canvas { width, height, pixels: vec![colour; width * height] }
    }

    pub fn set(&mut self, x: i64, y: i64, colour: u8) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = colour;
        }
    }

    pub fn fill_rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, colour: u8) {
        for y in y0.round() as i64..y1.round() as i64 {
            for x in x0.round() as i64..x1.round() as i64 {
                self.set(x, y, colour);
            }
        }
    }

    /// Fills the pixels whose centres lie within `r` of (cx, cy).
    pub fn fill_disc(&mut self, cx: f64, cy: f64, r: f64, colour: u8) {
        self.ring(cx, cy, 0.0, r, colour);
    }

    /// Fills the pixels whose centres lie between `r_in` and `r_out` of (cx, cy).
    pub fn ring(&mut self, cx: f64, cy: f64, r_in: f64, r_out: f64, colour: u8) {
        let (in2, out2) = (r_in * r_in, r_out * r_out);
        for y in (cy - r_out).floor() as i64..=(cy + r_out).ceil() as i64 {
            for x in (cx - r_out).floor() as i64..=(cx + r_out).ceil() as i64 {
                let d2 = (x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2);
                if d2 <= out2 && d2 >= in2 {
                    self.set(x, y, colour);
                }
            }
        }
    }

    /// A line `width` pixels wide, drawn as a row of small discs.
    pub fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, width: f64, colour: u8) {
        let n = ((x1 - x0).hypot(y1 - y0) * 2.0).ceil().max(1.0) as usize;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
            if width <= 1.0 {
                self.set(x.floor() as i64, y.floor() as i64, colour);
            } else {
                self.fill_disc(x, y, width / 2.0, colour);
            }
        }
    }

    /// A line as `line` draws it, in dashes `dash` pixels long with gaps as long, counted
    /// from `phase` pixels before its start (so that consecutive segments continue the pattern).
    #[allow(clippy::too_many_arguments)]
    pub fn dashed_line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, width: f64, dash: f64, phase: f64, colour: u8) {
        let length = (x1 - x0).hypot(y1 - y0);
        let n = (length * 2.0).ceil().max(1.0) as usize;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            if ((phase + t * length) / dash).floor() as i64 % 2 != 0 {
                continue;
            }
            let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
            if width <= 1.0 {
                self.set(x.floor() as i64, y.floor() as i64, colour);
            } else {
                self.fill_disc(x, y, width / 2.0, colour);
            }
        }
    }

    /// Writes `text` (digits, letters, ' ', '/', '%', '-', '_', '.', ':'; other characters are
    /// blank) with its top left corner at (x, y), each font pixel `size` pixels wide; a
    /// character takes 4 font pixels across, 5 down.
    pub fn text(&mut self, x: f64, y: f64, size: f64, text: &str, colour: u8) {
        for (i, c) in text.chars().enumerate() {
            let glyph = glyph(c);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..3 {
                    if bits >> (2 - col) & 1 == 1 {
                        let gx = x + (i as f64 * 4.0 + col as f64) * size;
                        let gy = y + row as f64 * size;
                        self.fill_rect(gx, gy, gx + size, gy + size, colour);
                    }
                }
            }
        }
    }
}

/// The 3×5 glyph of `c`, one row per entry, the leftmost column in bit 2. Letters are
/// capitals whatever their case (a task's name and the counters' labels need no more).
fn glyph(c: char) -> [u8; 5] {
    match c.to_ascii_uppercase() {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 3, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '/' => [1, 1, 2, 4, 4],
        '%' => [5, 1, 2, 4, 5],
        '-' => [0, 0, 7, 0, 0],
        '_' => [0, 0, 0, 0, 7],
        '.' => [0, 0, 0, 0, 2],
        ':' => [0, 2, 0, 2, 0],
        'A' => [2, 5, 7, 5, 5],
        'B' => [6, 5, 6, 5, 6],
        'C' => [3, 4, 4, 4, 3],
        'D' => [6, 5, 5, 5, 6],
        'E' => [7, 4, 6, 4, 7],
        'F' => [7, 4, 6, 4, 4],
        'G' => [3, 4, 5, 5, 3],
        'H' => [5, 5, 7, 5, 5],
        'I' => [7, 2, 2, 2, 7],
        'J' => [1, 1, 1, 5, 2],
        'K' => [5, 5, 6, 5, 5],
        'L' => [4, 4, 4, 4, 7],
        'M' => [5, 7, 7, 5, 5],
        'N' => [6, 5, 5, 5, 5],
        'O' => [2, 5, 5, 5, 2],
        'P' => [6, 5, 6, 4, 4],
        'Q' => [2, 5, 5, 6, 3],
        'R' => [6, 5, 6, 5, 5],
        'S' => [3, 4, 2, 1, 6],
        'T' => [7, 2, 2, 2, 2],
        'U' => [5, 5, 5, 5, 7],
        'V' => [5, 5, 5, 5, 2],
        'W' => [5, 5, 7, 7, 5],
        'X' => [5, 5, 2, 5, 5],
        'Y' => [5, 5, 2, 2, 2],
        'Z' => [7, 1, 2, 4, 7],
        _ => [0; 5],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_disc_covers_about_its_area_and_stays_inside() {
        let mut c = Canvas::new(40, 40, 0);
        c.fill_disc(20.0, 20.0, 10.0, 1);
        let filled = c.pixels.iter().filter(|&&p| p == 1).count() as f64;
        assert!((filled - std::f64::consts::PI * 100.0).abs() < 20.0, "{filled}");
        // Drawing off the canvas is clipped, never a panic.
        c.fill_disc(-5.0, 45.0, 8.0, 2);
        c.line(-10.0, -10.0, 50.0, 50.0, 3.0, 2);
        c.text(35.0, 35.0, 2.0, "123", 2);
    }

    #[test]
    fn the_palette_has_a_robot_and_a_puck_colour_per_task() {
        let two = [Rgb(200, 50, 50), Rgb(40, 150, 60)];
        // The two tasks of two-task scenarios keep the fixed palette exactly.
        assert_eq!(palette_rgb(&two), PALETTE.iter().flatten().copied().collect::<Vec<_>>());
        let eight: Vec<Rgb> = (0..8).map(|t| Rgb(10 * t, 200 - 10 * t, 30)).collect();
        let palette = palette_rgb(&eight);
        assert_eq!(palette.len(), 3 * (PALETTE.len() + 12));
        let mut indices: Vec<u8> = (0..8).flat_map(|t| [robot_colour(t), puck_colour(t)]).collect();
        for (t, colour) in eight.iter().enumerate() {
            let at = |idx: u8| &palette[3 * idx as usize..3 * idx as usize + 3];
            assert_eq!(at(robot_colour(t)), [colour.0, colour.1, colour.2], "task {t}");
            assert!(at(puck_colour(t)).iter().zip(at(robot_colour(t))).all(|(p, r)| p >= r), "task {t}: pucks lighter");
        }
        indices.sort_unstable();
        indices.dedup();
        assert_eq!(indices.len(), 16, "every task has its own two entries");
        assert!(
            indices
                .iter()
                .all(|&i| ![C_BACKGROUND, C_FLOOR, C_INK, C_WHITE, C_AVOID, C_GREY, C_APPROACH, C_GRID].contains(&i))
        );
    }

    #[test]
    fn a_dashed_line_leaves_gaps() {
        let mut c = Canvas::new(40, 3, 0);
        c.dashed_line(0.0, 1.0, 40.0, 1.0, 1.0, 4.0, 0.0, 1);
        let row: Vec<u8> = c.pixels[40..80].to_vec();
        assert_eq!(&row[..8], [1, 1, 1, 1, 0, 0, 0, 0]);
        assert_eq!(row.iter().filter(|&&p| p == 1).count(), 20);
    }

    /// Every character the font draws has a glyph of its own (O is not 0, S not 5, I not 1, …),
    /// and a letter looks the same in either case.
    #[test]
    fn glyphs_differ() {
        let drawn = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ/%-_.:";
        let glyphs: Vec<(char, [u8; 5])> = drawn.chars().map(|c| (c, glyph(c))).collect();
        for (i, (c, a)) in glyphs.iter().enumerate() {
            assert_ne!(*a, [0; 5], "{c} is blank");
            for (d, b) in &glyphs[i + 1..] {
                assert_ne!(a, b, "{c} and {d}");
            }
        }
        assert!(('a'..='z').all(|c| glyph(c) == glyph(c.to_ascii_uppercase())));
        assert_eq!(glyph(' '), [0; 5]);
    }
}
