//! A job's output folder: the names of every file forage writes there, the atomic writer,
//! and the writing of a finished job. Every file goes through a temporary name and a rename.
//! A job's data files and figures are all written under temporary names first and renamed
//! into place together only if the job was not stopped meanwhile; `summary.json`, the mark of
//! a finished job, is removed first and written last. So a folder holds a `summary.json` only
//! when every file beside it belongs to the same finished job.

pub mod csv;
pub mod load;
#[cfg(feature = "parquet")]
pub mod parquet;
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
pub const PHASES_FILE: &str = "phases.csv";
pub const SUMMARY_FILE: &str = "summary.json";
pub const RECORDING_FILE: &str = "recording.json";
pub const REPLAY_FILE: &str = "replay.html";
pub const RUNS_FILE: &str = "runs.csv";
pub const TIMESERIES_PARQUET_FILE: &str = "timeseries.parquet";
#[cfg(feature = "parquet")]
pub const ROBOTS_PARQUET_FILE: &str = "robots.parquet";
#[cfg(feature = "parquet")]
pub const PHASES_PARQUET_FILE: &str = "phases.parquet";
/// The list of the files the last job wrote into a folder; its presence marks the folder as
/// forage's. One name a line after a header line; a name ending in `/` is a subfolder of
/// forage's own (an experiment of `forage reproduce`), cleaned by its own job; a name with a
/// `/` inside is a file in a subfolder (PNG frames of `forage view --frames DIR/frames`),
/// removed by the next job with the folder it leaves empty.
pub const MANIFEST_FILE: &str = ".forage";
const MANIFEST_HEADER: &str = "# files forage wrote here (the next job into this folder removes them first)";
/// Subfolders forage keeps inside an output folder: the unit store and the Slurm scripts and
/// shards of `forage slurm`.
const OWN_DIRS: [&str; 2] = ["units", "slurm"];

/// Makes `dir` ready for a job: creates it, refuses it (unless `force`) when it holds files
/// forage did not write, removes every file of the job it held before (figures included, as
/// the folder's manifest lists them), and marks it as forage's. `also_owned` names further
/// files that belong to forage here (a shard folder's unit store). Returns the subfolders of
/// forage's the manifest still lists.
pub fn prepare_dir_owning(dir: &Path, force: bool, also_owned: &dyn Fn(&str) -> bool) -> Result<Vec<String>> {
    fs::create_dir_all(dir).map_err(|e| UsageError(format!("cannot create output folder {}: {e}", dir.display())))?;
    let foreign = foreign_files(dir, also_owned)?;
    if !foreign.is_empty() && !force {
        return Err(UsageError(format!(
            "{} holds files forage did not write ({}); choose another --out, empty the folder, or pass --force to \
             write into it anyway (files of forage's names there would be replaced)",
            dir.display(),
            some_names(&foreign)
        ))
        .into());
    }
    let listed = read_manifest(dir);
    remove_job_files(dir, &listed)?;
    // Subfolders of forage's own stay listed, so that a later job still knows them as forage's.
    let keep: Vec<String> = listed.into_iter().filter(|l| l.ends_with('/')).collect();
    write_manifest(dir, &keep)?;
    Ok(keep)
}

/// The names in `dir` (sorted) that are not forage's: neither listed in its manifest, nor the
/// manifest, forage's own subfolders, temporary files, nor what `also_owned` says is forage's.
pub fn foreign_files(dir: &Path, also_owned: &dyn Fn(&str) -> bool) -> Result<Vec<String>, UsageError> {
    let listed = read_manifest(dir);
    let entries =
        fs::read_dir(dir).map_err(|e| UsageError(format!("cannot read output folder {}: {e}", dir.display())))?;
    let mut foreign: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| {
            let listed_here = listed.iter().any(|l| {
                l == name
                    || l.strip_suffix('/') == Some(name)
                    || l.split_once('/').is_some_and(|(folder, file)| folder == name && !file.is_empty())
            });
            !(listed_here
                || name == MANIFEST_FILE
                || OWN_DIRS.contains(&name.as_str())
                || is_temporary(name)
                || also_owned(name))
        })
        .collect();
    foreign.sort();
    Ok(foreign)
}

/// Whether `name` is a temporary file's (`.NAME.tmp`, `.NAME.tmp.EXT`), forage's until renamed.
pub fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.contains(".tmp")
}

