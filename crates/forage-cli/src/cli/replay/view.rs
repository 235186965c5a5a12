//! `forage view DIR`: the replay page `replay.html` (the template in `assets/replay.html` with
//! the recording inlined, so it opens from disk with no network), and the same view rendered
//! to an animated GIF or PNG frames. In a run with robot events, removed robots and robots not
//! yet added are not drawn, failed ones are grey bodies, and the chart marks each event.

use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use forage::TaskIdx;
use forage::record::{Behaviour, Status};

use super::decode::Decoded;
use super::raster::{self, Canvas, puck_colour, robot_colour};
use super::record::RecordingFile;
use crate::cli::UsageError;
use crate::cli::args::{Size, ViewArgs};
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
    let size = args.size.unwrap_or(Size::DEFAULT);
    let n_frames = file.frame_steps.len() as u64;
    let stride = args.stride.unwrap_or_else(|| n_frames.div_ceil(DEFAULT_MAX_FRAMES).max(1));
    let picked: Vec<usize> = (0..n_frames).step_by(stride as usize).map(|f| f as usize).collect();
    if let Some(path) = &args.gif {
        write_gif(path, &file, &decoded, &picked, args.delay, size)?;
        output::claim(&args.dir, std::slice::from_ref(path))?;
        println!("gif: {} ({} frames)", path.display(), picked.len());
    }
    if let Some(dir) = &args.frames {
        fs::create_dir_all(dir).map_err(|e| UsageError(format!("cannot create folder {}: {e}", dir.display())))?;
        let mut renderer = Renderer::new(&file, &decoded, size)?;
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

fn write_gif(
    path: &Path,
    file: &RecordingFile,
    decoded: &Decoded,
    picked: &[usize],
    delay: u16,
    size: Size,
) -> Result<()> {
    // A temporary name as every output's (`.NAME.tmp`), which an output folder knows as forage's.
    let name = path.file_name().map_or_else(|| "replay.gif".into(), |n| n.to_string_lossy().into_owned());
    let temp = path.with_file_name(format!(".{name}.tmp"));
    let result = (|| -> Result<()> {
        let out = File::create(&temp).map_err(|e| UsageError(format!("cannot create {}: {e}", temp.display())))?;
        let mut renderer = Renderer::new(file, decoded, size)?;
        let palette = raster::palette_rgb(&file.task_colours());
        // `Size` holds at most `Size::MAX_SIDE` a side, which a GIF's 16-bit sides hold.
        let (width, height) = (size.width as u16, size.height as u16);
        let mut encoder = gif::Encoder::new(BufWriter::new(out), width, height, &palette)?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        for &frame_idx in picked {
            let canvas = renderer.render(frame_idx);
            let mut frame = gif::Frame::from_indexed_pixels(width, height, canvas.pixels, None);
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

/// Where everything goes in an image of a given size. The arena is a square of the image's
/// height (at most 60 % of its width) on the left; the chart and the counters share the rest,
/// laid out as in the default 800×480 image and scaled with the arena, so that robots, lines
/// and text grow with the image.
#[derive(Clone, Copy, Debug)]
struct Layout {
    size: Size,
    arena_px: f64,
    /// The arena's side over the default's (480 px).
    scale: f64,
    chart_x: f64,
    chart_y: f64,
    chart_w: f64,
    chart_h: f64,
    /// The step counter's top, and the first task row's.
    step_y: f64,
    counters_y: f64,
    /// The height the task rows share.
    counters_h: f64,
    /// A font pixel's side in the counters' numbers, the step's, and the labels, whole pixels
    /// so that every glyph is drawn alike.
    number_px: f64,
    step_px: f64,
    label_px: f64,
}

impl Layout {
    fn new(size: Size) -> Layout {
        let (width, height) = (size.width as f64, size.height as f64);
        let arena_px = height.min(0.6 * width);
        let k = arena_px / 480.0;
        let font = |px: f64| (px * k).floor().max(1.0);
        let (chart_x, chart_y, chart_h) = (arena_px + 16.0 * k, 16.0 * k, 200.0 * k);
        let counters_y = chart_y + chart_h + 60.0 * k;
        Layout {
            size,
            arena_px,
            scale: k,
            chart_x,
            chart_y,
            chart_w: width - arena_px - 32.0 * k,
            chart_h,
            step_y: chart_y + chart_h + 12.0 * k,
            counters_y,
            counters_h: height - counters_y - 20.0 * k,
            number_px: font(3.0),
            step_px: font(4.0),
            label_px: font(2.0),
        }
    }

    /// The counters' columns, from the chart's left: the task's disc, its name, foraged and
    /// switches.
    fn columns(&self) -> [f64; 4] {
        [8.0, 24.0, 100.0, 190.0].map(|x| self.chart_x + x * self.scale)
    }
}

/// Draws frames in order, keeping the pucks' state between them.
struct Renderer<'a> {
    file: &'a RecordingFile,
    layout: Layout,
    /// Each task's cumulative foraged pucks and switches to it, per step: the counters under
    /// the chart.
    counters: Vec<(Vec<f64>, Vec<f64>)>,
    decoded: &'a Decoded,
    pucks: Vec<Option<(f64, f64, TaskIdx)>>,
    next_event: usize,
    /// Each robot's status at the last frame drawn, and the next status change to apply.
    status: Vec<Status>,
    next_status: usize,
    /// What every frame shares: the chart with its lines, and the counters' labels.
    background: Canvas,
}

impl<'a> Renderer<'a> {
    fn new(file: &'a RecordingFile, decoded: &'a Decoded, size: Size) -> Result<Renderer<'a>, UsageError> {
        let l = Layout::new(size);
        let k = l.scale;
        let mut chart = Canvas::new(size.width, size.height, raster::C_BACKGROUND);
        chart.fill_rect(l.chart_x, l.chart_y, l.chart_x + l.chart_w, l.chart_y + l.chart_h, raster::C_WHITE);
        for v in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let y = l.chart_y + (1.0 - v) * l.chart_h;
            chart.line(l.chart_x, y, l.chart_x + l.chart_w, y, 1.0, raster::C_GRID);
        }
        let m = &file.measures;
        let names: Vec<&str> = file.tasks.iter().map(|t| t.name.as_str()).collect();
        let counters = names
            .iter()
            .map(|name| Ok((m.column(&format!("foraged_{name}"))?, m.column(&format!("switches_to_{name}"))?)))
            .collect::<Result<Vec<_>, UsageError>>()?;
        let total = file.total_steps.max(1) as f64;
        let n_robots = file.robots.max(1) as f64;
        // With events a robot share is a share of the robots active at the step.
        let active = if file.events.is_some() { Some(m.column("active_robots")?) } else { None };
        let point =
            |step: usize, v: f64| (l.chart_x + step as f64 / total * l.chart_w, l.chart_y + (1.0 - v) * l.chart_h);
        // Two tasks: the first task's robot share against its puck share (the second's are
        // their mirror images). More: each task's robot share, and its puck share dashed.
        let shown = if names.len() == 2 { &names[..1] } else { &names[..] };
        let dashed = names.len() > 2;
        let (thin, thick) = (k.max(1.0), (2.0 * k).max(1.0));
        let mut lines = Vec::new(); // (values, width, colour, dashed), drawn in order
        for (task, name) in shown.iter().enumerate() {
            let colour = if dashed { robot_colour(task) } else { raster::C_GREY };
            lines.push((m.column(&format!("{name}_puck_fraction"))?, thin, colour, dashed));
        }
        for (task, name) in shown.iter().enumerate() {
            let robots = m.column(&format!("{name}_robots"))?;
            let share = match &active {
                Some(active) => robots.iter().zip(active).map(|(r, a)| if *a > 0.0 { r / a } else { 0.0 }).collect(),
                None => robots.iter().map(|r| r / n_robots).collect(),
            };
            lines.push((share, thick, robot_colour(task), false));
        }
        for (values, width, colour, dashed) in lines {
            let mut travelled = 0.0;
            for step in 1..values.len() {
                let (x0, y0) = point(step - 1, values[step - 1]);
                let (x1, y1) = point(step, values[step]);
                if dashed {
                    chart.dashed_line(x0, y0, x1, y1, width, 4.0 * k, travelled, colour);
                    travelled += (x1 - x0).hypot(y1 - y0);
                } else {
                    chart.line(x0, y0, x1, y1, width, colour);
                }
            }
        }
        draw_labels(&mut chart, &l, &names);
        // Each event: a line at its step and its kind and robot count, the labels stacked in
        // three rows so that events close together stay readable.
        for (idx, event) in file.events.iter().flatten().enumerate() {
            let (x, _) = point(event.step as usize, 0.0);
            chart.line(x, l.chart_y, x, l.chart_y + l.chart_h, thin, raster::C_INK);
            let label = event_label(event);
            let text_x = (x + 2.0 * k).min(l.chart_x + l.chart_w - text_width(&label, l.label_px));
            let text_y = l.chart_y + 2.0 * k + (idx % 3) as f64 * 7.0 * l.label_px;
            chart.text(text_x, text_y, l.label_px, &label, raster::C_INK);
        }
        Ok(Renderer {
            file,
            layout: l,
            counters,
            decoded,
            pucks: vec![None; file.pucks],
            next_event: 0,
            status: vec![Status::Active; file.robots],
            next_status: 0,
            background: chart,
        })
    }

    fn render(&mut self, frame_idx: usize) -> Canvas {
        let file = self.file;
        let l = self.layout;
        let step = file.frame_steps[frame_idx];
        let events = &self.decoded.pucks;
        while self.next_event < events.len() && events[self.next_event].step <= step {
            let e = &events[self.next_event];
            self.pucks[e.puck_idx] = e.present.then_some((e.x_m, e.y_m, e.colour));
            self.next_event += 1;
        }
        let changes = &self.decoded.statuses;
        while self.next_status < changes.len() && changes[self.next_status].step <= step {
            let change = &changes[self.next_status];
            self.status[change.robot_idx] = change.status;
            self.next_status += 1;
        }

        let mut c = Canvas { width: l.size.width, height: l.size.height, pixels: self.background.pixels.clone() };
        let centre = l.arena_px / 2.0;
        let px = (l.arena_px - 8.0 * l.scale) / (2.0 * file.arena_radius_m);
        let screen = |x: f64, y: f64| (centre + x * px, centre - y * px);
        c.fill_disc(centre, centre, file.arena_radius_m * px + (2.0 * l.scale).max(1.0), raster::C_INK);
        c.fill_disc(centre, centre, file.arena_radius_m * px, raster::C_FLOOR);
        let puck_px = (0.08 * px).max(3.0);
        for &(x, y, colour) in self.pucks.iter().flatten() {
            let (sx, sy) = screen(x, y);
            let fill = puck_colour(colour.index());
            c.fill_rect(sx - puck_px / 2.0, sy - puck_px / 2.0, sx + puck_px / 2.0, sy + puck_px / 2.0, fill);
        }
        let radius = (file.robot_radius_m * px).max(1.5);
        let ring_px = (1.5 * l.scale).max(1.5).min(radius / 2.0);
        for (robot, status) in self.decoded.frames[frame_idx].iter().zip(&self.status) {
            let (sx, sy) = screen(robot.x_m, robot.y_m);
            match status {
                Status::Active => c.fill_disc(sx, sy, radius, robot_colour(robot.task.index())),
                // A failed robot is a still body: grey, with no task colour, ring or heading.
                Status::Failed => {
                    c.fill_disc(sx, sy, radius, raster::C_GREY);
                    continue;
                }
                Status::Removed | Status::Pending => continue,
            }
            if radius >= 3.0 {
                let ring = match robot.behaviour {
                    Behaviour::Pause => Some(raster::C_GREY),
                    Behaviour::Avoid => Some(raster::C_AVOID),
                    Behaviour::Grip => Some(raster::C_INK),
                    Behaviour::Approach => Some(raster::C_APPROACH),
                    Behaviour::Start | Behaviour::Wander => None,
                };
                if let Some(ring) = ring {
                    c.ring(sx, sy, radius - ring_px, radius, ring);
                }
                let (dx, dy) = (robot.heading_rad.cos(), -robot.heading_rad.sin());
                c.line(sx, sy, sx + dx * radius, sy + dy * radius, (radius / 3.0).max(1.0), raster::C_WHITE);
            }
        }

        let cursor = l.chart_x + step as f64 / file.total_steps.max(1) as f64 * l.chart_w;
        c.line(cursor, l.chart_y, cursor, l.chart_y + l.chart_h, l.scale.max(1.0), raster::C_INK);
        // The numbers beside their labels (drawn once, in the background): the step, then
        // foraged and switches by task, one row each.
        let s = step as usize;
        let [_, _, foraged_x, switches_x] = l.columns();
        let step_x = l.chart_x + text_width("step ", l.label_px);
        c.text(step_x, l.step_y, l.step_px, &format!("{step}/{}", file.total_steps), raster::C_INK);
        for (task, (foraged, switches)) in self.counters.iter().enumerate() {
            let y = counter_row_y(&l, self.counters.len(), task);
            c.text(foraged_x, y, l.number_px, &format!("{}", foraged[s]), raster::C_INK);
            c.text(switches_x, y, l.number_px, &format!("{}", switches[s]), raster::C_INK);
        }
        c
    }
}

/// An event's label on the chart: its kind and the robots it touched, `remove 3`.
fn event_label(event: &super::record::EventEntry) -> String {
    format!("{} {}", event.kind, event.robots.len())
}

/// The width of `text` in the font at `font_px` a font pixel (4 font pixels a character).
fn text_width(text: &str, font_px: f64) -> f64 {
    text.chars().count() as f64 * 4.0 * font_px
}

/// The top of task `task`'s counter row, of `n_tasks`.
fn counter_row_y(l: &Layout, n_tasks: usize, task: usize) -> f64 {
    let row_h = (l.counters_h / n_tasks as f64).min(40.0 * l.scale);
    l.counters_y + task as f64 * row_h
}

/// The counters' labels, which every frame shares: `step` before the step, a heading over the
/// foraged and switches columns, and each task's row its colour and name (cut to its column).
fn draw_labels(c: &mut Canvas, l: &Layout, names: &[&str]) {
    // Labels sit on the baseline of the larger numbers beside or below them.
    let step_label_y = l.step_y + 5.0 * (l.step_px - l.label_px);
    c.text(l.chart_x, step_label_y, l.label_px, "step", raster::C_INK);
    let [disc_x, name_x, foraged_x, switches_x] = l.columns();
    let heading_y = l.counters_y - 7.0 * l.label_px;
    c.text(foraged_x, heading_y, l.label_px, "foraged", raster::C_INK);
    c.text(switches_x, heading_y, l.label_px, "switches to", raster::C_INK);
    let fits = ((foraged_x - name_x - 4.0 * l.scale) / (4.0 * l.label_px)).floor().max(0.0) as usize;
    let row_h = 5.0 * l.number_px;
    for (task, name) in names.iter().enumerate() {
        let y = counter_row_y(l, names.len(), task);
        let disc_r = (8.0 * l.scale).min(row_h / 2.0);
        c.fill_disc(disc_x, y + row_h / 2.0, disc_r, robot_colour(task));
        let shown: String = name.chars().take(fits).collect();
        c.text(name_x, y + 5.0 * (l.number_px - l.label_px), l.label_px, &shown, raster::C_INK);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::replay::record::{self, tests::event_recording, tests::n_task_recording};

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
        write_gif(&path, &file, &decoded, &picked, 4, Size::DEFAULT).unwrap();

        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::Indexed);
        let mut gif = options.read_info(File::open(&path).unwrap()).unwrap();
        assert_eq!((gif.width() as usize, gif.height() as usize), (Size::DEFAULT.width, Size::DEFAULT.height));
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

    /// Every ink pixel of `word` drawn alone at (x, y) is ink in `frame`: the word is there.
    fn shows(frame: &Canvas, x: f64, y: f64, px: f64, word: &str) -> bool {
        let mut alone = Canvas::new(frame.width, frame.height, raster::C_BACKGROUND);
        alone.text(x, y, px, word, raster::C_INK);
        let ink: Vec<usize> = (0..alone.pixels.len()).filter(|&i| alone.pixels[i] == raster::C_INK).collect();
        !ink.is_empty() && ink.iter().all(|&i| frame.pixels[i] == raster::C_INK)
    }

    /// The counters are labelled in the exported frames, at every size: `step`, the two column
    /// headings and each task's name; and the layout keeps everything inside the image.
    #[test]
    fn the_counters_are_labelled_at_every_size() {
        let (s, unit, recording) = n_task_recording(8, 5);
        let file = record::encode(&s, unit, &recording);
        let decoded = file.decode().unwrap();
        for size in [Size::DEFAULT, Size::MIN, Size { width: 1600, height: 960 }, Size { width: 400, height: 4096 }] {
            let l = Layout::new(size);
            let frame = Renderer::new(&file, &decoded, size).unwrap().render(0);
            assert_eq!((frame.width, frame.height), (size.width, size.height));
            let [_, name_x, foraged_x, switches_x] = l.columns();
            let heading_y = l.counters_y - 7.0 * l.label_px;
            assert!(
                shows(&frame, l.chart_x, l.step_y + 5.0 * (l.step_px - l.label_px), l.label_px, "step"),
                "{size:?}"
            );
            assert!(shows(&frame, foraged_x, heading_y, l.label_px, "foraged"), "{size:?}");
            assert!(shows(&frame, switches_x, heading_y, l.label_px, "switches to"), "{size:?}");
            for (task, t) in s.tasks.iter().enumerate() {
                let y = counter_row_y(&l, s.tasks.len(), task) + 5.0 * (l.number_px - l.label_px);
                assert!(shows(&frame, name_x, y, l.label_px, &t.name), "{size:?}: {}", t.name);
            }
            // The last counter row and the longest heading end inside the image.
            let bottom = counter_row_y(&l, s.tasks.len(), s.tasks.len() - 1) + 5.0 * l.number_px;
            assert!(bottom <= size.height as f64, "{size:?}: rows end at {bottom}");
            assert!(switches_x + text_width("switches to", l.label_px) <= size.width as f64, "{size:?}");
        }
        // The glyphs are larger in a larger image.
        let (small, large) = (Layout::new(Size::DEFAULT), Layout::new(Size { width: 1600, height: 960 }));
        assert_eq!((large.number_px, large.label_px), (2.0 * small.number_px, 2.0 * small.label_px));
    }

    /// In a run with events the frames follow each robot's status: a removed robot and a robot
    /// not added yet leave no body where their slot lies, a failed one is a grey body with no
    /// heading mark, an added one is drawn from its step on; the chart marks every event.
    #[test]
    fn frames_draw_robots_by_their_status_and_mark_the_events() {
        let (s, unit, recording) = event_recording(1);
        let file = record::encode(&s, unit, &recording);
        let decoded = file.decode().unwrap();
        let size = Size::DEFAULT;
        let l = Layout::new(size);
        let mut renderer = Renderer::new(&file, &decoded, size).unwrap();
        let px = (l.arena_px - 8.0 * l.scale) / (2.0 * file.arena_radius_m);
        let centre = l.arena_px / 2.0;
        let pixel = |c: &Canvas, x: f64, y: f64| {
            let (sx, sy) = ((centre + x * px).round() as usize, (centre - y * px).round() as usize);
            c.pixels[sy * c.width + sx]
        };
        let events = file.events.clone().unwrap();
        let (removed, failed, added) = (&events[0].robots, &events[1].robots, &events[2].robots);
        // A slot's centre pixel is free of any other body drawn in frame `f` (bodies shown there).
        let alone = |f: usize, r: usize, shown: &dyn Fn(usize) -> bool| {
            let me = decoded.frames[f][r];
            (0..file.robots).filter(|&q| q != r && shown(q)).all(|q| {
                let o = decoded.frames[f][q];
                (o.x_m - me.x_m).hypot(o.y_m - me.y_m) > 2.5 * file.robot_radius_m
            })
        };
        let robot_colours: Vec<u8> = (0..2).map(robot_colour).collect();
        for f in 0..file.frame_steps.len() {
            let step = file.frame_steps[f];
            let frame = renderer.render(f);
            let gone =
                |r: usize| (removed.contains(&r) && (21..=70).contains(&step)) || (added.contains(&r) && step <= 50);
            let shown = |r: usize| !gone(r);
            for r in 0..file.robots {
                let q = decoded.frames[f][r];
                let at = pixel(&frame, q.x_m, q.y_m);
                if gone(r) {
                    if alone(f, r, &shown) {
                        assert!(!robot_colours.contains(&at) && at != raster::C_GREY, "robot {r} drawn at step {step}");
                    }
                } else if failed.contains(&r) && step > 40 {
                    assert_eq!(at, raster::C_GREY, "failed robot {r} at step {step}");
                } else {
                    // An active robot's centre is its task colour or its white heading mark.
                    let task = robot_colour(q.task.index());
                    assert!(at == task || at == raster::C_WHITE, "robot {r} at step {step}: {at}");
                }
            }
        }
        // Each event's line is ink the whole height of the chart, between the grid lines.
        let frame = Renderer::new(&file, &decoded, size).unwrap().render(0);
        for event in &events {
            let x = (l.chart_x + event.step as f64 / file.total_steps as f64 * l.chart_w).round() as usize;
            let y = (l.chart_y + 0.6 * l.chart_h) as usize;
            assert_eq!(frame.pixels[y * frame.width + x], raster::C_INK, "{} at step {}", event.kind, event.step);
        }
        assert_eq!(event_label(&events[0]), "remove 3");
    }
}
