//! The command line: every subcommand's arguments, as clap derives them. The arguments that
//! every job command shares are defined once ([`JobArgs`], [`GuardArgs`]) and flattened in.

use std::path::PathBuf;

use clap::{Parser, Subcommand};
use forage::experiment::job::{self, JobSettingError};
use forage::model::scenario::MAX_RUNS;

/// What `forage --version` prints after the name: the version and the commit the build script
/// stamped (`-dirty` when the sources differed from it), so that a result names its build.
pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("FORAGE_COMMIT"), ")");

/// Simulate division of labour in robot swarms (Lee & Kim 2017): robots forage red and green
/// pucks and choose their task from a history of what they saw.
#[derive(Debug, Parser)]
#[command(name = "forage", version = VERSION, about, long_about = None)]
pub struct Args {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario: every variant, every run; write the outputs and print a summary table.
    Run(RunArgs),
    /// List the built-in scenarios.
    Scenarios,
    /// Print a scenario's full TOML, every default spelled out, ready to copy and edit.
    Show {
        /// A built-in name (see `forage scenarios`) or a path to a .toml file.
        scenario: String,
    },
    /// Run the paper's experiments (all, or those named), draw their figures and write
    /// REPRODUCTION.md with each claim, its numbers and a computed verdict.
    Reproduce(ReproduceArgs),
    /// Merge shard folders (`forage run --shard`) into the usual outputs, byte-identical to
    /// running the whole job on one machine.
    Merge(MergeArgs),
    /// Write sbatch scripts that run a job as a Slurm job array (one shard per task) and a
    /// merge job after it; with --submit, submit both.
    Slurm(SlurmArgs),
    /// Redraw the figures of a finished output folder without rerunning.
    Plot {
        /// An output folder written by `forage run`.
        dir: PathBuf,
    },
    /// Write DIR/replay.html, a self-contained replay of the run recorded in DIR
    /// (`forage run --record`); optionally also an animated GIF or PNG frames of it.
    View(ViewArgs),
    /// Measure throughput (robot-steps per second) from 20 to a million robots, fig3's job
    /// time on 1 and N threads, and the memory per robot; prints tables of wall-clock
    /// figures (the only command that measures throughput).
    Bench(BenchArgs),
    /// Write a live lab page (default forage-out/<scenario>/lab.html): the simulator running
    /// in the browser, up to four arms side by side, demand changed while it runs, Export to
    /// a scenario file; one self-contained file that opens from disk.
    Lab(LabArgs),
    /// Print a completion script for a shell, e.g. `forage completions bash >
    /// ~/.local/share/bash-completion/completions/forage`.
    Completions {
        /// The shell the script is for.
        shell: Shell,
    },
    /// Print forage's man page (roff), e.g. `forage man > ~/.local/share/man/man1/forage.1`.
    Man,
}

#[derive(Debug, clap::Args)]
pub struct LabArgs {
    /// A built-in name (see `forage scenarios`) or a path to a .toml file that the page opens
    /// with (default fig3).
    pub scenario: Option<String>,
    /// Where to write the page (default forage-out/<scenario name>/lab.html).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The shells `forage completions` writes scripts for.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Shell {
    Bash,
    Zsh,
    Fish,
}

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Swarm sizes of the throughput table, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "20,1000,10000,100000,1000000",
          value_parser = whole(1, 10_000_000), allow_hyphen_values = true)]
    pub sizes: Vec<u64>,
    /// Steps timed per size (default: about four million robot-steps, 10 to 3000 steps).
    #[arg(long, value_parser = whole(1, 1_000_000), allow_hyphen_values = true)]
    pub steps: Option<u64>,
    /// Policies of the throughput and memory tables, comma-separated (default: all five).
    #[arg(long, value_delimiter = ',')]
    pub policies: Option<Vec<String>>,
    /// Worker threads of the parallel columns and of fig3's second row. Default: one per core.
    #[arg(long, value_parser = threads_arg, allow_hyphen_values = true)]
    pub threads: Option<u64>,
    /// Time every figure this many times and keep the best.
    #[arg(long, default_value_t = 1, value_parser = whole(1, 100), allow_hyphen_values = true)]
    pub repeat: u64,
    /// Skip the fig3 whole-job timing.
    #[arg(long)]
    pub no_fig3: bool,
    /// Swarm size of the memory table.
    #[arg(long, default_value_t = 100_000, value_parser = whole(1, 10_000_000), allow_hyphen_values = true)]
    pub memory_robots: u64,
}

