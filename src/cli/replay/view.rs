//! `forage view DIR`: the replay page `replay.html` (the template in `assets/replay.html` with
//! the recording inlined, so it opens from disk with no network), and the same view rendered
//! to an animated GIF or PNG frames.

use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use forage::TaskIdx;
use forage::record::Behaviour;

use super::raster::{self, Canvas};
use super::record::{Decoded, RecordingFile};
use crate::cli::UsageError;
use crate::cli::args::ViewArgs;
use crate::cli::output::{self, REPLAY_FILE};

const TEMPLATE: &str = include_str!("../../../assets/replay.html");
const DATA_MARK: &str = "__FORAGE_DATA__";

/// The most frames `--gif` and `--frames` draw when no `--stride` is given.
const DEFAULT_MAX_FRAMES: u64 = 300;

pub fn execute_view(args: &ViewArgs) -> Result<()> {
    let file = RecordingFile::read(&args.dir)?;
    let html = write_html(&args.dir, &file)?;
    // The page is forage's: a later job into this folder removes it with the rest.
    let mut listed = output::read_manifest(&args.dir);
    if !listed.is_empty() && !listed.iter().any(|n| n == REPLAY_FILE) {
        listed.push(REPLAY_FILE.to_string());
        output::write_manifest(&args.dir, &listed)?;
    }
    println!("replay: {}", html.display());
    if args.gif.is_none() && args.frames.is_none() {
        return Ok(());
    }
    let decoded = file.decode()?;
    let n_frames = file.frame_steps.len() as u64;
    let stride = args.stride.unwrap_or_else(|| n_frames.div_ceil(DEFAULT_MAX_FRAMES).max(1));
    let picked: Vec<usize> = (0..n_frames).step_by(stride as usize).map(|f| f as usize).collect();
    if let Some(path) = &args.gif {
        write_gif(path, &file, &decoded, &picked, args.delay)?;
        println!("gif: {} ({} frames)", path.display(), picked.len());
    }
    if let Some(dir) = &args.frames {
        fs::create_dir_all(dir).map_err(|e| UsageError(format!("cannot create folder {}: {e}", dir.display())))?;
        let mut renderer = Renderer::new(&file, &decoded)?;
        for (i, &frame_idx) in picked.iter().enumerate() {
            let canvas = renderer.render(frame_idx);
            output::write_atomic(dir, &format!("frame-{i:05}.png"), |w| {
                let mut encoder = png::Encoder::new(w, canvas.width as u32, canvas.height as u32);
                encoder.set_color(png::ColorType::Indexed);
                encoder.set_depth(png::BitDepth::Eight);
                encoder.set_palette(Canvas::palette_rgb());
                let mut writer = encoder.write_header()?;
                writer.write_image_data(&canvas.pixels)?;
                writer.finish()?;
                Ok(())
            })?;
        }
        println!("frames: {} ({} PNG files)", dir.display(), picked.len());
    }
    Ok(())
}

/// Writes `dir/replay.html` for `file`; returns its path.
pub fn write_html(dir: &Path, file: &RecordingFile) -> Result<PathBuf> {
    // Inside a script element only `</` could end it early; `<\/` means the same in JSON.
    let json = serde_json::to_string(file)?.replace("</", "<\\/");
    let (head, tail) = TEMPLATE.split_once(DATA_MARK).context("the replay template lacks its data mark")?;
    output::write_atomic(dir, REPLAY_FILE, |w| {
        use std::io::Write;
        w.write_all(head.as_bytes())?;
        w.write_all(json.as_bytes())?;
        Ok(w.write_all(tail.as_bytes())?)
    })
}

fn write_gif(path: &Path, file: &RecordingFile, decoded: &Decoded, picked: &[usize], delay: u16) -> Result<()> {
    let temp = path.with_extension("gif.tmp");
    let result = (|| -> Result<()> {
        let out = File::create(&temp).map_err(|e| UsageError(format!("cannot create {}: {e}", temp.display())))?;
        let mut renderer = Renderer::new(file, decoded)?;
        let mut encoder = gif::Encoder::new(BufWriter::new(out), WIDTH as u16, HEIGHT as u16, &Canvas::palette_rgb())?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        for &frame_idx in picked {
            let canvas = renderer.render(frame_idx);
            let mut frame = gif::Frame::from_indexed_pixels(WIDTH as u16, HEIGHT as u16, canvas.pixels, None);
            frame.delay = delay;
            encoder.write_frame(&frame)?;
        }
        let writer = encoder.into_inner()?;
        writer.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&temp);
        return Err(e.context(format!("cannot write {}", path.display())));
    }
    fs::rename(&temp, path).with_context(|| format!("cannot move {} into place", path.display()))
}

const ARENA_PX: usize = 480;
const SIDE_PX: usize = 320;
const WIDTH: usize = ARENA_PX + SIDE_PX;
const HEIGHT: usize = ARENA_PX;

/// Draws frames in order, keeping the pucks' state between them.
struct Renderer<'a> {
    file: &'a RecordingFile,
    /// Cumulative foraged pucks and switches by colour, per step: the counters under the chart.
    counters: [[Vec<f64>; 2]; 2],
    decoded: &'a Decoded,
    pucks: Vec<Option<(f64, f64, TaskIdx)>>,
    next_event: usize,
    chart: Canvas,
}

const CHART_X: f64 = ARENA_PX as f64 + 16.0;
const CHART_Y: f64 = 16.0;
const CHART_W: f64 = SIDE_PX as f64 - 32.0;
const CHART_H: f64 = 200.0;

