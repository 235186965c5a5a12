//! A small indexed-colour rasteriser for the GIF and PNG export of a replay: discs, rings,
//! lines, rectangles and a 3×5 digit font, so that no font or system library is needed.

/// The palette, by index; the `C_*` constants name its entries.
pub const PALETTE: [[u8; 3]; 12] = [
    [250, 250, 250], // background
    [252, 252, 247], // arena floor
    [68, 68, 68],    // wall, text
    [214, 39, 40],   // red robot
    [44, 160, 44],   // green robot
    [240, 128, 128], // red puck
    [127, 208, 127], // green puck
    [255, 255, 255], // heading mark, chart floor
    [224, 160, 0],   // avoiding
    [136, 136, 136], // pausing, dashed puck line
    [31, 119, 180],  // approaching
    [225, 225, 225], // grid lines
];
pub const C_BACKGROUND: u8 = 0;
pub const C_FLOOR: u8 = 1;
pub const C_INK: u8 = 2;
pub const C_RED: u8 = 3;
pub const C_GREEN: u8 = 4;
pub const C_PUCK_RED: u8 = 5;
pub const C_PUCK_GREEN: u8 = 6;
pub const C_WHITE: u8 = 7;
pub const C_AVOID: u8 = 8;
pub const C_GREY: u8 = 9;
pub const C_APPROACH: u8 = 10;
pub const C_GRID: u8 = 11;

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

    /// The palette as flat RGB bytes, as the GIF and PNG encoders take it.
    pub fn palette_rgb() -> Vec<u8> {
        PALETTE.iter().flatten().copied().collect()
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

    /// Writes `text` (digits, '/', ' ' and '%'; other characters are blank) with its top
    /// left corner at (x, y), each font pixel `size` pixels wide.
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

/// The 3×5 glyph of `c`, one row per entry, the leftmost column in bit 2.
fn glyph(c: char) -> [u8; 5] {
    match c {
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
    fn digits_differ() {
        let glyphs: Vec<[u8; 5]> = "0123456789".chars().map(glyph).collect();
        for (i, a) in glyphs.iter().enumerate() {
            for b in &glyphs[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }
}