#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("export").args(["gif", "frames"]).multiple(true)))]
pub struct ViewArgs {
    /// An output folder holding a recording.json.
    pub dir: PathBuf,
    /// Also render the replay to this animated GIF.
    #[arg(long)]
    pub gif: Option<PathBuf>,
    /// Also render the replay to PNG frames in this folder (frame-00000.png, ...).
    #[arg(long)]
    pub frames: Option<PathBuf>,
    /// For --gif and --frames: draw every Nth recorded frame. Default: at most 300 frames.
    #[arg(long, value_parser = whole(1, u64::MAX), allow_hyphen_values = true)]
    pub stride: Option<u64>,
    /// For --gif: hundredths of a second per frame.
    #[arg(long, default_value_t = 5, value_parser = whole_u16(1, u16::MAX as u64), allow_hyphen_values = true)]
    pub delay: u16,
    /// For --gif and --frames: the images' size in pixels, WIDTHxHEIGHT, from 400x240 to
    /// 4096x4096 (default 800x480). The arena takes the height (at most 60 % of the width), the
    /// chart and the counters the rest; robots, lines and text grow with it.
    #[arg(long, value_name = "WxH", requires = "export", value_parser = Size::parse,
          allow_hyphen_values = true)]
    pub size: Option<Size>,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// A built-in name (see `forage scenarios`) or a path to a .toml file.
    #[arg(default_value = "fig3")]
    pub scenario: String,
    #[command(flatten)]
    pub job: JobArgs,
    /// Rerun one run of the job alone, VARIANT:RUN (runs count from 0; VARIANT alone is its
    /// first run): the same seed and the same rows as in the whole job, into a folder of its own
    /// (default forage-out/<scenario>-only-<variant>-<run>/).
    #[arg(long, value_name = "VARIANT:RUN", conflicts_with = "shard")]
    pub only: Option<String>,
    /// What the ± of the printed table shows: the sd over runs, the standard error of the mean,
    /// or half the 95 % confidence interval of the mean.
    #[arg(long, value_enum, default_value_t = crate::cli::output::table::Interval::Sd)]
    pub interval: crate::cli::output::table::Interval,
    /// Run only the I-th of N cost-balanced slices of the job's (variant, run) units into a
    /// shard folder, for `forage merge` (see `forage slurm`).
    #[arg(long, value_name = "I/N", conflicts_with = "record")]
    pub shard: Option<String>,
    /// Record one run's trajectory into recording.json: VARIANT:RUN (runs count from 0),
    /// VARIANT (its run 0), or nothing (the first variant's run 0).
    #[arg(long, value_name = "VARIANT:RUN", num_args = 0..=1, default_missing_value = "")]
    pub record: Option<String>,
    /// Keep the robots' positions every N steps only (pucks, histories and measures are kept
    /// for every step).
    #[arg(long, value_name = "N", requires = "record", value_parser = whole(1, u64::MAX), allow_hyphen_values = true)]
    pub record_every: Option<u64>,
    /// With --record: also write replay.html (as `forage view`) and print its path.
    #[arg(long, requires = "record")]
    pub view: bool,
    /// Go on with the job an interrupted run of the same command left in the output folder:
    /// runs already finished (kept in OUT/units/) are not run again.
    #[arg(long)]
    pub resume: bool,
    /// The format of timeseries and robots: csv, parquet (timeseries.parquet and robots.parquet
    /// instead of the CSV files; needs a build with the `parquet` feature), or csv,parquet.
    #[arg(long, value_name = "FORMATS", default_value = "csv", value_parser = crate::cli::output::Formats::parse)]
    pub format: crate::cli::output::Formats,
    #[command(flatten)]
    pub guards: GuardArgs,
}