impl<'a> Renderer<'a> {
    fn new(file: &'a RecordingFile, decoded: &'a Decoded) -> Result<Renderer<'a>, UsageError> {
        let mut chart = Canvas::new(WIDTH, HEIGHT, raster::C_BACKGROUND);
        chart.fill_rect(CHART_X, CHART_Y, CHART_X + CHART_W, CHART_Y + CHART_H, raster::C_WHITE);
        for v in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let y = CHART_Y + (1.0 - v) * CHART_H;
            chart.line(CHART_X, y, CHART_X + CHART_W, y, 1.0, raster::C_GRID);
        }
        let m = &file.measures;
        let red_puck_fraction = m.column("red_puck_fraction")?;
        let red_robots = m.column("red_robots")?;
        let counters = [
            [m.column("foraged_red")?, m.column("switches_to_red")?],
            [m.column("foraged_green")?, m.column("switches_to_green")?],
        ];
        let total = file.total_steps.max(1) as f64;
        let n_robots = file.robots.max(1) as f64;
        let point = |step: usize, v: f64| (CHART_X + step as f64 / total * CHART_W, CHART_Y + (1.0 - v) * CHART_H);
        for step in 1..red_puck_fraction.len() {
            let (x0, y0) = point(step - 1, red_puck_fraction[step - 1]);
            let (x1, y1) = point(step, red_puck_fraction[step]);
            chart.line(x0, y0, x1, y1, 1.0, raster::C_GREY);
            let (x0, y0) = point(step - 1, red_robots[step - 1] / n_robots);
            let (x1, y1) = point(step, red_robots[step] / n_robots);
            chart.line(x0, y0, x1, y1, 2.0, raster::C_RED);
        }
        Ok(Renderer { file, counters, decoded, pucks: vec![None; file.pucks], next_event: 0, chart })
    }

    fn render(&mut self, frame_idx: usize) -> Canvas {
        let file = self.file;
        let step = file.frame_steps[frame_idx];
        let events = &self.decoded.pucks;
        while self.next_event < events.len() && events[self.next_event].step <= step {
            let e = &events[self.next_event];
            self.pucks[e.puck_idx] = e.present.then_some((e.x_m, e.y_m, e.colour));
            self.next_event += 1;
        }

        let mut c = Canvas { width: WIDTH, height: HEIGHT, pixels: self.chart.pixels.clone() };
        let centre = ARENA_PX as f64 / 2.0;
        let px = (ARENA_PX as f64 - 8.0) / (2.0 * file.arena_radius_m);
        let screen = |x: f64, y: f64| (centre + x * px, centre - y * px);
        c.fill_disc(centre, centre, file.arena_radius_m * px + 2.0, raster::C_INK);
        c.fill_disc(centre, centre, file.arena_radius_m * px, raster::C_FLOOR);
        let puck_px = (0.08 * px).max(3.0);
        for &(x, y, colour) in self.pucks.iter().flatten() {
            let (sx, sy) = screen(x, y);
            let fill = if colour == TaskIdx::RED { raster::C_PUCK_RED } else { raster::C_PUCK_GREEN };
            c.fill_rect(sx - puck_px / 2.0, sy - puck_px / 2.0, sx + puck_px / 2.0, sy + puck_px / 2.0, fill);
        }
        let radius = (file.robot_radius_m * px).max(1.5);
        for robot in &self.decoded.frames[frame_idx] {
            let (sx, sy) = screen(robot.x_m, robot.y_m);
            let fill = if robot.task == TaskIdx::RED { raster::C_RED } else { raster::C_GREEN };
            c.fill_disc(sx, sy, radius, fill);
            if radius >= 3.0 {
                let ring = match robot.behaviour {
                    Behaviour::Pause => Some(raster::C_GREY),
                    Behaviour::Avoid => Some(raster::C_AVOID),
                    Behaviour::Grip => Some(raster::C_INK),
                    Behaviour::Approach => Some(raster::C_APPROACH),
                    Behaviour::Start | Behaviour::Wander => None,
                };
                if let Some(ring) = ring {
                    c.ring(sx, sy, radius - 1.5, radius, ring);
                }
                let (dx, dy) = (robot.heading_rad.cos(), -robot.heading_rad.sin());
                c.line(sx, sy, sx + dx * radius, sy + dy * radius, (radius / 3.0).max(1.0), raster::C_WHITE);
            }
        }

        let cursor = CHART_X + step as f64 / file.total_steps.max(1) as f64 * CHART_W;
        c.line(cursor, CHART_Y, cursor, CHART_Y + CHART_H, 1.0, raster::C_INK);
        // Counters below the chart: step, then foraged and switches by colour.
        let s = step as usize;
        let x = CHART_X;
        c.text(x, CHART_Y + CHART_H + 16.0, 4.0, &format!("{step}/{}", file.total_steps), raster::C_INK);
        let rows = [
            (raster::C_RED, self.counters[0][0][s], self.counters[0][1][s]),
            (raster::C_GREEN, self.counters[1][0][s], self.counters[1][1][s]),
        ];
        for (i, (colour, foraged, switches)) in rows.into_iter().enumerate() {
            let y = CHART_Y + CHART_H + 60.0 + i as f64 * 40.0;
            c.fill_disc(x + 8.0, y + 8.0, 8.0, colour);
            c.text(x + 28.0, y, 3.0, &format!("{foraged}"), raster::C_INK);
            c.text(x + 150.0, y, 3.0, &format!("{switches}"), raster::C_INK);
        }
        c
    }
}
