//! A job's output folder: the names of every file forage writes there, the atomic writer,
//! and the writing of a finished job. Every file goes through a temporary name and a rename.
//! A job's data files and figures are all written under temporary names first and renamed
//! into place together only if the job was not stopped meanwhile; `summary.json`, the mark of
//! a finished job, is removed first and written last. So a folder holds a `summary.json` only
//! when every file beside it belongs to the same finished job.

pub mod csv;
pub mod load;
pub mod plot;
pub mod table;

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use forage::experiment::summary::{self, Summary};
use forage::{RunResult, Scenario, config};

use crate::cli::UsageError;

pub const SCENARIO_FILE: &str = "scenario.toml";
pub const TIMESERIES_FILE: &str = "timeseries.csv";
pub const ROBOTS_FILE: &str = "robots.csv";
pub const SUMMARY_FILE: &str = "summary.json";
pub const RECORDING_FILE: &str = "recording.json";
pub const REPLAY_FILE: &str = "replay.html";

/// Creates the output folder and removes a previous job's completion marker from it, and its
/// recording and replay, which would otherwise sit beside outputs of another job.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    fs::create_dir_all(dir).map_err(|e| UsageError(format!("cannot create output folder {}: {e}", dir.display())))?;
    for name in [SUMMARY_FILE, RECORDING_FILE, REPLAY_FILE] {
        let old = dir.join(name);
        if old.exists() {
            fs::remove_file(&old).with_context(|| format!("cannot remove the old {}", old.display()))?;
        }
    }
    Ok(())
}

/// Writes `name` in `dir` through `fill` into a temporary file, then renames it into place.
pub fn write_atomic(dir: &Path, name: &str, fill: impl FnOnce(&mut BufWriter<File>) -> Result<()>) -> Result<PathBuf> {
    let mut staged = Staged::new(dir);
    staged.file(name, fill)?;
    Ok(staged.commit()?.remove(0))
}

/// Files written under temporary names, to be renamed into place together by `commit`, or
/// removed by `discard` (also when dropped uncommitted, so that an error leaves no temporary).
pub struct Staged {
    dir: PathBuf,
    /// (temporary path, final path), in the order they were written.
    files: Vec<(PathBuf, PathBuf)>,
}

impl Staged {
    pub fn new(dir: &Path) -> Staged {
        Staged { dir: dir.to_path_buf(), files: Vec::new() }
    }

    /// The temporary path of `name` (`.NAME.tmp`), registered for the commit; the caller writes it.
    pub fn path(&mut self, name: &str) -> PathBuf {
        self.register(name, format!(".{name}.tmp"))
    }

    /// As `path`, for writers that tell the format by the extension: `.STEM.tmp.EXT`.
    pub fn path_keeping_extension(&mut self, stem: &str, extension: &str) -> PathBuf {
        self.register(&format!("{stem}.{extension}"), format!(".{stem}.tmp.{extension}"))
    }

    fn register(&mut self, name: &str, temp_name: String) -> PathBuf {
        let temp = self.dir.join(temp_name);
        self.files.push((temp.clone(), self.dir.join(name)));
        temp
    }

    /// Writes `name` through `fill` into its temporary file, synced to disk.
    pub fn file(&mut self, name: &str, fill: impl FnOnce(&mut BufWriter<File>) -> Result<()>) -> Result<()> {
        let temp = self.path(name);
        let final_path = self.dir.join(name);
        let written = (|| -> Result<()> {
            let file = File::create(&temp).with_context(|| format!("cannot create {}", temp.display()))?;
            let mut writer = BufWriter::new(file);
            fill(&mut writer)?;
            let file = writer.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            Ok(())
        })();
        written.with_context(|| format!("cannot write {}", final_path.display()))
    }

    /// Renames every file into place, in the order written; returns the final paths.
    pub fn commit(mut self) -> Result<Vec<PathBuf>> {
        let files = std::mem::take(&mut self.files);
        let mut done = Vec::with_capacity(files.len());
        for (temp, path) in files {
            fs::rename(&temp, &path).with_context(|| format!("cannot move {} into place", path.display()))?;
            done.push(path);
        }
        Ok(done)
    }

    /// Removes every temporary file.
    pub fn discard(mut self) {
        self.remove_temporaries();
    }

    fn remove_temporaries(&mut self) {
        for (temp, _) in self.files.drain(..) {
            let _ = fs::remove_file(temp);
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        self.remove_temporaries();
    }
}

/// A job's outputs were not written because `keep_going` said stop before they were put in
/// place; nothing of them is left in the folder.
#[derive(Debug)]
pub struct NotWritten;

/// Writes a finished job into `dir`: the resolved scenario, both CSV files and the figures
/// under temporary names, then (if `keep_going` still says so) all of them into place, and
/// `summary.json` last. Returns the summary and the paths written, or `Ok(Err(NotWritten))`
/// when stopped, with the folder as it was.
pub fn write_job(
    dir: &Path,
    scenario: &Scenario,
    results: &[Vec<RunResult>],
    keep_going: &dyn Fn() -> bool,
) -> Result<std::result::Result<(Summary, Vec<PathBuf>), NotWritten>> {
    let summary = summary::summarise(scenario, results);
    let mut staged = Staged::new(dir);
    staged.file(SCENARIO_FILE, |w| Ok(w.write_all(config::to_toml(scenario).as_bytes())?))?;
    staged.file(TIMESERIES_FILE, |w| csv::write_timeseries(w, scenario, results))?;
    staged.file(ROBOTS_FILE, |w| csv::write_robots(w, scenario, results))?;
    if !keep_going() {
        staged.discard();
        return Ok(Err(NotWritten));
    }
    plot::draw_all(&mut staged, scenario, results, &summary)?;
    if !keep_going() {
        staged.discard();
        return Ok(Err(NotWritten));
    }
    let mut written = staged.commit()?;
    written.push(write_atomic(dir, SUMMARY_FILE, |w| {
        serde_json::to_writer_pretty(&mut *w, &summary)?;
        Ok(w.write_all(b"\n")?)
    })?);
    Ok(Ok((summary, written)))
}