/// The arguments every job command shares: how many runs, which seed, how many workers,
/// where the outputs go, and how much it says.
#[derive(Debug, clap::Args)]
pub struct JobArgs {
    /// Number of runs per variant (overrides the scenario's `runs`).
    #[arg(long, value_parser = runs_arg, allow_hyphen_values = true)]
    pub runs: Option<u64>,
    /// Seed of the job (overrides the scenario's `seed`).
    #[arg(long, value_parser = seed_arg, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// Worker threads; runs execute in parallel (with `forage slurm`: per array task, default
    /// --cpus-per-task). Default: one per core.
    #[arg(long, value_parser = threads_arg, allow_hyphen_values = true)]
    pub threads: Option<u64>,
    /// Output folder. Default: forage-out/<scenario name>/ (forage reproduce: forage-out/reproduce/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar and no table; only errors.
    #[arg(long, short)]
    pub quiet: bool,
}

impl JobArgs {
    /// `scenario` with the runs and seed asked for on the command line.
    pub fn apply(&self, scenario: &mut forage::Scenario) -> Result<(), crate::cli::UsageError> {
        if let Some(runs) = self.runs {
            job::set_runs(scenario, runs).map_err(|e| crate::cli::UsageError(format!("--runs {runs}: {e}")))?;
        }
        if let Some(seed) = self.seed {
            job::set_seed(scenario, seed).map_err(|e| crate::cli::UsageError(format!("--seed {seed}: {e}")))?;
        }
        Ok(())
    }
}

/// The resource guards of a job: limits checked before anything runs.
#[derive(Debug, clap::Args)]
pub struct GuardArgs {
    /// Refuse to start when the outputs (timeseries.csv and robots.csv) would exceed this many GB.
    #[arg(long, value_name = "GB", default_value_t = crate::cli::job::guard::DEFAULT_MAX_OUTPUT_GB, value_parser = positive_gb)]
    pub max_output_gb: f64,
    /// Refuse to start when the job would need more than this many GB of memory.
    #[arg(long, value_name = "GB", default_value_t = crate::cli::job::guard::DEFAULT_MAX_MEMORY_GB, value_parser = positive_gb)]
    pub max_memory_gb: f64,
    /// Refuse to start when the job's estimated time exceeds this many hours (the estimate
    /// comes from the job's robot-steps and a rate measured on this machine at start).
    #[arg(long, value_name = "H", value_parser = positive_hours)]
    pub max_hours: Option<f64>,
    /// Do not print the estimated time before a job that may take more than a minute.
    #[arg(long)]
    pub no_estimate: bool,
    /// Start even when a guard would refuse the job (its output, memory or time), and write
    /// into an output folder that holds files forage did not write.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The output folder to write.
    pub out: PathBuf,
    /// The shard folders, in any order.
    pub shards: Vec<PathBuf>,
    /// Print only errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Write into an output folder that holds files forage did not write.
    #[arg(long)]
    pub force: bool,
    /// The format of timeseries and robots, as for `forage run`.
    #[arg(long, value_name = "FORMATS", default_value = "csv", value_parser = crate::cli::output::Formats::parse)]
    pub format: crate::cli::output::Formats,
}

/// A parser of a whole number in `min..=max` whose message says so in plain words. Hyphenated
/// values reach it (`allow_hyphen_values`), so that `--runs -1` is told the range, not how to
/// pass a value that starts with a hyphen.
fn whole(min: u64, max: u64) -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        let range = if max == u64::MAX {
            format!("a whole number from {min} up")
        } else {
            format!("a whole number from {min} to {max}")
        };
        match text.trim().parse::<u64>() {
            Ok(v) if (min..=max).contains(&v) => Ok(v),
            _ => Err(format!("expected {range}, found `{text}`")),
        }
    }
}

/// A whole number checked by the library's `check` (the bounds every shell shares); text that
/// is no whole number at all gets the message [`whole`] gives, with the same range.
fn checked(
    text: &str,
    (min, max): (u64, u64),
    check: impl Fn(u64) -> Result<u64, JobSettingError>,
) -> Result<u64, String> {
    let value = text
        .trim()
        .parse::<u64>()
        .map_err(|_| format!("expected a whole number from {min} to {max}, found `{text}`"))?;
    check(value).map_err(|e| e.to_string())
}

/// `--runs`: runs per variant, as many as a job may have (`job::check_runs`).
fn runs_arg(text: &str) -> Result<u64, String> {
    checked(text, (1, MAX_RUNS), job::check_runs)
}

/// `--seed`: a seed the scenario file can hold (`job::check_seed`).
fn seed_arg(text: &str) -> Result<u64, String> {
    checked(text, (0, i64::MAX as u64), job::check_seed)
}