/// The first few of `names`, for a message.
pub fn some_names(names: &[String]) -> String {
    let shown: Vec<&str> = names.iter().take(5).map(|s| s.as_str()).collect();
    let more = if names.len() > 5 { format!(" and {} more", names.len() - 5) } else { String::new() };
    format!("{}{more}", shown.join(", "))
}

/// Removes the files of the job `dir` held: those `listed` in its manifest, and the recording,
/// replay and summary of a job that listed none; then the subfolders that held only such files.
pub fn remove_job_files(dir: &Path, listed: &[String]) -> Result<()> {
    for name in listed.iter().filter(|l| !l.ends_with('/')).map(String::as_str).chain([
        SUMMARY_FILE,
        RECORDING_FILE,
        REPLAY_FILE,
    ]) {
        let old = dir.join(name);
        if old.is_file() {
            fs::remove_file(&old).with_context(|| format!("cannot remove the old {}", old.display()))?;
        }
    }
    // A subfolder that held only files of forage's goes with them; one that holds others stays
    // (and is refused by the next job, since the manifest no longer lists anything in it).
    let mut folders: Vec<&str> = listed
        .iter()
        .filter(|l| !l.ends_with('/'))
        .flat_map(|l| l.char_indices().filter(|&(_, c)| c == '/').map(|(i, _)| &l[..i]))
        .collect();
    folders.sort_unstable();
    folders.dedup();
    // The deepest first, so that a folder emptied of its subfolders goes too.
    folders.sort_by_key(|f| std::cmp::Reverse(f.len()));
    for folder in folders {
        let _ = fs::remove_dir(dir.join(folder));
    }
    Ok(())
}

/// `prepare_dir_owning` for a job's usual output folder.
pub fn prepare_dir(dir: &Path, force: bool) -> Result<Vec<String>> {
    prepare_dir_owning(dir, force, &|_| false)
}

/// `name` as a file name (or a scheduler's job name) can hold it: ASCII letters, digits, `.`,
/// `_` and `-` kept, anything else `_`.
pub fn safe_name(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || "._-".contains(c) { c } else { '_' }).collect()
}

/// Refuses a path to a file where a command takes an output folder, naming the folder meant:
/// `forage plot out/fig3/summary.json` means `forage plot out/fig3`.
pub fn expect_folder(dir: &Path, command: &str) -> Result<(), UsageError> {
    if dir.is_file() {
        let folder = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        return Err(UsageError(format!(
            "{} is a file; `forage {command}` takes the output folder that holds it: `forage {command} {}`",
            dir.display(),
            folder.display()
        )));
    }
    Ok(())
}

/// The names the manifest of `dir` lists (none when it has no manifest).
pub fn read_manifest(dir: &Path) -> Vec<String> {
    let Ok(text) = fs::read_to_string(dir.join(MANIFEST_FILE)) else { return Vec::new() };
    text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()).map(str::to_string).collect()
}

/// Adds `written`, files forage wrote into `dir` or a subfolder of it outside a job (the replay
/// page, a GIF, PNG frames), to `dir`'s manifest: they are forage's, so the next job into the
/// folder removes them instead of refusing the folder as holding files it did not write. A
/// folder without a manifest is not forage's and is left as it is, and so are files outside it.
pub fn claim(dir: &Path, written: &[PathBuf]) -> Result<()> {
    if !dir.join(MANIFEST_FILE).is_file() {
        return Ok(());
    }
    let base = fs::canonicalize(dir).with_context(|| format!("cannot read output folder {}", dir.display()))?;
    let mut listed = read_manifest(dir);
    let before = listed.len();
    for path in written {
        let Ok(full) = fs::canonicalize(path) else { continue };
        let Ok(inside) = full.strip_prefix(&base) else { continue };
        let parts: Vec<String> = inside.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
        let name = parts.join("/");
        if !name.is_empty() && name != MANIFEST_FILE && !listed.contains(&name) {
            listed.push(name);
        }
    }
    if listed.len() > before {
        write_manifest(dir, &listed)?;
    }
    Ok(())
}

