//! `forage view DIR`: the replay page `replay.html` (the template in `assets/replay.html` with
//! the recording inlined, so it opens from disk with no network), and the same view rendered
//! to an animated GIF or PNG frames.

use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use forage::TaskIdx;
use forage::record::Behaviour;

use super::decode::Decoded;
use super::raster::{self, Canvas, puck_colour, robot_colour};
use super::record::RecordingFile;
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
    // The page, and a GIF or frames written into the folder, are forage's: a later job into
    // this folder removes them with the rest.
    output::claim(&args.dir, std::slice::from_ref(&html))?;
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
        output::claim(&args.dir, std::slice::from_ref(path))?;
        println!("gif: {} ({} frames)", path.display(), picked.len());
    }
    if let Some(dir) = &args.frames {
        fs::create_dir_all(dir).map_err(|e| UsageError(format!("cannot create folder {}: {e}", dir.display())))?;
        let mut renderer = Renderer::new(&file, &decoded)?;
        let mut written = Vec::with_capacity(picked.len());
        for (i, &frame_idx) in picked.iter().enumerate() {
            let canvas = renderer.render(frame_idx);
            let path = output::write_atomic(dir, &format!("frame-{i:05}.png"), |w| {
                let mut encoder = png::Encoder::new(w, canvas.width as u32, canvas.height as u32);
                encoder.set_color(png::ColorType::Indexed);
                encoder.set_depth(png::BitDepth::Eight);
                encoder.set_palette(raster::palette_rgb(&file.task_colours()));
                let mut writer = encoder.write_header()?;
                writer.write_image_data(&canvas.pixels)?;
                writer.finish()?;
                Ok(())
            })?;
            written.push(path);
        }
        output::claim(&args.dir, &written)?;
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
    // A temporary name as every output's (`.NAME.tmp`), which an output folder knows as forage's.
    let name = path.file_name().map_or_else(|| "replay.gif".into(), |n| n.to_string_lossy().into_owned());
    let temp = path.with_file_name(format!(".{name}.tmp"));
    let result = (|| -> Result<()> {
        let out = File::create(&temp).map_err(|e| UsageError(format!("cannot create {}: {e}", temp.display())))?;
        let mut renderer = Renderer::new(file, decoded)?;
        let palette = raster::palette_rgb(&file.task_colours());
        let mut encoder = gif::Encoder::new(BufWriter::new(out), WIDTH as u16, HEIGHT as u16, &palette)?;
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
    /// Each task's cumulative foraged pucks and switches to it, per step: the counters under
    /// the chart.
    counters: Vec<(Vec<f64>, Vec<f64>)>,
    decoded: &'a Decoded,
    pucks: Vec<Option<(f64, f64, TaskIdx)>>,
    next_event: usize,
    chart: Canvas,
}

const CHART_X: f64 = ARENA_PX as f64 + 16.0;
const CHART_Y: f64 = 16.0;
const CHART_W: f64 = SIDE_PX as f64 - 32.0;
const CHART_H: f64 = 200.0;
/// The counters' first row, and the height they share below it.
const COUNTERS_Y: f64 = CHART_Y + CHART_H + 60.0;
const COUNTERS_H: f64 = HEIGHT as f64 - COUNTERS_Y - 20.0;

impl<'a> Renderer<'a> {
    fn new(file: &'a RecordingFile, decoded: &'a Decoded) -> Result<Renderer<'a>, UsageError> {
        let mut chart = Canvas::new(WIDTH, HEIGHT, raster::C_BACKGROUND);
        chart.fill_rect(CHART_X, CHART_Y, CHART_X + CHART_W, CHART_Y + CHART_H, raster::C_WHITE);
        for v in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let y = CHART_Y + (1.0 - v) * CHART_H;
            chart.line(CHART_X, y, CHART_X + CHART_W, y, 1.0, raster::C_GRID);
        }
        let m = &file.measures;
        let names: Vec<&str> = file.tasks.iter().map(|t| t.name.as_str()).collect();
        let counters = names
            .iter()
            .map(|name| Ok((m.column(&format!("foraged_{name}"))?, m.column(&format!("switches_to_{name}"))?)))
            .collect::<Result<Vec<_>, UsageError>>()?;
        let total = file.total_steps.max(1) as f64;
        let n_robots = file.robots.max(1) as f64;
        let point = |step: usize, v: f64| (CHART_X + step as f64 / total * CHART_W, CHART_Y + (1.0 - v) * CHART_H);
        // Two tasks: the first task's robot share against its puck share (the second's are
        // their mirror images). More: each task's robot share, and its puck share dashed.
        let shown = if names.len() == 2 { &names[..1] } else { &names[..] };
        let dashed = names.len() > 2;
        let mut lines = Vec::new(); // (values, divisor, width, colour, dashed), drawn in order
        for (task, name) in shown.iter().enumerate() {
            let colour = if dashed { robot_colour(task) } else { raster::C_GREY };
            lines.push((m.column(&format!("{name}_puck_fraction"))?, 1.0, 1.0, colour, dashed));
        }
        for (task, name) in shown.iter().enumerate() {
            lines.push((m.column(&format!("{name}_robots"))?, n_robots, 2.0, robot_colour(task), false));
        }
        for (values, divisor, width, colour, dashed) in lines {
            let mut travelled = 0.0;
            for step in 1..values.len() {
                let (x0, y0) = point(step - 1, values[step - 1] / divisor);
                let (x1, y1) = point(step, values[step] / divisor);
                if dashed {
                    chart.dashed_line(x0, y0, x1, y1, width, 4.0, travelled, colour);
                    travelled += (x1 - x0).hypot(y1 - y0);
                } else {
                    chart.line(x0, y0, x1, y1, width, colour);
                }
            }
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
            let fill = puck_colour(colour.index());
            c.fill_rect(sx - puck_px / 2.0, sy - puck_px / 2.0, sx + puck_px / 2.0, sy + puck_px / 2.0, fill);
        }
        let radius = (file.robot_radius_m * px).max(1.5);
        for robot in &self.decoded.frames[frame_idx] {
            let (sx, sy) = screen(robot.x_m, robot.y_m);
            c.fill_disc(sx, sy, radius, robot_colour(robot.task.index()));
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
        // Counters below the chart: step, then foraged and switches by task, one row each.
        let s = step as usize;
        let x = CHART_X;
        c.text(x, CHART_Y + CHART_H + 16.0, 4.0, &format!("{step}/{}", file.total_steps), raster::C_INK);
        let row_h = (COUNTERS_H / self.counters.len() as f64).min(40.0);
        for (task, (foraged, switches)) in self.counters.iter().enumerate() {
            let y = COUNTERS_Y + task as f64 * row_h;
            c.fill_disc(x + 8.0, y + 8.0, 8.0, robot_colour(task));
            c.text(x + 28.0, y, 3.0, &format!("{}", foraged[s]), raster::C_INK);
            c.text(x + 150.0, y, 3.0, &format!("{}", switches[s]), raster::C_INK);
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::replay::record::{self, tests::n_task_recording};

    /// An 8-task recording exports to a GIF whose palette holds each task's robot and puck
    /// colour, and whose first frame shows a puck of every task and a counter row per task.
    #[test]
    fn an_eight_task_replay_exports_to_a_gif() {
        let (s, unit, recording) = n_task_recording(8, 5);
        let file = record::encode(&s, unit, &recording);
        let decoded = file.decode().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("replay.gif");
        let picked: Vec<usize> = (0..file.frame_steps.len()).step_by(4).collect();
        write_gif(&path, &file, &decoded, &picked, 4).unwrap();

        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::Indexed);
        let mut gif = options.read_info(File::open(&path).unwrap()).unwrap();
        assert_eq!((gif.width() as usize, gif.height() as usize), (WIDTH, HEIGHT));
        let palette = gif.global_palette().unwrap().to_vec();
        let rgb = |idx: u8| palette[3 * idx as usize..3 * idx as usize + 3].to_vec();
        for (task, t) in s.tasks.iter().enumerate() {
            let (robot, puck) = raster::task_rgb(t.colour);
            assert_eq!(
                (rgb(robot_colour(task)), rgb(puck_colour(task))),
                (robot.to_vec(), puck.to_vec()),
                "{}",
                t.name
            );
        }
        let first = gif.read_next_frame().unwrap().unwrap().buffer.to_vec();
        for task in 0..8 {
            assert!(first.contains(&puck_colour(task)), "a puck of task {task}");
            assert!(first.contains(&robot_colour(task)), "task {task}'s counter row");
        }
        let mut frames = 1;
        while gif.read_next_frame().unwrap().is_some() {
            frames += 1;
        }
        assert_eq!(frames, picked.len());
    }
}