/// `--threads` and `--cpus-per-task`: worker threads, as many as a job may have
/// (`job::check_threads`).
fn threads_arg(text: &str) -> Result<u64, String> {
    checked(text, (1, job::MAX_THREADS), |t| job::check_threads(t).map(|t| t as u64))
}

/// `whole` for a 16-bit value.
fn whole_u16(min: u64, max: u64) -> impl Fn(&str) -> Result<u16, String> + Clone + Send + Sync + 'static {
    let parse = whole(min, max.min(u64::from(u16::MAX)));
    move |text: &str| parse(text).map(|v| v as u16)
}

impl GuardArgs {
    /// The time limit in force: `--max-hours`, unless `--force` lifts the guards.
    pub fn max_hours_in_force(&self) -> Option<f64> {
        self.max_hours.filter(|_| !self.force)
    }

    /// Whether a long job's estimated time is printed: not with `--no-estimate` or `--quiet`.
    pub fn announces(&self, quiet: bool) -> bool {
        !self.no_estimate && !quiet
    }
}

/// A limit in hours: a finite number above 0.
fn positive_hours(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a number of hours above 0, found `{text}`")),
    }
}

/// A limit in GB: a finite number above 0.
fn positive_gb(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a number of GB above 0, found `{text}`")),
    }
}

#[derive(Debug, clap::Args)]
pub struct SlurmArgs {
    /// A built-in name (see `forage scenarios`) or a path to a .toml file.
    pub scenario: String,
    /// Number of array tasks (shards).
    #[arg(long, value_parser = whole(1, 100_000), allow_hyphen_values = true)]
    pub tasks: u64,
    /// Slurm partition (sbatch --partition).
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task (sbatch --time, e.g. 01:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per task; each task runs its shard on that many threads.
    #[arg(long, default_value_t = 1, value_parser = threads_arg, allow_hyphen_values = true)]
    pub cpus_per_task: u64,
    #[command(flatten)]
    pub job: JobArgs,
    /// Submit the array and the merge job with sbatch and print their ids.
    #[arg(long)]
    pub submit: bool,
}

#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Experiment ids (fig3 … fig15, switch-cost, ablation); none: all of them.
    pub ids: Vec<String>,
    #[command(flatten)]
    pub job: JobArgs,
    /// Go on with the job an interrupted `forage reproduce` left in the output folder: runs
    /// already finished (kept in OUT/<experiment>/units/) are not run again.
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    pub guards: GuardArgs,
}

impl Args {
    /// Parses the command line; bad usage prints clap's message and exits with code 2.
    pub fn parse_or_exit() -> Args {
        Args::parse()
    }
}

/// The size of the exported images in pixels, `--size WIDTHxHEIGHT`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    pub width: usize,
    pub height: usize,
}

impl Size {
    pub const DEFAULT: Size = Size { width: 800, height: 480 };
    /// Below this the counters' digits would be a single pixel per font pixel and the chart
    /// too small to read; half the default each way.
    pub const MIN: Size = Size { width: 400, height: 240 };
    /// A side's largest size: 4K and a little more (and within a GIF's 16-bit sides); a frame
    /// is at most 16 MB of palette indices.
    pub const MAX_SIDE: usize = 4096;

    /// `--size`'s value: `WIDTHxHEIGHT`, each side within the bounds.
    pub fn parse(text: &str) -> Result<Size, String> {
        let expected = || {
            format!(
                "expected WIDTHxHEIGHT in pixels, from {}x{} to {max}x{max} (default {}x{}), found `{text}`",
                Size::MIN.width,
                Size::MIN.height,
                Size::DEFAULT.width,
                Size::DEFAULT.height,
                max = Size::MAX_SIDE
            )
        };
        let (w, h) = text.trim().split_once(['x', 'X']).ok_or_else(expected)?;
        let side = |t: &str| t.trim().parse::<usize>().ok();
        let (Some(width), Some(height)) = (side(w), side(h)) else { return Err(expected()) };
        let fits = |v: usize, min: usize| (min..=Size::MAX_SIDE).contains(&v);
        if !fits(width, Size::MIN.width) || !fits(height, Size::MIN.height) {
            return Err(expected());
        }
        Ok(Size { width, height })
    }
}