/// Writes the manifest of `dir`: the names of the files (and, ending in `/`, the subfolders)
/// of forage's there.
pub fn write_manifest(dir: &Path, names: &[String]) -> Result<()> {
    let mut text = String::from(MANIFEST_HEADER);
    text.push('\n');
    for name in names {
        text.push_str(name);
        text.push('\n');
    }
    write_atomic(dir, MANIFEST_FILE, |w| Ok(w.write_all(text.as_bytes())?))?;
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

    /// Renames every file into place, in the order written; returns the final paths. A rename
    /// that fails stops the commit, and the files not yet renamed are removed (on drop).
    pub fn commit(mut self) -> Result<Vec<PathBuf>> {
        let mut done = Vec::with_capacity(self.files.len());
        while !self.files.is_empty() {
            let (temp, path) = &self.files[0];
            fs::rename(temp, path).with_context(|| format!("cannot move {} into place", path.display()))?;
            done.push(self.files.remove(0).1);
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

/// Writes a finished job into `dir`: the resolved scenario, the tables and the figures
/// under temporary names, then (if `keep_going` still says so) all of them into place, the
/// folder's manifest (those files, `also_written` — the recording written before — and
/// `summary.json`), and `summary.json` last. Returns the summary and the paths written, or `Ok(Err(NotWritten))`
/// when stopped, with the folder as it was.
pub fn write_job(
    dir: &Path,
    scenario: &Scenario,
    results: &[Vec<RunResult>],
    formats: Formats,
    also_written: &[PathBuf],
    keep_going: &dyn Fn() -> bool,
) -> Result<std::result::Result<(Summary, Vec<PathBuf>), NotWritten>> {
    let summary = summary::summarise(scenario, results);
    let mut staged = Staged::new(dir);
    staged.file(SCENARIO_FILE, |w| Ok(w.write_all(config::to_toml(scenario).as_bytes())?))?;
    if formats.csv {
        staged.file(TIMESERIES_FILE, |w| csv::write_timeseries(w, scenario, results))?;
        staged.file(ROBOTS_FILE, |w| csv::write_robots(w, scenario, results))?;
        staged.file(PHASES_FILE, |w| csv::write_phases(w, scenario, results))?;
    }
    #[cfg(feature = "parquet")]
    if formats.parquet {
        staged.file(TIMESERIES_PARQUET_FILE, |w| parquet::write_timeseries(w, scenario, results))?;
        staged.file(ROBOTS_PARQUET_FILE, |w| parquet::write_robots(w, scenario, results))?;
        staged.file(PHASES_PARQUET_FILE, |w| parquet::write_phases(w, scenario, results))?;
    }
    staged.file(RUNS_FILE, |w| csv::write_runs(w, scenario, results))?;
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
    let names: Vec<String> = also_written
        .iter()
        .chain(&written)
        .filter_map(|p| p.file_name())
        .map(|n| n.to_string_lossy().into_owned())
        .chain([SUMMARY_FILE.to_string()])
        .collect();
    write_manifest(dir, &names)?;
    written.push(write_atomic(dir, SUMMARY_FILE, |w| Ok(w.write_all(summary::to_json(&summary).as_bytes())?))?);
    Ok(Ok((summary, written)))
}

/// The formats of a job's two tables: CSV (the default), Parquet (with the cargo feature
/// `parquet`), or both.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Formats {
    pub csv: bool,
    pub parquet: bool,
}

impl Formats {
    pub const CSV: Formats = Formats { csv: true, parquet: false };

    /// `--format`'s value: `csv`, `parquet`, or both, comma-separated.
    pub fn parse(text: &str) -> std::result::Result<Formats, String> {
        let mut formats = Formats { csv: false, parquet: false };
        for word in text.split(',').map(str::trim) {
            match word {
                "csv" => formats.csv = true,
                "parquet" if cfg!(feature = "parquet") => formats.parquet = true,
                "parquet" => {
                    return Err("this forage was built without Parquet output; build it with \
                                `cargo build --release --features parquet`"
                        .into());
                }
                other => return Err(format!("unknown format `{other}`; expected csv, parquet or csv,parquet")),
            }
        }
        Ok(formats)
    }
}

/// Embeds figure `name` of experiment `id`, by a path relative to the report.
pub fn figure(out: &mut String, id: &str, name: &str, caption: &str) {
    out.push_str(&format!("![{caption}]({id}/{name}.png)\n\n"));
}
